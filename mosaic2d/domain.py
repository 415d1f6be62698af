"""Domains the engine packs tiles into, and the planar implementation.

The engine (``mosaic2d.engine``) sees a domain only through the
:class:`Domain` protocol, so the plane and a mesh surface share one code
path: initial sample points, barrier samples (section 5.3), local 2D charts
of groups of tiles and their neighbours, the mapping of a moved tile back,
the desired tile size, and the area.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Protocol

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon, box

from .errors import GeometryError, InputError, describe
from .geometry import polygon_rings, resample_ring, transform_rings
from .metrics import overlapping_pairs
from .raster import IMAGE_SUFFIXES, mask_to_geometry, read_image, silhouette_mask
from .sampling import blue_noise
from .svg_io import read_svg_polygons


@dataclass(frozen=True)
class Chart:
    """A local 2D chart covering a group of tiles (Algorithm 2, line 4).

    Attributes
    ----------
    tiles : (k,) int
        Tiles whose cells are computed and optimised in this chart.
    support : (m,) int
        Tiles whose samples take part in the chart's partition (``tiles``
        plus their neighbours).
    to_chart : callable
        ``(centers (m, d), angles (m,)) -> (centers2d (m, 2), frames (m, 2, 2))``:
        each tile's centre in the chart and the linear map from the tile's own
        plane (its meta object's axes) to the chart; a rotation by the tile's
        angle in the plane, the projection of the tangent axes on a surface.
    frame : object
        What the domain's :meth:`Domain.from_charts` needs to map poses of
        this chart back (``None`` in the plane).
    barrier : (b, 2) float
        Barrier samples (boundaries, features) expressed in the chart.
    region_of : callable
        ``() -> shapely geometry``: the part of the domain the chart covers, in
        chart coordinates (where uncovered holes are looked for, section 6.2);
        evaluated once, on first use of :attr:`region`.
    """

    tiles: np.ndarray
    support: np.ndarray
    to_chart: object
    frame: object
    barrier: np.ndarray
    region_of: object

    @cached_property
    def region(self):
        """The chart's part of the domain, in chart coordinates."""
        return self.region_of()


class Domain(Protocol):
    """What the tile-packing engine needs to know about where it packs."""

    area: float

    def initial_positions(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """Blue-noise tile positions (section 5.1), ``(n, d)``."""

    def size_field(self, centers: np.ndarray) -> np.ndarray:
        """Relative desired tile size at ``centers``, ``(n,)``, mean about 1."""

    def charts(self, centers: np.ndarray, angles: np.ndarray, spacing: float) -> list[Chart]:
        """Charts covering every tile; ``spacing`` is the barrier sample spacing."""

    def tile_polygons(self, centers, angles, scales, shapes):
        """Tile outlines in the domain's own geometry (``len()`` = tile count).

        The plane gives shapely polygons; a surface gives planar 3D polygons on
        the tangent planes. Whatever it is, :meth:`conflicts` checks it and the
        layout is built from it.
        """

    def conflicts(self, polygons) -> tuple[np.ndarray, np.ndarray]:
        """Exact invariant check of tile outlines.

        Returns ``(pairs (p, 2) int, outside (q,) int)``: pairs ``i < j`` of
        overlapping tiles, and tiles not inside the domain (or crossing a barrier).
        """

    def from_charts(self, charts: list[Chart], centers2d: list, angles2d: list) -> list[tuple[np.ndarray, np.ndarray]]:
        """Chart poses back to the domain, ``(centers (m, d), angles (m,))`` per chart.

        The inverse of each chart's ``to_chart`` for moved tiles (Algorithm 2,
        line 14: project the centroids back, align with the tangent planes);
        all charts at once, since a surface has many.
        """

    #: True where the domain fixes every tile's angle (:meth:`fixed_angles`): the engine then never rotates tiles.
    fixes_angles: bool

    def fixed_angles(self, centers: np.ndarray) -> np.ndarray:
        """The angles a domain that fixes them gives tiles at ``centers`` (asked only if :attr:`fixes_angles`)."""

    def blend(self, centers, angles, new_centers, new_angles, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Poses a fraction ``t (n,)`` of the way from each old pose to its new one, on the domain."""

    def tile_records(self, polygons) -> list[dict]:
        """Per tile, the :class:`~mosaic2d.layout.PlacedTile` fields of its outline (``polygon``, ...)."""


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

    def conflicts(self, polygons) -> tuple[np.ndarray, np.ndarray]:
        polys = np.asarray(polygons, dtype=object)
        return overlapping_pairs(polys), np.flatnonzero(~self.contains(polys))

    def from_charts(self, charts, centers2d, angles2d):
        return [(np.asarray(c, dtype=np.float64), np.asarray(a, dtype=np.float64)) for c, a in zip(centers2d, angles2d)]

    def blend(self, centers, angles, new_centers, new_angles, t):
        return centers + t[:, None] * (new_centers - centers), angles + t * (new_angles - angles)

    def tile_records(self, polygons) -> list[dict]:
        return [{"polygon": np.asarray(p.exterior.coords)[:-1]} for p in polygons]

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
