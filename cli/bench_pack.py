"""``mosaicist bench pack``: Algorithm 2 alone (no section 6), per tile set (issue: 75% at 400 convex tiles)."""

from __future__ import annotations


from mosaic2d.domain import load_domain
from mosaic2d.engine import pack
from mosaic2d.tilesets import load_tileset

from .bench import engine_columns, keep_layout, timed


def add_args(p):
    p.add_argument("--tiles", default="convex,letters,stones", help="comma-separated tile sets")
    p.add_argument("--domain", default="square")
    p.add_argument("--n", type=int, default=400)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--solvers", default="active-set",
                   help="comma-separated containment LP methods to compare in this one process: "
                        "active-set (centred), vertex (uncentred), ipm (reference)")


def rows(args) -> list[dict]:
    domain = load_domain(args.domain)
    out = []
    solvers = args.solvers.split(",")
    for spec in args.tiles.split(","):
        tiles = load_tileset(spec)
        for solver in solvers:
            layout, median, times = timed(lambda: pack(domain, tiles, n=args.n, seed=args.seed, stages="relax",
                                                       lp_solver=solver), args.repeat)
            name = f"{spec.replace(':', '_').replace('/', '_')}-n{args.n}"
            path = keep_layout(layout, args.out, name if len(solvers) == 1 else f"{name}-{solver}")
            row = {"tiles": spec, "lp": solver, "n": len(layout), "coverage": round(100 * layout.coverage, 2)}
            row.update(engine_columns(layout, median))
            row.update({"min_s": round(min(times), 1), "max_s": round(max(times), 1), "layout": path})
            out.append(row)
    return out
