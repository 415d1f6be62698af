"""Image mosaics: feature barriers, colour, size field, quality figures and rendering."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from scipy.ndimage import map_coordinates
from shapely.geometry import Point, Polygon

from mosaic2d.invariants import validate
from mosaic2d.io.render import layout_image, layout_svg
from mosaic2d.layout import Layout, PlacedTile
from mosaic2d.picture.colour import pixel_colours, tile_index_map
from mosaic2d.picture.domain import absorb_thin_regions, image_domain, segment_regions
from mosaic2d.picture.mosaic import image_mosaic
from mosaic2d.picture.quality import colour_fidelity, image_quality, straddling_tiles
from mosaic2d.plane import rectangle
from mosaic2d.tilesets import load_tileset

RED, BLUE = (220, 30, 40), (30, 60, 200)
#: the disc of :func:`disc_image`: centre (x, y) and radius in pixels
DISC = ((70.0, 60.0), 38.0)


def disc_image() -> np.ndarray:
    """A red disc on a blue background, 140 x 120 pixels (pixel centres at integer x = col, y = row)."""
    y, x = np.mgrid[0:120, 0:140]
    (cx, cy), r = DISC
    img = np.empty((120, 140, 3), np.uint8)
    img[:] = BLUE
    img[(x - cx) ** 2 + (y - cy) ** 2 <= r * r] = RED
    return img


def disc_shares(layout) -> np.ndarray:
    """Each tile's share of area inside the disc."""
    (cx, cy), r = DISC
    disc = Point(cx, cy).buffer(r, 256)
    polys = layout.polygons()
    return shapely.area(shapely.intersection(polys, disc)) / shapely.area(polys)


@pytest.fixture(scope="module")
def mosaics():
    """The disc picture with barriers on and off (same seed, 60 tiles)."""
    img, tiles = disc_image(), load_tileset("convex:20")
    return img, {f: image_mosaic(img, tiles, n=60, features=f, barriers="slits", seed=3) for f in (0.5, 0.0)}


def test_barriers_keep_tiles_off_the_disc_boundary(mosaics):
    _, runs = mosaics
    on = disc_shares(runs[0.5])
    # a pixel of staircase along the boundary: 3% of a ~15 px tile is the margin
    assert np.all((on < 0.03) | (on > 0.97)), np.sort(on[(on >= 0.03) & (on <= 0.97)])
    off = disc_shares(runs[0.0])
    assert np.sum((off > 0.1) & (off < 0.9)) >= 3  # without barriers tiles do straddle it: the test can fail
    for layout in runs.values():
        validate(layout)


def test_pixel_colours_match_their_region(mosaics):
    _, runs = mosaics
    layout = runs[0.5]
    inside = disc_shares(layout) > 0.5
    colours = np.array([t.color for t in layout.tiles])
    assert np.all(np.abs(colours[inside] - RED).max(axis=1) <= 1)
    assert np.all(np.abs(colours[~inside] - BLUE).max(axis=1) <= 1)


def test_straddling_share_sees_the_barriers(mosaics):
    img, runs = mosaics
    regions = segment_regions(img, 15.0, 0.5)
    assert len(np.unique(regions)) == 2
    share = {f: image_quality(lay, img, 15.0, regions=regions)["straddling"]
             for f, lay in runs.items()}
    assert share[0.5] == 0.0 < share[0.0]


def test_colour_fidelity_of_a_rendering_with_itself_is_zero(mosaics):
    img, runs = mosaics
    rendering = layout_image(runs[0.5], pixel_scale=1.0)
    assert rendering.shape == img.shape
    assert colour_fidelity(rendering, rendering, 4.0) == 0.0
    assert colour_fidelity(img, rendering, 4.0) > 0.5  # grout between tiles differs from the picture


def test_straddling_tiles_counts_second_region_shares():
    regions = np.zeros((10, 10), int)
    regions[:, 5:] = 1
    index = np.full((10, 10), -1)
    index[0:4, 0:4] = 0  # all in region 0
    index[5:10, 3:7] = 1  # 2 of 4 columns in each region
    index[0:4, 5:9] = 2
    index[0:4, 4] = 2  # tile 2: 4 of 20 pixels (20%) in region 0
    assert straddling_tiles(index, regions, 3).tolist() == [1, 2]
    assert straddling_tiles(index, regions, 3, share=0.25).tolist() == [1]


def test_tile_colour_mean_and_median():
    img = np.zeros((4, 4, 3), np.uint8)
    img[0, 0] = (200, 100, 0)
    index = np.full((4, 4), -1)
    index[0, 0:3] = 0
    centers = np.array([[1.0, 0.0], [3.2, 3.1]])  # tile 1 covers no pixel: the pixel at its centre
    img[3, 3] = (9, 9, 9)
    assert pixel_colours(img, index, centers, "mean").tolist() == [[67, 33, 0], [9, 9, 9]]
    assert pixel_colours(img, index, centers, "median").tolist() == [[0, 0, 0], [9, 9, 9]]


def test_index_map_uses_pixel_centres():
    square = np.array([[0.5, 0.5], [2.5, 0.5], [2.5, 2.5], [0.5, 2.5]])  # holds pixel centres (1..2, 1..2)
    index = tile_index_map([square], (4, 4))
    assert np.argwhere(index == 0).tolist() == [[1, 1], [1, 2], [2, 1], [2, 2]]


def test_thin_regions_are_absorbed():
    labels = np.zeros((40, 40), int)
    labels[:, 20:] = 2
    labels[:, 18:21] = 1  # a 3-pixel strip between two wide regions
    out = absorb_thin_regions(labels, radius=4.0)
    assert len(np.unique(out)) == 2
    assert np.all(out[:, :17] == out[0, 0]) and np.all(out[:, 22:] == out[0, 39])


def test_adaptive_size_field_is_smaller_where_there_is_detail():
    img = np.full((100, 200, 3), 128, np.uint8)
    rng = np.random.default_rng(0)
    img[:, 100:] = rng.integers(0, 255, (100, 100, 3))  # noise on the right half
    domain = image_domain(img, 10.0, features=0.0, adaptive=1.0)
    left, right = domain.size_field(np.array([[30.0, 50.0], [170.0, 50.0]]))
    assert right < 0.5 * left
    assert np.mean(domain.size_grid ** -2.0) == pytest.approx(1.0, rel=1e-6)
    flat = image_domain(img, 10.0, features=0.0, adaptive=0.0)
    assert flat.size_field(np.array([[30.0, 50.0]])).tolist() == [1.0]


def test_adaptive_mosaic_puts_smaller_tiles_in_the_detail():
    img = np.full((80, 160, 3), 128, np.uint8)
    img[:, 80:] = np.random.default_rng(1).integers(0, 255, (80, 80, 3))
    layout = image_mosaic(img, load_tileset("convex:20"), n=50, features=0.0, adaptive=1.0, seed=1, stages="relax")
    centers = np.array([t.center for t in layout.tiles])
    scales = np.array([t.scale for t in layout.tiles])
    assert np.median(scales[centers[:, 0] > 90]) < 0.75 * np.median(scales[centers[:, 0] < 70])


def test_mask_limits_the_mosaic():
    img = disc_image()
    (cx, cy), r = DISC
    y, x = np.mgrid[0:120, 0:140]
    mask = (x - cx) ** 2 + (y - cy) ** 2 <= r * r
    layout = image_mosaic(img, load_tileset("convex:20"), n=20, mask=mask, features=0.0, seed=2, stages="relax")
    disc = Point(cx, cy).buffer(r + 1.0, 256)
    assert all(disc.covers(Polygon(t.polygon)) for t in layout.tiles)


def test_rendering_grout_width(mosaics):
    _, runs = mosaics
    layout = runs[0.5]
    plain = layout_image(layout, pixel_scale=2.0, grout="#000000")
    grouted = layout_image(layout, pixel_scale=2.0, grout="#000000", grout_width=2.0)
    assert (grouted.sum(axis=2) == 0).sum() > (plain.sum(axis=2) == 0).sum() + 1000


def test_bevel_lights_the_top_left_edges():
    ring = np.array([[5.0, 5.0], [15.0, 5.0], [15.0, 15.0], [5.0, 15.0]])
    tile = PlacedTile("square", ring, 10.0, 0.0, np.array([10.0, 10.0]), (120, 120, 120))
    layout = Layout(rectangle(20, 20), [tile])
    flat = layout_image(layout, pixel_scale=4.0).astype(int)
    shaded = layout_image(layout, pixel_scale=4.0, bevel=1.0).astype(int)
    top, left = shaded[22, 40] - flat[22, 40], shaded[40, 22] - flat[40, 22]  # 2 px inside the top and left edges
    bottom, right = shaded[58, 40] - flat[58, 40], shaded[40, 58] - flat[40, 58]
    assert min(top.min(), left.min()) > 10 and max(bottom.max(), right.max()) < -10
    assert np.array_equal(shaded[40, 40], flat[40, 40])  # the middle of the tile is flat


def test_svg_has_one_filled_path_per_tile(mosaics):
    _, runs = mosaics
    layout = runs[0.5]
    svg = layout_svg(layout, stroke=1.0)
    fills = {"#%02x%02x%02x" % t.color for t in layout.tiles}
    assert svg.count("<title>") == len(layout.tiles)
    assert all(f'fill="{f}"' in svg for f in fills)
    assert 'stroke-width="1"' in svg


def test_same_seed_same_mosaic():
    img, tiles = disc_image(), load_tileset("convex:10")
    a, b = (image_mosaic(img, tiles, n=15, seed=5, stages="relax") for _ in range(2))
    assert [t.polygon.tolist() for t in a.tiles] == [t.polygon.tolist() for t in b.tiles]
    assert [t.color for t in a.tiles] == [t.color for t in b.tiles]


@pytest.fixture(scope="module")
def gravel():
    """The stone textures, the grey gravel photo they come from, and the stones tile set."""
    from mosaic2d.picture.texture import stone_textures
    from mosaic2d.tilesets import stone_outlines

    return stone_textures(), stone_outlines()[0], load_tileset("stones")


def test_a_stone_placed_where_it_was_cut_shows_its_photo(gravel):
    textures, grey, tiles = gravel
    name = tiles[0].name
    c, s = textures.frames[name]
    meta = tiles[0].vertices
    tile = PlacedTile(name, c + s * meta, s, 0.0, c, (200, 100, 50))
    layout = Layout(rectangle(grey.shape[1], grey.shape[0]), [tile])
    img = layout_image(layout, pixel_scale=1.0, texture=textures).astype(float)
    inner = Polygon(tile.polygon).buffer(-2.0)
    y, x = np.mgrid[0:grey.shape[0], 0:grey.shape[1]]
    inside = shapely.contains_xy(inner, x, y)
    red = img[..., 0][inside]
    # the red channel is the stone's grey levels scaled to mean 200: the photo itself, tinted
    assert np.corrcoef(red, grey[inside])[0, 1] > 0.97
    assert abs(red.mean() - 200) < 12 and red.std() > 5
    # the tint keeps the tile's hue: channels in the ratio of its colour
    assert np.median(img[..., 1][inside] / np.maximum(red, 1)) == pytest.approx(0.5, abs=0.03)


def test_a_turned_stone_turns_its_texture(gravel):
    textures, grey, tiles = gravel
    name = tiles[1].name
    c, s = textures.frames[name]
    angle, centre = 0.7, np.array([150.0, 160.0])
    rot = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    tile = PlacedTile(name, centre + 1.5 * s * tiles[1].vertices @ rot.T, 1.5 * s, angle, centre, (100, 100, 100))
    img = layout_image(Layout(rectangle(300, 320), [tile]), pixel_scale=1.0, texture=textures).astype(float)
    # meta points inside the stone: where the tile shows them and where the photo has them
    m = np.concatenate([f * tiles[1].vertices for f in (0.2, 0.4, 0.6)])
    shown = np.rint(centre + 1.5 * s * m @ rot.T).astype(int)
    source = c + ((shown - centre) @ rot) / 1.5  # the photo point of each shown pixel centre
    expected = map_coordinates(grey, [source[:, 1], source[:, 0]], order=1)
    assert np.corrcoef(img[shown[:, 1], shown[:, 0], 0], expected)[0, 1] > 0.95


def test_feature_barriers_are_sampled_once_along_their_centre_line():
    domain = image_domain(disc_image(), 15.0, features=0.5, barriers="slits")
    points = domain.barrier_samples(1.0)
    dist = shapely.distance(domain.features, shapely.points(points))
    on_line = dist < 1e-6
    assert on_line.sum() >= domain.features.length  # no more than 1 pixel apart along the disc's outline
    assert not np.any(~on_line & (dist < 1.0))  # and none on the slit's two sides
    assert domain.contains([Point(70, 60).buffer(30)])[0] and not domain.contains([Point(70, 22).buffer(3)])[0]
