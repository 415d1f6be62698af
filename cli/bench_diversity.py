"""``mosaicist bench diversity``: coverage against shape variety for values of ``--diversity`` (issue 14).

Every tile set of ``--sets`` is packed into the square (400 tiles, full
Algorithm 1) once per value of ``--values``, and once per hard cap of
``--caps`` (a multiple of the fair share, with no penalty); each row gives the coverage,
the top shape's share against the fair share, the shapes in use and the
normalised entropy of the shape distribution (Fig. 5a-b), and a plot of
both against the knob is written beside the report.
"""

from __future__ import annotations

import time
from pathlib import Path

from mosaic2d.domain import load_domain
from mosaic2d.engine import pack
from mosaic2d.errors import InputError
from mosaic2d.fileio import write_atomic
from mosaic2d.tilesets import load_tileset

from .bench import engine_columns, keep_layout
from .common import add_data_arg

#: name -> tile-set spec; ``clipart:`` folders are relative to ``--data``/clipart
SETS = {
    "convex": "convex",
    "stones": "stones",
    "letters": "letters",
    "fontawesome": "clipart:fontawesome/svg",
    "game-icons": "clipart:game-icons/svg",
}


def add_args(p):
    p.add_argument("--sets", default=",".join(SETS), help="comma-separated subset of: " + ", ".join(SETS))
    p.add_argument("--values", default="0,0.1,0.2,0.5", help="comma-separated --diversity values (default %(default)s)")
    p.add_argument("--caps", default="2", help="comma-separated hard caps as multiples of the fair share, each run "
                                               "with --diversity 0 (default %(default)s; empty: none)")
    p.add_argument("--n", type=int, default=400, help="tiles (default %(default)s)")
    p.add_argument("--seed", type=int, default=1, help="seed (default %(default)s)")
    add_data_arg(p)


def _values(text: str) -> list[float]:
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        raise InputError(f"values must be comma-separated numbers, got {text!r}", "--values") from None
    if not all(0 <= v <= 1 for v in values):
        raise InputError("values must be in [0, 1]", "--values")
    return values


def rows(args) -> list[dict]:
    values = _values(args.values)
    caps = [float(c) for c in args.caps.split(",") if c.strip()]
    if any(c < 1 for c in caps):
        raise InputError("caps are multiples of the fair share, at least 1", "--caps")
    domain = load_domain("square")
    out = []
    for name in args.sets.split(","):
        if name not in SETS:
            raise InputError(f"unknown tile set {name!r}; choose from {', '.join(SETS)}", "--sets")
        spec = SETS[name]
        if spec.startswith("clipart:"):
            spec = f"clipart:{Path(args.data) / 'clipart' / spec[len('clipart:'):]}"
        tiles = load_tileset(spec)
        runs = [(value, None) for value in values] + [(0.0, cap / len(tiles)) for cap in caps]
        for value, cap in runs:
            t0 = time.perf_counter()
            layout = pack(domain, tiles, n=args.n, seed=args.seed, diversity=value, max_share=cap)
            columns = engine_columns(layout, time.perf_counter() - t0)
            d = layout.stats["shape_diversity"]
            label = f"{name}-d{value:g}" if cap is None else f"{name}-cap{cap * len(tiles):g}"
            out.append({"set": name, "shapes": len(tiles), "diversity": value,
                        "cap_x_fair": None if cap is None else round(cap * len(tiles), 3), "tiles": len(layout),
                        "coverage_%": round(100 * layout.coverage, 2),
                        "top_share_%": round(100 * d["top_share"], 2), "fair_share_%": round(100 * d["fair_share"], 2),
                        "top/fair": round(d["top_share"] / d["fair_share"], 2), "distinct": d["distinct"],
                        "entropy": round(d["entropy"], 3), "seconds": columns["seconds"],
                        "layout": keep_layout(layout, args.out, label)})
    _plot(out, Path(args.out) / "diversity.png")
    return out


def _plot(rows: list[dict], path: Path) -> None:
    """Coverage and top/fair share against the knob, one line per tile set."""
    import io

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
    for name in dict.fromkeys(r["set"] for r in rows):
        mine = [r for r in rows if r["set"] == name and r["cap_x_fair"] is None]
        x = [r["diversity"] for r in mine]
        a.plot(x, [r["coverage_%"] for r in mine], "o-", label=name)
        b.plot(x, [r["top/fair"] for r in mine], "o-", label=name)
    a.set(xlabel="--diversity", ylabel="coverage %", title="coverage")
    b.axhline(2.0, color="grey", lw=0.8, ls="--")
    b.set(xlabel="--diversity", ylabel="top share / fair share", title="most frequent shape")
    b.legend(fontsize=8)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100)
    plt.close(fig)
    write_atomic(path, buf.getvalue())
