"""How much of a surface's partition is support: chart sizes, support per own tile, normal turn between neighbours.

    python -m tools.chart_support benchmarks/surface bunny-2000 fig8-double-torus-1530

For each run of a committed surface report (its first job), the charts the
engine would build on the final layout (``SurfaceDomain.charts``): how many,
how many own tiles each holds, and how many support tiles they carry per own
tile (every support tile's samples go into the chart's triangulation, so this
ratio multiplies the partition's work); and the angle between the normals of
each tile and its six nearest tiles, which bounds how many tiles a chart of
``chart_angle`` can hold. A developer script, not installed.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

from tools.report_runs import first_layout, for_each_run


def report(folder: Path, run_id: str) -> None:
    layout = first_layout(folder, run_id)
    domain = layout.domain
    centers = np.array([t.center for t in layout.tiles])
    angles = np.array([t.angle for t in layout.tiles])
    charts = domain.charts(centers, angles, float(np.sqrt(domain.area / len(centers))))
    own = np.array([len(c.tiles) for c in charts])
    support = np.array([len(c.support) for c in charts])
    q = np.quantile(own, [0.1, 0.5, 0.9])
    print(f"{run_id}: {len(centers)} tiles, {len(charts)} charts at {domain.chart_angle:g} degrees; own tiles a chart "
          f"p10 {q[0]:.0f}, median {q[1]:.0f}, p90 {q[2]:.0f}, max {own.max()}; support {support.sum() / own.sum():.2f} "
          f"tiles per own tile")
    normals = domain.frames(centers)[0]
    near = cKDTree(centers).query(centers, k=min(7, len(centers)))[1][:, 1:]
    cos = np.clip(np.einsum("ij,ikj->ik", normals, normals[near]), -1.0, 1.0)
    turn = np.quantile(np.degrees(np.arccos(cos)), [0.1, 0.5, 0.9])
    print(f"  normal turn to the 6 nearest tiles: p10 {turn[0]:.1f}, median {turn[1]:.1f}, p90 {turn[2]:.1f} degrees")


if __name__ == "__main__":
    for_each_run(report, __doc__, sys.argv[1:])
