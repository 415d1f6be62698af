"""A committed report's runs, for the developer scripts: by id, a run's first layout, a command line over run ids."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Callable

from mosaic2d.io.layout_file import read_layout
from mosaic2d.layout import Layout


def runs_by_id(folder: Path) -> dict[str, dict]:
    """The runs of ``folder/results.json`` (a ``mosaicist compare`` report) by their id."""
    return {run["id"]: run for run in json.loads((Path(folder) / "results.json").read_text())["runs"]}


def first_layout(folder: Path, run_id: str) -> Layout:
    """The layout of a run's first job (its first seed)."""
    return read_layout(Path(folder) / runs_by_id(folder)[run_id]["jobs"][0]["layout"])


def for_each_run(report: Callable[[Path, str], None], usage: str, argv: list[str]) -> None:
    """``report(FOLDER, RUN)`` for every run of the command line ``FOLDER RUN...``; ``usage`` when there is none."""
    if len(argv) < 2:
        sys.exit(usage)
    for run in argv[1:]:
        report(Path(argv[0]), run)
