"""Square tiles T(p, phi): corners, pixel footprints, fit in the image, and the overlap table.

The overlap lookup table of section 6.2.1 tells in constant time whether two
tiles overlap from their relative centre offset and their two orientations.
"""

from __future__ import annotations

import numpy as np

from mosaic2d.picture.orientation import orientations

#: A pair of tiles counts as overlapping when the separating-axis test finds a
#: penetration deeper than this (pixels). The intersection of two convex tiles lies
#: in a slab of that width, so its area is at most ``PENETRATION * sqrt(2) * t``:
#: far below the layout checker's tolerance, while exactly touching tiles (a
#: perfect axis-aligned packing) stay allowed.
PENETRATION = 1e-9


def corners(centers: np.ndarray, angles: np.ndarray, tile_size: float) -> np.ndarray:
    """Corners of squares, ``(m, 4, 2)``, counter-clockwise in ``(x, y)`` (positive shoelace area)."""
    c, s = np.cos(angles)[:, None], np.sin(angles)[:, None]
    h = 0.5 * tile_size
    local = np.array([[-h, -h], [h, -h], [h, h], [-h, h]])
    x = centers[:, None, 0] + c * local[:, 0] - s * local[:, 1]
    y = centers[:, None, 1] + s * local[:, 0] + c * local[:, 1]
    return np.stack([x, y], axis=-1)


def reach(tile_size: int) -> int:
    """Largest centre offset (per axis) at which two tiles can overlap: ``ceil(sqrt(2) t)``."""
    return int(np.ceil(np.sqrt(2.0) * tile_size))


def overlap_table(tile_size: int, n_orientations: int) -> np.ndarray:
    """``table[k1, k2, dy + r, dx + r]``: tiles (labels k1, k2) at centre offset (dx, dy) overlap.

    Exact separating-axis test of two squares (section 6.2.1 lookup table), with
    ``r = reach(tile_size)``; offsets beyond ``r`` never overlap.
    """
    r = reach(tile_size)
    phi = orientations(n_orientations)
    axes = np.stack([np.cos(phi), np.sin(phi)], axis=1)  # first side direction of each label
    axes = np.concatenate([axes, axes @ np.array([[0.0, 1.0], [-1.0, 0.0]])], axis=0)  # (2n, 2) unit normals
    d = np.arange(-r, r + 1, dtype=np.float64)
    off = np.stack(np.meshgrid(d, d, indexing="ij")[::-1], axis=-1)  # (2r+1, 2r+1, 2) as (dx, dy)
    half = 0.5 * tile_size
    # projection half-width of a square with label k onto axis a: h (|cos| + |sin|) of the angle between
    support = half * (np.abs(axes[:, None, :] @ axes[:n_orientations].T[None]).squeeze(1)
                      + np.abs(axes[:, None, :] @ axes[n_orientations:].T[None]).squeeze(1))  # (2n axes, n labels)
    proj = np.abs(off @ axes.T)  # (2r+1, 2r+1, 2n)
    n = n_orientations
    table = np.ones((n, n, 2 * r + 1, 2 * r + 1), dtype=bool)
    for k1 in range(n):
        for side in (k1, k1 + n):  # the two axes of tile 1
            table[k1] &= (support[side][k1] + support[side][:, None, None] - proj[None, :, :, side]) > PENETRATION
    for k2 in range(n):
        for side in (k2, k2 + n):  # the two axes of tile 2
            table[:, k2] &= (support[side][:, None, None] + support[side][k2] - proj[None, :, :, side]) > PENETRATION
    return table


def fits(rows: int, cols: int, tile_size: int, n_orientations: int) -> np.ndarray:
    """``(n, rows, cols) bool``: the tile centred at pixel corner (col, row) lies inside the image."""
    phi = orientations(n_orientations)
    ext = 0.5 * tile_size * (np.abs(np.cos(phi)) + np.abs(np.sin(phi)))[:, None] + 1e-9
    ok_r = (np.arange(rows)[None] >= ext) & (np.arange(rows)[None] <= rows - ext)
    ok_c = (np.arange(cols)[None] >= ext) & (np.arange(cols)[None] <= cols - ext)
    return ok_r[:, :, None] & ok_c[:, None, :]


def footprints(tile_size: int, n_orientations: int) -> list[np.ndarray]:
    """Per label, the ``(m, 2)`` pixel offsets ``(drow, dcol)`` whose centres lie in the tile T(p, phi)."""
    r = reach(tile_size)
    d = np.arange(-r, r + 1)
    dr, dc = (a.ravel() for a in np.meshgrid(d, d, indexing="ij"))
    px, py = dc + 0.5, dr + 0.5
    out = []
    for phi in orientations(n_orientations):
        c, s = np.cos(phi), np.sin(phi)
        lu, lv = c * px + s * py, -s * px + c * py
        inside = (np.abs(lu) <= 0.5 * tile_size) & (np.abs(lv) <= 0.5 * tile_size)
        out.append(np.stack([dr[inside], dc[inside]], axis=1))
    return out
