"""Irregular-tile mosaics of a picture: the engine on an image domain, tiles coloured from the pixels.

The engine (Hu et al. 2016, Algorithm 1) packs the tiles into the picture,
kept off its strong boundaries by barrier slits (section 5.3) and sized by
its detail (:mod:`mosaic2d.picture.domain`); each tile then takes the mean or
median colour of the pixels under it (:mod:`mosaic2d.picture.colour`), or
the nearest colour of a palette of real tiles (:mod:`mosaic2d.picture.palette`).
With ``orient="edges"`` every tile is held with its principal axis along the
picture's orientation field (:mod:`mosaic2d.picture.flow`).
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from ..engine.pipeline import pack
from ..errors import InputError
from ..tiles import TileSet
from .colour import colour_layout
from .domain import image_domain
from .flow import aligned_tiles
from .palette import Palette, palette_layout

#: Tiles when neither ``n`` nor ``tile_size`` is given.
DEFAULT_TILES = 1000


def tile_size_for(image: np.ndarray, n: int | None, tile_size: float | None, mask: np.ndarray | None = None) -> float:
    """Tile size in pixels (square root of the area per tile) from ``tile_size`` or a tile count."""
    if tile_size is not None:
        return float(tile_size)
    area = float(mask.sum()) if mask is not None else float(image.shape[0] * image.shape[1])
    return float(np.sqrt(area / (n or DEFAULT_TILES)))


def image_mosaic(image: np.ndarray, tiles: TileSet, *, tile_size: float | None = None, n: int | None = None,
                 mask: np.ndarray | None = None, features: float = 0.25, adaptive: float = 0.0,
                 barriers: str = "soft", orient: str = "free", colour: str = "mean",
                 palette: Palette | None = None, diffusion: float = 0.0, seed: int = 0, progress=None,
                 name: str = "image", **params):
    """A mosaic of ``image`` with copies of ``tiles``.

    Parameters
    ----------
    image : (rows, cols, 3) uint8 RGB
    tiles : TileSet
    tile_size : float, optional
        Tile size in pixels, the square root of the area per tile (the side
        of a square tile; comparable with the classic mosaics' tile size).
    n : int, optional
        Number of tiles instead (default :data:`DEFAULT_TILES`).
    mask : (rows, cols) bool, optional
        Fill only these pixels.
    features, adaptive : float in [0, 1]
        Feature-barrier strength (0 off) and detail-driven size variation (0 off).
    barriers : {"soft", "slits"}
        Barrier samples that the exact check backs by refusing tiles across
        them (the default: more coverage at about the same straddling, see
        the README's image table), or feature barriers cut out of the domain
        (:func:`~mosaic2d.picture.domain.image_domain`).
    orient : {"free", "edges"}
        ``edges``: every tile's principal axis follows the picture's
        orientation field at its centre (:func:`~mosaic2d.picture.flow.edge_field`).
    colour : {"mean", "median"}
        Tile colour from the pixels under it.
    palette : Palette, optional
        Real tile colours: every tile then takes the nearest palette colour
        to its picture colour, within the stock (:func:`~mosaic2d.picture.palette.palette_layout`).
    diffusion : float in [0, 1]
        Share of each tile's palette colour error carried on to its neighbours.
    seed : int
    **params
        :func:`mosaic2d.engine.pipeline.pack` options (``stages``, fields of ``EngineParams``).

    Returns
    -------
    Layout
        In pixel coordinates (``x`` = column, ``y`` = row), every tile
        coloured, ``stats["image"]`` holding the domain's construction.
    """
    image = np.asarray(image)
    if image.ndim != 3 or image.shape[2] < 3 or min(image.shape[:2]) < 2:
        raise InputError(f"expected an RGB picture of at least 2x2 pixels, got shape {image.shape}", name)
    size = tile_size_for(image, n, tile_size, mask)
    area = float(mask.sum()) if mask is not None else float(image.shape[0] * image.shape[1])
    if size > np.sqrt(area):
        raise InputError(f"tile size {size:g} px exceeds the picture ({image.shape[1]}x{image.shape[0]} px)", name)
    t0 = time.perf_counter()
    domain = image_domain(image, size, mask=mask, features=features, adaptive=adaptive, barriers=barriers,
                          orient=orient, seed=seed, name=name)
    domain_seconds = time.perf_counter() - t0
    count = int(round(domain.area / size ** 2)) if n is None else int(n)
    if orient == "edges":  # the domain holds each tile's x axis on the field: make it the principal axis
        aligned, turns = aligned_tiles(tiles)
        layout = pack(domain, aligned, n=max(count, 1), seed=seed, progress=progress, **params)
        layout = _poses_in(layout, tiles, turns)
    else:
        layout = pack(domain, tiles, n=max(count, 1), seed=seed, progress=progress, **params)
    layout = colour_layout(layout, image, colour)
    if palette is not None:
        layout = palette_layout(layout, palette, diffusion)
    layout.params.update({"image_size": [int(image.shape[1]), int(image.shape[0])], "tile_size_px": size,
                          "features": float(features), "adaptive": float(adaptive), "colour": colour,
                          "barriers": barriers, "orient": orient})
    layout.stats["image"] = {"domain_seconds": round(domain_seconds, 2), "domain_parts": len(domain.polygons),
                             "picture_area": area}
    return layout


def _poses_in(layout, tiles: TileSet, turns: np.ndarray):
    """A layout packed with the turned tile set of :func:`~mosaic2d.picture.flow.aligned_tiles`, its poses
    expressed in the original ``tiles`` (same outlines: each angle less its shape's turn)."""
    index = {name: k for k, name in enumerate(tiles.names)}
    placed = [dataclasses.replace(t, angle=float(np.angle(np.exp(1j * (t.angle - turns[index[t.shape]])))))
              for t in layout.tiles]
    return dataclasses.replace(layout, tiles=placed)
