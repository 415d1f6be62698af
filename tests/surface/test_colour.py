"""Tile colour sources (surface/colour.py): the mesh's own colours, a projected image, a palette."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from PIL import Image

from mosaic2d.errors import InputError
from surface.colour import (
    has_colours,
    load_colour_mesh,
    mesh_colours,
    parse_palette,
    parse_view,
    projected_colours,
    random_palette_colours,
)

from .conftest import grid


def _squares(centers, half: float = 0.05) -> list[np.ndarray]:
    """Small axis-aligned square tiles in z = 0 around ``(x, y)`` centres."""
    corner = half * np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]])
    return [np.c_[corner + c, np.zeros(4)] for c in np.asarray(centers, dtype=float)]


def _halves(left, right, shape=(40, 60)) -> np.ndarray:
    image = np.empty((*shape, 3), np.uint8)
    image[:, : shape[1] // 2] = left
    image[:, shape[1] // 2:] = right
    return image


TILES = _squares([[0.2, 0.5], [0.8, 0.5], [0.3, 0.2], [0.7, 0.9]])


def test_vertex_colours_are_averaged_under_each_tile():
    mesh = grid(10)
    mesh.visual = trimesh.visual.ColorVisuals(mesh, vertex_colors=np.where(mesh.vertices[:, :1] < 0.5,
                                                                           [200, 20, 20, 255], [20, 20, 200, 255]))
    assert has_colours(mesh)
    colours = mesh_colours(mesh, TILES)
    assert colours.tolist() == [[200, 20, 20], [20, 20, 200], [200, 20, 20], [20, 20, 200]]


def test_texture_colours_are_read_at_the_uv_under_each_tile():
    mesh = grid(10)
    material = trimesh.visual.material.SimpleMaterial(image=Image.fromarray(_halves((10, 200, 10), (250, 250, 0))))
    mesh.visual = trimesh.visual.TextureVisuals(uv=mesh.vertices[:, :2], material=material)
    assert has_colours(mesh)
    assert mesh_colours(mesh, TILES).tolist() == [[10, 200, 10], [250, 250, 0], [10, 200, 10], [250, 250, 0]]


def test_a_mesh_file_without_colours_gives_none(tmp_path):
    path = tmp_path / "plain.obj"
    path.write_text(trimesh.exchange.obj.export_obj(grid(3)))
    assert load_colour_mesh(path) is None
    assert not has_colours(grid(3))


def test_projected_image_along_the_view():
    """Seen from +z (view 0, 0) the image's left half lands on x < 0.5; seen from -z (view 180, 0) on x > 0.5."""
    vertices = grid(4).vertices
    image = _halves((255, 0, 0), (0, 0, 255))
    front = projected_colours(image, TILES, vertices, (0.0, 0.0))
    assert front.tolist() == [[255, 0, 0], [0, 0, 255], [255, 0, 0], [0, 0, 255]]
    back = projected_colours(image, TILES, vertices, (180.0, 0.0))
    assert back.tolist() == [[0, 0, 255], [255, 0, 0], [0, 0, 255], [255, 0, 0]]


def test_projected_colour_is_the_mean_over_the_tile():
    """A tile straddling the image's colour edge gets the mix of both halves."""
    vertices = grid(4).vertices
    image = _halves((255, 0, 0), (0, 0, 255), shape=(200, 200))
    (colour,) = projected_colours(image, _squares([[0.5, 0.5]], half=0.1), vertices, (0.0, 0.0)).astype(int)
    assert colour[0] == pytest.approx(127, abs=8) and colour[2] == pytest.approx(127, abs=8)


def test_palette_colours_are_seeded_and_vary_around_the_palette():
    palette = parse_palette("#ff0000,#0000ff")
    a = random_palette_colours(200, palette, rng=5, variation=0.1)
    assert np.array_equal(a, random_palette_colours(200, palette, rng=5, variation=0.1))
    assert not np.array_equal(a, random_palette_colours(200, palette, rng=6, variation=0.1))
    red = a[:, 0] > 0
    assert 60 < red.sum() < 140  # both colours drawn
    assert (a[red, 1:] == 0).all() and (a[red, 0] >= 229).all() and len(np.unique(a[red, 0])) > 5
    assert (a[~red, :2] == 0).all() and (a[~red, 2] >= 229).all()


@pytest.mark.parametrize("spec", ["#ff000", "red", "#ff0000,", "stone,#ffffff"])
def test_bad_palette_is_one_input_error(spec):
    with pytest.raises(InputError, match="--palette: .*#rrggbb"):
        parse_palette(spec)


@pytest.mark.parametrize("text", ["35", "a,b", "1,2,3", "0,95", "nan,0", ""])
def test_bad_view_is_one_input_error(text):
    with pytest.raises(InputError, match="--view: "):
        parse_view(text)


def test_view_parses():
    assert parse_view("35,-25.5") == (35.0, -25.5)
