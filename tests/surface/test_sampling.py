"""Initial blue-noise points on a surface (surface/sampling.py, paper 5.1)."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from surface.mesh import closest_point
from surface.sampling import initial_points, random_surface_points, spacing_quality

from .conftest import grid


def test_exactly_n_points_on_the_surface():
    mesh = trimesh.creation.icosphere(3)
    points, face, bary = initial_points(mesh, 300, rng=1)
    assert points.shape == (300, 3) and face.shape == (300,) and bary.shape == (300, 3)
    np.testing.assert_allclose(np.einsum("ij,ijk->ik", bary, mesh.triangles[face]), points, atol=1e-12)
    closest, _, _ = closest_point(mesh, points)
    np.testing.assert_allclose(closest, points, atol=1e-9)
    assert np.all(bary >= 0) and np.allclose(bary.sum(axis=1), 1)
    assert len(np.unique(points.round(9), axis=0)) == 300


def test_blue_noise_quality_beats_random():
    mesh = trimesh.creation.icosphere(4)
    n = 500
    points, face, bary = initial_points(mesh, n, rng=2)
    ours = spacing_quality(mesh, points, face, bary)
    rng = np.random.default_rng(2)
    f, b = random_surface_points(mesh, n, rng)
    random = spacing_quality(mesh, np.einsum("ij,ijk->ik", b, mesh.triangles[f]), f, b)
    assert ours["min"] > 0.5 and ours["p5"] > 0.65 and 0.8 < ours["median"] < 1.2
    assert random["p5"] < 0.3  # uniform random points clump


def test_density_is_followed():
    mesh = grid(30, size=2.0)
    density = np.where(mesh.vertices[:, 0] > 1.0, 4.0, 1.0)
    # many iterations, so the result reflects the relaxation and not the (density-drawn) start
    points, face, bary = initial_points(mesh, 400, density, rng=3, iterations=100)
    area = mesh.area_faces
    rho = density[mesh.faces].mean(axis=1)
    right = mesh.triangles_center[:, 0] > 1.0
    expected = (area * rho)[right].sum() / (area * rho).sum()
    assert abs((points[:, 0] > 1.0).mean() - expected) < 0.025  # the sqrt law would give 0.66
    quality = spacing_quality(mesh, points, face, bary, density)
    assert quality["p5"] > 0.6


def test_random_surface_points_follow_a_linear_density():
    mesh = grid(4)
    density = 1.0 + 9.0 * mesh.vertices[:, 0]  # linear in x: 1 at x=0 to 10 at x=1
    face, bary = random_surface_points(mesh, 40000, np.random.default_rng(4), density)
    x = np.einsum("ij,ijk->ik", bary, mesh.triangles[face])[:, 0]
    # the density p(x) is proportional to 1 + 9x: mean x = (1/2 + 3) / (1 + 9/2)
    assert abs(x.mean() - 3.5 / 5.5) < 0.005


def test_deterministic_given_the_rng():
    mesh = trimesh.creation.icosphere(2)
    a = initial_points(mesh, 50, rng=7)
    b = initial_points(mesh, 50, rng=np.random.default_rng(7))
    c = initial_points(mesh, 50, rng=8)
    np.testing.assert_array_equal(a[0], b[0])
    assert not np.allclose(a[0], c[0])


def test_bad_n():
    with pytest.raises(ValueError):
        initial_points(trimesh.creation.icosphere(1), 0)
