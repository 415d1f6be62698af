"""The result of every mosaic method: placed tiles on a domain."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from shapely.geometry import Polygon

from .geometry import polygon_area


@dataclass(frozen=True)
class PlacedTile:
    """One tile of a layout.

    Attributes
    ----------
    shape : str
        Name of the meta object (tile-set entry) it is a copy of.
    polygon : (k, 2) or (k, 3) float
        Outline in domain coordinates, counter-clockwise (seen from ``normal``
        on a surface, where it is a planar polygon on the tile's tangent plane).
    scale : float
        Linear scale relative to the unit-area meta object.
    angle : float
        Rotation of the meta object, radians.
    center : (2,) float
        Position of the meta object's centroid.
    color : (3,) int or None
        Fill colour as RGB 0-255, where the method chose one (image mosaics).
    normal : (3,) float or None
        Unit normal of the tile's plane (surface layouts only).
    """

    shape: str
    polygon: np.ndarray
    scale: float
    angle: float
    center: np.ndarray
    color: tuple[int, int, int] | None = None
    normal: np.ndarray | None = None

    @property
    def area(self) -> float:
        return polygon_area(self.polygon)


@dataclass
class Layout:
    """Placed tiles on a domain, with the run's parameters and statistics.

    ``coverage`` is always recomputed from the tile polygons (sum of tile
    areas over domain area), never stored state. ``polygons()`` is the
    planar view (shapely); surface tiles are 3D polygons.
    """

    domain: object
    tiles: list[PlacedTile]
    method: str = "hu2016"
    seed: int | None = None
    params: dict = field(default_factory=dict)
    stats: dict = field(default_factory=dict)

    def polygons(self) -> np.ndarray:
        """Tile outlines as an object array of shapely polygons, ``(n,)``."""
        return np.array([Polygon(t.polygon) for t in self.tiles], dtype=object)

    @property
    def coverage(self) -> float:
        return float(sum(t.area for t in self.tiles) / self.domain.area)

    def __len__(self) -> int:
        return len(self.tiles)
