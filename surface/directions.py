"""A smooth N-direction field from principal curvature directions (Hu et al. 2016, section 7.1, Fig. 12).

In the anisotropic mode every tile's rotation follows the surface's maximum
principal-curvature direction. Those directions are noisy, undefined at
umbilics (a sphere, a flat patch) and, for square-ish tiles, meaningful
only up to a quarter turn. So they are turned into an N-direction field
(N = 4 for square-ish tiles, 2 for a line field): at each vertex the
complex number ``w exp(i N phi)``, ``phi`` the direction's angle in the
vertex's tangent frame and ``w = |kappa_1 - kappa_2|`` its strength, is
averaged with its one-ring neighbours, each neighbour's direction first
carried into the vertex's tangent plane by the smallest rotation taking
the neighbour's normal to the vertex's (the discrete Levi-Civita
transport; a projection instead drifts the field on an asymmetric
one-ring, as the diagonals of a triangulated quad grid make it).
"""

from __future__ import annotations

import numpy as np
import trimesh

from .curvature import principal_curvature

#: A fixed, generic direction: a tangent frame's first axis is its projection
#: onto the tangent plane (the second one where the normal is nearly parallel).
AXIS_1 = np.array([0.267, 0.535, 0.802])
AXIS_2 = np.array([0.872, -0.218, 0.436])


def tangent_frames(normals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Reference tangent axes ``(f1, f2)`` for unit ``normals (m, 3)``, right-handed with them."""
    axis = np.where((np.abs(normals @ AXIS_1) < 0.9)[:, None], AXIS_1, AXIS_2)
    f1 = axis - np.einsum("ij,ij->i", axis, normals)[:, None] * normals
    f1 /= np.linalg.norm(f1, axis=1, keepdims=True)
    return f1, np.cross(normals, f1)


def direction_field(mesh: trimesh.Trimesh, normals: np.ndarray, symmetry: int = 4,
                    rounds: int = 10) -> tuple[np.ndarray, np.ndarray]:
    """Smoothed principal directions at the vertices: a representative unit tangent and a strength each.

    Parameters
    ----------
    mesh : trimesh.Trimesh
    normals : (V, 3) float
        Unit vertex normals (the tangent planes the field lives in).
    symmetry : int
        N: directions a turn of ``2 pi / N`` apart are the same.
    rounds : int
        One-ring averaging rounds (each spreads the field by one ring). More
        rounds smooth more but pull the field toward a parallel one, which a
        principal field is not; on a torus the tiles stay within 1.5 degrees
        (median) of a principal direction with 10 rounds
        (tests/surface/test_domain.py::test_principal_orientation_fixes_every_tile_to_the_curvature_field).

    Returns
    -------
    direction : (V, 3) float
        One of the N directions at each vertex.
    strength : (V,) float
        ``|z|``: near zero where no direction is preferred.
    """
    k1, k2, d1, _ = principal_curvature(mesh)
    f1, f2 = tangent_frames(normals)
    z = np.abs(k1 - k2) * np.exp(1j * symmetry * np.arctan2(np.einsum("ij,ij->i", d1, f2),
                                                            np.einsum("ij,ij->i", d1, f1)))
    z = z / max(float(np.abs(z).max()), 1e-300)
    edges = np.asarray(mesh.edges_unique)
    src, dst = np.r_[edges[:, 0], edges[:, 1]], np.r_[edges[:, 1], edges[:, 0]]
    for _ in range(rounds):
        d = _transport(_representative(z, f1, f2, symmetry)[src], normals[src], normals[dst])
        angle = np.arctan2(np.einsum("ij,ij->i", d, f2[dst]), np.einsum("ij,ij->i", d, f1[dst]))
        total = z.copy()
        np.add.at(total, dst, np.abs(z[src]) * np.exp(1j * symmetry * angle))
        z = total / (1.0 + np.bincount(dst, minlength=len(z)))
    return _representative(z, f1, f2, symmetry), np.abs(z)


def field_angles(direction: np.ndarray, strength: np.ndarray, faces: np.ndarray, bary: np.ndarray,
                 f1: np.ndarray, f2: np.ndarray, symmetry: int = 4) -> np.ndarray:
    """Angle of the field, in the frames ``(f1, f2)``, at points given by ``faces (m,)`` and ``bary (m, 3)``.

    The corners' directions are expressed in the point's frame and blended as
    N-th powers with the barycentric weights (so a quarter turn between two
    corners of a 4-field is no disagreement).
    """
    d = direction[faces]  # (m, 3, 3): the three corners' representatives
    phi = np.arctan2(np.einsum("mkj,mj->mk", d, f2), np.einsum("mkj,mj->mk", d, f1))
    z = np.sum(bary * strength[faces] * np.exp(1j * symmetry * phi), axis=1)
    return np.angle(z) / symmetry


def _transport(d: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Tangent vectors ``d`` at unit normals ``a`` rotated by the smallest rotation taking ``a`` to ``b``."""
    v = np.cross(a, b)
    c = np.einsum("ij,ij->i", a, b)
    vd = np.cross(v, d)
    return d + vd + np.cross(v, vd) / np.maximum(1.0 + c, 1e-12)[:, None]


def _representative(z: np.ndarray, f1: np.ndarray, f2: np.ndarray, symmetry: int) -> np.ndarray:
    theta = np.angle(z) / symmetry
    return np.cos(theta)[:, None] * f1 + np.sin(theta)[:, None] * f2
