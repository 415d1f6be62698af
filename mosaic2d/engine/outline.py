"""Outlines of sets of triangles of a triangulation, traced along their boundary edges.

The hole regions of section 6.1 are sets of Delaunay triangles, one set per
tile. Their outline is the union of the triangles; rather than build a
polygon per triangle and union them (GEOS), the boundary edges (those whose
neighbouring triangle is not in the set) are chained into rings directly.
At every boundary vertex the walk turns around it through the set's
triangles to the next boundary edge, so a set that touches itself at a
vertex gives rings that meet there without crossing, as a union would.
Counter-clockwise rings are shells, clockwise ones holes.

The triangles are oriented consistently through their adjacency (each
component from its largest triangle), not one by one from their signed
areas: a float32 Delaunay sliver mapped back to float64 points may have the
wrong sign. A set whose walk does not close, or whose outline is not valid,
is the union of its triangles instead.
"""

from __future__ import annotations

import numpy as np
import shapely
from numba import njit


def triangle_set_outlines(triangles: np.ndarray, neighbors: np.ndarray, points: np.ndarray, keys: np.ndarray,
                          count: int) -> np.ndarray:
    """The union of every set of triangles, ``(count,)`` polygons (an empty one for an empty set).

    Parameters
    ----------
    triangles, neighbors : (T, 3) int
        Vertex indices, and the triangle across the edge opposite each vertex
        (``-1`` on the hull), as :class:`scipy.spatial.Delaunay` gives them.
    points : (N, 2) float
    keys : (K,) int
        ``set * T + triangle`` of every member, sorted.
    count : int
        Number of sets.

    Returns
    -------
    (count,) object array of shapely Polygon (a MultiPolygon where a set
    has parts that meet at a vertex only).
    """
    tri = np.asarray(triangles, dtype=np.int64)
    p = np.asarray(points, dtype=np.float64)
    keys = np.asarray(keys, dtype=np.int64)
    a, b, c = p[tri[:, 0]], p[tri[:, 1]], p[tri[:, 2]]
    area = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    tri, nb = _oriented(tri, np.asarray(neighbors, dtype=np.int64), area, np.argsort(-np.abs(area), kind="stable"))
    vertex, start, owner, failed = _rings(tri, nb, keys, len(tri), len(p), count)
    xy = p[vertex]
    sizes = np.diff(start)
    out = np.full(count, shapely.Polygon(), dtype=object)
    if len(sizes):
        nxt = np.roll(np.arange(len(xy)), -1)
        nxt[start[1:] - 1] = start[:-1]  # each ring's last vertex closes on its first
        ring_area = np.add.reduceat(xy[:, 0] * xy[nxt, 1] - xy[nxt, 0] * xy[:, 1], start[:-1])
        rings = shapely.linearrings(np.insert(xy, start[1:], xy[start[:-1]], axis=0),
                                    indices=np.repeat(np.arange(len(sizes)), sizes + 1))
        per = np.bincount(owner, minlength=count)
        single = per[owner] == 1
        out[owner[single]] = shapely.polygons(rings[single])
        for s in np.flatnonzero(per > 1):
            mine = np.flatnonzero(owner == s)
            out[s] = _assemble(rings[mine], ring_area[mine])
    redo = np.flatnonzero(failed | ~shapely.is_valid(out))
    if len(redo):
        mine = np.isin(keys // len(tri), redo)
        polys = shapely.polygons(p[np.asarray(triangles)[keys[mine] % len(tri)]])
        for s in redo:
            out[s] = shapely.union_all(polys[keys[mine] // len(tri) == s])
    return out


def _assemble(rings: np.ndarray, area: np.ndarray):
    """A polygon from shells (positive area) and holes: each hole goes to the smallest shell around it.

    (A part of the set may lie inside a hole of another part, so the smallest one covering it.) ``None``
    where a hole lies in no shell (the caller then takes the union).
    """
    shells, holes = rings[area > 0], rings[area < 0]  # a ring of no area (a float32 sliver) is dropped
    if len(shells) == 1:
        return shapely.Polygon(shells[0], holes)
    outer = shapely.polygons(shells)
    around = [np.flatnonzero(shapely.covers(outer, shapely.Polygon(h))) for h in holes]
    if len(shells) == 0 or any(len(k) == 0 for k in around):
        return None
    owner = [min(k, key=lambda j: outer[j].area) for k in around]
    return shapely.MultiPolygon([shapely.Polygon(s, [h for h, o in zip(holes, owner) if o == k])
                                 for k, s in enumerate(shells)])


@njit(cache=True)
def _oriented(tri, nb, area, order):
    """Triangles (and their neighbour columns) reordered so that adjacent ones agree, each component
    counter-clockwise by its largest triangle (``order``: by decreasing absolute area).

    Two triangles agree when they run along their shared edge in opposite directions.
    """
    tri, nb = tri.copy(), nb.copy()
    done = np.zeros(len(tri), dtype=np.bool_)
    queue = np.empty(len(tri), dtype=np.int64)
    for seed in order:
        if done[seed]:
            continue
        if area[seed] < 0:
            _flip(tri, nb, seed)
        done[seed] = True
        queue[0] = seed
        head, tail = 0, 1
        while head < tail:
            t = queue[head]
            head += 1
            for k in range(3):
                u = nb[t, k]
                if u < 0 or done[u]:
                    continue
                a = tri[t, (k + 1) % 3]  # t runs a -> b along the shared edge; u must run b -> a
                at = 0 if tri[u, 0] == a else (1 if tri[u, 1] == a else 2)
                if tri[u, (at + 2) % 3] != tri[t, (k + 2) % 3]:
                    _flip(tri, nb, u)
                done[u] = True
                queue[tail] = u
                tail += 1
    return tri, nb


@njit(cache=True)
def _flip(tri, nb, t):
    tri[t, 1], tri[t, 2] = tri[t, 2], tri[t, 1]
    nb[t, 1], nb[t, 2] = nb[t, 2], nb[t, 1]


@njit(cache=True)
def _rings(tri, nb, keys, T, N, count):
    """Boundary rings of every set: vertex indices ring after ring, ring starts ``(R + 1,)``, ring owners
    ``(R,)``, and the sets whose walk did not close ``(count,) bool`` (inconsistent input; no rings).

    Edge ``k`` of triangle ``t`` runs from ``tri[t, k + 1]`` to ``tri[t, k + 2]``
    (indices mod 3), opposite vertex ``k``; with counter-clockwise triangles
    the set lies on its left. A walk that comes back to a vertex it passed
    (a hole touching the shell there) is cut into simple rings at it.
    """
    stamp = np.full(T, -1, dtype=np.int64)
    seen = np.zeros(3 * T, dtype=np.bool_)
    pos = np.full(N, -1, dtype=np.int64)  # place of a vertex in the walk
    # a set of m triangles has at most 3m boundary edges, and a walk turns across at most 3m inner ones
    walk = np.empty(6 * len(keys) + 6, dtype=np.int64)
    vertex = np.empty(6 * len(keys) + 6, dtype=np.int64)
    start = np.zeros(6 * len(keys) + 6, dtype=np.int64)
    owner = np.empty(6 * len(keys) + 6, dtype=np.int64)
    failed = np.zeros(count, dtype=np.bool_)
    size = rings = 0
    lo = 0
    while lo < len(keys):
        s = keys[lo] // T
        hi = lo
        while hi < len(keys) and keys[hi] // T == s:
            stamp[keys[hi] % T] = s
            hi += 1
        size0, rings0, steps = size, rings, 0
        for j in range(lo, hi):
            t0 = keys[j] % T
            for k0 in range(3):
                if failed[s] or seen[3 * t0 + k0] or (nb[t0, k0] >= 0 and stamp[nb[t0, k0]] == s):
                    continue
                t, k, w = t0, k0, 0
                while True:
                    seen[3 * t + k] = True
                    v = tri[t, (k + 1) % 3]
                    if pos[v] >= 0:  # a loop closed at v: it is a ring of its own
                        at = pos[v]
                        size = _emit(walk, at, w, vertex, size, pos)
                        owner[rings] = s
                        rings += 1
                        start[rings] = size
                        w = at
                    pos[v] = w
                    walk[w] = v
                    w += 1
                    b = tri[t, (k + 2) % 3]
                    at = (k + 2) % 3  # b's place in t; turn around b through the set to its next boundary edge
                    while True:
                        steps += 1
                        if steps > 6 * (hi - lo):  # more edges than the set has: inconsistent input
                            failed[s] = True
                            break
                        k = (at + 2) % 3  # the edge of t leaving b
                        across = nb[t, k]
                        if across < 0 or stamp[across] != s:
                            break
                        t = across
                        at = 0 if tri[t, 0] == b else (1 if tri[t, 1] == b else 2)
                    if failed[s] or (t == t0 and k == k0):
                        break
                size = _emit(walk, 0, w, vertex, size, pos)
                owner[rings] = s
                rings += 1
                start[rings] = size
        if failed[s]:
            size, rings = size0, rings0
        for j in range(lo, hi):
            t = keys[j] % T
            seen[3 * t] = seen[3 * t + 1] = seen[3 * t + 2] = False
        lo = hi
    return vertex[:size], start[:rings + 1], owner[:rings], failed


@njit(cache=True)
def _emit(walk, lo, hi, vertex, size, pos):
    """Append ``walk[lo:hi]`` to ``vertex`` at ``size`` as a ring, forget those vertices' places; the new size."""
    for q in range(lo, hi):
        vertex[size] = walk[q]
        size += 1
        pos[walk[q]] = -1
    return size
