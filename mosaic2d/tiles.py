"""Tile sets: the paper's "meta objects" (Hu et al. 2016, section 3).

A :class:`TileSet` is an ordered collection of named simple polygons, each
normalised to its centroid at the origin and unit area (so the set's mean
area is 1; section 6.3 notes that a meta object carries no size of its own:
the size is set by the domain's desired tile size).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from shapely.geometry import Polygon

from .errors import GeometryError
from .geometry import (
    as_vertices,
    ccw,
    centroid,
    signed_area,
    simplify_ring,
    valid_simple_polygon,
)

#: Default vertex budget of a normalised tile: enough for letters and stones,
#: small enough to keep the containment LPs cheap.
MAX_VERTICES = 48


@dataclass(frozen=True)
class MetaTile:
    """One meta object: a name and a CCW ring, centroid at origin, unit area.

    Attributes
    ----------
    name : str
    vertices : (k, 2) float
    """

    name: str
    vertices: np.ndarray

    @property
    def polygon(self) -> Polygon:
        return Polygon(self.vertices)


@dataclass(frozen=True)
class TileSet:
    """An ordered, named set of meta objects.

    Attributes
    ----------
    name : str
        The spec the set was made from (``"convex"``, a file path, ...).
    tiles : tuple of MetaTile
    """

    name: str
    tiles: tuple[MetaTile, ...]

    def __len__(self) -> int:
        return len(self.tiles)

    def __getitem__(self, i: int) -> MetaTile:
        return self.tiles[i]

    def __iter__(self):
        return iter(self.tiles)

    @property
    def names(self) -> list[str]:
        return [t.name for t in self.tiles]

    def index(self, name: str) -> int:
        """Position of the tile called ``name``."""
        return self.names.index(name)


def normalize_ring(v, name: str = "tile", max_vertices: int = MAX_VERTICES) -> np.ndarray:
    """Simplify, orient CCW, move the centroid to the origin and scale to unit area.

    Raises
    ------
    GeometryError
        If the ring is not a simple polygon of positive area.
    """
    v = ccw(as_vertices(v, name))
    valid_simple_polygon(v, name)
    v = simplify_ring(v, max_vertices)
    v = v - centroid(v)
    return v / np.sqrt(signed_area(v))


def make_tileset(name: str, named_rings, max_vertices: int = MAX_VERTICES) -> TileSet:
    """Build a normalised :class:`TileSet` from ``(name, ring)`` pairs.

    Names are made unique by suffixing ``#k`` where they repeat.
    """
    tiles, seen = [], {}
    for tile_name, ring in named_rings:
        k = seen.get(tile_name, 0)
        seen[tile_name] = k + 1
        unique = tile_name if k == 0 else f"{tile_name}#{k}"
        tiles.append(MetaTile(unique, normalize_ring(ring, unique, max_vertices)))
    if not tiles:
        raise GeometryError("tile set is empty", name)
    return TileSet(name, tuple(tiles))
