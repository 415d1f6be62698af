"""Synthetic meshes for the surface tests."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh


def grid(n: int = 20, size: float = 1.0, hole: float = 0.0) -> trimesh.Trimesh:
    """A flat ``n x n`` square grid in z=0, optionally without the cells in a central square hole."""
    x = np.linspace(0, size, n + 1)
    xx, yy = np.meshgrid(x, x, indexing="ij")
    vertices = np.stack([xx.ravel(), yy.ravel(), np.zeros(xx.size)], axis=1)
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    i, j = i.ravel(), j.ravel()
    centre = (np.stack([i, j], axis=1) + 0.5) * size / n - size / 2
    keep = np.abs(centre).max(axis=1) >= hole / 2
    i, j = i[keep], j[keep]
    a, b, c, d = i * (n + 1) + j, (i + 1) * (n + 1) + j, (i + 1) * (n + 1) + j + 1, i * (n + 1) + j + 1
    faces = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])
    mesh = trimesh.Trimesh(vertices, faces, process=False)
    mesh.remove_unreferenced_vertices()
    return mesh


def moebius(n: int = 60, m: int = 6) -> trimesh.Trimesh:
    """A Moebius strip of ``n`` x ``m`` quads (non-orientable, one boundary loop)."""
    u = np.linspace(0, 2 * np.pi, n, endpoint=False)
    v = np.linspace(-0.3, 0.3, m + 1)
    uu, vv = np.meshgrid(u, v, indexing="ij")
    r = 1 + vv * np.cos(uu / 2)
    vertices = np.stack([r * np.cos(uu), r * np.sin(uu), vv * np.sin(uu / 2)], -1).reshape(-1, 3)
    faces = []
    for i in range(n):
        for j in range(m):
            a, b = i * (m + 1) + j, i * (m + 1) + j + 1
            if i + 1 < n:
                c, d = (i + 1) * (m + 1) + j + 1, (i + 1) * (m + 1) + j
            else:  # the half twist: row 0 is glued reversed
                c, d = m - j - 1, m - j
            faces += [[a, d, c], [a, c, b]]
    return trimesh.Trimesh(vertices, np.array(faces), process=False)


def cylinder(radius: float = 1.0, height: float = 4.0, sections: int = 128, rings: int = 64) -> trimesh.Trimesh:
    """An open cylinder around z, fine in both directions."""
    t = np.linspace(0, 2 * np.pi, sections, endpoint=False)
    z = np.linspace(-height / 2, height / 2, rings + 1)
    tt, zz = np.meshgrid(t, z, indexing="ij")
    vertices = np.stack([radius * np.cos(tt), radius * np.sin(tt), zz], -1).reshape(-1, 3)
    i, j = np.meshgrid(np.arange(sections), np.arange(rings), indexing="ij")
    i, j = i.ravel(), j.ravel()
    a, b = i * (rings + 1) + j, ((i + 1) % sections) * (rings + 1) + j
    faces = np.concatenate([np.stack([a, b, b + 1], 1), np.stack([a, b + 1, a + 1], 1)])
    return trimesh.Trimesh(vertices, faces, process=False)


@pytest.fixture
def bunny_path(shared_data):
    path = shared_data / "meshes" / "stanford_bunny_lowres.obj"
    if not path.is_file():
        pytest.skip("stanford_bunny_lowres.obj not present")
    return path
