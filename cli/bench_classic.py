"""``mosaicist bench classic``: Liu et al. 2010 graph-cut mosaics on the paper's image sizes.

The paper (section 7) reports 5, 10 and 9 minutes in C++ for its three images of
867x691, 940x1233 and 1200x827 pixels; here three pictures of the shared
data folder's ``images/`` (``--data``) are resized to exactly those sizes.
"""

from __future__ import annotations

from pathlib import Path

import cv2

from .bench import keep_layout, timed
from .classic import load_rgb
from .common import add_data_arg, say

#: case -> (file, (width, height), the paper's minutes for that size)
CASES = {
    "tiger": ("tiger.png", (867, 691), 5.0),
    "portrait": ("astronaut_portrait.png", (940, 1233), 10.0),
    "starry_night": ("starry_night.jpg", (1200, 827), 9.0),
}


def add_args(p):
    add_data_arg(p)
    p.add_argument("--cases", nargs="+", choices=sorted(CASES), default=list(CASES), help="cases to run")
    p.add_argument("--tile-size", type=int, default=8, help="tile side in pixels (default %(default)s)")
    p.add_argument("--seed", type=int, default=0)


def rows(args) -> list[dict]:
    from baselines.graphcut import classic_mosaic

    out = []
    for case in args.cases:
        name, (w, h), minutes = CASES[case]
        path = Path(args.data) / "images" / name
        if not path.exists():
            say(f"skip {case}: {path} not found")
            continue
        img = load_rgb(str(path))
        img = cv2.resize(img, (w, h), interpolation=cv2.INTER_AREA if img.shape[1] > w else cv2.INTER_CUBIC)
        layout, median, times = timed(lambda: classic_mosaic(img, tile_size=args.tile_size, seed=args.seed),
                                      args.repeat)
        kept = keep_layout(layout, args.out, f"classic_{case}")
        out.append({
            "case": case, "size": f"{w}x{h}", "tiles": len(layout), "coverage": layout.coverage,
            "energy": layout.stats["energy"], "layers": layout.stats["layers"],
            "stitch_steps": len(layout.stats["stitching_energy"]) - 1,
            "centre_coverage": layout.stats["centre_coverage"], "seconds": median, "paper_minutes": minutes,
            "_times": times, "_layout": kept,
        })
    return out
