"""Options and output handling shared by the subcommands."""

from __future__ import annotations

import argparse
import contextlib
import importlib
import math
import stat
import sys
from pathlib import Path

import cv2
import numpy as np

from mosaic2d.data import ENVIRONMENT, data_folder
from mosaic2d.engine.diversity import shape_weights
from mosaic2d.errors import InputError
from mosaic2d.invariants import validate
from mosaic2d.io.files import check_writable, write_all
from mosaic2d.io.layout_file import dumps_layout, read_json
from mosaic2d.io.render import (
    DEFAULT_GROUT,
    encode_png,
    layout_image,
    layout_svg,
    parse_color,
)
from mosaic2d.progress import TqdmProgress
from mosaic2d.resources import check_memory, duration, estimated_memory, estimated_seconds, gigabytes


def _int(text: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None


def positive_int(text: str) -> int:
    value = _int(text)
    if value <= 0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {value}")
    return value


def non_negative_int(text: str) -> int:
    value = _int(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {value}")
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


def acute_angle(text: str) -> float:
    """An angle in degrees strictly between 0 and 90."""
    value = _finite_float(text)
    if not 0 < value < 90:
        raise argparse.ArgumentTypeError(f"must be between 0 and 90 degrees, got {text}")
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


def add_gap_arg(parser: argparse.ArgumentParser, units: str) -> None:
    """``--gap WIDTH``: the minimum separation between tiles (:attr:`mosaic2d.engine.EngineParams.min_gap`)."""
    parser.add_argument("--gap", type=non_negative_float, default=0.0,
                        help=f"minimum separation between tiles in {units}, the grout joint or the kerf; tiles keep "
                             "half of it from the domain boundary and barriers (default %(default)s, as the paper)")


def gap_options(args) -> dict:
    """The engine parameter of ``--gap`` (empty when it is 0)."""
    return {"min_gap": args.gap} if args.gap else {}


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


#: Help of every ``--tiles`` option.
TILES_HELP = ("tile set: convex[:COUNT], letters[:CHARS[@FONT.ttf]], stones[:PHOTO], clipart[:FOLDER], "
              "uniform[:SPEC], or a file/folder (default %(default)s)")


def add_run_args(parser: argparse.ArgumentParser) -> None:
    """``--seed`` and ``--quiet``."""
    parser.add_argument("--seed", type=non_negative_int, default=0, help="random seed (same inputs + seed = same result)")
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


#: Default ``--max-side``: the long side, pixels, of the paper's test pictures (Liu et al. 2010, Starry Night
#: 800 x 600), at which ``classic`` and ``image`` take about a minute with their defaults.
MAX_SIDE = 800


def add_max_side_arg(parser: argparse.ArgumentParser) -> None:
    """``--max-side``: larger pictures are worked at this long side."""
    parser.add_argument("--max-side", type=non_negative_int, default=MAX_SIDE,
                        help="a picture with a longer side is shrunk to it first (area averaging), so that the "
                             "defaults take about a minute on a phone photo; 0 keeps every pixel (default "
                             "%(default)s px)")


def shrink_note(original: tuple[int, int], image) -> str:
    """The summary's note of a picture worked smaller than it is (empty if it was not)."""
    worked = (image.shape[1], image.shape[0])
    return "" if worked == tuple(original) else (f", picture {original[0]}x{original[1]} worked at "
                                                 f"{worked[0]}x{worked[1]} (--max-side)")


def worked_picture(image: np.ndarray, max_side: int) -> np.ndarray:
    """``image`` shrunk by area averaging to at most ``max_side`` pixels on its long side (0: as it is)."""
    h, w = image.shape[:2]
    if not max_side or max(w, h) <= max_side:
        return image
    size = (max(2, round(w * max_side / max(w, h))), max(2, round(h * max_side / max(w, h))))
    return cv2.resize(image, size, interpolation=cv2.INTER_AREA)


#: Default ``--data`` folder: the shared data folder found by :func:`mosaic2d.data.data_folder`.
DEFAULT_DATA = str(data_folder() or "../shared/data")


def add_data_arg(parser: argparse.ArgumentParser) -> None:
    """``--data``: the folder holding ``images/``, ``meshes/`` and ``clipart/`` (benchmarks)."""
    parser.add_argument("--data", default=DEFAULT_DATA,
                        help=f"shared data folder (default ${ENVIRONMENT}, or shared/data beside the current folder "
                             "or one of its parents)")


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
        targets[kind].append(writable(text))
    return targets


def writable(text: str) -> Path:
    """:func:`~mosaic2d.io.files.check_writable`, and an existing file must not be read-only.

    A file without any write permission bit is refused even where the
    process could replace it (as root): replacing it would also change its mode.
    """
    path = check_writable(text)
    if path.is_file() and not path.stat().st_mode & (stat.S_IWUSR | stat.S_IWGRP | stat.S_IWOTH):
        raise InputError("the existing file is read-only; remove it or make it writable to replace it", text)
    return path


def warn_without_outputs(paths) -> None:
    """Say so when a run is about to compute a result that none of its output ``paths`` will keep."""
    if not list(paths):
        warn("no output named (-o, --json, --png, --svg): the result will only be summarised")


#: A run estimated to take longer than this, seconds, is announced before it starts.
LONG_RUN_SECONDS = 180.0


def check_cost(n: int, source: str = "--n") -> None:
    """Refuse ``n`` tiles beyond the available memory; announce a run estimated to take minutes."""
    check_memory(n, source)
    seconds = estimated_seconds(n)
    if seconds > LONG_RUN_SECONDS:
        warn(f"{n} tiles: roughly {duration(seconds)} and {gigabytes(estimated_memory(n))} of memory estimated "
             "(Ctrl-C stops the run)")


def warn(text: str) -> None:
    """One warning line on stderr."""
    print(f"mosaicist: warning: {text}", file=sys.stderr, flush=True)


def check_output_file(text: str, suffixes: tuple[str, ...]) -> Path:
    """An output path with one of ``suffixes`` that can be written (checked before any work)."""
    if Path(text).suffix.lower() not in suffixes:
        raise InputError(f"output must end in {' or '.join(suffixes)}", text)
    return writable(text)


def write_outputs(layout, args, targets, png_image=None, extra=()) -> None:
    """Validate the layout, then write every requested output, all or nothing.

    Validation comes first so that an invalid layout leaves no output file;
    every file is rendered before the first is written, and
    :func:`~mosaic2d.io.files.write_all` leaves none of them if writing one fails.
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
