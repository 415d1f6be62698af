"""``mosaicist pack``: irregular tiles in a planar domain, by any packing method."""

from __future__ import annotations

import time
from pathlib import Path

from mosaic2d.engine.placement import tile_count
from mosaic2d.errors import InputError
from mosaic2d.io.raster import IMAGE_SUFFIXES
from mosaic2d.plane import load_domain
from mosaic2d.realtiles.sheet import plane_panel, sheet_svg
from mosaic2d.resources import check_memory
from mosaic2d.tilesets import load_tileset

from . import real_tiles
from .common import (
    TILES_HELP,
    add_diversity_args,
    add_gap_arg,
    add_output_args,
    add_run_args,
    check_cost,
    diversity_options,
    gap_options,
    naming,
    output_targets,
    positive_float,
    positive_int,
    progress_for,
    resolve,
    say,
    summary,
    warn_without_outputs,
    write_outputs,
)
from .methods import offered_by

#: Tiles in a mask-image domain when neither --n nor --tile-size is given (its units are pixels, so the
#: tile-unit default would ask for one tile per pixel); 400 is the size of the paper's planar figures.
IMAGE_DEFAULT_TILES = 400

#: --method -> implementation, all ``f(domain, tiles, *, n, seed, progress, **options) -> Layout`` (the one registry)
METHODS = offered_by("pack")


def add_args(p):
    p.add_argument("--domain", default="square", help="square, rect:WxH, or a .json/.svg/.wkt/mask-image file")
    p.add_argument("--tiles", default="convex", help=TILES_HELP)
    p.add_argument("--n", type=positive_int, help="number of tiles (default: domain area / tile-size^2; "
                                                  f"{IMAGE_DEFAULT_TILES} in a mask image without --tile-size)")
    p.add_argument("--tile-size", type=positive_float,
                   help="linear size of a tile in domain units, for the default --n (default 1; "
                        "e.g. 20 for a mask image in pixels)")
    p.add_argument("--method", choices=sorted(METHODS), default="hu2016", help="packing method (default %(default)s)")
    p.add_argument("--stages", help="hu2016 only: comma-separated prefix of relax,permute,replace,fill,grow "
                                    "(default: all; up to fill is the paper's Algorithm 1)")
    p.add_argument("--iterations", type=positive_int, help="iterations per phase (method-specific default)")
    add_diversity_args(p)
    add_gap_arg(p, "domain units")
    real_tiles.add_args(p, "domain units")
    add_run_args(p)
    add_output_args(p)


def default_count(args, domain) -> int:
    """``--n``, else the domain's area over the tile area (section 5.1), else 400 tiles in a mask image."""
    if args.n is None and args.tile_size is None and Path(args.domain).suffix.lower() in IMAGE_SUFFIXES:
        return IMAGE_DEFAULT_TILES
    if args.n is None and args.tile_size is not None and args.tile_size ** 2 > domain.area:
        raise InputError(f"tile size {args.tile_size:g} exceeds the domain (area {domain.area:.4g}: "
                         "not one whole tile fits)", "--tile-size")
    return tile_count(domain, args.n, 1.0 if args.tile_size is None else args.tile_size)


def run(args) -> int:
    targets = output_targets(args)
    extra_targets = real_tiles.targets(args, [p for paths in targets.values() for p in paths])
    if args.fixed_size and args.method != "hu2016":
        raise InputError("applies to --method hu2016 only", "--fixed-size")
    if args.n is not None:
        check_memory(args.n)
    with naming(args.domain):
        domain = load_domain(args.domain)
    with naming(args.tiles):
        tiles = load_tileset(args.tiles)
    options = {}
    if args.iterations:
        options["iterations"] = args.iterations
    if args.stages:
        if args.method != "hu2016":
            raise InputError("--stages applies to --method hu2016 only", "--stages")
        options["stages"] = args.stages
    engine_options = diversity_options(args, tiles)
    if engine_options and args.method != "hu2016":
        raise InputError("--diversity, --weights and --max-share apply to --method hu2016 only", "--diversity")
    if args.gap and args.method != "hu2016":
        raise InputError("applies to --method hu2016 only", "--gap")
    options.update(engine_options, **gap_options(args))
    method = resolve(METHODS[args.method])
    real = real_tiles.real(args, tiles)
    if real is not None:
        options["sizing"] = real
    n = default_count(args, domain) if real is None else real.count(domain.area, args.n)
    check_cost(n)
    warn_without_outputs([p for paths in targets.values() for p in paths] + list(extra_targets.values()))
    progress = progress_for(args)
    progress.stage("initial placement")
    t0 = time.perf_counter()
    layout = method(domain, tiles, n=n, seed=args.seed, progress=progress, **options)
    seconds = time.perf_counter() - t0
    progress.close()
    extra = []
    if real is not None:  # tiles listed in sheet order, so a tile's number is its place in the layout
        order, panel = plane_panel(layout)
        layout.tiles[:] = [layout.tiles[k] for k in order]
        extra = real_tiles.files(layout, extra_targets, lambda _: sheet_svg([panel]))
    write_outputs(layout, args, targets, extra=extra)
    say(summary(layout, seconds) + (real_tiles.summary(layout) if real is not None else ""))
    return 0
