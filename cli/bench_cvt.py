"""``mosaicist bench cvt``: Hu et al. 2016 Fig. 13 (engine vs Animosaics vs Fritzsche) and Hausner 2001.

Fig. 13 compares two tile sets in one domain; section 7.2 does not give the
tile count, so ``n`` defaults to the paper's rule of section 5.1 (domain
area / mean tile area: 400 tiles in the ``square`` domain). The paper's
coverage for the first tile set is its upper row, for the second its lower
row. The Hausner row runs on Starry Night (the Liu et al. 2010 test image),
resized to 1200x827 like the graph-cut runs of ``mosaicist bench classic``
(the size Liu et al. report), so the two classic methods share one framing.
"""

from __future__ import annotations

from pathlib import Path

from mosaic2d.domain import load_domain
from mosaic2d.placement import tile_count
from mosaic2d.tilesets import load_tileset

from .bench import keep_layout, timed
from .common import add_data_arg, resolve
from .pack import METHODS as PACK_METHODS

#: Hu et al. 2016 Fig. 13 coverage (percent), upper and lower tile set.
PAPER = {"hu2016": (84.7, 84.3), "animosaics": (60.9, 68.1), "fritzsche": (59.7, 64.8)}

#: The Hausner row's picture, inside ``--data``.
STARRY = Path("images") / "starry_night.jpg"


def add_args(p):
    p.add_argument("--domain", default="square", help="domain of the Fig. 13 runs (default %(default)s)")
    p.add_argument("--tiles", default="convex,stones",
                   help="two comma-separated tile sets: convex one, irregular one (default %(default)s)")
    p.add_argument("--n", type=int, help="tiles per run (default: domain area / mean tile area)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--methods", default="hu2016,animosaics,fritzsche", help="packing methods to compare")
    add_data_arg(p)
    p.add_argument("--image", help=f"image of the Hausner row (default DATA/{STARRY.as_posix()}; '' to skip)")
    p.add_argument("--tile-size", type=int, default=8, help="Hausner tile side in pixels (default %(default)s)")
    p.add_argument("--image-size", default="1200x827",
                   help="resize the Hausner image to WxH first ('' keeps its size; default %(default)s)")


def _pack_row(args, domain, spec: str, row: int, method: str) -> dict:
    tiles = load_tileset(spec)
    n = tile_count(domain, args.n)
    fn = resolve(PACK_METHODS[method])
    out = {"tiles": spec, "method": method, "n": n, "paper": PAPER[method][min(row, 1)] if method in PAPER else None}
    try:
        layout, median, _ = timed(lambda: fn(domain, tiles, n=n, seed=args.seed), args.repeat)
    except NotImplementedError as exc:
        out.update(coverage="n/a", seconds="n/a", note=f"unavailable: {exc}")
        return out
    safe = spec.replace(":", "_").replace("/", "_")
    path = keep_layout(layout, args.out, f"{method}-{safe}")
    out.update(tiles_placed=len(layout), coverage=round(100 * layout.coverage, 1), seconds=round(median, 2),
               iterations=layout.stats.get("iterations"), converged=layout.stats.get("converged"), layout=path)
    return out


def _hausner_row(args) -> dict:
    from baselines.hausner import hausner_mosaic

    from .classic import load_rgb

    image = load_rgb(args.image)
    if args.image_size:
        import cv2

        w, h = (int(v) for v in args.image_size.lower().split("x"))
        interp = cv2.INTER_AREA if image.shape[1] > w else cv2.INTER_CUBIC
        image = cv2.resize(image, (w, h), interpolation=interp)
    layout, median, _ = timed(lambda: hausner_mosaic(image, tile_size=args.tile_size, seed=args.seed), args.repeat)
    path = keep_layout(layout, args.out, "hausner-" + Path(args.image).stem)
    return {"tiles": f"square {args.tile_size}px on {Path(args.image).name} {image.shape[1]}x{image.shape[0]}",
            "method": "hausner", "n": layout.stats["sites"], "tiles_placed": len(layout),
            "coverage": round(100 * layout.coverage, 1), "paper": None, "seconds": round(median, 2),
            "iterations": layout.stats["iterations"], "converged": layout.stats["converged"],
            "dropped": layout.stats["dropped"], "layout": path}


def rows(args) -> list[dict]:
    domain = load_domain(args.domain)
    specs = [s for s in args.tiles.split(",") if s]
    out = [_pack_row(args, domain, spec, k, m) for k, spec in enumerate(specs) for m in args.methods.split(",")]
    if args.image is None:
        args.image = str(Path(args.data) / STARRY)
    if args.image:
        out.append(_hausner_row(args))
    return out
