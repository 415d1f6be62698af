"""``mosaicist image``: an irregular-tile mosaic of a picture (the engine with feature barriers and colour)."""

from __future__ import annotations

import time

import numpy as np

from mosaic2d.errors import InputError
from mosaic2d.io.raster import read_image, read_rgb, silhouette_mask
from mosaic2d.io.render import layout_image
from mosaic2d.picture.colour import COLOUR_STATISTICS
from mosaic2d.picture.domain import BARRIER_KINDS, ORIENTATIONS
from mosaic2d.picture.palette import (
    SHIPPED,
    colour_bill_csv,
    colour_sheet,
    read_palette,
)
from mosaic2d.picture.quality import image_quality, picture_extent
from mosaic2d.tilesets import load_tileset

from . import real_tiles
from .common import (
    TILES_HELP,
    add_diversity_args,
    add_gap_arg,
    add_max_side_arg,
    add_output_args,
    add_run_args,
    check_cost,
    diversity_options,
    gap_options,
    naming,
    non_negative_float,
    output_targets,
    positive_float,
    positive_int,
    progress_for,
    resolve,
    say,
    shrink_note,
    summary,
    unit_float,
    warn_without_outputs,
    worked_picture,
    write_outputs,
)


#: Default tiles: one per MIN_TILE_PX x MIN_TILE_PX pixels of the picture as worked, at most MAX_DEFAULT_TILES.
MIN_TILE_PX = 8
MAX_DEFAULT_TILES = 1000
#: Default PNG pixels per picture pixel, and the long side of the PNG it may not exceed.
DEFAULT_SCALE = 2.0
MAX_PNG_SIDE = 4096


def default_tiles(area: float) -> int:
    """Tiles for a picture (or mask foreground) of ``area`` pixels when neither --n nor --tile-size is given."""
    return int(min(MAX_DEFAULT_TILES, max(1, round(area / MIN_TILE_PX ** 2))))


def add_args(p):
    p.add_argument("image", help="input picture (PNG, JPEG, ...)")
    p.add_argument("--mask", help="fill only the foreground of this mask image (same size as the picture; "
                                  "default: the picture's own alpha channel where it has one)")
    p.add_argument("--tiles", default="stones", help=TILES_HELP)
    size = p.add_mutually_exclusive_group()
    size.add_argument("--tile-size", type=positive_float,
                      help="tile size in pixels: square root of the area per tile (default: from --n)")
    size.add_argument("--n", type=positive_int,
                      help=f"number of tiles (default: one per {MIN_TILE_PX}x{MIN_TILE_PX} pixels, at most "
                           f"{MAX_DEFAULT_TILES})")
    p.add_argument("--features", type=unit_float, default=0.25,
                   help="feature-barrier strength 0..1: strong boundaries of the picture that tiles do not cross "
                        "(0 off; default %(default)s)")
    p.add_argument("--adaptive", type=unit_float, default=0.0,
                   help="smaller tiles where the picture has detail, 0..1 (0 uniform; default %(default)s)")
    p.add_argument("--colour", choices=COLOUR_STATISTICS, default="mean",
                   help="tile colour from the pixels under it (default %(default)s)")
    p.add_argument("--barriers", choices=BARRIER_KINDS, default="soft",
                   help="soft: the strong boundaries stop the tiles' cells and no tile reaches across one by a "
                        "twentieth of its area, for more coverage at about the same straddling; slits: they are cut "
                        "out of the picture, no tile crosses one (default %(default)s)")
    p.add_argument("--orient", choices=ORIENTATIONS, default="free",
                   help="edges: every tile's long axis follows the picture's orientation field at its centre "
                        "(Liu et al. 2010, section 6.1); free: tiles turn freely (default %(default)s)")
    g = p.add_argument_group("real tile colours")
    g.add_argument("--palette", metavar="FILE",
                   help="tile colours one can buy: CSV (name,rgb[,count]) or JSON, or a shipped palette ("
                        + ", ".join(SHIPPED) + "); every tile takes the nearest colour in CIEDE2000, within the stock")
    g.add_argument("--diffusion", type=unit_float, default=0.0,
                   help="share of each tile's palette colour error passed on to its neighbours, so flat regions "
                        "mix colours instead of banding, 0..1 (default %(default)s)")
    g.add_argument("--bom", metavar="CSV", help="bill of materials of --palette: tiles per colour and shape (.csv)")
    g.add_argument("--sheet", metavar="SVG", help="placement sheet of --palette, each tile labelled by its colour code "
                                                  "(.svg)")
    p.add_argument("--stages", help="comma-separated prefix of relax,permute,replace,fill (default: all)")
    p.add_argument("--scale", type=positive_float,
                   help=f"PNG pixels per picture pixel (default {DEFAULT_SCALE:g}, less for a picture worked "
                        f"above {MAX_PNG_SIDE / DEFAULT_SCALE:g} px: the PNG's long side stays within {MAX_PNG_SIDE})")
    p.add_argument("--grout-width", type=non_negative_float, default=0.0,
                   help="joint drawn over every tile outline, in picture pixels (default %(default)s)")
    p.add_argument("--texture", choices=("stones",),
                   help="stones: every tile keeps the texture of the photo it was cut from, tinted to its colour "
                        "(needs --tiles stones[:PHOTO])")
    p.add_argument("--bevel", type=unit_float, default=0.0,
                   help="light bevel shading of the tiles in the PNG, 0..1 (default %(default)s)")
    add_diversity_args(p)
    add_gap_arg(p, "pixels")
    add_max_side_arg(p)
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


def alpha_mask(path: str) -> np.ndarray | None:
    """The opaque pixels (alpha > 127) of a picture with an alpha channel, or None if every pixel is opaque."""
    raw = read_image(path)
    if raw.ndim != 3 or raw.shape[2] != 4:
        return None
    mask = raw[..., 3] > 127
    if mask.all():
        return None
    if not mask.any():
        raise InputError("the picture's alpha channel leaves no opaque pixel to tile", path)
    return mask


def run(args) -> int:
    targets = output_targets(args, default_kind="png")
    given = {kind: getattr(args, kind) for kind in real_tiles.OUTPUTS if getattr(args, kind)}
    if given and not args.palette:
        raise InputError("needs --palette", f"--{next(iter(given))}")
    if args.diffusion and not args.palette:
        raise InputError("needs --palette", "--diffusion")
    extra_targets = real_tiles.checked_paths(given, [p for paths in targets.values() for p in paths])
    palette = read_palette(args.palette) if args.palette else None
    picture = read_rgb(args.image)
    mask = load_mask(args.mask, picture.shape[:2]) if args.mask else alpha_mask(args.image)
    image = worked_picture(picture, args.max_side)
    if mask is not None and image is not picture:
        mask = worked_picture(mask.astype(np.uint8) * 255, args.max_side) > 127
    with naming(args.tiles):
        tiles = load_tileset(args.tiles)
    chosen = []  # the defaults that follow the picture, for the summary line
    n = args.n
    if n is None and args.tile_size is None:
        n = default_tiles(float(mask.sum()) if mask is not None else float(image.shape[0] * image.shape[1]))
        chosen.append(f"--n {n}")
    if n is not None:
        check_cost(n)
    scale = args.scale
    if scale is None:
        scale = min(DEFAULT_SCALE, MAX_PNG_SIDE / max(image.shape[:2]))
        chosen.append(f"--scale {scale:.3g}")
    texture = resolve("mosaic2d.picture.texture:textures_for")(args.texture, tiles) if args.texture else None
    options = {**diversity_options(args, tiles), **gap_options(args)}
    if args.stages:
        options["stages"] = resolve("mosaic2d.engine.pipeline:parse_stages")(args.stages)  # refused before any work
    warn_without_outputs(p for paths in targets.values() for p in paths)
    progress = progress_for(args)
    progress.stage("picture segmentation, initial placement")
    t0 = time.perf_counter()
    layout = resolve("mosaic2d.picture.mosaic:image_mosaic")(
        image, tiles, tile_size=args.tile_size, n=n, mask=mask, features=args.features,
        adaptive=args.adaptive, barriers=args.barriers, orient=args.orient, colour=args.colour, palette=palette,
        diffusion=args.diffusion, seed=args.seed, progress=progress, name=args.image, **options)
    seconds = time.perf_counter() - t0
    progress.stage("quality figures, rendering")
    layout.stats["image_quality"] = image_quality(layout, image, layout.params["tile_size_px"], grout=args.grout,
                                                  mask=mask)
    png = (layout_image(layout, pixel_scale=scale, grout=args.grout, background=args.grout,
                        grout_width=args.grout_width,
                        bevel=args.bevel, extent=picture_extent(image), texture=texture) if targets["png"] else None)
    extra = [(extra_targets[k], make(layout)) for k, make in (("bom", colour_bill_csv), ("sheet", colour_sheet))
             if k in extra_targets]
    progress.close()
    write_outputs(layout, args, targets, png_image=png, extra=extra)
    say(summary(layout, seconds) + quality_note(layout.stats["image_quality"]) + shrink_note(picture.shape[1::-1], image)
        + (f" (defaults for the picture: {', '.join(chosen)})" if chosen else ""))
    return 0


def quality_note(quality: dict) -> str:
    """The figures the summary line adds for ``image``: edge alignment, and the free-colour error beside a palette's."""
    text = ""
    if quality.get("alignment") is not None:
        text += f", edge alignment {quality['alignment']:.1f} deg over {quality['alignment_tiles']} tiles"
    if "delta_e_free" in quality:
        text += f", dE2000 palette {quality['delta_e']:.2f} vs free colours {quality['delta_e_free']:.2f}"
    return text

