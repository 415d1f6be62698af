"""The README's free-against-edge-following pictures, from the committed image report.

For each picture, the same window of two runs' own renderings (free tiles on
the left, ``--orient edges`` on the right, both with slits at 0.25), enlarged
and set side by side::

    python -m tools.free_vs_edges [REPORT_FOLDER] [OUT_FOLDER]

(defaults ``benchmarks/image`` and ``docs/images``).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from PIL import Image

from tools.report_runs import runs_by_id

#: Picture -> (free run, edge run, window (left, top, width, height) in the runs' picture pixels, enlargement).
PAIRS = {
    "starry": ("starry-barriers-0.25-stones", "starry-edges-0.25-stones", (170, 250, 384, 300), 2.0),
    "astronaut": ("astronaut-barriers-0.25-stones", "astronaut-edges-0.25-stones", (290, 60, 320, 256), 1.6),
}
#: White gap between the two halves, in output pixels.
GAP = 16


def side_by_side(report: Path, free: str, edges: str, window: tuple[int, int, int, int], zoom: float) -> Image.Image:
    """The ``window`` of runs ``free`` and ``edges`` (their first job's picture), enlarged by ``zoom``, side by side."""
    runs = runs_by_id(report)
    left, top, width, height = window
    size = (round(width * zoom), round(height * zoom))
    halves = [Image.open(report / runs[i]["jobs"][0]["picture"]).convert("RGB")
              .crop((left, top, left + width, top + height)).resize(size, Image.LANCZOS) for i in (free, edges)]
    out = np.full((size[1], 2 * size[0] + GAP, 3), 255, dtype=np.uint8)
    out[:, :size[0]] = np.asarray(halves[0])
    out[:, size[0] + GAP:] = np.asarray(halves[1])
    return Image.fromarray(out)


def main(argv: list[str]) -> None:
    report = Path(argv[0] if argv else "benchmarks/image")
    folder = Path(argv[1] if len(argv) > 1 else "docs/images")
    for name, (free, edges, window, zoom) in PAIRS.items():
        path = folder / f"image_{name}_free_vs_edges.png"
        side_by_side(report, free, edges, window, zoom).save(path, optimize=True)
        print(path)


if __name__ == "__main__":
    main(sys.argv[1:])
