"""Invariant checks and metrics of a layout, recomputed from its geometry.

The invariants every method guarantees: no two tiles overlap, every tile is
inside the domain, every tile is a simple polygon, and every tile's polygon
is its meta object placed at its stated pose,
``polygon = center + scale * R(angle) @ meta`` with a unit-area meta object
whose centroid is the origin (section 5.4's similarity transform).

A layout whose ``params`` record a ``min_gap`` (a minimum separation: the grout
joint, or the kerf) must also keep its tiles that far apart, and half of it
away from the domain boundary and barriers, so that domains meeting along a
boundary (the two sides of a barrier slit) keep the full gap too.
"""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass, field
from typing import Mapping, Sequence

import dataclasses

import numpy as np
import shapely
from shapely import STRtree

from .errors import InputError, InvariantError

#: Overlap areas below this fraction of the mean tile area are floating-point
#: noise of touching polygons, not overlaps.
AREA_TOLERANCE = 1e-9
#: A polygon farther than this (in meta-object units, i.e. relative to the
#: tile's scale) from its stated pose disagrees with it.
POSE_TOLERANCE = 1e-6


@dataclass(frozen=True)
class LayoutCheck:
    """What :func:`check_polygons` found.

    Attributes
    ----------
    overlaps : (p, 2) int
        Index pairs ``i < j`` of tiles whose interiors overlap.
    outside : (q,) int
        Tiles not inside the domain.
    invalid : (r,) int
        Tiles whose polygon is not simple (or, on a surface, not planar).
    coverage : float
        Sum of tile areas divided by the domain area.
    mismatched : (s,) int
        Tiles whose polygon is not their meta object at their stated shape,
        scale, angle and centre (:func:`pose_mismatches`).
    duplicates : int
        How many of the overlapping pairs are two copies of one polygon.
    crowded : (t,) int
        Tiles closer than the layout's ``gap`` to another tile, or than half
        of it to the domain boundary (:func:`crowded_tiles`).
    gap : float
        The minimum separation checked (0: none).
    """

    overlaps: np.ndarray
    outside: np.ndarray
    invalid: np.ndarray
    coverage: float
    mismatched: np.ndarray = field(default_factory=lambda: np.empty(0, dtype=int))
    duplicates: int = 0
    crowded: np.ndarray = field(default_factory=lambda: np.empty(0, dtype=int))
    gap: float = 0.0

    @property
    def ok(self) -> bool:
        return not (len(self.overlaps) or len(self.outside) or len(self.invalid) or len(self.mismatched)
                    or len(self.crowded))

    def problems(self) -> list[str]:
        """One phrase per violated invariant (empty when :attr:`ok`)."""
        parts = []
        if len(self.overlaps):
            dup = f", {self.duplicates} of them duplicated tiles" if self.duplicates else ""
            parts.append(f"{len(self.overlaps)} overlapping tile pairs (first: {self.overlaps[0].tolist()}{dup})")
        if len(self.outside):
            parts.append(f"{len(self.outside)} tiles outside the domain (first: {int(self.outside[0])})")
        if len(self.invalid):
            parts.append(f"{len(self.invalid)} tiles that are not simple planar polygons (first: {int(self.invalid[0])})")
        if len(self.mismatched):
            parts.append(f"{len(self.mismatched)} tiles whose polygon disagrees with their shape, scale, angle "
                         f"and centre (first: {int(self.mismatched[0])})")
        if len(self.crowded):
            parts.append(f"{len(self.crowded)} tiles closer than the gap {self.gap:g} to another tile or than half "
                         f"of it to the domain boundary (first: {int(self.crowded[0])})")
        return parts

    def describe(self) -> str:
        return "; ".join(self.problems()) or "ok"


def overlapping_pairs(polygons, tol: float | None = None, among: np.ndarray | None = None) -> np.ndarray:
    """Pairs ``(i, j)``, ``i < j``, of polygons whose intersection area exceeds ``tol``.

    ``tol`` defaults to :data:`AREA_TOLERANCE` times the mean polygon area.
    With ``among`` (``(n,) bool``), only pairs with at least one of those
    polygons are tested (the same tolerance: the mean is over all of them).
    """
    polys = np.asarray(polygons, dtype=object)
    if len(polys) < 2:
        return np.empty((0, 2), dtype=int)
    if tol is None:
        tol = AREA_TOLERANCE * float(shapely.area(polys).mean())
    if among is None:
        pairs = STRtree(polys).query(polys, predicate="intersects")
    else:
        subjects = np.flatnonzero(among)
        pairs = STRtree(polys).query(polys[subjects], predicate="intersects")
        pairs = np.sort(np.stack([subjects[pairs[0]], pairs[1]]), axis=0)
        pairs = np.unique(pairs, axis=1) if pairs.shape[1] else pairs
    pairs = pairs[:, pairs[0] < pairs[1]]
    if pairs.shape[1] == 0:
        return np.empty((0, 2), dtype=int)
    inter = shapely.area(shapely.intersection(polys[pairs[0]], polys[pairs[1]]))
    return pairs[:, inter > tol].T


def check_polygons(polygons, domain) -> LayoutCheck:
    """Check planar tiles against each other and a planar domain; nothing is raised.

    Parameters
    ----------
    polygons : (n,) array of shapely Polygon
    domain : :class:`~mosaic2d.plane.PlaneDomain`
        Its ``area``, ``geometry`` and ``contains(polygons) -> (n,) bool``.
    """
    polys = np.asarray(polygons, dtype=object)
    if len(polys) == 0:
        empty = np.empty(0, dtype=int)
        return LayoutCheck(np.empty((0, 2), dtype=int), empty, empty, 0.0)
    valid = shapely.is_valid(polys)
    inside = np.asarray(domain.contains(polys), dtype=bool)
    # tolerate boundary round-off: a tile whose part outside is negligible counts as inside
    if not inside.all():
        tol = AREA_TOLERANCE * float(shapely.area(polys).mean())
        out = np.flatnonzero(~inside)
        spill = shapely.area(shapely.difference(polys[out], domain.geometry))
        inside[out[spill <= tol]] = True
    coverage = float(shapely.area(polys).sum() / domain.area)
    overlaps = overlapping_pairs(polys)
    duplicates = int(shapely.equals(polys[overlaps[:, 0]], polys[overlaps[:, 1]]).sum()) if len(overlaps) else 0
    return LayoutCheck(overlaps, np.flatnonzero(~inside), np.flatnonzero(~valid), coverage, duplicates=duplicates)


def pose_mismatches(tiles: Sequence, reference: Mapping[str, np.ndarray] | None = None,
                    tol: float = POSE_TOLERANCE) -> np.ndarray:
    """Tiles whose polygon is not their meta object at their stated pose, ``(s,) int``.

    Each polygon is mapped back to its meta object's frame,
    ``R(-angle) @ (polygon - center) / scale``, and compared vertex by vertex
    with ``reference[shape]`` where given, else with the median of every
    tile of the same shape (so a minority of wrong tiles stands out).
    Independently of any reference, a tile's area must be ``scale**2`` and
    its centroid ``center`` (meta objects have unit area, centroid at the
    origin).

    Parameters
    ----------
    tiles : sequence of :class:`~mosaic2d.layout.PlacedTile`
        With ``(k, 2)`` polygons and ``(2,)`` centres.
    reference : mapping of str to (k, 2) float, optional
        Meta-object vertices by shape name (a :class:`~mosaic2d.tiles.TileSet`'s).
    tol : float
        Allowed deviation in meta-object units.
    """
    bad = np.zeros(len(tiles), dtype=bool)
    groups: dict[tuple[str, int], list[int]] = defaultdict(list)
    for i, t in enumerate(tiles):
        groups[t.shape, len(t.polygon)].append(i)
    by_shape: dict[str, list[tuple[str, int]]] = defaultdict(list)
    for key in groups:
        by_shape[key[0]].append(key)
    for (shape, count), members in groups.items():
        idx = np.asarray(members)
        ring = np.stack([tiles[i].polygon for i in idx])
        scale = np.array([tiles[i].scale for i in idx])
        angle = np.array([tiles[i].angle for i in idx])
        center = np.stack([tiles[i].center for i in idx])
        c, s = np.cos(angle)[:, None], np.sin(angle)[:, None]
        d = ring - center[:, None, :]
        local = np.stack([c * d[..., 0] + s * d[..., 1], -s * d[..., 0] + c * d[..., 1]], axis=-1) / scale[:, None, None]
        x, y = local[..., 0], local[..., 1]
        xn, yn = np.roll(x, -1, axis=1), np.roll(y, -1, axis=1)
        cross = x * yn - xn * y
        area = 0.5 * cross.sum(axis=1)
        safe = np.where(np.abs(area) > 0, area, 1.0)
        cent = np.stack([((x + xn) * cross).sum(axis=1), ((y + yn) * cross).sum(axis=1)], axis=1) / (6 * safe[:, None])
        wrong = (np.abs(area - 1.0) > tol) | (np.linalg.norm(cent, axis=1) > tol)
        if reference is not None:
            ref = reference.get(shape)
            target = np.asarray(ref, dtype=np.float64) if ref is not None else None
            if target is None or len(target) != count:
                wrong[:] = True
                target = None
        else:
            # a shape's tiles with an unusual vertex count disagree with the rest
            sizes = {k: len(groups[k]) for k in by_shape[shape]}
            if max(sizes, key=lambda k: (sizes[k], -k[1])) != (shape, count):
                wrong[:] = True
            target = np.median(local, axis=0)
        if target is not None:
            wrong |= np.abs(local - target).max(axis=(1, 2)) > tol
        bad[idx[wrong]] = True
    return np.flatnonzero(bad)


def check_layout(layout, reference: Mapping[str, np.ndarray] | None = None) -> LayoutCheck:
    """Every invariant of ``layout``, checked by its domain (:meth:`mosaic2d.domain.Domain.check`).

    ``reference`` (meta-object vertices by shape name) makes the pose check
    compare against the tile set itself rather than among a shape's tiles.
    """
    report = layout.domain.check(layout, reference)
    gap = layout.params.get("min_gap") or 0.0
    if isinstance(gap, bool) or not isinstance(gap, (int, float)) or not 0 <= gap < np.inf:
        raise InputError(f"must be a non-negative number, got {gap!r}", "params.min_gap")
    if gap > 0 and layout.tiles:
        report = dataclasses.replace(report, crowded=crowded_tiles(layout, gap), gap=gap)
    return report


#: Chords per quarter circle of the round corners of an outline grown by :func:`grown_rings`.
GAP_SEGMENTS = 8
#: Chords per quarter circle of the outlines :func:`crowded_tiles` grows (inscribed: the check misses
#: no violation deeper than 0.12% of half the gap).
CHECK_SEGMENTS = 16


def grown_rings(polygons, distances, circumscribed: bool = True) -> list[np.ndarray]:
    """Planar polygons grown by ``distances`` (round corners), as open counter-clockwise rings ``(m, 2)``.

    ``circumscribed``: the corner arcs are drawn on a circle enlarged so that
    every chord (:data:`GAP_SEGMENTS` per quarter turn) lies at least the
    distance away, so the grown outline contains every point within
    ``distances`` of the polygon: outlines grown by half a gap that do not
    overlap are at least the gap apart. Otherwise the arcs are inscribed
    (:data:`CHECK_SEGMENTS` per quarter turn): every point of the outline is
    within the distance, as a check of a separation needs.
    """
    distances = np.asarray(distances, dtype=np.float64)
    if circumscribed:
        reach, segments = distances / np.cos(np.pi / (4 * GAP_SEGMENTS)), GAP_SEGMENTS
    else:
        reach, segments = distances, CHECK_SEGMENTS
    grown = shapely.orient_polygons(shapely.buffer(np.asarray(polygons, dtype=object), reach, quad_segs=segments))
    xy, ring = shapely.get_coordinates(shapely.get_exterior_ring(grown), return_index=True)
    cuts = np.flatnonzero(np.diff(ring)) + 1
    return [r[:-1] for r in np.split(xy, cuts)]


def crowded_tiles(layout, gap: float) -> np.ndarray:
    """Tiles of ``layout`` closer than ``gap`` to another tile or than ``gap / 2`` to the domain boundary.

    Every outline is grown by half the gap in its own plane (inscribed round
    corners, :func:`grown_rings`) and the grown layout goes through its
    domain's own overlap and containment check, so the plane, pictures with
    barriers and surfaces are checked alike.
    """
    grown = [dataclasses.replace(t, polygon=_grown_outline(t, 0.5 * gap)) for t in layout.tiles]
    report = layout.domain.check(dataclasses.replace(layout, tiles=grown, params={}))
    return np.union1d(np.unique(report.overlaps), report.outside).astype(int)


def _grown_outline(tile, distance: float) -> np.ndarray:
    """A tile's polygon grown by ``distance`` in its own plane (inscribed round corners), as the tile stores it."""
    ring = np.asarray(tile.polygon, dtype=np.float64)
    if tile.normal is None:
        return grown_rings([shapely.Polygon(ring)], [distance], circumscribed=False)[0]
    n = np.asarray(tile.normal, dtype=np.float64) / np.linalg.norm(tile.normal)
    c = np.asarray(tile.center, dtype=np.float64)
    u = ring[0] - c - ((ring[0] - c) @ n) * n
    u /= np.linalg.norm(u)
    v = np.cross(n, u)
    [wide] = grown_rings([shapely.Polygon(np.c_[(ring - c) @ u, (ring - c) @ v])], [distance], circumscribed=False)
    return c + wide[:, :1] * u + wide[:, 1:] * v


def validate(layout) -> LayoutCheck:
    """Check a layout and raise :class:`InvariantError` if any invariant fails."""
    report = check_layout(layout)
    if not report.ok:
        raise InvariantError(f"layout violates its invariants: {report.describe()}")
    return report
