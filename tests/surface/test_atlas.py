"""The UV atlas, the baked texture and the textured exports (surface/atlas.py, surface/export.py)."""

from __future__ import annotations

import io

import numpy as np
import pytest
import trimesh

from mosaic2d.engine.pipeline import pack
from mosaic2d.tilesets import load_tileset
from surface.atlas import bake, uv_atlas
from surface.colour import parse_palette, random_palette_colours, texture_at
from surface.domain import SurfaceDomain
from surface.export import textured_glb, textured_obj
from surface.render import render, render_textured

from .conftest import grid


@pytest.fixture(scope="module")
def torus_mosaic():
    """A torus packed with 50 tiles (a short relaxation), palette colours, its atlas and a 512 bake."""
    mesh = trimesh.creation.torus(1.0, 0.4, major_sections=48, minor_sections=24)
    layout = pack(SurfaceDomain(mesh), load_tileset("convex"), n=50, seed=3, stages="relax", iterations=1,
                  relax_cycles=0)
    rings = [t.polygon for t in layout.tiles]
    normals = np.array([t.normal for t in layout.tiles])
    colours = random_palette_colours(len(rings), parse_palette("stone"), rng=3, variation=0.3)
    atlas = uv_atlas(mesh, resolution=512)
    return mesh, layout, colours, atlas, bake(atlas, rings, normals, colours, size=512)


def test_glb_texture_shows_every_tile_colour_at_its_centre(torus_mosaic):
    """Load the GLB back with trimesh alone and read the texture at the UV of each tile's centre."""
    _, layout, colours, atlas, texture = torus_mosaic
    scene = trimesh.load(io.BytesIO(textured_glb(atlas, texture)), file_type="glb", process=False)
    (mesh,) = scene.geometry.values()
    found = texture_at(mesh, np.array([t.center for t in layout.tiles]))
    close = np.abs(found - colours.astype(int)).max(axis=1) <= 2
    assert close.mean() >= 0.99, np.flatnonzero(~close)


def test_obj_mtl_png_load_back_with_the_texture(torus_mosaic, tmp_path):
    _, _, _, atlas, texture = torus_mosaic
    files = textured_obj(atlas, texture, "ring")
    assert set(files) == {"ring.obj", "ring.mtl", "ring.png"}
    for name, data in files.items():
        (tmp_path / name).write_bytes(data)
    assert "map_Kd ring.png" in files["ring.mtl"].decode() and "Kd 1.0" in files["ring.mtl"].decode()
    mesh = trimesh.load(tmp_path / "ring.obj", process=False)
    assert np.array_equal(np.asarray(mesh.visual.material.image), texture)
    assert np.allclose(mesh.visual.uv, atlas.uv, atol=1e-6)


def test_bake_paints_the_tile_area_with_antialiased_edges():
    """A white square tile on black grout covers its share of the chart's texels, edges in between."""
    mesh = grid(4)
    angle = np.radians(30)
    square = 0.15 * np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) @ np.array([[np.cos(angle), np.sin(angle)],
                                                                             [-np.sin(angle), np.cos(angle)]])
    ring = np.c_[square + 0.5, np.zeros(4)]
    atlas = uv_atlas(mesh, resolution=256)
    texture = bake(atlas, [ring], [[0, 0, 1]], [[255, 255, 255]], size=256, grout=(0, 0, 0))
    uv = np.pad(atlas.corner_uv, ((0, 0), (0, 0), (0, 1)))
    chart_texels = 0.5 * np.abs(np.cross(uv[:, 1] - uv[:, 0], uv[:, 2] - uv[:, 0])[:, 2]).sum() * 256**2
    painted = texture[..., 0].sum() / 255.0
    assert painted == pytest.approx(0.09 * chart_texels, rel=0.01)  # tile area 0.09 of the unit square
    grey = (texture[..., 0] > 0) & (texture[..., 0] < 255)
    assert grey.sum() > 0.5 * np.sqrt(0.09 * chart_texels) * 4  # partly covered texels along the outline
    assert np.array_equal(texture[..., 0], texture[..., 2])


def test_bake_pads_beyond_the_charts():
    """A tile over the whole mesh: texels outside the charts take its colour too, not the grout's."""
    mesh = grid(4)
    ring = np.array([[-1.0, -1, 0], [2, -1, 0], [2, 2, 0], [-1, 2, 0]])
    atlas = uv_atlas(mesh, resolution=128)
    texture = bake(atlas, [ring], [[0, 0, 1]], [[255, 255, 255]], size=128, grout=(0, 0, 0))
    assert texture.min() == 255


def test_textured_render_matches_the_flat_render_of_a_uniform_texture():
    mesh = trimesh.creation.icosphere(2)
    atlas = uv_atlas(mesh, resolution=64)
    colour = (180, 90, 60)
    texture = np.broadcast_to(np.array(colour, np.uint8), (64, 64, 3)).copy()
    textured = render_textured(mesh, atlas.corner_uv, texture, size=(80, 80)).astype(int)
    flat = render(mesh, [], np.zeros((0, 3)), base_colour=colour, size=(80, 80)).astype(int)
    assert (np.abs(textured - flat).max(axis=2) <= 2).mean() > 0.99
    assert tuple(textured[0, 0]) == (255, 255, 255) and textured[40, 40, 0] > textured[40, 40, 2]


def test_atlas_covers_the_mesh_once():
    mesh = trimesh.creation.icosphere(2)
    atlas = uv_atlas(mesh, resolution=128)
    assert np.array_equal(atlas.vertices, mesh.vertices[atlas.source])
    assert np.allclose(atlas.vertices[atlas.faces], mesh.triangles)
    assert atlas.uv.min() >= 0 and atlas.uv.max() <= 1
    uv = np.pad(atlas.corner_uv, ((0, 0), (0, 0), (0, 1)))
    assert (np.cross(uv[:, 1] - uv[:, 0], uv[:, 2] - uv[:, 0])[:, 2] != 0).all()


def test_texels_on_an_island_edge_under_a_tile_show_no_grout():
    """30 large tiles on a coarse ball (each spans ~35 degrees): every tile's centre shows its colour exactly.

    With ``chart_angle=30`` a tile's centre falls one texel from an atlas island's edge, where the island's and
    the tile's rasterisations differ by a subsample; that subsample took the grout (3 levels off at the centre).
    """
    mesh = trimesh.creation.icosphere(2)
    layout = pack(SurfaceDomain(mesh, chart_angle=30.0), load_tileset("convex"), n=30, seed=0, stages="relax",
                  iterations=1)
    rings, normals = [t.polygon for t in layout.tiles], np.array([t.normal for t in layout.tiles])
    colours = np.tile(np.array([[255, 0, 0]], np.uint8), (len(rings), 1))
    atlas = uv_atlas(mesh, resolution=256)
    texture = bake(atlas, rings, normals, colours, size=256, grout=(60, 60, 60))
    scene = trimesh.load(io.BytesIO(textured_glb(atlas, texture)), file_type="glb", process=False)
    (model,) = scene.geometry.values()
    found = texture_at(model, np.array([t.center for t in layout.tiles]))
    assert (found == [255, 0, 0]).all(), found[(found != [255, 0, 0]).any(axis=1)]
