"""A tiny suite (seconds to run) and a helper running ``mosaicist compare`` on it."""

from __future__ import annotations

import csv
import shutil
from pathlib import Path

import pytest

from cli.main import main

TINY = """
title = "Tiny suite"
description = "Small runs for the tests."
seeds = [1, 2]

[defaults]
method = "hu2016"
domain = "rect:5x5"
n = 20
params = { stages = "relax", iterations = 3, relax_cycles = 0 }

[[runs]]
id = "hu-convex-20"
figure = "Fig. A"
label = "convex, 20 tiles"
tiles = "convex"
paper = { value = 80.0, source = "Fig. A of a paper" }

[[runs]]
id = "hu-convex-30"
figure = "Fig. A"
label = "convex, 30 tiles"
domain = "rect:6x6"
n = 30
tiles = "convex"

[[runs]]
id = "fritzsche-convex-20"
figure = "Fig. B"
label = "convex, Fritzsche"
method = "fritzsche"
tiles = "convex"
params = { iterations = 5 }
paper = { value = 59.7, source = "Fig. 13" }

[[runs]]
id = "graphcut-astronaut"
figure = "Fig. C"
method = "graphcut"
image = "skimage:astronaut"
size = [48, 40]
params = { tile_size = 8 }
seeds = [1]
paper = { value = 5, metric = "minutes", source = "section 7" }

[[plots]]
kind = "coverage-vs-tiles"
figure = "Fig. A"

[[plots]]
kind = "method-bars"
runs = ["hu-convex-20", "fritzsche-convex-20"]

[[plots]]
kind = "tile-frequency"
runs = ["hu-convex-20"]
"""


@pytest.fixture
def tiny(tmp_path) -> Path:
    path = tmp_path / "tiny.toml"
    path.write_text(TINY)
    return path


def compare(suite: Path | str, out: Path, *extra: str) -> int:
    return main(["compare", str(suite), "-o", str(out), "--quiet", *extra])


def results(out: Path) -> list[dict]:
    with open(out / "results.csv", newline="") as f:
        return list(csv.DictReader(f))


@pytest.fixture(scope="session")
def tiny_report(tmp_path_factory) -> Path:
    """The tiny suite run once, serially (shared by the tests that only read the report)."""
    folder = tmp_path_factory.mktemp("tiny")
    (folder / "tiny.toml").write_text(TINY)
    assert compare(folder / "tiny.toml", folder / "out") == 0
    return folder / "out"


@pytest.fixture
def tiny_copy(tiny_report, tmp_path) -> tuple[Path, Path]:
    """A copy of the tiny suite and its finished report folder: (suite file, report folder)."""
    shutil.copy(tiny_report.parent / "tiny.toml", tmp_path / "tiny.toml")
    shutil.copytree(tiny_report, tmp_path / "out")
    return tmp_path / "tiny.toml", tmp_path / "out"
