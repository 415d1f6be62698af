"""Approximate chordal axis transform partition (Hu et al. 2016, section 5.2).

Dense boundary samples of every tile (and barrier samples of the domain
boundary, section 5.3) are Delaunay-triangulated. An edge joining samples of
two different labels is *external*, otherwise *internal*; a triangle with
three external edges is a *junction* triangle, with two an *external*
triangle, with none an *internal* triangle (Fig. 2). The chordal axis joins
the midpoints of the two external edges of every external triangle, and the
midpoints of the edges of every junction triangle to its centroid. These
chords bound one cell per label: the cell of tile ``i`` is the union of the
triangle pieces on its side of the chords. Barrier samples (section 5.3)
bound no cell: next to them a tile's cell reaches most of the way to the
barrier (:data:`BARRIER_SHARE`, not in the paper). With label weights (the
tiles' desired sizes) the split between two tiles follows their ratio, not
the midpoint (:func:`chordal_axis`, not in the paper either).
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np
import shapely
from numba import njit

from .delaunay import delaunay
from .outline import triangle_set_outlines

#: Label of barrier samples (domain boundary, features).
BARRIER = -1
#: Share of an edge between a tile sample and a barrier sample that the chordal axis gives the tile: its chord
#: point is this far along the edge from the tile's end (a junction's centre moves toward the barrier sample
#: alike). Section 5.3 takes the midpoints (0.5) and notes that the barrier samples' regions are "sufficiently
#: small when tiles are packed tightly near the boundary"; with 0.95 a tile's cell reaches nearly to the
#: barrier, so it grows against it sooner. Measured (seed 1, one change): Starry Night with 1,500 stones at
#: 800 x 634, soft barriers at 0.125, 83.36 -> 83.84%, barriers off 85.77 -> 86.06%; convex-400 in the square,
#: seeds 1-3, 88.14 -> 88.26% (mean); open meshes with 500 stones: face mask 78.81 -> 80.61%, plane with holes
#: 71.75 -> 74.74%.
BARRIER_SHARE = 0.95

_EDGES = np.array([[0, 1], [1, 2], [2, 0]])


@dataclass(frozen=True)
class ChordalAxis:
    """The chordal axis of labelled samples, as directed cell-boundary segments.

    Attributes
    ----------
    points : (N, 2) float
        The triangulated samples.
    labels : (N,) int
        Tile index of each sample, or :data:`BARRIER`.
    triangles : (T, 3) int
        Delaunay triangles (vertex indices).
    neighbors : (T, 3) int
        Triangle across the edge opposite each vertex (``-1`` on the hull).
    start, end : (K, 2) float
        Chord segments. Each chord appears once per side, directed so that
        the cell of ``label`` lies on its left (``cross(end - start, p - start) > 0``).
    label : (K,) int
        The cell each directed segment bounds.
    near : (K, 2) int
        The samples of ``label`` in the triangle the segment comes from
        (``-1`` where there is only one): the samples whose Voronoi regions
        the segment meets, i.e. the paper's ``E_i`` sets read off the
        triangulation (section 5.4).
    weights : (L,) float or None
        The label weights the chords were placed by (:func:`chordal_axis`).
    """

    points: np.ndarray
    labels: np.ndarray
    triangles: np.ndarray
    neighbors: np.ndarray
    start: np.ndarray
    end: np.ndarray
    label: np.ndarray
    near: np.ndarray
    weights: np.ndarray | None = None

    def edges(self) -> np.ndarray:
        """Unique Delaunay edges, ``(E, 2)`` int: each from the triangle of lower index beside it."""
        t = np.arange(len(self.triangles))[:, None]
        once = (self.neighbors < 0) | (self.neighbors > t)  # edge k is opposite vertex k
        tri = np.asarray(self.triangles, dtype=np.int64)
        return np.stack([np.roll(tri, -1, axis=1)[once], np.roll(tri, -2, axis=1)[once]], axis=1)

    def adjacency(self) -> np.ndarray:
        """Pairs ``(i, j)``, ``i < j``, of tiles joined by a Delaunay edge (section 6.1)."""
        e = self.labels[self.edges()]
        e = np.sort(e[(e[:, 0] != e[:, 1]) & (e >= 0).all(axis=1)], axis=1).astype(np.int64)
        span = int(self.labels.max(initial=0)) + 1
        key = np.unique(e[:, 0] * span + e[:, 1])
        return np.c_[key // span, key % span]

    def hole_regions(self, count: int, short: float = 0.1, group: np.ndarray | None = None) -> np.ndarray:
        """The vacancy each tile would leave, ``(count,)`` polygons (section 6.1, Fig. 4a).

        Region growing over the Delaunay triangles: start from the triangles
        inside tile ``i`` (all three vertices on it) and add the triangle
        across every region-boundary edge, until each boundary edge either
        reaches other tiles (both end points on other tiles or barriers) or
        is shorter than ``short`` times the average edge length. Where the
        samples come in separate ``group`` s (charts triangulated together),
        the average is over the edges within a group.
        """
        tri, lab = self.triangles, self.labels
        e = self.edges()
        if group is not None:
            e = e[group[e[:, 0]] == group[e[:, 1]]]
        limit = short * float(np.linalg.norm(self.points[e[:, 0]] - self.points[e[:, 1]], axis=1).mean())
        region = _grow_regions(np.asarray(tri, dtype=np.int64), np.asarray(self.neighbors, dtype=np.int64),
                               np.asarray(lab, dtype=np.int64), np.asarray(self.points, dtype=np.float64), limit,
                               count)
        return triangle_set_outlines(tri, self.neighbors, self.points, region, count)

    def cells(self, count: int) -> np.ndarray:
        """Cell polygon of every label ``0..count-1``, ``(count,)`` object array.

        Built as the union of each label's triangle pieces (internal triangles
        whole, external triangles split by their chord, junction triangles
        split at the centroid). Used for checks and pictures; the engine
        works on the directed segments directly.
        """
        pieces, owner = _pieces(self.points, self.labels, self.triangles, _weights(self.labels, self.weights))
        keep = owner >= 0
        return _group_union(pieces[keep], owner[keep], count)


@njit(cache=True)
def _grow_regions(tri, neighbors, lab, points, limit, count):
    """Region growing of :meth:`ChordalAxis.hole_regions` by breadth-first search; ``tile * T + triangle`` keys, sorted."""
    T = len(tri)
    seeds = np.zeros(count + 1, dtype=np.int64)
    for t in range(T):
        a = lab[tri[t, 0]]
        if a >= 0 and a < count and a == lab[tri[t, 1]] and a == lab[tri[t, 2]]:
            seeds[a + 1] += 1
    for i in range(count):
        seeds[i + 1] += seeds[i]
    first = np.zeros(T, dtype=np.int64)
    cursor = seeds[:-1].copy()
    for t in range(T):
        a = lab[tri[t, 0]]
        if a >= 0 and a < count and a == lab[tri[t, 1]] and a == lab[tri[t, 2]]:
            first[cursor[a]] = t
            cursor[a] += 1
    stamp = np.full(T, -1, dtype=np.int64)
    out = np.empty(max(4 * T, 16), dtype=np.int64)
    size = 0
    queue = np.empty(T, dtype=np.int64)
    for tile in range(count):
        head = tail = 0
        for j in range(seeds[tile], seeds[tile + 1]):
            t = first[j]
            stamp[t] = tile
            queue[tail] = t
            tail += 1
        while head < tail:
            t = queue[head]
            head += 1
            if size == len(out):
                out = np.concatenate((out, np.empty(len(out), dtype=np.int64)))
            out[size] = tile * T + t
            size += 1
            for k in range(3):
                across = neighbors[t, k]
                if across < 0 or stamp[across] == tile:
                    continue
                a, b = tri[t, (k + 1) % 3], tri[t, (k + 2) % 3]
                if lab[a] != tile and lab[b] != tile:  # the edge reaches other tiles
                    continue
                dx, dy = points[a, 0] - points[b, 0], points[a, 1] - points[b, 1]
                if np.sqrt(dx * dx + dy * dy) < limit:  # a short edge closes the region
                    continue
                stamp[across] = tile
                queue[tail] = across
                tail += 1
    return np.sort(out[:size])


def _group_union(polys: np.ndarray, group: np.ndarray, count: int) -> np.ndarray:
    """Union of ``polys`` per group ``0..count-1``; empty polygon for empty groups."""
    out = np.empty(count, dtype=object)
    order = np.argsort(group, kind="stable")
    bounds = np.searchsorted(group[order], np.arange(count + 1))
    for i in range(count):
        part = polys[order[bounds[i]:bounds[i + 1]]]
        out[i] = shapely.union_all(part) if len(part) else shapely.Polygon()
    return out


def chordal_axis(points: np.ndarray, labels: np.ndarray, weights: np.ndarray | None = None) -> ChordalAxis:
    """Chordal axis transform of labelled boundary samples.

    Parameters
    ----------
    points : (N, 2) float
        Samples along tile boundaries and barriers (no duplicates).
    labels : (N,) int
        Tile index per sample (``>= 0``) or :data:`BARRIER`.
    weights : (L,) float, optional
        A positive weight per label, e.g. the tiles' desired sizes. On an
        edge between samples of tiles ``i`` and ``j`` the chord point lies
        ``w_i / (w_i + w_j)`` of the way from ``i`` (the midpoint where they
        are equal, and everywhere without weights), and a junction's centre
        is its corners' mean weighted by ``1 / w``, so a tile meant to be
        larger gets the larger share of the gap around it. Not in the paper,
        whose midway split lets small neighbours hold back a large tile in
        a varying size field (a power diagram's idea, on the chordal axis).
    """
    points = np.asarray(points, dtype=np.float64)
    labels = np.asarray(labels)
    tri, neighbors = delaunay(points)
    start, end, label, near = _chords(np.ascontiguousarray(points), np.asarray(labels, dtype=np.int64),
                                      np.ascontiguousarray(tri, dtype=np.int64), BARRIER_SHARE,
                                      _weights(labels, weights))
    return ChordalAxis(points, labels, tri, neighbors, start, end, label, near, weights)


def _weights(labels: np.ndarray, weights: np.ndarray | None) -> np.ndarray:
    """The label weights as float64, all ones where none are given."""
    if weights is None:
        return np.ones(int(np.max(labels, initial=0)) + 1)
    return np.ascontiguousarray(weights, dtype=np.float64)


#: Groups of point sets (charts side by side) triangulated at once, each its own Delaunay, in threads (OpenCV's
#: insertion and the compiled kernels release the GIL). A fixed count, so that a layout is the same on every machine.
BATCHES = 2


def chordal_axis_of_sets(point_sets: list[np.ndarray], label_sets: list[np.ndarray],
                         batches: int = BATCHES, weights: np.ndarray | None = None) -> ChordalAxis:
    """:func:`chordal_axis` of point sets lying apart (charts side by side), in ``batches`` threads, joined.

    The sets are cut into ``batches`` runs of consecutive sets of about as
    many points each; each run is triangulated on its own, and the results
    are joined in set order (the points as :func:`numpy.vstack` of the sets).
    Only the triangles that would bridge two runs are missing, far outside
    every set and met only by the samples on a set's hull (the support
    tiles around a chart's own tiles). One set is triangulated whole.
    ``weights``: :func:`chordal_axis`'s, indexed by the labels of all sets.
    """
    sizes = np.array([len(p) for p in point_sets])
    total = int(sizes.sum())
    cuts = np.searchsorted(np.cumsum(sizes), total * np.arange(1, batches) / batches) + 1  # a run ends at its target
    cuts = np.unique(np.clip(np.concatenate([[0], cuts, [len(point_sets)]]), 0, len(point_sets)))
    runs = [(np.vstack(point_sets[a:b]), np.concatenate(label_sets[a:b])) for a, b in zip(cuts[:-1], cuts[1:])]
    if len(runs) == 1:
        return chordal_axis(*runs[0], weights)
    with ThreadPoolExecutor(len(runs)) as pool:
        axes = list(pool.map(lambda run: chordal_axis(*run, weights), runs))
    point = _offsets([len(a.points) for a in axes])  # each run's indices into the joined points ...
    triangle = _offsets([len(a.triangles) for a in axes])  # ... and triangles
    return ChordalAxis(np.vstack([a.points for a in axes]), np.concatenate([a.labels for a in axes]),
                       np.vstack([p(a.triangles) for a, p in zip(axes, point)]),
                       np.vstack([t(a.neighbors) for a, t in zip(axes, triangle)]),
                       np.vstack([a.start for a in axes]), np.vstack([a.end for a in axes]),
                       np.concatenate([a.label for a in axes]), np.vstack([p(a.near) for a, p in zip(axes, point)]),
                       weights)


def _offsets(counts: list[int]) -> list:
    """Per block of ``counts`` rows, a function shifting its non-negative indices by the rows before it (-1 stays)."""
    first = np.cumsum([0] + list(counts))[:-1]
    return [lambda x, f=int(f): np.where(x >= 0, x + f, x) for f in first]


@njit(cache=True, nogil=True)
def _chords(points, labels, tri, share, weights):
    """The directed chord segments of :func:`chordal_axis`: ``start, end (K, 2)``, ``label (K,)``, ``near (K, 2)``.

    External triangles (one internal edge, joining two samples of label A;
    the odd vertex of label B) give the chord joining the midpoints of their
    two external edges; junction triangles give the three segments from
    their centroid to their edge midpoints. On an edge with a barrier
    sample the point is ``share`` of the way from the tile's end
    (:func:`_edge_point`), and a junction's centre moves toward its barrier
    sample alike (:func:`_centre`); between tiles of unequal ``weights``
    both follow the weights (:func:`chordal_axis`). Every chord is emitted once per
    side, directed with its cell on the left, in blocks: the external
    triangles' A sides, their B sides, then per junction edge ``k`` the
    sides of vertex ``k`` and of vertex ``k + 1``; segments of barrier cells
    are left out.
    """
    T = len(tri)
    kind = np.zeros(T, dtype=np.int64)  # number of external edges
    n_ext = 0
    n_junction = 0
    for t in range(T):
        la, lb, lc = labels[tri[t, 0]], labels[tri[t, 1]], labels[tri[t, 2]]
        kind[t] = (la != lb) + (lb != lc) + (lc != la)
        if kind[t] == 2:
            n_ext += 1
        elif kind[t] == 3:
            n_junction += 1
    K = 2 * n_ext + 6 * n_junction
    start = np.empty((K, 2))
    end = np.empty((K, 2))
    label = np.empty(K, dtype=np.int64)
    near = np.full((K, 2), -1, dtype=np.int64)
    e = 0
    j = 0
    for t in range(T):
        if kind[t] == 2:
            k0 = 0  # the internal edge k0 joins vertices k0 and k0 + 1
            while labels[tri[t, k0]] != labels[tri[t, (k0 + 1) % 3]]:
                k0 += 1
            va, vc, vb = tri[t, k0], tri[t, (k0 + 1) % 3], tri[t, (k0 + 2) % 3]
            # m1: the point of edge k0 + 1 (vc, vb), m2: of edge k0 + 2 (vb, va)
            m1x, m1y = _edge_point(points, labels, vc, vb, share, weights)
            m2x, m2y = _edge_point(points, labels, vb, va, share, weights)
            _emit(start, end, label, near, e, n_ext, m1x, m1y, m2x, m2y, points[va, 0], points[va, 1],
                  labels[va], labels[vb], va, vc, vb, -1)
            e += 1
        elif kind[t] == 3:
            gx, gy = _centre(points, labels, tri[t], share, weights)
            for k in range(3):
                vi, vj = tri[t, k], tri[t, (k + 1) % 3]
                mx, my = _edge_point(points, labels, vi, vj, share, weights)
                _emit(start, end, label, near, 2 * n_ext + 2 * k * n_junction + j, n_junction, gx, gy, mx, my,
                      points[vi, 0], points[vi, 1], labels[vi], labels[vj], vi, -1, vj, -1)
            j += 1
    keep = label >= 0
    return start[keep], end[keep], label[keep], near[keep]


@njit(cache=True, nogil=True)
def _edge_point(points, labels, i, j, share, weights):
    """The chord's point on edge ``i``-``j``.

    Between two tiles, ``w_i / (w_i + w_j)`` of the way from ``i`` (the
    midpoint where the weights are equal); else ``share`` of the way from
    the tile's end to the barrier's.
    """
    if labels[i] >= 0 and labels[j] >= 0:
        wi, wj = weights[labels[i]], weights[labels[j]]
        if wi == wj:
            return 0.5 * (points[i, 0] + points[j, 0]), 0.5 * (points[i, 1] + points[j, 1])
        f = wi / (wi + wj)
        return points[i, 0] + f * (points[j, 0] - points[i, 0]), points[i, 1] + f * (points[j, 1] - points[i, 1])
    if labels[i] < 0:
        i, j = j, i  # from the tile's end
    return points[i, 0] + share * (points[j, 0] - points[i, 0]), points[i, 1] + share * (points[j, 1] - points[i, 1])


@njit(cache=True, nogil=True)
def _centre(points, labels, corners, share, weights):
    """A junction triangle's centre.

    Its centroid, moved toward its barrier sample as :func:`_edge_point`
    does; between three tiles of unequal weights, their corners' mean
    weighted by ``1 / w`` (on each edge it would give the edge's point).
    """
    a, b, c = labels[corners[0]], labels[corners[1]], labels[corners[2]]
    if a >= 0 and b >= 0 and c >= 0 and not (weights[a] == weights[b] and weights[b] == weights[c]):
        ia, ib, ic = 1.0 / weights[a], 1.0 / weights[b], 1.0 / weights[c]
        total = ia + ib + ic
        return ((points[corners[0], 0] * ia + points[corners[1], 0] * ib + points[corners[2], 0] * ic) / total,
                (points[corners[0], 1] * ia + points[corners[1], 1] * ib + points[corners[2], 1] * ic) / total)
    gx = (points[corners[0], 0] + points[corners[1], 0] + points[corners[2], 0]) / 3.0
    gy = (points[corners[0], 1] + points[corners[1], 1] + points[corners[2], 1]) / 3.0
    for k in range(3):
        if labels[corners[k]] < 0:
            f = 2.0 * share - 1.0
            gx, gy = gx + f * (points[corners[k], 0] - gx), gy + f * (points[corners[k], 1] - gy)
    return gx, gy


@njit(cache=True)
def _emit(start, end, label, near, at, block, ax, ay, bx, by, lx, ly, left, right, l0, l1, r0, r1):
    """Chord a-b between ``left`` (on the side of point l) and ``right``: row ``at``, and reversed ``at + block``."""
    if (bx - ax) * (ly - ay) - (by - ay) * (lx - ax) < 0:
        ax, ay, bx, by = bx, by, ax, ay
    start[at, 0], start[at, 1], end[at, 0], end[at, 1] = ax, ay, bx, by
    start[at + block, 0], start[at + block, 1], end[at + block, 0], end[at + block, 1] = bx, by, ax, ay
    label[at], label[at + block] = left, right
    near[at, 0], near[at, 1], near[at + block, 0], near[at + block, 1] = l0, l1, r0, r1


def _edge_points(p: np.ndarray, lab: np.ndarray, share: float, weights: np.ndarray) -> np.ndarray:
    """The chord points of every triangle edge (``_EDGES`` order), ``(T, 3, 2)``, as :func:`_edge_point` puts them."""
    a, b = p[:, _EDGES[:, 0]], p[:, _EDGES[:, 1]]
    la, lb = lab[:, _EDGES[:, 0]], lab[:, _EDGES[:, 1]]
    tiles = (la >= 0) & (lb >= 0)
    wa, wb = weights[np.maximum(la, 0)], weights[np.maximum(lb, 0)]
    f = np.where(tiles, wa / (wa + wb), share)[..., None]
    tile, other = np.where((la < 0)[..., None], b, a), np.where((la < 0)[..., None], a, b)
    return np.where((tiles & (wa == wb))[..., None], 0.5 * (a + b), tile + f * (other - tile))


def _pieces(points, labels, tri, weights):
    """Triangle pieces and their labels: the cells' building blocks (Fig. 2)."""
    lab = labels[tri]
    p = points[tri]
    ext = lab[:, _EDGES[:, 0]] != lab[:, _EDGES[:, 1]]
    n_ext = ext.sum(axis=1)
    mids = _edge_points(p, lab, BARRIER_SHARE, weights)
    polys, owner = [], []

    it = n_ext == 0
    polys.append(shapely.polygons(p[it]))
    owner.append(lab[it, 0])

    et = np.flatnonzero(n_ext == 2)
    k0 = np.argmin(ext[et], axis=1)
    i, j = _EDGES[k0, 0], _EDGES[k0, 1]
    o = 3 - i - j
    m_jo = mids[et, (k0 + 1) % 3]  # edge k0+1 starts at j... see _EDGES ordering
    m_oi = mids[et, (k0 + 2) % 3]
    quad = np.stack([p[et, i], p[et, j], m_jo, m_oi], axis=1)
    polys.append(shapely.polygons(quad))
    owner.append(lab[et, i])
    polys.append(shapely.polygons(np.stack([p[et, o], m_oi, m_jo], axis=1)))
    owner.append(lab[et, o])

    jt = np.flatnonzero(n_ext == 3)
    corners = p[jt]
    g = corners.mean(axis=1)
    barrier = lab[jt] < 0  # at most one corner of a junction (three labels)
    at = barrier.any(axis=1)
    g[at] += (2.0 * BARRIER_SHARE - 1.0) * (corners[at, np.argmax(barrier[at], axis=1)] - g[at])
    inverse = 1.0 / weights[np.maximum(lab[jt], 0)]
    unequal = ~at & (inverse.min(axis=1) != inverse.max(axis=1))
    g[unequal] = (corners[unequal] * inverse[unequal, :, None]).sum(axis=1) / inverse[unequal].sum(axis=1)[:, None]
    for v in range(3):
        prev_edge = (v + 2) % 3  # edge ending at v
        quad = np.stack([p[jt, v], mids[jt, v], g, mids[jt, prev_edge]], axis=1)
        polys.append(shapely.polygons(quad))
        owner.append(lab[jt, v])
    polys = shapely.make_valid(np.concatenate(polys))
    return polys, np.concatenate(owner)
