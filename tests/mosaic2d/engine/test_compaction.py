"""Compaction (mosaic2d.engine.compaction): one tile more at a time, overlaps separated, only valid results kept."""

import numpy as np
import pytest
import shapely
from shapely.geometry import box

from mosaic2d import check_layout, rectangle
from mosaic2d.engine import Engine, EngineParams
from mosaic2d.engine import compaction
from mosaic2d.engine.placement import TileState
from mosaic2d.invariants import crowded_tiles
from mosaic2d.layout_check import check_document
from mosaic2d.io.layout_file import layout_to_dict
from mosaic2d.plane import from_mask, load_domain
from mosaic2d.realtiles.fixed_size import pack_real, size_problems
from mosaic2d.tilesets import convex, stones

#: A budget the ``tries`` cap always meets first, so results are reproducible.
AMPLE = 600.0


def loose(domain, tiles, spacing, scale=1.0, seed=0, **params):
    """An engine and a valid layout of real tiles of ``scale`` on a loose grid (colliding ones left out)."""
    minx, miny, maxx, maxy = domain.geometry.bounds
    xs, ys = np.meshgrid(np.arange(minx + spacing / 2, maxx, spacing), np.arange(miny + spacing / 2, maxy, spacing))
    centers = np.c_[xs.ravel(), ys.ravel()]
    rng = np.random.default_rng(seed)
    n = len(centers)
    state = TileState(rng.integers(0, len(tiles), n), centers, rng.uniform(-np.pi, np.pi, n), np.full(n, scale))
    engine = Engine(domain, tiles, n, EngineParams(**params))
    state = state.take(~engine.colliding(state))
    assert len(state) >= 8
    return engine, state


def run(engine, state, tries, seed=1, scale=1.0):
    left = np.full(len(engine.tiles), -1)
    return compaction.compact(engine, state, np.full(len(engine.tiles), scale), left, np.random.default_rng(seed),
                              AMPLE, tries=tries)


@pytest.fixture(scope="module")
def plane_case():
    engine, state = loose(rectangle(6, 6), convex(), 1.5)
    out, stats = run(engine, state, tries=6)
    return engine, state, out, stats


def test_compaction_adds_tiles_at_their_size_and_stays_valid(plane_case):
    engine, state, out, stats = plane_case
    assert stats.attempts == 6 and stats.inserted >= 4
    assert len(out) == len(state) + stats.inserted
    assert not engine.colliding(out).any()
    assert check_layout(out.to_layout(engine.domain, engine.tiles)).ok
    assert np.array_equal(out.scales, np.ones(len(out)))  # real tiles: never scaled
    assert engine.coverage(out) == pytest.approx(engine.coverage(state) + stats.inserted / engine.domain.area)


def test_some_insertions_need_the_neighbours_to_move(plane_case):
    engine, state, out, stats = plane_case
    moved = np.hypot(*(out.centers[:len(state)] - state.centers).T) > 1e-6
    assert moved.sum() >= 3


def test_an_overlapping_result_is_never_kept(plane_case, monkeypatch):
    engine, state, _, _ = plane_case
    on_a_tile = (state.centers[:1], np.ones(1))  # the new tile goes onto an old one ...
    monkeypatch.setattr(compaction, "holes", lambda *args: on_a_tile)
    monkeypatch.setattr(compaction.ChartTiles, "separate", lambda self, *args: True)  # ... and the search claims success
    out, stats = run(engine, state, tries=3)
    assert stats.attempts == 3 and stats.rejected == 3 and stats.inserted == 0
    assert len(out) == len(state) and not engine.colliding(out).any()


def test_same_seed_same_compaction(plane_case):
    engine, state, out, _ = plane_case
    again, _ = run(engine, state, tries=6)
    assert np.array_equal(again.centers, out.centers) and np.array_equal(again.angles, out.angles)


def test_compaction_in_a_mask_keeps_every_tile_inside():
    yy, xx = np.mgrid[:120, :120]
    domain = from_mask((xx - 60) ** 2 + (yy - 60) ** 2 < 55 ** 2, name="disk")
    engine, state = loose(domain, stones(), 16.0, scale=11.0)
    out, stats = run(engine, state, tries=5, scale=11.0)
    assert stats.inserted >= 2
    assert not engine.colliding(out).any()
    assert domain.check(out.to_layout(domain, engine.tiles)).ok


def test_compaction_keeps_the_gap():
    gap = 0.05
    engine, state = loose(rectangle(6, 6), convex(), 1.5, seed=1, min_gap=gap)
    out, stats = run(engine, state, tries=5)
    assert stats.inserted >= 2
    layout = out.to_layout(engine.domain, engine.tiles)
    assert not len(crowded_tiles(layout, gap)) and check_layout(layout).ok


def test_the_largest_hole_is_where_a_tile_is_missing():
    cells = [box(x, y, x + 0.9, y + 0.9) for x in range(5) for y in range(5) if (x, y) != (3, 1)]
    points, clearance = compaction.holes(box(0, 0, 5, 5), np.array(cells), 1.0)
    assert np.hypot(*(points[0] - (3.45, 1.45))) < 0.2 and clearance[0] > 0.4
    assert np.all(np.diff(clearance) <= 0)


def test_an_overlap_is_measured_across_its_thin_side():
    a, b = box(0, 0, 1, 1), box(0.9, 0.2, 1.9, 1.2)
    n, depth = compaction._across(np.array([a.intersection(b)]))
    assert depth[0] == pytest.approx(0.1) and abs(n[0] @ (1.0, 0.0)) == pytest.approx(1.0)


@pytest.fixture(scope="module")
def packed():
    domain, tiles = load_domain("rect:6x6"), convex()
    quick = {"stages": "relax", "iterations": 2, "relax_cycles": 1}
    off = pack_real(domain, tiles, seed=3, **quick)
    on = pack_real(domain, tiles, seed=3, compact=AMPLE, compact_tries=4, **quick)
    return off, on


def test_pack_real_with_compaction_covers_more_than_without(packed):
    off, on = packed
    done = on.stats["fixed_size"]["compaction"]
    assert off.stats["fixed_size"]["compaction"] is None
    assert done["coverage_before"] == pytest.approx(off.coverage)  # the same run up to the compaction
    assert done["inserted"] >= 1 and len(on) == len(off) + done["inserted"]
    assert on.coverage > off.coverage
    doc = layout_to_dict(on)
    assert check_document(doc).ok and size_problems(doc) == []
