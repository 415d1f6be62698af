"""The README's free-against-edge-following pictures are cut from the committed image report."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image

from tools.free_vs_edges import GAP, PAIRS, side_by_side

ROOT = Path(__file__).resolve().parents[2]


def test_each_picture_is_the_committed_pair_of_runs_cut_and_side_by_side():
    for name, (free, edges, window, zoom) in PAIRS.items():
        made = np.asarray(side_by_side(ROOT / "benchmarks" / "image", free, edges, window, zoom))
        width = round(window[2] * zoom)
        assert made.shape == (round(window[3] * zoom), 2 * width + GAP, 3)
        assert (made[:, width:width + GAP] == 255).all()
        assert not np.array_equal(made[:, :width], made[:, width + GAP:])  # two different layouts
        committed = np.asarray(Image.open(ROOT / "docs" / "images" / f"image_{name}_free_vs_edges.png").convert("RGB"))
        assert np.array_equal(committed, made), f"run `python -m tools.free_vs_edges` ({name})"
