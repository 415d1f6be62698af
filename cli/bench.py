"""``mosaicist bench SUITE``: the comparison tables, as text and JSON.

Each suite is a module ``cli.bench_<suite>`` with ``add_args(parser)`` and
``rows(args) -> list[dict]``. Every timed case is run ``--repeat`` times in
this one process and the median is reported (machines here are shared and
noisy); every layout is kept under ``--out`` so the figures can be rechecked
with ``mosaicist check``.
"""

from __future__ import annotations

import importlib
import json
import statistics
import time
from pathlib import Path

from mosaic2d.errors import InputError
from mosaic2d.fileio import check_writable, write_atomic
from mosaic2d.layout_io import write_layout
from mosaic2d.metrics import validate
from mosaic2d.timing import peak_memory_mb

from .common import say

SUITES = {
    "pack": "continuous optimisation alone (Algorithm 2): coverage and seconds per tile set",
    "scale": "engine scaling: milliseconds per relaxation step, stage seconds and peak memory against the tile count",
    "paper": "Hu et al. 2016 figures: full Algorithm 1 against the paper's coverage",
    "classic": "Liu et al. 2010 graph-cut mosaics on the paper-size images",
    "cvt": "engine vs Animosaics vs Fritzsche (Hu et al. Fig. 13), and Hausner on Starry Night",
    "diversity": "shape variety against coverage for values of --diversity (tile frequency as a second objective)",
    "surface": "Hu et al. 2016 Fig. 8 on meshes: coverage, size/DTS ratios and seconds beside the paper's",
    "image": "mosaics of pictures by every image method: coverage, boundary straddling, CIEDE2000 fidelity, seconds",
    "fixed": "real fixed-size tiles (--fixed-size) beside the scaled tiles: coverage, exact areas, bill of materials",
}


def add_args(p):
    sub = p.add_subparsers(dest="suite", required=True, parser_class=type(p))
    for name, help_text in SUITES.items():
        sp = sub.add_parser(name, help=help_text, description=help_text)
        sp.add_argument("--repeat", type=int, default=3, help="runs per case; the median time is reported")
        sp.add_argument("--out", default=f"bench-{name}", help="folder for the layouts and the JSON report")
        sp.add_argument("--json", help="write the report JSON here (default OUT/report.json)")
        importlib.import_module(f"cli.bench_{name}").add_args(sp)


def timed(fn, repeat: int):
    """Run ``fn()`` ``repeat`` times; return (last result, median seconds, all seconds)."""
    times, result = [], None
    for _ in range(max(1, repeat)):
        t0 = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t0)
    return result, statistics.median(times), times


#: Engine stages timed by :class:`mosaic2d.timing.StageTimer` and reported by the suites.
STAGE_COLUMNS = ("partition", "containment", "verification", "combinatorics")


def engine_columns(layout, wall: float) -> dict:
    """Time per stage, per-step milliseconds and peak memory of an engine run, beside its wall seconds.

    ``seconds`` leaves out the control relaxations (``control_s``), which
    only measure attribution (:class:`~mosaic2d.engine.EngineParams`);
    ``peak_mb`` is this process's peak resident memory so far.
    """
    timing = layout.stats.get("timing", {})
    control = timing.get("control", {}).get("seconds", 0.0)
    row = {"seconds": round(wall - control, 1)}
    row.update({f"{k}_s": round(timing.get(k, {}).get("seconds", 0.0), 1) for k in STAGE_COLUMNS})
    step = timing.get("step")
    row["steps"] = step["calls"] if step else 0
    row["step_ms"] = round(1000 * step["inclusive"] / step["calls"], 1) if step else None
    if control:
        row["control_s"] = round(control, 1)
    row["peak_mb"] = round(peak_memory_mb())
    return row


def keep_layout(layout, out: Path, name: str) -> str:
    """Validate and store a benchmark layout; return its path."""
    validate(layout)
    out.mkdir(parents=True, exist_ok=True)
    path = out / f"{name}.json"
    write_layout(layout, path)
    return str(path)


def format_table(rows: list[dict]) -> str:
    """Plain-text table of the rows (markdown pipe syntax, so it pastes into the README); lists stay in the JSON."""
    if not rows:
        return "(no rows)"
    cols = list(dict.fromkeys(k for r in rows for k, v in r.items() if not k.startswith("_") and not isinstance(v, list)))

    def cell(v):
        if isinstance(v, float):
            return f"{v:.4g}" if abs(v) < 1000 else f"{v:.0f}"
        return "" if v is None else str(v)

    grid = [[cell(r.get(c)) for c in cols] for r in rows]
    widths = [max(len(c), *(len(g[i]) for g in grid)) for i, c in enumerate(cols)]
    line = lambda vals: "| " + " | ".join(v.ljust(w) for v, w in zip(vals, widths)) + " |"
    return "\n".join([line(cols), "|" + "|".join("-" * (w + 2) for w in widths) + "|", *map(line, grid)])


def run(args) -> int:
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise InputError("is a file, expected a folder", args.out)
    target = check_writable(args.json) if args.json else None  # checked before the (long) runs
    out.mkdir(parents=True, exist_ok=True)
    target = target or check_writable(out / "report.json")
    args.out = out
    rows = []
    for row in importlib.import_module(f"cli.bench_{args.suite}").rows(args):
        rows.append(row)  # the report so far is kept after every case, so a long suite loses nothing
        write_atomic(target, json.dumps({"suite": args.suite, "repeat": args.repeat, "rows": rows}, indent=1))
    say(format_table(rows))
    say(f"report: {target}")
    return 0

