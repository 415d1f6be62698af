"""Entry point of the ``mosaicist`` command: ``main(argv=None) -> int``.

Each subcommand is a module with ``add_args(parser)`` and ``run(args) -> int``
(the meshio CLI pattern). Exit codes: 0 success, 2 bad input or usage (also a
file the operating system refuses to read or write), 1 an internal failure
(an invariant violated, memory exhausted). Errors are one line on stderr;
``--verbose`` shows the traceback instead. Ctrl-C ends a run within about a
second, even inside compiled code (:mod:`cli.interrupt`).
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import importlib.metadata
import sys
import warnings

from mosaic2d.errors import InputError, InvariantError

from . import interrupt

#: subcommand -> (module, one-line help, example shown at the end of its --help)
COMMANDS = {
    "pack": ("cli.pack", "pack irregular tiles into a planar domain",
             "mosaicist pack --domain square --tiles stones --n 400 --seed 1 -o out.svg --png out.png"),
    "surface": ("cli.surface", "pack irregular tiles on a triangle mesh surface",
                "mosaicist surface bunny.obj --tiles stones --n 2000 -o bunny.glb --png bunny.png"),
    "image": ("cli.image", "irregular-tile mosaic of a picture: feature barriers, detail-sized tiles, colour",
              "mosaicist image photo.jpg --tiles stones --n 1500 -o mosaic.png --svg mosaic.svg"),
    "classic": ("cli.classic", "classic square-tile mosaic of an image",
                "mosaicist classic photo.jpg --tile-size 8 -o mosaic.png --json mosaic.json"),
    "tiles": ("cli.tiles", "preview or export a tile set", "mosaicist tiles stones -o sheet.png"),
    "check": ("cli.check", "check a layout JSON: overlaps, containment, coverage", "mosaicist check layout.json"),
    "demo": ("cli.demo", "small representative runs on bundled data, outputs in the current folder",
             "mosaicist demo --out demo/"),
    "compare": ("cli.compare", "run a benchmark suite and write its report (tables beside the papers' figures)",
                "mosaicist compare paper --jobs 2 -o report/"),
}


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line and exit code 2, as for bad input
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="mosaicist", description="Mosaic synthesis toolkit.",
                     epilog="example: mosaicist demo; mosaicist COMMAND --help for each command's options")
    parser.add_argument("--version", action="version", version=f"mosaicist {_version()}")
    parser.add_argument("--verbose", action="store_true", help="show tracebacks on errors")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name, (module, help_text, example) in COMMANDS.items():
        p = sub.add_parser(name, help=help_text, description=help_text, epilog=f"example:\n  {example}",
                           formatter_class=argparse.RawDescriptionHelpFormatter)
        mod = importlib.import_module(module)
        mod.add_args(p)
        p.set_defaults(func=mod.run)
    return parser


def _version() -> str:
    try:
        return importlib.metadata.version("mosaicist")
    except importlib.metadata.PackageNotFoundError:  # run from a source tree that was never installed
        return "unknown"


def _warning_line(message, category, filename, lineno, file=None, line=None) -> None:
    """A warning as one line, ``mosaicist: warning: ...``, without its source line (``--verbose`` shows it)."""
    print(f"mosaicist: warning: {message}", file=sys.stderr if file is None else file, flush=True)


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # usage errors (exit 2) and --help (exit 0)
        return int(exc.code or 0)
    if args.command is None:  # a bare ``mosaicist``: what it can do, as a usage error
        parser.print_help(sys.stderr)
        return 2
    watch = interrupt.watched() if argv is None else contextlib.nullcontext()  # the command line, not a caller
    try:
        with watch, warnings.catch_warnings():
            if not args.verbose:
                warnings.showwarning = _warning_line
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
