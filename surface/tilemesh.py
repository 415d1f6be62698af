"""Triangle meshes of surface tiles: planar polygons in 3D made into thin slabs.

A surface tile is a planar polygon in the tangent plane at its centre
(Hu et al. 2016, section 5); for pictures and models it is extruded into a
thin slab lifted slightly off the surface along its normal (section 7).
"""

from __future__ import annotations

import numpy as np
import shapely


def plane_frame(normal) -> tuple[np.ndarray, np.ndarray]:
    """Unit tangents ``u, v`` with ``u x v = normal``, for ``(3,)`` or ``(t, 3)`` normals."""
    n = np.asarray(normal, dtype=np.float64)
    helper = np.where(np.abs(n[..., :1]) < 0.9, [1.0, 0, 0], [0, 1.0, 0])
    u = np.cross(n, helper)
    u /= np.linalg.norm(u, axis=-1, keepdims=True)
    return u, np.cross(n, u)


def _area_vectors(tiles) -> np.ndarray:
    """Half the summed corner cross products of each polygon, ``(t, 3)``: area times unit normal."""
    points, tile, nxt = _ragged(tiles)
    cross = np.cross(points, points[nxt])
    return 0.5 * np.stack([np.bincount(tile, weights=cross[:, k], minlength=len(tiles)) for k in range(3)], axis=1)


def tile_normals(tiles) -> np.ndarray:
    """Unit plane normals of ``(k, 3)`` polygons (Newell's method), ``(t, 3)``; CCW seen from them."""
    vector = _area_vectors(tiles)
    length = np.linalg.norm(vector, axis=1, keepdims=True)
    if np.any(~(length > 0)):
        raise ValueError("degenerate tile polygon (no area)")
    return vector / length


def _ragged(tiles) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """All tile corners ``(N, 3)``, the tile of each ``(N,)`` and the next corner in its ring ``(N,)``."""
    counts = np.array([len(t) for t in tiles], dtype=np.int64)
    if np.any(counts < 3):
        raise ValueError("every tile polygon needs at least 3 corners")
    points = np.concatenate([np.asarray(t, dtype=np.float64).reshape(-1, 3) for t in tiles])
    owner = np.repeat(np.arange(len(tiles)), counts)
    start = np.cumsum(counts) - counts
    nxt = np.arange(len(points)) + 1
    nxt[start + counts - 1] = start
    return points, owner, nxt


def triangulate_tiles(tiles, normals=None) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Triangulate planar (possibly concave) 3D polygons in their own planes.

    Each polygon is expressed in a 2D frame of its plane, triangulated with
    shapely's constrained Delaunay triangulation and mapped back.

    Parameters
    ----------
    tiles : list of (k, 3) float
    normals : (t, 3) float, optional
        Default `tile_normals`.  A polygon clockwise as seen from its given
        normal is reversed.

    Returns
    -------
    corners : (N, 3) float
        All outlines, projected onto their planes, each counter-clockwise seen from its normal.
    nxt : (N,) int
        The next corner along each outline.
    triangles : (m, 3, 3) float
        Counter-clockwise seen from the normal.
    owner : (m,) int
        The tile of each triangle.
    """
    normals = tile_normals(tiles) if normals is None else np.asarray(normals, dtype=np.float64).reshape(-1, 3)
    if len(normals) != len(tiles):
        raise ValueError(f"{len(tiles)} tiles but {len(normals)} normals")
    normals = normals / np.linalg.norm(normals, axis=1, keepdims=True)
    points, tile, nxt = _ragged(tiles)
    counts = np.bincount(tile, minlength=len(tiles))
    u, v = plane_frame(normals)
    origin = np.stack([np.bincount(tile, weights=points[:, k]) for k in range(3)], axis=1) / counts[:, None]
    rel = points - origin[tile]
    xy = np.stack([np.einsum("ij,ij->i", rel, u[tile]), np.einsum("ij,ij->i", rel, v[tile])], axis=1)
    signed = np.bincount(tile, weights=xy[:, 0] * xy[nxt, 1] - xy[nxt, 0] * xy[:, 1], minlength=len(tiles))
    reverse = signed[tile] < 0  # walk those rings backwards: corner i becomes start + end - i
    start = np.cumsum(counts) - counts
    index = np.arange(len(points))
    index = np.where(reverse, 2 * start[tile] + counts[tile] - 1 - index, index)
    xy = xy[index]
    rings = shapely.linearrings(xy, indices=tile)
    polygons = shapely.polygons(rings)
    invalid = ~shapely.is_valid(polygons)
    polygons[invalid] = shapely.make_valid(polygons[invalid])
    parts, owner = shapely.get_parts(shapely.constrained_delaunay_triangles(polygons), return_index=True)
    c = shapely.get_coordinates(shapely.get_exterior_ring(parts)).reshape(-1, 4, 2)[:, :3]
    cross = (c[:, 1, 0] - c[:, 0, 0]) * (c[:, 2, 1] - c[:, 0, 1]) - (c[:, 1, 1] - c[:, 0, 1]) * (c[:, 2, 0] - c[:, 0, 0])
    c[cross < 0] = c[cross < 0][:, ::-1]
    triangles = origin[owner, None] + c[..., :1] * u[owner, None] + c[..., 1:] * v[owner, None]
    corners = origin[tile] + xy[:, :1] * u[tile] + xy[:, 1:] * v[tile]
    return corners, nxt, triangles, owner


def tile_areas(tiles) -> np.ndarray:
    """Areas of planar 3D polygons, ``(t,)``."""
    return np.linalg.norm(_area_vectors(tiles), axis=1) if len(tiles) else np.zeros(0)


#: Slab thickness and its lift off the tile plane, as fractions of each tile's own size (square root of its area).
SLAB_THICKNESS = 0.06
SLAB_LIFT = 0.01


def tile_slabs(tiles, normals=None, *, thickness: float | None = None, lift: float | None = None,
               bottom: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """Every tile as a closed slab: top, bottom and side walls, outward normals.

    The bottom face is the polygon moved ``lift`` along the tile normal, the
    top one ``lift + thickness``.

    Parameters
    ----------
    tiles : list of (k, 3) float
    normals : (t, 3) float, optional
    thickness, lift : float, optional
        Default :data:`SLAB_THICKNESS` and :data:`SLAB_LIFT` of each tile's
        own size, so that the collision test (:data:`surface.collision.SLAB`)
        covers every slab.
    bottom : bool
        Include the bottom faces (a picture never sees them).

    Returns
    -------
    triangles : (m, 3, 3) float
        Unshared corners, counter-clockwise seen from outside.
    tile : (m,) int
        The tile each triangle belongs to.
    """
    if len(tiles) == 0:
        return np.zeros((0, 3, 3)), np.zeros(0, dtype=np.int64)
    normals = tile_normals(tiles) if normals is None else np.asarray(normals, dtype=np.float64).reshape(-1, 3)
    normals = normals / np.linalg.norm(normals, axis=1, keepdims=True)
    size = np.sqrt(tile_areas(tiles))
    thickness = SLAB_THICKNESS * size if thickness is None else np.full(len(tiles), float(thickness))
    lift = SLAB_LIFT * size if lift is None else np.full(len(tiles), float(lift))
    corners, nxt, caps, cap_owner = triangulate_tiles(tiles, normals)
    _, tile, _ = _ragged(tiles)
    low = normals[tile] * lift[tile, None]
    high = normals[tile] * (lift + thickness)[tile, None]
    a, b = corners, corners[nxt]
    walls = np.concatenate([np.stack([a + low, b + low, b + high], axis=1),
                            np.stack([a + low, b + high, a + high], axis=1)])
    pieces = [caps + (normals * (lift + thickness)[:, None])[cap_owner, None], walls]
    owners = [cap_owner, np.concatenate([tile, tile])]
    if bottom:
        pieces.append(caps[:, ::-1] + (normals * lift[:, None])[cap_owner, None])
        owners.append(cap_owner)
    return np.concatenate(pieces), np.concatenate(owners)
