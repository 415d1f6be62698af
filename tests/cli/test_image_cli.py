"""``mosaicist image`` end to end, and the quality figures of ``classic``."""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import numpy as np
import pytest

from cli.main import main


@pytest.fixture
def picture(tmp_path):
    """A 90 x 70 picture: a white disc on a red-and-green background (BGR on disk)."""
    img = np.zeros((70, 90, 3), np.uint8)
    img[:, :45] = (40, 40, 200)
    img[:, 45:] = (40, 180, 40)
    cv2.circle(img, (45, 35), 20, (250, 250, 250), -1)
    path = tmp_path / "pic.png"
    cv2.imwrite(str(path), img)
    return path


def test_image_end_to_end_then_check(tmp_path, picture, capsys):
    js, svg, png = tmp_path / "m.json", tmp_path / "m.svg", tmp_path / "m.png"
    argv = ["image", str(picture), "--tiles", "convex:12", "--n", "20", "--seed", "2", "--stages", "relax",
            "--grout-width", "0.5", "--bevel", "0.5", "--json", str(js), "--svg", str(svg), "-o", str(png), "--quiet"]
    assert main(argv) == 0
    line = capsys.readouterr().out
    assert "picture coverage" in line and "straddling" in line and "dE2000" in line
    doc = json.loads(js.read_text())
    quality = doc["stats"]["image_quality"]
    assert set(quality) >= {"coverage", "straddling", "delta_e"}
    assert all(len(t["color"]) == 3 for t in doc["tiles"])
    assert doc["params"]["barriers"] == "soft"  # the default
    assert cv2.imread(str(png)).shape[:2] == (140, 180)  # default --scale 2
    assert svg.read_text().count("<title>") == len(doc["tiles"])
    assert main(["check", str(js)]) == 0
    again = tmp_path / "again.json"
    assert main(argv[:-7] + ["--json", str(again), "--quiet"]) == 0
    assert json.loads(again.read_text())["tiles"] == doc["tiles"]  # same seed, same mosaic


def test_image_with_a_mask(tmp_path, picture):
    mask = np.zeros((70, 90), np.uint8)
    mask[10:60, 10:80] = 255
    cv2.imwrite(str(tmp_path / "mask.png"), mask)
    js = tmp_path / "m.json"
    assert main(["image", str(picture), "--mask", str(tmp_path / "mask.png"), "--tiles", "convex:8", "--n", "8",
                 "--stages", "relax", "--features", "0", "--json", str(js), "--quiet"]) == 0
    xy = np.concatenate([np.asarray(t["polygon"]) for t in json.loads(js.read_text())["tiles"]])
    assert xy.min() >= 9.5 - 1e-9 and xy[:, 0].max() <= 79.5 + 1e-9 and xy[:, 1].max() <= 59.5 + 1e-9


def test_classic_reports_the_same_quality_figures(tmp_path, picture, capsys):
    js = tmp_path / "c.json"
    assert main(["classic", str(picture), "--tile-size", "6", "--json", str(js), "--quiet"]) == 0
    assert "straddling" in capsys.readouterr().out
    quality = json.loads(js.read_text())["stats"]["image_quality"]
    assert 0 < quality["coverage"] < 1 and 0 <= quality["straddling"] <= 1 and quality["delta_e"] > 0


def test_the_alpha_channel_of_a_picture_is_its_mask(tmp_path):
    """Transparent pixels are not tiled (as ``pack --domain`` reads alpha); an opaque alpha changes nothing."""
    img = np.zeros((70, 90, 4), np.uint8)
    img[..., :3] = (40, 180, 40)
    img[10:60, 10:80, 3] = 255
    cv2.imwrite(str(tmp_path / "cut.png"), img)
    js = tmp_path / "m.json"
    assert main(["image", str(tmp_path / "cut.png"), "--tiles", "convex:8", "--n", "8", "--stages", "relax",
                 "--features", "0", "--json", str(js), "--quiet"]) == 0
    xy = np.concatenate([np.asarray(t["polygon"]) for t in json.loads(js.read_text())["tiles"]])
    assert xy.min() >= 9.5 - 1e-9 and xy[:, 0].max() <= 79.5 + 1e-9 and xy[:, 1].max() <= 59.5 + 1e-9
    img[..., 3] = 0
    cv2.imwrite(str(tmp_path / "clear.png"), img)
    assert main(["image", str(tmp_path / "clear.png"), "--tiles", "convex:8", "--n", "8", "--stages", "relax",
                 "--json", str(tmp_path / "clear.json"), "--quiet"]) == 2
    assert not (tmp_path / "clear.json").exists()


def _photo(path: Path, width: int, height: int) -> Path:
    """A smooth picture of ``width`` x ``height`` with a disc: something to segment at any size."""
    y, x = np.mgrid[0:height, 0:width]
    img = np.dstack([255 * x / width, 255 * y / height, np.full_like(x, 90.0)]).astype(np.uint8)
    cv2.circle(img, (width // 2, height // 2), min(width, height) // 4, (250, 250, 250), -1)
    cv2.imwrite(str(path), img)
    return path


def test_a_large_picture_is_worked_at_max_side_and_the_summary_says_so(tmp_path, capsys):
    photo, js = _photo(tmp_path / "big.png", 200, 150), tmp_path / "m.json"
    assert main(["image", str(photo), "--max-side", "100", "--tiles", "convex:8", "--stages", "relax",
                 "--json", str(js), "--quiet"]) == 0
    out = capsys.readouterr().out
    assert ", picture 200x150 worked at 100x75 (--max-side)" in out
    assert "(defaults for the picture: --n 117, --scale 2)" in out  # 100 x 75 pixels / 8^2
    doc = json.loads(js.read_text())
    assert doc["params"]["image_size"] == [100, 75] and doc["params"]["n"] == 117
    assert main(["classic", str(photo), "--max-side", "100", "--json", str(js), "--quiet"]) == 0
    assert ", picture 200x150 worked at 100x75 (--max-side)" in capsys.readouterr().out
    assert np.array([t["center"] for t in json.loads(js.read_text())["tiles"]]).max() < 100


def test_the_default_tile_count_follows_the_picture_up_to_a_ceiling():
    from cli.image import MAX_DEFAULT_TILES, default_tiles

    assert default_tiles(90 * 70) == 98 and default_tiles(800 * 600) == MAX_DEFAULT_TILES == 1000
    assert default_tiles(10) == 1


def test_the_default_png_scale_is_capped_for_a_wide_picture(tmp_path, capsys):
    """3000 px worked in full: scale 2 would draw 6000 px; the PNG keeps to 4096."""
    photo, png = _photo(tmp_path / "wide.png", 3000, 60), tmp_path / "m.png"
    assert main(["image", str(photo), "--max-side", "0", "--n", "6", "--tiles", "convex:8", "--stages", "relax",
                 "--features", "0", "-o", str(png), "--quiet"]) == 0
    assert "--scale 1.37" in capsys.readouterr().out
    assert cv2.imread(str(png)).shape[1] == 4096


SCORED_SUITE = """
seeds = [1]
[defaults]
image = "skimage:chelsea"
size = [150, 100]
quality_tiles = 40
[[runs]]
id = "barriers"
method = "image"
tiles = "convex:6"
n = 40
params = { features = 0.5, stages = "relax" }
[[runs]]
id = "no-barriers"
method = "image"
tiles = "convex:6"
n = 40
params = { features = 0.0, stages = "relax" }
[[runs]]
id = "graphcut"
method = "graphcut"
params = { tile_size = 9 }
[[runs]]
id = "hausner"
method = "hausner"
params = { tile_size = 12 }
"""


def test_compare_scores_every_image_method_on_one_picture(tmp_path):
    (tmp_path / "s.toml").write_text(SCORED_SUITE)
    out = tmp_path / "out"
    assert main(["compare", str(tmp_path / "s.toml"), "-o", str(out), "--quiet"]) == 0
    runs = {r["id"]: r["jobs"][0] for r in json.loads((out / "results.json").read_text())["runs"]}
    for job in runs.values():
        f = job["figures"]
        assert 0 < f["picture_coverage_%"] < 100 and 0 <= f["straddling_%"] <= 100 and f["delta_e"] > 0
        assert main(["check", str(out / job["layout"])]) == 0 and cv2.imread(str(out / job["picture"])) is not None
    assert runs["barriers"]["figures"]["straddling_%"] <= runs["no-barriers"]["figures"]["straddling_%"]


def test_image_with_a_palette_writes_its_bill_and_sheet(tmp_path, picture, capsys):
    palette = tmp_path / "tiles.csv"
    palette.write_text("name,rgb,count\nred,#c82828,6\nrose,#d07070,\ngreen,#28b428,\nwhite,#fafafa,\n")
    js, bom, sheet = tmp_path / "m.json", tmp_path / "bom.csv", tmp_path / "sheet.svg"
    assert main(["image", str(picture), "--tiles", "convex:12", "--n", "20", "--seed", "2", "--stages", "relax",
                 "--palette", str(palette), "--diffusion", "0.5", "--bom", str(bom), "--sheet", str(sheet),
                 "--json", str(js), "--quiet"]) == 0
    assert "vs free colours" in capsys.readouterr().out
    doc = json.loads(js.read_text())
    colours = {(200, 40, 40), (208, 112, 112), (40, 180, 40), (250, 250, 250)}
    assert {tuple(t["color"]) for t in doc["tiles"]} <= colours
    assert sum(tuple(t["color"]) == (200, 40, 40) for t in doc["tiles"]) <= 6
    lines = bom.read_text().splitlines()
    assert lines[0] == "code,colour,rgb,shape,count,area_total"
    subtotals = [int(line.split(",")[4]) for line in lines[1:-1] if line.split(",")[3] == "all"]
    assert sum(subtotals) == int(lines[-1].split(",")[4]) == len(doc["tiles"])
    assert sheet.read_text().count("<text") == len(doc["tiles"]) + 1  # a code per tile and the title
    assert main(["check", str(js)]) == 0


@pytest.mark.parametrize("extra, message", [
    (["--bom", "bom.csv"], "--bom: needs --palette"),
    (["--palette", "nosuch.csv"], "nosuch.csv: no such palette file"),
    (["--palette", "lego", "--bom", "bom.txt"], "must end in .csv"),
])
def test_image_palette_options_are_checked_before_any_work(tmp_path, picture, capsys, extra, message):
    out = tmp_path / "m.json"
    assert main(["image", str(picture), "--n", "10", "--json", str(out), *extra]) == 2
    assert message in capsys.readouterr().err
    assert not out.exists()


def test_image_with_edge_following_tiles(tmp_path, picture, capsys):
    js = tmp_path / "m.json"
    assert main(["image", str(picture), "--tiles", "stones", "--n", "15", "--seed", "1", "--stages", "relax",
                 "--orient", "edges", "--barriers", "soft", "--json", str(js), "--quiet"]) == 0
    assert "edge alignment" in capsys.readouterr().out
    doc = json.loads(js.read_text())
    assert doc["params"]["orient"] == "edges" and doc["params"]["barriers"] == "soft"
    assert main(["check", str(js)]) == 0
