"""Palettes of real tiles: reading, nearest colours, stock, error diffusion, the bill of materials."""

from __future__ import annotations

import itertools
import re

import numpy as np
import pytest
from skimage.color import deltaE_ciede2000, rgb2lab

from mosaic2d.errors import InputError
from mosaic2d.picture.mosaic import image_mosaic
from mosaic2d.picture.palette import (
    SHIPPED,
    assign_colours,
    colour_bill,
    colour_bill_csv,
    colour_sheet,
    diffused_targets,
    make_palette,
    parse_palette,
    read_palette,
)
from mosaic2d.picture.quality import image_quality
from mosaic2d.tilesets import load_tileset


def lab(rgb) -> np.ndarray:
    return rgb2lab(np.asarray(rgb, dtype=np.float64).reshape(-1, 1, 3) / 255.0).reshape(-1, 3)


def test_csv_and_json_palettes_read_alike():
    csv_text = "# source: a test\nname,rgb,count\nbrick,#b03a2e,5\nsky,#5dade2,\nslate,#2e4053,0\n"
    json_text = ('{"name": "t", "colours": [{"name": "brick", "rgb": [176, 58, 46], "count": 5},'
                 '{"name": "sky", "rgb": "#5dade2"}, {"name": "slate", "rgb": "2e4053", "count": 0}]}')
    a, b = parse_palette(csv_text, "t.csv", False), parse_palette(json_text, "t.json", True)
    assert a.names == b.names == ("brick", "sky", "slate")
    assert np.array_equal(a.rgb, b.rgb) and np.array_equal(a.stock, [5, -1, 0]) and np.array_equal(b.stock, a.stock)
    assert a.source == "a test"


@pytest.mark.parametrize("text, match", [
    ("name,rgb\na,#zz0000\n", "bad colour"),
    ("name,rgb\na,#ff0000\nb,#ff0000\n", "repeats"),
    ("name,rgb,count\na,#ff0000,-3\n", "stock count"),
    ("name,rgb,count\na,#ff0000,2.5\n", "stock count"),
    ("colour,value\na,#ff0000\n", "header"),
    ("name,rgb\n", "no colours"),
])
def test_bad_palettes_are_refused_with_the_file_named(text, match):
    with pytest.raises(InputError, match=match) as err:
        parse_palette(text, "bad.csv", False)
    assert "bad.csv" in str(err.value) or err.value.source == "bad.csv"


def test_shipped_palettes_load_and_name_their_source():
    for name in SHIPPED:
        palette = read_palette(name)
        assert len(palette) >= 8 and palette.source


def test_every_tile_takes_the_nearest_palette_colour_without_binding_stock():
    rng = np.random.default_rng(0)
    palette = read_palette("lego")
    targets = lab(rng.integers(0, 256, (300, 3)))
    choice = assign_colours(targets, palette)
    # nearest by skimage's CIEDE2000 computed here independently, over every palette colour
    d = np.stack([deltaE_ciede2000(targets, np.broadcast_to(palette.lab[k], targets.shape)) for k in range(len(palette))],
                 axis=1)
    assert np.array_equal(choice, np.argmin(d, axis=1))


def test_binding_stock_is_never_exceeded_and_the_assignment_is_optimal():
    palette = make_palette([("red", "#ff0000", 2), ("pink", "#ff8080", 1), ("blue", "#0000ff", 2),
                            ("green", "#00ff00", None)])
    targets = lab([[250, 0, 0], [240, 10, 10], [255, 20, 20], [250, 120, 120], [230, 0, 0], [10, 10, 240]])
    choice = assign_colours(targets, palette)
    used = np.bincount(choice, minlength=4)
    assert np.all(used[:3] <= [2, 1, 2])
    cost = np.stack([deltaE_ciede2000(targets, np.broadcast_to(palette.lab[k], targets.shape)) for k in range(4)], 1)
    best = min(sum(cost[i, c] for i, c in enumerate(combo)) for combo in itertools.product(range(4), repeat=6)
               if all(combo.count(j) <= s for j, s in enumerate([2, 1, 2])))
    assert cost[np.arange(6), choice].sum() == pytest.approx(best, abs=1e-9)
    assert not np.array_equal(choice, np.argmin(cost, axis=1))  # the stock did bind: the test can fail


def test_too_little_stock_is_an_input_error():
    palette = make_palette([("red", "#ff0000", 2), ("blue", "#0000ff", 1)])
    with pytest.raises(InputError, match="stock holds 3 tiles"):
        assign_colours(lab([[255, 0, 0]] * 4), palette)


def test_error_diffusion_mixes_a_flat_region_between_two_colours():
    palette = make_palette([("dark", "#404040"), ("light", "#c0c0c0")])
    y, x = np.mgrid[0:12, 0:12]
    centres = np.c_[x.ravel(), y.ravel()] + 0.1 * np.random.default_rng(1).random((144, 2))
    flat = lab([[128, 128, 128]] * 144)
    plain = assign_colours(flat, palette)
    mixed = assign_colours(diffused_targets(flat, centres, palette, 1.0, 1.0), palette)
    assert len(np.unique(plain)) == 1  # banding: every tile the same colour
    share = np.mean(mixed == 1)
    assert 0.3 < share < 0.7, share


def disc_picture() -> np.ndarray:
    y, x = np.mgrid[0:80, 0:100]
    img = np.empty((80, 100, 3), np.uint8)
    img[:] = (40, 70, 180)
    img[(x - 50) ** 2 + (y - 40) ** 2 <= 25 ** 2] = (200, 40, 30)
    return img


@pytest.fixture(scope="module")
def palette_mosaic():
    palette = make_palette([("red", "#c83228", 5), ("rose", "#d26e64", None), ("blue", "#2846b4", 10),
                            ("navy", "#1e2864", None)], name="test")
    layout = image_mosaic(disc_picture(), load_tileset("convex:10"), n=40, features=0.0, seed=1, stages="relax",
                          palette=palette)
    return palette, layout


def test_palette_mosaic_colours_come_from_the_palette_within_stock(palette_mosaic):
    palette, layout = palette_mosaic
    colours = {tuple(c) for c in palette.rgb.tolist()}
    assert all(tuple(t.color) in colours for t in layout.tiles)
    rows = colour_bill(layout)
    by_colour = {}
    for colour, _shape, count, _area in rows:
        by_colour[colour] = by_colour.get(colour, 0) + count
    assert sum(by_colour.values()) == len(layout.tiles)  # the BOM's per-colour totals are the tile count
    for name, stock in zip(palette.names, palette.stock):
        if stock >= 0:
            assert by_colour.get(name, 0) <= stock
    assert by_colour.get("red", 0) == 5 and by_colour.get("rose", 0) > 0  # red's stock bound: the test can fail


def test_quality_reports_the_palette_colour_error_beside_the_free_one(palette_mosaic):
    _, layout = palette_mosaic
    quality = image_quality(layout, disc_picture(), 12.0)
    assert quality["delta_e"] > quality["delta_e_free"] >= 0  # four colours cannot beat the picture's own


def test_sheet_labels_every_tile_by_its_colour_code(palette_mosaic):
    palette, layout = palette_mosaic
    svg = colour_sheet(layout)
    labels = re.findall(r'font-size="[^"]+">([^<]+)</text>', svg)
    codes = {palette.code(k) for k in range(len(palette))}
    assert len(labels) == len(layout.tiles) and set(labels) <= codes
    bom = colour_bill_csv(layout).splitlines()
    assert bom[-1].split(",")[4] == str(len(layout.tiles))
