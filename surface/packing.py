"""Packing a mesh: the shared engine on a surface domain refined to the tile scale."""

from __future__ import annotations

from mosaic2d.engine.pipeline import pack
from mosaic2d.engine.placement import tile_count
from mosaic2d.layout import Layout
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
