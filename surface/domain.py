"""A triangle-mesh surface as a packing domain (Hu et al. 2016, sections 3, 5 and 7).

:class:`SurfaceDomain` implements the :class:`mosaic2d.domain.Domain`
protocol, so the planar engine packs a surface unchanged:

- tiles are planar polygons on the tangent plane at their centre (section 3);
  a tile's angle is measured in a reference tangent frame at its centre
  (:meth:`SurfaceDomain.frames`), and every pose conversion goes through 3D
  directions, so the frame field may be anything smooth enough locally;
- tiles are grouped into local charts of bounded normal spread; a chart is the
  plane through the group with the group's mean normal, and its map is the
  orthogonal projection (the paper's choice, Algorithm 2 line 4). The chart
  map is inverted exactly on the surface (the patch is a height field over
  its chart), so a tile that does not move stays where it is;
- moved centres are put back on the surface and their direction is carried
  into the new tangent plane by the chart's inverse projection
  (Algorithm 2, line 14: "align the tiles with the tangent planes");
- two tiles are checked for collision exactly in 3D
  (:mod:`surface.collision`: crossing, covering, stacked in a slab), and a
  tile may not cross a barrier: an open boundary or a sharp feature curve,
  a two-sided barrier (section 5.3).

Notes
-----
Deviation: the paper triangulates all samples over the surface and projects
each cell onto its tile's tangent plane. Here each chart's samples are
projected first and triangulated in the chart (one Delaunay per chart); with
the normal spread of a chart bounded by ``chart_angle`` the two differ by the
foreshortening ``cos(chart_angle)`` at most, and the exact overlap check
after every step keeps the layout valid whatever the chart error.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field, replace
from functools import cached_property
from pathlib import Path

import numpy as np
import shapely
import trimesh
from scipy.spatial import cKDTree

from mosaic2d.domain import Chart
from mosaic2d.errors import InputError
from mosaic2d.geometry import polygon_area, transform_rings
from mosaic2d.invariants import LayoutCheck, pose_mismatches
from mosaic2d.layout import PlacedTile
from mosaic2d.nearest import k_nearest, k_nearest_more

from .barriers import barrier_segments, sample_segments
from .collision import ball_pairs, collisions, padded_rings
from .directions import AXIS_1, AXIS_2, direction_field, field_angles, tangent_frames
from .memo import PointMemo
from .mesh import closest_point, interpolate, load_mesh, refined, smooth_normals, vertex_normals
from .sampling import initial_points
from .sizing import desired_tile_size

#: A mesh with an edge longer than this many mean tile sizes is subdivided to it before packing
#: (:meth:`SurfaceDomain.for_tiles`). Measured on an open box of 10 triangles, 300 tiles: 54.0% coverage as it is,
#: 77.6% refined to 2 tile sizes, 79.3% to 1, and 79.7% for the box subdivided to half a tile size.
REFINE_EDGE = 1.0


@dataclass(frozen=True)
class TangentPolygons:
    """Tile outlines on a surface: planar polygons on the tangent planes.

    Attributes
    ----------
    points : (M, 2) float
        Every outline in its tile's own frame ``(u, v)`` (centre at the
        origin), outline after outline.
    counts : (n,) int
        Vertices of each outline.
    centers, normals, u, v : (n, 3) float
        Tile centre, unit normal and in-plane axes (``u`` the meta object's x axis).
    radius : (n,) float
        Largest distance of an outline vertex from its centre.
    """

    points: np.ndarray
    counts: np.ndarray
    centers: np.ndarray
    normals: np.ndarray
    u: np.ndarray
    v: np.ndarray
    radius: np.ndarray

    @classmethod
    def from_rings(cls, local: list, centers, normals, u, v, radius) -> TangentPolygons:
        """Outlines given one ``(k, 2)`` array each."""
        counts = np.array([len(p) for p in local], dtype=np.int64)
        points = np.vstack(local) if len(local) else np.empty((0, 2))
        return cls(points, counts, centers, normals, u, v, radius)

    def __len__(self) -> int:
        return len(self.counts)

    @cached_property
    def local(self) -> list[np.ndarray]:
        """Each outline in its tile frame, ``(k, 2)``."""
        return np.split(self.points, np.cumsum(self.counts)[:-1])

    @cached_property
    def padded(self) -> np.ndarray:
        """All outlines in their tile frames, ``(n, k, 2)``, shorter ones padded with their last vertex."""
        return padded_rings(self.points, self.counts)

    @cached_property
    def outlines(self) -> np.ndarray:
        """Every outline as a shapely polygon in its tile frame, ``(n,)``."""
        return shapely.polygons(self.padded)

    def take(self, index) -> TangentPolygons:
        """The tiles ``index`` (a boolean mask or indices) alone."""
        index = np.flatnonzero(index) if np.asarray(index).dtype == bool else np.asarray(index, dtype=int)
        first = np.cumsum(self.counts) - self.counts
        rows = np.repeat(first[index] - (np.cumsum(self.counts[index]) - self.counts[index]), self.counts[index]) \
            + np.arange(int(self.counts[index].sum()))
        return TangentPolygons(self.points[rows], self.counts[index], self.centers[index], self.normals[index],
                               self.u[index], self.v[index], self.radius[index])

    def rings(self) -> list[np.ndarray]:
        """Each outline in 3D, ``(k, 3)``, counter-clockwise seen from its normal."""
        return [c + p[:, :1] * u + p[:, 1:] * v for p, c, u, v in zip(self.local, self.centers, self.u, self.v)]


@dataclass(eq=False)
class SurfaceDomain:
    """A triangle mesh to pack tiles on.

    Parameters
    ----------
    mesh : trimesh.Trimesh
        The base surface (cleaned, see :func:`surface.mesh.load_mesh`), in its own units.
    name : str
        How the mesh was given (recorded in the layout).
    feature_angle : float
        Dihedral angle in degrees above which an edge is a sharp feature (section 5.3).
    adaptive : bool
        Desired tile size from curvature (section 7: DTS); uniform when False.
    chart_angle : float
        Largest angle in degrees between a tile's normal and its chart's normal.
        Smaller charts foreshorten less (a tile's projection changes with
        ``cos`` of its tilt as it moves, so the exact 3D check undoes fewer
        steps) but are more, each with its ring of support tiles: measured,
        seed 1, coverage at 40 / 30 / 20 degrees: bunny with 2,000 stones
        83.74 / 84.47 / 84.88%, double torus 85.65 / 85.99 / 86.47%, bunny
        with 4,753 convex 86.31 / 86.61 / 87.02%, egg 80.85 / 80.68 / 80.68%.
        ``mosaicist surface`` on the bunny with 2,000 stones, two angles side
        by side in one run (``--chart-angle``): 257 s at 40 against 266 s at
        30 (+4%), 228 s at 30 against 313 s at 20 (+37%); undone steps
        131,470 / 104,135 / 97,860 (the layout's ``stats.reverted_moves``).
        Hence 30.
    chart_tiles : int
        Typical number of tiles optimised in one chart (``n / chart_tiles`` seeds).
    support_reach : float
        A chart also holds every tile within this many desired sizes of its
        own tiles: the neighbours that bound their cells.
    orient : {"free", "principal"}
        ``principal``: every tile's rotation is fixed to a smoothed
        principal-curvature direction field (section 7.1, Fig. 12;
        :mod:`surface.directions`) and the engine optimises only translation
        and scale.
    symmetry : int
        The field's N: 4 for square-ish tiles, 2 for elongated ones.
    """

    mesh: trimesh.Trimesh
    name: str = "mesh"
    feature_angle: float = 60.0
    adaptive: bool = True
    chart_angle: float = 30.0
    chart_tiles: int = 96
    support_reach: float = 2.0
    orient: str = "free"
    symmetry: int = 4
    _cache: dict = field(default_factory=dict, init=False, repr=False)

    def __post_init__(self):
        mesh = self.mesh
        self.area = float(mesh.area)
        self.segments = barrier_segments(mesh, self.feature_angle)
        mid = self.segments.mean(axis=1) if len(self.segments) else np.empty((0, 3))
        self._segment_tree = cKDTree(mid) if len(mid) else None
        self._segment_reach = 0.5 * float(np.linalg.norm(self.segments[:, 1] - self.segments[:, 0], axis=1).max()) \
            if len(self.segments) else 0.0
        self.orientable = bool(mesh.is_winding_consistent)
        dts = desired_tile_size(mesh) if self.adaptive else np.ones(len(mesh.vertices))
        # scale so that n tiles placed with density ~ dts^-2 cover the area: size = dts * sqrt(Z / area)
        z = float(np.sum(mesh.area_faces * (dts[mesh.faces] ** -2.0).mean(axis=1)))
        self.vertex_size = dts * np.sqrt(z / self.area)
        if not 0.0 < self.chart_angle < 90.0:
            raise ValueError(f"chart_angle must be between 0 and 90 degrees, got {self.chart_angle!r}")
        if self.orient not in ("free", "principal"):
            raise ValueError(f"orient must be 'free' or 'principal', got {self.orient!r}")
        self.fixes_angles = self.orient == "principal"
        if self.fixes_angles:
            self._field = direction_field(mesh, vertex_normals(mesh), self.symmetry)

    # -- locating points -----------------------------------------------------
    def locate(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Closest surface point, face, barycentric coordinates and smooth unit normal of each point.

        Answers are memoised per point: the engine asks about the same centres
        many times per step, in different subsets.
        """
        points = np.ascontiguousarray(points, dtype=np.float64).reshape(-1, 3)
        if len(points) == 0:
            return np.empty((0, 3)), np.empty(0, dtype=np.int64), np.empty((0, 3)), np.empty((0, 3))
        if "points" not in self._cache:
            self._cache["points"] = PointMemo(self._closest)
        return self._cache["points"](points)

    def _closest(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`locate` computed: closest point, face, barycentric coordinates, smooth normal."""
        p, face, bary = closest_point(self.mesh, points)
        return p, face, bary, smooth_normals(self.mesh, face, bary)

    def frames(self, centers: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Unit normal and reference tangent frame ``(n, f1, f2)`` at surface points, each ``(m, 3)``."""
        _, _, _, n = self.locate(centers)
        return (n, *tangent_frames(n))

    def fixed_angles(self, centers: np.ndarray) -> np.ndarray:
        """The direction field's angle at surface points in their reference frames (``orient="principal"``)."""
        _, face, bary, n = self.locate(centers)
        f1, f2 = tangent_frames(n)
        return field_angles(*self._field, self.mesh.faces[face], bary, f1, f2, self.symmetry)

    def directions(self, centers: np.ndarray, angles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Normals and the tangent direction of each tile's x axis, ``(m, 3)`` each."""
        n, f1, f2 = self.frames(centers)
        return n, np.cos(angles)[:, None] * f1 + np.sin(angles)[:, None] * f2

    def angles_of(self, centers: np.ndarray, u: np.ndarray) -> np.ndarray:
        """Angle of tangent directions ``u`` in the reference frames at ``centers``."""
        _, f1, f2 = self.frames(centers)
        return np.arctan2(np.einsum("ij,ij->i", u, f2), np.einsum("ij,ij->i", u, f1))

    # -- Domain protocol -------------------------------------------------------
    def initial_positions(self, n: int, rng: np.random.Generator) -> np.ndarray:
        points, _, _ = initial_points(self.mesh, n, density=self.vertex_size ** -2.0, rng=rng)
        return self.locate(points)[0]

    def size_field(self, centers: np.ndarray) -> np.ndarray:
        _, face, bary, _ = self.locate(centers)
        return interpolate(self.mesh, self.vertex_size, face, bary)

    def barrier_samples(self, spacing: float) -> np.ndarray:
        """Samples of every barrier curve no further than ``spacing`` apart, ``(b, 3)``."""
        key = ("barrier", round(spacing, 12))
        if key not in self._cache:
            self._cache[key] = sample_segments(self.segments, spacing) if len(self.segments) else np.empty((0, 3))
        return self._cache[key]

    def for_tiles(self, n: int) -> SurfaceDomain:
        """This domain with its mesh subdivided to the tile scale for ``n`` tiles (itself if fine enough already).

        Closest points, normals, charts and the size field are only as fine
        as the mesh: a coarse mesh (the egg's long slivers, an open box of a
        few triangles) is split until no edge is longer than
        :data:`REFINE_EDGE` mean tile sizes (:func:`~surface.mesh.refined`;
        the surface itself is unchanged). Every way of packing a mesh goes
        through here, so ``mosaicist surface`` and the comparison suites pack
        the same domain, and the layout records ``max_edge``.
        """
        mesh = refined(self.mesh, REFINE_EDGE * np.sqrt(self.area / max(int(n), 1)))
        return self if mesh is self.mesh else replace(self, mesh=mesh)

    def charts(self, centers, angles, spacing: float) -> list[Chart]:
        """Charts of bounded normal spread covering every tile (Algorithm 2, line 4)."""
        centers = np.asarray(centers, dtype=np.float64)
        normals, u = self.directions(centers, angles)
        v = np.cross(normals, u)
        tree = cKDTree(centers)
        # a tile's cell is bounded by tiles about one desired size away: two sizes reach all of them
        reach = self.support_reach * float(np.sqrt(self.area / max(len(centers), 1))) * self.size_field(centers)
        tile, neighbour = ball_pairs(tree, centers, reach, np.arange(len(centers)))  # each tile's, itself included
        barrier = self.barrier_samples(spacing)
        barrier_tree = cKDTree(barrier) if len(barrier) else None
        groups, chart_normals = self._groups(centers, normals)
        chart_of = np.empty(len(centers), dtype=np.int64)
        chart_of[np.concatenate(groups)] = np.repeat(np.arange(len(groups)), [len(g) for g in groups])
        # every tile's neighbours, chart after chart (the groups partition the tiles)
        key = chart_of[tile]
        by_chart = np.argsort(key, kind="stable")
        cuts = np.searchsorted(key[by_chart], np.arange(len(groups) + 1))
        neighbour = neighbour[by_chart]
        axis = np.where((np.abs(chart_normals @ AXIS_1) < 0.9)[:, None], AXIS_1, AXIS_2)
        e1 = _unit(np.cross(chart_normals, axis))
        bases = np.stack([e1, np.cross(chart_normals, e1)], axis=1)  # (charts, 2, 3): chart x and y axes
        # the tile nearest to every face, for the charts whose region is asked for (hole filling): found once
        face_owner = functools.cache(lambda: cKDTree(centers).query(self.mesh.triangles_center)[1])
        charts = []
        for g, (group, nc, basis) in enumerate(zip(groups, chart_normals, bases)):
            o = centers[group].mean(axis=0)
            near = np.unique(neighbour[cuts[g]:cuts[g + 1]])
            support = near[self._facing(normals[near] @ nc) | (chart_of[near] == g)]
            r = float(np.linalg.norm(centers[support] - o, axis=1).max()) + float(reach[group].max())
            b = barrier[barrier_tree.query_ball_point(o, r)] if barrier_tree is not None else np.empty((0, 3))
            b = b[np.abs((b - o) @ nc) < 0.5 * r]
            c2 = (centers[support] - o) @ basis.T
            frame = ChartFrame(o, nc, basis, cKDTree(c2), (centers[support] - o) @ nc)
            poses = (c2, _chart_frames(u[support], v[support], basis))
            charts.append(Chart(np.sort(group), support, self._to_chart(frame), frame, (b - o) @ basis.T,
                                self._region_of(frame, np.sort(group), face_owner), poses))
        return charts

    def from_charts(self, charts, centers2d, angles2d):
        """Chart poses back onto the surface, all charts at once (:meth:`_unproject`)."""
        counts = [len(c) for c in centers2d]
        if sum(counts) == 0:
            return [(np.empty((0, 3)), np.empty(0)) for _ in charts]
        c2 = np.vstack([np.asarray(c, dtype=np.float64).reshape(-1, 2) for c in centers2d])
        a2 = np.concatenate([np.asarray(a, dtype=np.float64) for a in angles2d])
        chart = np.repeat(np.arange(len(charts)), counts)
        f = [ch.frame for ch in charts]
        o, nc, basis = (np.stack([getattr(x, k) for x in f])[chart] for k in ("origin", "normal", "basis"))
        h = np.concatenate([x.heights[x.tree.query(np.asarray(c).reshape(-1, 2))[1]] for x, c in zip(f, centers2d)])
        p, angles = self._unproject(o, nc, basis, c2, a2, o + np.einsum("ij,ijk->ik", c2, basis) + h[:, None] * nc)
        if self.fixes_angles:
            angles = self.fixed_angles(p)
        cuts = np.cumsum(counts)[:-1]
        return list(zip(np.split(p, cuts), np.split(angles, cuts)))

    def tile_polygons(self, centers, angles, scales, shapes) -> TangentPolygons:
        centers = np.asarray(centers, dtype=np.float64)
        normals, u = self.directions(centers, np.asarray(angles, dtype=np.float64))
        v = np.cross(normals, u)
        if len(shapes) == 0:
            return TangentPolygons(np.empty((0, 2)), np.empty(0, dtype=np.int64), centers, normals, u, v, np.empty(0))
        pts, owner = transform_rings(shapes, scales, np.zeros(len(shapes)))
        radius = np.zeros(len(shapes))
        np.maximum.at(radius, owner, np.hypot(pts[:, 0], pts[:, 1]))
        return TangentPolygons(pts, np.bincount(owner, minlength=len(shapes)), centers, normals, u, v, radius)

    def conflicts(self, polygons: TangentPolygons, among: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Colliding pairs in 3D (:func:`surface.collision.collisions`) and barrier-crossing tiles.

        Both verdicts depend on a tile's own geometry (and its partner's)
        alone, so a full call repeats only the tests of tiles whose geometry
        differs from the previous full call's tile of the same index: the
        engine checks a layout it has just verified again before accepting a
        round. With ``among``, only pairs with one of those tiles are tested
        (the engine's verification after pulling a few tiles back, the growth).
        """
        tp = polygons
        if among is not None:
            pairs = collisions(tp.padded, tp.centers, tp.normals, tp.u, tp.v, among=among, oriented=self.orientable,
                               counts=tp.counts)
            return pairs, np.flatnonzero(among)[self._crossing(tp.take(among))]
        sig = np.hstack([tp.centers, tp.normals, tp.u, tp.padded.reshape(len(tp), -1)]) if len(tp) else np.empty((0, 0))
        last = self._cache.get("conflicts")
        if last is None or last[0].shape != sig.shape:
            pairs = collisions(tp.padded, tp.centers, tp.normals, tp.u, tp.v, oriented=self.orientable,
                               counts=tp.counts)
            outside = self._crossing(tp)
        else:
            changed = (last[0] != sig).any(axis=1)
            kept = last[1][~changed[last[1]].any(axis=1)]
            fresh = collisions(tp.padded, tp.centers, tp.normals, tp.u, tp.v, among=changed,
                               oriented=self.orientable, counts=tp.counts)
            pairs = np.concatenate([kept, fresh]) if len(fresh) else kept
            pairs = pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))]
            outside = np.union1d(last[2][~changed[last[2]]], np.flatnonzero(changed)[self._crossing(tp.take(changed))]) \
                if changed.any() else last[2]
        self._cache["conflicts"] = (sig, pairs, outside)
        return pairs, outside

    def blend(self, centers, angles, new_centers, new_angles, t):
        n0, u0 = self.directions(centers, angles)
        n1, u1 = self.directions(new_centers, new_angles)
        p = self.locate(centers + t[:, None] * (new_centers - centers))[0]
        n = self.frames(p)[0]
        u = (1 - t)[:, None] * u0 + t[:, None] * u1
        u = _unit(u - np.einsum("ij,ij->i", u, n)[:, None] * n)
        return p, self.fixed_angles(p) if self.fixes_angles else self.angles_of(p, u)

    def tile_records(self, polygons: TangentPolygons) -> list[dict]:
        return [{"polygon": ring, "normal": n} for ring, n in zip(polygons.rings(), polygons.normals)]

    def check(self, layout, reference=None) -> LayoutCheck:
        """Independent check of a surface layout's tiles, from their stored geometry alone.

        Each tile must be a simple planar polygon whose centre lies on the mesh
        and whose plane is tangent there; no two tiles collide in 3D
        (:func:`surface.collision.collisions`), and none crosses a barrier
        (:meth:`conflicts`). The
        outline's in-plane axes are taken from the polygon itself, so nothing
        the engine computed is trusted. Coverage is the polygons' area over the
        mesh area. ``reference`` (meta-object vertices by shape name) makes the
        pose check independent of the file's own outlines, as in the plane.
        """
        tiles = layout.tiles
        empty = np.empty(0, dtype=int)
        if not tiles:
            return LayoutCheck(np.empty((0, 2), dtype=int), empty, empty, 0.0)
        centers = np.array([t.center for t in tiles], dtype=np.float64)
        normals = _unit(np.array([t.normal for t in tiles], dtype=np.float64))
        rings = [np.asarray(t.polygon, dtype=np.float64) for t in tiles]
        u = _unit(np.array([r[0] - c - ((r[0] - c) @ n) * n for r, c, n in zip(rings, centers, normals)]))
        v = np.cross(normals, u)
        local = [np.c_[(r - c) @ a, (r - c) @ b] for r, c, a, b in zip(rings, centers, u, v)]
        radius = np.array([np.hypot(*p.T).max() for p in local])
        flat = np.array([np.abs((r - c) @ n).max() for r, c, n in zip(rings, centers, normals)]) <= 1e-6 * radius
        simple = shapely.is_valid(np.array([shapely.Polygon(p) for p in local], dtype=object))
        p, _, _, surface_normal = self.locate(centers)
        on_surface = np.linalg.norm(p - centers, axis=1) <= 1e-6 * radius
        tangent = np.abs(np.einsum("ij,ij->i", surface_normal, normals)) >= np.cos(np.radians(1.0))
        pairs, crossing = self.conflicts(TangentPolygons.from_rings(local, centers, normals, u, v, radius))
        outside = np.union1d(crossing, np.flatnonzero(~(on_surface & tangent)))
        coverage = float(sum(polygon_area(r) for r in rings) / self.area)
        # each outline in its stated frame (reference frame at the centre turned by ``angle``) for the pose check
        _, axis = self.directions(centers, np.array([t.angle for t in tiles]))
        side = np.cross(normals, axis)
        planar = [PlacedTile(t.shape, np.c_[(r - c) @ a, (r - c) @ b], t.scale, 0.0, np.zeros(2))
                  for t, r, c, a, b in zip(tiles, rings, centers, axis, side)]
        return LayoutCheck(pairs, outside, np.flatnonzero(~(flat & simple)), coverage, pose_mismatches(planar, reference))

    @classmethod
    def from_json(cls, doc: dict, source: str) -> SurfaceDomain:
        """The domain of a layout file's ``domain`` entry (the ``surface`` kind's reader).

        The mesh is the ``mesh`` path as the run was given it, looked up as
        given and then beside the layout file.
        """
        mesh = doc.get("mesh")
        if not isinstance(mesh, str):
            raise InputError("surface domain needs a 'mesh' path", source)
        path = Path(mesh)
        if not path.is_file() and (Path(source).parent / mesh).is_file():
            path = Path(source).parent / mesh
        angle = doc.get("feature_angle", 60.0)
        if isinstance(angle, bool) or not isinstance(angle, (int, float)):
            raise InputError("field 'feature_angle' must be a number", source)
        orient, symmetry = doc.get("orient", "free"), doc.get("symmetry", 4)
        if orient not in ("free", "principal") or symmetry not in (2, 4):
            raise InputError("fields 'orient' and 'symmetry' must be free|principal and 2|4", source)
        part, max_edge = doc.get("part", 0), doc.get("max_edge")
        if isinstance(part, bool) or not isinstance(part, int) or part < 0:
            raise InputError("field 'part' must be a whole number >= 0", source)
        if max_edge is not None and (isinstance(max_edge, bool) or not isinstance(max_edge, (int, float))
                                     or not max_edge > 0):
            raise InputError("field 'max_edge' must be a positive number", source)
        chart = doc.get("chart_angle", cls.chart_angle)
        if isinstance(chart, bool) or not isinstance(chart, (int, float)) or not 0 < chart < 90:
            raise InputError("field 'chart_angle' must be a number of degrees between 0 and 90", source)
        domain = load_surface(path, part=part, max_edge=max_edge, feature_angle=float(angle),
                              adaptive=bool(doc.get("adaptive", True)), orient=orient, symmetry=int(symmetry),
                              chart_angle=float(chart))
        domain.name = mesh
        return domain

    def to_json(self) -> dict:
        """The ``domain`` entry of a layout file."""
        loading = {k: self.mesh.metadata[k] for k in ("part", "max_edge") if k in self.mesh.metadata}
        return {"kind": "surface", "mesh": self.name, "area": self.area, "feature_angle": self.feature_angle,
                "adaptive": self.adaptive, "orient": self.orient, "symmetry": self.symmetry,
                "chart_angle": self.chart_angle, **loading}

    # -- internals -------------------------------------------------------------
    def _facing(self, cosine: np.ndarray) -> np.ndarray:
        """Which normals face the same way as a reference (either way on a non-orientable mesh)."""
        return (np.abs(cosine) if not self.orientable else cosine) > np.cos(np.radians(70.0))

    def _groups(self, centers, normals) -> tuple[list[np.ndarray], np.ndarray]:
        """Tiles grouped around chart seeds, and each group's normal, every tile within ``chart_angle`` of it.

        Seeds: ``n / chart_tiles`` tiles by farthest-point sampling (from tile
        0, so deterministic). A tile joins the nearest seed whose reference
        normal is close enough to its own, and a tile with none becomes a seed
        itself. The reference normals start as the seed tiles' and are then
        replaced by the mean normal of each group, and the tiles reassigned;
        a group's chart is the plane of its reference normal, which every
        tile of the group is checked against.
        """
        n = len(centers)
        seeds = [0]
        dist = np.linalg.norm(centers - centers[0], axis=1)
        for _ in range(int(np.ceil(n / self.chart_tiles)) - 1):
            seeds.append(int(np.argmax(dist)))
            dist = np.minimum(dist, np.linalg.norm(centers - centers[seeds[-1]], axis=1))
        ref = normals[seeds]
        near, near_dist = k_nearest(centers, centers[seeds], 8)  # each tile's 8 nearest seeds, updated as seeds are added
        for refine in (False, True):
            while True:
                group, orphans = self._assign(centers, normals, near[:, :min(8, len(seeds))], ref)
                if len(orphans) == 0:
                    break
                k_nearest_more(centers, centers[orphans], len(seeds), near, near_dist)
                seeds.extend(orphans)
                ref = np.vstack([ref, normals[orphans]])
            if not refine:
                flip = np.where(np.einsum("ij,ij->i", normals, ref[group]) < 0, -1.0, 1.0)
                mean = np.zeros_like(ref)
                np.add.at(mean, group, flip[:, None] * normals)
                ref = np.where((np.linalg.norm(mean, axis=1) > 0)[:, None], _unit(mean), ref)
        order = np.argsort(group, kind="stable")
        bounds = np.searchsorted(group[order], np.arange(len(seeds) + 1))
        used = np.flatnonzero(bounds[1:] > bounds[:-1])
        return [order[bounds[g]:bounds[g + 1]] for g in used], ref[used]

    def _assign(self, centers, normals, near, ref) -> tuple[np.ndarray, list[int]]:
        """Each tile's group (its nearest seed within ``chart_angle``), and new seeds for the tiles with none.

        ``near (n, k)``: each tile's nearest seeds, nearest first; ``ref``
        the seeds' reference normals. The new seeds are orphans picked in
        index order, each at least half a typical chart's width from the
        others picked, so that one pass seeds a whole uncovered patch
        without a reassignment per orphan.
        """
        cos = np.einsum("ij,ikj->ik", normals, ref[near])
        ok = (np.abs(cos) if not self.orientable else cos) >= np.cos(np.radians(self.chart_angle))
        fine = ok.any(axis=1)
        orphans = np.flatnonzero(~fine)
        if len(orphans) == 0:
            return near[np.arange(len(centers)), np.argmax(ok, axis=1)], []
        spacing = 0.5 * float(np.sqrt(self.chart_tiles * self.area / len(centers)))
        taken = np.zeros(len(orphans), dtype=bool)
        picked = []
        tree = cKDTree(centers[orphans])
        for a in range(len(orphans)):
            if not taken[a]:
                picked.append(int(orphans[a]))
                taken[tree.query_ball_point(centers[orphans[a]], spacing)] = True
        return near[:, 0], picked

    def _to_chart(self, frame: "ChartFrame"):
        """The chart's map: orthogonal projection of centres, and of each tile's axes (its frame)."""

        def to_chart(c, a):
            n, u = self.directions(c, a)
            return (c - frame.origin) @ frame.basis.T, _chart_frames(u, np.cross(n, u), frame.basis)

        return to_chart

    def _unproject(self, o, nc, basis, c2, a2, x):
        """Surface points whose projections onto their charts are ``c2``, and directions of chart angles ``a2``.

        Per point: chart origin ``o (m, 3)``, normal ``nc (m, 3)``, axes
        ``basis (m, 2, 3)``, and a start ``x (m, 3)`` near the surface. The
        patch under a chart is a height field (normals within ``chart_angle``),
        so Newton steps along the tangent plane converge in a few iterations
        (each point's own: its answer does not depend on the others mapped
        with it, so a batch gives what one call per point gives);
        the direction is lifted from the chart plane into the tangent plane
        along the chart normal (the inverse of the projection ``to_chart``
        applied), so a tile that does not move keeps its pose exactly.
        """
        scale = 1.0 + np.abs(c2).max(axis=1, initial=0.0)
        p, n = np.empty_like(x), np.empty_like(x)
        todo = np.arange(len(x))
        for _ in range(8):  # a point stops once its own residual vanishes: its answer is its own alone
            p[todo], _, _, n[todo] = self.locate(x[todo])
            r = c2[todo] - np.einsum("ijk,ik->ij", basis[todo], p[todo] - o[todo])
            moving = np.abs(r).max(axis=1) >= 1e-10 * scale[todo]
            todo, r = todo[moving], r[moving]
            if len(todo) == 0:
                break
            x[todo] = p[todo] + _lift(np.einsum("ij,ijk->ik", r, basis[todo]), n[todo], nc[todo])
        n = self.frames(p)[0]
        u2 = np.cos(a2)[:, None] * basis[:, 0] + np.sin(a2)[:, None] * basis[:, 1]
        return p, self.angles_of(p, _unit(_lift(u2, n, nc)))

    def _region_of(self, frame: "ChartFrame", tiles, face_owner):
        """``() ->`` the chart's part of the surface: faces nearest to its tiles (``face_owner()``), projected."""

        def region():
            mine = np.isin(face_owner(), tiles) & self._facing(self.mesh.face_normals @ frame.normal)
            tri = (self.mesh.triangles[mine] - frame.origin) @ frame.basis.T
            return shapely.union_all(shapely.make_valid(shapely.polygons(tri)))

        return region

    def _crossing(self, tp: TangentPolygons) -> np.ndarray:
        """Tiles whose outline crosses a barrier segment projected onto the tile's plane."""
        if self._segment_tree is None or len(tp) == 0:
            return np.empty(0, dtype=int)
        hits = self._segment_tree.query_ball_point(tp.centers, tp.radius + self._segment_reach)
        counts = np.array([len(h) for h in hits], dtype=int)
        if counts.sum() == 0:
            return np.empty(0, dtype=int)
        tile = np.repeat(np.arange(len(tp)), counts)
        seg = self.segments[np.concatenate([np.asarray(h, dtype=int) for h in hits if len(h)])]
        rel = seg - tp.centers[tile][:, None]
        h = np.einsum("ikj,ij->ik", rel, tp.normals[tile])
        near = np.abs(h).min(axis=1) < 0.5 * tp.radius[tile]
        xy = np.stack([np.einsum("ikj,ij->ik", rel, tp.u[tile]), np.einsum("ikj,ij->ik", rel, tp.v[tile])], -1)
        tile, xy = tile[near], xy[near]
        lines = shapely.linestrings(xy.reshape(-1, 2), indices=np.repeat(np.arange(len(xy)), 2))
        crossing = shapely.intersects(tp.outlines[tile], lines)
        return np.unique(tile[crossing])


@dataclass(frozen=True)
class ChartFrame:
    """A tangent chart: the plane through ``origin`` with unit ``normal`` and axes ``basis (2, 3)``.

    ``tree`` indexes the chart positions of its support tiles and ``heights``
    their heights above the plane (start values for the inverse map).
    """

    origin: np.ndarray
    normal: np.ndarray
    basis: np.ndarray
    tree: cKDTree
    heights: np.ndarray


def _chart_frames(u: np.ndarray, v: np.ndarray, basis: np.ndarray) -> np.ndarray:
    """Linear maps ``(m, 2, 2)`` from tile frames (in-plane axes ``u``, ``v``) to a chart of axes ``basis (2, 3)``."""
    return np.stack([u @ basis.T, v @ basis.T], axis=-1)  # columns: u, v projected


def _unit(x: np.ndarray) -> np.ndarray:
    return x / np.maximum(np.linalg.norm(x, axis=-1, keepdims=True), 1e-300)


def _lift(d: np.ndarray, n: np.ndarray, nc: np.ndarray) -> np.ndarray:
    """Vectors ``d (m, 3)`` in chart planes lifted along chart normals ``nc (m, 3)`` into tangent planes ``n (m, 3)``.

    The inverse of the orthogonal projection from a tangent plane to the chart plane.
    """
    return d - (np.einsum("ij,ij->i", d, n) / np.einsum("ij,ij->i", n, nc))[:, None] * nc


def load_surface(path: str | Path, part: int | None = 0, max_edge: float | None = None, **options) -> SurfaceDomain:
    """:class:`SurfaceDomain` of a mesh file (OBJ, PLY, OFF, STL, GLB); ``options`` as the class.

    ``part`` as :func:`~surface.mesh.load_mesh`; ``max_edge`` refines the mesh
    (:func:`~surface.mesh.refined`), as the layout's ``domain`` entry records.
    """
    mesh = load_mesh(path, part)
    return SurfaceDomain(mesh if max_edge is None else refined(mesh, max_edge), name=str(path), **options)
