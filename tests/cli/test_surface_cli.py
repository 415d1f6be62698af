"""``mosaicist surface`` end to end, and every way its input can be bad (one line, exit code 2, no output)."""

from __future__ import annotations

import contextlib
import io
import json
from functools import partial
from pathlib import Path

import numpy as np
import pytest
import trimesh

import cli.surface
from cli.main import main
from mosaic2d.engine.pipeline import pack

from .test_bad_input import outputs_in, unwritable_folder

#: A short run: one iteration per barrier phase (the CLI's --iterations).
FAST = ["--tiles", "convex", "--n", "30", "--stages", "relax", "--iterations", "1", "--size", "96", "--quiet"]


def _obj(path: Path, mesh: trimesh.Trimesh) -> Path:
    path.write_text(trimesh.exchange.obj.export_obj(mesh))
    return path


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """A tiny icosphere packed with all three outputs: ``(folder, exit code, stdout)``."""
    folder = tmp_path_factory.mktemp("surface")
    mesh = _obj(folder / "ball.obj", trimesh.creation.icosphere(2))
    code, out = _main([str(mesh), *FAST, "--json", str(folder / "x.json"), "--png", str(folder / "x.png"),
                       "-o", str(folder / "x.glb")])
    return folder, code, out


def _main(argv):
    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer):
        code = main(["surface", *argv])
    return code, buffer.getvalue()


def test_outputs_exist_and_pass_the_check(run, capsys):
    folder, code, out = run
    assert code == 0
    assert "30 tiles" in out and "coverage" in out
    doc = json.loads((folder / "x.json").read_text())
    assert doc["domain"]["kind"] == "surface" and doc["domain"]["mesh"] == str(folder / "ball.obj")
    assert len(doc["tiles"]) == 30 and all(len(t["polygon3d"][0]) == 3 and len(t["normal"]) == 3 for t in doc["tiles"])
    assert (folder / "x.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    scene = trimesh.load(folder / "x.glb")
    assert len(scene.geometry) >= 2  # the base mesh and the tiles
    assert main(["check", str(folder / "x.json")]) == 0
    assert "OK" in capsys.readouterr().out


def test_the_chart_angle_is_recorded_and_read_back(tmp_path):
    """``--chart-angle`` reaches the domain (charts within it of their tiles), the layout file and its reader."""
    from surface.domain import SurfaceDomain

    mesh = _obj(tmp_path / "ball.obj", trimesh.creation.icosphere(2))
    code, _ = _main([str(mesh), *FAST, "--chart-angle", "25", "--json", str(tmp_path / "x.json")])
    assert code == 0
    doc = json.loads((tmp_path / "x.json").read_text())
    assert doc["domain"]["chart_angle"] == 25.0
    assert SurfaceDomain.from_json(doc["domain"], str(tmp_path / "x.json")).chart_angle == 25.0


def test_check_finds_a_tile_moved_off_the_surface(run, tmp_path, capsys):
    folder, _, _ = run
    doc = json.loads((folder / "x.json").read_text())
    tile = doc["tiles"][0]
    lift = 0.05 * np.asarray(tile["normal"])
    tile["polygon3d"] = (np.asarray(tile["polygon3d"]) + lift).tolist()
    tile["center"] = (np.asarray(tile["center"]) + lift).tolist()
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(doc))
    assert main(["check", str(bad)]) == 1
    assert "tiles outside the domain" in capsys.readouterr().out


def _errors(tmp_path) -> dict[str, tuple[Path, str]]:
    """Bad meshes on disk: name -> (path, expected text in the error line)."""
    t = tmp_path
    files = {
        "text": ("text.obj", "hello world\nthis is not a mesh\n", "no triangle mesh in the file"),
        "empty": ("empty.obj", "", "no triangle mesh in the file"),
        "points": ("points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n", "no faces"),
        "nan": ("nan.obj", "v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n", "non-finite vertex coordinates"),
        "inf": ("inf.obj", "v 0 0 0\nv 1 0 0\nv 1e400 1 0\nf 1 2 3\n", "non-finite vertex coordinates"),
        "zero-area": ("line.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n", "zero total area"),
        "not-a-ply": ("pic.ply", "\x89PNG\r\n\x1a\n not a mesh", "not a readable PLY mesh"),
        "unknown-suffix": ("mesh.json", "{}", "unknown mesh format '.json'"),
    }
    out = {}
    for name, (file, text, expected) in files.items():
        (t / file).write_text(text)
        out[name] = (t / file, expected)
    out["missing"] = (t / "missing.obj", "no such file")
    (t / "folder.obj").mkdir()
    out["folder"] = (t / "folder.obj", "is a folder")
    return out


ERRORS = ["text", "empty", "points", "nan", "inf", "zero-area", "not-a-ply", "unknown-suffix", "missing", "folder"]


@pytest.mark.parametrize("name", ERRORS)
def test_bad_mesh_is_one_line_exit_2_and_no_output(tmp_path, capsys, name):
    path, expected = _errors(tmp_path)[name]
    out = tmp_path / "out"
    out.mkdir()
    code = main(["surface", str(path), *FAST, "--json", str(out / "x.json"), "--png", str(out / "x.png"),
                 "-o", str(out / "x.glb")])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and expected in err and str(path) in err and "Traceback" not in err
    assert list(out.iterdir()) == []


@pytest.mark.parametrize("argv, expected", [
    (["--n", "0"], "must be > 0"),
    (["--feature-angle", "200"], "must be below 180 degrees"),
    (["--tiles", "no-such-tiles"], "no-such-tiles"),
    (["-o", "{t}/x.svg"], "must end in .glb"),
    (["--json", "{t}/x.json", "--png", "{t}/x.json"], "must end in .png"),
])
def test_bad_options_are_one_line_exit_2(tmp_path, capsys, argv, expected):
    mesh = _obj(tmp_path / "ball.obj", trimesh.creation.icosphere(1))
    code = main(["surface", str(mesh), *FAST, *[a.format(t=tmp_path) for a in argv]])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and expected in err and "Traceback" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ball.obj"]


def test_unwritable_output_folder_writes_nothing(tmp_path, capsys):
    mesh = _obj(tmp_path / "ball.obj", trimesh.creation.icosphere(1))
    out = tmp_path / "out"
    out.mkdir()
    locked = unwritable_folder(tmp_path)
    code = main(["surface", str(mesh), *FAST, "--json", str(out / "x.json"), "--png", str(out / "x.png"),
                 "-o", str(locked / "x.glb")])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "Traceback" not in err
    assert outputs_in(out) == [] and not (locked / "x.glb").exists()


def test_non_orientable_moebius_strip_is_packed_or_refused(shared_data, tmp_path, capsys, monkeypatch):
    path = shared_data / "meshes" / "moebius_strip.obj"
    if not path.is_file():
        pytest.skip("moebius_strip.obj not present")
    # a shorter run than the CLI's defaults (no shrink-and-regrow cycles): only the outcome matters here
    monkeypatch.setattr(cli.surface, "pack", partial(pack, relax_cycles=0))
    code = main(["surface", str(path), *FAST, "--json", str(tmp_path / "m.json")])
    err = capsys.readouterr().err
    assert "Traceback" not in err
    if code == 0:
        assert main(["check", str(tmp_path / "m.json")]) == 0
    else:
        assert code == 2 and err.count("\n") == 1 and "orient" in err
        assert not (tmp_path / "m.json").exists()


def test_the_default_grout_is_unlike_every_stone_colour():
    """A palette colour close to the grout reads as a gap in the mosaic: CIEDE2000 >= 20 to each (the old light
    cement grey was 3.1 from the marble)."""
    from skimage.color import deltaE_ciede2000, rgb2lab

    from cli.main import build_parser
    from mosaic2d.io.render import parse_color
    from surface.colour import STONE_PALETTE

    grout = parse_color(build_parser().parse_args(["surface", "m.obj"]).grout)
    lab = rgb2lab(np.vstack([STONE_PALETTE, grout])[None] / 255.0)[0]
    assert deltaE_ciede2000(lab[:-1], np.repeat(lab[-1:], len(STONE_PALETTE), axis=0)).min() >= 20
