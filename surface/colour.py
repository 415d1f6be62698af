"""Tile colours for surface mosaics: from the mesh itself, from a projected image, or from a palette.

The paper colours its surface tiles by hand (Hu et al. 2016, section 7);
here every tile gets one colour from one of three sources:

- the mesh's own colours (`mesh_colours`): its texture or vertex colours,
  averaged over points spread across the tile;
- an image projected orthographically along a view direction
  (`projected_colours`), like a slide projector through the object: the
  image covers the mesh's silhouette bounding box and each tile takes the
  mean colour of the pixels its projected outline covers;
- a palette (`palette_colours`): each tile the palette colour of its shape,
  or one drawn at random (`random_palette_colours`), with the small
  per-tile brightness variation of real tesserae.
"""

from __future__ import annotations

import os

import cv2
import numpy as np
import trimesh

from mosaic2d.errors import InputError
from mosaic2d.io.render import parse_color
from mosaic2d.picture.colour import colour_means

from .atlas import SHIFT, cv_fixed
from .mesh import closest_point
from .render import view_axes

#: Warm and cool stone tones: marble, sandstone, slate, terracotta, jade, ochre...
STONE_PALETTE = np.array([
    (222, 214, 200), (196, 160, 120), (120, 128, 138), (176, 96, 72), (112, 150, 128),
    (200, 168, 88), (150, 120, 150), (92, 112, 150), (230, 190, 170), (150, 160, 100),
], dtype=np.uint8)

#: Named palettes for ``--palette``.
PALETTES = {"stone": STONE_PALETTE}


def parse_palette(spec: str, source: str = "--palette") -> np.ndarray:
    """A palette from a name in :data:`PALETTES` or comma-separated ``#rrggbb`` colours, ``(p, 3) uint8``.

    Raises
    ------
    InputError
        On an unknown name or a malformed colour.
    """
    if spec in PALETTES:
        return PALETTES[spec]
    try:
        return np.array([parse_color(c) for c in spec.split(",")], dtype=np.uint8)
    except ValueError as exc:
        raise InputError(f"{exc}; give #rrggbb colours separated by commas, or one of: {', '.join(PALETTES)}",
                         source) from None


def palette_colours(entries, palette=STONE_PALETTE, rng=None, *, variation: float = 0.08) -> np.ndarray:
    """One colour per tile: palette entry ``entries[i] mod p``, with a little per-tile brightness jitter.

    Parameters
    ----------
    entries : (t,) int
        The palette entry of every tile: its shape (meta-object) index, or a
        random draw (:func:`random_palette_colours`).
    palette : (p, 3) uint8
        Default :data:`STONE_PALETTE`.
    rng : int, numpy.random.Generator or None
    variation : float
        Relative brightness jitter (uniform in ``1 +- variation``).

    Returns
    -------
    (t, 3) uint8
    """
    entries = np.asarray(entries, dtype=np.int64).ravel()
    rng = np.random.default_rng(rng)
    palette = np.asarray(palette, dtype=np.float64).reshape(-1, 3)
    jitter = 1.0 + rng.uniform(-variation, variation, size=(len(entries), 1))
    return np.clip(np.rint(palette[entries % len(palette)] * jitter), 0, 255).astype(np.uint8)


def random_palette_colours(n: int, palette, rng=None, *, variation: float = 0.08) -> np.ndarray:
    """``n`` colours, each a random palette entry (:func:`palette_colours`), ``(n, 3) uint8``."""
    rng = np.random.default_rng(rng)
    return palette_colours(rng.integers(len(palette), size=int(n)), palette, rng, variation=variation)


def parse_view(text: str, source: str = "--view") -> tuple[float, float]:
    """``"AZ,EL"`` (degrees) to ``(azimuth, elevation)``; :class:`InputError` otherwise."""
    parts = text.split(",")
    try:
        azimuth, elevation = (float(p) for p in parts)
    except ValueError:
        raise InputError(f"expected AZIMUTH,ELEVATION in degrees (e.g. 35,25), got {text!r}", source) from None
    if not (np.isfinite(azimuth) and -90.0 <= elevation <= 90.0):
        raise InputError(f"azimuth must be finite and elevation within [-90, 90], got {text!r}", source)
    return azimuth, elevation


def tile_samples(tiles) -> tuple[np.ndarray, np.ndarray]:
    """Points spread over each tile: its centre and its corners pulled halfway in; and their tiles.

    Returns
    -------
    points : (N, 3) float
    owner : (N,) int
    """
    points, owner = [], []
    for k, ring in enumerate(tiles):
        ring = np.asarray(ring, dtype=np.float64)
        center = ring.mean(axis=0)
        points.append(np.vstack([center, 0.5 * (ring + center)]))
        owner.append(np.full(len(ring) + 1, k))
    return np.vstack(points), np.concatenate(owner)


def has_colours(mesh: trimesh.Trimesh) -> bool:
    """Whether a mesh carries its own colours: a textured material with UVs, or vertex/face colours."""
    visual = mesh.visual
    if isinstance(visual, trimesh.visual.TextureVisuals):
        return visual.uv is not None and _texture(visual) is not None
    return visual.kind in ("vertex", "face")


def mesh_colours(mesh: trimesh.Trimesh, tiles) -> np.ndarray:
    """Each tile's colour from the mesh's own texture or vertex (face) colours, ``(t, 3) uint8``.

    Parameters
    ----------
    mesh : trimesh.Trimesh
        With colours (`has_colours`); its geometry may differ from the
        packed one (e.g. unwelded at UV seams): colours are read at the
        closest points.
    tiles : list of (k, 3) float

    Returns
    -------
    (t, 3) uint8
        The mean colour over `tile_samples`.
    """
    points, owner = tile_samples(tiles)
    return colour_means(point_colours(mesh, points), owner, len(tiles)).astype(np.uint8)


def point_colours(mesh: trimesh.Trimesh, points: np.ndarray) -> np.ndarray:
    """The mesh's own colour (texture, vertex or face colours) at the surface point closest to each point, ``(n, 3)``.

    Textures are sampled bilinearly at the UV interpolated over the closest
    point's face, vertex colours interpolated over it, face colours taken as they are.
    """
    _, face, bary = closest_point(mesh, np.asarray(points, dtype=np.float64))
    visual = mesh.visual
    if isinstance(visual, trimesh.visual.TextureVisuals):
        uv = np.einsum("ni,nij->nj", bary, np.asarray(visual.uv, dtype=np.float64)[mesh.faces[face]])
        rgb = trimesh.visual.color.uv_to_interpolated_color(uv % 1.0, _texture(visual))[:, :3]
    elif visual.kind == "vertex":
        rgb = np.einsum("ni,nij->nj", bary, np.asarray(visual.vertex_colors, dtype=np.float64)[mesh.faces[face], :3])
    else:
        rgb = np.asarray(visual.face_colors, dtype=np.float64)[face, :3]
    return rgb


def _texture(visual):
    """The base-colour image of a textured visual, or None."""
    material = visual.material
    image = getattr(material, "baseColorTexture", None)
    return getattr(material, "image", None) if image is None else image


def load_colour_mesh(path: str | os.PathLike) -> trimesh.Trimesh | None:
    """The mesh file as trimesh reads it, with its colours, or None if it has none.

    `surface.mesh.load_mesh` welds and cleans the geometry for packing and
    drops colours and UVs; this reads them back (the file was already
    validated by it).
    """
    loaded = trimesh.load(str(path), process=False, force="mesh")
    return loaded if isinstance(loaded, trimesh.Trimesh) and has_colours(loaded) else None


def projected_colours(image, tiles, vertices, view) -> np.ndarray:
    """Each tile's colour from an image projected orthographically along a view direction.

    Parameters
    ----------
    image : (H, W, 3) uint8
        RGB.
    tiles : list of (k, 3) float
    vertices : (V, 3) float
        The mesh: the image is scaled to cover the bounding box of its
        projection (keeping the image's aspect ratio, centred; what
        overhangs is cut off).
    view : (azimuth_deg, elevation_deg)
        The projection looks along this camera direction
        (`surface.render.camera`), so a picture taken from ``view`` shows
        the image upright.

    Returns
    -------
    (t, 3) uint8
        The mean colour of the pixels inside each tile's projected outline
        (the pixel at its centre for a tile smaller than a pixel).
    """
    image = np.asarray(image)
    h, w = image.shape[:2]
    right, up, _ = view_axes(view)
    vertices = np.asarray(vertices, dtype=np.float64)
    xy = np.stack([vertices @ right, vertices @ up], axis=1)
    lo, hi = xy.min(axis=0), xy.max(axis=0)
    scale = max(w / max(hi[0] - lo[0], 1e-300), h / max(hi[1] - lo[1], 1e-300))  # cover the silhouette box
    middle = 0.5 * (lo + hi)

    def pixels(points):
        p = np.asarray(points, dtype=np.float64)
        return np.stack([(p @ right - middle[0]) * scale + 0.5 * w, (middle[1] - p @ up) * scale + 0.5 * h], axis=-1)

    inside, owner, centre = [], [], np.zeros((len(tiles), 3))
    for k, ring in enumerate(tiles):
        outline = pixels(ring)
        x0, y0 = np.clip(np.floor(outline.min(axis=0)).astype(int), 0, [w - 1, h - 1])
        x1, y1 = np.clip(np.ceil(outline.max(axis=0)).astype(int) + 1, 1, [w, h])
        mask = np.zeros((y1 - y0, x1 - x0), np.uint8)
        cv2.fillPoly(mask, [cv_fixed(outline - [x0, y0])], 1, shift=SHIFT)
        inside.append(image[y0:y1, x0:x1, :3][mask > 0].reshape(-1, 3))
        owner.append(np.full(len(inside[-1]), k))
        cx, cy = np.clip(pixels(np.mean(ring, axis=0)).astype(int), 0, [w - 1, h - 1])
        centre[k] = image[cy, cx, :3]
    if not tiles:
        return np.zeros((0, 3), np.uint8)
    return colour_means(np.concatenate(inside), np.concatenate(owner), len(tiles), fallback=centre).astype(np.uint8)


def texture_at(mesh: trimesh.Trimesh, points: np.ndarray) -> np.ndarray:
    """The colour a textured mesh shows at the surface point closest to each of ``points``, ``(n, 3) int``.

    As any 3D tool that loads the file would show it (:func:`point_colours`).
    """
    if not isinstance(mesh.visual, trimesh.visual.TextureVisuals) or mesh.visual.uv is None:
        raise ValueError("the mesh has no texture")
    return np.rint(point_colours(mesh, points)).astype(int)
