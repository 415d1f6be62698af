"""``mosaicist bench scale``: how the engine's cost grows with the tile count (issue 9).

Each size runs in a fresh Python process, so that its peak memory
(``ru_maxrss``) is its own. The domain is a rectangle of aspect 2:1 and the
tile size follows its area, so every size packs tiles of the same relative
size. ``step_ms`` is the mean wall time of one relaxation step (partition,
containment, verification); ``us_per_tile_step`` divides it by the tile
count, and stays flat when the step is linear in it.
"""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

from mosaic2d.domain import load_domain
from mosaic2d.engine import pack, parse_stages
from mosaic2d.errors import InputError
from mosaic2d.tilesets import load_tileset

from .bench import engine_columns, keep_layout


def add_args(p):
    p.add_argument("--sizes", default="400,1600,6400", help="comma-separated tile counts (default %(default)s)")
    p.add_argument("--tiles", default="convex")
    p.add_argument("--stages", default="relax", help="stage prefix to run, as for pack (default %(default)s: Algorithm 2)")
    p.add_argument("--seed", type=int, default=1)


def case(tiles: str, n: int, stages: str, seed: int, out: str) -> dict:
    """One size: pack, keep the layout, and return its row (run in the child process)."""
    domain = load_domain("rect:2x1")
    tileset = load_tileset(tiles)
    pack(domain, tileset, n=20, seed=seed, stages="relax")  # load the compiled code before timing
    t0 = time.perf_counter()
    layout = pack(domain, tileset, n=n, seed=seed, stages=stages)
    row = {"tiles": tiles, "n": n, "stages": stages, "coverage": round(100 * layout.coverage, 2)}
    row.update(engine_columns(layout, time.perf_counter() - t0))
    row["us_per_tile_step"] = round(1000 * row["step_ms"] / n, 1)
    row["layout"] = keep_layout(layout, Path(out), f"{tiles}-{n}-{stages.replace(',', '_')}")
    return row


def rows(args) -> list[dict]:
    parse_stages(args.stages)
    try:
        sizes = [int(s) for s in args.sizes.split(",")]
    except ValueError:
        raise InputError(f"sizes must be comma-separated integers, got {args.sizes!r}", "--sizes") from None
    out = []
    for n in sizes:
        spec = json.dumps([args.tiles, n, args.stages, args.seed, str(args.out)])
        proc = subprocess.run([sys.executable, "-m", "cli.bench_scale", spec], capture_output=True, text=True)
        if proc.returncode != 0:
            raise RuntimeError(f"bench scale n={n} failed: {proc.stderr.strip().splitlines()[-1:]}")
        out.append(json.loads(proc.stdout.strip().splitlines()[-1]))
    return out


if __name__ == "__main__":
    print(json.dumps(case(*json.loads(sys.argv[1]))))
