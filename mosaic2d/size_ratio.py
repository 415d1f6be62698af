"""Tile sizes against the desired size (Hu et al. 2016, Fig. 5c-d): coverage that is not debris.

The paper keeps every tile's size within [0.7, 1.2] of the desired size at
its centre; the share of tiles in that range, and the distribution of the
ratio, show whether a high coverage is made of proper tiles or of crumbs.
"""

from __future__ import annotations

import numpy as np

#: The range of size / desired size the paper's tiles keep to (Fig. 5c-d).
RANGE = (0.7, 1.2)


def size_ratio_stats(domain, layout) -> dict:
    """``{"size_ratio": {"share_0.7_1.2", "median", "histogram", "bins"}}`` of a layout on its domain.

    The desired size of a tile is ``sqrt(area / n) * size_field(centre)``
    with the run's initial tile count ``n`` (``layout.params["n"]``), as the
    engine sizes its tiles.
    """
    if not layout.tiles:
        return {"size_ratio": {"share_0.7_1.2": 0.0, "histogram": [], "bins": []}}
    centers = np.array([t.center for t in layout.tiles])
    desired = np.sqrt(domain.area / layout.params["n"]) * domain.size_field(centers)
    ratio = np.array([t.scale for t in layout.tiles]) / desired
    bins = np.linspace(0.0, 1.5, 16)
    return {"size_ratio": {"share_0.7_1.2": float(np.mean((ratio >= RANGE[0]) & (ratio <= RANGE[1]))),
                           "median": float(np.median(ratio)),
                           "histogram": np.histogram(np.clip(ratio, 0, 1.5), bins=bins)[0].tolist(),
                           "bins": bins.tolist()}}
