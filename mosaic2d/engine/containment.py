"""Extremal polygon containment (Hu et al. 2016, section 5.4), batched over all tiles.

For each tile we seek the largest similar copy ``p' = s R(theta) p + t`` of
its boundary samples that stays on the inner side of the cell edges near
them (the sets ``E_i``), with the rotation increment bounded by pi/6.

Solver
------
KNITRO's interior point method is not available. With the substitution
``a = s cos(theta)``, ``b = s sin(theta)`` every constraint of Eq. (1) is
*linear* in ``(a, b, t1, t2)`` and ``|theta| <= pi/6`` becomes the cone
``|b| <= a tan(pi/6)``. The objective ``s = sqrt(a^2 + b^2)`` is not linear;
we maximise its projection ``a = s cos(theta)`` instead, which coincides
with ``s`` at ``theta = 0`` and under-rates a rotated optimum by the factor
``cos(theta) >= 0.866`` (a second solve turns the objective toward the
rotation found, recovering ``s`` there). The result is a small linear
programme per tile; all tiles are solved in one call of a compiled
active-set method (:mod:`mosaic2d.engine.lp_active`), deterministic whatever the
thread count, agreeing with HiGHS to 1e-6 (tested), and, like KNITRO's
interior point, ending in the analytic centre of the optimal face: a tile
that cannot grow is centred in its room instead of being pressed into an
arbitrary corner. The batched interior-point method of :mod:`mosaic2d.engine.lp`
stays as the reference (``solver="ipm"``). The ``E_i`` sets are updated as the tile moves:
after a solve the sets are recomputed at the new pose and the LP is solved
again with the union, until they stop growing (section 5.4: "we need to
dynamically update E_i during the optimization").

``E_i`` (the cell edges meeting the Voronoi region of sample ``p_i`` among
the tile's samples) is read off the triangulation for the first solve (a
chord meets the Voronoi regions of its own tile's samples in its triangle)
and, for the update, computed by assigning the start, middle and end point
of every cell edge to the nearest sample of the same tile.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from .lp import batched_lp
from .lp_active import active_set_lp

#: Largest rotation increment per solve (section 5.4).
MAX_ROTATION = np.pi / 6



@dataclass(frozen=True)
class Containment:
    """Optimal similarity per tile, relative to its current pose.

    Attributes
    ----------
    scale : (n,) float
        Relative scale factor ``s``.
    rotation : (n,) float
        Rotation increment ``theta``.
    translation : (n, 2) float
        Translation ``t`` of the tile's centre.
    """

    scale: np.ndarray
    rotation: np.ndarray
    translation: np.ndarray


def triangle_pairs(near: np.ndarray) -> np.ndarray:
    """``E_i`` sets as ``(sample, edge)`` pairs from the chordal axis' ``near`` array.

    A chord lies in one Delaunay triangle; the samples of its own tile in
    that triangle are the ones whose Voronoi regions it meets.
    """
    edge = np.repeat(np.arange(len(near)), near.shape[1])
    sample = near.ravel()
    ok = sample >= 0
    return np.c_[sample[ok], edge[ok]]


def nearest_pairs(samples: np.ndarray, owner: np.ndarray, start: np.ndarray, end: np.ndarray,
                  label: np.ndarray) -> np.ndarray:
    """``E_i`` sets for moved samples: each cell edge with the nearest sample of its tile.

    The start, middle and end point of every edge of cell ``i`` are matched
    to the nearest sample of tile ``i`` (the Voronoi regions they fall in),
    by a compiled scan over that tile's samples (a few dozen), in parallel
    over edges.

    Returns
    -------
    (3K, 2) int
        ``(sample, edge)`` pairs: the start points' matches, then the
        middles', then the ends'.
    """
    if len(start) == 0:
        return np.empty((0, 2), dtype=int)
    order = np.argsort(owner, kind="stable")
    offsets = np.searchsorted(owner[order], np.arange(int(max(owner.max(), label.max())) + 2))
    idx = _nearest_own(np.ascontiguousarray(samples[order], dtype=np.float64), offsets,
                       np.ascontiguousarray(start, dtype=np.float64), np.ascontiguousarray(end, dtype=np.float64),
                       np.asarray(label, dtype=np.int64))
    return np.c_[order[idx.T.ravel()], np.tile(np.arange(len(start)), 3)]


@njit(parallel=True, cache=True)
def _nearest_own(samples, offsets, start, end, label):
    """``(K, 3)`` index (into ``samples``) of the nearest own-tile sample to each edge's start, middle, end."""
    K = len(start)
    out = np.empty((K, 3), dtype=np.int64)
    for e in prange(K):
        lo, hi = offsets[label[e]], offsets[label[e] + 1]
        for j in range(3):
            w = 0.5 * j
            qx = (1 - w) * start[e, 0] + w * end[e, 0]
            qy = (1 - w) * start[e, 1] + w * end[e, 1]
            best, arg = np.inf, lo
            for i in range(lo, hi):
                dx, dy = samples[i, 0] - qx, samples[i, 1] - qy
                d = dx * dx + dy * dy
                if d < best:
                    best, arg = d, i
            out[e, j] = arg
    return out


def _unique_pairs(pairs: np.ndarray, n_edges: int) -> np.ndarray:
    key = np.sort(pairs[:, 0].astype(np.int64) * n_edges + pairs[:, 1])
    key = key[np.r_[True, key[1:] != key[:-1]]]
    return np.c_[key // n_edges, key % n_edges]


def solve(local: np.ndarray, owner: np.ndarray, centers: np.ndarray, start: np.ndarray, end: np.ndarray,
          label: np.ndarray, margin: np.ndarray, pairs: np.ndarray | None = None, max_scale: float = 4.0,
          rounds: int = 2, solver: str = "active-set", max_rotation: float = MAX_ROTATION) -> Containment:
    """Largest copy of every tile inside its cell (Eq. 1), all tiles batched.

    Parameters
    ----------
    local : (M, 2) float
        Boundary samples of every tile relative to its centre, current pose.
    owner : (M,) int
        Tile of each sample, ``0..n-1``; every tile has samples.
    centers : (n, 2) float
        Tile centres (the rotation and scaling origin).
    start, end, label : (K, 2), (K, 2), (K,)
        Directed cell edges with the cell of ``label`` on their left
        (:class:`~mosaic2d.engine.partition.ChordalAxis`).
    margin : (n,) float
        Clearance kept between samples and cell edges, per tile; it absorbs
        the cell vertices that could poke between two samples.
    pairs : (P, 2) int, optional
        Initial ``E_i`` sets as ``(sample, edge)`` pairs (default: nearest samples).
    max_scale : float
        Bound on ``s`` per solve, keeping the LP bounded.
    rounds : int
        LP solves; after each but the last, ``E_i`` is recomputed at the new
        pose, merged in, and the objective turned toward the rotation found
        (maximise ``s cos(theta - theta_prev)``, which is ``s`` itself at the
        previous optimum's angle).
    solver : {"active-set", "vertex", "ipm"}
        The LP method: the compiled active-set method centred on the
        optimal face (default), the same left at a vertex of it, or the
        batched interior-point reference (:func:`mosaic2d.engine.lp.batched_lp`).
    max_rotation : float
        Bound on ``|theta|`` per solve; 0 keeps every tile's angle (only
        translation and scale are optimised, as in the anisotropic mode of
        section 7.1).

    Returns
    -------
    Containment
        A tile is never shrunk (``s >= 1``): the current pose is feasible.
    """
    n = len(centers)
    if pairs is None:
        pairs = nearest_pairs(local + centers[owner], owner, start, end, label)
    direction = np.zeros(n)
    for r in range(rounds):
        x = _solve_lp(local, owner, centers, start, end, pairs, margin, max_scale, direction, n, solver, max_rotation)
        a, b, t = x[:, 0], x[:, 1], x[:, 2:]
        if r == rounds - 1:
            break
        direction = np.arctan2(b, a)
        moved = np.einsum("mij,mj->mi", _similarity(a, b)[owner], local) + centers[owner] + t[owner]
        more = nearest_pairs(moved, owner, start, end, label)
        pairs = _unique_pairs(np.vstack([pairs, more]), len(start))
    scale = np.hypot(a, b)
    grow = scale >= 1.0
    return Containment(np.where(grow, scale, 1.0), np.where(grow, np.arctan2(b, a), 0.0),
                       np.where(grow[:, None], t, 0.0))


def _similarity(a, b):
    return np.stack([np.stack([a, -b], -1), np.stack([b, a], -1)], -2)


def _solve_lp(local, owner, centers, start, end, pairs, margin, max_scale, direction, n, solver, max_rotation):
    """Solve every tile's LP (Eq. 1 linearised) together; ``(n, 4)`` rows of ``(a, b, t1, t2)``.

    Each tile's problem is scaled by its radius ``R`` (translations in units
    of ``R``) so that all problems are of order one; the rows of all tiles
    go to one call of the solver.
    """
    radius = np.zeros(n)
    np.maximum.at(radius, owner, np.hypot(local[:, 0], local[:, 1]))
    radius = np.maximum(radius, 1e-12)
    tan = np.tan(max_rotation)
    reach = 2.0 * max_scale
    # rotation cone |b| <= a tan(max_rotation) (b = 0 at 0), and bounds 0 <= a <= S, |b| <= S, |t'| <= reach
    fixed = np.array([[-tan, 1, 0, 0], [-tan, -1, 0, 0], [1, 0, 0, 0], [-1, 0, 0, 0], [0, 1, 0, 0], [0, -1, 0, 0],
                      [0, 0, 1, 0], [0, 0, -1, 0], [0, 0, 0, 1], [0, 0, 0, -1]], dtype=float)
    fixed_h = np.array([0, 0, max_scale, 0, max_scale, max_scale, reach, reach, reach, reach], dtype=float)
    G, h, offsets = _assemble(np.ascontiguousarray(local, dtype=np.float64), np.asarray(owner, dtype=np.int64),
                              np.ascontiguousarray(centers, dtype=np.float64),
                              np.ascontiguousarray(start, dtype=np.float64), np.ascontiguousarray(end, dtype=np.float64),
                              np.ascontiguousarray(pairs[:, 0], dtype=np.int64),
                              np.ascontiguousarray(pairs[:, 1], dtype=np.int64),
                              np.asarray(margin, dtype=np.float64), radius, fixed, fixed_h)
    cost = np.c_[np.cos(direction), np.sin(direction), np.zeros(n), np.zeros(n)]
    # the current pose (identity) is feasible: where the active-set walk starts, and the fallback
    identity = np.tile([1.0, 0.0, 0.0, 0.0], (n, 1))
    if solver == "ipm":
        x = _solve_ipm(G, h, offsets, cost, identity)
    elif solver in ("active-set", "vertex"):
        x = active_set_lp(G, h, offsets, cost, identity, centre=solver == "active-set")
    else:
        raise ValueError(f"unknown LP solver {solver!r}")
    x[:, 2:] *= radius[:, None]
    return x


@njit(cache=True, error_model="numpy")
def _assemble(local, owner, centers, start, end, s_idx, e_idx, margin, radius, fixed, fixed_h):
    """Constraint rows ``G x <= h`` of all tiles, grouped by tile (CSR ``offsets``), the ``fixed`` rows last.

    Pair ``(sample, edge)`` gives ``n . (A p + c + R t' - e0) >= m`` with
    ``A = [[a, -b], [b, a]]``, divided by the tile radius ``R``; ``m`` is
    the margin, or the current distance where that is smaller (the current
    pose stays feasible). An edge whose line is behind the sample faces away
    from it and gives no constraint.
    """
    P, n, F = len(s_idx), len(centers), len(fixed)
    dist = np.empty(P)
    nrm = np.empty((P, 2))
    count = np.zeros(n, dtype=np.int64)
    for j in range(P):
        s, e = s_idx[j], e_idx[j]
        t = owner[s]
        ex, ey = end[e, 0] - start[e, 0], end[e, 1] - start[e, 1]
        length = np.sqrt(ex * ex + ey * ey)
        nx, ny = -ey / length, ex / length
        d = (local[s, 0] + centers[t, 0] - start[e, 0]) * nx + (local[s, 1] + centers[t, 1] - start[e, 1]) * ny
        dist[j], nrm[j, 0], nrm[j, 1] = d, nx, ny
        if d >= 0:
            count[t] += 1
    offsets = np.zeros(n + 1, dtype=np.int64)
    for t in range(n):
        offsets[t + 1] = offsets[t] + count[t] + F
    G = np.empty((offsets[n], 4))
    h = np.empty(offsets[n])
    cursor = offsets[:n].copy()
    for j in range(P):
        if not dist[j] >= 0:
            continue
        s, e = s_idx[j], e_idx[j]
        t = owner[s]
        R = radius[t]
        nx, ny = nrm[j, 0], nrm[j, 1]
        px, py = local[s, 0], local[s, 1]
        r = cursor[t]
        cursor[t] += 1
        G[r, 0] = -(nx * px + ny * py) / R
        G[r, 1] = -(ny * px - nx * py) / R
        G[r, 2] = -nx
        G[r, 3] = -ny
        h[r] = (nx * (centers[t, 0] - start[e, 0]) + ny * (centers[t, 1] - start[e, 1]) - min(margin[t], dist[j])) / R
    for t in range(n):
        for f in range(F):
            G[cursor[t] + f] = fixed[f]
            h[cursor[t] + f] = fixed_h[f]
    return G, h, offsets


def _solve_ipm(G, h, offsets, cost, identity):
    """The reference interior-point path: padded batches of similar row count (:func:`mosaic2d.engine.lp.batched_lp`)."""
    n = len(cost)
    counts = np.diff(offsets)
    tile = np.repeat(np.arange(n), counts)
    rank = np.arange(len(tile)) - np.repeat(offsets[:-1], counts)
    x = np.empty((n, 4))
    # tiles in buckets of similar row count, so that padding to a common width wastes little work
    order = np.argsort(counts, kind="stable")
    for bucket in np.array_split(order, max(1, min(4, n // 64))):
        if len(bucket) == 0:
            continue
        width = int(counts[bucket].max(initial=0))
        Gb = np.zeros((len(bucket), width, 4))
        hb = np.ones((len(bucket), width))
        where = np.full(n, -1)
        where[bucket] = np.arange(len(bucket))
        mine = where[tile] >= 0
        Gb[where[tile[mine]], rank[mine]] = G[mine]
        hb[where[tile[mine]], rank[mine]] = h[mine]
        x[bucket] = batched_lp(Gb, hb, cost[bucket], fallback=identity[bucket])
    return x


def container_edges(container, spacing: float) -> tuple[np.ndarray, np.ndarray]:
    """Directed boundary edges of a polygon, interior on the left, at most ``spacing`` long.

    Returns ``(start (K, 2), end (K, 2))``: the exterior counter-clockwise,
    holes clockwise, each ring resampled so edges stay short (their Voronoi
    assignment to samples is then local).
    """
    import shapely

    from ..geometry import resample_ring

    poly = shapely.orient_polygons(container)
    starts = []
    for part in shapely.get_parts(poly):
        for ring in [part.exterior, *part.interiors]:
            v = np.asarray(ring.coords)[:-1]
            length = float(np.linalg.norm(np.roll(v, -1, axis=0) - v, axis=1).sum())
            starts.append(resample_ring(v, int(np.ceil(length / spacing))))
    ends = [np.roll(s, -1, axis=0) for s in starts]
    return np.vstack(starts), np.vstack(ends)


def largest_inside(vertices: np.ndarray, container, center, angle: float = 0.0, scale: float | None = None,
                   samples: int = 40, steps: int = 30, margin: float = 0.02) -> tuple[float, float, np.ndarray]:
    """Extremal polygon containment of one tile in one polygon (section 5.4).

    Starting from a pose inside ``container``, repeat the LP step of
    :func:`solve` (each step: ``|dtheta| <= pi/6``, ``E_i`` recomputed),
    accepting a step only if the exact tile polygon stays inside the
    container (shapely), until the scale stops growing.

    Parameters
    ----------
    vertices : (k, 2) float
        The meta object, centroid at the origin.
    container : shapely Polygon
        The cell (holes allowed, concave allowed).
    center : (2,) float
        Initial position of the tile's centroid; must lie inside the container.
    angle, scale : float
        Initial rotation and scale; the default scale is small enough for
        the tile to fit around ``center`` (found by halving).
    samples : int
        Boundary samples of the tile.
    steps : int
        Maximal number of LP steps.
    margin : float
        Sample clearance from the container edges, in units of the tile's sample spacing.

    Returns
    -------
    scale, angle, center
        The largest copy found; its polygon is inside ``container``.
    """
    import shapely
    from shapely.geometry import Polygon

    from ..geometry import resample_ring, ring_spacing, similarity

    ring = resample_ring(np.asarray(vertices, dtype=np.float64), samples)
    center = np.asarray(center, dtype=np.float64)
    shapely.prepare(container)

    def fits(s, a, c):
        return bool(container.covers(Polygon(similarity(ring, s, a, c))))

    if scale is None:
        scale = 0.5 * np.sqrt(container.area)
    while not fits(scale, angle, center):
        scale *= 0.5
        if scale < 1e-12:
            raise ValueError("the initial center is not inside the container")
    spacing = ring_spacing(ring)
    for _ in range(steps):
        start, end = container_edges(container, max(spacing * scale, 1e-9 * np.sqrt(container.area)))
        local = similarity(ring, scale, angle, (0.0, 0.0))
        res = solve(local, np.zeros(len(ring), dtype=int), center[None], start, end,
                    np.zeros(len(start), dtype=int), np.array([margin * spacing * scale]))
        s_new = scale * res.scale[0]
        a_new = angle + res.rotation[0]
        c_new = center + res.translation[0]
        if s_new <= scale * (1 + 1e-6) or not fits(s_new, a_new, c_new):
            break
        scale, angle, center = s_new, a_new, c_new
    return float(scale), float(angle), center
