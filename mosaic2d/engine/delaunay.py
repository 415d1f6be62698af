"""Delaunay triangulation of boundary samples: the first step of the partition (Hu et al. 2016, section 5.2).

The engine triangulates some 50,000 tile and barrier samples at every
relaxation step, so this is the partition's hot spot. OpenCV's incremental
``Subdiv2D`` does it, checked and backed by Qhull (:func:`delaunay`). Its
cost is mostly point location, a walk from the last inserted point, so the
points are inserted in Hilbert order (:func:`_hilbert`).
"""

from __future__ import annotations

import cv2
import numpy as np
from numba import njit
from scipy.spatial import Delaunay

#: Subdiv2D's predicates are tuned to coordinates of this magnitude: points are scaled to [0, _FRAME]^2.
_FRAME = 1000.0
#: Half-size of Subdiv2D's bounding square, in units of the points' extent.
_PAD = 100.0
#: Distance of the corners triangulated with the points from their bounding square, in units of their extent.
_CORNER = 10.0
#: Bits per coordinate of the Hilbert curve that orders the insertion.
_HILBERT_BITS = 16


def delaunay(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Delaunay triangles ``(T, 3)`` of ``(N, 2)`` points and their neighbours ``(T, 3)``.

    OpenCV's incremental ``Subdiv2D`` (five to seven times faster than
    Qhull at this size) triangulates the points rounded to float32, with
    the four corners of a square :data:`_CORNER` times their extent around
    them; its triangles are mapped back to point indices and checked (every
    point used, no edge in more than two triangles, the triangles tiling the
    corners' square), and those with a corner are dropped. So a sliver along
    the hull whose circumcircle reaches a corner (nearly collinear hull
    points: the outer samples of charts side by side, straight barriers) is
    left out, where Subdiv2D alone would lose it to its own far vertices and
    the check would fail. Where a check fails (float32 duplicates,
    breakdowns) Qhull (scipy) is used. ``neighbors[t, k]`` is the triangle
    across the edge opposite vertex ``k`` (``-1`` on the boundary), as in
    :class:`scipy.spatial.Delaunay`.
    """
    result = _subdiv(points) if len(points) >= 3 else None
    if result is None:
        dt = Delaunay(points)
        return dt.simplices, dt.neighbors
    return result


def _subdiv(points):
    """:func:`delaunay` by Subdiv2D, the points inserted in Hilbert order; ``None`` where a check fails."""
    n = len(points)
    lo = points.min(axis=0)
    extent = float(np.ptp(points, axis=0).max())
    if not extent > 0:
        return None
    p32 = ((points - lo) * (_FRAME / extent)).astype(np.float32)
    order = np.argsort(_hilbert(p32, _FRAME, _HILBERT_BITS), kind="stable")
    a, b = -_CORNER * _FRAME, (1.0 + _CORNER) * _FRAME  # exact in float32
    p32 = np.ascontiguousarray(np.vstack([p32[order], np.array([[a, a], [b, a], [b, b], [a, b]], dtype=np.float32)]))
    key = p32.view(np.uint64)[:, 0]
    # Subdiv2D's virtual vertices far beyond the corners: the corners' square is the hull
    mid = 0.5 * (a + b)
    half = _PAD * _FRAME
    sub = cv2.Subdiv2D((int(np.floor(mid - half)), int(np.floor(mid - half)), int(2 * half) + 2, int(2 * half) + 2))
    try:
        sub.insert(p32)
    except cv2.error:
        return None
    corners = np.ascontiguousarray(sub.getTriangleList().reshape(-1, 2), dtype=np.float32).view(np.uint64)[:, 0]
    if len(corners) == 0:
        return None
    tri = _index_triangles(key, corners)
    if len(tri) == 0:
        return None
    neighbors = _neighbours(tri, n + 4)
    square = (b - a) ** 2
    if len(neighbors) == 0 or not abs(_area(tri, p32.astype(np.float64)) - square) <= 1e-9 * square:
        return None
    keep = (tri < n).all(axis=1)
    index = np.cumsum(keep) - 1
    neighbors = np.where(neighbors >= 0, np.where(keep[neighbors], index[neighbors], -1), -1)
    return _lowest_first(order[tri[keep]], neighbors[keep])


def _lowest_first(tri: np.ndarray, neighbors: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each triangle turned (its orientation kept) to start at its lowest vertex, its neighbours alike.

    So a triangle's sums over its corners (the chordal axis's centroids)
    are the same to the last bit whatever the insertion order, and charts
    triangulated apart give the cells they have in one triangulation.
    """
    turn = (np.argmin(tri, axis=1)[:, None] + np.arange(3)) % 3
    return np.take_along_axis(tri, turn, axis=1), np.take_along_axis(neighbors, turn, axis=1)


@njit(cache=True, nogil=True)
def _hilbert(points, frame, bits):
    """Distance along a Hilbert curve over ``[0, frame]^2`` (``2**bits`` cells a side) of points ``(n, 2)``.

    Inserting points in this order keeps Subdiv2D's point location walks
    short; in the order given (tile after tile, the tiles far apart) they
    cross the picture. Measured on the Starry Night's 54,103 samples: 107 ->
    89 ms a triangulation, and -14 ms a relaxation step of a picture run.
    """
    side = 1 << bits
    scale = (side - 1) / frame
    out = np.empty(len(points), dtype=np.int64)
    for i in range(len(points)):
        x = min(max(int(points[i, 0] * scale), 0), side - 1)
        y = min(max(int(points[i, 1] * scale), 0), side - 1)
        d = 0
        s = side >> 1
        while s > 0:
            rx = 1 if x & s else 0
            ry = 1 if y & s else 0
            d += s * s * ((3 * rx) ^ ry)
            if ry == 0:  # turn the quadrant
                if rx == 1:
                    x, y = side - 1 - x, side - 1 - y
                x, y = y, x
            s >>= 1
        out[i] = d
    return out


@njit(cache=True, nogil=True)
def _index_triangles(key, corners):
    """Subdiv2D's triangles as point indices, ``(T, 3)``; ``(0, 3)`` where a check fails.

    ``key``: each point's float32 coordinates as one 64-bit word, ``corners``:
    the triangles' corners the same way. Fails where two points share a
    key, a corner is no point, or a point is in no triangle.
    """
    n = len(key)
    fail = np.empty((0, 3), dtype=np.int64)
    bits = 1
    while (1 << bits) < 2 * n:
        bits += 1
    size = 1 << bits
    mask = np.uint64(size - 1)
    table = np.full(size, -1, dtype=np.int64)
    for i in range(n):  # open addressing, linear probing
        slot = (key[i] * np.uint64(0x9E3779B97F4A7C15)) >> np.uint64(64 - bits)
        while table[slot] >= 0:
            if key[table[slot]] == key[i]:
                return fail  # two points equal in float32
            slot = (slot + np.uint64(1)) & mask
        table[slot] = i
    m = len(corners)
    index = np.empty(m, dtype=np.int64)
    used = np.zeros(n, dtype=np.bool_)
    for c in range(m):
        slot = (corners[c] * np.uint64(0x9E3779B97F4A7C15)) >> np.uint64(64 - bits)
        while table[slot] >= 0 and key[table[slot]] != corners[c]:
            slot = (slot + np.uint64(1)) & mask
        if table[slot] < 0:
            return fail  # a corner that is no point (a virtual vertex)
        index[c] = table[slot]
        used[table[slot]] = True
    for i in range(n):
        if not used[i]:
            return fail
    return index.reshape(-1, 3).copy()


@njit(cache=True, nogil=True)
def _neighbours(tri, n):
    """``neighbors[t, k]``: the triangle across the edge opposite corner ``k`` of ``tri (T, 3)`` over ``n`` points.

    ``-1`` on the boundary; ``(0, 3)`` where an edge is in more than two triangles.
    """
    t_count = len(tri)
    # edges grouped by their lower vertex (counting sort), matched by their upper one
    start = np.zeros(n + 1, dtype=np.int64)
    for t in range(t_count):
        for k in range(3):
            a, b = tri[t, (k + 1) % 3], tri[t, (k + 2) % 3]
            start[min(a, b) + 1] += 1
    for i in range(n):
        start[i + 1] += start[i]
    fill = start[:-1].copy()
    upper = np.empty(3 * t_count, dtype=np.int64)
    owner = np.empty(3 * t_count, dtype=np.int64)
    for t in range(t_count):
        for k in range(3):
            a, b = tri[t, (k + 1) % 3], tri[t, (k + 2) % 3]
            lo = min(a, b)
            upper[fill[lo]] = max(a, b)
            owner[fill[lo]] = 3 * t + k
            fill[lo] += 1
    neighbors = np.full(3 * t_count, -1, dtype=np.int64)
    for i in range(n):
        for x in range(start[i], start[i + 1]):
            shared = 0
            for y in range(start[i], start[i + 1]):
                if y != x and upper[y] == upper[x]:
                    shared += 1
                    neighbors[owner[x]] = owner[y] // 3
            if shared > 1:
                return np.empty((0, 3), dtype=np.int64)  # an edge in more than two triangles
    return neighbors.reshape(-1, 3)


@njit(cache=True, nogil=True)
def _area(tri, points):
    """Total area of triangles ``tri (T, 3)`` over ``points (n, 2)``."""
    area = 0.0
    for t in range(len(tri)):
        p, q, r = tri[t, 0], tri[t, 1], tri[t, 2]
        area += 0.5 * abs((points[q, 0] - points[p, 0]) * (points[r, 1] - points[p, 1])
                          - (points[q, 1] - points[p, 1]) * (points[r, 0] - points[p, 0]))
    return area
