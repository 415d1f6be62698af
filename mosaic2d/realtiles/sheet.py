"""Numbered placement sheets for laying real tiles (SVG).

A sheet is a set of panels drawn at one common scale (so a sheet printed at
the domain's units shows every tile at its real size): in the plane one
panel, the layout itself; on a surface one panel per chart, unfolded
(`surface.sheet`). Each tile carries its number, the 1-based position of
the tile in the layout's tile list: layouts with a sheet list their tiles
in sheet order (`reading_order` within a panel, panel after panel).
Neighbour tiles of other panels are outlined, with their numbers, so a
panel can be matched with the ones around it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..geometry import polygon_area

#: Gap between panels, in mean tile sizes.
GAP = 1.5


@dataclass(frozen=True)
class Panel:
    """One panel of a sheet.

    Attributes
    ----------
    title : str
    rings : list of (k, 2) float
        Tile outlines in panel coordinates (``y`` down).
    numbers : (m,) int or str
        The number (or label) printed on each.
    own : (m,) bool
        Tiles of the panel (filled) or neighbours shown for reference (outlined).
    colours : (m, 3) int
        Fill colours (used for own tiles).
    outline : list of (k, 2) float
        Boundary rings to draw (the domain's), in panel coordinates.
    """

    title: str
    rings: list
    numbers: np.ndarray
    own: np.ndarray
    colours: np.ndarray
    outline: list = field(default_factory=list)


def reading_order(centers, row: float) -> np.ndarray:
    """Indices of ``(n, 2)`` points in reading order: rows of height ``row`` top down, each left to right."""
    centers = np.asarray(centers, dtype=np.float64).reshape(-1, 2)
    if not len(centers):
        return np.zeros(0, dtype=np.int64)
    band = np.floor((centers[:, 1] - centers[:, 1].min()) / row)
    return np.lexsort((centers[:, 0], band))


def plane_panel(layout) -> tuple[np.ndarray, Panel]:
    """A planar layout as one panel: the tile order (reading order) and the panel numbered in it.

    Returns
    -------
    order : (n,) int
        Tile ``order[j]`` of the layout gets number ``j + 1``.
    panel : Panel
    """
    centers = np.array([np.asarray(t.polygon).mean(axis=0) for t in layout.tiles]).reshape(-1, 2)
    size = float(np.sqrt(np.mean([t.area for t in layout.tiles]))) if layout.tiles else 1.0
    order = reading_order(centers, size)
    dom = layout.domain.to_json()
    outline = [np.asarray(r) for p in (dom.get("polygons") or [dom["polygon"]]) for r in [p["exterior"], *p["holes"]]]
    tiles = [layout.tiles[k] for k in order]
    return order, Panel(dom.get("name", "plane"), [np.asarray(t.polygon) for t in tiles],
                        np.arange(1, len(tiles) + 1), np.ones(len(tiles), dtype=bool), tile_fill_colours(tiles), outline)


def tile_fill_colours(tiles) -> np.ndarray:
    """Each tile's colour, or a neutral stone colour where it has none, ``(t, 3) int``."""
    return np.array([t.color if t.color is not None else (225, 220, 205) for t in tiles], dtype=np.int64).reshape(-1, 3)


def sheet_svg(panels: list[Panel], *, width: int = 1600) -> str:
    """The panels as one SVG, side by side in rows, all at one scale, ``width`` pixels wide.

    Own tiles are filled and numbered in black; neighbour tiles are dashed
    outlines numbered in grey; each panel has its title above it.
    """
    rings = [r for p in panels for r in p.rings]
    size = float(np.median([np.sqrt(polygon_area(r)) for r in rings])) if rings else 1.0
    gap = GAP * size
    boxes = [_box(p.rings + p.outline) for p in panels]
    # rows about 1.5 times as wide as a square of the panels' total area, and at least the widest panel
    total = sum((b[2] - b[0] + gap) * (b[3] - b[1] + gap) for b in boxes)
    row_width = max(max((b[2] - b[0] for b in boxes), default=1.0), 1.5 * np.sqrt(total))
    x = y = row_height = 0.0
    placed = []
    for (x0, y0, x1, y1) in boxes:  # shelf packing, rows of at most row_width
        if x > 0 and x + (x1 - x0) > row_width:
            x, y, row_height = 0.0, y + row_height + gap, 0.0
        placed.append((x - x0, y + gap - y0))
        x += (x1 - x0) + gap
        row_height = max(row_height, (y1 - y0) + gap)
    total_w = max((dx + b[2] for (dx, _), b in zip(placed, boxes)), default=1.0)
    total_h = max((dy + b[3] for (_, dy), b in zip(placed, boxes)), default=1.0)
    font = 0.38 * size
    out = ['<?xml version="1.0" encoding="UTF-8"?>',
           f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="{-gap / 2:.6g} {-gap / 2:.6g} {total_w + gap:.6g} '
           f'{total_h + gap:.6g}" width="{width}" height="{width * (total_h + gap) / (total_w + gap):.0f}" '
           f'font-family="sans-serif" text-anchor="middle" dominant-baseline="central">',
           f'<rect x="{-gap / 2:.6g}" y="{-gap / 2:.6g}" width="{total_w + gap:.6g}" height="{total_h + gap:.6g}" '
           'fill="white"/>']
    stroke = 0.03 * size
    for panel, (dx, dy), box in zip(panels, placed, boxes):
        shift = np.array([dx, dy])
        out.append(f'<g><text x="{box[0] + dx:.6g}" y="{box[1] + dy - 0.6 * size:.6g}" font-size="{1.5 * font:.4g}" '
                   f'text-anchor="start">{_escape(panel.title)}</text>')
        for ring in panel.outline:
            out.append(f'<path d="{_path(ring + shift)}" fill="none" stroke="black" stroke-width="{2 * stroke:.4g}"/>')
        for ring, number, own, colour in zip(panel.rings, panel.numbers, panel.own, panel.colours):
            ring = np.asarray(ring) + shift
            cx, cy = ring.mean(axis=0)
            if own:
                out.append(f'<path d="{_path(ring)}" fill="rgb({colour[0]},{colour[1]},{colour[2]})" stroke="black" '
                           f'stroke-width="{stroke:.4g}"/>')
                out.append(f'<text x="{cx:.6g}" y="{cy:.6g}" font-size="{font:.4g}">{number}</text>')
            else:
                out.append(f'<path d="{_path(ring)}" fill="none" stroke="#999" stroke-width="{stroke:.4g}" '
                           f'stroke-dasharray="{3 * stroke:.4g}"/>')
                out.append(f'<text x="{cx:.6g}" y="{cy:.6g}" font-size="{0.8 * font:.4g}" '
                           f'fill="#999">{number}</text>')
        out.append("</g>")
    out.append("</svg>")
    return "\n".join(out)


def _box(rings) -> tuple[float, float, float, float]:
    if not rings:
        return 0.0, 0.0, 1.0, 1.0
    points = np.vstack([np.asarray(r, dtype=np.float64) for r in rings])
    return (*points.min(axis=0), *points.max(axis=0))


def _path(ring) -> str:
    return "M" + "L".join(f"{x:.5g},{y:.5g}" for x, y in ring) + "Z"


def _escape(text: str) -> str:
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
