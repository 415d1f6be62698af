"""Tile configurations and the initial placement (Hu et al. 2016, section 5.1)."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..errors import InputError
from ..layout import Layout, PlacedTile
from ..tiles import TileSet

#: Refuse to plan more tiles than this without an explicit --n.
MAX_DEFAULT_TILES = 20000


@dataclass(frozen=True)
class TileState:
    """Configurations of ``n`` tiles: which meta object, where, how turned, how big.

    Attributes
    ----------
    shape : (n,) int
        Index into the tile set.
    centers : (n, d) float
        Position of each meta object's centroid on the domain.
    angles : (n,) float
        Rotation in the domain's local frame, radians.
    scales : (n,) float
        Linear scale of the unit-area meta object.
    """

    shape: np.ndarray
    centers: np.ndarray
    angles: np.ndarray
    scales: np.ndarray

    def __len__(self) -> int:
        return len(self.shape)

    def with_(self, **changes) -> "TileState":
        return replace(self, **changes)

    def take(self, index) -> "TileState":
        """The state of the tiles ``index`` (bool mask or int array)."""
        return TileState(self.shape[index], self.centers[index], self.angles[index], self.scales[index])

    def polygons(self, domain, tiles: TileSet):
        """Tile outlines in the domain's geometry (:meth:`Domain.tile_polygons`)."""
        shapes = [tiles[k].vertices for k in self.shape]
        return domain.tile_polygons(self.centers, self.angles, self.scales, shapes)

    def to_layout(self, domain, tiles: TileSet, **meta) -> Layout:
        """A :class:`Layout` of these tiles (``meta``: method, seed, params, stats)."""
        records = domain.tile_records(self.polygons(domain, tiles))
        placed = [PlacedTile(tiles[int(k)].name, scale=float(s), angle=float(a), center=np.asarray(c, dtype=float),
                             **rec) for rec, k, s, a, c in zip(records, self.shape, self.scales, self.angles, self.centers)]
        return Layout(domain, placed, **meta)


def tile_count(domain, n: int | None = None, tile_size: float = 1.0) -> int:
    """Number of tiles: ``n`` if given, else domain area / mean tile area (section 5.1).

    Meta objects have unit area, so the mean tile area is ``tile_size**2``
    (``tile_size`` is the linear size of a tile in domain units).

    Raises
    ------
    InputError
        If ``n <= 0``, ``tile_size <= 0``, or the default count is absurd
        (more than :data:`MAX_DEFAULT_TILES`).
    """
    if n is not None:
        if int(n) <= 0:
            raise InputError(f"n must be positive, got {n}", "--n")
        return int(n)
    if not tile_size > 0:
        raise InputError(f"tile size must be positive, got {tile_size}", "--tile-size")
    count = int(round(domain.area / tile_size**2))
    if count > MAX_DEFAULT_TILES:
        raise InputError(f"domain area {domain.area:.4g} would need {count} tiles of size {tile_size:g}; "
                         "give --n or a larger --tile-size", "--n")
    return max(count, 1)


def initial_state(domain, tiles: TileSet, n: int, rng: np.random.Generator, shrink: float = 0.1) -> TileState:
    """Initial layout (section 5.1): blue-noise positions, round-robin shapes, tiles at 10% size.

    Shapes are taken round-robin from a random permutation of the tile set,
    orientations are uniform random (or the domain's, where it fixes them), and each tile's linear scale is
    ``shrink`` times the desired size sqrt(area / n) times the domain's size
    field. Any tile that still overlaps a neighbour or leaves the domain at
    that size is halved until it does not.
    """
    centers = domain.initial_positions(n, rng)
    order = rng.permutation(len(tiles))
    shape = order[np.arange(n) % len(tiles)]
    angles = rng.uniform(-np.pi, np.pi, n)
    if domain.fixes_angles:
        angles = domain.fixed_angles(centers)
    desired = np.sqrt(domain.area / n) * domain.size_field(centers)
    state = TileState(shape, centers, angles, shrink * desired)
    for _ in range(20):
        bad = invalid_tiles(state.polygons(domain, tiles), domain)
        if not bad.any():
            return state
        scales = state.scales.copy()
        scales[bad] *= 0.5
        state = state.with_(scales=scales)
    raise InputError("could not place initial tiles without overlap; the domain may be too thin for n tiles", "domain")


def invalid_tiles(polygons, domain, among: np.ndarray | None = None) -> np.ndarray:
    """``(n,) bool``: tiles that overlap another tile or are not inside the domain (``domain.conflicts``).

    With ``among``, only tiles of ``among`` and their partners in a colliding pair are found.
    """
    pairs, outside = domain.conflicts(polygons, among)
    bad = np.zeros(len(polygons), dtype=bool)
    bad[outside] = True
    bad[pairs.ravel()] = True
    return bad
