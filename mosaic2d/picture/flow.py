"""The edge-following field of a picture for tile axes (Liu et al. 2010, section 6.1, for elongated tiles).

Liu et al. orient square tiles by minimising E^o (Eq. 10): a data term per
pixel and label, plus ``w_s |phi_p - phi_q|`` over all pixel pairs within
``sqrt(2) tSize``, by alpha-expansion. The field here is the same energy and
the same minimiser (:mod:`mosaic2d.picture.orientation`) with labels modulo pi
(a tile's principal axis) and a data term for an axis instead of a square's
four sides: a tile at ``p`` whose axis points along ``d(phi) = (cos phi,
sin phi)`` pays ``w_v`` times the root-mean-square colour derivative along
``d`` over the tile (Eq. 7's gradient penalty made directional),

    D_p(phi) = w_v tSize^2 sqrt(d^T J_p d),   J_p = G_(tSize/2) * sum_c grad I_c grad I_c^T,

the structure tensor of the picture over a tile (8-bit colour, Sobel / 8
derivatives per pixel, as in :func:`baselines.graphcut.energy.data_term`). Along
a straight edge of contrast ``g`` it is ``w_v tSize^2 g |sin(phi - theta)|``
with ``theta`` the edge tangent: lowest for an axis along the edge. Where the
picture is flat the data term vanishes and the smoothness term carries the
direction of the nearest strong edges into the region, as Liu's field does.
"""

from __future__ import annotations

import numpy as np
from scipy.ndimage import map_coordinates

from .orientation import orientation_field, orientations, refine_field

#: Period of a principal axis: a tile with a two-fold symmetry looks the same turned by pi.
AXIS_PERIOD = np.pi
#: Labels of the field over [0, pi) (Liu et al. use 32 over [0, pi/2)).
LABELS = 32
#: Weights of the data term (Liu et al.'s w_v of Eq. 7) and of the smoothness (w_s of Eq. 9), section 7.
W_AXIS = 20.0
W_SMOOTH = 20.0


def axis_cost(image: np.ndarray, tile_size: int, n: int = LABELS, w_v: float = W_AXIS) -> np.ndarray:
    """``D_p(phi)`` for every pixel and axis label (see the module docstring), ``(n, rows, cols) float32``.

    Angles are in the picture's ``(x, y) = (col, row)`` coordinates, as tile angles are.
    """
    import cv2

    rgb = np.asarray(image[..., :3], dtype=np.float32)
    gx = cv2.Sobel(rgb, cv2.CV_32F, 1, 0, ksize=3, borderType=cv2.BORDER_REPLICATE) / 8.0
    gy = cv2.Sobel(rgb, cv2.CV_32F, 0, 1, ksize=3, borderType=cv2.BORDER_REPLICATE) / 8.0
    sigma = 0.5 * float(tile_size)
    jxx, jxy, jyy = (cv2.GaussianBlur(np.ascontiguousarray(a.sum(axis=2)), (0, 0), sigma)
                     for a in (gx * gx, gx * gy, gy * gy))
    phi = orientations(n, AXIS_PERIOD).astype(np.float32)
    c, s = np.cos(phi)[:, None, None], np.sin(phi)[:, None, None]
    along = c * c * jxx[None] + 2 * c * s * jxy[None] + s * s * jyy[None]
    return (w_v * float(tile_size) ** 2) * np.sqrt(np.maximum(along, 0.0))


def edge_field(image: np.ndarray, tile_size: float, *, n: int = LABELS, w_v: float = W_AXIS, w_s: float = W_SMOOTH,
               seed: int = 0, refine_sweeps: int = 2) -> np.ndarray:
    """The axis angle per pixel that follows the picture's edges, ``(rows, cols) float`` in ``[0, pi)``.

    E^o (Eq. 10) with :func:`axis_cost` and labels modulo pi, minimised as the
    classic mosaics do: alpha-expansion on a block lattice of one tile
    (:func:`~mosaic2d.picture.orientation.orientation_field`), then pixel sweeps
    on the full neighbourhood (:func:`~mosaic2d.picture.orientation.refine_field`).
    """
    t = max(2, int(round(float(tile_size))))
    cost = axis_cost(image, t, n, w_v)
    rng = np.random.default_rng(seed)
    labels, _ = orientation_field(cost, t, w_s=w_s, stride=t, rng=rng, period=AXIS_PERIOD)
    if refine_sweeps:
        labels, _ = refine_field(labels, cost, t, w_s, sweeps=refine_sweeps, period=AXIS_PERIOD)
    return orientations(n, AXIS_PERIOD)[labels]


def axis_vectors(field: np.ndarray) -> np.ndarray:
    """An axis field ``(rows, cols)`` as the vectors ``(cos 2 phi, sin 2 phi)``, ``(2, rows, cols)``.

    An axis and its reverse are one vector, so these interpolate
    (:func:`field_at`); made once per field, not at every lookup.
    """
    return np.stack([np.cos(2 * field), np.sin(2 * field)])


def field_at(vectors: np.ndarray, points: np.ndarray) -> np.ndarray:
    """The axis angle at ``(x, y)`` points of a field given as :func:`axis_vectors`, ``(m,)`` in ``[0, pi)``.

    Bilinear on the vectors, the nearest pixel beyond the border.
    """
    points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    coords = [points[:, 1], points[:, 0]]
    c = map_coordinates(vectors[0], coords, order=1, mode="nearest")
    s = map_coordinates(vectors[1], coords, order=1, mode="nearest")
    return np.mod(0.5 * np.arctan2(s, c), np.pi)


def principal_axes(rings) -> tuple[np.ndarray, np.ndarray]:
    """Principal axis angle and elongation of polygons, from their second moments of area.

    Parameters
    ----------
    rings : sequence of (k, 2) float
        Simple polygons (either orientation).

    Returns
    -------
    angles : (n,) float
        Direction of the largest second moment (the long axis), in ``[0, pi)``.
    elongation : (n,) float
        ``sqrt(largest / smallest)`` principal moment: 1 for a disc or a square.
    """
    angles, elongation = [], []
    for ring in rings:
        p = np.asarray(ring, dtype=np.float64)[:, :2]
        q = np.roll(p, -1, axis=0)
        cross = p[:, 0] * q[:, 1] - q[:, 0] * p[:, 1]
        area = 0.5 * cross.sum()
        c = ((p + q) * cross[:, None]).sum(axis=0) / (6.0 * area)
        p, q = p - c, q - c
        cross = p[:, 0] * q[:, 1] - q[:, 0] * p[:, 1]
        sxx = (cross * (p[:, 0] ** 2 + p[:, 0] * q[:, 0] + q[:, 0] ** 2)).sum() / 12.0
        syy = (cross * (p[:, 1] ** 2 + p[:, 1] * q[:, 1] + q[:, 1] ** 2)).sum() / 12.0
        sxy = (cross * (p[:, 0] * q[:, 1] + 2 * p[:, 0] * p[:, 1] + 2 * q[:, 0] * q[:, 1]
                        + q[:, 0] * p[:, 1])).sum() / 24.0
        sxx, syy, sxy = (v * np.sign(area) for v in (sxx, syy, sxy))
        angles.append(np.mod(0.5 * np.arctan2(2 * sxy, sxx - syy), np.pi))
        root = np.hypot(0.5 * (sxx - syy), sxy)
        big, small = 0.5 * (sxx + syy) + root, 0.5 * (sxx + syy) - root
        elongation.append(np.sqrt(big / small) if small > 0 else np.inf)
    return np.array(angles), np.array(elongation)


def aligned_tiles(tiles):
    """The tile set turned so that every meta object's principal axis is its x axis, and the turns.

    Returns
    -------
    TileSet
        Same names and order; tile ``k`` turned by ``-turns[k]`` about its centroid.
    turns : (k,) float
        Each meta object's principal-axis angle (:func:`principal_axes`): a
        tile of the turned set at angle ``a`` is the original at ``a - turns[k]``.
    """
    from ..tiles import MetaTile, TileSet

    turns, _ = principal_axes([t.vertices for t in tiles])
    turned = []
    for tile, theta in zip(tiles, turns):
        c, s = np.cos(theta), np.sin(theta)
        turned.append(MetaTile(tile.name, tile.vertices @ np.array([[c, -s], [s, c]])))
    return TileSet(tiles.name, tuple(turned)), turns
