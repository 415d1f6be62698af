"""Real fixed-size tiles (mosaic2d/realtiles/fixed_size.py): exact areas, stock, replacement, the check, the bill of materials."""

from __future__ import annotations

import copy
import json

import numpy as np
import pytest

from mosaic2d.engine.pipeline import Engine, EngineParams, pack
from mosaic2d.engine.placement import TileState
from mosaic2d.errors import InputError
from mosaic2d.invariants import validate
from mosaic2d.io.layout_file import layout_to_dict
from mosaic2d.layout_check import check_document
from mosaic2d.plane import load_domain
from mosaic2d.realtiles.fixed_size import (
    FLOAT_TOLERANCE,
    bill_of_materials,
    bom_csv,
    enforce,
    parse_inventory,
    real_tiles,
    size_problems,
)
from mosaic2d.tiles import make_tileset
from mosaic2d.tilesets import load_tileset

QUICK = {"stages": "relax", "iterations": 2, "relax_cycles": 1}


@pytest.fixture(scope="module")
def convex_layout():
    tiles = load_tileset("convex")
    return pack(load_domain("rect:6x6"), tiles, seed=2, sizing=real_tiles(tiles, 1.0), **QUICK)


def test_every_tile_has_its_real_area(convex_layout):
    areas = np.array([t.area for t in convex_layout.tiles])
    assert len(areas) >= 12
    assert np.abs(areas - 1.0).max() <= FLOAT_TOLERANCE
    assert np.allclose([t.scale for t in convex_layout.tiles], 1.0, rtol=1e-12, atol=0)
    validate(convex_layout)
    assert convex_layout.stats["coverage"]["fixed"] == pytest.approx(convex_layout.coverage)


def test_the_check_passes_and_catches_a_shrunk_tile(convex_layout):
    doc = layout_to_dict(convex_layout)
    assert check_document(doc).ok and size_problems(doc) == []
    bad = copy.deepcopy(doc)
    ring = np.array(bad["tiles"][3]["polygon"])
    center = ring.mean(axis=0)
    bad["tiles"][3]["polygon"] = (center + 0.99 * (ring - center)).tolist()
    [problem] = size_problems(bad)
    assert "1 tile(s) not at their real size" in problem and "tile 3" in problem
    bad["params"]["fixed_size"]["tolerance"] = 0.03  # area 0.99^2 = 0.9801: within 3%
    assert size_problems(bad) == []


def test_bill_of_materials_sums_to_the_tile_count(convex_layout):
    rows = bill_of_materials(convex_layout)
    assert sum(count for _, count, _ in rows) == len(convex_layout)
    counts = {}
    for t in convex_layout.tiles:
        counts[t.shape] = counts.get(t.shape, 0) + 1
    assert {name: count for name, count, _ in rows} == counts
    lines = bom_csv(rows).strip().splitlines()
    assert lines[0] == "shape,count,area_each,area_total" and lines[-1].startswith(f"total,{len(convex_layout)},")
    assert len(lines) == len(rows) + 2


def test_per_shape_sizes_and_stock_from_the_inventory():
    tiles = load_tileset("convex:8")
    names = tiles.names
    inventory = {names[0]: {"count": 6, "size": 1.0}, names[1]: {"size": 0.6}, names[2]: 4}
    real = real_tiles(tiles, 0.8, inventory)
    layout = pack(load_domain("rect:5x5"), tiles, seed=1, sizing=real, **QUICK)
    expected = {names[0]: 0.64, names[1]: (0.8 * 0.6) ** 2, names[2]: 0.64}
    assert {t.shape for t in layout.tiles} <= set(expected)  # unlisted shapes are not used
    for t in layout.tiles:
        assert abs(t.area / expected[t.shape] - 1) <= FLOAT_TOLERANCE
    counts = {name: count for name, count, _ in bill_of_materials(layout)}
    assert counts.get(names[0], 0) <= 6 and counts.get(names[2], 0) <= 4
    doc = layout_to_dict(layout)
    assert doc["params"]["fixed_size"]["inventory"] == {names[0]: 6, names[2]: 4}
    assert check_document(doc).ok
    assert counts.get(names[0], 0) > 0
    doc["params"]["fixed_size"]["inventory"][names[0]] = counts[names[0]] - 1  # one tile more than the stock
    assert any("more tiles than the inventory has" in p for p in size_problems(doc))


def test_a_short_tile_is_replaced_by_a_smaller_shape_or_dropped_never_shrunk():
    """Unit squares centred 0.95 apart: beside the first, a square of side 0.5 fits, one of side 0.95 does not."""
    square = [[-1, -1], [1, -1], [1, 1], [-1, 1]]
    tiles = make_tileset("t", [("big", square), ("small", square)])
    domain = load_domain("rect:4x2")
    engine = Engine(domain, tiles, 2, EngineParams())
    state = TileState(np.array([0, 0]), np.array([[1.0, 1.0], [1.95, 1.0]]), np.zeros(2), np.array([1.0, 0.5]))
    for small, kept in ((0.5, 2), (0.95, 1)):
        real = real_tiles(tiles, 1.0, {"big": {}, "small": {"size": small}})
        out, counts = enforce(engine, state, real, np.random.default_rng(0))
        assert len(out) == kept and counts == {"replaced": kept - 1, "dropped": 2 - kept}
        assert np.allclose(out.scales, real.scales[out.shape], rtol=0, atol=0)
        assert not engine.colliding(out).any()


@pytest.mark.parametrize("doc, message", [
    ([1, 2], "an inventory is a JSON object"),
    ({}, "an inventory is a JSON object"),
    ({"nope": 3}, "unknown shape 'nope'"),
    ({"glyph-A": -1}, "count must be a non-negative integer"),
    ({"glyph-A": 2.5}, "count must be a non-negative integer"),
    ({"glyph-A": {"size": 0}}, "size must be a positive number"),
    ({"glyph-A": {"size": "big"}}, "size must be a positive number"),
    ({"glyph-A": {"colour": 1}}, "unknown field 'colour'"),
    ({"glyph-A": 0}, "the inventory has no tiles"),
])
def test_bad_inventory_is_one_input_error(doc, message):
    with pytest.raises(InputError, match=f"inv.json: .*{message}"):
        parse_inventory(doc, load_tileset("letters:AB"), "inv.json")


def test_fixed_size_off_leaves_the_layout_alone():
    tiles = load_tileset("convex:8")
    layout = pack(load_domain("rect:4x4"), tiles, n=10, seed=1, **QUICK)
    doc = layout_to_dict(layout)
    assert "fixed_size" not in doc["params"] and "fixed_size" not in doc["stats"] and size_problems(doc) == []
    assert json.dumps(doc)  # serialisable as before


def test_same_seed_same_real_tiles():
    tiles = load_tileset("convex:8")
    runs = [pack(load_domain("rect:4x4"), tiles, seed=4, sizing=real_tiles(tiles, 0.9), **QUICK) for _ in range(2)]
    a, b = (layout_to_dict(r)["tiles"] for r in runs)
    assert a == b and len(a) > 0
