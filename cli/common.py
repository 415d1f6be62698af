"""Options and output handling shared by the subcommands."""

from __future__ import annotations

import argparse
import contextlib
import importlib
import math
import sys
from pathlib import Path

from mosaic2d.diversity import shape_weights
from mosaic2d.errors import InputError
from mosaic2d.fileio import check_writable, write_all
from mosaic2d.layout_io import dumps_layout, read_json
from mosaic2d.metrics import validate
from mosaic2d.progress import TqdmProgress
from mosaic2d.render import DEFAULT_GROUT, encode_png, layout_image, layout_svg, parse_color


def positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
    if value <= 0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {value}")
    return value


def _finite_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be a finite number, got {text}")
    return value


def positive_float(text: str) -> float:
    value = _finite_float(text)
    if value <= 0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {text}")
    return value


def non_negative_float(text: str) -> float:
    value = _finite_float(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {text}")
    return value


def unit_float(text: str) -> float:
    value = _finite_float(text)
    if not 0 <= value <= 1:
        raise argparse.ArgumentTypeError(f"must be in [0, 1], got {text}")
    return value


def share(text: str) -> float:
    value = unit_float(text)
    if value == 0:
        raise argparse.ArgumentTypeError(f"must be in (0, 1], got {text}")
    return value


def add_diversity_args(parser: argparse.ArgumentParser) -> None:
    """``--diversity``, ``--weights`` and ``--max-share`` (shape frequency as a second objective)."""
    parser.add_argument("--diversity", type=unit_float, default=0.0,
                        help="weight of shape variety against fit in replacement and hole filling, 0..1 "
                             "(default %(default)s: fit alone, as in the paper)")
    parser.add_argument("--weights", help="JSON file {shape name: weight}: target shares (unnamed shapes weigh 1)")
    parser.add_argument("--max-share", type=share,
                        help="no shape may exceed this share of the tiles through replacement or filling")


def diversity_options(args, tiles) -> dict:
    """Engine parameters of the diversity options (empty when none is given)."""
    options = {}
    if args.diversity:
        options["diversity"] = args.diversity
    if args.max_share is not None:
        options["max_share"] = args.max_share
    if args.weights:
        doc = read_json(args.weights)
        if not isinstance(doc, dict) or not all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                                for v in doc.values()):
            raise InputError("must be a JSON object of shape name to number", args.weights)
        try:
            options["shape_weights"] = tuple(shape_weights([t.name for t in tiles], doc))
        except ValueError as exc:
            raise InputError(str(exc), args.weights) from None
    return options


def color(text: str) -> str:
    try:
        parse_color(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return text


def add_run_args(parser: argparse.ArgumentParser) -> None:
    """``--seed`` and ``--quiet``."""
    parser.add_argument("--seed", type=int, default=0, help="random seed (same inputs + seed = same result)")
    parser.add_argument("--quiet", action="store_true", help="no progress bars")


def add_output_args(parser: argparse.ArgumentParser, main_output: str = "svg", size: bool = True) -> None:
    """``-o``, ``--json``, ``--png``, ``--svg``, ``--grout`` and (if ``size``) ``--size``."""
    parser.add_argument("-o", "--output", help=f"main output file (.svg, .png or .json; default kind {main_output})")
    parser.add_argument("--json", help="also write the layout JSON here")
    parser.add_argument("--png", help="also write a PNG here")
    parser.add_argument("--svg", help="also write an SVG here")
    parser.add_argument("--grout", type=color, default=DEFAULT_GROUT, help="grout colour (default %(default)s)")
    if size:
        parser.add_argument("--size", type=positive_int, default=1024,
                            help="PNG long side in pixels (default %(default)s)")


#: Default ``--data`` folder: the shared data beside the repository, relative to the current folder.
DEFAULT_DATA = "../shared/data"


def add_data_arg(parser: argparse.ArgumentParser) -> None:
    """``--data``: the folder holding ``images/``, ``meshes/`` and ``clipart/`` (benchmarks)."""
    parser.add_argument("--data", default=DEFAULT_DATA,
                        help="shared data folder (default %(default)s, relative to the current folder)")


def progress_for(args) -> TqdmProgress:
    return TqdmProgress(disable=getattr(args, "quiet", False))


def resolve(spec: str):
    """``"package.module:function"`` to the function (imported on first use)."""
    module, _, name = spec.partition(":")
    return getattr(importlib.import_module(module), name)


def output_targets(args, default_kind: str = "svg") -> dict[str, list[Path]]:
    """Map output kind (svg/png/json) to the paths asked for, each checked writable before any work."""
    targets: dict[str, list[Path]] = {"svg": [], "png": [], "json": []}
    given = []
    if args.output:
        kind = Path(args.output).suffix.lower().lstrip(".")
        if kind not in targets:
            raise InputError("output must end in .svg, .png or .json", args.output)
        given.append((kind, args.output))
    given += [(kind, getattr(args, kind)) for kind in ("json", "png", "svg") if getattr(args, kind, None)]
    seen = set()
    for kind, text in given:
        key = Path(text).resolve()
        if key in seen:
            raise InputError("given as two outputs", text)
        seen.add(key)
        targets[kind].append(check_writable(text))
    return targets


def check_output_file(text: str, suffixes: tuple[str, ...]) -> Path:
    """An output path with one of ``suffixes`` that can be written (checked before any work)."""
    if Path(text).suffix.lower() not in suffixes:
        raise InputError(f"output must end in {' or '.join(suffixes)}", text)
    return check_writable(text)


def write_outputs(layout, args, targets, png_image=None, extra=()) -> None:
    """Validate the layout, then write every requested output, all or nothing.

    Validation comes first so that an invalid layout leaves no output file;
    every file is rendered before the first is written, and
    :func:`~mosaic2d.fileio.write_all` leaves none of them if writing one fails.
    ``png_image`` overrides the default PNG rendering (image mosaics);
    ``extra`` are more ``(path, content)`` pairs written with them.
    """
    validate(layout)
    files = [(p, dumps_layout(layout)) for p in targets["json"]]
    stroke = getattr(args, "grout_width", None)
    files += [(p, layout_svg(layout, grout=args.grout, stroke=stroke)) for p in targets["svg"]]
    if targets["png"]:
        img = png_image if png_image is not None else layout_image(layout, size=args.size, grout=args.grout)
        png = encode_png(img)
        files += [(p, png) for p in targets["png"]]
    write_all([*files, *extra])


@contextlib.contextmanager
def naming(value: str):
    """Errors about the file ``value`` name it as the user gave it.

    Loaders name some problems by the file's bare name (the name a domain
    keeps in its layout JSON); on the command line every message names the
    file the way the option gave it.
    """
    try:
        yield
    except InputError as exc:
        if exc.source is not None and exc.source != value and exc.source == Path(value).name:
            raise exc.with_source(value) from None
        raise


def summary(layout, seconds: float) -> str:
    """The one-line run summary: tiles, coverage, seconds, and the engine's stage statistics if any."""
    text = f"{layout.method}: {len(layout)} tiles, coverage {100 * layout.coverage:.2f}%, {seconds:.1f} s"
    stages = layout.stats.get("coverage")
    if isinstance(stages, dict) and stages:
        text += " (" + " > ".join(f"{k} {100 * v:.2f}%" for k, v in stages.items()) + ")"
    scale = layout.stats.get("relative_scale")
    if isinstance(scale, dict):
        text += f", scale/desired median {scale['median']:.2f} [p10 {scale['p10']:.2f}]"
    freq = layout.stats.get("shape_frequency")
    if isinstance(freq, dict) and freq:
        top = max(freq, key=freq.get)
        text += f", {len(freq)} shapes used (most: {top} x{freq[top]})"
    variety = layout.stats.get("shape_diversity")
    if isinstance(variety, dict) and variety.get("fair_share"):
        text += (f", top share {100 * variety['top_share']:.1f}% (fair {100 * variety['fair_share']:.1f}%), "
                 f"entropy {variety['entropy']:.2f}")
    quality = layout.stats.get("image_quality")
    if isinstance(quality, dict):
        text += (f", picture coverage {100 * quality['coverage']:.2f}%, straddling {100 * quality['straddling']:.1f}%, "
                 f"colour dE2000 {quality['delta_e']:.2f}")
    return text


def say(text: str) -> None:
    print(text, file=sys.stdout, flush=True)
