"""Where tiles fall short of their desired size: the Fig. 5c-d share by size field and by distance to the boundary.

    python -m tools.size_share_by_field benchmarks/surface bunny-2000 face-mask-500

For each run of a committed report (its first job), the share of tiles whose
size over the desired size is in [0.7, 1.2] (:mod:`mosaic2d.size_ratio`),
split by deciles of the desired size field at the tile and by the distance
to the domain's boundary (surface layouts: the mesh's open edges), in
tiles. A developer script, not installed.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

from mosaic2d.size_ratio import RANGE
from tools.report_runs import first_layout, for_each_run


def _share(ratio: np.ndarray) -> str:
    inside = (ratio >= RANGE[0]) & (ratio <= RANGE[1])
    return f"{len(ratio):5d} tiles, share {inside.mean():.2f}, median ratio {np.median(ratio):.2f}"


def _open_edge_midpoints(mesh) -> np.ndarray:
    edges, count = np.unique(mesh.edges_sorted, axis=0, return_counts=True)
    return mesh.vertices[edges[count == 1]].mean(axis=1)


def report(folder: Path, run_id: str) -> None:
    layout = first_layout(folder, run_id)
    domain = layout.domain
    centers = np.array([t.center for t in layout.tiles])
    field = domain.size_field(centers)
    desired = np.sqrt(domain.area / layout.params["n"]) * field
    ratio = np.array([t.scale for t in layout.tiles]) / desired
    print(f"{run_id}: {_share(ratio)}")
    edges = np.quantile(field, [0.0, 0.1, 0.5, 0.9, 1.0])
    for lo, hi in zip(edges[:-1], edges[1:]):
        m = (field >= lo) & (field <= hi)
        print(f"  size field {lo:5.2f}-{hi:5.2f}: {_share(ratio[m])}")
    mesh = getattr(domain, "mesh", None)
    boundary = _open_edge_midpoints(mesh) if mesh is not None else np.empty((0, 3))
    if len(boundary):
        d = cKDTree(boundary).query(centers)[0] / np.median(desired)
        for lo, hi in ((0, 1), (1, 2), (2, 4), (4, np.inf)):
            m = (d >= lo) & (d < hi)
            if m.any():
                print(f"  {lo}-{hi} tiles from the boundary: {_share(ratio[m])}")


if __name__ == "__main__":
    for_each_run(report, __doc__, sys.argv[1:])
