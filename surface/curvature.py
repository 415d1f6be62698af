"""Principal curvatures per vertex (input to the desired tile size, Hu et al. 2016 sections 5.1 and 7).

libigl's `principal_curvature` (quadric fitting on a k-ring, Panozzo et al.
2010) is used where it is safe; a quadric fit of our own replaces it on
meshes where it is not, and at the vertices it reports as bad.
"""

from __future__ import annotations

import numpy as np
import trimesh
from scipy.spatial import cKDTree

from .barriers import edge_use
from .mesh import vertex_normals

CHUNK = 50_000  # vertices per batch of the quadric fit


def principal_curvature(mesh: trimesh.Trimesh, *, method: str = "auto"
                        ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Signed principal curvatures and directions at every vertex.

    Parameters
    ----------
    mesh : trimesh.Trimesh
    method : {"auto", "igl", "quadric"}
        ``"auto"`` uses libigl on consistently wound, edge-manifold meshes
        (libigl crashes the process on some non-orientable ones, e.g.
        ../shared/data/meshes/moebius_strip.obj, and its normals flip across
        an orientation seam) and the quadric fit elsewhere, and also at the
        vertices libigl flags as bad or returns non-finite values for.
        ``"igl"`` forces libigl without these guards.

    Returns
    -------
    kmax, kmin : (V,) float
        ``kmax >= kmin`` (signed, not ordered by magnitude).  Positive means
        the surface bends away from its normal, as on a sphere with outward
        normals (libigl's convention); on an open or non-orientable mesh the
        sign depends on the arbitrary normal, so use magnitudes.
    dmax, dmin : (V, 3) float
        Unit tangent directions of ``kmax`` and ``kmin``.

    Notes
    -----
    libigl's output order changed between releases (libigl 2.6 returns
    ``PD1, PD2, PV1, PV2, bad``); this is pinned in pyproject.toml and checked
    by the tests through the ordering ``kmax >= kmin`` and a cylinder's axis.
    """
    if method not in ("auto", "igl", "quadric"):
        raise ValueError(f"method must be auto, igl or quadric, got {method!r}")
    if method == "quadric" or (method == "auto" and not _igl_safe(mesh)):
        return quadric_curvature(mesh)
    import igl

    vertices = np.ascontiguousarray(mesh.vertices, dtype=np.float64)
    faces = np.ascontiguousarray(mesh.faces, dtype=np.int64)
    dmax, dmin, kmax, kmin, bad = igl.principal_curvature(vertices, faces)
    result = [np.array(a) for a in (kmax, kmin, dmax, dmin)]
    broken = np.zeros(len(vertices), dtype=bool)
    broken[np.asarray(bad, dtype=np.int64)] = True
    broken |= ~(np.isfinite(result[0]) & np.isfinite(result[1]) & np.isfinite(result[2]).all(1))
    if method == "auto" and broken.any():
        fallback = quadric_curvature(mesh, vertices=np.flatnonzero(broken))
        for out, fix in zip(result, fallback):
            out[broken] = fix
    return tuple(result)


def _igl_safe(mesh: trimesh.Trimesh) -> bool:
    """Consistent winding, no edge with more than two faces, enough vertices."""
    _, count = edge_use(mesh.faces)
    return bool(len(mesh.vertices) >= 7 and count.max() <= 2 and mesh.is_winding_consistent)


def quadric_curvature(mesh: trimesh.Trimesh, *, vertices=None, neighbours: int = 24
                      ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Principal curvatures from a least-squares height-field fit at each vertex.

    In the frame of the (robust) vertex normal, the ``neighbours`` nearest
    vertices (Euclidean, Gaussian-weighted by distance) are fitted by
    ``z = a x^2 + b xy + c y^2 + d x + e y``; the shape operator of that
    graph at the origin gives the curvatures.  Same conventions as
    `principal_curvature`.  A simplification: neighbours are found in space,
    not along the surface, so sheets closer than a few edge lengths disturb
    the fit.

    Parameters
    ----------
    vertices : (m,) int, optional
        Only these vertices (default all); outputs then have ``m`` rows.
    """
    points = np.asarray(mesh.vertices, dtype=np.float64)
    index = np.arange(len(points)) if vertices is None else np.asarray(vertices, dtype=np.int64)
    if len(index) > CHUNK:  # bound the (m, neighbours, 5) work arrays
        parts = [quadric_curvature(mesh, vertices=c, neighbours=neighbours)
                 for c in np.array_split(index, -(-len(index) // CHUNK))]
        return tuple(np.concatenate(p) for p in zip(*parts))
    m = len(index)
    normal = vertex_normals(mesh)[index]
    t1 = np.cross(normal, np.where(np.abs(normal[:, :1]) < 0.9, [[1.0, 0, 0]], [[0, 1.0, 0]]))
    length = np.linalg.norm(t1, axis=1, keepdims=True)
    flat = length[:, 0] < 1e-12  # no normal (isolated vertex): any frame
    t1[flat], normal[flat] = [1.0, 0, 0], [0, 0, 1.0]
    t1 /= np.where(flat[:, None], 1.0, length)
    t2 = np.cross(normal, t1)
    k = min(neighbours, len(points))
    if k < 6:
        zero = np.zeros(m)
        return zero, zero.copy(), t1, t2
    dist, near = cKDTree(points).query(points[index], k=k)
    offset = points[near] - points[index, None]  # (m, k, 3)
    x, y, z = (np.einsum("mkj,mj->mk", offset, axis) for axis in (t1, t2, normal))
    h = np.maximum(np.median(dist[:, 1:], axis=1, keepdims=True), 1e-300)
    w = np.exp(-(dist / (2 * h)) ** 2)
    design = np.stack([x * x, x * y, y * y, x, y], axis=2)  # (m, k, 5)
    normal_matrix = np.einsum("mki,mk,mkj->mij", design, w, design)
    normal_matrix += np.eye(5) * 1e-12 * np.trace(normal_matrix, axis1=1, axis2=2)[:, None, None]
    a, b, c, d, e = np.linalg.solve(normal_matrix, np.einsum("mki,mk,mk->mi", design, w, z)[..., None])[..., 0].T
    # first and second fundamental forms of the graph (x, y, f(x, y)) at the origin
    g = np.sqrt(1 + d * d + e * e)
    first = np.stack([np.stack([1 + d * d, d * e], -1), np.stack([d * e, 1 + e * e], -1)], -2)
    second = np.stack([np.stack([2 * a, b], -1), np.stack([b, 2 * c], -1)], -2) / g[:, None, None]
    shape = -np.linalg.solve(first, second)  # minus: positive when bending away from the normal
    values, vectors = np.linalg.eig(shape)
    values, vectors = values.real, vectors.real
    order = np.argsort(-values, axis=1)
    values = np.take_along_axis(values, order, axis=1)
    vectors = np.take_along_axis(vectors, order[:, None, :], axis=2)
    # parameter directions to 3D: (u, v) -> u (t1 + d n) + v (t2 + e n)
    du = t1 + d[:, None] * normal
    dv = t2 + e[:, None] * normal
    dmax = vectors[:, 0, :1] * du + vectors[:, 1, :1] * dv
    dmax /= np.linalg.norm(dmax, axis=1, keepdims=True)
    surface_normal = np.cross(du, dv)
    surface_normal /= np.linalg.norm(surface_normal, axis=1, keepdims=True)
    dmin = np.cross(surface_normal, dmax)
    return values[:, 0].copy(), values[:, 1].copy(), dmax, dmin
