"""Principal curvatures (surface/curvature.py)."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from surface.curvature import principal_curvature
from surface.mesh import load_mesh
from surface.sizing import density, desired_tile_size

from .conftest import cylinder, grid, moebius

METHODS = ["auto", "igl", "quadric"]


@pytest.mark.parametrize("method", METHODS)
def test_sphere(method):
    r = 2.0
    kmax, kmin, dmax, dmin = principal_curvature(trimesh.creation.icosphere(4, radius=r), method=method)
    assert np.all(kmax >= kmin)
    np.testing.assert_allclose(kmax, 1 / r, rtol=0.04)  # positive: outward normals, convex
    np.testing.assert_allclose(kmin, 1 / r, rtol=0.04)


@pytest.mark.parametrize("method", METHODS)
def test_cylinder_values_and_directions(method):
    r = 0.5
    mesh = cylinder(radius=r)
    kmax, kmin, dmax, dmin = principal_curvature(mesh, method=method)
    np.testing.assert_allclose(kmax, 1 / r, rtol=0.03)
    np.testing.assert_allclose(kmin, 0, atol=0.02 / r)
    axis = np.array([0, 0, 1.0])
    assert np.all(np.abs(dmax @ axis) < 0.02)  # max curvature goes round the cylinder
    assert np.all(np.abs(dmin @ axis) > 0.999)  # min curvature along its axis
    radial = mesh.vertices * [1, 1, 0] / r
    assert np.all(np.abs(np.einsum("ij,ij->i", dmax, radial)) < 0.02)  # tangent
    np.testing.assert_allclose(np.linalg.norm(dmax, axis=1), 1)
    np.testing.assert_allclose(np.einsum("ij,ij->i", dmax, dmin), 0, atol=1e-6)


def test_sign_follows_the_normal():
    mesh = trimesh.creation.icosphere(3)
    inward = trimesh.Trimesh(mesh.vertices, mesh.faces[:, ::-1], process=False)
    for method in ("igl", "quadric"):
        kmax, kmin, _, _ = principal_curvature(inward, method=method)
        assert np.all(kmax < 0) and np.all(kmax >= kmin)


def test_flat_and_tiny_meshes():
    kmax, kmin, _, _ = principal_curvature(grid(8))
    assert np.allclose(kmax, 0, atol=1e-9) and np.allclose(kmin, 0, atol=1e-9)
    triangle = trimesh.Trimesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], process=False)
    out = principal_curvature(triangle)
    assert all(np.all(np.isfinite(a)) for a in out) and out[0].shape == (3,)


def test_nonorientable_uses_the_quadric_fit():
    mesh = moebius(120, 8)  # libigl's normals flip across the seam and give spikes there
    kmax, kmin, _, _ = principal_curvature(mesh)
    np.testing.assert_array_equal(kmax, principal_curvature(mesh, method="quadric")[0])
    magnitude = np.maximum(np.abs(kmax), np.abs(kmin))
    assert np.all(np.isfinite(magnitude)) and magnitude.max() < 5


def test_real_bunny_methods_agree(bunny_path):
    mesh = load_mesh(bunny_path)
    a = principal_curvature(mesh, method="igl")
    b = principal_curvature(mesh, method="quadric")
    ma, mb = (np.maximum(np.abs(k[0]), np.abs(k[1])) for k in (a, b))
    assert np.corrcoef(ma, mb)[0, 1] > 0.7


# desired tile size (surface/sizing.py)


@pytest.mark.parametrize("radius", [0.01, 1.0, 300.0])
def test_dts_on_spheres_is_scale_free(radius):
    dts = desired_tile_size(trimesh.creation.icosphere(4, radius=radius))
    np.testing.assert_allclose(dts, (np.sqrt(4 * np.pi) + 1) ** -0.6, rtol=0.02)


def test_dts_plane_and_given_curvature():
    mesh = grid(10, size=7.0)
    np.testing.assert_allclose(desired_tile_size(mesh), 1.0, atol=1e-9)
    kappa = np.linspace(-3, 3, len(mesh.vertices))  # signs do not matter
    dts = desired_tile_size(mesh, kappa, smooth=0)
    np.testing.assert_allclose(dts, (np.abs(kappa) * 7.0 + 1) ** -0.6)
    with pytest.raises(ValueError, match="one value per vertex"):
        desired_tile_size(mesh, kappa[:-1])


def test_dts_smaller_where_curvier():
    small = trimesh.creation.icosphere(4, radius=0.5)
    big = trimesh.creation.icosphere(4, radius=2.0).apply_translation([5, 0, 0])
    mesh = trimesh.util.concatenate([small, big])
    dts = desired_tile_size(mesh)
    on_small = np.arange(len(mesh.vertices)) < len(small.vertices)
    kappa_small, kappa_big = (1 / r * np.sqrt(mesh.area) for r in (0.5, 2.0))
    np.testing.assert_allclose(dts[on_small], (kappa_small + 1) ** -0.6, rtol=0.03)
    np.testing.assert_allclose(dts[~on_small], (kappa_big + 1) ** -0.6, rtol=0.03)


def test_density():
    np.testing.assert_allclose(density([1.0, 0.5, 0.25]), [1.0, 4.0, 16.0])
    with pytest.raises(ValueError):
        density([1.0, 0.0])
