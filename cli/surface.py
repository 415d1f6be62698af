"""``mosaicist surface``: irregular tiles on a triangle mesh (Hu et al. 2016 on surfaces)."""

from __future__ import annotations

import time
from dataclasses import replace
from pathlib import Path

import cv2
import numpy as np

from mosaic2d.engine.pipeline import pack
from mosaic2d.engine.placement import tile_count
from mosaic2d.errors import InputError
from mosaic2d.invariants import validate
from mosaic2d.io.files import write_all
from mosaic2d.io.layout_file import dumps_layout
from mosaic2d.io.raster import read_image
from mosaic2d.io.render import DEFAULT_GROUT, encode_png, parse_color
from mosaic2d.realtiles.sheet import sheet_svg
from mosaic2d.size_ratio import size_ratio_stats
from mosaic2d.tilesets import load_tileset
from surface.atlas import bake, uv_atlas
from surface.colour import (
    load_colour_mesh,
    mesh_colours,
    palette_colours,
    parse_palette,
    parse_view,
    projected_colours,
    random_palette_colours,
)
from surface.domain import SurfaceDomain
from surface.export import mosaic_scene, textured_glb, textured_obj
from surface.mesh import load_mesh
from surface.render import DEFAULT_VIEW, render_textured
from surface.sheet import chart_panels

from . import real_tiles
from .common import (
    TILES_HELP,
    acute_angle,
    add_diversity_args,
    add_gap_arg,
    add_run_args,
    check_cost,
    color,
    diversity_options,
    gap_options,
    naming,
    non_negative_int,
    positive_float,
    positive_int,
    progress_for,
    say,
    summary,
    unit_float,
    warn_without_outputs,
    writable,
)

#: Tiles on a mesh when neither --n nor --tile-size is given.
DEFAULT_TILES = 1000


def add_args(p):
    p.add_argument("mesh", help="triangle mesh: .obj, .ply, .off, .stl, .glb or .gltf")
    p.add_argument("--tiles", default="stones", help=TILES_HELP)
    count = p.add_mutually_exclusive_group()
    count.add_argument("--n", type=positive_int, help=f"number of tiles (default {DEFAULT_TILES}, or from --tile-size)")
    count.add_argument("--tile-size", type=positive_float,
                       help="mean tile size in mesh units: n = mesh area / tile-size^2")
    p.add_argument("--part", type=non_negative_int,
                   help="pack the K-th largest connected part of the mesh (0: all parts together; default: the "
                        "largest, with a warning when there are several)")
    p.add_argument("--feature-angle", type=positive_float, default=60.0,
                   help="dihedral angle (degrees) above which an edge is a sharp feature barrier (default %(default)s)")
    p.add_argument("--chart-angle", type=acute_angle, default=SurfaceDomain.chart_angle,
                   help="largest angle (degrees) between a tile's normal and the plane of the chart it is optimised "
                        "in: smaller charts cover a little more and take longer (20 against 30: about +0.5 points of "
                        "coverage and +37%% time on the bunny; default %(default)s)")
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
    add_gap_arg(p, "mesh units")
    real_tiles.add_args(p, "mesh units (required)")
    add_run_args(p)
    colour = p.add_argument_group("tile colours (default: the mesh's own texture or vertex colours where it has them, "
                                  "else a stone palette by shape)")
    source = colour.add_mutually_exclusive_group()
    source.add_argument("--colour-image", metavar="IMG",
                        help="colour every tile from this image, projected orthographically along --view through "
                             "the mesh (the image covers the mesh's silhouette box)")
    source.add_argument("--palette", help="colour every tile from a palette at random: 'stone' or #rrggbb,#rrggbb,...")
    colour.add_argument("--colour-variation", type=unit_float, default=0.08,
                        help="per-tile brightness variation of --palette colours, a fraction (default %(default)s)")
    colour.add_argument("--view", default=",".join(f"{a:g}" for a in DEFAULT_VIEW),
                        help="AZIMUTH,ELEVATION in degrees (y up): the camera of --png and the direction "
                             "--colour-image is projected along (default %(default)s)")
    out = p.add_argument_group("outputs")
    out.add_argument("-o", "--output", help="GLB of the base mesh and the tiles as slabs (.glb)")
    out.add_argument("--textured", metavar="GLB",
                     help="GLB of the base mesh with the mosaic baked into a texture (xatlas UV atlas)")
    out.add_argument("--obj", help="the textured mesh as OBJ, with FILE.mtl and FILE.png beside it (.obj)")
    out.add_argument("--texture-size", type=positive_int, default=2048,
                     help="baked texture width and height in texels (default %(default)s)")
    out.add_argument("--grout", type=color, default=DEFAULT_GROUT,
                     help="grout colour in the baked texture, #rrggbb (default %(default)s, dark enough that no "
                          "stone palette colour reads as a gap)")
    out.add_argument("--json", help="layout JSON (every tile with its colour)")
    out.add_argument("--png", help="picture of the baked texture on the mesh (.png)")
    out.add_argument("--size", type=positive_int, default=1024,
                     help="PNG width and height in pixels (default %(default)s)")


def _targets(args) -> dict[str, Path]:
    """Output kind -> path, each checked writable (and distinct) before any work (the OBJ's MTL and PNG too)."""
    targets = {}
    obj = Path(args.obj) if args.obj else None
    for kind, text, suffix in (("glb", args.output, ".glb"), ("textured", args.textured, ".glb"),
                               ("obj", args.obj, ".obj"), ("mtl", obj and obj.with_suffix(".mtl"), ".mtl"),
                               ("obj_png", obj and obj.with_suffix(".png"), ".png"),
                               ("json", args.json, ".json"), ("png", args.png, ".png")):
        if text is None:
            continue
        text = str(text)
        if Path(text).suffix.lower() != suffix:
            raise InputError(f"must end in {suffix}", text)
        clash = [k for k, p in targets.items() if Path(text).resolve() == p.resolve()]
        if clash:
            raise InputError(f"given as two outputs ({OUTPUT_NAMES[clash[0]]} and {OUTPUT_NAMES[kind]})", text)
        targets[kind] = writable(text)
    return targets


#: Output kind -> how an error names it.
OUTPUT_NAMES = {"glb": "-o", "textured": "--textured", "obj": "--obj", "mtl": "the material file of --obj",
                "obj_png": "the texture file of --obj", "json": "--json", "png": "--png"}


def run(args) -> int:
    targets = _targets(args)
    extra_targets = real_tiles.targets(args, targets.values())
    if args.fixed_size and args.tile_size is None:
        raise InputError("needs --tile-size, the real tile size in mesh units", "--fixed-size")
    if args.feature_angle >= 180:
        raise InputError(f"must be below 180 degrees, got {args.feature_angle:g}", "--feature-angle")
    view = parse_view(args.view)
    palette = parse_palette(args.palette) if args.palette else None
    image = read_image(args.colour_image, cv2.IMREAD_COLOR)[:, :, ::-1] if args.colour_image else None
    with naming(args.mesh):
        mesh = load_mesh(args.mesh, args.part)
    with naming(args.tiles):
        tiles = load_tileset(args.tiles)
    real = real_tiles.real(args, tiles)
    if real is not None:
        n = real.count(mesh.area)
    elif args.n is None and args.tile_size is None:
        n = DEFAULT_TILES
    else:
        n = tile_count(mesh, args.n, args.tile_size or 1.0)
    check_cost(n)
    warn_without_outputs([*targets.values(), *extra_targets.values()])
    progress = progress_for(args)
    progress.stage("mesh: refinement, curvature, barriers")
    domain = SurfaceDomain(mesh, name=args.mesh, feature_angle=args.feature_angle,
                           adaptive=not (args.uniform or args.fixed_size), orient=args.orient,
                           symmetry=args.symmetry, chart_angle=args.chart_angle).for_tiles(n)
    options = {"stages": args.stages} if args.stages else {}
    if real is not None:
        options["sizing"] = real
    options.update(diversity_options(args, tiles), **gap_options(args))
    if args.iterations:
        options["iterations"] = args.iterations
    progress.stage("initial placement")
    t0 = time.perf_counter()
    layout = pack(domain, tiles, n=n, seed=args.seed, progress=progress, **options)
    seconds = time.perf_counter() - t0
    progress.stage("colours, texture baking, rendering")
    layout.stats.update(size_ratio_stats(domain, layout))
    validate(layout)
    panels = []
    if real is not None:  # tiles listed in sheet order, so a tile's number is its place in the layout
        order, panels = chart_panels(domain, layout, tiles)
        layout.tiles[:] = [layout.tiles[k] for k in order]
    rings = [t.polygon for t in layout.tiles]
    normals = np.array([t.normal for t in layout.tiles]).reshape(-1, 3)
    colours = _colours(args, tiles, layout, domain, image, palette, view)
    layout.tiles[:] = [t.__class__(**{**t.__dict__, "color": tuple(int(c) for c in rgb)})
                       for t, rgb in zip(layout.tiles, colours)]
    files = []
    if real is not None:
        panels = [replace(p, colours=colours[p.numbers - 1]) for p in panels]  # the tiles' final colours
        files += real_tiles.files(layout, extra_targets, lambda _: sheet_svg(panels))
    if "json" in targets:
        files.append((targets["json"], dumps_layout(layout)))
    if "glb" in targets:
        files.append((targets["glb"], mosaic_scene(domain.mesh, rings, normals, colours).export(file_type="glb")))
    if {"textured", "obj", "png"} & targets.keys():
        atlas = uv_atlas(domain.mesh, resolution=args.texture_size)
        texture = bake(atlas, rings, normals, colours, size=args.texture_size, grout=parse_color(args.grout))
        if "textured" in targets:
            files.append((targets["textured"], textured_glb(atlas, texture)))
        if "obj" in targets:
            obj = textured_obj(atlas, texture, targets["obj"].stem)
            files += [(targets[kind], obj[targets[kind].name]) for kind in ("obj", "mtl", "obj_png")]
        if "png" in targets:
            picture = render_textured(domain.mesh, atlas.corner_uv, texture, size=(args.size, args.size), view=view)
            files.append((targets["png"], encode_png(picture)))
    progress.close()
    write_all(files)
    ratio = layout.stats["size_ratio"]
    refine = domain.mesh.metadata.get("max_edge")
    say(summary(layout, seconds) + f", size/DTS in [0.7, 1.2]: {100 * ratio['share_0.7_1.2']:.1f}%"
        + (f", mesh refined to edges <= {refine:.3g} ({len(domain.mesh.faces)} faces)" if refine else "")
        + (real_tiles.summary(layout) if real is not None else ""))
    return 0


def _colours(args, tiles, layout, domain, image, palette, view) -> np.ndarray:
    """Every tile's colour, ``(t, 3) uint8``, from the first source given (see the option group)."""
    rings = [t.polygon for t in layout.tiles]
    if image is not None:
        return projected_colours(image, rings, domain.mesh.vertices, view)
    if palette is not None:
        return random_palette_colours(len(rings), palette, args.seed, variation=args.colour_variation)
    own = load_colour_mesh(args.mesh)
    if own is not None:
        return mesh_colours(own, rings)
    names = {t.name: k for k, t in enumerate(tiles)}
    return palette_colours(np.array([names[t.shape] for t in layout.tiles], dtype=np.int64), rng=args.seed)
