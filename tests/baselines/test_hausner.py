"""Hausner 2001 baseline: rotated-Manhattan CVT gives square cells; tiles fit their cells."""

from __future__ import annotations

import json

import numpy as np
import pytest
import shapely

from baselines.hausner import (
    _squares,
    assign,
    hausner_cvt,
    hausner_mosaic,
    orientation_field,
    separate,
)
from mosaic2d.invariants import validate


def _cell_boxes(label, shape, n, angle):
    """Per cell: pixel count over its own-frame bounding-box area, and the box's aspect ratio."""
    ys, xs = np.divmod(np.arange(shape[0] * shape[1]), shape[1])
    u = np.cos(angle) * (xs + 0.5) + np.sin(angle) * (ys + 0.5)
    v = -np.sin(angle) * (xs + 0.5) + np.cos(angle) * (ys + 0.5)
    fill, aspect = [], []
    for i in range(n):
        m = label == i
        w, h = np.ptp(u[m]) + 1, np.ptp(v[m]) + 1
        fill.append(m.sum() / (w * h))
        aspect.append(max(w, h) / min(w, h))
    return np.array(fill), np.array(aspect)


def test_manhattan_cvt_converges_to_square_cells():
    usable = np.ones((48, 48), dtype=bool)
    sites, angles, label, _, _, stats = hausner_cvt(usable, np.zeros(usable.shape), 9, np.random.default_rng(1),
                                                    iterations=60)
    assert stats["converged"]
    fill, aspect = _cell_boxes(label, usable.shape, 9, 0.0)
    # squares fill their bounding box; Euclidean (hexagonal) cells would fill about 3/4 of it
    assert fill.min() > 0.85 and np.median(fill) > 0.95
    assert aspect.max() < 1.3


def test_metric_is_turned_with_the_site():
    usable = np.ones((41, 41), dtype=bool)
    label, dist = assign(np.array([[20.5, 20.5]]), np.array([np.pi / 6]), usable, 30)
    d = dist.reshape(41, 41)
    c, s = np.cos(np.pi / 6), np.sin(np.pi / 6)
    # a pixel along the site's own x axis and one along its diagonal: Chebyshev distances 6 and 6
    assert d[20 + round(6 * s), 20 + round(6 * c)] == pytest.approx(6.0, abs=0.5)
    diag = np.array([[c, -s], [s, c]]) @ np.array([6.0, 6.0])
    assert d[20 + round(diag[1]), 20 + round(diag[0])] == pytest.approx(6.0, abs=0.6)
    assert (label == 0).all()


def test_orientation_field_is_parallel_to_edges():
    edges = np.zeros((40, 40), dtype=bool)
    edges[:, 20] = True  # a vertical feature edge
    field = orientation_field(edges)
    assert np.allclose(field[5:35, 5:15], 0.0)  # gradient is horizontal: tiles square to the edge


def _tiny_image():
    img = np.zeros((60, 80, 3), dtype=np.uint8)
    img[:, :40] = (200, 40, 40)
    img[:, 40:] = (30, 60, 220)
    return img


def test_hausner_tiles_are_valid_coloured_and_avoid_edges():
    img = _tiny_image()
    edges = np.zeros(img.shape[:2], dtype=bool)
    edges[:, 40] = True
    a = hausner_mosaic(img, tile_size=6, seed=2, edges=edges, iterations=20)
    b = hausner_mosaic(img, tile_size=6, seed=2, edges=edges, iterations=20)
    validate(a)
    assert [t.polygon.tolist() for t in a.tiles] == [t.polygon.tolist() for t in b.tiles]
    assert len(a) > 0.9 * a.stats["sites"]
    assert all(t.scale <= 6 + 1e-9 for t in a.tiles)
    for t in a.tiles:
        xs = t.polygon[:, 0]
        assert xs.max() <= 40 or xs.min() >= 41  # no tile crosses the edge column [40, 41]
        assert t.color == ((200, 40, 40) if xs.max() <= 40 else (30, 60, 220))
    assert 0.35 < a.coverage < 0.75


def test_separate_shrinks_only_overlapping_squares_until_they_touch():
    sites = np.array([[0.0, 0.0], [3.0, 0.0], [20.0, 0.0], [20.0, 10.0]])
    angles = np.array([0.0, 0.0, 0.3, 0.0])
    half = separate(sites, angles, np.full(4, 2.0))
    # the first two overlap by 1 px along x: both shrink to half-side 1.5 and touch; the others keep 2
    assert half[:2] == pytest.approx([1.5, 1.5], abs=1e-5)
    assert half[:2].max() <= 1.5
    assert half[2:] == pytest.approx([2.0, 2.0])
    sq = _squares(sites, angles, half)
    assert shapely.area(shapely.intersection(sq[0], sq[1])) == 0.0


def test_tiles_shrink_only_where_full_size_tiles_would_collide():
    img = np.full((80, 80, 3), 120, dtype=np.uint8)
    a = hausner_mosaic(img, tile_size=6, seed=4, edges=np.zeros((80, 80), dtype=bool), iterations=60)
    validate(a)
    assert a.stats["dropped"] == 0
    centers = np.array([t.center for t in a.tiles])
    angles = np.array([t.angle for t in a.tiles])
    full = _squares(centers, angles, np.full(len(a), 3.0))
    tree = shapely.STRtree(full)
    i, j = tree.query(full, predicate="intersects")
    hit = np.zeros(len(a), dtype=bool)
    pair = (i != j) & (shapely.area(shapely.intersection(full[i], full[j])) > 0)
    hit[i[pair]] = True
    hit |= ~shapely.within(full, shapely.box(0, 0, 80, 80))
    sides = np.array([t.scale for t in a.tiles])
    # a tile keeps the user's size unless at that size it would overlap a neighbour or leave the image
    assert np.allclose(sides[~hit], 6.0)
    assert (sides[hit] < 6.0).all()
    assert (~hit).sum() > 10
    assert all(t.color == (120, 120, 120) for t in a.tiles)


def test_cli_classic_hausner(tmp_path):
    import cv2

    from cli.main import main

    src, out, js = tmp_path / "in.png", tmp_path / "out.png", tmp_path / "out.json"
    cv2.imwrite(str(src), _tiny_image()[..., ::-1])
    assert main(["classic", str(src), "--method", "hausner", "--tile-size", "6", "--quiet", "-o", str(out),
                 "--json", str(js)]) == 0
    assert out.stat().st_size > 0
    assert json.loads(js.read_text())["method"] == "hausner"
