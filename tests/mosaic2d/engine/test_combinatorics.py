import numpy as np
import pytest
import shapely
from shapely.geometry import Polygon, box

from mosaic2d.engine.combinatorics import assign, colour_classes, uncovered_holes
from mosaic2d.engine.matching import ShapeMatcher, symmetric_difference_score
from mosaic2d.engine.pipeline import pack
from mosaic2d.geometry import similarity
from mosaic2d.plane import rectangle
from mosaic2d.tilesets import convex, letters

TILES = letters("LOTVX")


def test_matcher_recovers_shape_and_rotation():
    matcher = ShapeMatcher(TILES)
    for k, tile in enumerate(TILES):
        region = Polygon(similarity(tile.vertices, 2.5, 0.7 + k, (3.0, -1.0)))
        score, angle = matcher.scores(region)
        assert int(np.argmin(score)) == k
        best = Polygon(similarity(tile.vertices, 2.5, angle[k], (3.0, -1.0)))
        assert symmetric_difference_score(region, best) < 0.12  # within the 5.6-degree search step


def test_assignment_finds_the_known_best_permutation():
    matcher = ShapeMatcher(TILES)
    truth = np.array([3, 0, 4, 1, 2])  # region r is a copy of meta object truth[r]
    regions = [Polygon(similarity(TILES[t].vertices, 1.5, 0.3 * r, (5.0 * r, 0.0))) for r, t in enumerate(truth)]
    shapes = np.arange(5)  # the current occupants, in the wrong order
    cols, _ = assign(matcher, regions, shapes)
    np.testing.assert_array_equal(shapes[cols], truth)


def test_colour_classes_have_no_adjacent_members():
    rng = np.random.default_rng(0)
    pairs = np.unique(np.sort(rng.integers(0, 40, (120, 2)), axis=1), axis=0)
    pairs = pairs[pairs[:, 0] != pairs[:, 1]]
    classes = colour_classes(pairs, 40)
    colour = np.empty(40, dtype=int)
    for c, members in enumerate(classes):
        colour[members] = c
    assert sorted(np.concatenate(classes).tolist()) == list(range(40))
    assert np.all(colour[pairs[:, 0]] != colour[pairs[:, 1]])


def test_uncovered_holes_on_a_known_configuration():
    # a 3x3 block of unit squares with the middle one missing, and 0.02-wide grout between them
    squares = [box(x + 0.01, y + 0.01, x + 0.99, y + 0.99) for x in range(3) for y in range(3) if (x, y) != (1, 1)]
    holes = uncovered_holes(box(0, 0, 3, 3), squares, opening=0.1, min_area=0.5)
    assert len(holes) == 1
    assert holes[0].area == pytest.approx(1.0, abs=0.08)
    assert holes[0].contains(shapely.Point(1.5, 1.5))


def test_hole_region_of_a_tile_is_the_vacancy_around_it():
    from mosaic2d.engine.partition import BARRIER, chordal_axis
    from mosaic2d.geometry import resample_ring

    # tile 0 (small, centre) inside a ring of 8 squares
    cells = [(x, y) for x in range(3) for y in range(3) if (x, y) != (1, 1)]
    rings = [resample_ring(np.array([[0.4, 0.4], [0.6, 0.4], [0.6, 0.6], [0.4, 0.6]]) + 1, 24)]
    rings += [resample_ring(np.array([[x + .05, y + .05], [x + .95, y + .05], [x + .95, y + .95], [x + .05, y + .95]]), 40)
              for x, y in cells]
    pts = np.vstack(rings)
    lab = np.concatenate([np.full(len(r), i) for i, r in enumerate(rings)])
    border = resample_ring(np.array([[0, 0], [3, 0], [3, 3], [0, 3]], dtype=float), 240)
    axis = chordal_axis(np.vstack([pts, border]), np.concatenate([lab, np.full(len(border), BARRIER)]))
    region = axis.hole_regions(9)[0]
    # the vacancy is the middle cell between the surrounding squares' inner sides
    assert region.contains(shapely.Polygon(rings[0]))
    assert region.area == pytest.approx(1.0, rel=0.25)
    assert box(0.9, 0.9, 2.1, 2.1).covers(region)


def test_each_stage_never_lowers_coverage():
    layout = pack(rectangle(6, 6), convex(30, seed=4), n=36, seed=2, iterations=3)
    cov = layout.stats["coverage"]
    assert list(cov) == ["relax", "permute", "replace", "fill", "grow"]
    values = list(cov.values())
    assert all(b >= a for a, b in zip(values, values[1:]))
    assert layout.coverage == pytest.approx(values[-1], abs=1e-9)
