"""Tile orientation fields by alpha-expansion (Liu et al. 2010, section 6.1, Eq. 10).

:func:`orientation_field` runs alpha-expansion on E^o (on every pixel, or on a block
lattice whose energy is E^o restricted to block-constant fields); :func:`refine_field`
lowers the full per-pixel E^o of a field further; :func:`full_field_energy` evaluates
it. The neighbourhood choice and its measured effect are in the Notes of
:func:`orientation_field`.

Labels are ``n`` angles of one period: ``pi / 2`` for the paper's square tiles (Eq. 9,
the default), ``pi`` for the principal axis of a tile with a two-fold symmetry
(:mod:`mosaic2d.picture.flow`). The smoothness ``|phi_p - phi_q|`` modulo any period
is a metric (the proof of Eq. 11 carries over with ``pi / 2`` replaced by the period),
so alpha-expansion applies to both. The data term is the caller's
(:func:`baselines.graphcut.energy.data_term` for square tiles).
"""

from __future__ import annotations

import cv2
import maxflow
import numpy as np
from scipy import ndimage

#: The period of square-tile orientations (Eq. 9).
QUARTER = np.pi / 2


def orientations(n: int, period: float = QUARTER) -> np.ndarray:
    """The label set Phi = {period / n * i, i = 0..n-1} (section 5: period pi/2), radians."""
    return np.arange(n, dtype=np.float64) * (period / n)


def angle_distance(a: np.ndarray, b: np.ndarray, period: float = QUARTER) -> np.ndarray:
    """``|a - b|`` modulo ``period`` (Eq. 9 for pi/2), elementwise, in ``[0, period / 2]``."""
    d = np.abs(np.asarray(a, dtype=np.float64) - np.asarray(b, dtype=np.float64)) % period
    return np.minimum(d, period - d)


def label_distance(n: int, period: float = QUARTER) -> np.ndarray:
    """``(n, n)`` matrix of Eq. 9 between the labels of :func:`orientations`."""
    phi = orientations(n, period)
    return angle_distance(phi[:, None], phi[None, :], period)


def neighbourhood(radius: float) -> np.ndarray:
    """Half of the lattice offsets ``(dy, dx)`` with ``0 < |(dy, dx)| <= radius`` (each pair once)."""
    r = int(np.floor(radius))
    d = np.arange(-r, r + 1)
    dy, dx = (a.ravel() for a in np.meshgrid(d, d, indexing="ij"))
    keep = (dy * dy + dx * dx <= radius * radius + 1e-9) & ((dy > 0) | ((dy == 0) & (dx > 0)))
    return np.stack([dy[keep], dx[keep]], axis=1)


def _pairs(shape: tuple[int, int], off: tuple[int, int]) -> tuple[tuple[slice, slice], tuple[slice, slice]]:
    """Slices selecting the nodes ``p`` and ``q = p + off`` of every in-grid pair."""
    dy, dx = off
    rows, cols = shape
    p = (slice(0, rows - dy), slice(max(0, -dx), cols - max(0, dx)))
    q = (slice(dy, rows), slice(max(0, dx), cols - max(0, -dx)))
    return p, q


def _weights(w_s: float | np.ndarray, offsets: np.ndarray) -> np.ndarray:
    """Per-offset pair weights: a scalar ``w_s`` for every offset, or one weight per offset."""
    return np.broadcast_to(np.asarray(w_s, dtype=np.float64), (len(offsets),))


def field_energy(labels: np.ndarray, cost: np.ndarray, vdist: np.ndarray, offsets: np.ndarray,
                 w_s: float | np.ndarray) -> float:
    """E^o of Eq. 10 on the lattice: data plus ``w * |dphi|`` over every neighbour pair.

    ``w_s`` is one weight for all offsets, or one weight per offset (the block lattice
    of :func:`block_pair_weights`).
    """
    e = float(np.take_along_axis(cost, labels[None], axis=0).sum())
    for off, w in zip(offsets, _weights(w_s, offsets)):
        p, q = _pairs(labels.shape, tuple(off))
        e += w * float(vdist[labels[p], labels[q]].sum())
    return e


def expansion_move(labels: np.ndarray, alpha: int, cost: np.ndarray, vdist: np.ndarray, offsets: np.ndarray,
                   w_s: float | np.ndarray) -> np.ndarray:
    """Optimal alpha-expansion of ``labels`` by one min-cut (Boykov, Veksler, Zabih 2001).

    Node ``x = 1`` (sink side) takes ``alpha``. A pair with current labels (a, b) costs
    ``A = V(a, b)``, ``B = V(a, alpha)``, ``C = V(alpha, b)``, ``0`` for (00, 01, 10, 11),
    written as ``A (1 - x_p) + C x_p - C x_q + (B + C - A) (1 - x_p) x_q``; the last
    coefficient is >= 0 because Eq. 9 is a metric (the paper's Eq. 11).
    """
    shape = labels.shape
    u0 = np.take_along_axis(cost, labels[None], axis=0)[0].astype(np.float64)  # keep
    u1 = cost[alpha].astype(np.float64).copy()  # switch
    g = maxflow.Graph[float]()
    ids = g.add_grid_nodes(shape)
    for (dy, dx), w in zip(offsets, _weights(w_s, offsets)):
        p, q = _pairs(shape, (dy, dx))
        a, b = labels[p], labels[q]
        va, vb, vc = w * vdist[a, b], w * vdist[a, alpha], w * vdist[alpha, b]
        u0[p] += va
        u1[p] += vc
        u1[q] -= vc
        lam = np.zeros(shape)
        lam[p] = np.maximum(vb + vc - va, 0.0)
        struct = np.zeros((2 * abs(dy) + 1, 2 * abs(dx) + 1))
        struct[abs(dy) + dy, abs(dx) + dx] = 1.0
        g.add_grid_edges(ids, weights=lam, structure=struct, symmetric=False)
    low = np.minimum(u0, u1)
    g.add_grid_tedges(ids, u1 - low, u0 - low)  # source cap paid on the sink side (x = 1), sink cap on x = 0
    g.maxflow()
    switch = g.get_grid_segments(ids)
    return np.where(switch, alpha, labels)


def block_cost(cost: np.ndarray, stride: int) -> np.ndarray:
    """Data term of a field constant on ``stride x stride`` blocks: ``sum_{p in block} D_p``, ``(n, R, C)``.

    Blocks start at pixel (0, 0); the last row/column of blocks may be partial.
    """
    n, rows, cols = cost.shape
    nr, nc = -(-rows // stride), -(-cols // stride)
    pad = np.zeros((n, nr * stride, nc * stride), dtype=np.float64)
    pad[:, :rows, :cols] = cost
    return pad.reshape(n, nr, stride, nc, stride).sum(axis=(2, 4))


def block_pair_weights(tile_size: int, stride: int, w_s: float) -> tuple[np.ndarray, np.ndarray]:
    """Block offsets and weights that make the lattice E^o equal Eq. 10 for block-constant fields.

    For a field constant on ``stride x stride`` blocks, the pixel pairs of N (distance
    ``<= sqrt(2) * tile_size``) inside one block cost nothing and the pairs between
    blocks ``A`` and ``A + (a, b)`` all cost ``w_s |phi_A - phi_B|``; the weight of block
    offset ``(a, b)`` is ``w_s`` times the number of such pixel pairs,
    ``sum_{|d| <= rho} (s - |d_y - a s|)^+ (s - |d_x - b s|)^+``.

    Returns
    -------
    offsets : (m, 2) int
        Half of the block offsets ``(a, b)`` with a positive count (each pair once).
    weights : (m,) float
    """
    rho = np.sqrt(2.0) * tile_size
    s = int(stride)
    r = int(np.floor(rho))
    d = np.arange(-r, r + 1)
    dy, dx = np.meshgrid(d, d, indexing="ij")
    inside = dy * dy + dx * dx <= rho * rho + 1e-9
    dy, dx = dy[inside], dx[inside]
    m = int(np.ceil((r + s - 1) / s))
    offs, wts = [], []
    for a in range(0, m + 1):
        for b in range(-m, m + 1):
            if a == 0 and b <= 0:
                continue
            count = (np.clip(s - np.abs(dy - a * s), 0, None) * np.clip(s - np.abs(dx - b * s), 0, None)).sum()
            if count > 0:
                offs.append((a, b))
                wts.append(w_s * float(count))
    return np.array(offs, dtype=np.intp).reshape(-1, 2), np.array(wts)


def full_field_energy(labels: np.ndarray, cost: np.ndarray, tile_size: int, w_s: float,
                      period: float = QUARTER) -> float:
    """E^o of Eq. 10 on every pixel with the paper's neighbourhood (all pairs within ``sqrt(2) tSize``)."""
    n = cost.shape[0]
    return field_energy(labels, cost, label_distance(n, period), neighbourhood(np.sqrt(2.0) * tile_size), w_s)


def neighbour_label_costs(labels: np.ndarray, n: int, tile_size: int, period: float = QUARTER) -> np.ndarray:
    """``S[a, p] = sum_{q in N(p)} |a - phi_q|_(pi/2)`` over the paper's neighbourhood, ``(n, rows, cols)``.

    One disc correlation per label of the one-hot field (pixels outside the image
    have no neighbours), then the Eq. 9 label-distance matrix; E^o of the field is
    ``sum_p D_p(phi_p) + w_s / 2 * sum_p S[phi_p, p]``.
    """
    rows, cols = labels.shape
    rho = np.sqrt(2.0) * tile_size
    r = int(np.floor(rho))
    d = np.arange(-r, r + 1)
    kernel = ((d[:, None] ** 2 + d[None, :] ** 2) <= rho * rho + 1e-9).astype(np.float32)
    kernel[r, r] = 0.0
    counts = np.empty((n, rows * cols), dtype=np.float32)
    for b in range(n):
        counts[b] = cv2.filter2D((labels == b).astype(np.float32), -1, kernel,
                                 borderType=cv2.BORDER_CONSTANT).reshape(-1)
    return (label_distance(n, period).astype(np.float32) @ counts).reshape(n, rows, cols)


def refine_field(labels: np.ndarray, cost: np.ndarray, tile_size: int, w_s: float, *,
                 sweeps: int = 4, period: float = QUARTER) -> tuple[np.ndarray, list[float]]:
    """Pixel-level refinement of a field on the full E^o of Eq. 10 (every pixel, full neighbourhood).

    Each sweep sets every pixel to its best label given its neighbours' current labels
    (``argmin_a D_p(a) + w_s S[a, p]``, :func:`neighbour_label_costs`), all pixels at
    once; a sweep is kept only if the exact full E^o decreases, and the refinement
    stops at the first sweep that does not decrease it.

    Returns the labels and the full E^o before and after each kept sweep.
    """
    n = cost.shape[0]
    s = neighbour_label_costs(labels, n, tile_size, period)
    pick = lambda lab, ss: float(np.take_along_axis(cost, lab[None], 0).sum(dtype=np.float64)  # noqa: E731
                                 + 0.5 * w_s * np.take_along_axis(ss, lab[None], 0).sum(dtype=np.float64))
    energy = pick(labels, s)
    trace = [energy]
    for _ in range(sweeps):
        new = np.argmin(cost + np.float32(w_s) * s, axis=0)
        if np.array_equal(new, labels):
            break
        s_new = neighbour_label_costs(new, n, tile_size, period)
        e = pick(new, s_new)
        if e >= energy:
            break
        labels, s, energy = new, s_new, e
        trace.append(energy)
    return labels, trace


def orientation_field(cost: np.ndarray, tile_size: int, *, w_s: float, stride: int, max_cycles: int = 4,
                      rng: np.random.Generator, progress=None,
                      init: np.ndarray | None = None, smooth_upsample: bool = True,
                      period: float = QUARTER) -> tuple[np.ndarray, list[float]]:
    """Orientation labels phi* for every pixel by alpha-expansion on E^o (Eq. 10).

    Parameters
    ----------
    cost : (n, rows, cols) float
        Data term ``D_p(phi)`` of every pixel.
    stride : int
        Lattice spacing in pixels (1 = the paper's formulation on every pixel).
    max_cycles : int
        Cycles over all labels (random order each); stops early after a cycle without improvement.
    init : (R, C) int, optional
        Initial lattice labels (default: the per-node minimum of the data term).
    smooth_upsample : bool
        Interpolate the lattice field on the circle of ``2 pi / period`` times the
        angle (default), else repeat each block's label over its pixels.
    period : float
        Period of the labels (:func:`orientations`): pi/2 for square tiles (Eq. 9).

    Returns
    -------
    labels : (rows, cols) int
        phi* label index of every pixel.
    trace : list of float
        Lattice E^o after the initial labelling and after each expansion move.

    Notes
    -----
    Neighbourhood. The paper's E^o has a node per pixel and all pairs within
    ``sqrt(2) * tSize`` (202 pair offsets per pixel for tSize 8). An expansion move
    on that graph is a dense long-range min-cut: ~5 s for 80x80 pixels and ~70 s
    for 160x160 here, hours for the paper's images. The default therefore runs
    alpha-expansion on a lattice of ``stride = tSize`` blocks whose energy is the
    paper's E^o restricted to block-constant fields (block
    sums of D, :func:`block_cost`, :func:`block_pair_weights`, each block pair weighted by ``w_s`` times the number of pixel pairs
    of N between the two blocks; equal to the full E^o of the block-constant field,
    tested), and :func:`baselines.graphcut.mosaic.classic_mosaic` then refines the
    interpolated field on every pixel with the paper's full neighbourhood
    (:func:`refine_field`, kept only while the exact full E^o decreases).

    Measured full E^o (Eq. 10, every pixel, paper's N) and the mosaic after layers
    and stitching, tile 8, seed 0; the side/tangent angle is the mean over the tiles
    centred within one tile of the circle, inside; straddling = tiles with 10-90% of
    their area inside the disc::

        image / field                   full E^o   field s  tiles  final E   side/tangent  straddling
        red disc 80 px, radius 28
          stride 8 block                -7.396e8    0.1      51    -1.624e7   0.109         0
          stride 8 block + refine       -9.161e8    0.2      50    -1.758e7   0.062         0
          stride 4 block                -7.675e8    0.2      52    -1.638e7   0.144         1
          stride 1, paper (1 cycle)     -9.161e8    193      50    -1.690e7   0.080         0
        Starry Night 1200x827, crop rows 70-150, cols 990-1070
          stride 8 block                -1.680e8    0.1      58    -2.977e6
          stride 8 block + refine       -2.2342e8   0.3      59    -3.181e6
          stride 4 block                -1.758e8    0.3      56    -3.012e6
          stride 1, paper (1 cycle)     -2.2343e8   9.0      57    -3.067e6

    (All in 8-bit colour units, see :func:`baselines.graphcut.energy.data_term`.) The refined field's
    E^o is within 0.003% of one alpha-expansion cycle on the paper's full
    neighbourhood (the latter is lower by 2.8e4 and 5.0e3), the pictures look
    alike (tiles following the circle on both sides), and it costs well under a
    second instead of minutes; the lattice alone is 19-25% higher in E^o. So the
    default is the block lattice at ``stride = tSize`` plus refinement; the
    deviation from the paper is that the expansion moves are made on the block
    lattice and only the final per-pixel sweeps use the pixel graph
    (``stride=1`` runs the paper's moves, slowly).
    """
    n, rows, cols = cost.shape
    vdist = label_distance(n, period)
    lat = block_cost(cost, stride) if stride > 1 else np.asarray(cost, dtype=np.float64)
    if stride > 1:
        offsets, w_pair = block_pair_weights(tile_size, stride, w_s)
    else:
        offsets, w_pair = neighbourhood(np.sqrt(2.0) * tile_size), w_s
    centre = (stride - 1) / 2.0
    labels = np.argmin(lat, axis=0) if init is None else np.asarray(init, dtype=np.intp).copy()
    energy = field_energy(labels, lat, vdist, offsets, w_pair)
    trace = [energy]
    if progress is not None:
        progress.stage("orientation field (alpha-expansion)", total=max_cycles * n)
    for _ in range(max_cycles):
        improved = False
        for alpha in rng.permutation(n):
            proposal = expansion_move(labels, int(alpha), lat, vdist, offsets, w_pair)
            e = field_energy(proposal, lat, vdist, offsets, w_pair)
            if e < energy:
                labels, energy, improved = proposal, e, True
            trace.append(energy)
            if progress is not None:
                progress.advance(energy=energy)
        if not improved:
            break
    if stride == 1:
        return labels, trace
    if not smooth_upsample:
        return np.repeat(np.repeat(labels, stride, 0), stride, 1)[:rows, :cols], trace
    return upsample(labels, n, stride, (rows, cols), centre, period), trace


def upsample(labels: np.ndarray, n: int, stride: int, shape: tuple[int, int], centre: float,
             period: float = QUARTER) -> np.ndarray:
    """Lattice labels to every pixel: bilinear on ``(cos k phi, sin k phi)``, ``k = 2 pi / period``, nearest label.

    Lattice node ``(i, j)`` sits at pixel ``(i * stride + centre, j * stride + centre)``.
    """
    if stride == 1:
        return labels
    o = centre
    turns = 2.0 * np.pi / period
    phik = turns * orientations(n, period)[labels]
    rr, cc = np.mgrid[0:shape[0], 0:shape[1]].astype(np.float64)
    coords = [(rr - o) / stride, (cc - o) / stride]
    cx = ndimage.map_coordinates(np.cos(phik), coords, order=1, mode="nearest")
    sy = ndimage.map_coordinates(np.sin(phik), coords, order=1, mode="nearest")
    ang = np.mod(np.arctan2(sy, cx), 2 * np.pi) / turns
    return np.rint(ang / (period / n)).astype(np.intp) % n
