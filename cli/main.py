"""Entry point of the ``mosaicist`` command: ``main(argv=None) -> int``.

Each subcommand is a module with ``add_args(parser)`` and ``run(args) -> int``
(the meshio CLI pattern). Exit codes: 0 success, 2 bad input or usage (also a
file the operating system refuses to read or write), 1 an internal failure
(an invariant violated, memory exhausted). Errors are one line on stderr;
``--verbose`` shows the traceback instead.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from mosaic2d.errors import InputError, InvariantError

#: subcommand -> (module, one-line help)
COMMANDS = {
    "pack": ("cli.pack", "pack irregular tiles into a planar domain"),
    "surface": ("cli.surface", "pack irregular tiles on a triangle mesh surface"),
    "image": ("cli.image", "irregular-tile mosaic of a picture: feature barriers, detail-sized tiles, colour"),
    "classic": ("cli.classic", "classic square-tile mosaic of an image"),
    "tiles": ("cli.tiles", "preview or export a tile set"),
    "check": ("cli.check", "check a layout JSON: overlaps, containment, coverage"),
    "demo": ("cli.demo", "small representative runs on bundled data, outputs in the current folder"),
    "bench": ("cli.bench", "benchmarks that print the comparison tables"),
    "compare": ("cli.compare", "run a comparison suite and write its report (tables beside the papers' figures)"),
    "readme": ("cli.readme_tables", "render the README's benchmark figures from the committed reports"),
}


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line and exit code 2, as for bad input
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="mosaicist", description="Mosaic synthesis toolkit.")
    parser.add_argument("--verbose", action="store_true", help="show tracebacks on errors")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for name, (module, help_text) in COMMANDS.items():
        p = sub.add_parser(name, help=help_text, description=help_text)
        mod = importlib.import_module(module)
        mod.add_args(p)
        p.set_defaults(func=mod.run)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # usage errors (exit 2) and --help (exit 0)
        return int(exc.code or 0)
    try:
        return int(args.func(args) or 0)
    except InputError as exc:
        if args.verbose:
            raise
        print(f"mosaicist: error: {exc}", file=sys.stderr)
        return 2
    except InvariantError as exc:
        if args.verbose:
            raise
        print(f"mosaicist: internal error: {exc}", file=sys.stderr)
        return 1
    except OSError as exc:
        if args.verbose:
            raise
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"mosaicist: error: {where}{exc.strerror or exc}", file=sys.stderr)
        return 2
    except MemoryError:
        if args.verbose:
            raise
        print("mosaicist: internal error: out of memory", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("mosaicist: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
