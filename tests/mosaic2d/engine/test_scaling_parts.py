"""The pieces that make the engine scale: stage timer, blocked permutation, colouring, control runs."""

import time

import numpy as np
import pytest
from scipy.optimize import linear_sum_assignment

from mosaic2d.engine.combinatorics import assign, colour_classes, spatial_blocks
from mosaic2d.timing import StageTimer, peak_memory_mb


def test_stage_timer_charges_nested_time_to_the_innermost_stage():
    timer = StageTimer()
    with timer("outer"):
        time.sleep(0.02)
        with timer("inner"):
            time.sleep(0.03)
    rep = timer.report()
    assert rep["inner"]["seconds"] == pytest.approx(0.03, abs=0.015)
    assert rep["outer"]["seconds"] == pytest.approx(0.02, abs=0.015)
    assert rep["outer"]["inclusive"] == pytest.approx(rep["outer"]["seconds"] + rep["inner"]["seconds"], abs=2e-3)
    assert rep["inner"]["calls"] == 1
    assert peak_memory_mb() > 10


def test_spatial_blocks_are_bounded_disjoint_and_local():
    rng = np.random.default_rng(1)
    pts = rng.uniform(0, 10, (1000, 2))
    blocks = spatial_blocks(pts, 64)
    assert all(len(b) <= 64 for b in blocks)
    assert np.array_equal(np.sort(np.concatenate(blocks)), np.arange(1000))
    # local: a block spans far less than the whole set
    assert max(np.ptp(pts[b], axis=0).max() for b in blocks) < 4.0
    assert len(spatial_blocks(pts, 0)) == 1


class _TableMatcher:
    """A matcher whose score of meta object s in region r is a fixed table entry."""

    def __init__(self, table):
        self.table = table
        self.calls = 0

    def scores(self, region, candidates):
        self.calls += 1
        cand = np.asarray(candidates)
        return self.table[region, cand], 0.1 * cand


def test_assign_scores_distinct_shapes_once_and_is_the_optimal_assignment():
    rng = np.random.default_rng(2)
    table = rng.uniform(size=(12, 5))
    shapes = rng.integers(0, 5, 12)
    matcher = _TableMatcher(table)
    cols, angle = assign(matcher, np.arange(12), shapes)
    assert matcher.calls == 12
    cost = table[:, shapes]
    r, c = linear_sum_assignment(cost)
    assert cost[np.arange(12), cols].sum() == pytest.approx(cost[r, c].sum())
    assert np.array_equal(np.sort(cols), np.arange(12))
    np.testing.assert_allclose(angle, 0.1 * shapes[cols])


def test_colour_classes_have_no_adjacent_members():
    rng = np.random.default_rng(3)
    pairs = rng.integers(0, 200, (600, 2))
    pairs = pairs[pairs[:, 0] != pairs[:, 1]]
    classes = colour_classes(pairs, 200)
    colour = np.full(200, -1)
    for c, members in enumerate(classes):
        colour[members] = c
    assert (colour >= 0).all()
    assert not (colour[pairs[:, 0]] == colour[pairs[:, 1]]).any()
    assert len(classes) <= np.bincount(pairs.ravel(), minlength=200).max() + 1


def test_control_relaxations_are_reported_and_change_nothing():
    from mosaic2d.engine.pipeline import pack
    from mosaic2d.plane import rectangle
    from mosaic2d.tilesets import convex

    kw = dict(n=40, seed=3, barriers=(0.5, 1.0), iterations=2, relax_cycles=0, permute_rounds=2, replace_rounds=1)
    plain = pack(rectangle(7, 6), convex(15, seed=1), **kw)
    checked = pack(rectangle(7, 6), convex(15, seed=1), control=True, **kw)
    assert [t.polygon.tolist() for t in plain.tiles] == [t.polygon.tolist() for t in checked.tiles]
    control = checked.stats["control_coverage"]
    assert set(control) == {"permute", "replace", "fill"}
    assert all(0 < v < 1 for v in control.values())
    # each control starts where its stage started and can only gain (same rollback rule); relaxing does gain
    cov = checked.stats["coverage"]
    assert control["permute"] >= cov["relax"] and control["replace"] >= cov["permute"]
    assert control["permute"] > cov["relax"] or control["replace"] > cov["permute"]
    timing = checked.stats["timing"]
    assert {"partition", "containment", "verification", "combinatorics", "step", "control"} <= set(timing)
    assert "control" not in plain.stats["timing"] and plain.stats["control_coverage"] == {}
