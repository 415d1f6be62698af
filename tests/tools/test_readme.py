"""The README's benchmark tables are the committed comparison reports' (``python tools/readme.py``)."""

from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import pytest

from cli.comparison.suite import load_suite
from tools.readme import BLOCKS, MARKER, SENTENCES, Reports, main, render_readme

ROOT = Path(__file__).resolve().parents[2]
README = ROOT / "README.md"


def test_readme_tables_match_the_committed_reports():
    text = README.read_text()
    assert render_readme(text, ROOT / "benchmarks") == text, "README is stale: run `python tools/readme.py`"


def test_every_block_has_its_place_in_the_readme_under_its_command():
    text = README.read_text()
    for name in [*BLOCKS, *SENTENCES]:
        assert f"<!-- generated: {name} (tools/readme.py) -->" in text and f"<!-- end: {name} -->" in text
    for name, block in BLOCKS.items():
        body = next(m["body"] for m in MARKER.finditer(text) if m["name"] == name)
        command = rf"`mosaicist compare {block.suite}( --reuse( --rerun '[^']+')?)? -o benchmarks/{block.suite}`"
        assert re.search(command, body), name


def test_labels_and_paper_figures_are_the_suites_own():
    """Each table row is a run of the suite, labelled and cited as its TOML says (one place for each)."""
    text = README.read_text()
    for name, block in BLOCKS.items():
        body = next(m["body"] for m in MARKER.finditer(text) if m["name"] == name)
        rows = [line for line in body.splitlines() if line.startswith("| ") and not line.startswith(("| run ", "| ---"))]
        runs = [r for r in load_suite(block.suite, data="/nonexistent").runs
                if not block.figures or r.figure in block.figures]
        assert [row.split(" | ")[0][2:] for row in rows] == [r.label for r in runs]
        for row, run in zip(rows, runs):
            if run.paper:
                assert f"| {run.paper.value:g} | {run.paper.source} |" in row


@pytest.fixture
def reports(tmp_path) -> Path:
    """A copy of the committed reports' results.json, to edit (with the layouts of the suites whose settings it cites)."""
    for report in (ROOT / "benchmarks").glob("*/results.json"):
        target = tmp_path / "benchmarks" / report.parent.name / "results.json"
        target.parent.mkdir(parents=True)
        shutil.copy(report, target)
        if report.parent.name in ("paper", "pack"):  # relax-cycles reads their layouts' relax_cycles
            shutil.copytree(report.parent / "runs", target.parent / "runs")
    return tmp_path / "benchmarks"


def edit(path: Path, change) -> None:
    doc = json.loads(path.read_text())
    change(doc)
    path.write_text(json.dumps(doc))


def test_a_changed_report_changes_the_readme(reports):
    text = README.read_text()
    before = render_readme(text, reports)
    edit(reports / "cvt" / "results.json", lambda d: d["runs"][0]["summary"]["figures"].update({"seconds": 1234.5}))
    after = render_readme(text, reports)
    assert after != before and "| 1234.5 |" in after and "| 1234.5 |" not in before


def test_a_new_run_of_a_suite_renders_with_no_change_to_the_script(reports):
    def add(doc):
        run = json.loads(json.dumps(doc["runs"][0]))
        run.update(id="new", label="a run added to the suite later")
        doc["runs"].append(run)

    edit(reports / "pack" / "results.json", add)
    text = render_readme(README.read_text(), reports)
    assert "| a run added to the suite later |" in text


def test_a_missing_report_renders_as_a_note_not_an_error(reports):
    shutil.rmtree(reports / "classic")
    text = render_readme(README.read_text(), reports)
    assert "(no committed report: run `mosaicist compare classic -o benchmarks/classic`)" in text


def test_the_script_checks_and_updates(tmp_path, capsys):
    copy = tmp_path / "README.md"
    copy.write_text(README.read_text())
    assert main(["--readme", str(copy), "--check"]) == 0
    stale = re.sub(r"(<!-- end: pack -->)", r"79.99% by hand\n\1", README.read_text())
    copy.write_text(stale)
    assert main(["--readme", str(copy), "--check"]) == 1
    assert "STALE" in capsys.readouterr().out
    assert main(["--readme", str(copy)]) == 0
    assert copy.read_text() == README.read_text()


def test_an_unknown_block_is_an_error():
    with pytest.raises(KeyError, match="unknown generated part 'nosuch'"):
        render_readme("<!-- generated: nosuch (tools/readme.py) -->\nx\n<!-- end: nosuch -->\n", ROOT / "benchmarks")


def test_every_file_the_readme_shows_or_links_is_committed():
    """Pictures and links into the repository point at files that exist (a rerun report renames its runs)."""
    text = README.read_text()
    pictures = re.findall(r'<img src="([^"]+)"', text)
    targets = set(pictures) | set(re.findall(r"\]\(((?:benchmarks|docs)/[^)\s]+)\)", text))
    assert targets
    missing = sorted(t for t in targets if not (ROOT / t).exists())
    assert not missing, f"README names files that are not in the repository: {missing}"


def test_straddle_cost_takes_the_cheapest_row_that_halves_the_straddling(tmp_path):
    """Against barriers off (20% straddling): soft 0.5 halves it at 3 points, soft 0.2 does not (12%), and a
    row without the final growth does not count, however cheap."""

    def run(features, coverage, straddling, barriers="soft", grown=True):
        figures = {"picture_coverage_%": coverage, "straddling_%": straddling, **({"grow_%": coverage} if grown else {})}
        return {"method": "image", "inputs": {"image": "p.png", "tiles": "stones"}, "summary": {"figures": figures},
                "params": {"features": features, "barriers": barriers, "name": "p.png"}}

    runs = [run(0.0, 86.0, 20.0), run(0.5, 83.0, 9.0), run(0.2, 85.5, 12.0), run(0.6, 85.9, 1.0, grown=False)]
    (tmp_path / "image").mkdir()
    (tmp_path / "image" / "results.json").write_text(json.dumps({"runs": runs}))
    text = SENTENCES["straddle-cost"](Reports(tmp_path))
    assert "| p | soft 0.5 | yes | 83.00 | 9.00 | 3.00 | 0.45 |" in text
    assert "| p | soft 0.6 | no (earlier code) |" in text
    assert text.rstrip().endswith("p 3.00.")
