"""Mesh input, cleaning and point queries (surface/mesh.py)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import trimesh

from mosaic2d.errors import InputError
from surface.mesh import (
    closest_point,
    interpolate,
    load_mesh,
    mesh_report,
    smooth_normals,
)

from .conftest import grid, moebius


def _write(mesh: trimesh.Trimesh, path) -> str:
    data = mesh.export(file_type=path.suffix[1:])
    path.write_bytes(data.encode() if isinstance(data, str) else data)
    return str(path)


def test_gltf_with_its_buffer(tmp_path):
    files = trimesh.creation.icosphere(2).export(file_type="gltf")
    for name, data in files.items():
        (tmp_path / name).write_bytes(data)
    gltf = next(tmp_path.glob("*.gltf"))
    assert len(load_mesh(gltf).faces) == 320


@pytest.mark.parametrize("suffix", ["obj", "ply", "off", "stl", "glb"])
def test_every_format_loads_the_same_surface(tmp_path, suffix):
    box = trimesh.creation.box((1.0, 2.0, 3.0))
    mesh = load_mesh(_write(box, tmp_path / f"box.{suffix}"))
    assert len(mesh.faces) == 12 and len(mesh.vertices) == 8  # STL's split corners are merged
    assert mesh.area == pytest.approx(22.0)
    assert mesh.volume == pytest.approx(6.0)  # consistently wound, facing outward
    assert mesh_report(mesh)["boundary_loops"] == 0


def test_scene_is_concatenated(tmp_path):
    scene = trimesh.Scene([trimesh.creation.box(), trimesh.creation.icosphere(1).apply_translation([3, 0, 0])])
    path = tmp_path / "two.glb"
    path.write_bytes(scene.export(file_type="glb"))
    mesh = load_mesh(path)
    report = mesh_report(mesh)
    assert report["components"] == 2
    assert report["faces"] == 12 + 80


def test_uv_seams_are_merged_and_bad_faces_dropped(tmp_path):
    text = "\n".join([
        "v 0 0 0", "v 1 0 0", "v 1 1 0", "v 0 1 0", "v 1 0 0", "v 1 1 0",  # 5, 6 duplicate 2, 3
        "vt 0 0", "vt 1 0", "vt 1 1",
        "f 1/1 2/2 3/3", "f 1/1 6/3 4/2",  # the second face uses the seam copy of vertex 3
        "f 1 2 3",  # duplicate of the first
        "f 1 2 5",  # degenerate after merging (2 == 5)
    ]) + "\n"
    path = tmp_path / "seam.obj"
    path.write_text(text)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        mesh = load_mesh(path)
    assert len(caught) == 1 and "dropped 2 " in str(caught[0].message)
    report = mesh_report(mesh)
    assert report["faces"] == 2 and report["vertices"] == 4 and report["dropped_faces"] == 2
    assert report["boundary_loops"] == 1
    assert len(trimesh.Trimesh(mesh.vertices, mesh.faces, process=False).outline().entities) == 1


def test_inconsistent_winding_is_fixed(tmp_path):
    box = trimesh.creation.box()
    faces = box.faces.copy()
    faces[::3] = faces[::3, ::-1]
    mesh = load_mesh(_write(trimesh.Trimesh(box.vertices, faces, process=False), tmp_path / "b.ply"))
    assert mesh.is_winding_consistent and mesh.volume > 0


def test_open_mesh_keeps_its_majority_winding(tmp_path):
    sheet = grid(6)
    assert np.all(sheet.face_normals[:, 2] > 0)
    faces = sheet.faces.copy()
    faces[[0, 5, 17]] = faces[[0, 5, 17], ::-1]  # the first face among the flipped few
    mesh = load_mesh(_write(trimesh.Trimesh(sheet.vertices, faces, process=False), tmp_path / "s.ply"))
    assert mesh.is_winding_consistent and np.all(mesh.face_normals[:, 2] > 0)


def test_moebius_loads_and_is_reported(tmp_path):
    mesh = load_mesh(_write(moebius(), tmp_path / "m.obj"))
    report = mesh_report(mesh)
    assert report["orientable"] is False
    assert report["boundary_loops"] == 1 and report["components"] == 1
    n = smooth_normals(mesh, np.arange(len(mesh.faces)), np.full((len(mesh.faces), 3), 1 / 3))
    assert np.allclose(np.linalg.norm(n, axis=1), 1)
    assert np.all(np.einsum("ij,ij->i", n, mesh.face_normals) > 0.5)


def test_nonmanifold_edge_is_counted(tmp_path):
    vertices = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1]]
    faces = [[0, 1, 2], [1, 0, 3], [0, 1, 4]]  # three faces on edge (0, 1)
    path = tmp_path / "fin.obj"
    path.write_text("".join(f"v {x} {y} {z}\n" for x, y, z in vertices)
                    + "".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in faces))
    with pytest.warns(UserWarning, match="1 non-manifold edge"):
        report = mesh_report(load_mesh(path))
    assert report["nonmanifold_edges"] == 1 and report["faces"] == 3
    assert report["components"] == 1 and report["boundary_loops"] >= 1


def test_real_moebius(shared_data):
    path = shared_data / "meshes" / "moebius_strip.obj"
    if not path.is_file():
        pytest.skip("moebius_strip.obj not present")
    assert mesh_report(load_mesh(path))["orientable"] is False


BAD_FILES = {
    "empty.obj": (b"", "no triangle mesh"),
    "garbage.obj": (b"hello\nthis is not a mesh\n", "no triangle mesh"),
    "nan.obj": (b"v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n", "non-finite"),
    "verts.obj": (b"v 0 0 0\nv 1 0 0\nv 0 1 0\n", "no faces"),
    "flat.obj": (b"v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n", "zero total area"),
    "points.xyz": (b"0 0 0\n1 1 1\n", "unknown mesh format"),
    "garbage.glb": (b"not a glb at all", "not a readable GLB"),
    "short.off": (b"OFF\n8 12 0\n0 0 0\n1 0 0\n", "not a readable OFF"),
}


@pytest.mark.parametrize("name", sorted(BAD_FILES))
def test_bad_files(tmp_path, name):
    data, message = BAD_FILES[name]
    path = tmp_path / name
    path.write_bytes(data)
    with pytest.raises(InputError, match=message) as info:
        load_mesh(path)
    assert str(path) in str(info.value) and "\n" not in str(info.value)


@pytest.mark.parametrize("suffix", ["stl", "ply"])
def test_truncated_binary(tmp_path, suffix):
    data = trimesh.creation.icosphere(2).export(file_type=suffix)
    path = tmp_path / f"cut.{suffix}"
    path.write_bytes(data[: len(data) // 3])
    with pytest.raises(InputError, match="not a readable|no triangle mesh"):
        load_mesh(path)


def test_point_cloud_ply(tmp_path):
    path = tmp_path / "cloud.ply"
    path.write_bytes(trimesh.PointCloud(np.random.default_rng(0).random((20, 3))).export(file_type="ply"))
    with pytest.raises(InputError, match="no faces"):
        load_mesh(path)


def test_missing_and_folder(tmp_path):
    with pytest.raises(InputError, match="no such file"):
        load_mesh(tmp_path / "absent.obj")
    with pytest.raises(InputError, match="is a folder"):
        load_mesh(tmp_path)


def _check_closest(mesh, queries):
    closest, face, bary = closest_point(mesh, queries)
    _, distance, _ = trimesh.proximity.closest_point_naive(mesh, queries)
    ours = np.linalg.norm(closest - queries, axis=1)
    np.testing.assert_allclose(ours, distance, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose((mesh.triangles[face] * bary[:, :, None]).sum(axis=1), closest, atol=1e-9)
    assert np.all(bary >= 0) and np.allclose(bary.sum(axis=1), 1)


def test_closest_point_matches_brute_force_synthetic():
    mesh = trimesh.creation.icosphere(3)
    rng = np.random.default_rng(1)
    edge = mesh.edges_unique_length.mean()
    queries = mesh.sample(300, seed=2) + rng.normal(size=(300, 3)) * edge
    _check_closest(mesh, queries)
    # one huge face below a fine grid: the nearest centroids are the grid's, the closest face is
    # often the big one, so the certified second pass is needed
    big = trimesh.Trimesh([[-10, -10, 0], [10, -10, 0], [0, 10, 0]], [[0, 1, 2]], process=False)
    mixed = trimesh.util.concatenate([big, grid(30).apply_translation([-0.5, -0.5, 0.3])])
    _check_closest(mixed, rng.uniform(-3, 3, (300, 3)) * [1, 1, 0.1])


def test_closest_point_matches_brute_force_real(bunny_path):
    mesh = load_mesh(bunny_path)
    rng = np.random.default_rng(3)
    edge = mesh.edges_unique_length.mean()
    _check_closest(mesh, mesh.sample(80, seed=4) + rng.normal(size=(80, 3)) * edge)


def test_interpolate_reproduces_linear_fields():
    mesh = trimesh.creation.icosphere(2)
    points, face, bary = closest_point(mesh, mesh.sample(50, seed=0))
    linear = mesh.vertices @ [1.0, -2.0, 0.5] + 3
    np.testing.assert_allclose(interpolate(mesh, linear, face, bary), points @ [1.0, -2.0, 0.5] + 3)
    np.testing.assert_allclose(interpolate(mesh, mesh.vertices, face, bary), points, atol=1e-12)


def test_smooth_normals_on_sphere():
    mesh = trimesh.creation.icosphere(4)
    points, face, bary = closest_point(mesh, mesh.sample(100, seed=0))
    normals = smooth_normals(mesh, face, bary)
    radial = points / np.linalg.norm(points, axis=1, keepdims=True)
    assert np.all(np.einsum("ij,ij->i", normals, radial) > 0.9999)
