"""``mosaicist tiles``: a contact sheet (PNG) or JSON export of a tile set."""

from __future__ import annotations

from mosaic2d.io.files import write_atomic
from mosaic2d.io.render import encode_png, tileset_sheet
from mosaic2d.tilesets import GENERATORS, load_tileset, write_tiles_json

from .common import check_output_file, naming, say


def add_args(p):
    p.add_argument("spec", nargs="?", help="tile set: " + ", ".join(f"{k} ({v[1]})" for k, v in GENERATORS.items())
                   + ", or a file/folder")
    p.add_argument("-o", "--output", help="sheet.png (contact sheet) or tiles.json (mosaicist.tiles/1)")


def run(args) -> int:
    if not args.spec:
        for name, (_, help_text) in GENERATORS.items():
            say(f"{name:10s} {help_text}")
        return 0
    out = check_output_file(args.output, (".png", ".json")) if args.output else None
    with naming(args.spec):
        tileset = load_tileset(args.spec)
    if out is not None:
        png = out.suffix.lower() == ".png"
        write_atomic(out, encode_png(tileset_sheet(tileset)) if png else write_tiles_json(tileset))
    say(f"{tileset.name}: {len(tileset)} tiles, up to {max(len(t.vertices) for t in tileset)} vertices each")
    return 0
