"""A UV atlas of the base mesh (xatlas) and the mosaic baked into its texture.

The paper shows surface mosaics as extruded tiles (Hu et al. 2016,
section 7); a textured model is what 3D tools take: the base mesh is cut
into charts and parametrised by xatlas, and every tile, with the grout
between tiles, is painted into one texture image.

The bake works on the tiles' footprints: each tile (a planar polygon on
its tangent plane) is projected orthogonally onto the plane of every
mesh face under it, clipped to the face (shapely), mapped into the atlas
through the face's barycentric coordinates and filled with OpenCV at a
few times the texture resolution; averaging down antialiases the tile
edges. Texels outside every chart take the colour of the nearest texel
inside one, so bilinear filtering and mipmaps never pull background
across a seam.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
import shapely
import trimesh
import xatlas
from scipy import ndimage
from scipy.spatial import cKDTree

#: Default colour of the grout between tiles (a light cement grey), RGB.
GROUT = (212, 208, 200)

#: Fixed-point bits of the pixel coordinates passed to OpenCV (1/16 pixel).
SHIFT = 4


@dataclass(frozen=True)
class Atlas:
    """A mesh cut along its UV seams, with one texture coordinate per vertex.

    Attributes
    ----------
    vertices : (V, 3) float
        Positions; a vertex of the base mesh on a seam appears once per chart.
    faces : (F, 3) int
        The base mesh's faces, in its order.
    uv : (V, 2) float
        Texture coordinates in [0, 1], ``v`` up (row ``(1 - v) * height``).
    source : (V,) int
        The base-mesh vertex each vertex copies.
    """

    vertices: np.ndarray
    faces: np.ndarray
    uv: np.ndarray
    source: np.ndarray

    @property
    def corner_uv(self) -> np.ndarray:
        """Texture coordinates of every face corner, ``(F, 3, 2)``."""
        return self.uv[self.faces]

    def mesh(self) -> trimesh.Trimesh:
        """The cut mesh (no visual)."""
        return trimesh.Trimesh(self.vertices, self.faces, process=False)


def uv_atlas(mesh: trimesh.Trimesh, *, resolution: int = 2048, padding: int | None = None) -> Atlas:
    """Parametrise ``mesh`` with xatlas into a square texture of ``resolution`` texels.

    Parameters
    ----------
    mesh : trimesh.Trimesh
    resolution : int
        Texture width and height the charts are packed for.
    padding : int, optional
        Texels between charts (default ``resolution // 256``, at least 2).

    Returns
    -------
    Atlas
        UVs scaled into the unit square keeping the packed atlas's aspect ratio.
    """
    atlas = xatlas.Atlas()
    atlas.add_mesh(np.asarray(mesh.vertices, dtype=np.float32), np.asarray(mesh.faces, dtype=np.uint32))
    pack = xatlas.PackOptions()
    pack.resolution = int(resolution)
    pack.padding = max(2, int(resolution) // 256) if padding is None else int(padding)
    atlas.generate(pack_options=pack)
    source, faces, uv = atlas.get_mesh(0)
    side = max(atlas.width, atlas.height)
    uv = uv.astype(np.float64) * np.array([atlas.width, atlas.height]) / side
    source = source.astype(np.int64)
    return Atlas(np.asarray(mesh.vertices, dtype=np.float64)[source], faces.astype(np.int64), uv, source)


def uv_pixels(uv, size: int) -> np.ndarray:
    """Texture coordinates ``(..., 2)`` as pixel coordinates ``(x, y)`` of a ``size`` image (``v`` up)."""
    uv = np.asarray(uv, dtype=np.float64)
    return np.stack([uv[..., 0] * size, (1.0 - uv[..., 1]) * size], axis=-1)


def footprints(atlas: Atlas, tiles, normals) -> tuple[np.ndarray, np.ndarray]:
    """Every tile's footprint in the atlas: its pieces on the faces under it, in UV.

    A tile lies over a face when its polygon, projected orthogonally onto
    the face's plane, meets the face; faces turned away from the tile
    (normals more than 75 degrees apart) or farther from its plane than its
    radius (the other side of a thin part) are not under it.

    Parameters
    ----------
    atlas : Atlas
    tiles : list of (k, 3) float
        Planar tile outlines in 3D.
    normals : (t, 3) float
        Unit tile normals.

    Returns
    -------
    pieces : (m,) shapely Polygon
        In UV coordinates.
    owner : (m,) int
        The tile of each piece.
    """
    normals = np.asarray(normals, dtype=np.float64).reshape(-1, 3)
    if len(tiles) == 0:
        return np.zeros(0, dtype=object), np.zeros(0, dtype=np.int64)
    tri = atlas.vertices[atlas.faces]  # (F, 3, 3)
    centroid = tri.mean(axis=1)
    face_radius = np.linalg.norm(tri - centroid[:, None], axis=2).max(axis=1)
    centers = np.array([np.mean(t, axis=0) for t in tiles])
    tile_radius = np.array([np.linalg.norm(t - c, axis=1).max() for t, c in zip(tiles, centers)])
    near = cKDTree(centroid).query_ball_point(centers, tile_radius + face_radius.max())
    tile = np.repeat(np.arange(len(tiles)), [len(f) for f in near])
    face = np.concatenate([np.asarray(f, dtype=np.int64) for f in near])
    e1 = tri[:, 1] - tri[:, 0]
    e2 = tri[:, 2] - tri[:, 0]
    face_n = np.cross(e1, e2)
    double_area = np.linalg.norm(face_n, axis=1)
    face_n /= np.maximum(double_area, 1e-300)[:, None]
    height = np.einsum("ij,ij->i", centroid[face] - centers[tile], normals[tile])
    keep = (np.einsum("ij,ij->i", face_n[face], normals[tile]) > np.cos(np.radians(75))) & \
        (np.abs(height) <= tile_radius[tile]) & (double_area[face] > 0)
    tile, face = tile[keep], face[keep]
    # face frame: x along e1, y in the face plane; corners at (0, 0), (|e1|, 0), (e2.x, e2.y)
    x_axis = e1 / np.linalg.norm(e1, axis=1, keepdims=True)
    y_axis = np.cross(face_n, x_axis)
    counts = np.array([len(t) for t in tiles])
    start = np.cumsum(counts) - counts
    n_corners = counts[tile]  # every (tile, face) pair repeats its tile's corners
    pair = np.repeat(np.arange(len(tile)), n_corners)
    corner = start[tile][pair] + np.arange(n_corners.sum()) - np.repeat(np.cumsum(n_corners) - n_corners, n_corners)
    points = np.concatenate([np.asarray(t, dtype=np.float64) for t in tiles])[corner] - tri[face[pair], 0]
    xy = np.stack([np.einsum("ij,ij->i", points, x_axis[face[pair]]),
                   np.einsum("ij,ij->i", points, y_axis[face[pair]])], axis=1)
    outlines = shapely.make_valid(shapely.polygons(shapely.linearrings(xy, indices=pair)))
    corners2 = np.stack([np.zeros((len(tri), 2)), np.c_[np.linalg.norm(e1, axis=1), np.zeros(len(tri))],
                         np.c_[np.einsum("ij,ij->i", e2, x_axis), np.einsum("ij,ij->i", e2, y_axis)]], axis=1)
    clipped = shapely.intersection(outlines, shapely.polygons(corners2[face]))
    parts, index = shapely.get_parts(clipped, return_index=True)
    polygon = shapely.get_type_id(parts) == 3  # drop the points and segments where a tile only touches a face
    parts, index = parts[polygon], index[polygon]
    coords, ring = shapely.get_coordinates(shapely.get_exterior_ring(parts), return_index=True)
    parts_kept, ring = np.unique(ring, return_inverse=True)  # pieces without coordinates (empty) dropped
    index = index[parts_kept]
    # plane point -> barycentric coordinates of the face -> UV
    f = face[index[ring]]
    used = np.unique(face)
    inverse = np.linalg.inv(np.stack([corners2[used, 1], corners2[used, 2]], axis=2))  # columns: corners 1, 2
    b12 = np.einsum("nij,nj->ni", inverse[np.searchsorted(used, f)], coords)
    bary = np.c_[1.0 - b12.sum(axis=1), b12]
    uv = np.einsum("ni,nij->nj", bary, atlas.uv[atlas.faces[f]])
    pieces = shapely.polygons(shapely.linearrings(uv, indices=ring))
    area = shapely.area(pieces)
    return pieces[area > 0], tile[index][area > 0]


def bake(atlas: Atlas, tiles, normals, colours, *, size: int = 2048, grout=GROUT, supersample: int = 3
         ) -> np.ndarray:
    """The texture of a surface mosaic: tile colours on grout, ``(size, size, 3) uint8``.

    Parameters
    ----------
    atlas : Atlas
    tiles : list of (k, 3) float
        Planar tile outlines in 3D.
    normals : (t, 3) float
        Unit tile normals.
    colours : (t, 3) uint8
        One colour per tile.
    size : int
        Texture width and height.
    grout : (3,) int
        Colour of the surface between tiles.
    supersample : int
        Tiles are filled at this many times the resolution and averaged
        down (the antialiasing of their edges).

    Returns
    -------
    (size, size, 3) uint8
        Row 0 is ``v = 1`` (the image convention of glTF and trimesh).
    """
    colours = np.asarray(colours, dtype=np.uint8).reshape(-1, 3)
    if len(colours) != len(tiles):
        raise ValueError(f"{len(tiles)} tiles but {len(colours)} colours")
    scale = int(supersample)
    big = size * scale
    inside = np.zeros((big, big), np.uint8)
    for corners in cv_fixed(uv_pixels(atlas.corner_uv, big)):
        cv2.fillConvexPoly(inside, corners, 255, lineType=cv2.LINE_8, shift=SHIFT)
    label = np.full((big, big), -1, np.int32)
    pieces, owner = footprints(atlas, tiles, normals)
    tile = np.unique(owner)
    # a tile's pieces on neighbouring faces share edges: merged, they leave no seam inside the tile
    merged = shapely.set_precision(shapely.multipolygons(pieces, indices=np.searchsorted(tile, owner)), 0.1 / big)
    parts, part_owner = shapely.get_parts(merged, return_index=True)
    rings, index = shapely.get_rings(parts, return_index=True)
    coords, ring = shapely.get_coordinates(rings, return_index=True)
    outlines = np.split(cv_fixed(uv_pixels(coords, big)), np.flatnonzero(np.diff(ring)) + 1) if len(coords) else []
    ring_owner = part_owner[index]
    cuts = np.flatnonzero(np.diff(ring_owner)) + 1
    for group in np.split(np.arange(len(outlines)), cuts) if len(outlines) else []:
        # even-odd filling: holes, where a tile has any, stay empty
        cv2.fillPoly(label, [outlines[k] for k in group], int(tile[ring_owner[group[0]]]), lineType=cv2.LINE_8,
                     shift=SHIFT)
    # the islands' edge subsamples that no tile's fill reached but a neighbour's did (the tile and the island are
    # rasterised from polygons that meet at the island's edge to within rounding) take that tile: else a texel
    # the island's edge crosses blends in grout that is not there
    edge = (inside > 0) & (cv2.erode(inside, np.ones((3, 3), np.uint8)) == 0) & (label < 0)
    grown = cv2.dilate(label.astype(np.float32), np.ones((3, 3), np.uint8))  # 3 x 3 maximum; labels exact in float32
    label = np.where(edge, grown.astype(np.int32), label)
    lut = np.vstack([colours, np.asarray(grout, dtype=np.uint8).reshape(1, 3)])  # label -1: grout
    image = np.stack([cv2.resize(lut[label, c], (size, size), interpolation=cv2.INTER_AREA) for c in range(3)],
                     axis=2)
    full = cv2.resize(inside, (size, size), interpolation=cv2.INTER_AREA) == 255
    return pad(image, full)


def pad(image, valid) -> np.ndarray:
    """``image`` with every texel outside ``valid`` given the colour of the nearest valid texel."""
    if not valid.any():
        return image
    _, (rows, cols) = ndimage.distance_transform_edt(~valid, return_indices=True)
    return image[rows, cols]


def cv_fixed(pixels) -> np.ndarray:
    """Pixel coordinates ``(..., 2)`` as OpenCV fixed-point int32 (:data:`SHIFT` fractional bits).

    OpenCV samples pixel ``(r, c)`` at integer coordinates ``(c, r)``, so
    half a pixel is taken off to sample at pixel centres.
    """
    return np.rint((np.asarray(pixels) - 0.5) * (1 << SHIFT)).astype(np.int32)
