"""Barriers on a surface: open boundaries and sharp feature curves (Hu et al. 2016, section 5.3).

Points sampled along these curves stop tiles from moving across them; a
sharp feature is a two-sided barrier, a boundary a one-sided one.
"""

from __future__ import annotations

import numpy as np
import trimesh


def directed_edges(faces) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Every face's three directed edges and the undirected edge each is.

    Parameters
    ----------
    faces : (F, 3) int

    Returns
    -------
    directed : (3F, 2) int
        ``(a, b)``, ``(b, c)``, ``(c, a)`` of every face in turn.
    owner : (3F,) int
        The face of each directed edge.
    edge : (3F,) int
        Index into `unique`.
    unique : (e, 2) int
        Sorted vertex pairs, in lexicographic order.
    """
    faces = np.asarray(faces, dtype=np.int64)
    directed = np.stack([faces, np.roll(faces, -1, axis=1)], axis=2).reshape(-1, 2)
    owner = np.repeat(np.arange(len(faces)), 3)
    lo, hi = directed.min(axis=1), directed.max(axis=1)
    n = int(hi.max()) + 1 if len(hi) else 1
    keys, edge = np.unique(lo * n + hi, return_inverse=True)  # V^2 < 2^63 for any mesh that fits in memory
    return directed, owner, edge.ravel(), np.stack([keys // n, keys % n], axis=1)


def edge_use(faces) -> tuple[np.ndarray, np.ndarray]:
    """Unique undirected edges of a triangle list and how many faces use each.

    Parameters
    ----------
    faces : (F, 3) int

    Returns
    -------
    edges : (e, 2) int
        Sorted vertex pairs, in lexicographic order.
    count : (e,) int
    """
    _, _, edge, unique = directed_edges(faces)
    return unique, np.bincount(edge, minlength=len(unique))


def boundary_edges(mesh: trimesh.Trimesh) -> np.ndarray:
    """Edges used by exactly one face, ``(e, 2) int`` vertex indices."""
    edges, count = edge_use(mesh.faces)
    return edges[count == 1]


def feature_edges(mesh: trimesh.Trimesh, angle_deg: float = 60.0) -> np.ndarray:
    """Interior edges whose dihedral angle exceeds ``angle_deg``, ``(f, 2) int``.

    The angle is the one between the two face normals (0 on a flat sheet).
    Where the two faces are wound inconsistently (a non-orientable mesh, or
    a seam of one), the unsigned angle ``arccos(|n1 . n2|)`` is used, so the
    orientation flip itself does not count as a crease.  Edges with more
    than two faces (non-manifold) are features when any pair of their faces
    makes such an angle.
    """
    directed, owner, inverse, edges = directed_edges(mesh.faces)
    count = np.bincount(inverse, minlength=len(edges))
    order = np.argsort(inverse, kind="stable")
    start = np.concatenate([[0], np.cumsum(count)[:-1]])
    normals = mesh.face_normals
    sharp = np.zeros(len(edges), dtype=bool)
    limit = np.cos(np.radians(angle_deg))
    for i in range(1, count.max() if len(count) else 1):  # pair the first use with every other use
        has = count > i
        a, b = order[start[has]], order[start[has] + i]
        dot = np.einsum("ij,ij->i", normals[owner[a]], normals[owner[b]])
        same_direction = directed[a, 0] == directed[b, 0]
        dot = np.where(same_direction, np.abs(dot), dot)
        sharp[np.flatnonzero(has)[dot < limit]] = True
    return edges[sharp & (count >= 2)]


def barrier_segments(mesh: trimesh.Trimesh, feature_angle: float = 60.0) -> np.ndarray:
    """Boundary and sharp-feature edges as 3D segments, ``(s, 2, 3) float``."""
    edges = np.concatenate([boundary_edges(mesh), feature_edges(mesh, feature_angle)])
    return np.asarray(mesh.vertices)[edges].reshape(-1, 2, 3)


def sample_segments(segments, spacing: float) -> np.ndarray:
    """Points along segments at most ``spacing`` apart, endpoints included, ``(b, 3)``.

    Each segment of length ``L`` gets ``ceil(L / spacing)`` equal pieces.
    Endpoints shared by several segments appear once.
    """
    segments = np.asarray(segments, dtype=np.float64).reshape(-1, 2, 3)
    if not spacing > 0:
        raise ValueError(f"spacing must be positive, got {spacing}")
    if len(segments) == 0:
        return np.zeros((0, 3))
    length = np.linalg.norm(segments[:, 1] - segments[:, 0], axis=1)
    pieces = np.maximum(1, np.ceil(length / spacing - 1e-9)).astype(np.int64)
    inner = pieces - 1
    seg = np.repeat(np.arange(len(segments)), inner)
    step = np.arange(inner.sum()) - np.repeat(np.cumsum(inner) - inner, inner) + 1
    t = (step / pieces[seg])[:, None]
    interior = segments[seg, 0] * (1 - t) + segments[seg, 1] * t
    ends = np.unique(segments.reshape(-1, 3), axis=0)
    return np.concatenate([ends, interior])


def boundary_loops(mesh: trimesh.Trimesh) -> list[np.ndarray]:
    """Ordered boundary loops, each ``(k, 3)`` vertex positions (not closed).

    A boundary vertex with more than two boundary edges (two holes touching
    at a vertex) is passed through once per visit, so such loops are split
    where they touch.
    """
    edges = boundary_edges(mesh)
    if len(edges) == 0:
        return []
    nxt: dict[int, list[int]] = {}
    for a, b in edges:
        nxt.setdefault(int(a), []).append(int(b))
        nxt.setdefault(int(b), []).append(int(a))
    used: set[tuple[int, int]] = set()
    loops = []
    for a, b in edges:
        e = (int(a), int(b))
        if e in used:
            continue
        used.add(e)
        loop, cur = [e[0]], e[1]
        while cur != loop[0]:
            loop.append(cur)
            options = [w for w in nxt[cur] if (min(cur, w), max(cur, w)) not in used]
            if not options:
                break
            w = options[0]
            used.add((min(cur, w), max(cur, w)))
            cur = w
        loops.append(np.asarray(mesh.vertices)[loop])
    return loops
