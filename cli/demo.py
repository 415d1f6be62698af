"""``mosaicist demo``: representative runs on bundled data, outputs in the current folder.

1. Irregular tiles (Hu et al. 2016): stone outlines segmented from
   scikit-image's bundled CC0 gravel photo, packed into a square.
2. A classic mosaic (Liu et al. 2010) of scikit-image's bundled public-domain
   astronaut portrait.
3. An irregular-tile mosaic of scikit-image's bundled CC0 ``chelsea`` photo
   (``mosaicist image``): the same stones, kept off the photo's strong
   boundaries, coloured from it and textured with the gravel they were cut from.
"""

from __future__ import annotations

import time
from pathlib import Path

from mosaic2d.errors import InputError
from mosaic2d.invariants import validate
from mosaic2d.io.files import write_all
from mosaic2d.io.layout_file import dumps_layout
from mosaic2d.io.render import DEFAULT_GROUT, encode_png, layout_image, layout_svg
from mosaic2d.picture.quality import image_quality, picture_extent
from mosaic2d.picture.texture import stone_textures
from mosaic2d.plane import rectangle
from mosaic2d.resources import check_memory
from mosaic2d.tilesets import load_tileset

from .common import add_run_args, positive_int, progress_for, resolve, say, summary, writable

#: The demo's outputs, written into ``--out`` all or nothing once both runs are done.
OUTPUTS = ("demo-stones.json", "demo-stones.svg", "demo-stones.png", "demo-classic.json", "demo-classic.png",
           "demo-image.json", "demo-image.svg", "demo-image.png")
#: Tiles of the image demo (chelsea is 451 x 300 pixels).
IMAGE_TILES = 300


def add_args(p):
    p.add_argument("--out", default=".", help="folder for the outputs, made if missing (default: current folder)")
    p.add_argument("--n", type=positive_int, default=150, help="tiles in the irregular-tile demo (default %(default)s)")
    add_run_args(p)


def output_folder(text: str) -> Path:
    """``--out``: an existing folder where every demo output can be written, or one that can be made."""
    out = Path(text)
    if out.exists() and not out.is_dir():
        raise InputError("is a file, expected a folder", text)
    if not out.exists():
        writable(out)  # made at the end: its parent must exist and be writable
    else:
        for name in OUTPUTS:
            writable(out / name)
    return out


def run(args) -> int:
    from skimage import data

    check_memory(args.n)
    out = output_folder(args.out)
    progress = progress_for(args)

    side = float(args.n) ** 0.5
    t0 = time.perf_counter()
    layout = resolve("mosaic2d.engine.pipeline:pack")(rectangle(side, side), load_tileset("stones"), n=args.n,
                                              seed=args.seed, progress=progress)
    seconds = time.perf_counter() - t0
    progress.close()
    validate(layout)
    lines = [summary(layout, seconds) + f" -> {out / 'demo-stones.svg'}"]

    t0 = time.perf_counter()
    classic = resolve("baselines.graphcut:classic_mosaic")(data.astronaut(), tile_size=8, seed=args.seed,
                                                           progress=progress)
    seconds = time.perf_counter() - t0
    progress.close()
    validate(classic)
    lines.append(summary(classic, seconds) + f" -> {out / 'demo-classic.png'}")

    photo, stones = data.chelsea(), load_tileset("stones")
    t0 = time.perf_counter()
    picture = resolve("mosaic2d.picture.mosaic:image_mosaic")(photo, stones, n=IMAGE_TILES, seed=args.seed,
                                                              progress=progress, name="chelsea")
    seconds = time.perf_counter() - t0
    progress.close()
    picture.stats["image_quality"] = image_quality(picture, photo, picture.params["tile_size_px"])
    validate(picture)
    lines.append(summary(picture, seconds) + f" -> {out / 'demo-image.png'}")
    textured = layout_image(picture, pixel_scale=2.0, extent=picture_extent(photo), background=DEFAULT_GROUT, bevel=0.5,
                            texture=stone_textures())
    contents = (dumps_layout(layout), layout_svg(layout), encode_png(layout_image(layout)),
                dumps_layout(classic), encode_png(layout_image(classic, pixel_scale=1.0)),
                dumps_layout(picture), layout_svg(picture), encode_png(textured))
    out.mkdir(exist_ok=True)
    write_all([(out / name, data) for name, data in zip(OUTPUTS, contents)])
    for line in lines:
        say(line)
    return 0
