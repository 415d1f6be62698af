"""``mosaicist check``: independent check of layout JSON files (:mod:`mosaic2d.layout_check`).

Every file gets one line: ``OK``, ``FAIL`` with every reason, or
``UNREADABLE`` with the reason it is not a readable layout (a missing file,
bad JSON, a malformed field, a tile of 2 points, a NaN, a self-intersecting
tile). Exit code 0 when every layout is valid and its claims hold, 1 if any
is not, 2 if any file is unreadable; every file is checked either way.
"""

from __future__ import annotations

from mosaic2d.errors import InputError
from mosaic2d.layout_check import check_file
from mosaic2d.tilesets import load_tileset

from .common import non_negative_float, say


def add_args(p):
    p.add_argument("layouts", nargs="+", help="mosaicist.layout/1 JSON files")
    p.add_argument("--tolerance", type=non_negative_float, default=1e-9,
                   help="allowed |claimed - recomputed| coverage, a fraction (default %(default)s)")
    p.add_argument("--textured", help="a textured GLB/OBJ of the (one) layout: the share of tiles whose colour "
                                      "the texture shows at their centre's UV, within --levels (FAIL below 99%%)")
    p.add_argument("--levels", type=int, default=2, help="allowed difference per channel (default %(default)s)")
    p.add_argument("--tiles", help="tile set the layouts were made from: check each polygon against its meta "
                                   "object (default: against the other tiles of its shape)")


def run(args) -> int:
    reference = None
    if args.tiles:
        reference = {t.name: t.vertices for t in load_tileset(args.tiles)}
    bad, unreadable = 0, 0
    for path in args.layouts:
        try:
            report = check_file(path, tolerance=args.tolerance, reference=reference)
        except InputError as exc:
            unreadable += 1
            text = str(exc)
            say(f"{path}: UNREADABLE: {text[len(path) + 2:] if text.startswith(path + ': ') else text}")
            continue
        bad += not report.ok
        say(report.line(path))
    if args.textured and not unreadable:
        bad += not textured_ok(args.layouts, args.textured, args.levels)
    return 2 if unreadable else (1 if bad else 0)


#: Share of tiles whose colour the texture must show at their centre.
TEXTURE_AGREEMENT = 0.99


def textured_ok(layouts: list[str], textured: str, levels: int) -> bool:
    """Print and judge how many of the layout's tiles a textured model shows in their own colour."""
    import numpy as np
    import trimesh

    from mosaic2d.io.files import require_file
    from mosaic2d.io.layout_file import read_layout
    from surface.colour import texture_at

    if len(layouts) != 1:
        raise InputError("--textured checks one layout at a time", "--textured")
    layout = read_layout(layouts[0])
    if any(t.color is None or t.normal is None for t in layout.tiles):
        raise InputError("--textured needs a coloured surface layout", layouts[0])
    try:
        mesh = trimesh.load(require_file(textured), force="mesh", process=False)
        found = texture_at(mesh, np.array([t.center for t in layout.tiles]))
    except (ValueError, KeyError, IndexError, AttributeError) as exc:
        raise InputError(f"not a textured mesh ({exc})", textured) from None
    close = np.abs(found - np.array([t.color for t in layout.tiles])).max(axis=1) <= levels
    ok = close.mean() >= TEXTURE_AGREEMENT
    say(f"{textured}: {'OK' if ok else 'FAIL'}: {100 * close.mean():.2f}% of {len(close)} tiles show their colour "
        f"at their centre's UV (within {levels} levels)")
    return ok
