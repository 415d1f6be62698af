"""GLB models of surface mosaics and default tile colours (Hu et al. 2016, section 7: extruded tiles)."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import trimesh
from PIL import Image

from mosaic2d.io.files import write_atomic

from .atlas import Atlas
from .tilemesh import tile_slabs

BASE_GREY = (160, 160, 160)

def mosaic_scene(mesh: trimesh.Trimesh, tiles, normals, colours, *, thickness: float | None = None,
                 lift: float | None = None) -> trimesh.Scene:
    """The base mesh in grey and every tile as a coloured slab (one mesh, vertex colours)."""
    colours = np.asarray(colours, dtype=np.uint8).reshape(-1, 3)
    if len(colours) != len(tiles):
        raise ValueError(f"{len(tiles)} tiles but {len(colours)} colours")
    base = trimesh.Trimesh(mesh.vertices.copy(), mesh.faces.copy(), process=False)
    base.visual = trimesh.visual.ColorVisuals(base, vertex_colors=np.tile([*BASE_GREY, 255], (len(base.vertices), 1)))
    scene = trimesh.Scene()
    scene.add_geometry(base, geom_name="surface")
    triangles, owner = tile_slabs(tiles, normals, thickness=thickness, lift=lift)
    if len(triangles):
        slabs = trimesh.Trimesh(triangles.reshape(-1, 3), np.arange(3 * len(triangles)).reshape(-1, 3), process=False)
        rgba = np.concatenate([colours[np.repeat(owner, 3)], np.full((3 * len(owner), 1), 255, np.uint8)], axis=1)
        slabs.visual = trimesh.visual.ColorVisuals(slabs, vertex_colors=rgba)
        scene.add_geometry(slabs, geom_name="tiles")
    return scene


def write_glb(path: str | os.PathLike, mesh: trimesh.Trimesh, tiles, normals, colours, *,
              thickness: float | None = None, lift: float | None = None) -> Path:
    """Write the mosaic as a binary glTF (GLB), atomically.

    Parameters
    ----------
    path : str or path-like
    mesh : trimesh.Trimesh
        The base surface (neutral grey).
    tiles : list of (k, 3) float
        Planar tile outlines in 3D, counter-clockwise seen from their normals.
    normals : (t, 3) float or None
        Tile normals (None: each polygon's plane normal).
    colours : (t, 3) uint8
    thickness, lift : float, optional
        Slab thickness and its gap above the tile plane; default 6% and 1% of
        each tile's own size (:func:`surface.tilemesh.tile_slabs`).
    """
    scene = mosaic_scene(mesh, tiles, normals, colours, thickness=thickness, lift=lift)
    return write_atomic(path, scene.export(file_type="glb"))


def textured_glb(atlas: Atlas, texture) -> bytes:
    """The base mesh with the baked mosaic as its base-colour texture, as a binary glTF (GLB).

    Parameters
    ----------
    atlas : Atlas
        The mesh cut along its UV seams, with its texture coordinates.
    texture : (H, W, 3) uint8
        The baked mosaic (`surface.atlas.bake`).
    """
    material = trimesh.visual.material.PBRMaterial(name="mosaic", baseColorTexture=Image.fromarray(texture),
                                                   metallicFactor=0.0, roughnessFactor=0.8)
    return _textured(atlas, material).export(file_type="glb")


def textured_obj(atlas: Atlas, texture, name: str) -> dict[str, bytes]:
    """The base mesh with the baked mosaic as Wavefront OBJ + MTL + PNG.

    Parameters
    ----------
    atlas : Atlas
    texture : (H, W, 3) uint8
    name : str
        File stem: the files are ``name.obj``, ``name.mtl`` (``mtllib`` in
        the OBJ) and ``name.png`` (``map_Kd`` in the MTL), side by side.

    Returns
    -------
    dict of str to bytes
        File name -> content.
    """
    # white diffuse: viewers multiply the texture by Kd
    material = trimesh.visual.material.SimpleMaterial(name=name, image=Image.fromarray(texture),
                                                      diffuse=(255, 255, 255, 255), ambient=(255, 255, 255, 255),
                                                      specular=(20, 20, 20, 255), glossiness=10.0)
    text, files = trimesh.exchange.obj.export_obj(_textured(atlas, material), include_normals=False,
                                                  include_texture=True, return_texture=True, mtl_name=f"{name}.mtl")
    return {f"{name}.obj": text.encode("utf-8"), **files}


def _textured(atlas: Atlas, material) -> trimesh.Trimesh:
    mesh = atlas.mesh()
    mesh.visual = trimesh.visual.TextureVisuals(uv=atlas.uv, material=material)
    return mesh
