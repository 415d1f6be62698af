"""What a new user meets first: usage, --version, examples in --help, warnings as one line, letters of any font."""

from __future__ import annotations

from pathlib import Path

import matplotlib
import numpy as np
import pytest
import trimesh

from cli.main import COMMANDS, main
from mosaic2d.tilesets import load_tileset

from .test_bad_input import FAST

#: A font that has glyphs DejaVu Sans Bold lacks (Fraktur capitals), shipped with matplotlib.
STIX = Path(matplotlib.get_data_path()) / "fonts" / "ttf" / "STIXGeneral.ttf"


def test_bare_command_prints_the_usage_as_a_usage_error(capsys):
    assert main([]) == 2
    err = capsys.readouterr().err
    assert err.startswith("usage: mosaicist")
    assert all(name in err for name in COMMANDS)


def test_version(capsys):
    assert main(["--version"]) == 0
    assert capsys.readouterr().out.startswith("mosaicist 0.")


@pytest.mark.parametrize("command", list(COMMANDS))
def test_every_command_help_ends_with_an_example(command, capsys):
    assert main([command, "--help"]) == 0
    out = capsys.readouterr().out
    assert f"example:\n  mosaicist {command}" in out


@pytest.mark.parametrize("command, default", [("pack", "convex"), ("surface", "stones"), ("image", "stones")])
def test_the_default_tile_set_is_shown(command, default, capsys):
    main([command, "--help"])
    assert f"(default {default})" in " ".join(capsys.readouterr().out.split())


def test_a_run_without_outputs_warns_in_one_line(capfd):
    assert main(["pack", *FAST]) == 0
    err = capfd.readouterr().err.strip().splitlines()
    assert err == ["mosaicist: warning: no output named (-o, --json, --png, --svg): the result will only be summarised"]


def test_no_warning_with_an_output(tmp_path, capfd):
    assert main(["pack", *FAST, "--json", str(tmp_path / "o.json")]) == 0
    assert "warning" not in capfd.readouterr().err


def test_a_read_only_output_keeps_its_content_and_mode(tmp_path, capfd):
    out = tmp_path / "o.json"
    out.write_text("kept")
    out.chmod(0o444)
    assert main(["pack", *FAST, "--json", str(out)]) == 2
    assert "read-only" in capfd.readouterr().err
    assert out.read_text() == "kept" and out.stat().st_mode & 0o777 == 0o444


def test_a_library_warning_is_one_line_without_its_source(tmp_path, capfd):
    """A mesh with a degenerate face: the loader's warning, not Python's two-line form with the source line."""
    mesh = trimesh.creation.icosphere(1)
    faces = np.vstack([mesh.faces, [[0, 0, 1]]])
    path = tmp_path / "ball.obj"
    path.write_text(trimesh.exchange.obj.export_obj(trimesh.Trimesh(mesh.vertices, faces, process=False)))
    assert main(["surface", str(path), "--n", "8", "--tiles", "convex", "--stages", "relax", "--iterations", "1",
                 "--quiet", "--json", str(tmp_path / "o.json")]) == 0
    err = capfd.readouterr().err.strip().splitlines()
    assert err == [f"mosaicist: warning: {path}: dropped 1 degenerate or duplicate face(s)"]


def test_letters_from_another_font(tmp_path, capfd):
    fraktur = "\U0001d504\U0001d505"  # Fraktur A and B: not in DejaVu Sans Bold
    assert main(["tiles", f"letters:{fraktur}"]) == 2
    assert "no glyph for '\U0001d504' (U+1D504) nor '\U0001d505'" in capfd.readouterr().err
    tiles = load_tileset(f"letters:{fraktur}@{STIX}")
    assert [t.name for t in tiles] == [f"glyph-{c}" for c in fraktur]


def _aspect(spec: str) -> float:
    [tile] = load_tileset(spec)
    width, height = np.ptp(tile.vertices, axis=0)
    return float(height / width)


def test_accents_stay_on_their_letters():
    """é is taller than e by its accent; i keeps the default set's rule (its dot is dropped)."""
    assert _aspect("letters:é") > 1.25 * _aspect("letters:e")
    assert _aspect("letters:ñ") > 1.2 * _aspect("letters:n")
    assert _aspect("letters:i") == pytest.approx(_aspect("letters:ı"), rel=0.05)  # dotless i: same outline


def test_a_path_with_at_is_not_a_font(tmp_path):
    assert [t.name for t in load_tileset("letters:a@b")] == ["glyph-a", "glyph-@", "glyph-b"]
