"""Outlines of triangle sets traced along their boundary edges equal the union of their triangles."""

import numpy as np
import pytest
import shapely
from scipy.spatial import Delaunay

from mosaic2d.engine.outline import triangle_set_outlines


def _union(points, triangles, keys, count):
    tile, t = np.divmod(keys, len(triangles))
    polys = shapely.polygons(points[triangles[t]])
    return [shapely.union_all(polys[tile == s]) if (tile == s).any() else shapely.Polygon() for s in range(count)]


@pytest.mark.parametrize("seed", range(4))
def test_random_triangle_sets_of_a_grid_trace_as_their_union(seed):
    """Most triangles of a grid at random, in two sets (left and right): pinched parts, holes inside and holes
    touching the shell at a vertex. Every outline is valid and equals the union of its triangles."""
    rng = np.random.default_rng(seed)
    x, y = np.meshgrid(np.arange(12.0), np.arange(12.0))
    points = np.c_[x.ravel(), y.ravel()] + rng.uniform(-0.2, 0.2, (144, 2))
    dt = Delaunay(points)
    T = len(dt.simplices)
    member = np.flatnonzero(rng.random(T) < 0.8)
    side = (points[dt.simplices[member]].mean(axis=1)[:, 0] > 5.5).astype(int)
    keys = np.sort(side * T + member)
    got = triangle_set_outlines(dt.simplices, dt.neighbors, points, keys, 2)
    assert shapely.is_valid(got).all()
    assert all(shapely.equals(g, w) for g, w in zip(got, _union(points, dt.simplices, keys, 2)))
    assert sum(len(p.interiors) for g in got for p in shapely.get_parts(g)) > 0  # holes occurred


def test_a_hole_touching_the_shell_at_a_vertex_is_a_hole():
    """A grid less one triangle that has a hull vertex but no hull edge: the walk passes that vertex twice
    and is cut there into a shell and a hole, not left as one self-touching (invalid) ring."""
    rng = np.random.default_rng(1)
    x, y = np.meshgrid(np.arange(4.0), np.arange(4.0))
    points = np.c_[x.ravel(), y.ravel()] + rng.uniform(-0.05, 0.05, (16, 2))
    dt = Delaunay(points)
    hull = np.unique(dt.convex_hull)
    inner = [t for t, tri in enumerate(dt.simplices) if np.isin(tri, hull).sum() == 1 and (dt.neighbors[t] >= 0).all()]
    keep = np.setdiff1d(np.arange(len(dt.simplices)), inner[:1])
    got = triangle_set_outlines(dt.simplices, dt.neighbors, points, keep, 1)[0]
    assert shapely.is_valid(got) and got.geom_type == "Polygon" and len(got.interiors) == 1
    assert shapely.equals(got, _union(points, dt.simplices, keep, 1)[0])


def test_empty_sets_are_empty_polygons():
    dt = Delaunay(np.array([[0, 0], [1, 0], [0, 1], [1, 1]], dtype=float))
    got = triangle_set_outlines(dt.simplices, dt.neighbors, dt.points, np.array([2 * len(dt.simplices)]), 3)
    assert got[0].is_empty and got[1].is_empty and got[2].area == pytest.approx(0.5)


def test_triangles_wound_either_way_and_inconsistent_neighbours_still_give_the_union():
    """Half the triangles reversed (a sliver's float32 sign), and a neighbour table with a wrong entry
    (a walk that cannot close: that set falls back to the union of its triangles)."""
    rng = np.random.default_rng(3)
    points = rng.uniform(0, 10, (60, 2))
    dt = Delaunay(points)
    tri, nb = dt.simplices.copy(), dt.neighbors.copy()
    flip = rng.random(len(tri)) < 0.5
    tri[flip, 1], tri[flip, 2] = tri[flip, 2], tri[flip, 1].copy()
    nb[flip, 1], nb[flip, 2] = nb[flip, 2], nb[flip, 1].copy()
    keys = np.arange(len(tri))
    want = _union(points, dt.simplices, keys, 1)[0]
    assert shapely.equals(triangle_set_outlines(tri, nb, points, keys, 1)[0], want)
    inner = np.flatnonzero((nb >= 0).all(axis=1))
    broken = nb.copy()
    broken[inner[0], 0] = inner[1] if broken[inner[0], 0] != inner[1] else inner[2]
    got = triangle_set_outlines(tri, broken, points, keys, 1)[0]
    assert shapely.is_valid(got) and shapely.equals(got, want)
