"""``mosaicist bench paper``: full Algorithm 1 against Hu et al. 2016's planar figures.

Every case runs once per seed of ``--seeds`` (and ``--repeat`` times for
the 400-tile cases); coverage and seconds are medians over the runs. Each
combinatorial stage is also run as a control, the same relaxations without
the moves (``EngineParams.control``), so the table shows what each move
itself gains: ``permute_%`` against ``permute_ctrl_%`` and so on.
"""

from __future__ import annotations

import statistics
import time

from mosaic2d.domain import load_domain
from mosaic2d.engine import pack
from mosaic2d.errors import InputError
from mosaic2d.tilesets import load_tileset

from .bench import engine_columns, keep_layout

#: name -> (tile set, n, domain, paper's coverage %, what the paper shows); domains of any area
#: (the desired tile size follows the area), shaped like the paper's figures
CASES = {
    "uniform-400": ("uniform", 400, "square", 78.3, "Fig. 6a, one shape"),
    "convex-400": ("convex", 400, "square", 86.4, "Fig. 6b, varied convex set"),
    "convex-800": ("convex", 800, "square", 83.19, "Fig. 11, 800 tiles"),
    "convex-1200": ("convex", 1200, "rect:40x30", 87.58, "Fig. 11, 1200 tiles"),
    "convex-5000": ("convex", 5000, "rect:100x50", None, "scale: 5,000 tiles (issue 9)"),
    "letters-400": ("letters", 400, "square", None, "Fig. 9, concave letters (no figure given)"),
    "stones-400": ("stones", 400, "square", None, "Fig. 8 reports 85-89% on surfaces"),
}
#: Fig. 11's 400-tile figure, for the same set at 400 tiles.
FIG11_400 = 80.02
DEFAULT_CASES = ("uniform-400", "convex-400", "letters-400", "stones-400")


def add_args(p):
    p.add_argument("--cases", default=",".join(DEFAULT_CASES), help="comma-separated subset of: " + ", ".join(CASES))
    p.add_argument("--seeds", default="1", help="comma-separated seeds; medians over them (default %(default)s)")
    p.add_argument("--repeat-large", type=int, default=1, help="runs per seed for cases over 400 tiles (default %(default)s)")
    p.add_argument("--no-control", action="store_true", help="skip the control relaxations (no *_ctrl_%% columns)")


def _seeds(text: str) -> list[int]:
    try:
        seeds = [int(s) for s in text.split(",")]
    except ValueError:
        raise InputError(f"seeds must be comma-separated integers, got {text!r}", "--seeds") from None
    return seeds


def rows(args) -> list[dict]:
    seeds = _seeds(args.seeds)
    out = []
    for name in args.cases.split(","):
        if name not in CASES:
            raise InputError(f"unknown case {name!r}; choose from {', '.join(CASES)}", "--cases")
        spec, n, domain_spec, paper, what = CASES[name]
        domain, tiles = load_domain(domain_spec), load_tileset(spec)
        repeat = args.repeat if n <= 400 else args.repeat_large
        runs = []
        for seed in seeds:
            for _ in range(max(1, repeat)):
                t0 = time.perf_counter()
                layout = pack(domain, tiles, n=n, seed=seed, control=not args.no_control)
                runs.append((seed, layout, engine_columns(layout, time.perf_counter() - t0)))
        seed, layout, _ = runs[0]
        path = keep_layout(layout, args.out, name)
        row = {"case": name, "shows": what, "domain": domain_spec, "tiles": len(layout), "paper_%": paper,
               "coverage_%": _median(100 * r[1].coverage for r in runs)}
        for stage in layout.stats["coverage"]:
            row[f"{stage}_%"] = _median(100 * r[1].stats["coverage"][stage] for r in runs)
            if stage in layout.stats.get("control_coverage", {}):
                row[f"{stage}_ctrl_%"] = _median(100 * r[1].stats["control_coverage"][stage] for r in runs)
        for key in runs[0][2]:
            values = [r[2][key] for r in runs if r[2].get(key) is not None]
            row[key] = round(statistics.median(values), 1) if values else None
        row.update({"seeds": ",".join(map(str, seeds)), "runs": len(runs),
                    "coverage_by_run_%": [round(100 * r[1].coverage, 2) for r in runs],
                    "seconds_by_run": [r[2]["seconds"] for r in runs], "layout": path})
        if name == "convex-400":
            row["paper_fig11_400_%"] = FIG11_400
        out.append(row)
    return out


def _median(values) -> float:
    return round(statistics.median(list(values)), 2)
