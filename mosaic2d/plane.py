"""The plane as a packing domain: :class:`PlaneDomain` and the domain specs (``square``, ``rect:WxH``, files).

The plane is its own chart: one chart holds every tile and the whole
boundary sampled as barrier points (Hu et al. 2016, section 5.3).
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon, box

from .domain import Chart
from .engine.sampling import blue_noise
from .errors import GeometryError, InputError, describe
from .geometry import polygon_rings, resample_ring, transform_rings
from .invariants import LayoutCheck, check_polygons, overlapping_pairs, pose_mismatches
from .io.raster import IMAGE_SUFFIXES, mask_to_geometry, read_image, silhouette_mask
from .io.svg import read_svg_polygons


def _rotations(centers, angles):
    c, s = np.cos(angles), np.sin(angles)
    return np.asarray(centers, dtype=np.float64), np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)


@dataclass(frozen=True, eq=False)
class PlaneDomain:
    """A planar region: a shapely polygon (holes allowed) or multipolygon.

    The plane is its own chart: one chart holds every tile and the whole
    boundary sampled as barrier points (section 5.3).
    """

    geometry: Polygon | MultiPolygon
    name: str = "plane"
    _prepared: object = field(default=None, init=False, repr=False)
    #: Tiles rotate freely in the plane.
    fixes_angles = False

    def __post_init__(self):
        g = self.geometry
        if not g.is_empty and not g.is_valid:
            raise GeometryError(f"domain polygon is not simple ({shapely.is_valid_reason(g)})", self.name)
        if g.is_empty or g.area <= 0:
            raise GeometryError("domain is empty", self.name)
        if g.geom_type not in ("Polygon", "MultiPolygon"):
            raise GeometryError(f"domain must be a polygon, got {g.geom_type}", self.name)
        shapely.prepare(g)

    @property
    def area(self) -> float:
        return float(self.geometry.area)

    @property
    def polygons(self) -> list[Polygon]:
        return list(shapely.get_parts(self.geometry))

    def rings(self) -> list[np.ndarray]:
        """Every boundary ring (exteriors and holes), open ``(k, 2)`` arrays."""
        return polygon_rings(self.geometry)

    def initial_positions(self, n: int, rng: np.random.Generator) -> np.ndarray:
        return self.spread(self.geometry, n, rng)

    def spread(self, region, n: int, rng: np.random.Generator) -> np.ndarray:
        """``n`` blue-noise points in ``region`` (part of the domain), denser where the size field is smaller."""
        minx, miny, maxx, maxy = region.bounds
        want = max(30 * n, 2000)
        pts = np.empty((0, 2))
        while len(pts) < want:
            cand = rng.uniform((minx, miny), (maxx, maxy), size=(want, 2))
            pts = np.vstack([pts, cand[shapely.contains_xy(region, cand[:, 0], cand[:, 1])]])
        pts = pts[:want]
        # Lloyd sites settle at density ~ weight^(1/2) in 2D, so size^-4 gives tiles ~ size^-2 per area
        return blue_noise(pts, n, rng, weights=self.size_field(pts) ** -4.0)

    def size_field(self, centers: np.ndarray) -> np.ndarray:
        return np.ones(len(centers))

    def barrier_samples(self, spacing: float) -> np.ndarray:
        """Boundary samples no further than ``spacing`` apart, ``(b, 2)``."""
        out = []
        for ring in self.rings():
            length = float(np.linalg.norm(np.roll(ring, -1, axis=0) - ring, axis=1).sum())
            out.append(resample_ring(ring, int(np.ceil(length / spacing))))
        return np.vstack(out)

    def charts(self, centers, angles, spacing: float) -> list[Chart]:
        every = np.arange(len(centers))
        return [Chart(every, every, _rotations, None, self.barrier_samples(spacing), lambda: self.geometry)]

    def tile_polygons(self, centers, angles, scales, shapes) -> np.ndarray:
        if len(shapes) == 0:
            return np.empty(0, dtype=object)
        counts = np.array([len(v) for v in shapes])
        xy, owner = transform_rings(shapes, scales, angles)
        xy = xy + np.asarray(centers)[owner]
        # close every ring and build all polygons in one vectorised call
        first = np.cumsum(counts) - counts
        closed = np.insert(xy, np.cumsum(counts), xy[first], axis=0)
        ring_id = np.repeat(np.arange(len(counts)), counts + 1)
        rings = shapely.linearrings(closed, indices=ring_id)
        return shapely.polygons(rings)

    def contains(self, polygons) -> np.ndarray:
        """Whether each polygon lies inside the domain, ``(n,) bool``."""
        return shapely.covers(self.geometry, np.asarray(polygons, dtype=object))

    def conflicts(self, polygons, among: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        polys = np.asarray(polygons, dtype=object)
        if among is None:
            return overlapping_pairs(polys), np.flatnonzero(~self.contains(polys))
        subjects = np.flatnonzero(among)
        return overlapping_pairs(polys, among=among), subjects[~self.contains(polys[subjects])]

    def from_charts(self, charts, centers2d, angles2d):
        return [(np.asarray(c, dtype=np.float64), np.asarray(a, dtype=np.float64)) for c, a in zip(centers2d, angles2d)]

    def blend(self, centers, angles, new_centers, new_angles, t):
        return centers + t[:, None] * (new_centers - centers), angles + t * (new_angles - angles)

    def tile_records(self, polygons) -> list[dict]:
        return [{"polygon": np.asarray(p.exterior.coords)[:-1]} for p in polygons]

    def check(self, layout, reference=None) -> LayoutCheck:
        """Overlaps, containment and simple polygons (:func:`check_polygons`), and every tile's pose."""
        report = check_polygons(layout.polygons(), self)
        if not layout.tiles:
            return report
        return dataclasses.replace(report, mismatched=pose_mismatches(layout.tiles, reference))

    @classmethod
    def from_json(cls, doc: dict, source: str = "domain") -> PlaneDomain:
        """The domain of a layout file's ``domain`` entry (the ``plane`` kind's reader)."""
        return cls(polygon_from_json(doc, source), name=doc.get("name", "plane"))

    def to_json(self) -> dict:
        """The ``domain`` entry of a layout file."""

        def poly_json(p: Polygon) -> dict:
            return {
                "exterior": np.asarray(p.exterior.coords)[:-1].tolist(),
                "holes": [np.asarray(r.coords)[:-1].tolist() for r in p.interiors],
            }

        parts = self.polygons
        doc = {"kind": "plane", "name": self.name}
        if len(parts) == 1:
            doc["polygon"] = poly_json(parts[0])
        else:
            doc["polygons"] = [poly_json(p) for p in parts]
        doc["area"] = self.area
        return doc


def polygon_from_json(doc: dict, source: str = "domain") -> Polygon | MultiPolygon:
    """Polygon from ``{"exterior": [[x, y], ...], "holes": [...]}`` (or a list of them)."""
    try:
        if "polygons" in doc:
            return MultiPolygon([polygon_from_json(p, source) for p in doc["polygons"]])
        if "polygon" in doc:
            doc = doc["polygon"]
        ext = np.asarray(doc["exterior"], dtype=np.float64)
        holes = [np.asarray(h, dtype=np.float64) for h in doc.get("holes", [])]
        if ext.ndim != 2 or ext.shape[1] != 2 or len(ext) < 3:
            raise GeometryError("exterior must be a list of at least 3 [x, y] points", source)
        return Polygon(ext, holes)
    except (KeyError, TypeError, ValueError) as exc:
        if isinstance(exc, InputError):
            raise
        raise InputError(f"bad polygon ({describe(exc)})", source) from None


def rectangle(width: float = 1.0, height: float = 1.0) -> PlaneDomain:
    """Axis-aligned rectangle ``[0, width] x [0, height]``."""
    if not (width > 0 and height > 0):
        raise InputError(f"rectangle sides must be positive, got {width}x{height}", "domain")
    return PlaneDomain(box(0.0, 0.0, width, height), name=f"rect:{width:g}x{height:g}")


def from_mask(mask: np.ndarray, name: str = "mask") -> PlaneDomain:
    """Domain of the ``True`` pixels of a binary mask, in pixel ``(x, y) = (col, row)``."""
    geom = mask_to_geometry(np.asarray(mask, dtype=bool), min_area=16.0)
    if geom.is_empty:
        raise GeometryError("mask has no foreground region", name)
    return PlaneDomain(geom, name=name)


#: Side of the ``square`` domain: 20 x 20 tile units, so unit-area tiles give n = 400.
SQUARE_SIDE = 20.0


def load_domain(spec: str) -> PlaneDomain:
    """Domain from ``square``, ``rect:WxH`` or a file.

    Lengths are in tile units (a meta object has unit area): ``square`` is
    ``SQUARE_SIDE`` = 20 units wide, room for 400 tiles; ``rect:40x20`` for 800.

    Files: ``.json`` (a polygon with holes, or a layout file's ``domain``),
    ``.svg`` (the union of its filled shapes), ``.wkt``, or an image taken as
    a binary mask (foreground found as for silhouettes).

    Raises
    ------
    InputError
        On an unknown spec, an unreadable file or an invalid polygon.
    """
    if spec == "square":
        return PlaneDomain(box(0.0, 0.0, SQUARE_SIDE, SQUARE_SIDE), name="square")
    if spec.startswith("rect:"):
        try:
            w, h = (float(x) for x in spec[5:].lower().split("x"))
        except ValueError:
            raise InputError("expected rect:WIDTHxHEIGHT, e.g. rect:2x1", spec) from None
        return rectangle(w, h)
    path = Path(spec)
    if path.is_dir():
        raise InputError("is a folder, expected a domain file", spec)
    if not path.is_file():
        raise InputError("no such file, and not square or rect:WxH", spec)
    suffix = path.suffix.lower()
    if suffix == ".json":
        try:
            doc = json.loads(path.read_text())
        except (OSError, ValueError) as exc:
            raise InputError(f"not valid JSON ({exc})", spec) from None
        if isinstance(doc, dict) and isinstance(doc.get("domain"), dict):
            doc = doc["domain"]
        if not isinstance(doc, dict):
            raise InputError("expected a JSON object with an 'exterior' or 'polygon'", spec)
        return PlaneDomain(polygon_from_json(doc, spec), name=path.name)
    if suffix == ".wkt":
        try:
            geom = shapely.from_wkt(path.read_text().strip())
        except Exception as exc:  # shapely raises GEOSException subclasses
            raise InputError(f"not valid WKT ({exc})", spec) from None
        return PlaneDomain(geom, name=path.name)
    if suffix == ".svg":
        geom = shapely.union_all([g for _, g in read_svg_polygons(path)])
        return PlaneDomain(geom, name=path.name)
    if suffix in IMAGE_SUFFIXES:
        return from_mask(silhouette_mask(read_image(path)), name=path.name)
    raise InputError(f"unknown domain file type {suffix!r}", spec)
