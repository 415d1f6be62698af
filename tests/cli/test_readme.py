"""The README's benchmark figures are the committed reports' (``mosaicist readme``)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from cli.main import main
from cli.readme_tables import RENDERERS, render_readme

ROOT = Path(__file__).resolve().parents[2]
README = ROOT / "README.md"


def test_readme_figures_match_the_committed_reports():
    text = README.read_text()
    assert render_readme(text, ROOT / "benchmarks") == text, "README is stale: run `mosaicist readme`"


def test_every_renderer_has_its_place_in_the_readme():
    text = README.read_text()
    for name in RENDERERS:
        assert f"<!-- generated: {name} (mosaicist readme) -->" in text and f"<!-- end: {name} -->" in text


@pytest.fixture
def reports(tmp_path) -> Path:
    """A copy of the committed reports (without the layouts), to edit."""
    for report in (ROOT / "benchmarks").glob("*/report.json"):
        target = tmp_path / "benchmarks" / report.parent.name / "report.json"
        target.parent.mkdir(parents=True)
        shutil.copy(report, target)
    return tmp_path / "benchmarks"


def edit(path: Path, change) -> None:
    doc = json.loads(path.read_text())
    change(doc)
    path.write_text(json.dumps(doc))


def test_a_changed_report_changes_the_readme(reports):
    text = README.read_text()
    before = render_readme(text, reports)
    edit(reports / "paper" / "report.json", lambda d: d["rows"][0].update({"coverage_%": 12.34}))
    after = render_readme(text, reports)
    assert after != before and "| 12.34 |" in after and "| 12.34 |" not in before


def test_regenerated_reports_with_other_columns_still_render(reports):
    def regenerate(doc):
        for row in doc["rows"]:
            row.pop("fill_%", None)
            row["control_%"] = 1.0  # a new stage column, as a later engine may add

    edit(reports / "paper" / "report.json", regenerate)
    shutil.rmtree(reports / "paper-large")
    text = render_readme(README.read_text(), reports)
    paper = text[text.index("<!-- generated: paper"):text.index("<!-- end: paper")]
    assert "| replace | control | tiles |" in paper and "| fill |" not in paper
    assert "varied convex, 800 tiles" not in text


def test_a_missing_report_renders_as_a_note_not_an_error(reports):
    for suite in ("cvt", "classic", "pack"):
        shutil.rmtree(reports / suite, ignore_errors=True)
    text = render_readme(README.read_text(), reports)
    assert "(no committed report: run `mosaicist bench cvt --out benchmarks/cvt`)" in text
    assert "(no committed report: run `mosaicist bench classic --out benchmarks/classic`)" in text


def test_readme_command_checks_and_updates(tmp_path, capsys):
    copy = tmp_path / "README.md"
    copy.write_text(README.read_text())
    assert main(["readme", "--readme", str(copy), "--check"]) == 0
    stale = README.read_text().replace("<!-- end: pack -->", "79.99% by hand\n<!-- end: pack -->")
    copy.write_text(stale)
    assert main(["readme", "--readme", str(copy), "--check"]) == 1
    assert "STALE" in capsys.readouterr().out
    assert main(["readme", "--readme", str(copy)]) == 0
    assert copy.read_text() == README.read_text()
    assert main(["readme", "--readme", str(tmp_path / "none.md")]) == 2
