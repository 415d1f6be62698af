import json

import pytest

from cli.main import main


def test_pack_end_to_end_then_independent_check(tmp_path, capsys):
    out = tmp_path / "m.svg"
    js = tmp_path / "m.json"
    png = tmp_path / "m.png"
    code = main(["pack", "--domain", "rect:5x5", "--tiles", "convex:20", "--n", "25", "--seed", "3",
                 "--stages", "relax", "--iterations", "2", "-o", str(out), "--json", str(js), "--png", str(png),
                 "--quiet"])
    assert code == 0
    summary = capsys.readouterr().out
    assert "25 tiles" in summary and "coverage" in summary
    assert out.read_text().startswith("<?xml") and png.stat().st_size > 1000
    doc = json.loads(js.read_text())
    assert doc["format"] == "mosaicist.layout/1" and doc["seed"] == 3
    assert main(["check", str(js)]) == 0
    doc["coverage"] += 0.01  # a wrong claim is caught
    js.write_text(json.dumps(doc))
    assert main(["check", str(js)]) == 1
    other = tmp_path / "report.json"
    other.write_text("{}")
    capsys.readouterr()
    assert main(["check", str(other), str(js)]) == 2  # every file is still reported
    assert capsys.readouterr().out.count("\n") == 2


@pytest.mark.parametrize("args, message", [
    (["pack", "--domain", "missing.json"], "missing.json: no such file"),
    (["pack", "--tiles", "nope"], "nope: no such file"),
    (["pack", "--n", "0"], "must be > 0"),
    (["pack", "--stages", "replace,relax"], "prefix"),
])
def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys, args, message):
    out = tmp_path / "x.svg"
    code = main(args + ["-o", str(out), "--quiet"])
    err = capsys.readouterr().err.strip()
    assert code == 2
    assert len(err.splitlines()) == 1 and message in err
    assert not out.exists()


def test_stages_fill_runs_the_whole_of_algorithm_1(tmp_path, capsys):
    js = tmp_path / "f.json"
    assert main(["pack", "--domain", "rect:4x4", "--tiles", "convex:10", "--n", "16", "--stages", "fill",
                 "--iterations", "1", "--json", str(js), "--quiet"]) == 0
    doc = json.loads(js.read_text())
    assert doc["params"]["stages"] == ["relax", "permute", "replace", "fill"]
    assert list(doc["stats"]["coverage"]) == ["relax", "permute", "replace", "fill"]
    assert "> fill " in capsys.readouterr().out
    assert main(["check", str(js)]) == 0


def test_self_intersecting_domain_polygon(tmp_path, capsys):
    bad = tmp_path / "bow.json"
    bad.write_text(json.dumps({"exterior": [[0, 0], [2, 2], [2, 0], [0, 2]]}))
    assert main(["pack", "--domain", str(bad), "-o", str(tmp_path / "x.svg")]) == 2
    assert "not simple" in capsys.readouterr().err


def test_tiles_contact_sheet_and_export(tmp_path):
    sheet = tmp_path / "sheet.png"
    assert main(["tiles", "letters:ABC", "-o", str(sheet)]) == 0
    assert sheet.stat().st_size > 500
    js = tmp_path / "t.json"
    assert main(["tiles", "convex:5", "-o", str(js)]) == 0
    assert len(json.loads(js.read_text())["tiles"]) == 5
