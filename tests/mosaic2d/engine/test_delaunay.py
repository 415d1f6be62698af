import numpy as np
import pytest

from mosaic2d.engine.delaunay import _hilbert, _subdiv, delaunay


@pytest.mark.parametrize("bits", [1, 3, 5])
def test_the_insertion_order_walks_every_cell_once_each_step_to_a_neighbour(bits):
    """The Hilbert index is a bijection onto the cells, and consecutive cells share a side (a short walk)."""
    side = 1 << bits
    y, x = np.mgrid[0:side, 0:side]
    cells = np.c_[x.ravel(), y.ravel()].astype(float)  # a frame of ``side - 1``: one cell per unit
    d = _hilbert(cells, float(side - 1), bits)
    assert sorted(d) == list(range(side * side))
    path = cells[np.argsort(d)]
    assert np.all(np.abs(np.diff(path, axis=0)).sum(axis=1) == 1)


def test_the_triangles_do_not_depend_on_the_order_of_the_points():
    rng = np.random.default_rng(3)
    pts = rng.uniform(0, 1, (3000, 2))
    perm = rng.permutation(len(pts))
    tri, _ = delaunay(pts)
    tri2, _ = delaunay(pts[perm])
    assert {tuple(t) for t in np.sort(tri, 1)} == {tuple(t) for t in np.sort(perm[tri2], 1)}


def test_delaunay_matches_qhull_and_falls_back_on_float32_duplicates():
    from scipy.spatial import Delaunay

    rng = np.random.default_rng(0)
    t = np.linspace(0, 2 * np.pi, 300, endpoint=False)
    pts = np.r_[np.c_[np.cos(t), np.sin(t)], rng.uniform(-0.6, 0.6, (1500, 2))]
    tri, nb = _subdiv(pts)  # the fast path is taken on this input
    ref = Delaunay(pts)
    assert {tuple(x) for x in np.sort(tri, 1)} == {tuple(x) for x in np.sort(ref.simplices, 1)}
    # neighbours: the triangle across the edge opposite vertex k shares that edge
    for i in range(0, len(tri), 37):
        for k in range(3):
            j = nb[i, k]
            if j >= 0:
                assert j != i and {tri[i, (k + 1) % 3], tri[i, (k + 2) % 3]} <= set(tri[j])
    assert (nb >= 0).sum() == (ref.neighbors >= 0).sum()
    # two points equal in float32 but not in float64: Qhull takes over and every point is kept
    dup = np.r_[pts, pts[:1] + 1e-12]
    assert _subdiv(dup) is None
    tri2, _ = delaunay(dup)
    assert len(np.unique(tri2)) == len(dup)


def test_delaunay_keeps_the_fast_path_along_nearly_collinear_hull_samples():
    """A flat arc on the hull (radius 100 extents): Qhull's triangles but the arc's slivers, none new."""
    from scipy.spatial import Delaunay

    rng = np.random.default_rng(0)
    x = np.linspace(0, 1, 40)
    arc = np.c_[x, 1 - (x - 0.5) ** 2 / 200]
    pts = np.r_[rng.uniform(0, 1, (800, 2)) * [1, 0.98], arc]
    result = _subdiv(pts)
    assert result is not None  # Subdiv2D's own far vertices lose these slivers; its corners keep the check exact
    tri, nb = result
    fast, ref = ({tuple(t) for t in np.sort(s, 1)} for s in (tri, Delaunay(pts).simplices))
    assert fast <= ref
    a, b, c = (pts[list(t)] for t in zip(*sorted(ref - fast)))
    u, v = b - a, c - a
    twice_area = np.abs(u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0])
    radius = np.prod([np.linalg.norm(p - q, axis=1) for p, q in ((a, b), (b, c), (c, a))], axis=0) / (2 * twice_area)
    assert 0 < len(radius) < 10 and np.all(radius > 1.0)  # slivers along the hull alone, circumcircles far beyond it
    for i in range(len(tri)):
        for k in range(3):
            j = nb[i, k]
            if j >= 0:
                assert {tri[i, (k + 1) % 3], tri[i, (k + 2) % 3]} <= set(tri[j])
