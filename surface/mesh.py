"""Triangle-mesh input and point queries on it (the supporting surface of Hu et al. 2016, section 3).

`load_mesh` reads a mesh file and cleans it; `closest_point`, `interpolate`
and `smooth_normals` answer the queries the surface domain makes many times
per iteration (project a moved tile centre back onto the surface, evaluate
the desired tile size there, find the tangent plane).
"""

from __future__ import annotations

import os
import warnings
from pathlib import Path

import igl
import numpy as np
import trimesh
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from mosaic2d.errors import InputError

from .barriers import boundary_loops, directed_edges, edge_use

FORMATS = ("obj", "ply", "off", "stl", "glb", "gltf")


def load_mesh(path: str | os.PathLike, part: int | None = 0) -> trimesh.Trimesh:
    """Read and clean a triangle mesh: OBJ, PLY, OFF, STL, GLB or GLTF.

    Cleaning: vertices at the same position are merged (so the UV seams of
    an OBJ are no boundaries), degenerate (zero-area) and duplicate faces are
    dropped with one warning, unreferenced vertices are dropped, and every
    orientable component is given a consistent winding (closed ones facing
    outward, positive volume; open ones as most of their faces were).  A GLB/GLTF scene is concatenated into one
    mesh.  Non-manifold edges (kept, with a warning giving their count) and
    non-orientable surfaces are kept; see `mesh_report`.

    Parameters
    ----------
    path : str or path-like
    part : int or None
        Which connected part (faces linked through shared edges) to keep: 0
        every part, ``k >= 1`` the k-th largest by area, None the largest,
        with a warning if there are several (a scene of several objects).

    Returns
    -------
    trimesh.Trimesh
        With ``metadata["dropped_faces"]`` (int), ``metadata["source"]`` and,
        when one of several parts was kept, ``metadata["part"]`` (its rank).

    Raises
    ------
    InputError
        Missing file or a folder, unknown format, not a mesh (garbage, a point
        cloud, a truncated file), no faces, non-finite coordinates, zero area,
        a ``part`` the mesh does not have.
    """
    path = Path(path)
    source = str(path)
    if path.is_dir():
        raise InputError("is a folder, not a mesh file", source)
    if not path.is_file():
        raise InputError("no such file", source)
    suffix = path.suffix.lower().lstrip(".")
    if suffix not in FORMATS:
        raise InputError(f"unknown mesh format '.{suffix}' (use one of: {', '.join(FORMATS)})", source)
    try:
        loaded = trimesh.load(source, file_type=suffix, process=False)
        vertices, faces = _triangles_of(loaded, source)
    except InputError:
        raise
    except Exception as exc:  # trimesh raises many kinds on broken files
        detail = str(exc).strip().splitlines()[0][:120] if str(exc).strip() else type(exc).__name__
        raise InputError(f"not a readable {suffix.upper()} mesh ({detail})", source) from None
    if len(faces) == 0:
        raise InputError("the mesh has no faces", source)
    if not np.all(np.isfinite(vertices)):
        raise InputError("non-finite vertex coordinates (NaN or inf)", source)
    if faces.min() < 0 or faces.max() >= len(vertices):
        raise InputError("a face refers to a vertex that does not exist", source)
    mesh = trimesh.Trimesh(vertices, faces, process=False)
    mesh.merge_vertices(merge_tex=True, merge_norm=True)
    area = mesh.area_faces
    if not area.sum() > 0:
        raise InputError("the mesh has zero total area", source)
    f = np.sort(mesh.faces, axis=1)
    keep = (f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (area > 1e-14 * area.sum())
    order = np.lexsort(f.T[::-1])
    repeated = np.zeros(len(f), dtype=bool)
    repeated[order[1:]] = np.all(f[order[1:]] == f[order[:-1]], axis=1)  # a copy of the face before it
    keep &= ~repeated
    dropped = int(len(f) - keep.sum())
    if dropped:
        warnings.warn(f"{source}: dropped {dropped} degenerate or duplicate face(s)", stacklevel=2)
        mesh.update_faces(keep)
    mesh.remove_unreferenced_vertices()
    mesh, rank = _part(mesh, part, source)
    mesh = trimesh.Trimesh(mesh.vertices.copy(), _oriented(mesh.vertices, mesh.faces), process=False)
    nonmanifold = int((edge_use(mesh.faces)[1] > 2).sum())
    if nonmanifold:
        warnings.warn(f"{source}: {nonmanifold} non-manifold edge(s) (each shared by more than two faces); "
                      "packed as they are", stacklevel=2)
    mesh.metadata["dropped_faces"] = dropped
    mesh.metadata["source"] = source
    if rank:
        mesh.metadata["part"] = rank
    return mesh


def face_components(faces: np.ndarray) -> np.ndarray:
    """Connected-part label of every face (faces linked through shared edges), ``(F,) int``."""
    _, owner, edge, unique = directed_edges(faces)
    order = np.argsort(edge, kind="stable")
    same = edge[order][1:] == edge[order][:-1]  # consecutive uses of one edge link their faces
    a, b = owner[order][1:][same], owner[order][:-1][same]
    graph = coo_matrix((np.ones(len(a)), (a, b)), shape=(len(faces), len(faces)))
    return connected_components(graph, directed=False)[1]


def _part(mesh: trimesh.Trimesh, part: int | None, source: str) -> tuple[trimesh.Trimesh, int]:
    """The connected part ``load_mesh`` keeps, and its rank by area (0: the whole mesh)."""
    label = face_components(np.asarray(mesh.faces))
    count = int(label.max()) + 1
    if part == 0 or count == 1:
        if part is not None and part > 1:
            raise InputError(f"--part {part}: the mesh is one part", source)
        return mesh, 0
    if part is not None and part > count:
        raise InputError(f"--part {part}: the mesh has {count} parts", source)
    area = np.bincount(label, weights=mesh.area_faces)
    rank = part or 1
    pick = np.argsort(-area, kind="stable")[rank - 1]
    if part is None:
        warnings.warn(f"{source}: {count} separate parts; packing the largest ({100 * area[pick] / area.sum():.1f}% "
                      "of the area; --part K packs the K-th largest, --part 0 all of them)", stacklevel=3)
    kept = trimesh.Trimesh(mesh.vertices, np.asarray(mesh.faces)[label == pick], process=False)
    kept.remove_unreferenced_vertices()
    return kept, rank


def refined(mesh: trimesh.Trimesh, max_edge: float) -> trimesh.Trimesh:
    """``mesh`` with every triangle split (in four, repeatedly) until no edge is longer than ``max_edge``.

    The surface is unchanged (the new vertices are edge midpoints), so a
    coarse mesh offers the engine closest points, charts and sizes at the
    tile scale. Returns ``mesh`` itself if no edge is longer; otherwise a
    new mesh with ``metadata["max_edge"]``.
    """
    if not mesh.edges_unique_length.max() > max_edge:
        return mesh
    vertices, faces = trimesh.remesh.subdivide_to_size(mesh.vertices, mesh.faces, max_edge=max_edge, max_iter=20)
    fine = trimesh.Trimesh(vertices, faces, process=False)
    fine.merge_vertices()  # subdivide_to_size returns a triangle soup; shared midpoints are equal
    fine.metadata.update(mesh.metadata, max_edge=float(max_edge))
    return fine


def _triangles_of(loaded, source: str) -> tuple[np.ndarray, np.ndarray]:
    """Vertices ``(V, 3)`` and triangles ``(F, 3)`` of whatever trimesh loaded."""
    if isinstance(loaded, trimesh.Scene):
        meshes = [g for g in loaded.dump() if isinstance(g, trimesh.Trimesh)]
        if not meshes:
            raise InputError("no triangle mesh in the file (empty, not a mesh, or truncated)", source)
        loaded = trimesh.util.concatenate(meshes)
    if isinstance(loaded, trimesh.PointCloud):
        raise InputError("the mesh has no faces (a point cloud)", source)
    if not isinstance(loaded, trimesh.Trimesh):
        raise InputError(f"not a triangle mesh (read a {type(loaded).__name__})", source)
    vertices = np.asarray(loaded.vertices, dtype=np.float64).reshape(-1, 3)
    faces = np.asarray(loaded.faces, dtype=np.int64).reshape(-1, 3)
    return vertices, faces


def _orientation_labels(faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Connected-component labels of the doubled face graph, ``(F,)`` twice.

    Node ``(f, s)`` is face ``f`` kept (s=0) or flipped (s=1).  Two faces
    sharing a manifold edge are linked so that linked nodes are consistently
    wound.  A component is orientable exactly when no face has both of its
    nodes in one graph component.
    """
    nf = len(faces)
    directed, owner, inverse, unique = directed_edges(faces)
    counts = np.bincount(inverse, minlength=len(unique))
    manifold = counts[inverse] == 2
    order = np.argsort(inverse[manifold], kind="stable")
    idx = np.flatnonzero(manifold)[order].reshape(-1, 2)
    a, b = owner[idx[:, 0]], owner[idx[:, 1]]
    same = directed[idx[:, 0], 0] == directed[idx[:, 1], 0]  # same direction: one face must flip
    u = np.concatenate([2 * a, 2 * a + 1])
    v = np.concatenate([2 * b + same, 2 * b + 1 - same])
    graph = coo_matrix((np.ones(len(u)), (u, v)), shape=(2 * nf, 2 * nf))
    _, label = connected_components(graph, directed=False)
    return label[0::2], label[1::2]


def _oriented(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Faces consistently wound per orientable component: closed ones outward,
    open ones the way most of their faces already were."""
    kept, flipped = _orientation_labels(faces)
    orientable = kept != flipped
    flip = orientable & (kept > flipped)
    comp = np.minimum(kept, flipped)
    closed = _closed_components(faces, comp)
    # open components: keep the majority winding
    share = np.bincount(comp, weights=flip) / np.maximum(np.bincount(comp), 1)
    flip ^= orientable & ~closed & (share[comp] > 0.5)
    faces = faces.copy()
    faces[flip] = faces[flip][:, ::-1]
    tri = vertices[faces]
    volume = np.bincount(comp, weights=np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2])))
    inward = orientable & closed & (volume[comp] < 0)
    faces[inward] = faces[inward][:, ::-1]
    return faces


def _closed_components(faces: np.ndarray, comp: np.ndarray) -> np.ndarray:
    """Per face: does its component have no boundary edge? ``(F,) bool``."""
    edges, count = edge_use(faces)
    open_vertices = np.unique(edges[count == 1])
    has_open = np.isin(faces, open_vertices).any(axis=1)
    open_comp = np.zeros(comp.max() + 1, dtype=bool)
    open_comp[comp[has_open]] = True
    return ~open_comp[comp]


def mesh_report(mesh: trimesh.Trimesh) -> dict:
    """Counts describing a loaded mesh.

    Returns
    -------
    dict
        ``vertices``, ``faces``, ``components`` (faces connected through shared
        edges), ``boundary_loops``, ``nonmanifold_edges`` (edges with more than
        two faces), ``orientable`` (bool; judged across the edges with exactly
        two faces), ``area``, ``dropped_faces`` (by `load_mesh`).
    """
    faces = np.asarray(mesh.faces)
    _, _, edge, unique = directed_edges(faces)
    count = np.bincount(edge, minlength=len(unique))
    components = int(face_components(faces).max()) + 1
    kept, flipped = _orientation_labels(faces)
    return {
        "vertices": int(len(mesh.vertices)),
        "faces": int(len(faces)),
        "components": int(components),
        "boundary_loops": len(boundary_loops(mesh)),
        "nonmanifold_edges": int((count > 2).sum()),
        "orientable": bool(np.all(kept != flipped)),
        "area": float(mesh.area),
        "dropped_faces": int(mesh.metadata.get("dropped_faces", 0)),
    }


def cached(mesh: trimesh.Trimesh, key: str, compute):
    """``compute(mesh)``, stored in the mesh's own cache.

    trimesh's cache (``mesh._cache``) empties itself when the vertices or
    faces change, so a stale KD-tree or normal field is never returned.
    """
    if key not in mesh._cache:  # verifies the data hash first
        mesh._cache[key] = compute(mesh)
    return mesh._cache.cache[key]


def _aabb(mesh: trimesh.Trimesh):
    """libigl's bounding-volume hierarchy of the faces, with the arrays it was built on."""
    vertices = np.ascontiguousarray(mesh.vertices, dtype=np.float64)
    faces = np.ascontiguousarray(mesh.faces, dtype=np.int64)
    tree = igl.AABB()
    tree.init(vertices, faces)
    return tree, vertices, faces


def closest_point(mesh: trimesh.Trimesh, points) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Closest point on the mesh for many query points, exact.

    A query descends libigl's axis-aligned bounding-box tree of the faces
    (built once per mesh). The result equals
    `trimesh.proximity.closest_point` up to ties.

    Parameters
    ----------
    mesh : trimesh.Trimesh
    points : (n, 3) float

    Returns
    -------
    closest : (n, 3) float
    face : (n,) int
    bary : (n, 3) float
        Barycentric coordinates of ``closest`` in ``face`` (non-negative, sum 1).
    """
    points = np.ascontiguousarray(np.asarray(points, dtype=np.float64).reshape(-1, 3))
    if len(points) == 0:
        return np.empty((0, 3)), np.empty(0, dtype=np.int64), np.empty((0, 3))
    tree, vertices, faces = cached(mesh, "surface_aabb", _aabb)
    _, face, closest = tree.squared_distance(vertices, faces, points)
    face = np.asarray(face, dtype=np.int64).ravel()
    closest = np.asarray(closest, dtype=np.float64).reshape(-1, 3)
    bary = trimesh.triangles.points_to_barycentric(mesh.triangles[face], closest)
    bary = np.clip(np.nan_to_num(bary, nan=1.0 / 3.0), 0.0, None)
    bary /= bary.sum(axis=1, keepdims=True)
    return closest, face, bary


def interpolate(mesh: trimesh.Trimesh, values, face, bary) -> np.ndarray:
    """Barycentric interpolation of a per-vertex field.

    Parameters
    ----------
    values : (V,) or (V, k) float
    face : (n,) int
    bary : (n, 3) float

    Returns
    -------
    (n,) or (n, k) float
    """
    values = np.asarray(values, dtype=np.float64)
    if values.shape[0] != len(mesh.vertices):
        raise ValueError(f"values must have one row per vertex ({len(mesh.vertices)}), got {values.shape}")
    corner = values[np.asarray(mesh.faces)[np.asarray(face, dtype=np.int64)]]  # (n, 3) or (n, 3, k)
    bary = np.asarray(bary, dtype=np.float64)
    return np.einsum("ij,ij...->i...", bary, corner)


def vertex_normals(mesh: trimesh.Trimesh) -> np.ndarray:
    """Area-weighted vertex normals ``(V, 3)`` (unit, or zero where undefined).

    Around a vertex whose faces are not consistently wound (a non-orientable
    mesh), each face normal is first flipped to agree with the vertex's
    largest incident face, so normals do not cancel out.
    """
    return cached(mesh, "surface_vertex_normals", _vertex_normals)


def _vertex_normals(mesh: trimesh.Trimesh) -> np.ndarray:
    faces = np.asarray(mesh.faces)
    weighted = mesh.face_normals * mesh.area_faces[:, None]  # (F, 3)
    corner_v = faces.ravel()
    corner_n = np.repeat(weighted, 3, axis=0)
    if not mesh.is_winding_consistent:
        area = np.repeat(mesh.area_faces, 3)
        order = np.lexsort((-area, corner_v))
        first = np.ones(len(order), dtype=bool)
        first[1:] = corner_v[order][1:] != corner_v[order][:-1]
        ref = np.zeros((len(mesh.vertices), 3))
        ref[corner_v[order[first]]] = corner_n[order[first]]
        sign = np.where(np.einsum("ij,ij->i", corner_n, ref[corner_v]) < 0, -1.0, 1.0)
        corner_n = corner_n * sign[:, None]
    normals = np.stack([np.bincount(corner_v, weights=corner_n[:, j], minlength=len(mesh.vertices))
                        for j in range(3)], axis=1)
    length = np.linalg.norm(normals, axis=1, keepdims=True)
    normals = np.divide(normals, length, out=np.zeros_like(normals), where=length > 0)
    return normals


def smooth_normals(mesh: trimesh.Trimesh, face, bary) -> np.ndarray:
    """Interpolated area-weighted vertex normals at surface points, ``(n, 3)`` unit.

    Each corner's vertex normal is flipped to agree with the face normal
    before interpolating (this is a no-op on a consistently wound mesh and
    makes non-orientable ones work).  Where the interpolated normal nearly
    vanishes the face normal is used.  The result always has a positive dot
    product with the face normal.
    """
    face = np.asarray(face, dtype=np.int64)
    bary = np.asarray(bary, dtype=np.float64)
    fn = mesh.face_normals[face]
    corner = vertex_normals(mesh)[np.asarray(mesh.faces)[face]]  # (n, 3, 3)
    sign = np.where(np.einsum("ijk,ik->ij", corner, fn) < 0, -1.0, 1.0)
    normal = np.einsum("ij,ijk->ik", bary * sign, corner)
    length = np.linalg.norm(normal, axis=1)
    weak = length < 1e-6
    normal[weak] = fn[weak]
    normal[~weak] /= length[~weak, None]
    flip = np.einsum("ij,ij->i", normal, fn) < 0
    normal[flip] = -normal[flip]
    return normal
