"""Headless PNG pictures of surface mosaics: a numpy z-buffer rasteriser.

No display, no GPU, no OpenGL: triangles are projected with a perspective
camera, rasterised in vectorised batches (grouped by screen size), resolved
with a depth buffer and shaded with Lambert + ambient + a faint Blinn-Phong
highlight, at twice the output resolution and averaged down (antialiasing).
"""

from __future__ import annotations

import os
from pathlib import Path

import cv2
import numpy as np
import trimesh

from mosaic2d.io.render import write_png as _write_rgb_png

from .mesh import vertex_normals
from .tilemesh import tile_slabs

BACKGROUND = (255, 255, 255)
FOV_DEG = 30.0
FILL = 0.9  # share of the picture's width or height the object spans
DEFAULT_VIEW = (35.0, 25.0)  # azimuth, elevation in degrees; y is up


def view_axes(view=None) -> np.ndarray:
    """Camera axes for ``view = (azimuth_deg, elevation_deg)``, ``(3, 3)``: rows right, up, forward.

    The camera looks from ``view`` (around the y (up) axis; default a 3/4
    view) toward the object: forward points from the eye into the scene.
    """
    azimuth, elevation = np.radians(DEFAULT_VIEW if view is None else view)
    forward = -np.array([np.sin(azimuth) * np.cos(elevation), np.sin(elevation), np.cos(azimuth) * np.cos(elevation)])
    right = np.cross(forward, [0.0, 1.0, 0.0])
    if np.linalg.norm(right) < 1e-9:  # looking straight down or up
        right = np.array([1.0, 0.0, 0.0])
    right /= np.linalg.norm(right)
    return np.stack([right, np.cross(right, forward), forward])


def camera(center, radius: float, view=None) -> tuple[np.ndarray, np.ndarray]:
    """Eye position ``(3,)`` and world-to-camera rotation ``(3, 3)`` (rows: right, up, forward).

    ``view = (azimuth_deg, elevation_deg)`` around the y (up) axis, default
    a 3/4 view; the distance fits a sphere of ``radius`` into the field of view.
    """
    rotation = view_axes(view)
    eye = np.asarray(center, dtype=np.float64) - rotation[2] * radius / np.sin(np.radians(FOV_DEG) / 2) * 1.05
    return eye, rotation


def render(mesh: trimesh.Trimesh, tiles, colours, *, size=(1024, 1024), view=None,
           base_colour=(150, 150, 150), normals=None, thickness: float | None = None,
           lift: float | None = None, supersample: int = 2) -> np.ndarray:
    """Picture of a mesh with its tiles drawn as slabs, ``(H, W, 3) uint8``.

    Parameters
    ----------
    mesh : trimesh.Trimesh
        The base surface, smooth-shaded in ``base_colour``.
    tiles : list of (k, 3) float
        Planar outlines in 3D, counter-clockwise seen from the tile normal.
    colours : (t, 3) uint8
    size : (width, height)
    view : (azimuth_deg, elevation_deg), optional
        Camera direction around the y axis; default a 3/4 view.  The camera
        is placed to see the bounding sphere of the mesh, then the picture is
        zoomed to the projected bounding box.
    normals : (t, 3) float, optional
        Tile normals (default: each polygon's plane normal).
    thickness, lift : float, optional
        Slab dimensions (see `tilemesh.tile_slabs`).
    supersample : int
        Rendering scale before averaging down.
    """
    width, height = (int(s) for s in size)
    colours = np.asarray(colours, dtype=np.float64).reshape(-1, 3)
    if len(colours) != len(tiles):
        raise ValueError(f"{len(tiles)} tiles but {len(colours)} colours")
    eye, rotation, radius, light = _lit_camera(mesh, view)
    base_tri, base_n, closed, base_side = _base(mesh)
    base_rgb = np.broadcast_to(np.asarray(base_colour, dtype=np.float64), base_tri.shape)

    slab, owner = tile_slabs(tiles, normals, thickness=thickness, lift=lift, bottom=False)
    slab_n = np.cross(slab[:, 1] - slab[:, 0], slab[:, 2] - slab[:, 0])
    slab_n /= np.maximum(np.linalg.norm(slab_n, axis=1, keepdims=True), 1e-300)
    slab_n = np.repeat(slab_n[:, None], 3, axis=1)
    slab_rgb = np.repeat(colours[owner][:, None], 3, axis=1)

    shaded = []
    for tri, nrm, rgb, cull, side in ((base_tri, base_n, base_rgb, closed, base_side),
                                      (slab, slab_n, slab_rgb, True, 1.0)):
        keep, nrm, view_dir = _facing(tri, nrm, eye, cull, side)
        shaded.append((tri[keep], _shade(rgb[keep], nrm, view_dir, light)))
    triangles = np.concatenate([s[0] for s in shaded])
    corner_rgb = np.concatenate([s[1] for s in shaded])
    scale = max(1, int(supersample))
    image = _draw(triangles, corner_rgb, eye, rotation, radius, (width * scale, height * scale), BACKGROUND)
    image = image.reshape(height, scale, width, scale, 3).mean(axis=(1, 3))
    return np.clip(np.rint(image), 0, 255).astype(np.uint8)


def render_textured(mesh: trimesh.Trimesh, corner_uv, texture, *, size=(1024, 1024), view=None, supersample: int = 2
                    ) -> np.ndarray:
    """Picture of a textured mesh (a baked mosaic, `surface.atlas.bake`), ``(H, W, 3) uint8``.

    The same camera and lighting as `render`; the texture is sampled
    bilinearly per pixel at the interpolated texture coordinates (affine in
    screen space: the error against perspective-correct interpolation
    shrinks with the triangles' size on screen).

    Parameters
    ----------
    mesh : trimesh.Trimesh
        The surface, welded (its smooth normals do not break at UV seams).
    corner_uv : (F, 3, 2) float
        Texture coordinates of every face corner, ``v`` up (`surface.atlas.Atlas.corner_uv`).
    texture : (Ht, Wt, 3) uint8
        Row 0 is ``v = 1``.
    size, view, supersample
        As in `render`.
    """
    width, height = (int(s) for s in size)
    texture = np.asarray(texture)
    eye, rotation, radius, light = _lit_camera(mesh, view)
    tri, nrm, closed, side = _base(mesh)
    keep, nrm, view_dir = _facing(tri, nrm, eye, closed, side)
    intensity, highlight = _lighting(nrm, view_dir, light)
    corner_uv = np.asarray(corner_uv, dtype=np.float64).reshape(-1, 3, 2)[keep]
    values = np.concatenate([intensity[..., None], highlight[..., None], corner_uv, np.ones_like(intensity)[..., None]],
                            axis=2)
    scale = max(1, int(supersample))
    w, h = width * scale, height * scale
    pixels = _draw(tri[keep], values, eye, rotation, radius, (w, h), (0.0, 0.0, 0.0, 0.0, 0.0))
    th, tw = texture.shape[:2]
    tx = (pixels[..., 2] * tw - 0.5).astype(np.float32)
    ty = ((1.0 - pixels[..., 3]) * th - 0.5).astype(np.float32)
    colour = cv2.remap(texture, tx, ty, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE).astype(np.float64)
    lit = np.clip(colour * pixels[..., :1] + pixels[..., 1:2], 0.0, 255.0)
    drawn = pixels[..., 4:5]  # 1 inside the object, 0 on the background
    image = lit * drawn + np.asarray(BACKGROUND, dtype=np.float64) * (1.0 - drawn)
    image = image.reshape(height, scale, width, scale, 3).mean(axis=(1, 3))
    return np.clip(np.rint(image), 0, 255).astype(np.uint8)


def _lit_camera(mesh: trimesh.Trimesh, view) -> tuple[np.ndarray, np.ndarray, float, np.ndarray]:
    """Eye, rotation and bounding-sphere radius of the camera on ``mesh``, and the light direction."""
    vertices = np.asarray(mesh.vertices, dtype=np.float64)
    center = 0.5 * (vertices.min(axis=0) + vertices.max(axis=0))
    radius = float(np.linalg.norm(vertices - center, axis=1).max())
    eye, rotation = camera(center, radius, view)
    light = rotation.T @ np.array([-0.4, 0.6, -0.7])  # from the upper left, behind the camera
    return eye, rotation, radius, light / np.linalg.norm(light)


def _base(mesh: trimesh.Trimesh) -> tuple[np.ndarray, np.ndarray, bool, float]:
    """The base surface's triangles ``(F, 3, 3)``, smooth corner normals ``(F, 3, 3)``, whether to
    cull its back faces, and the side that faces out (+1, or -1 for an inward-wound closed mesh)."""
    base_n = vertex_normals(mesh)[np.asarray(mesh.faces)]  # (F, 3, 3) smooth shading
    flip = np.einsum("fcj,fj->fc", base_n, mesh.face_normals) < 0  # non-orientable: corners agree with the face
    base_n = np.where(flip[..., None], -base_n, base_n)
    # back faces of a closed, consistently wound mesh are hidden (inward-wound ones: the others)
    closed = bool(mesh.is_watertight and mesh.is_winding_consistent)
    return mesh.triangles, base_n, closed, -1.0 if closed and mesh.volume < 0 else 1.0


def _facing(tri, nrm, eye, cull: bool, side: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Triangles kept by back-face culling ``(m,) bool``, with their corner normals turned toward
    the eye and the unit directions from their corners to the eye (both ``(k, 3, 3)``)."""
    view_dir = eye - tri  # (m, 3, 3) towards the eye
    view_dir /= np.linalg.norm(view_dir, axis=2, keepdims=True)
    facing = np.einsum("mj,mj->m", np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), view_dir[:, 0])
    keep = side * facing > 0 if cull else np.ones(len(tri), dtype=bool)
    nrm, view_dir = nrm[keep], view_dir[keep]
    # two-sided: a normal facing away from the eye is flipped (open or non-orientable meshes)
    return keep, np.where((np.einsum("mcj,mcj->mc", nrm, view_dir) < 0)[..., None], -nrm, nrm), view_dir


def _draw(triangles, values, eye, rotation, radius: float, shape, background) -> np.ndarray:
    """Perspective projection of ``(m, 3, 3)`` triangles and their corner values ``(m, 3, k)``,
    zoomed to their projected bounding box and rasterised into a ``(h, w, k)`` image (``shape = (w, h)``)."""
    w, h = shape
    cam = (triangles - eye) @ rotation.T  # (m, 3, 3) camera coordinates, z forward
    z = cam[..., 2]
    ok = np.all(z > 1e-6 * radius, axis=1)
    focal = 0.5 * min(w, h) / np.tan(np.radians(FOV_DEG) / 2)
    screen = np.stack([focal * cam[..., 0] / z, -focal * cam[..., 1] / z], axis=-1)[ok]
    # zoom and centre the picture on the projected bounding box (a crop of the perspective view)
    lo, hi = screen.reshape(-1, 2).min(axis=0), screen.reshape(-1, 2).max(axis=0)
    zoom = FILL * min(w / max(hi[0] - lo[0], 1e-12), h / max(hi[1] - lo[1], 1e-12))
    screen = (screen - 0.5 * (lo + hi)) * zoom + [0.5 * w, 0.5 * h]
    return rasterise(screen, 1.0 / z[ok], values[ok], (h, w), background)


def _lighting(normal, view_dir, light) -> tuple[np.ndarray, np.ndarray]:
    """Per corner: the diffuse factor (ambient + Lambert + a little light from the eye, so faces
    turned from the key light keep their shape) and a faint Blinn-Phong highlight in 0..255, ``(m, 3)`` each."""
    lambert = np.clip(np.einsum("mcj,j->mc", normal, light), 0.0, None)
    half = view_dir + light
    half /= np.maximum(np.linalg.norm(half, axis=2, keepdims=True), 1e-12)
    specular = np.clip(np.einsum("mcj,mcj->mc", normal, half), 0.0, None) ** 40
    fill = np.clip(np.einsum("mcj,mcj->mc", normal, view_dir), 0.0, None)
    return 0.28 + 0.62 * lambert + 0.18 * fill, 255.0 * 0.12 * specular


def _shade(rgb, normal, view_dir, light) -> np.ndarray:
    """Lambert + ambient + faint Blinn-Phong highlight per corner, ``(m, 3, 3)`` in 0..255."""
    intensity, highlight = _lighting(normal, view_dir, light)
    return np.clip(rgb * intensity[..., None] + highlight[..., None], 0.0, 255.0)


def rasterise(screen, inv_depth, corner_values, shape, background=BACKGROUND, *, budget: int = 4_000_000
              ) -> np.ndarray:
    """Z-buffered, Gouraud-interpolated triangles, ``(H, W, k) float`` (colours: ``k = 3``).

    Parameters
    ----------
    screen : (m, 3, 2) float
        Pixel coordinates ``(x, y)`` of the corners (pixel ``(r, c)`` covers
        ``[c, c + 1) x [r, r + 1)``; it is sampled at its centre).
    inv_depth : (m, 3) float
        ``1 / z``; the nearest fragment (largest) wins.  Interpolated linearly
        in screen space, which is exact for ``1 / z`` under perspective.
    corner_values : (m, 3, k) float
        Values at the corners (colours, or anything to interpolate).
    shape : (H, W)
    budget : int
        Candidate pixels per vectorised batch (memory bound).

    Notes
    -----
    Triangles are grouped by the width and height of their screen bounding
    box (exact up to 16 pixels, then rounded up to a power of two); each
    group tests every pixel of a fixed-size box per triangle at once.
    """
    h, w = shape
    depth = np.full(h * w, -np.inf)
    channels = corner_values.shape[2]
    colour = np.empty((h * w, channels))
    colour[:] = background
    lo = np.floor(screen.min(axis=1) - 0.5).astype(np.int64) + 1  # first pixel centre inside the box
    hi = np.floor(screen.max(axis=1) - 0.5).astype(np.int64)
    lo = np.maximum(lo, 0)
    hi = np.minimum(hi, [w - 1, h - 1])
    visible = (hi >= lo).all(axis=1)
    p0 = screen[:, 0]
    e1, e2 = screen[:, 1] - p0, screen[:, 2] - p0
    det = e1[:, 0] * e2[:, 1] - e2[:, 0] * e1[:, 1]
    visible &= np.abs(det) > 1e-12
    inv_det = 1.0 / np.where(visible, det, 1.0)
    fragments = []
    box_w, box_h = (_box_size(hi[:, k] - lo[:, k] + 1) for k in (0, 1))
    key = np.where(visible, box_w * (4 * max(w, h)) + box_h, -1)
    for group in np.unique(key[key >= 0]):
        bw, bh = int(group // (4 * max(w, h))), int(group % (4 * max(w, h)))
        oy, ox = np.divmod(np.arange(bw * bh), bw)
        members = np.flatnonzero(key == group)
        for chunk in np.array_split(members, len(members) * bw * bh // budget + 1):
            if len(chunk) == 0:
                continue
            x = lo[chunk, 0, None] + ox  # (t, bw * bh)
            y = lo[chunk, 1, None] + oy
            inside = (x <= hi[chunk, 0, None]) & (y <= hi[chunk, 1, None])
            dx, dy = x + 0.5 - p0[chunk, 0, None], y + 0.5 - p0[chunk, 1, None]
            b1 = (dx * e2[chunk, 1, None] - e2[chunk, 0, None] * dy) * inv_det[chunk, None]
            b2 = (e1[chunk, 0, None] * dy - dx * e1[chunk, 1, None]) * inv_det[chunk, None]
            inside &= (b1 >= -1e-9) & (b2 >= -1e-9) & (b1 + b2 <= 1 + 1e-9)
            t, k = np.nonzero(inside)
            tri = chunk[t]
            bary = np.stack([1.0 - b1[t, k] - b2[t, k], b1[t, k], b2[t, k]], axis=1)
            fragments.append((y[t, k] * w + x[t, k], np.einsum("ij,ij->i", bary, inv_depth[tri]), tri, bary))
    if not fragments:
        return colour.reshape(h, w, channels)
    pixel = np.concatenate([f[0] for f in fragments])
    z = np.concatenate([f[1] for f in fragments])
    tri = np.concatenate([f[2] for f in fragments])
    bary = np.concatenate([f[3] for f in fragments])
    np.maximum.at(depth, pixel, z)
    win = z >= depth[pixel]
    colour[pixel[win]] = np.einsum("ij,ijk->ik", bary[win], corner_values[tri[win]])
    return colour.reshape(h, w, channels)


def _box_size(extent: np.ndarray) -> np.ndarray:
    """Bounding-box extents grouped: exact up to 16, else the next power of two."""
    extent = np.maximum(extent, 1)
    return np.where(extent <= 16, extent, 2 ** np.ceil(np.log2(extent)).astype(np.int64))


def write_png(path: str | os.PathLike, image) -> Path:
    """Write an ``(H, W, 3) uint8`` RGB image as PNG, atomically (`mosaic2d.io.render.write_png`)."""
    image = np.asarray(image)
    if image.ndim != 3 or image.shape[2] != 3 or image.dtype != np.uint8:
        raise ValueError(f"image must be (H, W, 3) uint8, got {image.shape} {image.dtype}")
    return _write_rgb_png(image, path)
