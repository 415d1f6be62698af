"""Tiles against the pixels of a picture: which pixels each tile covers, and its colour.

Pixel ``(row, col)`` is centred at ``(x, y) = (col, row)`` (see
:mod:`mosaic2d.picture.domain`); a pixel belongs to a tile when its centre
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


def colour_means(colours: np.ndarray, owner: np.ndarray, n: int, *, statistic: str = "mean",
                 fallback: np.ndarray | None = None) -> np.ndarray:
    """Per tile, the mean (or median) of the colours of its pixels or sample points, ``(n, 3) int``.

    The one reduction every method colours its tiles with (picture mosaics,
    Hausner, the graph-cut squares, surface tiles).

    Parameters
    ----------
    colours : (N, 3) float
        The colour of every pixel (or sample) a tile covers.
    owner : (N,) int
        The tile of each.
    n : int
        Number of tiles.
    statistic : {"mean", "median"}
    fallback : (n, 3) float, optional
        The colour of a tile that covers no pixel (default black).
    """
    if statistic not in COLOUR_STATISTICS:
        raise ValueError(f"statistic must be one of {COLOUR_STATISTICS}, got {statistic!r}")
    colours = np.asarray(colours, dtype=np.float64).reshape(-1, 3)
    owner = np.asarray(owner, dtype=np.int64)
    count = np.bincount(owner, minlength=n)
    out = np.zeros((n, 3))
    if statistic == "mean":
        for ch in range(3):
            out[:, ch] = np.bincount(owner, weights=colours[:, ch], minlength=n) / np.maximum(count, 1)
    else:
        order = np.argsort(owner, kind="stable")
        start = np.concatenate([[0], np.cumsum(count)])
        ordered = colours[order]
        for k in np.flatnonzero(count):
            out[k] = np.median(ordered[start[k]:start[k + 1]], axis=0)
    empty = count == 0
    if fallback is not None and empty.any():
        out[empty] = np.asarray(fallback, dtype=np.float64).reshape(-1, 3)[empty]
    return np.clip(np.rint(out), 0, 255).astype(int)


def pixel_colours(image: np.ndarray, index: np.ndarray, centers: np.ndarray, statistic: str = "mean") -> np.ndarray:
    """Per tile, the mean or median RGB of the pixels of a :func:`tile_index_map`, ``(n, 3) int``.

    A tile too small to cover a pixel centre takes the pixel under its centre.
    """
    rgb = np.asarray(image[..., :3], dtype=np.float64)
    centers = np.asarray(centers, dtype=np.float64).reshape(-1, 2)
    covered = index >= 0
    r = np.clip(np.rint(centers[:, 1]).astype(int), 0, rgb.shape[0] - 1)
    c = np.clip(np.rint(centers[:, 0]).astype(int), 0, rgb.shape[1] - 1)
    return colour_means(rgb[covered], index[covered], len(centers), statistic=statistic, fallback=rgb[r, c])


def colour_layout(layout, image: np.ndarray, statistic: str = "mean"):
    """The layout with every tile coloured from the picture under it (``PlacedTile.color``)."""
    index = tile_index_map([t.polygon for t in layout.tiles], image.shape[:2])
    centers = np.array([t.center for t in layout.tiles]).reshape(-1, 2)
    colours = pixel_colours(image, index, centers, statistic)
    tiles = [dataclasses.replace(t, color=tuple(int(v) for v in c)) for t, c in zip(layout.tiles, colours)]
    return dataclasses.replace(layout, tiles=tiles)
