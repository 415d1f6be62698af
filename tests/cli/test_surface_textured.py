"""``mosaicist surface`` textured outputs (GLB, OBJ + MTL + PNG, the textured picture) and colour options."""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import numpy as np
import pytest
import trimesh

from cli.main import main

from .test_surface_cli import FAST, _main, _obj


@pytest.fixture(scope="module")
def ball(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("textured")
    return _obj(folder / "ball.obj", trimesh.creation.icosphere(2))


@pytest.fixture(scope="module")
def painted(ball):
    """The ball packed with every textured output, coloured from a projected two-colour image."""
    folder = ball.parent
    image = np.zeros((50, 50, 3), np.uint8)
    image[:, :25] = (0, 0, 255)  # BGR: red on the left, blue on the right
    image[:, 25:] = (255, 0, 0)
    cv2.imwrite(str(folder / "halves.png"), image)
    code, _ = _main([str(ball), *FAST, "--texture-size", "256", "--colour-image", str(folder / "halves.png"),
                     "--view", "0,0", "--textured", str(folder / "t.glb"), "--obj", str(folder / "t.obj"),
                     "--png", str(folder / "t-picture.png"), "--json", str(folder / "t.json")])
    return folder, code


def test_textured_outputs_load_back(painted):
    folder, code = painted
    assert code == 0
    scene = trimesh.load(folder / "t.glb", process=False)
    (mesh,) = scene.geometry.values()
    assert mesh.visual.material.baseColorTexture.size == (256, 256)
    obj = trimesh.load(folder / "t.obj", process=False)
    assert np.asarray(obj.visual.material.image).shape == (256, 256, 3)
    assert "map_Kd t.png" in (folder / "t.mtl").read_text()
    picture = cv2.imread(str(folder / "t-picture.png"))
    assert picture.shape == (96, 96, 3)


def test_projected_colours_are_in_the_layout(painted):
    """Seen from +z, tiles wholly left of x = 0 are red, wholly right of it blue (the JSON records them)."""
    folder, _ = painted
    doc = json.loads((folder / "t.json").read_text())
    x = [np.array(t["polygon3d"])[:, 0] for t in doc["tiles"]]
    colour = np.array([t["color"] for t in doc["tiles"]])
    left, right = np.array([r.max() < 0 for r in x]), np.array([r.min() > 0 for r in x])
    assert left.sum() >= 5 and right.sum() >= 5
    assert (colour[left] == [255, 0, 0]).all() and (colour[right] == [0, 0, 255]).all()
    assert main(["check", str(folder / "t.json")]) == 0


def test_palette_is_seeded(ball, tmp_path):
    docs = []
    for k, seed in enumerate(("1", "1", "2")):
        out = tmp_path / f"p{k}.json"
        assert _main([str(ball), *FAST, "--palette", "#102030,#a0b0c0", "--seed", seed, "--json", str(out)])[0] == 0
        docs.append([t["color"] for t in json.loads(out.read_text())["tiles"]])
    assert docs[0] == docs[1] != docs[2]
    red = np.array(docs[0])[:, 0]
    assert (((red >= 0x10 * 0.92) & (red <= 0x10 * 1.08)) | ((red >= 0xa0 * 0.92) & (red <= 0xa0 * 1.08))).all()


@pytest.mark.parametrize("argv, expected", [
    (["--palette", "#12345"], "--palette: not a colour"),
    (["--view", "10"], "--view: expected AZIMUTH,ELEVATION"),
    (["--colour-image", "{t}/missing.png"], "missing.png: no such file"),
    (["--colour-image", "{t}/junk.png"], "junk.png: not a readable image"),
    (["--obj", "{t}/x.png"], "x.png: must end in .obj"),
    (["--obj", "{t}/x.obj", "--png", "{t}/x.png"], "x.png: given as two outputs (the texture file of --obj and --png)"),
])
def test_bad_colour_and_texture_options_are_one_line_exit_2(ball, tmp_path, capsys, argv, expected):
    (tmp_path / "junk.png").write_bytes(b"not a picture")
    argv = [a.replace("{t}", str(tmp_path)) for a in argv]
    code, _ = _main([str(ball), *FAST, "--textured", str(tmp_path / "o.glb"), "--json", str(tmp_path / "o.json"),
                     *argv])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and expected in err[0], err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["junk.png"]


def test_default_colours_come_from_the_mesh_vertex_colours(tmp_path):
    """A PLY with vertex colours, red above y = 0 and blue below: tiles wholly on one side take its colour."""
    mesh = trimesh.creation.icosphere(3)
    mesh.visual = trimesh.visual.ColorVisuals(mesh, vertex_colors=np.where(mesh.vertices[:, 1:2] > 0,
                                                                           [220, 30, 30, 255], [30, 30, 220, 255]))
    path = tmp_path / "painted.ply"
    path.write_bytes(mesh.export(file_type="ply"))
    assert _main([str(path), *FAST, "--json", str(tmp_path / "o.json")])[0] == 0
    doc = json.loads((tmp_path / "o.json").read_text())
    y = [np.array(t["polygon3d"])[:, 1] for t in doc["tiles"]]
    colour = np.array([t["color"] for t in doc["tiles"]])
    top, bottom = np.array([r.min() > 0.05 for r in y]), np.array([r.max() < -0.05 for r in y])
    assert top.sum() >= 3 and bottom.sum() >= 3
    assert (colour[top] == [220, 30, 30]).all() and (colour[bottom] == [30, 30, 220]).all()


def test_check_reads_the_tile_colours_back_from_the_textured_model(painted, tmp_path, capsys):
    folder, _ = painted
    capsys.readouterr()
    assert main(["check", str(folder / "t.json"), "--textured", str(folder / "t.glb")]) == 0
    assert "t.glb: OK: " in capsys.readouterr().out
    for model in ("t.glb", "t.obj"):
        assert main(["check", str(folder / "t.json"), "--textured", str(folder / model)]) == 0
    doc = json.loads((folder / "t.json").read_text())
    for t in doc["tiles"]:
        t["color"] = [255 - c for c in t["color"]]  # a layout the model does not show
    wrong = tmp_path / "wrong.json"
    wrong.write_text(json.dumps(doc))
    capsys.readouterr()
    assert main(["check", str(wrong), "--textured", str(folder / "t.glb")]) == 1
    assert "FAIL: 0.00% of" in capsys.readouterr().out
