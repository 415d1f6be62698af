"""Boundaries and sharp features as barriers (surface/barriers.py, paper 5.3)."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from surface.barriers import (
    barrier_segments,
    boundary_edges,
    boundary_loops,
    feature_edges,
    sample_segments,
)
from surface.mesh import load_mesh

from .conftest import grid, moebius


def test_grid_with_hole_boundary():
    mesh = grid(20, hole=0.4)  # an 8 x 8 cell hole in a 20 x 20 grid
    assert len(boundary_edges(mesh)) == 4 * 20 + 4 * 8
    loops = sorted(boundary_loops(mesh), key=len)
    assert [len(loop) for loop in loops] == [32, 80]
    hole = loops[0]
    steps = np.linalg.norm(hole - np.roll(hole, -1, axis=0), axis=1)
    assert np.allclose(steps, 1 / 20)  # consecutive loop vertices are mesh edges
    assert np.allclose(np.abs(hole[:, :2] - 0.5).max(axis=1), 0.2)
    assert len(feature_edges(mesh)) == 0


def test_cube_has_twelve_sharp_edges():
    box = trimesh.creation.box()
    assert len(box.faces) == 12
    sharp = feature_edges(box, 60.0)
    assert len(sharp) == 12
    lengths = np.linalg.norm(np.diff(box.vertices[sharp], axis=1)[:, 0], axis=1)
    assert np.allclose(lengths, 1.0)  # the face diagonals (length sqrt 2) are flat
    assert len(feature_edges(box, 95.0)) == 0
    assert len(boundary_edges(box)) == 0 and boundary_loops(box) == []


def test_feature_angle_threshold_on_a_folded_sheet():
    mesh = grid(10)
    v = mesh.vertices.copy()
    fold = v[:, 0] > 0.5
    v[fold, 2] = (v[fold, 0] - 0.5) * np.tan(np.radians(50))  # bend the right half up by 50 degrees
    folded = trimesh.Trimesh(v, mesh.faces, process=False)
    assert len(feature_edges(folded, 45.0)) == 10
    assert len(feature_edges(folded, 55.0)) == 0


def test_nonorientable_seam_is_not_a_feature():
    mesh = moebius()
    assert not mesh.is_winding_consistent
    assert len(feature_edges(mesh, 30.0)) == 0
    assert len(boundary_loops(mesh)) == 1


def test_barrier_segments_are_both_kinds():
    box = trimesh.creation.box()
    open_box = trimesh.Trimesh(box.vertices, box.faces[2:], process=False)  # one side open
    segments = barrier_segments(open_box, feature_angle=60.0)
    assert segments.shape == (len(boundary_edges(open_box)) + len(feature_edges(open_box)), 2, 3)
    assert len(boundary_edges(open_box)) == 4


def test_sample_segments_spacing_and_shared_endpoints():
    square = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], dtype=float)
    segments = np.stack([square, np.roll(square, -1, axis=0)], axis=1)
    points = sample_segments(segments, 0.3)
    assert len(points) == 4 * 4  # each side in 4 pieces: 4 corners + 3 interior points per side
    assert len(np.unique(points.round(12), axis=0)) == len(points)
    # every point of every segment is within spacing / 2 of a sample
    t = np.linspace(0, 1, 101)[:, None]
    dense = np.concatenate([s[0] * (1 - t) + s[1] * t for s in segments])
    gap = np.linalg.norm(dense[:, None] - points[None], axis=2).min(axis=1).max()
    assert gap <= 0.15 + 1e-12
    assert sample_segments(np.zeros((0, 2, 3)), 0.1).shape == (0, 3)
    with pytest.raises(ValueError):
        sample_segments(segments, 0.0)


def test_real_plane_holes(shared_data):
    path = shared_data / "meshes" / "plane_holes.obj"
    if not path.is_file():
        pytest.skip("plane_holes.obj not present")
    mesh = load_mesh(path)
    loops = boundary_loops(mesh)
    assert len(loops) > 1
    assert sum(len(loop) for loop in loops) == len(boundary_edges(mesh))
