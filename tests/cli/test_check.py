"""``mosaicist check``: passes every committed layout, fails each crafted bad one with its reason."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np
import pytest

from cli.main import main
from mosaic2d import InputError

ROOT = Path(__file__).resolve().parents[2]


def _checkable(path) -> bool:
    """A committed layout can be checked here: a surface layout needs its mesh (../shared/data, absent on a fresh clone)."""
    domain = json.loads(path.read_text()).get("domain", {})
    return domain.get("kind") != "surface" or (ROOT / domain.get("mesh", "")).is_file()


COMMITTED = sorted(p for p in (ROOT / "benchmarks").glob("*/runs/*/layout.json") if _checkable(p))


def run_check(capsys, *args) -> tuple[int, list[str]]:
    code = main(["check", *map(str, args)])
    captured = capsys.readouterr()
    assert captured.err == ""
    return code, captured.out.splitlines()


def write(tmp_path, name: str, doc) -> Path:
    path = tmp_path / name
    path.write_text(doc if isinstance(doc, str) else json.dumps(doc))
    return path


def test_every_committed_layout_passes(capsys, monkeypatch):
    monkeypatch.chdir(ROOT)  # the flat square's layout names its mesh relative to the repository
    assert COMMITTED, "no committed benchmark layouts"
    code, lines = run_check(capsys, *COMMITTED)
    assert code == 0, "\n".join(lines)
    assert len(lines) == len(COMMITTED) and all(": OK: " in line for line in lines)


def test_a_committed_layout_matches_its_tile_set(capsys):
    runs = {r["id"]: r for r in json.loads((ROOT / "benchmarks" / "paper" / "results.json").read_text())["runs"]}
    path = ROOT / "benchmarks" / "paper" / runs["fig6b-convex-400"]["jobs"][0]["layout"]
    code, lines = run_check(capsys, path, "--tiles", json.loads(path.read_text())["params"]["tiles"])
    assert code == 0, lines
    code, lines = run_check(capsys, path, "--tiles", "convex:5")  # only 5 of the 100 shapes
    assert code == 1 and "tiles whose polygon disagrees" in lines[0]


FAILS = {
    "overlapping": "1 overlapping tile pairs (first: [0, 1])",
    "duplicated": "duplicated tiles",
    "outside": "1 tiles outside the domain (first: 0)",
    "off_centre": "polygon disagrees with their shape, scale, angle and centre (first: 3)",
    "off_scale": "polygon disagrees with their shape, scale, angle and centre (first: 3)",
    "off_angle": "polygon disagrees with their shape, scale, angle and centre (first: 3)",
    "off_shape": "polygon disagrees with their shape, scale, angle and centre (first: 3)",
    "n_tiles": "n_tiles says 10, the file has 9 tiles",
    "coverage": "claimed coverage 30.3500% differs from the recomputed 30.2500%",
    "stage_coverage": "stats coverage after stage 'relax' 29.2500% differs from the recomputed 30.2500%",
    "domain_area": "domain area is 9, the file says 10.0",
    "stats_n_tiles": "stats n_tiles says 10, the file has 9 tiles",
    "last_stage_coverage": "stats coverage after stage 'fill' 29.2500% differs from the recomputed 30.2500%",
}
CLAIMS = {
    "n_tiles": lambda d: {**d, "n_tiles": d["n_tiles"] + 1},
    "coverage": lambda d: {**d, "coverage": d["coverage"] + 0.001},
    "stage_coverage": lambda d: {**d, "stats": {"coverage": {"relax": d["coverage"] - 0.01}}},
    "domain_area": lambda d: {**d, "domain": {**d["domain"], "area": 10.0}},
    "stats_n_tiles": lambda d: {**d, "stats": {**d["stats"], "n_tiles": d["n_tiles"] + 1}},
    # the last stage is the one the tiles are from; an earlier stage's coverage may differ
    "last_stage_coverage": lambda d: {**d, "stats": {"coverage": {"relax": d["coverage"], "fill": d["coverage"] - 0.01}}},
}


@pytest.mark.parametrize("defect", list(FAILS))
def test_each_crafted_bad_layout_fails_with_its_reason(tmp_path, capsys, grid_doc, crafted, defect):
    doc = (CLAIMS.get(defect) or crafted.defects[defect])(grid_doc)
    code, lines = run_check(capsys, write(tmp_path, "bad.json", doc))
    assert code == 1 and len(lines) == 1
    assert ": FAIL: " in lines[0] and FAILS[defect] in lines[0]
    assert not lines[0].endswith("ok")


def test_a_tile_in_a_hole_fails(tmp_path, capsys, holed_grid_doc, crafted):
    holed_grid_doc["tiles"].append(crafted.shifted(holed_grid_doc["tiles"][0], 1.0, 1.0))
    code, lines = run_check(capsys, write(tmp_path, "hole.json", crafted.consistent(holed_grid_doc)))
    assert code == 1 and "1 tiles outside the domain (first: 8)" in lines[0]


def tile0(doc, **fields):
    doc["tiles"][0].update(fields)
    return doc


UNREADABLE = {
    "two-points": (lambda d: tile0(d, polygon=[[0, 0], [1, 1]]), "tile 0: polygon has 2 points, at least 3 needed"),
    "nan": (lambda d: tile0(d, polygon=[[0, 0], [1, "NaN"], [1, 1]]), "tile 0: field 'polygon' must be a list of numbers"),
    "nan-number": (lambda d: tile0(d, center=[float("nan"), 0.5]), "tile 0: field 'center' has a non-finite value"),
    "self-intersecting": (lambda d: tile0(d, polygon=[[0.2, 0.2], [0.8, 0.8], [0.8, 0.2], [0.2, 0.8]]), "tile 0: polygon is not simple (Self-intersection"),
    "missing-field": (lambda d: (d["tiles"][0].pop("scale"), d)[1], "tile 0: missing field 'scale'"),
    "string-scale": (lambda d: tile0(d, scale="big"), "tile 0: field 'scale' must be a number"),
    "negative-scale": (lambda d: tile0(d, scale=-1), "tile 0: field 'scale' must be positive, got -1"),
    "3d-points": (lambda d: tile0(d, polygon=[[0, 0, 0]] * 3), "tile 0: field 'polygon' must be a list of [x, y] points"),
    "bad-colour": (lambda d: tile0(d, color=[0, 300, 0]), "tile 0: field 'color' must be three integers 0-255"),
    "tile-not-object": (lambda d: (d["tiles"].__setitem__(0, 5), d)[1], "tile 0: must be an object"),
    "tiles-not-list": (lambda d: {**d, "tiles": {}}, "field 'tiles' must be a list"),
    "no-domain": (lambda d: {k: v for k, v in d.items() if k != "domain"}, "missing or malformed field 'domain'"),
    "domain-no-exterior": (lambda d: {**d, "domain": {"kind": "plane", "polygon": {}}},
                           "bad polygon (missing field 'exterior')"),
    "unknown-kind": (lambda d: {**d, "domain": {"kind": "torus"}}, "unknown domain kind 'torus' (known: plane"),
    "wrong-format": (lambda d: {**d, "format": "other/1"}, "not a mosaicist.layout/1 document"),
    "n-tiles-string": (lambda d: {**d, "n_tiles": "9"}, "field 'n_tiles' must be an integer"),
    "coverage-string": (lambda d: {**d, "coverage": "high"}, "field 'coverage' must be a number"),
    "not-json": (lambda d: "{not json", "not valid JSON (Expecting property name"),
    "a-list": (lambda d: [1, 2], "not a mosaicist.layout/1 document"),
}


@pytest.mark.parametrize("case", list(UNREADABLE))
def test_a_malformed_file_gets_its_one_line_reason_and_the_others_are_still_checked(tmp_path, capsys, grid_doc,
                                                                                   case):
    make, reason = UNREADABLE[case]
    good = write(tmp_path, "good.json", copy.deepcopy(grid_doc))
    bad = write(tmp_path, "bad.json", make(grid_doc))
    code, lines = run_check(capsys, bad, good)
    assert code == 2 and len(lines) == 2
    assert lines[0].startswith(f"{bad}: UNREADABLE: ") and reason in lines[0]
    assert "Error" not in lines[0]  # no Python exception names
    assert lines[1].startswith(f"{good}: OK: ")


def test_missing_files_and_folders(tmp_path, capsys, grid_doc):
    good = write(tmp_path, "good.json", grid_doc)
    code, lines = run_check(capsys, tmp_path / "nope.json", tmp_path, good)
    assert code == 2
    assert lines == [f"{tmp_path / 'nope.json'}: UNREADABLE: no such file",
                     f"{tmp_path}: UNREADABLE: is a folder, expected a file", lines[2]]
    assert ": OK: " in lines[2]


def test_the_tolerance_decides_a_claim(tmp_path, capsys, grid_doc):
    grid_doc["coverage"] += 1e-6
    path = write(tmp_path, "a.json", grid_doc)
    assert run_check(capsys, path)[0] == 1
    assert run_check(capsys, path, "--tolerance", "1e-5")[0] == 0


def test_check_of_an_unknown_tile_set_is_bad_input(tmp_path, capsys, grid_doc):
    assert main(["check", str(write(tmp_path, "a.json", grid_doc)), "--tiles", "nonsense"]) == 2
    assert "nonsense: no such file" in capsys.readouterr().err


def test_the_checker_reads_the_domain_by_its_kind_and_asks_it_to_check(grid_doc, monkeypatch):
    from mosaic2d import layout_check
    from mosaic2d.invariants import LayoutCheck
    from mosaic2d.io import layout_file

    seen = []

    class Torus:
        area = 1.0

        def check(self, layout, reference=None):
            seen.append(len(layout))
            empty = np.empty(0, dtype=int)
            return LayoutCheck(np.empty((0, 2), dtype=int), empty, empty, 0.0)

    real = layout_file.domain_reader
    monkeypatch.setattr(layout_file, "domain_reader",
                        lambda kind, src: (lambda doc, s: Torus()) if kind == "torus" else real(kind, src))
    grid_doc["domain"] = {"kind": "torus"}
    grid_doc.update(tiles=[], n_tiles=0, coverage=0.0, stats={})
    report = layout_check.check_document(grid_doc, "t.json")
    assert report.ok and seen == [0]
    assert np.isclose(report.coverage, 0.0)
    with pytest.raises(InputError, match="unknown domain kind 'sphere' \\(known: plane, surface\\)"):
        layout_check.check_document({**grid_doc, "domain": {"kind": "sphere"}}, "t.json")


def _real_tile_doc(grid_doc) -> dict:
    """The grid layout as one of real tiles: every shape's real area is the area its tiles have (0.55^2)."""
    doc = copy.deepcopy(grid_doc)
    real = {t["shape"]: t["scale"] ** 2 for t in doc["tiles"]}
    doc["params"]["fixed_size"] = {"tolerance": 0.0, "real_area": real, "inventory": {}}
    return doc


def test_a_real_tile_one_percent_too_big_fails(tmp_path, capsys, grid_doc, crafted):
    doc = _real_tile_doc(grid_doc)
    code, [line] = run_check(capsys, write(tmp_path, "real.json", doc))
    assert code == 0 and ": OK: " in line
    tile = doc["tiles"][3]  # grown about its centre, its pose kept consistent: only its area is wrong
    grow = np.sqrt(1.01)
    centre = np.asarray(tile["center"])
    tile["polygon"] = (centre + grow * (np.asarray(tile["polygon"]) - centre)).tolist()
    tile["scale"] *= grow
    code, [line] = run_check(capsys, write(tmp_path, "big.json", crafted.consistent(doc)))
    assert code == 1 and ": FAIL: " in line
    assert "1 tile(s) not at their real size" in line and "worst: tile 3" in line
    assert "overlapping" not in line and "disagrees" not in line  # the size is the one reason
