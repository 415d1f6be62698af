"""Each combinatorial move (section 6) on a configuration where it must gain: strictly better than without it.

The configurations are slots (separate parts of the domain) holding a bar (4:1) and a box (1:1) of
equal area, so the right answer is known: the box belongs in the square slot, the bar in the long one.
Every gain is measured against a control, the same shrink-and-regrow relaxation without the move.
"""

from __future__ import annotations

import numpy as np
import pytest
from shapely.geometry import MultiPolygon, box

from mosaic2d import validate
from mosaic2d.engine import combinatorics
from mosaic2d.engine.matching import ShapeMatcher
from mosaic2d.engine.pipeline import Engine, EngineParams, pack
from mosaic2d.engine.placement import TileState
from mosaic2d.plane import PlaneDomain
from mosaic2d.tiles import make_tileset

BAR, BOX = 0, 1
TILES = make_tileset("bar-box", [("bar", np.array([[0, 0], [4, 0], [4, 1], [0, 1]], float)),
                                 ("box", np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float))])
#: a 4x1 slot and a 2x2 slot (permutation)
LONG_AND_SQUARE = PlaneDomain(MultiPolygon([box(0, 0, 4, 1), box(0, 3, 2, 5)]))
#: two 2x2 slots (replacement)
TWO_SQUARES = PlaneDomain(MultiPolygon([box(0, 0, 2, 2), box(3, 0, 5, 2)]))
#: three unit slots (hole filling)
THREE_UNITS = PlaneDomain(MultiPolygon([box(0, 0, 1, 1), box(1.5, 0, 2.5, 1), box(3, 0, 4, 1)]))


def state(shapes, centers, scales) -> TileState:
    n = len(shapes)
    return TileState(np.asarray(shapes), np.asarray(centers, dtype=float), np.zeros(n), np.asarray(scales, dtype=float))


def gain(engine: Engine, start: TileState, moved: TileState) -> float:
    """Coverage after the move and a shrink-and-regrow, minus the control's (the relaxation alone)."""
    validate(moved.to_layout(engine.domain, engine.tiles))
    return engine.coverage(engine.shrink_relax(moved)) - engine.coverage(engine.shrink_relax(start))


def test_permutation_makes_the_known_swap_and_gains():
    start = state([BOX, BAR], [[2, 0.5], [1, 4]], [0.9, 0.9])  # each in the other's slot
    engine = Engine(LONG_AND_SQUARE, TILES, 2, EngineParams())
    moved = combinatorics.permute(engine, start, ShapeMatcher(TILES))
    assert moved.shape.tolist() == [BAR, BOX]
    assert gain(engine, start, moved) > 0.2


def test_replacement_of_a_badly_fitting_shape_gains():
    start = state([BOX, BAR], [[1, 1], [4, 1]], [1.8, 0.9])  # the bar fits its square slot worst
    engine = Engine(TWO_SQUARES, TILES, 2, EngineParams())
    moved = combinatorics.replace(engine, start, ShapeMatcher(TILES), fraction=0.5)
    assert moved.shape.tolist() == [BOX, BOX]
    assert gain(engine, start, moved) > 0.2


def test_hole_filling_fills_the_hole_made_on_purpose():
    start = state([BOX, BOX], [[0.5, 0.5], [3.5, 0.5]], [0.9, 0.9])  # the middle slot left empty
    engine = Engine(THREE_UNITS, TILES, 3, EngineParams())
    moved = combinatorics.fill_holes(engine, start, ShapeMatcher(TILES), min_area=0.5)
    assert len(moved) == 3
    assert 1.5 < moved.centers[2, 0] < 2.5
    assert gain(engine, start, moved) > 0.2


def test_no_move_is_made_where_none_can_gain():
    right = state([BAR, BOX], [[2, 0.5], [1, 4]], [0.9, 0.9])
    engine = Engine(LONG_AND_SQUARE, TILES, 2, EngineParams())
    assert combinatorics.permute(engine, right, ShapeMatcher(TILES)).shape.tolist() == [BAR, BOX]
    full = state([BOX, BOX, BOX], [[0.5, 0.5], [2, 0.5], [3.5, 0.5]], [0.9, 0.9, 0.9])
    engine = Engine(THREE_UNITS, TILES, 3, EngineParams())
    assert len(combinatorics.fill_holes(engine, full, ShapeMatcher(TILES), min_area=0.5)) == 3


# Algorithm 1 runs the moves: pack() stage by stage on the same configurations (short phases, one round each).
QUICK = dict(iterations=3, relax_cycles=0, permute_rounds=1, replace_rounds=1)

def slots(layout) -> dict[str, str]:
    """Which shape is in which slot of :data:`LONG_AND_SQUARE` (the long one is below y = 1)."""
    return {("long" if t.center[1] < 2 else "square"): t.shape for t in layout.tiles}


def test_algorithm_1_permutes():
    for seed in range(4):
        before = pack(LONG_AND_SQUARE, TILES, n=2, seed=seed, stages="relax", **QUICK)
        if slots(before) == {"long": "box", "square": "bar"}:
            break
    else:
        pytest.fail("no seed of 0-3 starts with the shapes in the wrong slots")
    after = pack(LONG_AND_SQUARE, TILES, n=2, seed=seed, stages="relax,permute", **QUICK)
    assert slots(after) == {"long": "bar", "square": "box"}
    assert after.coverage > before.coverage + 0.2


def test_algorithm_1_replaces():
    before = pack(TWO_SQUARES, TILES, n=2, seed=0, stages="permute", **QUICK)
    assert sorted(t.shape for t in before.tiles) == ["bar", "box"]  # round robin: one of each
    after = pack(TWO_SQUARES, TILES, n=2, seed=0, stages="replace", **QUICK)
    assert [t.shape for t in after.tiles] == ["box", "box"]
    assert after.coverage > before.coverage + 0.2


def test_algorithm_1_fills_holes():
    before = pack(THREE_UNITS, TILES, n=2, seed=0, stages="replace", **QUICK)
    after = pack(THREE_UNITS, TILES, n=2, seed=0, stages="fill", **QUICK)
    assert len(before) == 2 and len(after) == 3
    assert after.coverage > before.coverage + 0.2


@pytest.mark.parametrize("stage", ["permute", "replace", "fill"])
def test_a_move_that_lowers_coverage_is_rolled_back(monkeypatch, stage):
    """Section 4's back-tracking: a move putting both shapes in the wrong slots is undone."""
    def wrong_slots(engine, s, *args, **options):
        return state([BOX, BAR], s.centers, np.full(2, 0.3))

    for name, function in (("permute", "permute"), ("replace", "replace"), ("fill", "fill_holes")):
        monkeypatch.setattr(combinatorics, function, wrong_slots if name == stage else lambda engine, s, *a, **k: s)
    engine = Engine(LONG_AND_SQUARE, TILES, 2, EngineParams(**QUICK))
    right = state([BAR, BOX], [[2, 0.5], [1, 4]], [0.9, 0.9])
    final, coverage = engine.synthesize(right, ("relax", "permute", "replace", "fill"))
    before = list(coverage.values())[list(coverage).index(stage) - 1]
    harmed = engine.coverage(engine.relax(wrong_slots(engine, final), barriers=(1.0,), iterations=3))
    assert harmed < before - 0.2  # the move does lower coverage ...
    assert final.shape.tolist() == [BAR, BOX] and coverage[stage] == before  # ... and is undone


def test_a_relaxation_cycle_that_lowers_coverage_is_rolled_back(monkeypatch):
    right = state([BAR, BOX], [[2, 0.5], [1, 4]], [0.9, 0.9])
    plain = Engine(LONG_AND_SQUARE, TILES, 2, EngineParams(iterations=3, relax_cycles=0)).synthesize(right, ("relax",))
    monkeypatch.setattr(Engine, "shrink_relax", lambda engine, s, name="": s.with_(scales=0.5 * s.scales))
    cycled = Engine(LONG_AND_SQUARE, TILES, 2, EngineParams(iterations=3, relax_cycles=2)).synthesize(right, ("relax",))
    assert cycled[1]["relax"] == plain[1]["relax"] > 0.5
    np.testing.assert_array_equal(cycled[0].scales, plain[0].scales)


def test_permutation_assigns_each_colour_class_over_its_own_tiles(monkeypatch):
    """Three long-and-square slot pairs, every shape in the wrong slot, one colour class per pair."""
    x = 7.0 * np.arange(3)
    domain = PlaneDomain(MultiPolygon([b for i in x for b in (box(i, 0, i + 4, 1), box(i + 1, 3, i + 3, 5))]))
    start = state([BOX, BAR] * 3, [c for i in x for c in ([i + 2, 0.5], [i + 2, 4])], [0.9] * 6)
    monkeypatch.setattr(combinatorics, "colour_classes", lambda pairs, n: [np.arange(k, k + 2) for k in range(0, n, 2)])
    moved = combinatorics.permute(Engine(domain, TILES, 6, EngineParams()), start, ShapeMatcher(TILES))
    assert moved.shape.tolist() == [BAR, BOX] * 3


def test_a_kept_change_that_overlaps_a_restored_tile_is_restored_too():
    """``_place``: tile 0's move cannot be made to fit (it lands on tile 2) and goes back to its old pose;
    tile 1's move fitted beside the moved tile 0 but overlaps its old pose, so it must go back as well."""
    from mosaic2d.engine.combinatorics import _place
    from mosaic2d.engine.pipeline import Engine, EngineParams
    from mosaic2d.engine.placement import TileState, invalid_tiles
    from mosaic2d.plane import rectangle
    from mosaic2d.tiles import make_tileset

    tiles = make_tileset("square", [("square", np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float))])
    domain = rectangle(7, 2)
    engine = Engine(domain, tiles, 3, EngineParams())
    state = TileState(np.zeros(3, dtype=int), np.array([[1.0, 1.0], [3.0, 1.0], [5.0, 1.0]]), np.zeros(3),
                      np.full(3, 0.8))
    placed = _place(engine, state, {0: (0, np.array([5.0, 1.0]), 0.0, 0.8), 1: (0, np.array([1.1, 1.0]), 0.0, 0.8)})
    assert not invalid_tiles(placed.polygons(domain, tiles), domain).any()
    np.testing.assert_array_equal(placed.centers, state.centers)
