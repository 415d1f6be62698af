"""What bench had, as suite fields: repeats with their median, a process per job, and scorers from the layouts."""

from __future__ import annotations

import json
import statistics

import pytest

from cli.comparison.execute import Job, execute, execute_in_process
from cli.comparison.suite import load_suite
from mosaic2d.tilesets import load_tileset

from .conftest import compare

SMALL = {"method": "hu2016", "inputs": {"domain": "rect:5x5", "tiles": "convex"}, "n": 20,
         "params": {"stages": "relax", "iterations": 3, "relax_cycles": 0}, "seed": 1}

SCORED = """
seeds = [1]
[[runs]]
id = "fixed"
method = "fixed-size"
domain = "rect:5x5"
tiles = "convex"
params = { tile_size = 1.0, stages = "relax", iterations = 3, relax_cycles = 0 }
[[runs]]
id = "picture"
method = "graphcut"
image = "skimage:astronaut"
size = [48, 40]
params = { tile_size = 8 }
quality_tiles = 30
[[runs]]
id = "engine"
method = "hu2016"
domain = "rect:5x5"
n = 20
tiles = "convex"
params = { stages = "relax,permute", iterations = 3, relax_cycles = 0 }
"""


def test_repeats_are_timed_and_their_median_is_the_seconds():
    result = execute(Job("k", {**SMALL, "execution": {"repeat": 3, "warmup": True}}))
    assert result["status"] == "ok" and len(result["times"]) == 3
    assert result["seconds"] == round(statistics.median(result["times"]), 2) and result["peak_mb"] > 0
    again = execute(Job("k", SMALL))
    assert json.loads(result["layout"])["tiles"] == json.loads(again["layout"])["tiles"]  # timing changes no tile


def test_a_job_in_its_own_process_gives_the_same_layout():
    alone = execute_in_process(Job("k", {**SMALL, "execution": {"process": True}}))
    assert alone["status"] == "ok" and alone["peak_mb"] > 0
    assert json.loads(alone["layout"])["tiles"] == json.loads(execute(Job("k", SMALL))["layout"])["tiles"]


def test_a_process_that_dies_is_a_failed_job(monkeypatch):
    monkeypatch.setattr("sys.executable", "/bin/false")
    result = execute_in_process(Job("k", SMALL))
    assert result["status"] == "failed" and result["error"].startswith("worker process failed")


def test_execution_left_at_its_defaults_keeps_the_key(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text('[[runs]]\nid = "a"\nmethod = "hu2016"\ndomain = "square"\ntiles = "convex"\nrepeat = 1\n'
                    '[[runs]]\nid = "b"\nmethod = "hu2016"\ndomain = "square"\ntiles = "convex"\nrepeat = 2\n')
    a, b = load_suite(str(path)).runs
    assert "execution" not in a.config(1) and b.config(1)["execution"] == {"repeat": 2}


@pytest.fixture(scope="module")
def scored(tmp_path_factory):
    folder = tmp_path_factory.mktemp("scored")
    (folder / "s.toml").write_text(SCORED)
    assert compare(folder / "s.toml", folder / "out") == 0
    runs = json.loads((folder / "out" / "results.json").read_text())["runs"]
    return {r["id"]: r["jobs"][0]["figures"] for r in runs}


def test_real_tiles_report_their_bill_of_materials_and_exact_areas(scored):
    fixed = scored["fixed"]
    assert fixed["bom_total"] == fixed["tiles"] > 0 and fixed["max_area_error"] < 1e-9
    assert {"thinned", "replaced", "dropped", "initial_tiles"} <= set(fixed)


def test_a_picture_is_scored_for_straddling_and_colour(scored):
    picture = scored["picture"]
    assert 0 <= picture["straddling_%"] <= 100 and picture["delta_e"] > 0
    assert 0 < picture["picture_coverage_%"] <= 100 and picture["stats.layers"] >= 1


def test_engine_stages_and_shape_variety_come_from_the_layout(scored):
    engine = scored["engine"]
    assert engine["relax_%"] <= engine["permute_%"] == pytest.approx(engine["coverage_%"], abs=1e-3)
    assert engine["partition_s"] > 0 and engine["steps"] > 0 and engine["step_ms"] > 0
    assert engine["shapes"] == len(load_tileset("convex")) and 1 <= engine["distinct"] <= engine["tiles"]
    assert 0 < engine["entropy"] <= 1 and engine["top/fair"] >= 1
