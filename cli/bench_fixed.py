"""``mosaicist bench fixed``: real fixed-size tiles (``--fixed-size``) beside the paper's scaled tiles.

Each case packs a domain twice at the same mean tile size: with the scaled
method of Hu et al. 2016 (``n = area / tile_size**2`` tiles, each scaled to
its desired size) and with real tiles of exactly ``tile_size**2`` area
(:mod:`mosaic2d.fixed_size`), both the full Algorithm 1, same seed. For the
real tiles it reports the largest relative area error of any tile, whether
the independent check passes (it verifies every tile's real area) and the
bill of materials' total against the tile count. The bunny case is a small
one (about 500 stones; the 2,000-stone run of ``bench surface`` takes ~9
minutes with the scaled method alone).
"""

from __future__ import annotations

import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from mosaic2d.domain import load_domain
from mosaic2d.engine import pack
from mosaic2d.errors import InputError
from mosaic2d.fixed_size import bill_of_materials, real_tiles
from mosaic2d.layout_check import check_document
from mosaic2d.layout_io import layout_to_dict
from mosaic2d.tilesets import load_tileset
from surface.domain import load_surface

from .bench import keep_layout
from .common import add_data_arg

#: name -> (domain: "square" or a mesh in DATA/meshes, tile set, tile size in domain units)
CASES = {
    "square-convex": ("square", "convex", 1.0),
    "square-stones": ("square", "stones", 1.0),
    "bowl-stones": ("bowl_hemisphere.obj", "stones", 0.112),
    "bunny-stones-500": ("stanford_bunny.obj", "stones", 0.107),
}


def add_args(p):
    p.add_argument("--cases", default=",".join(CASES), help="comma-separated subset of: " + ", ".join(CASES))
    p.add_argument("--seed", type=int, default=1)
    add_data_arg(p)


def rows(args):
    """Two rows per case, scaled then fixed size, as each run finishes."""
    for name in args.cases.split(","):
        if name not in CASES:
            raise InputError(f"unknown case {name!r}; choose from {', '.join(CASES)}", "--cases")
        where, spec, size = CASES[name]
        if where == "square":
            domain = scaled_domain = load_domain(where)
        else:
            mesh = Path(args.data) / "meshes" / where
            if not mesh.is_file():
                raise InputError("no such mesh (give the shared data folder with --data)", str(mesh))
            scaled_domain = load_surface(mesh)
            domain = replace(scaled_domain, adaptive=False)  # real tiles: one size everywhere (cli/surface.py)
        tiles = load_tileset(spec)
        n = int(round(domain.area / size**2))
        for method in ("scaled", "fixed size"):
            t0 = time.perf_counter()
            if method == "scaled":
                layout = pack(scaled_domain, tiles, n=n, seed=args.seed)
            else:
                layout = pack(domain, tiles, seed=args.seed, real=real_tiles(tiles, size))
            seconds = time.perf_counter() - t0
            path = keep_layout(layout, args.out, f"{name}-{method.split()[0]}")
            row = {"case": name, "domain": where, "tileset": spec, "tile_size": size, "method": method,
                   "tiles": len(layout), "coverage_%": round(100 * layout.coverage, 2),
                   "seconds": round(seconds, 1)}
            if method == "fixed size":
                areas = np.array([t.area for t in layout.tiles])
                bom = bill_of_materials(layout)
                row.update({"initial_tiles": layout.params["n"],
                            "max_area_error": float(np.abs(areas / size**2 - 1).max()),
                            "bom_total": sum(r[1] for r in bom), "shapes": len(bom),
                            "check": "OK" if check_document(layout_to_dict(layout)).ok else "FAIL",
                            **layout.stats["fixed_size"]})
            row["layout"] = path
            yield row
