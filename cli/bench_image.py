"""``mosaicist bench image``: mosaics of one picture by every image method, on the same quality figures.

For each picture, the engine (``mosaicist image``) with feature barriers at
each strength of ``--features`` and off, the graph-cut classic mosaic (Liu et al. 2010)
and Hausner's CVT mosaic, at comparable tile counts: the engine packs
``--n`` tiles, and the square methods use squares of side
``sqrt(f x area / n)`` with ``f`` their usual coverage (:data:`SQUARE_COVERAGE`),
so that they too place about ``n``. Every run is scored by :func:`mosaic2d.image_quality.image_quality`
against one reference segmentation per picture: picture coverage, the share
of tiles straddling a strong boundary and the CIEDE2000 colour fidelity.
Each layout and its picture are kept under ``--out``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mosaic2d.errors import InputError
from mosaic2d.fileio import write_atomic
from mosaic2d.image_domain import REFERENCE_FEATURES, segment_regions
from mosaic2d.image_mosaic import image_mosaic
from mosaic2d.image_quality import image_quality, picture_extent
from mosaic2d.layout_io import read_json, read_layout
from mosaic2d.render import DEFAULT_GROUT, encode_png, layout_image
from mosaic2d.tilesets import load_tileset

from .bench import engine_columns, keep_layout, timed
from .classic import load_picture
from .common import add_data_arg, say

#: case -> (source, (width, height) or None to keep the size); ``data:`` sources are under --data/images,
#: ``skimage:`` ones are scikit-image's bundled pictures
CASES = {
    "starry": ("data:starry_night.jpg", (800, 600)),
    "astronaut": ("skimage:astronaut", None),
    "chelsea": ("skimage:chelsea", None),
}
METHODS = ("barriers", "no-barriers", "graphcut", "hausner")
#: Usual coverage of the square methods (benchmarks/classic: 61-68%; Hausner's cells hold one tile each),
#: which sets their tile side for about ``n`` tiles.
SQUARE_COVERAGE = {"graphcut": 0.6, "hausner": 1.0}


def add_args(p):
    add_data_arg(p)
    p.add_argument("--cases", default=",".join(CASES), help="comma-separated subset of: " + ", ".join(CASES))
    p.add_argument("--methods", default=",".join(METHODS), help="comma-separated subset of: " + ", ".join(METHODS))
    p.add_argument("--tiles", default="stones", help="tile sets for the engine, comma-separated (default %(default)s)")
    p.add_argument("--n", type=int, default=1500, help="engine tiles per picture (default %(default)s)")
    p.add_argument("--features", default="0.25,0.5",
                   help="comma-separated barrier strengths, one barriers run each (default %(default)s)")
    p.add_argument("--max-side", type=int, help="shrink pictures to at most this many pixels on the long side (quick runs)")
    p.add_argument("--stages", help="engine stages, a prefix of relax,permute,replace,fill (default: all)")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--rescore", action="store_true",
                   help="run nothing: recompute every figure and picture from the layouts of OUT/report.json, "
                        "keeping their measured seconds")


def load_case(source: str, size, data: str, max_side: int | None = None) -> np.ndarray:
    """A case's picture (``data:NAME`` under ``data``/images, or ``skimage:NAME``), at most ``max_side`` wide."""
    if source.startswith("data:"):
        path = Path(data) / "images" / source[len("data:"):]
        if not path.exists():
            raise FileNotFoundError(path)
        source = str(path)
    return load_picture(source, size, max_side)


def _pick(text: str, allowed, what: str) -> list[str]:
    names = [s for s in text.split(",") if s]
    for name in names:
        if name not in allowed:
            raise InputError(f"unknown {what} {name!r}; choose from {', '.join(allowed)}", f"--{what}s")
    return names


def rows(args):
    from baselines.graphcut import classic_mosaic
    from baselines.hausner import hausner_mosaic

    if args.rescore:
        yield from rescored(args)
        return
    methods = _pick(args.methods, METHODS, "method")
    try:
        strengths = [float(f) for f in args.features.split(",")]
    except ValueError:
        raise InputError(f"expected comma-separated numbers, got {args.features!r}", "--features") from None
    if not all(0 < f <= 1 for f in strengths):
        raise InputError(f"barrier strengths must be in (0, 1], got {args.features}", "--features")
    for case in _pick(args.cases, CASES, "case"):
        source, size = CASES[case]
        try:
            image = load_case(source, size, args.data, args.max_side)
        except FileNotFoundError as exc:
            say(f"skip {case}: {exc} not found")
            continue
        rows_, cols_ = image.shape[:2]
        tile = float(np.sqrt(rows_ * cols_ / args.n))
        side = {m: max(3, int(round(np.sqrt(f * rows_ * cols_ / args.n)))) for m, f in SQUARE_COVERAGE.items()}
        regions = segment_regions(image, tile, REFERENCE_FEATURES)
        runs = []
        for spec in args.tiles.split(","):
            tiles = load_tileset(spec)
            variants = [(f"barriers-{f:g}", f) for f in strengths] if "barriers" in methods else []
            variants += [("no-barriers", 0.0)] if "no-barriers" in methods else []
            for method, features in variants:
                runs.append((f"{method}-{spec}", spec, lambda t=tiles, f=features: image_mosaic(
                    image, t, n=args.n, features=f, seed=args.seed, stages=args.stages, name=f"{case}.png")))
        if "graphcut" in methods:
            runs.append(("graphcut", "square", lambda: classic_mosaic(image, tile_size=side["graphcut"], seed=args.seed)))
        if "hausner" in methods:
            runs.append(("hausner", "square", lambda: hausner_mosaic(image, tile_size=side["hausner"], seed=args.seed)))
        for name, spec, fn in runs:
            layout, median, times = timed(fn, args.repeat)
            row = {"case": case, "size": f"{cols_}x{rows_}", "method": name, "tiles": spec, "seconds": round(median, 1),
                   "_times": times}
            if layout.method == "hu2016":
                row.update({k: v for k, v in engine_columns(layout, median).items() if k in ("peak_mb",)})
                row["domain_s"] = layout.stats["image"]["domain_seconds"]
            else:
                row["side_px"] = side[name]
            yield scored(row, layout, image, tile, regions, args.out)


def scored(row: dict, layout, image: np.ndarray, tile: float, regions: np.ndarray, out) -> dict:
    """``row`` with the layout's quality figures, its layout and its picture kept under ``out``."""
    quality = image_quality(layout, image, tile, regions=regions)
    layout.stats["image_quality"] = quality
    name = f"{row['case']}-{row['method']}"
    kept = keep_layout(layout, out, name)
    picture = Path(out) / f"{name}.png"
    write_atomic(picture, encode_png(layout_image(layout, pixel_scale=1.0, background=DEFAULT_GROUT,
                                                  extent=picture_extent(image))))
    figures = {"n": len(layout), "coverage_%": round(100 * quality["coverage"], 2),
               "straddling_%": round(100 * quality["straddling"], 2), "delta_e": round(quality["delta_e"], 3),
               "_layout": kept, "_picture": str(picture)}
    if "features" in layout.params:  # the engine's barrier strength, as the layout records it
        figures["features"] = layout.params["features"]
    return {**row, **figures}


def rescored(args):
    """The rows of ``OUT/report.json`` with every figure recomputed from their layouts (``--rescore``)."""
    report = Path(args.out) / "report.json"
    if not report.is_file():
        raise InputError("no report to rescore", str(report))
    previous = read_json(report).get("rows", [])
    cases = {}
    for row in previous:
        case = row["case"]
        if case not in cases:
            source, size = CASES[case]
            image = load_case(source, size, args.data, args.max_side)
            tile = float(np.sqrt(image.shape[0] * image.shape[1] / args.n))
            cases[case] = image, tile, segment_regions(image, tile, REFERENCE_FEATURES)
        image, tile, regions = cases[case]
        yield scored(row, read_layout(row["_layout"]), image, tile, regions, args.out)
