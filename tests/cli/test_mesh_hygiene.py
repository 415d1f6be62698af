"""``mosaicist surface`` on awkward meshes: several objects, non-manifold edges, triangles larger than a tile."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import trimesh

from cli.main import main

#: A short run: one iteration per barrier phase.
FAST = ["--tiles", "convex", "--stages", "relax", "--iterations", "1", "--quiet"]


def _obj(path: Path, mesh: trimesh.Trimesh) -> Path:
    path.write_text(trimesh.exchange.obj.export_obj(mesh))
    return path


def _run(capfd, *argv) -> tuple[int, list[str], str]:
    code = main(["surface", *map(str, argv)])
    captured = capfd.readouterr()
    return code, captured.err.strip().splitlines(), captured.out


@pytest.fixture
def two_balls(tmp_path) -> Path:
    """Two separate spheres in one file, radius 1 and 0.5 (80% and 20% of the area)."""
    big = trimesh.creation.icosphere(2)
    small = trimesh.creation.icosphere(2, radius=0.5).apply_translation([3.0, 0.0, 0.0])
    return _obj(tmp_path / "balls.obj", trimesh.util.concatenate([big, small]))


def test_several_parts_pack_the_largest_with_a_warning(tmp_path, capfd, two_balls):
    out = tmp_path / "o.json"
    code, err, _ = _run(capfd, two_balls, "--n", "12", *FAST, "--json", out)
    assert code == 0
    assert err == [f"mosaicist: warning: {two_balls}: 2 separate parts; packing the largest (80.0% of the area; "
                   "--part K packs the K-th largest, --part 0 all of them)"]
    doc = json.loads(out.read_text())
    assert doc["domain"]["part"] == 1 and doc["domain"]["area"] == pytest.approx(trimesh.creation.icosphere(2).area)
    assert np.array([t["center"] for t in doc["tiles"]])[:, 0].max() < 1.5  # all on the big ball
    assert main(["check", str(out)]) == 0  # the check reloads the same part
    capfd.readouterr()


def test_part_chooses_one_and_zero_takes_all(tmp_path, capfd, two_balls):
    out = tmp_path / "o.json"
    code, err, _ = _run(capfd, two_balls, "--part", "2", "--n", "6", *FAST, "--json", out)
    assert code == 0 and err == []
    assert np.array([t["center"] for t in json.loads(out.read_text())["tiles"]])[:, 0].min() > 2
    code, err, _ = _run(capfd, two_balls, "--part", "0", "--n", "12", *FAST, "--json", out)
    assert code == 0 and err == [] and "part" not in json.loads(out.read_text())["domain"]


def test_a_part_the_mesh_lacks_is_bad_input(tmp_path, capfd, two_balls):
    code, err, _ = _run(capfd, two_balls, "--part", "3", *FAST, "--json", tmp_path / "o.json")
    assert code == 2 and err == [f"mosaicist: error: {two_balls}: --part 3: the mesh has 2 parts"]
    assert not (tmp_path / "o.json").exists()


def test_non_manifold_edges_are_counted_in_a_warning(tmp_path, capfd):
    """Two fins on the diagonal of a square sheet: one edge shared by four triangles."""
    v = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0.5, 0.5, 1), (0.5, 0.5, -1)]
    f = [(0, 1, 2), (0, 2, 3), (0, 2, 4), (0, 2, 5)]
    mesh = _obj(tmp_path / "fin.obj", trimesh.Trimesh(v, f, process=False))
    code, err, _ = _run(capfd, mesh, "--n", "4", *FAST, "--json", tmp_path / "o.json")
    assert code == 0
    assert err == [f"mosaicist: warning: {mesh}: 1 non-manifold edge(s) (each shared by more than two faces); "
                   "packed as they are"]


def test_a_coarse_mesh_is_refined_to_the_tile_size_and_the_layout_records_it(tmp_path, capfd):
    """An open box of 10 triangles; a tile is 0.5 units across (48 tiles on area 12), the box's edges 2 units."""
    box = trimesh.creation.box(extents=(2, 2, 1))
    box = trimesh.Trimesh(box.vertices, box.faces[box.face_normals[:, 2] < 0.5], process=False)
    assert len(box.faces) == 10
    mesh, out = _obj(tmp_path / "box.obj", box), tmp_path / "o.json"
    code, err, summary = _run(capfd, mesh, "--n", "48", *FAST, "--json", out)
    assert code == 0 and err == []
    assert "mesh refined to edges <= 0.5 (" in summary
    doc = json.loads(out.read_text())
    assert doc["domain"]["max_edge"] == pytest.approx(0.5) and doc["domain"]["area"] == pytest.approx(12.0)
    assert main(["check", str(out)]) == 0  # the check refines the same way
    capfd.readouterr()
    code, err, summary = _run(capfd, mesh, "--n", "1", *FAST, "--json", out)  # a tile larger than the triangles
    assert code == 0 and "refined" not in summary and "max_edge" not in json.loads(out.read_text())["domain"]
