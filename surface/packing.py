"""Packing a mesh: the shared engine on a surface domain refined to the tile scale."""

from __future__ import annotations

from mosaic2d.engine.pipeline import pack
from mosaic2d.engine.placement import tile_count
from mosaic2d.layout import Layout
from mosaic2d.realtiles.fixed_size import pack_real, real_tiles
from mosaic2d.tiles import TileSet

from .domain import SurfaceDomain


def pack_surface(domain: SurfaceDomain, tiles: TileSet, *, n: int | None = None, tile_size: float = 1.0,
                 **options) -> Layout:
    """:func:`~mosaic2d.engine.pipeline.pack` on ``domain.for_tiles(n)`` (Hu et al. 2016 on a surface).

    A mesh coarser than the tiles is subdivided first
    (:meth:`SurfaceDomain.for_tiles`), as ``mosaicist surface`` does, so a
    suite's surface run packs what the command packs. ``options`` as
    :func:`~mosaic2d.engine.pipeline.pack`.
    """
    n = tile_count(domain, n, tile_size)
    return pack(domain.for_tiles(n), tiles, n=n, tile_size=tile_size, **options)


def pack_real_surface(domain: SurfaceDomain, tiles: TileSet, *, tile_size: float = 1.0, **options) -> Layout:
    """:func:`~mosaic2d.realtiles.fixed_size.pack_real` on the domain refined for its initial tile count.

    Real tiles of ``tile_size`` start at :meth:`RealTiles.count` tiles, and
    the mesh is subdivided to that tile scale, as ``mosaicist surface
    --fixed-size`` does.
    """
    n = real_tiles(tiles, tile_size).count(domain.area, options.get("n"))
    return pack_real(domain.for_tiles(n), tiles, tile_size=tile_size, **options)
