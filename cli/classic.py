"""``mosaicist classic``: square-tile mosaic of an image (graph cuts, or Hausner's CVT)."""

from __future__ import annotations

import time

import cv2
import numpy as np

from mosaic2d.image_quality import image_quality
from mosaic2d.raster import read_image
from mosaic2d.render import layout_image

from .common import (add_output_args, add_run_args, output_targets, positive_float, positive_int, progress_for,
                     resolve, say, summary, write_outputs)

#: --method -> implementation, all ``f(image (rows, cols, 3) uint8 RGB, *, tile_size, seed, progress) -> Layout``
#: with the layout in pixel coordinates (x = col, y = row) and every tile coloured.
METHODS = {
    "graphcut": "baselines.graphcut:classic_mosaic",
    "hausner": "baselines.hausner:hausner_mosaic",
}


def add_args(p):
    p.add_argument("image", help="input picture")
    p.add_argument("--method", choices=sorted(METHODS), default="graphcut", help="method (default %(default)s)")
    p.add_argument("--tile-size", type=positive_int, default=8, help="tile side in pixels (default %(default)s)")
    p.add_argument("--scale", type=positive_float, default=1.0, help="PNG pixels per input pixel (default %(default)s)")
    add_run_args(p)
    add_output_args(p, main_output="png", size=False)  # the PNG size is --scale times the picture's


def load_rgb(path: str):
    img = read_image(path, cv2.IMREAD_COLOR)
    return cv2.cvtColor(img, cv2.COLOR_BGR2RGB)


def load_picture(spec: str, size: tuple[int, int] | None = None, max_side: int | None = None) -> np.ndarray:
    """A picture file, or ``skimage:NAME`` (scikit-image's bundled ``skimage.data.NAME``), as RGB uint8.

    Resized to ``size = (width, height)`` if given, then shrunk to at most
    ``max_side`` pixels on the long side: area averaging when shrinking,
    bicubic when enlarging (the benchmarks and comparison suites both load
    their pictures here, so they see the same pixels).
    """
    if spec.startswith("skimage:"):
        from skimage import data

        image = getattr(data, spec[len("skimage:"):])()
    else:
        image = load_rgb(spec)
    image = np.ascontiguousarray(image[..., :3])
    w, h = size or image.shape[1::-1]
    if max_side and max(w, h) > max_side:
        size = (max(2, round(w * max_side / max(w, h))), max(2, round(h * max_side / max(w, h))))
    if size is not None and (image.shape[1], image.shape[0]) != tuple(size):
        shrink = size[0] < image.shape[1]
        image = cv2.resize(image, tuple(int(v) for v in size), interpolation=cv2.INTER_AREA if shrink else cv2.INTER_CUBIC)
    return image


def run(args) -> int:
    targets = output_targets(args, default_kind="png")
    image = load_rgb(args.image)
    method = resolve(METHODS[args.method])
    progress = progress_for(args)
    t0 = time.perf_counter()
    layout = method(image, tile_size=args.tile_size, seed=args.seed, progress=progress)
    seconds = time.perf_counter() - t0
    progress.close()
    layout.stats["image_quality"] = image_quality(layout, image, args.tile_size, grout=args.grout)
    png = layout_image(layout, pixel_scale=args.scale, grout=args.grout) if targets["png"] else None
    write_outputs(layout, args, targets, png_image=png)
    say(summary(layout, seconds))
    return 0
