"""``mosaicist bench surface``: Hu et al. 2016's surface figures (Fig. 8) beside ours.

Each case packs a mesh of ``--data``/meshes with the full Algorithm 1 and
reports the paper's coverage beside ours, the share of size/DTS ratios in
[0.7, 1.2] (Fig. 5c-d), the stage times and the median seconds over
``--seeds``. Every layout passes the independent surface check before it is
kept. ``flat-square`` packs a flat square mesh and the planar square of the
same size with the same tiles and seed: the surface path should give the
plane's coverage.

Tile sets stand in for the paper's where ours differ: Fig. 7(h), used on
the double torus, is a photographed set like our ``stones``; the bowl's
"fruit" set is the game-icons clip art of ``--data`` (fruit and leaves).
The committed reports are ``benchmarks/surface`` (bunny-2000, the double torus
and the bowl), ``benchmarks/surface-meshes`` (the open meshes),
``benchmarks/surface-large`` (``--cases bunny-4753``) and
``benchmarks/surface-flat`` (the flat square), run side by side; the egg is in
the suite but has not finished a committed run yet.
"""

from __future__ import annotations

import statistics
import time
from pathlib import Path

import numpy as np
import trimesh

from mosaic2d.domain import load_domain
from mosaic2d.engine import pack
from mosaic2d.errors import InputError
from mosaic2d.fileio import write_atomic
from mosaic2d.render import encode_png
from mosaic2d.tilesets import load_tileset
from surface.domain import load_surface
from surface.export import tile_colours
from surface.render import render

from .bench import engine_columns, keep_layout
from .bench_paper import _seeds
from .common import add_data_arg
from .surface import surface_stats

#: name -> (mesh file in DATA/meshes or "flat-square", tile set, n, paper's coverage %, what the paper shows)
CASES = {
    "bunny-2000": ("stanford_bunny.obj", "stones", 2000, None, "issue 8: stones, 85-89% on surfaces (section 7)"),
    "bunny-4753": ("stanford_bunny.obj", "convex", 4753, 88.1, "Fig. 8, bunny, convex set 7(a)"),
    "double-torus-1530": ("double_torus.obj", "stones", 1530, 86.5, "Fig. 8, double torus, set 7(h)"),
    "bowl-500": ("bowl_hemisphere.obj", "clipart:game-icons/svg", 500, 78.8, "Fig. 8, bowl, fruit clip art"),
    "egg-1000": ("egg_drop.obj", "letters", 1000, 80.1, "Fig. 8, egg, letters"),
    "face-mask-500": ("face_mask_open.obj", "stones", 500, None, "open mesh"),
    "mountain-500": ("mountain_open.obj", "stones", 500, None, "open mesh"),
    "plane-holes-500": ("plane_holes.obj", "stones", 500, None, "open mesh with holes"),
    "flat-square-400": ("flat-square", "convex", 400, None, "flat mesh against the planar square"),
}
DEFAULT_CASES = tuple(CASES)


def add_args(p):
    p.add_argument("--cases", default=",".join(DEFAULT_CASES), help="comma-separated subset of: " + ", ".join(CASES))
    p.add_argument("--seeds", default="1", help="comma-separated seeds; medians over them (default %(default)s)")
    add_data_arg(p)


def flat_square(side: float = 20.0, cells: int = 20) -> trimesh.Trimesh:
    """A flat ``side`` x ``side`` square in the z = 0 plane, ``cells`` x ``cells`` quads split in two."""
    t = np.linspace(0.0, side, cells + 1)
    x, y = np.meshgrid(t, t)
    vertices = np.c_[x.ravel(), y.ravel(), np.zeros(x.size)]
    k = np.arange(cells * (cells + 1)).reshape(cells, cells + 1)[:, :-1].ravel()
    faces = np.r_[np.c_[k, k + 1, k + cells + 2], np.c_[k, k + cells + 2, k + cells + 1]]
    return trimesh.Trimesh(vertices, faces, process=False)


def rows(args):
    """The rows, one per case, as each case finishes."""
    seeds = _seeds(args.seeds)
    meshes = Path(args.data) / "meshes"
    for name in args.cases.split(","):
        if name not in CASES:
            raise InputError(f"unknown case {name!r}; choose from {', '.join(CASES)}", "--cases")
        mesh, spec, n, paper, what = CASES[name]
        if mesh == "flat-square":  # written beside the layouts, so that mosaicist check finds the mesh
            path = Path(args.out) / "flat-square.obj"
            write_atomic(path, flat_square().export(file_type="obj"))
            domain = load_surface(path)
        else:
            if not (meshes / mesh).is_file():
                raise InputError("no such mesh (give the shared data folder with --data)", str(meshes / mesh))
            domain = load_surface(meshes / mesh)
        tiles = load_tileset(f"clipart:{Path(args.data) / 'clipart' / spec[8:]}" if spec.startswith("clipart:") else spec)
        runs = []
        for seed in seeds:
            t0 = time.perf_counter()
            layout = pack(domain, tiles, n=n, seed=seed)
            runs.append((layout, engine_columns(layout, time.perf_counter() - t0)))
            layout.stats.update(surface_stats(domain, layout))
        layout = runs[0][0]
        path = keep_layout(layout, args.out, name)  # the independent surface check, then stored
        write_atomic(Path(args.out) / f"{name}.png", encode_png(_picture(domain, layout, tiles)))
        row = {"case": name, "shows": what, "mesh": mesh, "tileset": spec, "tiles": len(layout), "paper_%": paper,
               "coverage_%": _median(100 * r[0].coverage for r in runs)}
        for stage in layout.stats["coverage"]:
            row[f"{stage}_%"] = _median(100 * r[0].stats["coverage"][stage] for r in runs)
        row["size_0.7_1.2_%"] = _median(100 * r[0].stats["size_ratio"]["share_0.7_1.2"] for r in runs)
        if mesh == "flat-square":
            plane = [pack(load_domain("square"), tiles, n=n, seed=seed).coverage for seed in seeds]
            row["plane_%"] = _median(100 * c for c in plane)
        for key in runs[0][1]:
            values = [r[1][key] for r in runs if r[1].get(key) is not None]
            row[key] = round(statistics.median(values), 1) if values else None
        row.update({"seeds": ",".join(map(str, seeds)), "runs": len(runs),
                    "coverage_by_run_%": [round(100 * r[0].coverage, 2) for r in runs],
                    "size_ratio_histogram": layout.stats["size_ratio"]["histogram"], "layout": path})
        yield row


def _picture(domain, layout, tiles, size: int = 768) -> np.ndarray:
    """The run with its tiles as slabs coloured by shape (``mosaicist surface -o`` shows them so)."""
    names = {t.name: k for k, t in enumerate(tiles)}
    colours = tile_colours(np.array([names[t.shape] for t in layout.tiles]), rng=layout.seed)
    normals = np.array([t.normal for t in layout.tiles]).reshape(-1, 3)
    return render(domain.mesh, [t.polygon for t in layout.tiles], colours, normals=normals, size=(size, size))


def _median(values) -> float:
    return round(statistics.median(list(values)), 2)
