"""``--fixed-size`` on the command line: plane and surface, bill of materials, placement sheet, check, bad input."""

from __future__ import annotations

import contextlib
import csv
import io
import json
import xml.etree.ElementTree as ET

import numpy as np
import pytest
import trimesh

from cli.main import main
from mosaic2d.geometry import polygon_area

from .test_surface_cli import _obj

PLANE = ["pack", "--domain", "rect:5x5", "--tiles", "convex:10", "--fixed-size", "--stages", "relax",
         "--iterations", "2", "--quiet"]


def _run(argv) -> int:
    with contextlib.redirect_stdout(io.StringIO()):
        return main(argv)


def _sheet_numbers(path) -> tuple[list[int], list[int]]:
    """Numbers printed on own tiles (black) and on neighbour tiles (grey) of a placement sheet."""
    texts = [e for e in ET.parse(path).iter() if e.tag.endswith("text") and e.text.isdigit()]
    own = sorted(int(e.text) for e in texts if e.get("fill") is None)
    return own, sorted(int(e.text) for e in texts if e.get("fill") is not None)


def _bom(path) -> dict[str, int]:
    rows = list(csv.DictReader(open(path)))
    assert rows[-1]["shape"] == "total"
    counts = {r["shape"]: int(r["count"]) for r in rows[:-1]}
    assert sum(counts.values()) == int(rows[-1]["count"])
    return counts


def _shape_counts(doc) -> dict[str, int]:
    counts = {}
    for t in doc["tiles"]:
        counts[t["shape"]] = counts.get(t["shape"], 0) + 1
    return counts


def test_plane_fixed_size_outputs(tmp_path, capsys):
    out = {k: tmp_path / f"o.{k}" for k in ("json", "csv", "svg")}
    assert _run([*PLANE, "--json", str(out["json"]), "--bom", str(out["csv"]), "--sheet", str(out["svg"])]) == 0
    doc = json.loads(out["json"].read_text())
    areas = np.array([polygon_area(np.array(t["polygon"])) for t in doc["tiles"]])
    assert len(areas) >= 8 and np.abs(areas - 1).max() <= 1e-9
    assert _bom(out["csv"]) == _shape_counts(doc)
    own, others = _sheet_numbers(out["svg"])
    assert own == list(range(1, len(areas) + 1)) and others == []
    assert main(["check", str(out["json"])]) == 0 and "OK" in capsys.readouterr().out


def test_plane_fixed_size_compaction_adds_tiles_and_says_so(tmp_path, capsys):
    out = tmp_path / "o.json"
    assert main([*PLANE[:-1], "--compact", "600", "--compact-tries", "3", "--json", str(out)]) == 0
    said = capsys.readouterr().out
    done = json.loads(out.read_text())["stats"]["fixed_size"]["compaction"]
    assert done["attempts"] == 3 and f"{done['inserted']} added by compaction" in said
    assert main(["check", str(out)]) == 0 and "OK" in capsys.readouterr().out


def test_surface_fixed_size_every_tile_real_and_the_sheet_numbers_each_once(tmp_path, capsys):
    mesh = _obj(tmp_path / "ball.obj", trimesh.creation.icosphere(2))
    out = {k: tmp_path / f"o.{k}" for k in ("json", "csv", "svg")}
    assert _run(["surface", str(mesh), "--tiles", "convex:10", "--fixed-size", "--tile-size", "0.6", "--stages",
                 "relax", "--iterations", "2", "--quiet", "--json", str(out["json"]), "--bom", str(out["csv"]),
                 "--sheet", str(out["svg"])]) == 0
    doc = json.loads(out["json"].read_text())
    areas = np.array([polygon_area(np.array(t["polygon3d"])) for t in doc["tiles"]])
    assert len(areas) >= 10 and np.abs(areas / 0.36 - 1).max() <= 1e-9
    assert _bom(out["csv"]) == _shape_counts(doc)
    own, others = _sheet_numbers(out["svg"])
    assert own == list(range(1, len(areas) + 1))  # every tile once on its own chart
    assert others and set(others) <= set(own)  # neighbours from the other charts, by their numbers
    assert main(["check", str(out["json"])]) == 0 and "OK" in capsys.readouterr().out


@pytest.mark.parametrize("argv, inventory, expected", [
    (["pack", "--bom", "{t}/b.csv"], None, "--bom: needs --fixed-size"),
    (["pack", "--compact", "5"], None, "--compact: needs --fixed-size"),
    ([*PLANE, "--compact", "-1"], None, "--compact"),
    ([*PLANE, "--bom", "{t}/b.txt"], None, "b.txt: must end in .csv"),
    ([*PLANE, "--inventory", "{t}/inv.json"], "{not json", "inv.json: not valid JSON"),
    ([*PLANE, "--inventory", "{t}/inv.json"], '{"convex-000": 3, "pebble": 1}', "inv.json: unknown shape 'pebble'"),
    ([*PLANE, "--inventory", "{t}/inv.json"], '{"convex-000": -2}', "count must be a non-negative integer"),
    ([*PLANE, "--method", "fritzsche"], None, "--fixed-size: applies to --method hu2016 only"),
    (["surface", "{t}/ball.obj", "--fixed-size"], None, "--fixed-size: needs --tile-size"),
])
def test_bad_fixed_size_input_is_one_line_exit_2_and_no_output(tmp_path, capsys, argv, inventory, expected):
    _obj(tmp_path / "ball.obj", trimesh.creation.icosphere(1))
    if inventory is not None:
        (tmp_path / "inv.json").write_text(inventory)
    before = sorted(p.name for p in tmp_path.iterdir())
    argv = [a.replace("{t}", str(tmp_path)) for a in argv] + ["--json", str(tmp_path / "o.json")]
    assert _run(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and expected in err[0], err
    assert sorted(p.name for p in tmp_path.iterdir()) == before
