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


def test_bench_image_scores_every_method_on_one_picture(tmp_path, capsys):
    out = tmp_path / "b"
    assert main(["bench", "image", "--cases", "chelsea", "--max-side", "150", "--tiles", "convex:6", "--n", "40",
                 "--stages", "relax", "--features", "0.5", "--repeat", "1", "--out", str(out)]) == 0
    rows = json.loads((out / "report.json").read_text())["rows"]
    assert [r["method"] for r in rows] == ["barriers-0.5-convex:6", "no-barriers-convex:6", "graphcut", "hausner"]
    for r in rows:
        assert 0 < r["coverage_%"] < 100 and 0 <= r["straddling_%"] <= 100 and r["delta_e"] > 0
        assert main(["check", r["_layout"]]) == 0
        assert cv2.imread(r["_picture"]).shape[:2] == (100, 150)
    assert rows[0]["straddling_%"] <= rows[1]["straddling_%"]
    before = {r["method"]: (r["coverage_%"], r["straddling_%"], r["delta_e"]) for r in rows}
    (out / rows[0]["_picture"].split("/")[-1]).unlink()
    assert main(["bench", "image", "--rescore", "--max-side", "150", "--n", "40", "--out", str(out)]) == 0
    again = json.loads((out / "report.json").read_text())["rows"]
    assert {r["method"]: (r["coverage_%"], r["straddling_%"], r["delta_e"]) for r in again} == before
    assert Path(rows[0]["_picture"]).is_file()  # pictures are drawn again from the layouts
