"""Placement sheets of surface mosaics: the tiles unfolded chart by chart (`mosaic2d.realtiles.sheet`).

The surface's tiles are grouped into the charts the engine works in
(bounded normal spread, :meth:`SurfaceDomain.charts`); a chart is the
orthogonal projection onto its mean tangent plane. On the sheet each tile
is drawn at its real shape and size (its meta object turned by its angle in
the chart, not foreshortened), centred at its projected centre; the
chart's neighbour tiles from other charts are outlined with their numbers.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from mosaic2d.realtiles.sheet import Panel, reading_order, tile_fill_colours
from mosaic2d.tiles import TileSet

#: Neighbour tiles shown around a chart: centres within this many mean tile sizes of one of its own.
NEIGHBOUR = 1.5


def chart_panels(domain, layout, tiles: TileSet) -> tuple[np.ndarray, list[Panel]]:
    """The tile order of the sheet (chart by chart, reading order within each) and one panel per chart.

    Parameters
    ----------
    domain : SurfaceDomain
    layout : Layout
        On ``domain``, of tiles from ``tiles``.
    tiles : TileSet

    Returns
    -------
    order : (n,) int
        Tile ``order[j]`` of the layout gets number ``j + 1``.
    panels : list of Panel
    """
    if not layout.tiles:
        return np.zeros(0, dtype=np.int64), []
    names = {name: k for k, name in enumerate(tiles.names)}
    centers = np.array([t.center for t in layout.tiles], dtype=np.float64)
    angles = np.array([t.angle for t in layout.tiles], dtype=np.float64)
    scales = np.array([t.scale for t in layout.tiles], dtype=np.float64)
    shapes = [tiles[names[t.shape]].vertices for t in layout.tiles]
    colours = tile_fill_colours(layout.tiles)
    size = float(np.sqrt(np.mean(scales**2)))
    charts = [c for c in domain.charts(centers, angles, size) if len(c.tiles)]
    drawn, order = [], []
    for chart in charts:
        support = chart.support
        c2, frames = chart.to_chart(centers[support], angles[support])
        own = np.isin(support, chart.tiles)
        # neighbours: the other charts' tiles next to this one's (centres within 1.5 tile sizes)
        near = own | (cKDTree(c2[own]).query(c2)[0] < NEIGHBOUR * size)
        support, c2, frames, own = support[near], c2[near], frames[near], own[near]
        c2 = c2 * [1.0, -1.0]  # the sheet's y points down
        turn = -np.arctan2(frames[:, 1, 0], frames[:, 0, 0])
        rings = []
        for k, c, a in zip(support, c2, turn):
            rotation = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
            rings.append(c + (scales[k] * shapes[k] * [1.0, -1.0]) @ rotation.T)
        local = reading_order(c2[own], size)
        order.extend(support[own][local])
        drawn.append((chart, support, rings, own))
    order = np.asarray(order, dtype=np.int64)
    number = np.empty(len(order), dtype=np.int64)
    number[order] = np.arange(1, len(order) + 1)
    panels = []
    for j, (chart, support, rings, own) in enumerate(drawn):
        first, last = number[chart.tiles].min(), number[chart.tiles].max()
        panels.append(Panel(f"chart {j + 1}: tiles {first}-{last}", rings, number[support], own, colours[support]))
    return order, panels
