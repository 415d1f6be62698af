"""Running jobs: local processes and a Dask cluster give the same results; an interrupted compare resumes."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import trimesh

from cli.comparison.execute import Job, execute
from cli.comparison.store import Store, code_fingerprint, code_version, job_key
from cli.comparison.suite import load_suite
from mosaic2d.realtiles.fixed_size import real_tiles
from mosaic2d.tilesets import load_tileset

from .conftest import compare, results

ROOT = Path(__file__).resolve().parents[2]

SMALL = """
seeds = [1, 2]
[defaults]
method = "hu2016"
domain = "rect:5x5"
n = 20
tiles = "convex"
params = { stages = "relax", iterations = 3, relax_cycles = 0 }
[[runs]]
id = "a"
[[runs]]
id = "b"
n = 16
"""


def _without_seconds(out: Path) -> list[dict]:
    return [{k: v for k, v in row.items() if k != "seconds"} for row in results(out)]


def test_processes_and_a_dask_cluster_give_identical_results(tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    suite = tmp_path / "small.toml"
    suite.write_text(SMALL)
    assert compare(suite, tmp_path / "local", "--jobs", "2") == 0
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        assert compare(suite, tmp_path / "dask", "--scheduler", cluster.scheduler_address) == 0
    local, dask = _without_seconds(tmp_path / "local"), _without_seconds(tmp_path / "dask")
    assert len(local) == 4 and all(r["status"] == "ok" for r in local)
    assert local == dask
    for row in local:  # the same tiles in the same places, not merely the same summary
        a, b = (Store(tmp_path / w).folder(row["key"]) / "layout.json" for w in ("local", "dask"))
        assert _tiles(a) == _tiles(b)


def _tiles(path: Path) -> list:
    return json.loads(path.read_text())["tiles"]


def test_an_unreachable_scheduler_is_bad_input(tmp_path, capsys, monkeypatch):
    pytest.importorskip("dask.distributed")
    monkeypatch.setattr("cli.comparison.execute.DASK_TIMEOUT", 1.0)
    suite = tmp_path / "small.toml"
    suite.write_text(SMALL)
    assert compare(suite, tmp_path / "out", "--scheduler", "tcp://127.0.0.1:9") == 2
    assert capsys.readouterr().err.startswith("mosaicist: error: tcp://127.0.0.1:9: cannot reach the Dask scheduler")


def test_a_killed_compare_resumes_without_redoing_finished_jobs(tmp_path, capsys):
    suite = tmp_path / "four.toml"
    suite.write_text(SMALL)
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "cli.main", "compare", str(suite), "-o", str(out), "--quiet"],
                            cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    records = out / "runs"
    deadline = time.monotonic() + 120
    while not list(records.glob("*/record.json")) and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.02)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    done = {p: p.stat().st_mtime_ns for p in records.glob("*/record.json")}
    assert 1 <= len(done) < 4, "the kill came after every job had finished"
    assert compare(suite, out) == 0
    assert f"4 jobs, {len(done)} already done, {4 - len(done)} to run" in capsys.readouterr().out
    assert {p: p.stat().st_mtime_ns for p in done} == done
    assert len(list(records.glob("*/record.json"))) == 4 and all(r["status"] == "ok" for r in results(out))


def test_key_is_the_full_configuration_and_the_version(tmp_path):
    suite = tmp_path / "small.toml"
    suite.write_text(SMALL)
    a, b = load_suite(str(suite)).runs
    keys = {job_key(a.config(1)), job_key(a.config(2)), job_key(b.config(1)), job_key(a.config(1), "9.9")}
    assert len(keys) == 4
    assert job_key(a.config(1)) == job_key(load_suite(str(suite)).runs[0].config(1))


def test_the_code_fingerprint_follows_the_code_that_makes_layouts_only(tmp_path):
    for name in ("mosaic2d/engine/growth.py", "surface/mesh.py", "baselines/cvt.py", "cli/methods.py",
                 "cli/comparison/execute.py", "cli/comparison/report.py", "mosaic2d/picture/palettes/lego.csv"):
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_text(f"# {name}\n")
    before = code_fingerprint(tmp_path)
    (tmp_path / "cli/comparison/report.py").write_text("# a new table\n")
    (tmp_path / "mosaic2d/engine/__pycache__").mkdir()
    (tmp_path / "mosaic2d/engine/__pycache__/growth.pyc").write_bytes(b"\0")
    assert code_fingerprint(tmp_path) == before
    for name in ("mosaic2d/engine/growth.py", "cli/methods.py", "mosaic2d/picture/palettes/lego.csv"):
        (tmp_path / name).write_text("# changed\n")
        assert code_fingerprint(tmp_path) != before
        before = code_fingerprint(tmp_path)
    assert code_fingerprint() in code_version() and job_key({"n": 1}) != job_key({"n": 1}, "0.1.0")


def test_reuse_takes_jobs_that_other_code_finished(tmp_path, monkeypatch, capsys):
    suite = tmp_path / "small.toml"
    suite.write_text(SMALL)
    out = tmp_path / "out"
    assert compare(suite, out) == 0
    before = {r["key"]: r["coverage_%"] for r in results(out)}
    monkeypatch.setattr("cli.compare.code_version", lambda: "0.1.0+changed")  # the code changed since
    capsys.readouterr()
    assert compare(suite, out, "--reuse") == 0
    assert "4 jobs, 4 already done, 0 to run" in capsys.readouterr().out
    assert {r["key"]: r["coverage_%"] for r in results(out)} == before
    assert "4 jobs were made by earlier code" in (out / "report.md").read_text()
    assert compare(suite, out) == 0  # without --reuse the new code runs every job again
    assert "4 jobs, 0 already done, 4 to run" in capsys.readouterr().out
    assert not set(r["key"] for r in results(out)) & set(before)


def test_rerun_names_the_runs_that_today_s_code_runs_under_reuse(tmp_path, monkeypatch, capsys):
    suite = tmp_path / "small.toml"
    suite.write_text(SMALL)
    out = tmp_path / "out"
    assert compare(suite, out) == 0
    before = {(r["run"], r["seed"]): r["key"] for r in results(out)}
    monkeypatch.setattr("cli.compare.code_version", lambda: "0.1.0+changed")  # the code changed since
    capsys.readouterr()
    assert compare(suite, out, "--reuse", "--rerun", "b*") == 0
    assert "4 jobs, 2 already done, 2 to run" in capsys.readouterr().out
    after = {(r["run"], r["seed"]): r["key"] for r in results(out)}
    assert [after[k] == before[k] for k in sorted(before)] == [True, True, False, False]  # a reused, b rerun
    report = (out / "report.md").read_text()
    assert "2 jobs were made by earlier code than this report's and reused (`--reuse`): " in report
    assert "(runs a)." in report
    capsys.readouterr()
    assert compare(suite, out, "--reuse", "--rerun", "c") == 2
    assert compare(suite, out, "--rerun", "a") == 2
    err = capsys.readouterr().err
    assert "--rerun c: names no run of suite small (its runs: a, b)" in err and "give it with --reuse" in err


def test_a_failing_method_is_a_result_not_an_exception():
    result = execute(Job("k", {"method": "hu2016", "inputs": {"domain": "square", "tiles": "convex"}, "n": 0,
                               "params": {}, "seed": 1}))
    assert result["status"] == "failed" and result["layout"] is None and result["error"].startswith("InputError")


@pytest.mark.parametrize("method, n, params", [
    ("hu2016-surface", 48, {"stages": "relax", "iterations": 1}),
    ("fixed-size-surface", None, {"tile_size": 0.5, "stages": "relax", "iterations": 1}),
])
def test_a_suite_s_surface_run_refines_a_coarse_mesh_as_mosaicist_surface_does(tmp_path, method, n, params):
    """An open box of 10 triangles (area 12, edges of 2 units), tiles about 0.5 across: subdivided to the tile scale."""
    box = trimesh.creation.box(extents=(2, 2, 1))
    box = trimesh.Trimesh(box.vertices, box.faces[box.face_normals[:, 2] < 0.5], process=False)
    mesh = tmp_path / "box.obj"
    mesh.write_text(trimesh.exchange.obj.export_obj(box))
    result = execute(Job("k", {"method": method, "inputs": {"mesh": str(mesh), "tiles": "convex"}, "n": n,
                               "params": params, "seed": 1}))
    assert result["status"] == "ok", result["error"]
    count = n or real_tiles(load_tileset("convex"), params["tile_size"]).count(12.0)  # the command's count
    assert json.loads(result["layout"])["domain"]["max_edge"] == pytest.approx((12.0 / count) ** 0.5)
