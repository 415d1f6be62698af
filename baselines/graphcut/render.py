"""Visibility map v* and phi* to a :class:`mosaic2d.layout.Layout` of coloured rotated squares."""

from __future__ import annotations

import numpy as np

from mosaic2d.layout import Layout, PlacedTile
from mosaic2d.picture.colour import colour_means
from mosaic2d.plane import rectangle

from mosaic2d.picture.orientation import orientations
from .tiles import corners, footprints


def tile_colors(image: np.ndarray, centres: np.ndarray, labels: np.ndarray, tile_size: int,
                n_orientations: int) -> np.ndarray:
    """Mean RGB of the pixels each tile covers (section 5: colour of T(p, phi)), ``(m, 3) int``."""
    rows, cols = image.shape[:2]
    rgb, owner = [], []
    for k, offs in enumerate(footprints(tile_size, n_orientations)):
        sel = np.flatnonzero(labels == k)
        rr = np.clip(centres[sel, 0, None] + offs[None, :, 0], 0, rows - 1)
        cc = np.clip(centres[sel, 1, None] + offs[None, :, 1], 0, cols - 1)
        rgb.append(image[rr, cc, :3].reshape(-1, 3))
        owner.append(np.repeat(sel, len(offs)))
    return colour_means(np.concatenate(rgb), np.concatenate(owner), len(centres))


def to_layout(image: np.ndarray, visible: np.ndarray, labels: np.ndarray, tile_size: int, n_orientations: int,
              *, seed: int | None, params: dict, stats: dict) -> Layout:
    """One square tile (shape ``"square"``, scale = side) per visible pixel, in pixel coordinates."""
    rows, cols = visible.shape
    centres = np.argwhere(visible)
    lab = labels[centres[:, 0], centres[:, 1]]
    angles = orientations(n_orientations)[lab]
    xy = centres[:, ::-1].astype(np.float64)  # (x, y) = (col, row)
    polys = corners(xy, angles, tile_size)
    colors = tile_colors(image, centres, lab, tile_size, n_orientations)
    tiles = [PlacedTile("square", polys[i], float(tile_size), float(angles[i]), xy[i], tuple(int(c) for c in colors[i]))
             for i in range(len(centres))]
    return Layout(rectangle(cols, rows), tiles, method="graphcut", seed=seed, params=params, stats=stats)
