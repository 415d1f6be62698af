"""Desired tile size from curvature (Hu et al. 2016, sections 5.1 and 7).

``DTS(v) = (|kappa_max(v)| + 1) ** -0.6`` at every vertex, interpolated
linearly over faces.  The formula is not scale-invariant (the ``+ 1``
compares curvature with a fixed length), so curvature is taken on the mesh
scaled to unit total area.
"""

from __future__ import annotations

import numpy as np
import trimesh
from scipy.sparse import coo_matrix, diags

from .curvature import principal_curvature

EXPONENT = -0.6


def curvature_magnitude(mesh: trimesh.Trimesh) -> np.ndarray:
    """``max(|k1|, |k2|)`` per vertex, ``(V,)`` float in inverse mesh units.

    The larger magnitude, not the signed maximum, so the size field does not
    depend on which way an open or non-orientable surface's normal points.
    """
    kmax, kmin, _, _ = principal_curvature(mesh)
    return np.maximum(np.abs(kmax), np.abs(kmin))


def desired_tile_size(mesh: trimesh.Trimesh, kmax=None, *, smooth: int = 2) -> np.ndarray:
    """Relative desired tile size per vertex, ``(V,)`` float in (0, 1].

    Parameters
    ----------
    mesh : trimesh.Trimesh
    kmax : (V,) float, optional
        Maximum principal curvature per vertex in mesh units (its magnitude
        is used); default `curvature_magnitude`.
    smooth : int
        Rounds of one-ring averaging of the curvature magnitude before the
        formula, which removes the single-vertex spikes of scanned meshes.

    Returns
    -------
    (V,) float
        ``(|kappa| * sqrt(A) + 1) ** -0.6``: the paper's DTS evaluated on the
        mesh scaled to total area ``A = 1``.  Relative sizes only: the caller
        scales them so that the tiles' total area fits the surface.

    Notes
    -----
    Normalisation (not fixed by the paper): unit total area.  A sphere then
    has ``kappa = sqrt(4 pi) = 3.54`` everywhere (DTS 0.41) whatever its size,
    a plane has DTS 1, and the result does not change with rigid motions,
    uniform scaling or how far apart a mesh's components are.
    """
    kappa = curvature_magnitude(mesh) if kmax is None else np.abs(np.asarray(kmax, dtype=np.float64))
    if kappa.shape != (len(mesh.vertices),):
        raise ValueError(f"kmax must have one value per vertex ({len(mesh.vertices)}), got {kappa.shape}")
    kappa = smooth_vertex_field(mesh, kappa, smooth)
    return (kappa * np.sqrt(mesh.area) + 1.0) ** EXPONENT


def smooth_vertex_field(mesh: trimesh.Trimesh, values: np.ndarray, rounds: int) -> np.ndarray:
    """``rounds`` of replacing each value by the mean over the vertex and its one-ring."""
    edges = np.asarray(mesh.edges_unique)
    n = len(mesh.vertices)
    adjacency = coo_matrix((np.ones(2 * len(edges)), (edges.ravel(), edges[:, ::-1].ravel())), shape=(n, n)).tocsr()
    adjacency = adjacency + diags(np.ones(n))
    mean = diags(1.0 / np.asarray(adjacency.sum(axis=1)).ravel()) @ adjacency
    for _ in range(rounds):
        values = mean @ values
    return values


def density(dts) -> np.ndarray:
    """Tiles per unit area implied by a tile size field: ``dts ** -2``, ``(V,)``."""
    dts = np.asarray(dts, dtype=np.float64)
    if np.any(~(dts > 0)):
        raise ValueError("tile sizes must be positive")
    return dts ** -2.0
