"""Shape matching of meta objects to target regions (Hu et al. 2016, section 6.3).

Both shapes are brought to a common frame (centroids aligned, scaled to
unit area), the best orientation of the meta object is found, and the score
is the area of the symmetric difference (as a fraction of the common area).

Registration
------------
The paper registers shapes with the algebraic affine method of Ho et al.
and keeps its similarity part. We instead search the rotation directly on
the paper's own criterion: every meta object is rasterised once at
``angles`` rotations on a ``grid x grid`` raster, a region once, and the
symmetric difference of each pair is a popcount of XORed bit masks. This
minimises the score the selection uses (no proxy), handles concave shapes
and near-symmetric ones (where moment-based registration is ill
conditioned), and is exact up to the angular step (360/64 = 5.6 degrees by
default) and the raster resolution.
"""

from __future__ import annotations

import cv2
import numpy as np
import shapely
from shapely.geometry import Polygon

from ..geometry import centroid, polygon_rings, rotation
from ..tiles import TileSet


def _raster(rings: list[np.ndarray], grid: int, extent: float) -> np.ndarray:
    """Even-odd filled raster of rings given in the unit-area frame, packed bits."""
    img = np.zeros((grid, grid), dtype=np.uint8)
    pts = [np.round((r + extent) / (2 * extent) * grid * 16).astype(np.int32) for r in rings]
    cv2.fillPoly(img, pts, 1, cv2.LINE_8, 4)
    return np.packbits(img.ravel())


class ShapeMatcher:
    """Precomputed rotated rasters of a tile set, for matching against regions.

    Parameters
    ----------
    tiles : TileSet
        Meta objects (unit area, centroid at the origin).
    angles : int
        Rotations searched, evenly spaced over a full turn.
    grid : int
        Raster side in cells.
    """

    def __init__(self, tiles: TileSet, angles: int = 64, grid: int = 48):
        self.tiles = tiles
        self.angles = np.arange(angles) * (2 * np.pi / angles)
        self.grid = grid
        radius = max(float(np.hypot(*t.vertices.T).max()) for t in tiles)
        self.extent = 1.25 * radius
        self.cell_area = (2 * self.extent / grid) ** 2
        self.masks = np.stack([
            np.stack([_raster([t.vertices @ rotation(a).T], grid, self.extent) for a in self.angles])
            for t in tiles
        ])  # (m, angles, bytes)

    def scores(self, region: Polygon, candidates=None) -> tuple[np.ndarray, np.ndarray]:
        """Symmetric-difference score and best rotation of candidate meta objects for ``region``.

        Parameters
        ----------
        region : shapely Polygon
        candidates : (k,) int, optional
            Meta-object indices (default all).

        Returns
        -------
        score : (k,) float
            Area of the symmetric difference over the region's area, after
            aligning centroids and scaling the meta object to the region's area.
        angle : (k,) float
            Rotation of the meta object achieving it.
        """
        idx = np.arange(len(self.tiles)) if candidates is None else np.asarray(candidates)
        rings = polygon_rings(region)
        c = centroid(rings[0]) if len(rings) == 1 else np.array(region.centroid.coords[0])
        k = 1.0 / np.sqrt(region.area)
        mask = _raster([(r - c) * k for r in rings], self.grid, self.extent)
        diff = np.bitwise_count(np.bitwise_xor(self.masks[idx], mask)).sum(axis=-1)  # (k, angles)
        best = diff.argmin(axis=1)
        return diff[np.arange(len(idx)), best] * self.cell_area, self.angles[best]


def symmetric_difference_score(a: Polygon, b: Polygon) -> float:
    """Exact ``area(a xor b) / area(a)`` (the raster score's definition)."""
    return float(shapely.symmetric_difference(a, b).area / a.area)
