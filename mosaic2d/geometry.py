"""Small polygon helpers on plain ``(k, 2)`` vertex arrays and shapely geometries.

Conventions: geometry is ``(x, y)``; images are ``(row, col)``; a polygon's
exterior ring is stored counter-clockwise in the ``(x, y)`` frame without a
repeated closing vertex.
"""

from __future__ import annotations

import numpy as np
import shapely
from shapely.geometry import Polygon

from .errors import GeometryError


def as_vertices(points, name: str = "polygon") -> np.ndarray:
    """Return ``points`` as a ``(k, 2)`` float array of an open ring (k >= 3)."""
    v = np.asarray(points, dtype=np.float64)
    if v.ndim != 2 or v.shape[1] != 2:
        raise GeometryError(f"vertices must be (k, 2), got shape {v.shape}", name)
    if len(v) > 1 and np.allclose(v[0], v[-1]):
        v = v[:-1]
    if len(v) < 3:
        raise GeometryError("a polygon needs at least 3 vertices", name)
    if not np.all(np.isfinite(v)):
        raise GeometryError("vertices must be finite numbers", name)
    return v


def signed_area(v: np.ndarray) -> float:
    """Shoelace area of a ring, positive when counter-clockwise."""
    x, y = v[:, 0], v[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def polygon_area(v: np.ndarray) -> float:
    """Area of a simple planar polygon, ``(k, 2)`` (shoelace) or ``(k, 3)`` (Newell's normal)."""
    v = np.asarray(v, dtype=np.float64)
    if v.shape[1] == 2:
        return abs(signed_area(v))
    return 0.5 * float(np.linalg.norm(np.cross(v, np.roll(v, -1, axis=0)).sum(axis=0)))


def centroid(v: np.ndarray) -> np.ndarray:
    """Area centroid of a simple ring, ``(2,)``."""
    x, y = v[:, 0], v[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cross = x * yn - xn * y
    a = cross.sum() / 2.0
    return np.array([((x + xn) * cross).sum(), ((y + yn) * cross).sum()]) / (6.0 * a)


def ccw(v: np.ndarray) -> np.ndarray:
    """The ring reordered counter-clockwise."""
    return v if signed_area(v) > 0 else v[::-1].copy()


def rotation(theta: float) -> np.ndarray:
    """2x2 rotation matrix of angle ``theta`` (radians)."""
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[c, -s], [s, c]])


def similarity(v: np.ndarray, scale: float, angle: float, center) -> np.ndarray:
    """``scale * R(angle) @ v + center`` for every row of ``v``."""
    return scale * v @ rotation(angle).T + np.asarray(center, dtype=np.float64)


def valid_simple_polygon(v, name: str = "polygon") -> Polygon:
    """Shapely polygon of the ring ``v``; raise if empty or self-intersecting."""
    v = as_vertices(v, name)
    poly = Polygon(v)
    if not poly.is_valid:
        raise GeometryError(f"polygon is not simple ({shapely.is_valid_reason(poly)})", name)
    if poly.area <= 0:
        raise GeometryError("polygon has zero area", name)
    return poly


def largest_polygon(geom) -> Polygon | None:
    """The polygon of largest area in ``geom`` (any geometry), or None."""
    polys = [g for g in shapely.get_parts(geom) if isinstance(g, Polygon) and not g.is_empty]
    if not polys and hasattr(geom, "geoms"):
        for part in geom.geoms:
            p = largest_polygon(part)
            if p is not None:
                polys.append(p)
    return max(polys, key=lambda p: p.area) if polys else None


def outer_ring(geom, name: str = "shape") -> np.ndarray:
    """Counter-clockwise exterior ring of the largest polygon in ``geom``, holes dropped.

    Invalid input is repaired with ``shapely.make_valid`` first.
    """
    if not geom.is_valid:
        geom = shapely.make_valid(geom)
    poly = largest_polygon(geom)
    if poly is None or poly.area <= 0:
        raise GeometryError("no polygon with positive area", name)
    return ccw(np.asarray(poly.exterior.coords)[:-1])


def simplify_ring(v: np.ndarray, max_vertices: int) -> np.ndarray:
    """Douglas-Peucker simplification to at most ``max_vertices`` vertices.

    The tolerance is found by bisection on the polygon's diameter, keeping
    the result simple (topology-preserving simplification).
    """
    if len(v) <= max_vertices:
        return v
    poly = Polygon(v)
    diam = float(np.ptp(v, axis=0).max())
    lo, hi = 0.0, 0.05 * diam
    best = None
    for _ in range(30):
        tol = 0.5 * (lo + hi)
        s = poly.simplify(tol, preserve_topology=True)
        k = len(s.exterior.coords) - 1
        if k > max_vertices:
            lo = tol
        else:
            hi, best = tol, s
    if best is None:
        best = poly.simplify(hi, preserve_topology=True)
    return outer_ring(best)


def resample_ring(v: np.ndarray, count: int) -> np.ndarray:
    """``count`` points along the closed ring ``v``: every vertex plus evenly spread extras.

    Keeping the vertices means the polygon is exactly the polyline through its
    samples, which the chordal-axis partition and containment rely on.

    Returns
    -------
    (m, 2) float, m = max(count, len(v)); the original vertices first along each edge.
    """
    nxt = np.roll(v, -1, axis=0)
    seg = np.linalg.norm(nxt - v, axis=1)
    extra = max(count - len(v), 0)
    # distribute the extra points over edges in proportion to their length
    share = seg / seg.sum() * extra
    k = np.floor(share).astype(int)
    rest = extra - k.sum()
    if rest > 0:
        k[np.argsort(-(share - k))[:rest]] += 1
    reps = k + 1
    edge = np.repeat(np.arange(len(v)), reps)
    offs = np.arange(reps.sum()) - np.repeat(np.cumsum(reps) - reps, reps)
    t = offs / np.repeat(reps, reps)
    return v[edge] + t[:, None] * (nxt[edge] - v[edge])


def ring_spacing(v: np.ndarray) -> float:
    """Largest distance between consecutive points of a closed ring."""
    return float(np.linalg.norm(np.roll(v, -1, axis=0) - v, axis=1).max())


def transform_rings(rings: list[np.ndarray], scales, angles) -> tuple[np.ndarray, np.ndarray]:
    """Scale and rotate many rings at once (no translation).

    Returns
    -------
    points : (M, 2) float
        All rings' points, ring after ring, as ``scale * R(angle) @ v``.
    owner : (M,) int
        Ring index of every point.
    """
    counts = np.array([len(r) for r in rings])
    owner = np.repeat(np.arange(len(rings)), counts)
    pts = np.vstack(rings)
    c, s = np.cos(angles)[owner], np.sin(angles)[owner]
    k = np.asarray(scales, dtype=np.float64)[owner]
    return np.c_[k * (c * pts[:, 0] - s * pts[:, 1]), k * (s * pts[:, 0] + c * pts[:, 1])], owner


def polygon_rings(geom) -> list[np.ndarray]:
    """Every ring (exteriors and holes) of a polygon or multipolygon, open ``(k, 2)`` arrays."""
    out = []
    for part in shapely.get_parts(geom):
        out.append(np.asarray(part.exterior.coords)[:-1])
        out.extend(np.asarray(r.coords)[:-1] for r in part.interiors)
    return out
