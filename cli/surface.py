"""``mosaicist surface``: irregular tiles on a triangle mesh (Hu et al. 2016 on surfaces)."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from mosaic2d.engine import pack
from mosaic2d.errors import InputError
from mosaic2d.fileio import check_writable, write_all
from mosaic2d.layout_io import dumps_layout
from mosaic2d.metrics import validate
from mosaic2d.placement import tile_count
from mosaic2d.render import encode_png
from mosaic2d.resources import check_memory
from mosaic2d.tilesets import load_tileset
from surface.domain import load_surface
from surface.export import mosaic_scene, tile_colours
from surface.render import render

from .common import (add_diversity_args, add_run_args, diversity_options, naming, positive_float, positive_int,
                     progress_for, say, summary)

#: Tiles on a mesh when neither --n nor --tile-size is given.
DEFAULT_TILES = 1000


def add_args(p):
    p.add_argument("mesh", help="triangle mesh: .obj, .ply, .off, .stl, .glb or .gltf")
    p.add_argument("--tiles", default="stones",
                   help="convex, letters, stones[:PHOTO], clipart[:FOLDER], uniform[:SPEC], or a file/folder")
    count = p.add_mutually_exclusive_group()
    count.add_argument("--n", type=positive_int, help=f"number of tiles (default {DEFAULT_TILES}, or from --tile-size)")
    count.add_argument("--tile-size", type=positive_float,
                       help="mean tile size in mesh units: n = mesh area / tile-size^2")
    p.add_argument("--feature-angle", type=positive_float, default=60.0,
                   help="dihedral angle (degrees) above which an edge is a sharp feature barrier (default %(default)s)")
    p.add_argument("--uniform", action="store_true", help="same desired size everywhere (no curvature sizing)")
    p.add_argument("--orient", choices=("free", "principal"), default="free",
                   help="principal: every tile's rotation follows the smoothed principal-curvature direction "
                        "field (section 7.1); only translation and scale are optimised (default %(default)s)")
    p.add_argument("--symmetry", type=int, choices=(2, 4), default=4,
                   help="directions of --orient principal a half (2) or quarter (4) turn apart are the same "
                        "(4 for square-ish tiles; default %(default)s)")
    p.add_argument("--stages", help="comma-separated prefix of relax,permute,replace,fill (default: all)")
    p.add_argument("--iterations", type=positive_int, help="iterations per barrier phase")
    add_diversity_args(p)
    add_run_args(p)
    p.add_argument("-o", "--output", help="GLB of the base mesh and the tiles as slabs (.glb)")
    p.add_argument("--json", help="layout JSON")
    p.add_argument("--png", help="rendered picture (.png)")
    p.add_argument("--size", type=positive_int, default=1024, help="PNG width and height in pixels (default %(default)s)")


def _targets(args) -> dict[str, Path]:
    """Output kind -> path, each checked writable (and distinct) before any work."""
    targets = {}
    for kind, text, suffix in (("glb", args.output, ".glb"), ("json", args.json, ".json"), ("png", args.png, ".png")):
        if text is None:
            continue
        if Path(text).suffix.lower() != suffix:
            raise InputError(f"must end in {suffix}", text)
        if any(Path(text).resolve() == p.resolve() for p in targets.values()):
            raise InputError("given as two outputs", text)
        targets[kind] = check_writable(text)
    return targets


def run(args) -> int:
    targets = _targets(args)
    if args.feature_angle >= 180:
        raise InputError(f"must be below 180 degrees, got {args.feature_angle:g}", "--feature-angle")
    with naming(args.mesh):
        domain = load_surface(args.mesh, feature_angle=args.feature_angle, adaptive=not args.uniform,
                              orient=args.orient, symmetry=args.symmetry)
    with naming(args.tiles):
        tiles = load_tileset(args.tiles)
    n = DEFAULT_TILES if args.n is None and args.tile_size is None else tile_count(domain, args.n, args.tile_size or 1.0)
    check_memory(n)
    options = {"stages": args.stages} if args.stages else {}
    options.update(diversity_options(args, tiles))
    if args.iterations:
        options["iterations"] = args.iterations
    progress = progress_for(args)
    t0 = time.perf_counter()
    layout = pack(domain, tiles, n=n, seed=args.seed, progress=progress, **options)
    seconds = time.perf_counter() - t0
    progress.close()
    layout.stats.update(surface_stats(domain, layout))
    validate(layout)
    names = {t.name: k for k, t in enumerate(tiles)}
    colours = tile_colours(np.array([names[t.shape] for t in layout.tiles]), rng=args.seed)
    layout.tiles[:] = [t.__class__(**{**t.__dict__, "color": tuple(int(c) for c in rgb)})
                       for t, rgb in zip(layout.tiles, colours)]
    rings = [t.polygon for t in layout.tiles]
    normals = np.array([t.normal for t in layout.tiles]).reshape(-1, 3)
    files = []
    if "json" in targets:
        files.append((targets["json"], dumps_layout(layout)))
    if "glb" in targets:
        files.append((targets["glb"], mosaic_scene(domain.mesh, rings, normals, colours).export(file_type="glb")))
    if "png" in targets:
        picture = render(domain.mesh, rings, colours, normals=normals, size=(args.size, args.size))
        files.append((targets["png"], encode_png(picture)))
    write_all(files)
    ratio = layout.stats["size_ratio"]
    say(summary(layout, seconds) + f", size/DTS in [0.7, 1.2]: {100 * ratio['share_0.7_1.2']:.1f}%")
    return 0


def surface_stats(domain, layout) -> dict:
    """Fig. 5c-d: the ratio of every tile's size to the desired tile size at its centre."""
    if not layout.tiles:
        return {"size_ratio": {"share_0.7_1.2": 0.0, "histogram": [], "bins": []}}
    centers = np.array([t.center for t in layout.tiles])
    desired = np.sqrt(domain.area / layout.params["n"]) * domain.size_field(centers)
    ratio = np.array([t.scale for t in layout.tiles]) / desired
    bins = np.linspace(0.0, 1.5, 16)
    return {"size_ratio": {"share_0.7_1.2": float(np.mean((ratio >= 0.7) & (ratio <= 1.2))),
                           "median": float(np.median(ratio)),
                           "histogram": np.histogram(np.clip(ratio, 0, 1.5), bins=bins)[0].tolist(),
                           "bins": bins.tolist()}}
