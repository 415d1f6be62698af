"""Tiles against the pixels of a picture: which pixels each tile covers, and its colour.

Pixel ``(row, col)`` is centred at ``(x, y) = (col, row)`` (see
:mod:`mosaic2d.image_domain`); a pixel belongs to a tile when its centre
lies inside the tile's polygon.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from skimage.draw import polygon as fill_polygon

#: ``--colour`` choices.
COLOUR_STATISTICS = ("mean", "median")


def tile_index_map(polygons, shape: tuple[int, int]) -> np.ndarray:
    """The tile covering each pixel centre, ``(rows, cols) int32``, -1 where none does.

    Parameters
    ----------
    polygons : sequence of (k, 2) float
        Tile outlines in pixel coordinates (tiles do not overlap).
    shape : (rows, cols)
    """
    index = np.full(shape, -1, dtype=np.int32)
    for k, ring in enumerate(polygons):
        ring = np.asarray(ring, dtype=np.float64)
        rr, cc = fill_polygon(ring[:, 1], ring[:, 0], shape)
        index[rr, cc] = k
    return index


def tile_colours(image: np.ndarray, index: np.ndarray, centers: np.ndarray, statistic: str = "mean") -> np.ndarray:
    """Per tile, the mean or median RGB of the pixels it covers, ``(n, 3) int``.

    A tile too small to cover a pixel centre takes the pixel under its centre.
    """
    if statistic not in COLOUR_STATISTICS:
        raise ValueError(f"statistic must be one of {COLOUR_STATISTICS}, got {statistic!r}")
    rgb = np.asarray(image[..., :3], dtype=np.float64)
    centers = np.asarray(centers, dtype=np.float64).reshape(-1, 2)
    n = len(centers)
    covered = index >= 0
    owner, pixels = index[covered], rgb[covered]
    count = np.bincount(owner, minlength=n)
    out = np.empty((n, 3))
    if statistic == "mean":
        for ch in range(3):
            out[:, ch] = np.bincount(owner, weights=pixels[:, ch], minlength=n) / np.maximum(count, 1)
    else:
        order = np.argsort(owner, kind="stable")
        start = np.concatenate([[0], np.cumsum(count)])
        sorted_pixels = pixels[order]
        for k in np.flatnonzero(count):
            out[k] = np.median(sorted_pixels[start[k]:start[k + 1]], axis=0)
    empty = count == 0
    if empty.any():
        r = np.clip(np.rint(centers[empty, 1]).astype(int), 0, rgb.shape[0] - 1)
        c = np.clip(np.rint(centers[empty, 0]).astype(int), 0, rgb.shape[1] - 1)
        out[empty] = rgb[r, c]
    return np.clip(np.rint(out), 0, 255).astype(int)


def colour_layout(layout, image: np.ndarray, statistic: str = "mean"):
    """The layout with every tile coloured from the picture under it (``PlacedTile.color``)."""
    index = tile_index_map([t.polygon for t in layout.tiles], image.shape[:2])
    centers = np.array([t.center for t in layout.tiles]).reshape(-1, 2)
    colours = tile_colours(image, index, centers, statistic)
    tiles = [dataclasses.replace(t, color=tuple(int(v) for v in c)) for t, c in zip(layout.tiles, colours)]
    return dataclasses.replace(layout, tiles=tiles)
