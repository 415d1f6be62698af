"""The engine on surfaces (surface/domain.py): charts, the way back onto the mesh, packed layouts, the check.

Every packed layout is checked here from its polygons alone, with trimesh and
shapely, not with :meth:`SurfaceDomain.conflicts` or :meth:`SurfaceDomain.check`.
"""

from __future__ import annotations

import json
from functools import lru_cache

import numpy as np
import pytest
import shapely
import trimesh
from shapely.geometry import box

from mosaic2d.engine.combinatorics import tile_adjacency
from mosaic2d.engine.pipeline import Engine, EngineParams, pack
from mosaic2d.engine.placement import TileState, initial_state
from mosaic2d.invariants import validate
from mosaic2d.io.layout_file import dumps_layout, layout_from_dict, layout_to_dict
from mosaic2d.plane import load_domain
from mosaic2d.tilesets import convex
from surface.domain import SurfaceDomain, load_surface

from .conftest import grid

TILES = convex(5, seed=1)
#: A short Algorithm 2: three barrier phases of two iterations, no shrink-and-regrow cycles.
RELAX = dict(stages="relax", iterations=2, barriers=(0.5, 0.8, 1.0), relax_cycles=0)
#: All of Algorithm 1, each stage once and short.
FULL = dict(iterations=1, barriers=(0.5, 1.0), relax_cycles=0, relax_barriers=(1.0,), relax_iterations=1,
            permute_rounds=1, replace_rounds=1)


def hemisphere() -> trimesh.Trimesh:
    """The upper half of a unit icosphere, cut exactly at z = 0 (one boundary loop on the equator)."""
    return trimesh.intersections.slice_mesh_plane(trimesh.creation.icosphere(3), [0, 0, 1], [0, 0, 0])


MESHES = {
    "sphere": lambda: trimesh.creation.icosphere(3),
    "capsule": lambda: trimesh.creation.capsule(height=1.0, radius=0.5, count=[16, 16]),
    "grid": lambda: grid(12, hole=0.3),  # open: outer square and a square hole
    "hemisphere": hemisphere,
}


def packed(name: str, full: bool = False):
    """``(domain, layout)`` of 40 convex tiles packed on ``MESHES[name]`` (memoised: runs are shared by tests)."""
    return _packed(name, bool(full))


@lru_cache(maxsize=None)
def _packed(name: str, full: bool):
    domain = SurfaceDomain(MESHES[name](), name=name)
    return domain, pack(domain, TILES, n=40, seed=3, **(FULL if full else RELAX))


RUNS = [("sphere", False), ("capsule", False), ("grid", False), ("hemisphere", False), ("sphere", True), ("grid", True)]
RUN_IDS = [f"{name}-{'full' if full else 'relax'}" for name, full in RUNS]


# -- independent geometry of a layout ----------------------------------------------


def _frame(normal: np.ndarray) -> np.ndarray:
    """Two unit axes ``(2, 3)`` orthogonal to ``normal`` and to each other."""
    a = np.array([1.0, 0, 0]) if abs(normal[0]) < 0.9 else np.array([0, 1.0, 0])
    e1 = np.cross(normal, a)
    e1 /= np.linalg.norm(e1)
    return np.stack([e1, np.cross(normal, e1)])


def _tiles(layout):
    rings = [np.asarray(t.polygon, dtype=float) for t in layout.tiles]
    centers = np.array([t.center for t in layout.tiles], dtype=float)
    normals = np.array([t.normal for t in layout.tiles], dtype=float)
    return rings, centers, normals / np.linalg.norm(normals, axis=1, keepdims=True)


def overlapping_pairs(layout, rel: float = 1e-6) -> list[tuple[int, int, float]]:
    """Pairs of tiles whose outlines, projected onto the plane of the pair's mean normal, overlap.

    ``(i, j, area / smaller tile area)`` for every overlap above ``rel``.
    """
    rings, centers, normals = _tiles(layout)
    radius = np.array([np.linalg.norm(r - c, axis=1).max() for r, c in zip(rings, centers)])
    out = []
    for i in range(len(rings)):
        for j in range(i + 1, len(rings)):
            if np.linalg.norm(centers[i] - centers[j]) >= radius[i] + radius[j]:
                continue
            m = normals[i] + np.sign(normals[i] @ normals[j]) * normals[j]
            if np.linalg.norm(m) < 1e-6:
                continue  # back to back (two sides of a thin part)
            axes = _frame(m / np.linalg.norm(m))
            a, b = shapely.Polygon(rings[i] @ axes.T), shapely.Polygon(rings[j] @ axes.T)
            share = a.intersection(b).area / min(a.area, b.area)
            if share > rel:
                out.append((i, j, share))
    return out


def footprint_overlap(name: str, layout, samples: int = 20000) -> float:
    """Largest share of a tile's footprint that another tile's footprint also covers, from surface samples.

    The footprint of a tile is its projection onto the surface (section 3): a
    surface point belongs to it when the surface normal line through the point
    meets the tile (analytic normals of ``MESHES[name]``).
    """
    points, _ = trimesh.sample.sample_surface(layout.domain.mesh, samples, seed=0)
    normal = true_normal(name, points)
    rings, centers, normals = _tiles(layout)
    inside = np.zeros((len(rings), len(points)), dtype=bool)
    for k, (ring, c, n) in enumerate(zip(rings, centers, normals)):
        radius = np.linalg.norm(ring - c, axis=1).max()
        cos = normal @ n
        t = ((c - points) @ n) / np.where(cos > 0.2, cos, np.inf)  # along the normal line to the tile's plane
        x = points + t[:, None] * normal
        near = (cos > 0.2) & (np.abs(t) < 0.5 * radius) & (np.linalg.norm(x - c, axis=1) <= radius)
        axes = _frame(n)
        xy = (x[near] - c) @ axes.T
        inside[k, near] = shapely.contains_xy(shapely.Polygon((ring - c) @ axes.T), xy[:, 0], xy[:, 1])
    double = inside.sum(axis=0) > 1
    return float(max((inside[k] & double).sum() / max(inside[k].sum(), 1) for k in range(len(rings))))


def true_normal(name: str, points: np.ndarray) -> np.ndarray:
    """The smooth surface's unit normal at ``points`` on ``MESHES[name]`` (analytic)."""
    p = np.asarray(points, dtype=float)
    if name == "grid":
        return np.tile([0.0, 0.0, 1.0], (len(p), 1))
    if name == "capsule":  # a cylinder of radius 0.5 over z in [-0.5, 0.5] between two half spheres
        p = p - np.c_[np.zeros((len(p), 2)), np.clip(p[:, 2], -0.5, 0.5)]
    return p / np.linalg.norm(p, axis=1, keepdims=True)


def surface_distance(mesh: trimesh.Trimesh, points: np.ndarray) -> np.ndarray:
    """Distance of each point to the mesh (brute force with trimesh, not surface/)."""
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    distance, face = np.empty(len(points)), np.empty(len(points), dtype=int)
    for k, p in enumerate(points):  # brute force over every face
        q = trimesh.triangles.closest_point(mesh.triangles, np.tile(p, (len(mesh.faces), 1)))
        d = np.linalg.norm(q - p, axis=1)
        face[k] = np.argmin(d)
        distance[k] = d[face[k]]
    return distance


def _angle_diff(a, b):
    return np.abs((np.asarray(a) - np.asarray(b) + np.pi) % (2 * np.pi) - np.pi)


# -- charts -------------------------------------------------------------------------


def _charts(domain, n=60, seed=0):
    rng = np.random.default_rng(seed)
    centers = domain.initial_positions(n, rng)
    angles = rng.uniform(-np.pi, np.pi, len(centers))
    return centers, angles, domain.charts(centers, angles, spacing=0.05)


@pytest.mark.parametrize("name", ["sphere", "capsule", "hemisphere"])
def test_charts_are_orthonormal_tangent_and_cover_every_tile(name):
    domain = SurfaceDomain(MESHES[name](), chart_tiles=12)  # several charts even for 60 tiles
    centers, angles, charts = _charts(domain)
    assert len(charts) > 2
    owned = np.concatenate([c.tiles for c in charts])
    np.testing.assert_array_equal(np.sort(owned), np.arange(len(centers)))  # every tile in exactly one chart
    normals, u = domain.directions(centers, angles)
    assert np.all(np.einsum("ij,ij->i", normals, true_normal(name, centers)) > np.cos(np.radians(5)))  # tangent
    np.testing.assert_allclose(np.einsum("ij,ij->i", normals, u), 0, atol=1e-12)
    for chart in charts:
        f = chart.frame
        axes = np.vstack([f.basis, f.normal])
        np.testing.assert_allclose(axes @ axes.T, np.eye(3), atol=1e-12)  # orthonormal, normal orthogonal to the plane
        assert set(chart.tiles) <= set(chart.support)
        cos = normals[chart.tiles] @ f.normal
        assert cos.min() >= np.cos(np.radians(domain.chart_angle)) - 1e-9  # the chart is tangent to its tiles
        c2, frames = chart.to_chart(centers[chart.support], angles[chart.support])
        np.testing.assert_allclose(c2, (centers[chart.support] - f.origin) @ f.basis.T, atol=1e-12)
        # the tile plane -> chart map is the orthogonal projection: singular values 1 and cos(normal, chart normal)
        s = np.linalg.svd(frames, compute_uv=False)
        cos_support = np.abs(normals[chart.support] @ f.normal)
        np.testing.assert_allclose(s[:, 0], 1.0, atol=1e-9)
        np.testing.assert_allclose(s[:, 1], cos_support, atol=1e-9)
        facing = normals[chart.support] @ f.normal > 0
        assert np.all(np.linalg.det(frames[facing]) > 0)  # orientation kept
        np.testing.assert_allclose(frames[:, :, 0], u[chart.support] @ f.basis.T, atol=1e-12)


def test_unmoved_tiles_map_back_to_their_exact_pose():
    domain = SurfaceDomain(MESHES["capsule"](), chart_tiles=12)
    centers, angles, charts = _charts(domain)
    c2, a2 = [], []
    for chart in charts:
        c, frames = chart.to_chart(centers[chart.tiles], angles[chart.tiles])
        c2.append(c)
        a2.append(np.arctan2(frames[:, 1, 0], frames[:, 0, 0]))  # as the engine reads a chart angle
    for chart, (c, a) in zip(charts, domain.from_charts(charts, c2, a2)):
        np.testing.assert_allclose(c, centers[chart.tiles], atol=1e-9)
        assert _angle_diff(a, angles[chart.tiles]).max() < 1e-9


@pytest.mark.parametrize("name", ["sphere", "capsule"])
def test_moved_centres_lie_on_the_surface_with_its_normal(name):
    domain = SurfaceDomain(trimesh.creation.icosphere(4) if name == "sphere" else MESHES[name](), chart_tiles=12)
    centers, angles, charts = _charts(domain)
    rng = np.random.default_rng(1)
    step = 0.2 * np.sqrt(domain.area / len(centers))
    c2, a2, moves = [], [], []
    for chart in charts:
        c, frames = chart.to_chart(centers[chart.tiles], angles[chart.tiles])
        moves.append(rng.uniform(-step, step, c.shape))
        c2.append(c + moves[-1])
        a2.append(np.arctan2(frames[:, 1, 0], frames[:, 0, 0]) + rng.uniform(-0.5, 0.5, len(c)))
    for chart, c, a, d, (p, angle) in zip(charts, c2, a2, moves, domain.from_charts(charts, c2, a2)):
        f = chart.frame
        assert surface_distance(domain.mesh, p).max() < 1e-9 * step  # on the surface
        np.testing.assert_allclose((p - f.origin) @ f.basis.T, c, atol=1e-6 * step)  # where the chart put it
        # really moved: at least as far as in the chart (the projection does not lengthen a displacement)
        assert np.all(np.linalg.norm(p - centers[chart.tiles], axis=1) >= (1 - 1e-6) * np.linalg.norm(d, axis=1))
        n, u = domain.directions(p, angle)
        assert np.all(np.einsum("ij,ij->i", n, true_normal(name, p)) > np.cos(np.radians(5)))
        np.testing.assert_allclose(np.einsum("ij,ij->i", n, u), 0, atol=1e-9)  # direction in the new tangent plane
        seen = u @ f.basis.T  # the direction, seen in the chart, is the chart angle
        assert _angle_diff(np.arctan2(seen[:, 1], seen[:, 0]), a).max() < 1e-9


# -- packed layouts -------------------------------------------------------------------


@pytest.mark.parametrize("name, full", RUNS, ids=RUN_IDS)
def test_packed_tiles_are_disjoint_planar_tangent_and_on_the_surface(name, full):
    domain, layout = packed(name, full)
    assert len(layout) >= 40 and layout.coverage > (0.6 if full else 0.5)
    assert overlapping_pairs(layout) == []
    assert footprint_overlap(name, layout) < 0.002
    rings, centers, normals = _tiles(layout)
    radius = np.array([np.linalg.norm(r - c, axis=1).max() for r, c in zip(rings, centers)])
    flat = np.array([np.abs((r - c) @ n).max() for r, c, n in zip(rings, centers, normals)])
    assert np.all(flat < 1e-9 * radius)
    assert all(shapely.Polygon(r @ _frame(n).T).is_valid for r, n in zip(rings, normals))
    assert np.all(surface_distance(domain.mesh, centers) < 1e-9 * radius)
    assert np.all(np.einsum("ij,ij->i", normals, true_normal(name, centers)) > np.cos(np.radians(5)))
    area = sum(shapely.Polygon(r @ _frame(n).T).area for r, n in zip(rings, normals))
    assert layout.coverage == pytest.approx(area / domain.mesh.area, rel=1e-9)
    assert domain.check(layout).ok


def test_tiles_stay_inside_an_open_grid_with_a_hole():
    _, layout = packed("grid")
    square = box(0, 0, 1, 1).difference(box(0.35, 0.35, 0.65, 0.65))  # grid(12, hole=0.3): cells of 1/12
    rings, _, _ = _tiles(layout)
    assert all(np.abs(r[:, 2]).max() < 1e-12 for r in rings)
    gaps = [square.exterior.distance(shapely.Point(c)) for c in np.array([t.center for t in layout.tiles])[:, :2]]
    assert min(gaps) < 0.1  # tiles do reach the boundary
    assert all(square.buffer(1e-9).covers(shapely.Polygon(r[:, :2])) for r in rings)


def test_tiles_stay_inside_a_hemisphere():
    _, layout = packed("hemisphere")
    rings, centers, _ = _tiles(layout)
    # the sphere's closest-point projection is radial, so a tile's footprint stays above the equator iff it does
    assert min(r[:, 2].min() for r in rings) > -1e-9
    assert centers[:, 2].min() < 0.25  # tiles do reach the boundary


def test_same_seed_same_layout():
    _, a = packed("sphere")
    domain = SurfaceDomain(MESHES["sphere"](), name="sphere")
    b = pack(domain, TILES, n=40, seed=3, **RELAX)

    def doc(layout):
        d = json.loads(dumps_layout(layout))
        for key in ("seconds", "timing"):
            d["stats"].pop(key)
        return d

    assert doc(a) == doc(b)
    c = pack(domain, TILES, n=40, seed=4, **RELAX)
    assert doc(c)["tiles"] != doc(a)["tiles"]


@pytest.mark.parametrize("name", ["capsule", "hemisphere"])
def test_full_algorithm_on_more_surfaces(name):
    """Curved charts give float32 Delaunay slivers; the full algorithm (hole regions included) still runs clean."""
    _, layout = packed(name, full=True)
    assert overlapping_pairs(layout) == []


def test_flat_square_mesh_matches_the_plane():
    """A 20 x 20 square as a 10 x 10 grid mesh packs as the planar square does (same n and seeds, relax only).

    Measured over seeds 0-4 (n = 100, these tiles): plane 70.2%, mesh 71.2% with this short run;
    72.6% and 73.6% with iterations=3, relax_cycles=1; 74.1% and 75.0% with the default relax stage.
    """
    params = dict(n=100, stages="relax", iterations=2, relax_cycles=0)
    mesh = grid(10, size=20.0)
    plane = [pack(load_domain("square"), TILES, seed=s, **params).coverage for s in range(3)]
    surface = [pack(SurfaceDomain(mesh), TILES, seed=s, **params).coverage for s in range(3)]
    print(f"flat square coverage: plane {np.round(plane, 4)}, surface {np.round(surface, 4)}")
    assert abs(np.mean(surface) - np.mean(plane)) < 0.03


# -- the check of crafted surface layouts ---------------------------------------------------


def _state(centers, angles=None, scale=0.12, shape=None) -> TileState:
    centers = np.asarray(centers, dtype=float)
    k = len(centers)
    return TileState(np.arange(k) % len(TILES) if shape is None else np.asarray(shape), centers,
                     np.linspace(0, 2, k) if angles is None else np.asarray(angles, dtype=float), np.full(k, scale))


def _doc(domain, state) -> dict:
    return layout_to_dict(state.to_layout(domain, TILES, method="hu2016", seed=0, stats={}))


def _nine(z=0.0):
    return [(x, y, z) for y in (0.25, 0.5, 0.75) for x in (0.25, 0.5, 0.75)]


@pytest.fixture
def flat(tmp_path):
    """A unit square grid mesh on disk and its domain."""
    path = tmp_path / "flat.obj"
    path.write_text(trimesh.exchange.obj.export_obj(grid(12)))
    return load_surface(path)


def _check(domain, doc):
    return domain.check(layout_from_dict(json.loads(json.dumps(doc)), "crafted"))


def test_crafted_valid_layout_passes(flat):
    report = _check(flat, _doc(flat, _state(_nine())))
    assert report.ok, report.problems()


def test_crafted_overlap_is_caught(flat):
    centers = _nine()
    centers[1] = (0.3, 0.25, 0.0)  # 0.05 from tile 0, tiles about 0.12 across
    report = _check(flat, _doc(flat, _state(centers)))
    assert report.overlaps.tolist() == [[0, 1]] and len(report.outside) == 0


def _move(tile: dict, offset) -> dict:
    tile["polygon3d"] = (np.asarray(tile["polygon3d"]) + offset).tolist()
    tile["center"] = (np.asarray(tile["center"]) + offset).tolist()
    return tile


def test_crafted_tile_off_the_surface_is_caught(flat):
    doc = _doc(flat, _state(_nine()))
    _move(doc["tiles"][4], (0, 0, 0.01))  # lifted along its normal: planar, tangent, consistent, off the mesh
    report = _check(flat, doc)
    assert report.outside.tolist() == [4] and len(report.overlaps) == 0 and len(report.invalid) == 0


def test_crafted_non_planar_tile_is_caught(flat):
    doc = _doc(flat, _state(_nine()))
    doc["tiles"][4]["polygon3d"][0][2] += 0.003
    assert _check(flat, doc).invalid.tolist() == [4]


@pytest.mark.parametrize("field, change", [("angle", 0.2), ("scale", 1.05)])
def test_crafted_pose_mismatch_is_caught(flat, field, change):
    doc = _doc(flat, _state(_nine(), shape=np.zeros(9, dtype=int)))
    tile = doc["tiles"][4]
    tile[field] = tile[field] + change if field == "angle" else tile[field] * change
    report = _check(flat, doc)
    assert report.mismatched.tolist() == [4] and len(report.outside) == 0


def test_crafted_tile_across_the_open_boundary_is_caught(flat):
    centers = _nine()
    centers[3] = (0.03, 0.5, 0.0)  # centre on the mesh, outline past x = 0
    doc = _doc(flat, _state(centers))
    assert min(p[0] for p in doc["tiles"][3]["polygon3d"]) < -0.01
    report = _check(flat, doc)
    assert report.outside.tolist() == [3] and len(report.overlaps) == 0


def test_crafted_tile_across_a_sharp_feature_is_caught(tmp_path):
    cube = trimesh.creation.box((1.0, 1.0, 1.0)).subdivide().subdivide()
    path = tmp_path / "cube.obj"
    path.write_text(trimesh.exchange.obj.export_obj(cube))
    domain = load_surface(path)  # every cube edge is a 90-degree feature
    assert len(domain.segments) > 0
    centers = [(0.0, 0.0, 0.5), (0.46, 0.0, 0.5), (0.0, -0.3, 0.5)]  # the second pokes over the edge x = 0.5
    report = _check(domain, _doc(domain, _state(centers)))
    assert report.outside.tolist() == [1] and len(report.overlaps) == 0
    assert report.mismatched.tolist() == [] and report.invalid.tolist() == []


def _on_disk(tmp_path, mesh, **options):
    path = tmp_path / "crafted.obj"
    path.write_text(trimesh.exchange.obj.export_obj(mesh))
    return load_surface(path, **options)


def test_crafted_tiles_crossing_on_a_crease_are_caught(tmp_path):
    """A roof whose faces' normals are 75 degrees apart (not a barrier at feature_angle 80): two tiles 0.04 from
    the ridge, each reaching over it, cut through each other along it."""
    beta = np.radians(37.5)
    ridge = trimesh.Trimesh([(0, -1, 0), (0, 1, 0), (-np.cos(beta), 1, -np.sin(beta)), (-np.cos(beta), -1, -np.sin(beta)),
                             (np.cos(beta), 1, -np.sin(beta)), (np.cos(beta), -1, -np.sin(beta))],
                            [(0, 1, 2), (0, 2, 3), (0, 4, 1), (0, 5, 4)], process=False).subdivide().subdivide()
    domain = _on_disk(tmp_path, ridge, feature_angle=80.0)
    assert not (np.abs(domain.segments[..., [0, 2]]) < 1e-9).all(axis=(1, 2)).any()  # the ridge is no barrier
    side = 0.04 * np.array([np.cos(beta), 0, -np.sin(beta)])
    report = _check(domain, _doc(domain, _state([side * [-1, 1, 1], side], scale=0.12)))
    assert report.overlaps.tolist() == [[0, 1]] and len(report.outside) == 0


def test_crafted_tiles_across_a_thin_fold_are_caught(tmp_path):
    """A sheet folded back on itself 0.005 apart: tiles on the two sides, normals facing apart, within their slabs."""
    low = grid(8)
    high = grid(8)
    high.vertices[:, 2] = 0.005
    high.faces = high.faces[:, ::-1]
    fold = trimesh.util.concatenate([low.copy(), high])
    fold.faces = fold.faces[:, ::-1] if fold.face_normals[0, 2] > 0 else fold.faces  # the lower sheet faces down
    domain = _on_disk(tmp_path, fold)
    report = _check(domain, _doc(domain, _state([(0.5, 0.5, 0.0), (0.52, 0.5, 0.005)], scale=0.12)))
    normals = [t["normal"][2] for t in _doc(domain, _state([(0.5, 0.5, 0.0), (0.52, 0.5, 0.005)]))["tiles"]]
    assert normals[0] * normals[1] < 0  # facing apart
    assert report.overlaps.tolist() == [[0, 1]]


def test_principal_orientation_fixes_every_tile_to_the_curvature_field():
    """``orient="principal"`` (section 7.1): on a torus every tile's axis runs along a meridian or a parallel."""
    mesh = trimesh.creation.torus(major_radius=3.0, minor_radius=1.0, major_sections=48, minor_sections=24)
    domain = SurfaceDomain(mesh, orient="principal")
    layout = pack(domain, TILES, n=60, seed=1, stages="relax", iterations=2, relax_cycles=0)
    validate(layout)
    centers = np.array([t.center for t in layout.tiles])
    angles = np.array([t.angle for t in layout.tiles])
    np.testing.assert_allclose(angles, domain.fixed_angles(centers), atol=1e-9)  # the field, nothing else
    _, u = domain.directions(centers, angles)
    parallel = np.c_[-centers[:, 1], centers[:, 0], np.zeros(len(centers))]
    parallel /= np.linalg.norm(parallel, axis=1, keepdims=True)
    off = np.degrees(np.arccos(np.minimum(1.0, np.abs(np.einsum("ij,ij->i", u, parallel)))))
    quarter = np.minimum(off, 90.0 - off)  # 4-fold: along a parallel or a meridian
    assert np.median(quarter) < 1.5 and quarter.max() < 6.0  # principal directions of a triangulation: ~2 deg off
    assert json.loads(dumps_layout(layout))["domain"]["orient"] == "principal"  # recorded, and read back by check


def test_the_permutation_graph_spans_charts_and_joins_only_neighbours():
    """Tile permutation's adjacency (``combinatorics.tile_adjacency``) runs over every chart of a surface.

    Pairs join tiles owned by different charts (so a colour class, and an
    assignment, is not confined to one chart), and only tiles near each other:
    no edge between two charts laid side by side in the joint triangulation.
    """
    domain = SurfaceDomain(MESHES["sphere"](), chart_tiles=12)
    n = 60
    engine = Engine(domain, TILES, n, EngineParams())
    state = initial_state(domain, TILES, n, np.random.default_rng(0), shrink=0.5)
    parts = engine.partitions(state)
    assert len(parts) > 2
    chart_of = np.empty(n, dtype=int)
    for c, part in enumerate(parts):
        chart_of[part.chart.tiles] = c
    pairs = tile_adjacency(parts)
    assert np.any(chart_of[pairs[:, 0]] != chart_of[pairs[:, 1]])
    np.testing.assert_array_equal(np.unique(pairs), np.arange(n))  # every tile has a neighbour
    spacing = np.sqrt(domain.area / n)
    assert np.linalg.norm(state.centers[pairs[:, 0]] - state.centers[pairs[:, 1]], axis=1).max() < 3 * spacing


def test_each_chart_triangulates_its_own_tiles_and_the_neighbour_samples_near_them():
    """The samples of a chart's partition, all charts computed at once: every sample of its own tiles, and those of
    its support within ``NEAR_OWN`` desired sizes of the outline radius of one of the three own tiles nearest to it."""
    from mosaic2d.engine.pipeline import NEAR_OWN

    domain = SurfaceDomain(MESHES["sphere"](), chart_tiles=12)
    n = 60
    engine = Engine(domain, TILES, n, EngineParams())
    state = initial_state(domain, TILES, n, np.random.default_rng(0), shrink=0.5)
    parts = engine.partitions(state)
    desired = engine.desired(state)
    assert len(parts) > 2
    trimmed = 0
    for part in parts:
        local, owner = part.outline  # every sample of the support, before trimming
        xy = local + part.c2[owner]
        radius = np.array([np.hypot(*local[owner == i].T).max() for i in range(len(part.chart.support))])
        own = part.c2[part.pos]
        d = np.linalg.norm(xy[:, None] - own[None], axis=2)
        nearest = np.argsort(d, axis=1, kind="stable")[:, :3]
        reach = radius[part.pos] + NEAR_OWN * desired[part.chart.tiles]
        keep = np.isin(owner, part.pos) | (np.take_along_axis(d, nearest, axis=1) <= reach[nearest]).any(axis=1)
        np.testing.assert_array_equal(part.local, local[keep])
        np.testing.assert_array_equal(part.owner, owner[keep])
        trimmed += int((~keep).sum())
    assert trimmed > 0  # some neighbour samples lie too far to bound an own cell


@pytest.mark.parametrize("kind", ["plane", "hemisphere"])
def test_conflicts_among_some_tiles_gives_the_full_verdicts_on_them(kind):
    """``Domain.conflicts(polygons, among)`` tests only pairs with a tile of ``among`` (growth, verification),
    and its verdicts are exactly those of the full test restricted to such pairs."""
    domain = load_domain("rect:4x4") if kind == "plane" else SurfaceDomain(hemisphere())
    tiles = convex(8, seed=2)
    rng = np.random.default_rng(3)
    state = initial_state(domain, tiles, 40, rng, shrink=1.0)
    state = state.with_(scales=2.5 * state.scales)  # grown into each other and over the boundary
    polygons = state.polygons(domain, tiles)
    pairs, outside = domain.conflicts(polygons)
    among = rng.random(len(state)) < 0.3
    some_pairs, some_outside = domain.conflicts(polygons, among)
    expected = {tuple(p) for p in pairs if among[p].any()}
    assert len(expected) > 3 and {tuple(p) for p in some_pairs} == expected
    assert len(outside) > 0 and set(some_outside) == set(np.flatnonzero(among)) & set(outside)
