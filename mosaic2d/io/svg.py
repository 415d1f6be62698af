"""Reading SVG paths and basic shapes as shapely polygons (via svgelements)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import shapely
from shapely.geometry import Polygon

from ..errors import InputError, describe

#: Points per unit of SVG user length when flattening curves, bounded per subpath.
_MIN_POINTS, _MAX_POINTS = 16, 400


def _flatten(subpath) -> np.ndarray | None:
    length = subpath.length(error=1e-3)
    if not length or not np.isfinite(length):
        return None
    count = int(np.clip(length, _MIN_POINTS, _MAX_POINTS))
    pts = subpath.npoint(np.linspace(0.0, 1.0, count, endpoint=False))
    pts = np.asarray(pts, dtype=np.float64)
    return pts if len(pts) >= 3 else None


def read_svg_polygons(path: str | Path) -> list[tuple[str, shapely.Geometry]]:
    """Every filled path / polygon / rect / circle / ellipse in an SVG file.

    Each element becomes one geometry: its subpaths combined with the
    even-odd rule (so counters of glyphs and icons become holes), with the
    element's transforms applied. Returns ``(id_or_index, geometry)`` pairs,
    in document order, skipping elements without area.

    Raises
    ------
    InputError
        If the file cannot be parsed or holds no filled shape.
    """
    import svgelements as se

    path = Path(path)
    try:
        doc = se.SVG.parse(str(path))
    except Exception as exc:  # svgelements raises assorted parser errors
        raise InputError(f"cannot parse SVG ({describe(exc)})", str(path)) from None
    out = []
    for k, element in enumerate(doc.elements()):
        if not isinstance(element, se.Shape) or isinstance(element, se.SimpleLine):
            continue
        geom = None
        for sub in se.Path(element).as_subpaths():
            ring = _flatten(se.Path(sub))
            if ring is None:
                continue
            poly = shapely.make_valid(Polygon(ring))
            geom = poly if geom is None else shapely.symmetric_difference(geom, poly)
        if geom is not None and geom.area > 0:
            out.append((element.id or f"{path.stem}-{k}", geom))
    if not out:
        raise InputError("no filled path or polygon in SVG", str(path))
    return out
