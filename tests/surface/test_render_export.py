"""Slabs, pictures and GLB models of surface mosaics (surface/tilemesh.py, render.py, export.py)."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from surface.colour import palette_colours
from surface.export import write_glb
from surface.mesh import smooth_normals
from surface.render import rasterise, render, write_png
from surface.sampling import initial_points
from surface.tilemesh import (
    plane_frame,
    tile_areas,
    tile_normals,
    tile_slabs,
    triangulate_tiles,
)

L_SHAPE = np.array([(0, 0), (3, 0), (3, 1), (1, 1), (1, 3), (0, 3)], dtype=float)  # area 5, concave


def _tilted(xy, normal, origin=(0.0, 0.0, 0.0)):
    u, v = plane_frame(np.asarray(normal, dtype=float) / np.linalg.norm(normal))
    return np.asarray(origin) + xy[:, :1] * u + xy[:, 1:] * v


def _tiles_on_sphere(n=60, seed=0):
    mesh = trimesh.creation.icosphere(3)
    points, face, bary = initial_points(mesh, n, rng=seed, iterations=3)
    normals = smooth_normals(mesh, face, bary)
    angle = np.linspace(0, 2 * np.pi, 6, endpoint=False)
    hexagon = 0.1 * np.stack([np.cos(angle), np.sin(angle)], axis=1)
    return mesh, [_tilted(hexagon, nrm, p) for p, nrm in zip(points, normals)], normals


def test_concave_tile_triangulation():
    normal = np.array([1.0, 2.0, 2.0]) / 3
    ring = _tilted(L_SHAPE, normal, (5, 0, 0))
    for tile in (ring, ring[::-1]):  # clockwise input is reversed
        corners, nxt, triangles, owner = triangulate_tiles([tile], [normal])
        assert len(triangles) == 4 and np.all(owner == 0)
        cross = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
        assert np.all(cross @ normal > 0)  # counter-clockwise seen from the normal
        assert 0.5 * np.linalg.norm(cross, axis=1).sum() == pytest.approx(5.0)
        assert (corners[nxt] - corners).shape == (6, 3)
    np.testing.assert_allclose(tile_normals([ring]), [normal])
    np.testing.assert_allclose(tile_areas([ring]), [5.0])


def test_slab_is_closed_and_outward():
    normal = np.array([0.0, 0.0, 1.0])
    triangles, owner = tile_slabs([_tilted(L_SHAPE, normal)], [normal], thickness=0.5, lift=0.1)
    assert len(triangles) == 4 + 2 * 6 + 4
    slab = trimesh.Trimesh(triangles.reshape(-1, 3), np.arange(3 * len(triangles)).reshape(-1, 3))
    slab.merge_vertices()
    assert slab.is_watertight and slab.is_winding_consistent
    assert slab.volume == pytest.approx(5.0 * 0.5)
    assert slab.bounds[0, 2] == pytest.approx(0.1) and slab.bounds[1, 2] == pytest.approx(0.6)


def test_rasterise_depth_order_and_coverage():
    # a near red square over a far blue one, each two triangles, pixel coordinates
    sq = np.array([[[2, 2], [8, 2], [8, 8]], [[2, 2], [8, 8], [2, 8]]], dtype=float)
    screen = np.concatenate([sq, sq + 1])
    inv_depth = np.concatenate([np.full((2, 3), 1.0), np.full((2, 3), 0.5)])  # first pair is nearer
    rgb = np.concatenate([np.tile([255.0, 0, 0], (2, 3, 1)), np.tile([0, 0, 255.0], (2, 3, 1))])
    image = rasterise(screen, inv_depth, rgb, (12, 12), (255, 255, 255))
    red = np.abs(image - [255, 0, 0]).max(axis=2) < 1e-6
    blue = np.abs(image - [0, 0, 255]).max(axis=2) < 1e-6
    assert red.sum() == 36 and red[2:8, 2:8].all()  # pixel centres 2.5 .. 7.5 inside [2, 8]
    assert blue.sum() == 36 - 25 and blue[8, 8] and not blue[5, 5]  # pixels 3..8 minus the 3..7 red hides


def test_render_draws_the_tiles_in_their_colours():
    mesh, tiles, normals = _tiles_on_sphere()
    colours = np.tile(np.array([[200, 30, 30]], np.uint8), (len(tiles), 1))
    plain = render(mesh, [], np.zeros((0, 3)), size=(160, 120))
    image = render(mesh, tiles, colours, size=(160, 120), normals=normals)
    assert image.shape == (120, 160, 3) and image.dtype == np.uint8
    assert (plain[0, 0] == 255).all() and (plain[60, 80] < 250).any()  # white background, shaded sphere
    reddish = (image[..., 0].astype(int) - image[..., 2] > 60)
    assert 0.02 < reddish.mean() < 0.3 and not (plain[..., 0].astype(int) - plain[..., 2] > 60).any()
    side = render(mesh, tiles, colours, size=(160, 120), normals=normals, view=(120.0, -10.0))
    assert not np.array_equal(side, image)
    inward = trimesh.Trimesh(mesh.vertices, mesh.faces[:, ::-1], process=False)
    assert np.abs(render(inward, [], np.zeros((0, 3)), size=(160, 120)).astype(int) - plain).max() <= 2


def test_write_png_round_trip(tmp_path):
    import cv2

    image = np.zeros((20, 30, 3), np.uint8)
    image[..., 0] = 255
    path = write_png(tmp_path / "a.png", image)
    back = cv2.cvtColor(cv2.imread(str(path)), cv2.COLOR_BGR2RGB)
    np.testing.assert_array_equal(back, image)
    with pytest.raises(ValueError):
        write_png(tmp_path / "b.png", image[..., 0])


def test_glb_round_trip(tmp_path):
    mesh, tiles, normals = _tiles_on_sphere(40)
    colours = palette_colours(np.arange(len(tiles)) % 4, rng=0)
    path = write_glb(tmp_path / "m.glb", mesh, tiles, normals, colours)
    scene = trimesh.load(path, process=False)
    geometry = list(scene.geometry.values())
    base = [g for g in geometry if len(g.faces) == len(mesh.faces)]
    slabs = [g for g in geometry if len(g.faces) != len(mesh.faces)]
    assert len(base) == 1 and len(slabs) == 1
    assert np.all(base[0].visual.vertex_colors[:, :3] == base[0].visual.vertex_colors[0, :3])
    slab = slabs[0]
    assert len(slab.faces) == len(tiles) * (4 + 2 * 6 + 4)  # hexagons: 4 top + 12 wall + 4 bottom
    face_rgb = slab.visual.vertex_colors[slab.faces[:, 0], :3]
    welded = trimesh.Trimesh(slab.vertices, slab.faces, process=False)
    welded.merge_vertices()
    labels = trimesh.graph.connected_component_labels(welded.face_adjacency, node_count=len(welded.faces))
    assert labels.max() + 1 == len(tiles)
    centres = np.array([t.mean(axis=0) for t in tiles])
    for label in range(len(tiles)):
        rgb = np.unique(face_rgb[labels == label], axis=0)
        assert len(rgb) == 1  # one colour per slab...
        tile = np.argmin(np.linalg.norm(centres - welded.vertices[welded.faces[labels == label]].mean(axis=(0, 1)), axis=1))
        np.testing.assert_array_equal(rgb[0], colours[tile])  # ...the colour of the tile it was made from


def test_palette_colours():
    shapes = np.array([0, 1, 2, 0, 1, 2, 0])
    a = palette_colours(shapes, rng=1)
    assert a.shape == (7, 3) and a.dtype == np.uint8
    np.testing.assert_array_equal(a, palette_colours(shapes, rng=1))
    assert not np.array_equal(a[0], a[3])  # per-tile variation
    assert np.abs(a[0].astype(int) - a[3]).max() < 40  # ...around one colour per shape
    palette = np.array([[10, 20, 30]], np.uint8)
    np.testing.assert_allclose(palette_colours(shapes, palette, 0, variation=0.0), np.tile(palette, (7, 1)))
