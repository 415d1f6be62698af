"""``mosaicist image``: an irregular-tile mosaic of a picture (the engine with feature barriers and colour)."""

from __future__ import annotations

import time

import numpy as np

from mosaic2d.errors import InputError
from mosaic2d.image_colour import COLOUR_STATISTICS
from mosaic2d.image_quality import image_quality, picture_extent
from mosaic2d.raster import read_image, silhouette_mask
from mosaic2d.render import layout_image
from mosaic2d.resources import check_memory
from mosaic2d.tilesets import load_tileset

from .classic import load_rgb
from .common import (add_diversity_args, add_output_args, add_run_args, diversity_options, naming, non_negative_float,
                     output_targets, positive_float, positive_int, progress_for, resolve, say, summary, unit_float,
                     write_outputs)


def add_args(p):
    p.add_argument("image", help="input picture (PNG, JPEG, ...)")
    p.add_argument("--mask", help="fill only the foreground of this mask image (same size as the picture)")
    p.add_argument("--tiles", default="stones",
                   help="tile set: convex, letters, stones[:PHOTO], clipart[:FOLDER], uniform[:SPEC] or a file "
                        "(default %(default)s)")
    size = p.add_mutually_exclusive_group()
    size.add_argument("--tile-size", type=positive_float,
                      help="tile size in pixels: square root of the area per tile (default: from --n)")
    size.add_argument("--n", type=positive_int, help="number of tiles (default 1000)")
    p.add_argument("--features", type=unit_float, default=0.25,
                   help="feature-barrier strength 0..1: strong boundaries of the picture that tiles do not cross "
                        "(0 off; default %(default)s)")
    p.add_argument("--adaptive", type=unit_float, default=0.0,
                   help="smaller tiles where the picture has detail, 0..1 (0 uniform; default %(default)s)")
    p.add_argument("--colour", choices=COLOUR_STATISTICS, default="mean",
                   help="tile colour from the pixels under it (default %(default)s)")
    p.add_argument("--stages", help="comma-separated prefix of relax,permute,replace,fill (default: all)")
    p.add_argument("--scale", type=positive_float, default=2.0,
                   help="PNG pixels per picture pixel (default %(default)s)")
    p.add_argument("--grout-width", type=non_negative_float, default=0.0,
                   help="joint drawn over every tile outline, in picture pixels (default %(default)s)")
    p.add_argument("--texture", choices=("stones",),
                   help="stones: every tile keeps the texture of the photo it was cut from, tinted to its colour "
                        "(needs --tiles stones[:PHOTO])")
    p.add_argument("--bevel", type=unit_float, default=0.0,
                   help="light bevel shading of the tiles in the PNG, 0..1 (default %(default)s)")
    add_diversity_args(p)
    add_run_args(p)
    add_output_args(p, main_output="png", size=False)


def load_mask(path: str, shape: tuple[int, int]) -> np.ndarray:
    """Foreground of a mask image of the picture's size (found as for silhouettes)."""
    mask = silhouette_mask(read_image(path))
    if mask.shape != shape:
        raise InputError(f"mask is {mask.shape[1]}x{mask.shape[0]} pixels, the picture {shape[1]}x{shape[0]}", path)
    if not mask.any():
        raise InputError("mask has no foreground", path)
    return mask


def run(args) -> int:
    targets = output_targets(args, default_kind="png")
    image = load_rgb(args.image)
    mask = load_mask(args.mask, image.shape[:2]) if args.mask else None
    with naming(args.tiles):
        tiles = load_tileset(args.tiles)
    if args.n is not None:
        check_memory(args.n)
    texture = resolve("mosaic2d.texture:textures_for")(args.texture, tiles) if args.texture else None
    options = diversity_options(args, tiles)
    if args.stages:
        options["stages"] = resolve("mosaic2d.engine:parse_stages")(args.stages)  # refused before any work
    progress = progress_for(args)
    t0 = time.perf_counter()
    layout = resolve("mosaic2d.image_mosaic:image_mosaic")(
        image, tiles, tile_size=args.tile_size, n=args.n, mask=mask, features=args.features,
        adaptive=args.adaptive, colour=args.colour, seed=args.seed, progress=progress, name=args.image, **options)
    seconds = time.perf_counter() - t0
    progress.close()
    layout.stats["image_quality"] = image_quality(layout, image, layout.params["tile_size_px"], grout=args.grout,
                                                  mask=mask)
    png = (layout_image(layout, pixel_scale=args.scale, grout=args.grout, background=args.grout,
                        grout_width=args.grout_width,
                        bevel=args.bevel, extent=picture_extent(image), texture=texture) if targets["png"] else None)
    write_outputs(layout, args, targets, png_image=png)
    say(summary(layout, seconds))
    return 0

