"""``mosaicist compare``: the report files, figures recomputed from checked layouts, failures kept, the cache."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from cli.comparison.store import Store
from mosaic2d.layout_check import check_file

from .conftest import compare, results


def test_report_has_every_run_and_seed_with_the_papers_figure(tiny_report):
    rows = results(tiny_report)
    assert [(r["run"], r["seed"]) for r in rows] == [
        ("hu-convex-20", "1"), ("hu-convex-20", "2"), ("hu-convex-30", "1"), ("hu-convex-30", "2"),
        ("fritzsche-convex-20", "1"), ("fritzsche-convex-20", "2"), ("graphcut-astronaut", "1")]
    assert all(r["status"] == "ok" for r in rows)
    assert {r["run"]: r["paper"] for r in rows} == {"hu-convex-20": "80.0", "hu-convex-30": "",
                                                   "fritzsche-convex-20": "59.7", "graphcut-astronaut": "5.0"}
    assert rows[0]["paper_source"] == "Fig. A of a paper"
    for name in ("report.md", "report.html", "results.json"):
        assert (tiny_report / name).stat().st_size > 0
    assert sorted(p.name.split("-")[0] for p in (tiny_report / "plots").glob("*.png")) == ["coverage", "method",
                                                                                          "tile"]


def test_figures_are_the_checked_layouts_own(tiny_report):
    for row in results(tiny_report):
        check = check_file(tiny_report / row["layout"])
        assert check.ok
        assert float(row["coverage_%"]) == pytest.approx(100 * check.coverage, abs=1e-4)
        assert int(row["tiles"]) == check.n_tiles
        assert (tiny_report / row["picture"]).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_summary_is_mean_and_spread_over_seeds_against_the_paper(tiny_report):
    doc = json.loads((tiny_report / "results.json").read_text())
    run = next(r for r in doc["runs"] if r["id"] == "hu-convex-20")
    values = [j["coverage_%"] for j in run["jobs"]]
    assert run["summary"]["mean"] == pytest.approx(np.mean(values))
    assert run["summary"]["spread"] == pytest.approx(np.std(values, ddof=1))
    assert run["summary"]["difference"] == pytest.approx(np.mean(values) - 80.0)
    graphcut = next(r for r in doc["runs"] if r["id"] == "graphcut-astronaut")
    assert graphcut["summary"]["metric"] == "minutes"
    assert graphcut["summary"]["mean"] == pytest.approx(graphcut["jobs"][0]["seconds"] / 60)
    assert sum(run["jobs"][0]["shape_frequency"].values()) == run["jobs"][0]["tiles"]
    md = (tiny_report / "report.md").read_text()
    line = next(li for li in md.splitlines() if li.startswith("| convex, 20 tiles"))
    assert f"{np.mean(values):.2f} ± {np.std(values, ddof=1):.2f} | 80 | {np.mean(values) - 80:+.2f} |" in line


def test_seconds_per_stage_are_the_layouts_own(tiny_report):
    doc = json.loads((tiny_report / "results.json").read_text())
    run = next(r for r in doc["runs"] if r["id"] == "hu-convex-20")
    timing = [json.loads((tiny_report / j["layout"]).read_text())["stats"]["timing"] for j in run["jobs"]]
    md = (tiny_report / "report.md").read_text()
    table = md[md.index("## Seconds per stage"):]
    line = next(li for li in table.splitlines() if li.startswith("| convex, 20 tiles"))
    cells = [c.strip() for c in line.strip("|").split("|")]
    assert cells[2] == f"{np.mean([t['partition']['seconds'] for t in timing]):.1f}"
    assert cells[5] == f"{np.mean([t['step']['seconds'] for t in timing]):.1f}"
    rows = table.split("\n\n")[2].splitlines()[2:]  # the table's rows, after its header and rule
    labels = [li.split("|")[1].strip() for li in rows]
    assert labels == ["convex, 20 tiles", "convex, 30 tiles"]  # the engine's runs, not graph cuts'
    assert "Seconds per stage" in (tiny_report / "report.html").read_text()


def test_html_is_self_contained(tiny_report):
    page = (tiny_report / "report.html").read_text()
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:|//)""", page)
    assert "<link" not in page and "<script" not in page and "@import" not in page
    srcs = re.findall(r'<img [^>]*src="([^"]+)"', page)
    assert len(srcs) == 7 + 3 and all(s.startswith("data:image/png;base64,") for s in srcs)
    links = re.findall(r'href="([^"]+)"', page)
    assert links and all((tiny_report / link).is_file() for link in links)


def test_second_run_reuses_every_job_and_force_reruns(tiny_copy, capsys):
    tiny, out = tiny_copy
    store = Store(out)
    stamps = {p: p.stat().st_mtime_ns for p in store.root.glob("*/record.json")}
    assert len(stamps) == 7
    assert compare(tiny, out) == 0
    assert "7 jobs, 7 already done, 0 to run" in capsys.readouterr().out
    assert {p: p.stat().st_mtime_ns for p in stamps} == stamps
    before = [{k: v for k, v in r.items() if k != "seconds"} for r in results(out)]
    assert compare(tiny, out, "--force") == 0
    assert "0 already done, 7 to run" in capsys.readouterr().out
    assert all(p.stat().st_mtime_ns != t for p, t in stamps.items())
    assert [{k: v for k, v in r.items() if k != "seconds"} for r in results(out)] == before  # deterministic
    assert compare(tiny, out, "--seeds", "3") == 0  # seeds 1, 2 are reused, the rest are new
    assert "12 jobs, 7 already done, 5 to run" in capsys.readouterr().out


def test_a_crashed_run_is_reported_failed_in_red_with_its_error(tiny, tmp_path):
    text = tiny.read_text().replace('params = { iterations = 5 }', 'params = { nosuch = 1 }')
    tiny.write_text(text.replace('id = "hu-convex-20"', 'id = "hu-convex-20"\nseeds = [1]'))
    out = tmp_path / "out"
    assert compare(tiny, out) == 1
    rows = {(r["run"], r["seed"]): r for r in results(out)}
    bad = rows["fritzsche-convex-20", "1"]
    assert bad["status"] == "failed" and "TypeError" in bad["error"] and "nosuch" in bad["error"]
    assert rows["hu-convex-20", "1"]["status"] == "ok"
    page = (out / "report.html").read_text()
    assert re.search(r'<tr class="failed"><td[^>]*>convex, Fritzsche</td>', page)
    assert "FAILED 2 of 2" in page and "nosuch" in page
    assert "**FAILED** `fritzsche-convex-20` seed 1: TypeError" in (out / "report.md").read_text()


def test_a_layout_failing_its_check_is_reported_failed(tiny_copy):
    tiny, out = tiny_copy
    row = results(out)[0]
    path = out / row["layout"]
    doc = json.loads(path.read_text())
    doc["tiles"][1] = doc["tiles"][0]  # two tiles in one place: an overlap the run never claimed
    path.write_text(json.dumps(doc))
    assert compare(tiny, out) == 1  # the job is cached; its layout is rechecked all the same
    row = results(out)[0]
    assert row["status"] == "failed" and "overlapping tile pairs" in row["error"] and row["coverage_%"] == ""


def test_a_surface_run_reports_its_size_ratios(tmp_path, monkeypatch):
    import trimesh

    monkeypatch.setattr("cli.comparison.methods.PICTURE_SIZE", 192)  # the mesh renderer is slow at full size
    trimesh.creation.icosphere(subdivisions=2).export(tmp_path / "sphere.obj")
    suite = tmp_path / "surface.toml"
    suite.write_text(f"""
[[runs]]
id = "sphere"
method = "hu2016-surface"
mesh = "{tmp_path / 'sphere.obj'}"
tiles = "convex"
n = 20
params = {{ stages = "relax", iterations = 3, relax_cycles = 0 }}
[[plots]]
kind = "size-ratio"
runs = ["sphere"]
""")
    out = tmp_path / "out"
    assert compare(suite, out) == 0
    job = json.loads((out / "results.json").read_text())["runs"][0]["jobs"][0]
    assert job["status"] == "ok" and sum(job["size_ratio_histogram"]) == job["tiles"] == 20
    assert len(job["size_ratio_bins"]) == len(job["size_ratio_histogram"]) + 1
    assert 0 <= job["size_ratio_share_0.7_1.2"] <= 1
    assert [p.name.split("-")[0] for p in (out / "plots").glob("*.png")] == ["size"]
