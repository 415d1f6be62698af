"""``mosaicist check``: independent check of layout JSON files (:mod:`mosaic2d.layout_check`).

Every file gets one line: ``OK``, ``FAIL`` with every reason, or
``UNREADABLE`` with the reason it is not a readable layout (a missing file,
bad JSON, a malformed field, a tile of 2 points, a NaN, a self-intersecting
tile). Exit code 0 when every layout is valid and its claims hold, 1 if any
is not, 2 if any file is unreadable; every file is checked either way.
"""

from __future__ import annotations

import surface.layout_kind  # noqa: F401  (registers the surface layout kind)
from mosaic2d.errors import InputError
from mosaic2d.layout_check import check_file
from mosaic2d.tilesets import load_tileset

from .common import non_negative_float, say


def add_args(p):
    p.add_argument("layouts", nargs="+", help="mosaicist.layout/1 JSON files")
    p.add_argument("--tolerance", type=non_negative_float, default=1e-9,
                   help="allowed |claimed - recomputed| coverage, a fraction (default %(default)s)")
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
    return 2 if unreadable else (1 if bad else 0)
