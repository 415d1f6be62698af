"""``mosaicist classic``: square-tile mosaic of an image (graph cuts, or Hausner's CVT)."""

from __future__ import annotations

import time

from mosaic2d.io.raster import read_rgb
from mosaic2d.io.render import layout_image
from mosaic2d.picture.quality import image_quality

from .common import (
    add_max_side_arg,
    add_output_args,
    add_run_args,
    output_targets,
    positive_float,
    positive_int,
    progress_for,
    resolve,
    say,
    shrink_note,
    summary,
    warn_without_outputs,
    worked_picture,
    write_outputs,
)
from .methods import offered_by

#: --method -> implementation, all ``f(image (rows, cols, 3) uint8 RGB, *, tile_size, seed, progress) -> Layout``
#: with the layout in pixel coordinates (x = col, y = row) and every tile coloured (the one registry).
METHODS = offered_by("classic")


def add_args(p):
    p.add_argument("image", help="input picture")
    p.add_argument("--method", choices=sorted(METHODS), default="graphcut", help="method (default %(default)s)")
    p.add_argument("--tile-size", type=positive_int, default=8,
                   help="tile side in pixels of the picture as worked, after --max-side (default %(default)s)")
    p.add_argument("--scale", type=positive_float, default=1.0, help="PNG pixels per input pixel (default %(default)s)")
    add_max_side_arg(p)
    add_run_args(p)
    add_output_args(p, main_output="png", size=False)  # the PNG size is --scale times the picture's


def run(args) -> int:
    targets = output_targets(args, default_kind="png")
    picture = read_rgb(args.image)
    image = worked_picture(picture, args.max_side)
    method = resolve(METHODS[args.method])
    warn_without_outputs(p for paths in targets.values() for p in paths)
    progress = progress_for(args)
    t0 = time.perf_counter()
    layout = method(image, tile_size=args.tile_size, seed=args.seed, progress=progress)
    seconds = time.perf_counter() - t0
    progress.stage("quality figures, rendering")
    layout.stats["image_quality"] = image_quality(layout, image, args.tile_size, grout=args.grout)
    png = layout_image(layout, pixel_scale=args.scale, grout=args.grout) if targets["png"] else None
    progress.close()
    write_outputs(layout, args, targets, png_image=png)
    say(summary(layout, seconds) + shrink_note(picture.shape[1::-1], image))
    return 0
