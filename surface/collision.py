"""Exact collision test of planar tiles in 3D (Hu et al. 2016, sections 3 and 7).

Every surface tile is a planar polygon on the tangent plane at its centre
(section 3), drawn as a thin slab (section 7: tiles extruded off the
surface). Two tiles collide when

- they cross: the line where their planes meet cuts both polygons, and the
  two cuts overlap along it by more than a rounding length (any angle);
- they face the same way (normals less than :data:`FACING` apart) and their
  outlines overlap seen along the mean normal: one covers the other on
  the surface, whatever the height between them;
- or one lies in the other's slab: the part of tile ``a`` whose height over
  tile ``b``'s plane is within ``b``'s slab half-thickness, projected onto
  ``b``'s plane, overlaps ``b`` with positive area. This is the stacking
  test, at any angle: tiles meeting in a concave crease, and the two sides
  of a fold thinner than the slab, whose normals point apart (heights are
  measured along ``b``'s normal whichever way it points).

Candidate pairs come from a k-d tree of the centres; a compiled kernel
(numba) decides crossings exactly and rules out most slab overlaps with a
conservative boundary-contact test, and the areas of the remaining pairs are
computed with shapely.
"""

from __future__ import annotations

import itertools

import numpy as np
import shapely
from numba import njit
from scipy.spatial import cKDTree

from mosaic2d.invariants import AREA_TOLERANCE

from .tilemesh import SLAB_LIFT, SLAB_THICKNESS

#: Slab half-thickness as a fraction of a tile's own size (square root of its area): the top of the slab the GLB
#: and the pictures draw (:func:`surface.tilemesh.tile_slabs`), measured both ways from the tile's plane.
SLAB = SLAB_LIFT + SLAB_THICKNESS
#: Largest angle (degrees) between the normals of tiles compared along their mean normal.
FACING = 70.0
#: Overlaps along the crossing line shorter than this fraction of the pair's mean radius are rounding, not crossing.
LENGTH_TOLERANCE = 1e-6


def collisions(local, centers: np.ndarray, normals: np.ndarray, u: np.ndarray, v: np.ndarray,
               among: np.ndarray | None = None, oriented: bool = True, counts: np.ndarray | None = None) -> np.ndarray:
    """Pairs ``i < j`` of colliding tiles, ``(q, 2)``: crossing, or one in the other's slab.

    Parameters
    ----------
    local : list of (k, 2) float, or (n, k, 2) float with ``counts``
        Each outline in its own frame: vertex ``p`` is at ``center + p[0] u + p[1] v``;
        or all of them padded with their last vertex (:func:`padded_rings`).
    centers, normals, u, v : (n, 3) float
        Each tile's centre, unit normal and orthonormal in-plane axes.
    among : (n,) bool, optional
        Only pairs with at least one of these tiles are tested (default all).
    oriented : bool
        Whether normals are consistent (an orientable surface); if not, a
        pair faces the same way whichever way its normals point.
    counts : (n,) int, optional
        Vertices of each padded outline (``local`` padded).

    Notes
    -----
    A slab overlap counts when its area exceeds
    :data:`mosaic2d.invariants.AREA_TOLERANCE` times the smaller tile's area
    (floating-point noise of touching tiles), a crossing when the shared cut
    exceeds :data:`LENGTH_TOLERANCE` times the pair's mean radius. Both
    depend on the pair alone, so a pair's verdict never depends on the
    other tiles.
    """
    if len(local) < 2:
        return np.empty((0, 2), dtype=np.int64)
    if counts is None:
        counts = np.array([len(p) for p in local], dtype=np.int64)
        flat = padded_rings(np.vstack(local), counts)
    else:
        flat = np.asarray(local, dtype=np.float64)
    x, y = flat[..., 0], flat[..., 1]
    area = 0.5 * np.abs((x * np.roll(y, -1, axis=1) - np.roll(x, -1, axis=1) * y).sum(axis=1))
    half = SLAB * np.sqrt(area)
    radius = np.hypot(x, y).max(axis=1)
    pairs = _candidates(centers, radius + half, among)
    if len(pairs) == 0:
        return pairs
    xyz = centers[:, None] + flat[..., :1] * u[:, None] + flat[..., 1:] * v[:, None]
    geometry = (xyz, counts, centers, normals, u, v, flat, half)
    facing = np.cos(np.radians(FACING))
    cross, maybe = _screen(*geometry, pairs, facing, oriented)
    hit = cross.copy()
    tol = AREA_TOLERANCE * np.minimum(area[pairs[:, 0]], area[pairs[:, 1]])
    k = np.flatnonzero(maybe[:, 2] & ~hit)
    if len(k):
        hit[k[_footprint_overlap(xyz, counts, normals, u, pairs[k, 0], pairs[k, 1]) > tol[k]]] = True
    for side in (0, 1):  # side 0: the first tile in the second's slab
        k = np.flatnonzero(maybe[:, side] & ~hit)
        if len(k):
            hit[k[_slab_overlap(*geometry, pairs[k, side], pairs[k, 1 - side]) > tol[k]]] = True
    return pairs[hit]


def padded_rings(points: np.ndarray, counts: np.ndarray) -> np.ndarray:
    """Rings one after another (``points (M, 2)``, ``counts (n,)``) as ``(n, k, 2)``, padded with their last vertex."""
    if len(counts) == 0:
        return np.empty((0, 0, 2))
    first = np.cumsum(counts) - counts
    return points[first[:, None] + np.minimum(np.arange(counts.max()), counts[:, None] - 1)]


def _candidates(centers: np.ndarray, reach: np.ndarray, among: np.ndarray | None = None) -> np.ndarray:
    """Pairs ``i < j`` closer than the sum of their reaches (with one of ``among``, if given), sorted, ``(p, 2)``.

    For all tiles (or most), every pair within twice the largest reach at
    once (the tree's pair search), then those closer than their sum; for a
    few tiles (the engine's checks after moving some), each of them looks
    within its own reach plus the largest one, not twice the largest (tile
    sizes vary several fold on a curved surface), and a pair of two of them
    is kept from its lower tile.
    """
    n = len(centers)
    tree = cKDTree(centers)
    largest = float(reach.max(initial=0.0))
    if among is None or 2 * among.sum() > n:
        pairs = tree.query_pairs(2.0 * largest, output_type="ndarray").astype(np.int64).reshape(-1, 2)
        a, b = (pairs if among is None else pairs[among[pairs].any(axis=1)]).T
    else:
        some = np.flatnonzero(among)
        a, b = ball_pairs(tree, centers[some], reach[some] + largest, some)
        once = (a != b) & (~among[b] | (a < b))
        a, b = a[once], b[once]
    close = np.linalg.norm(centers[a] - centers[b], axis=1) < reach[a] + reach[b]
    pairs = np.sort(np.c_[a[close], b[close]], axis=1)
    return pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))]


def ball_pairs(tree: cKDTree, points: np.ndarray, radius, labels: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Every ``(labels[q], t)`` with point ``t`` of ``tree`` within ``radius`` of ``points[q]``, as two flat arrays.

    One ball query for all points, unsorted, flattened without a Python list per point.
    """
    if len(points) == 0:
        return np.empty(0, dtype=np.int64), np.empty(0, dtype=np.int64)
    near = tree.query_ball_point(points, radius, return_sorted=False)
    counts = np.fromiter(map(len, near), dtype=np.int64, count=len(near))
    found = np.fromiter(itertools.chain.from_iterable(near), dtype=np.int64, count=int(counts.sum()))
    return np.repeat(labels, counts), found


def _slab_overlap(xyz, counts, centers, normals, u, v, local, half, a, b) -> np.ndarray:
    """Area of the part of tile ``a`` inside ``b``'s slab, projected onto ``b``'s plane, within ``b``, ``(m,)``."""
    rel = xyz[a] - centers[b][:, None]
    proj = np.stack([np.einsum("mkj,mj->mk", rel, u[b]), np.einsum("mkj,mj->mk", rel, v[b])], axis=-1)
    shape_a = shapely.make_valid(_polygons(proj, counts[a]))
    shape_b = _polygons(local[b], counts[b])
    # a point p of b's plane lies under a's plane at height H with H * gamma = beta - g . p; the slab is |H| <= half
    nb, na = normals[b], normals[a]
    gamma = np.abs(np.einsum("ij,ij->i", nb, na))
    beta = np.einsum("ij,ij->i", centers[a] - centers[b], na)
    g = np.c_[np.einsum("ij,ij->i", u[b], na), np.einsum("ij,ij->i", v[b], na)]
    width = half[b] * gamma
    norm2 = np.einsum("ij,ij->i", g, g)
    tilted = norm2 > 1e-24
    safe = np.where(tilted, norm2, 1.0)
    e = np.c_[-g[:, 1], g[:, 0]] / np.sqrt(safe)[:, None]
    reach = np.abs(beta) / np.sqrt(safe) + 4.0 * (np.abs(local[b]).max(axis=(1, 2)) + np.abs(proj).max(axis=(1, 2)))
    lo = g * ((beta - width) / safe)[:, None]
    hi = g * ((beta + width) / safe)[:, None]
    strip = shapely.polygons(np.stack([lo - reach[:, None] * e, lo + reach[:, None] * e,
                                       hi + reach[:, None] * e, hi - reach[:, None] * e], axis=1))
    region = shapely.intersection(shape_a, shape_b)
    area = np.zeros(len(a))
    some = ~shapely.is_empty(region)
    clip = some & tilted
    area[clip] = shapely.area(shapely.intersection(region[clip], strip[clip]))
    flat = some & ~tilted & (np.abs(beta) <= width)  # parallel planes: all of it or none
    area[flat] = shapely.area(region[flat])
    return area


def _footprint_overlap(xyz, counts, normals, u, a, b) -> np.ndarray:
    """Overlap area of tiles ``a`` and ``b`` seen along their mean normal, ``(m,)``."""
    m, g1, g2 = _mean_frame(normals[a], normals[b], u[a])
    shapes = [shapely.make_valid(_polygons(np.stack([np.einsum("mkj,mj->mk", xyz[t], g1),
                                                     np.einsum("mkj,mj->mk", xyz[t], g2)], axis=-1), counts[t]))
              for t in (a, b)]
    return shapely.area(shapely.intersection(*shapes))


def _mean_frame(na, nb, ua):
    """Unit mean normals of pairs (either sign of ``nb``) and axes of their plane, each ``(m, 3)``."""
    sign = np.where(np.einsum("ij,ij->i", na, nb) < 0, -1.0, 1.0)[:, None]
    m = na + sign * nb
    m = m / np.linalg.norm(m, axis=1, keepdims=True)
    g1 = ua - np.einsum("ij,ij->i", ua, m)[:, None] * m
    g1 = g1 / np.linalg.norm(g1, axis=1, keepdims=True)
    return m, g1, np.cross(m, g1)


def _polygons(points: np.ndarray, counts: np.ndarray) -> np.ndarray:
    """Shapely polygons of padded ``(m, k, 2)`` outlines with ``counts`` vertices each."""
    index = np.minimum(np.arange(points.shape[1]), counts[:, None] - 1)
    return shapely.polygons(np.take_along_axis(points, index[..., None], axis=1))


@njit(cache=True)
def _screen(xyz, counts, centers, normals, u, v, local, half, pairs, facing, oriented):
    """Per pair: whether the tiles cross exactly, ``(p,)``; whether they may overlap, ``(p, 3)``.

    Columns of the second: the first tile in the second's slab, the second
    in the first's, the two seen along the mean normal (facing pairs only).
    The screens are conservative: ``False`` proves that a tile stays out of
    the slab, or that the two projected outlines have disjoint interiors
    (no boundary contact, neither inside the other).
    """
    p = len(pairs)
    cross = np.zeros(p, dtype=np.bool_)
    maybe = np.zeros((p, 3), dtype=np.bool_)
    k = xyz.shape[1]
    h_ab = np.empty(k)
    h_ba = np.empty(k)
    proj = np.empty((k, 2))
    proj_b = np.empty((k, 2))
    ta = np.empty(k)
    tb = np.empty(k)
    for q in range(p):
        i, j = pairs[q, 0], pairs[q, 1]
        ni, nj = counts[i], counts[j]
        for s in range(ni):
            h_ab[s] = ((xyz[i, s, 0] - centers[j, 0]) * normals[j, 0] + (xyz[i, s, 1] - centers[j, 1]) * normals[j, 1]
                       + (xyz[i, s, 2] - centers[j, 2]) * normals[j, 2])
        for s in range(nj):
            h_ba[s] = ((xyz[j, s, 0] - centers[i, 0]) * normals[i, 0] + (xyz[j, s, 1] - centers[i, 1]) * normals[i, 1]
                       + (xyz[j, s, 2] - centers[i, 2]) * normals[i, 2])
        # crossing: both outlines cut by the other's plane, cuts overlapping on the common line
        d0 = normals[i, 1] * normals[j, 2] - normals[i, 2] * normals[j, 1]
        d1 = normals[i, 2] * normals[j, 0] - normals[i, 0] * normals[j, 2]
        d2 = normals[i, 0] * normals[j, 1] - normals[i, 1] * normals[j, 0]
        if d0 * d0 + d1 * d1 + d2 * d2 > 1e-18:
            ca = _cuts(xyz[i], ni, h_ab, d0, d1, d2, ta)
            if ca > 0:
                cb = _cuts(xyz[j], nj, h_ba, d0, d1, d2, tb)
                if cb > 0:
                    scale = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
                    tol = LENGTH_TOLERANCE * 0.5 * (_radius(local[i], ni) + _radius(local[j], nj)) * scale
                    cross[q] = _overlap(ta, ca, tb, cb) > tol
        if cross[q]:
            continue
        cos = normals[i, 0] * normals[j, 0] + normals[i, 1] * normals[j, 1] + normals[i, 2] * normals[j, 2]
        if cos >= facing or (not oriented and -cos >= facing):
            sign = 1.0 if cos >= 0 else -1.0
            m0, m1, m2 = normals[i, 0] + sign * normals[j, 0], normals[i, 1] + sign * normals[j, 1], \
                normals[i, 2] + sign * normals[j, 2]
            mm = np.sqrt(m0 * m0 + m1 * m1 + m2 * m2)
            m0, m1, m2 = m0 / mm, m1 / mm, m2 / mm
            um = u[i, 0] * m0 + u[i, 1] * m1 + u[i, 2] * m2
            g0, g1, g2 = u[i, 0] - um * m0, u[i, 1] - um * m1, u[i, 2] - um * m2
            gg = np.sqrt(g0 * g0 + g1 * g1 + g2 * g2)
            g0, g1, g2 = g0 / gg, g1 / gg, g2 / gg
            e0, e1, e2 = m1 * g2 - m2 * g1, m2 * g0 - m0 * g2, m0 * g1 - m1 * g0
            for s in range(ni):
                proj[s, 0] = xyz[i, s, 0] * g0 + xyz[i, s, 1] * g1 + xyz[i, s, 2] * g2
                proj[s, 1] = xyz[i, s, 0] * e0 + xyz[i, s, 1] * e1 + xyz[i, s, 2] * e2
            for s in range(nj):
                proj_b[s, 0] = xyz[j, s, 0] * g0 + xyz[j, s, 1] * g1 + xyz[j, s, 2] * g2
                proj_b[s, 1] = xyz[j, s, 0] * e0 + xyz[j, s, 1] * e1 + xyz[j, s, 2] * e2
            maybe[q, 2] = _may_overlap(proj, ni, proj_b, nj)
        for side in range(2):
            a, b = (i, j) if side == 0 else (j, i)
            h = h_ab if side == 0 else h_ba
            na, nb = counts[a], counts[b]
            lo, hi = h[0], h[0]
            for s in range(1, na):
                lo = min(lo, h[s])
                hi = max(hi, h[s])
            if lo > half[b] or hi < -half[b]:
                continue
            for s in range(na):
                r0 = xyz[a, s, 0] - centers[b, 0]
                r1 = xyz[a, s, 1] - centers[b, 1]
                r2 = xyz[a, s, 2] - centers[b, 2]
                proj[s, 0] = r0 * u[b, 0] + r1 * u[b, 1] + r2 * u[b, 2]
                proj[s, 1] = r0 * v[b, 0] + r1 * v[b, 1] + r2 * v[b, 2]
            maybe[q, side] = _may_overlap(proj, na, local[b], nb)
    return cross, maybe


@njit(cache=True)
def _radius(ring, n):
    r = 0.0
    for s in range(n):
        r = max(r, ring[s, 0] * ring[s, 0] + ring[s, 1] * ring[s, 1])
    return np.sqrt(r)


@njit(cache=True)
def _cuts(ring, n, h, d0, d1, d2, out):
    """Positions along ``d`` where the outline crosses the other plane (heights ``h``), sorted; their count."""
    c = 0
    for s in range(n):
        t = (s + 1) % n
        above_s, above_t = h[s] > 0.0, h[t] > 0.0
        if above_s != above_t:
            w = h[s] / (h[s] - h[t])
            x0 = ring[s, 0] + w * (ring[t, 0] - ring[s, 0])
            x1 = ring[s, 1] + w * (ring[t, 1] - ring[s, 1])
            x2 = ring[s, 2] + w * (ring[t, 2] - ring[s, 2])
            out[c] = x0 * d0 + x1 * d1 + x2 * d2
            c += 1
    out[:c].sort()
    return c


@njit(cache=True)
def _overlap(ta, ca, tb, cb):
    """Total length shared by the intervals ``[t0, t1], [t2, t3], ...`` of two sorted cut lists."""
    total = 0.0
    x = 0
    y = 0
    while x < ca and y < cb:
        lo = max(ta[x], tb[y])
        hi = min(ta[x + 1], tb[y + 1])
        if hi > lo:
            total += hi - lo
        if ta[x + 1] < tb[y + 1]:
            x += 2
        else:
            y += 2
    return total


@njit(cache=True)
def _may_overlap(pa, na, pb, nb):
    """Conservative: ``False`` only if the polygons' interiors are disjoint (no boundary contact, none inside)."""
    ax0, ay0, ax1, ay1 = pa[0, 0], pa[0, 1], pa[0, 0], pa[0, 1]
    for s in range(1, na):
        ax0, ax1 = min(ax0, pa[s, 0]), max(ax1, pa[s, 0])
        ay0, ay1 = min(ay0, pa[s, 1]), max(ay1, pa[s, 1])
    bx0, by0, bx1, by1 = pb[0, 0], pb[0, 1], pb[0, 0], pb[0, 1]
    for s in range(1, nb):
        bx0, bx1 = min(bx0, pb[s, 0]), max(bx1, pb[s, 0])
        by0, by1 = min(by0, pb[s, 1]), max(by1, pb[s, 1])
    if ax0 > bx1 or bx0 > ax1 or ay0 > by1 or by0 > ay1:
        return False
    for s in range(na):
        s1 = (s + 1) % na
        ex0, ex1 = min(pa[s, 0], pa[s1, 0]), max(pa[s, 0], pa[s1, 0])
        ey0, ey1 = min(pa[s, 1], pa[s1, 1]), max(pa[s, 1], pa[s1, 1])
        if ex0 > bx1 or bx0 > ex1 or ey0 > by1 or by0 > ey1:
            continue
        for t in range(nb):
            t1 = (t + 1) % nb
            if max(pb[t, 0], pb[t1, 0]) < ex0 or min(pb[t, 0], pb[t1, 0]) > ex1:
                continue
            if max(pb[t, 1], pb[t1, 1]) < ey0 or min(pb[t, 1], pb[t1, 1]) > ey1:
                continue
            if _segments_meet(pa[s, 0], pa[s, 1], pa[s1, 0], pa[s1, 1], pb[t, 0], pb[t, 1], pb[t1, 0], pb[t1, 1]):
                return True
    return _inside(pa[0, 0], pa[0, 1], pb, nb) or _inside(pb[0, 0], pb[0, 1], pa, na)


@njit(cache=True)
def _orient(ax, ay, bx, by, cx, cy):
    return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)


@njit(cache=True)
def _segments_meet(ax, ay, bx, by, cx, cy, dx, dy):
    """Whether closed segments ab and cd share a point (touching counts, with a little slack)."""
    d1 = _orient(cx, cy, dx, dy, ax, ay)
    d2 = _orient(cx, cy, dx, dy, bx, by)
    d3 = _orient(ax, ay, bx, by, cx, cy)
    d4 = _orient(ax, ay, bx, by, dx, dy)
    scale = (abs(bx - ax) + abs(by - ay)) * (abs(dx - cx) + abs(dy - cy))
    eps = 1e-12 * scale
    if (d1 > eps and d2 > eps) or (d1 < -eps and d2 < -eps):
        return False
    if (d3 > eps and d4 > eps) or (d3 < -eps and d4 < -eps):
        return False
    return True


@njit(cache=True)
def _inside(x, y, ring, n):
    """Even-odd point-in-polygon test."""
    inside = False
    for s in range(n):
        t = (s + 1) % n
        yi, yj = ring[s, 1], ring[t, 1]
        if (yi > y) != (yj > y):
            xc = ring[s, 0] + (y - yi) * (ring[t, 0] - ring[s, 0]) / (yj - yi)
            if x < xc:
                inside = not inside
    return inside
