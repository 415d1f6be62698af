"""Bad input anywhere on the command line: one line on stderr, exit code 2, no output file, no traceback."""

from __future__ import annotations

import json
import os
from pathlib import Path

import cv2
import numpy as np
import pytest

from cli.main import main
from mosaic2d.engine.pipeline import Engine

FAST = ["--domain", "rect:3x3", "--tiles", "convex:5", "--n", "4", "--stages", "relax", "--iterations", "1", "--quiet"]


@pytest.fixture
def files(tmp_path) -> dict[str, Path]:
    """Inputs: a picture, a truncated PNG and JPEG, a folder named like a file, malformed domain JSON, meshes."""
    img = np.zeros((40, 48, 3), np.uint8)
    img[:, 24:] = (30, 200, 90)
    cv2.circle(img, (24, 20), 12, (250, 250, 250), -1)
    out = {"picture": tmp_path / "pic.png", "truncated_png": tmp_path / "cut.png", "truncated_jpg": tmp_path / "cut.jpg",
           "folder": tmp_path / "folder.png", "bow": tmp_path / "bow.json", "no_exterior": tmp_path / "noext.json",
           "cube": tmp_path / "cube.obj", "point_cloud": tmp_path / "points.obj", "truncated_glb": tmp_path / "cut.glb",
           "glb_folder": tmp_path / "folder.glb", "weights": tmp_path / "weights.json"}
    cv2.imwrite(str(out["picture"]), img)
    data = out["picture"].read_bytes()
    out["truncated_png"].write_bytes(data[:len(data) - 20])
    ok, jpg = cv2.imencode(".jpg", img)
    out["truncated_jpg"].write_bytes(jpg.tobytes()[:len(jpg) // 2])
    out["folder"].mkdir()
    out["weights"].write_text(json.dumps({"nosuch": 2}))
    out["bow"].write_text(json.dumps({"exterior": [[0, 0], [2, 2], [2, 0], [0, 2]]}))
    out["no_exterior"].write_text(json.dumps({"polygon": {"holes": []}}))
    corners = [(x, y, z) for z in (0, 1) for y in (0, 1) for x in (0, 1)]
    faces = [(1, 4, 2), (1, 3, 4), (5, 6, 8), (5, 8, 7), (1, 2, 6), (1, 6, 5),
             (2, 4, 8), (2, 8, 6), (4, 3, 7), (4, 7, 8), (3, 1, 5), (3, 5, 7)]
    out["cube"].write_text("".join(f"v {x} {y} {z}\n" for x, y, z in corners) + "".join(f"f {a} {b} {c}\n" for a, b, c in faces))
    out["point_cloud"].write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\n")
    out["truncated_glb"].write_bytes(b"glTF\x02\x00\x00\x00")
    out["glb_folder"].mkdir()
    out["empty_png"] = tmp_path / "empty.png"
    out["empty_png"].write_bytes(b"")
    out["one_pixel"] = tmp_path / "one.png"
    cv2.imwrite(str(out["one_pixel"]), img[:1, :1])
    out["small_mask"] = tmp_path / "mask.png"
    cv2.imwrite(str(out["small_mask"]), img[:20, :20])
    out["bow_font"] = tmp_path / "bow.ttf"
    out["bow_font"].write_text(out["bow"].read_text())
    out["read_only"] = tmp_path / "ro.json"
    out["read_only"].write_text("kept")
    out["read_only"].chmod(0o444)
    out["blank_mask"] = tmp_path / "blank.png"
    cv2.imwrite(str(out["blank_mask"]), np.zeros((40, 48), np.uint8))
    return out


def unwritable_folder(tmp_path: Path) -> Path:
    """A folder this process cannot create files in (a read-only folder; /proc/self as root, who ignores modes)."""
    if os.geteuid() != 0:
        ro = tmp_path / "readonly"
        ro.mkdir()
        ro.chmod(0o555)
        return ro
    return Path("/proc/self")


def refuse_to_start(engine):
    raise AssertionError("the engine started on bad input")


def outputs_in(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.suffix in (".svg", ".png", ".json", ".glb", ".tmp", ".bak", ".probe"))


CASES = {
    # name: (argv template, expected text in the one line); {t} is the test folder, {picture} etc. the inputs
    "n-exhausts-memory": (["pack", "--n", "10000000", "-o", "{t}/o.svg"], "10000000 tiles would need about"),
    "n-negative": (["pack", "--n", "-3", "-o", "{t}/o.svg"], "argument --n: must be > 0, got -3"),
    "seed-negative": (["pack", *FAST, "--seed", "-1", "-o", "{t}/o.svg"], "argument --seed: must be >= 0, got -1"),
    "letters-glyph-missing": (["pack", "--tiles", "letters:火é", "-o", "{t}/o.svg"],
                              "letters: the font DejaVuSans-Bold.ttf has no glyph for '火' (U+706B)"),
    "letters-font-missing": (["tiles", "letters:AB@{t}/none.ttf"], "{t}/none.ttf: no such font file"),
    "letters-font-unreadable": (["tiles", "letters:AB@{bow_font}"], "{bow_font}: not a readable font"),
    "tile-size-exceeds-domain": (["pack", "--tile-size", "30", "-o", "{t}/o.svg"],
                                 "--tile-size: tile size 30 exceeds the domain (area 400"),
    "output-read-only-file": (["pack", *FAST, "--json", "{read_only}"], "{read_only}: the existing file is read-only"),
    "tiles-output-read-only-file": (["tiles", "convex:3", "-o", "{read_only}"], "the existing file is read-only"),
    "n-not-a-number": (["pack", "--n", "many", "-o", "{t}/o.svg"], "expected an integer, got 'many'"),
    "tile-size-zero": (["pack", "--tile-size", "0", "-o", "{t}/o.svg"], "argument --tile-size: must be > 0"),
    "diversity-above-1": (["pack", "--diversity", "2", "-o", "{t}/o.svg"], "argument --diversity: must be in [0, 1]"),
    "max-share-zero": (["pack", "--max-share", "0", "-o", "{t}/o.svg"], "argument --max-share: must be in (0, 1]"),
    "max-share-above-1": (["pack", "--max-share", "1.5", "-o", "{t}/o.svg"], "argument --max-share: must be in"),
    "weights-unknown-shape": (["pack", "--tiles", "convex:5", "--weights", "{weights}", "-o", "{t}/o.svg"],
                              "no shape named 'nosuch' in the tile set"),
    "diversity-other-method": (["pack", "--method", "fritzsche", "--diversity", "0.5", "-o", "{t}/o.svg"],
                               "apply to --method hu2016 only"),
    "tile-size-nan": (["pack", "--tile-size", "nan", "-o", "{t}/o.svg"], "must be a finite number"),
    "default-n-absurd": (["pack", "--domain", "rect:1000x1000", "-o", "{t}/o.svg"], "would need 1000000 tiles"),
    "demo-n-negative": (["demo", "--n", "-4", "--out", "{t}/demo"], "argument --n: must be > 0, got -4"),
    "demo-n-exhausts-memory": (["demo", "--n", "10000000", "--out", "{t}/demo"], "would need about"),
    "demo-out-is-a-file": (["demo", "--out", "{bow}"], "is a file, expected a folder"),
    "demo-out-parent-missing": (["demo", "--out", "{t}/no/demo"], "does not exist"),
    "classic-size-is-not-an-option": (["classic", "{picture}", "--size", "100", "-o", "{t}/o.png"],
                                      "unrecognized arguments: --size 100"),
    "classic-scale-zero": (["classic", "{picture}", "--scale", "0", "-o", "{t}/o.png"], "argument --scale: must be > 0"),
    "classic-tile-size-zero": (["classic", "{picture}", "--tile-size", "0", "-o", "{t}/o.png"], "must be > 0"),
    "check-negative-tolerance": (["check", "{bow}", "--tolerance", "-1"], "argument --tolerance: must be >= 0, got -1"),
    "output-folder-missing": (["pack", *FAST, "-o", "{t}/nodir/o.svg"], "output folder {t}/nodir does not exist"),
    "json-folder-missing": (["pack", *FAST, "--json", "{t}/nodir/o.json"], "does not exist"),
    "png-folder-missing": (["pack", *FAST, "--png", "{t}/nodir/o.png"], "does not exist"),
    "tiles-folder-missing": (["tiles", "convex:3", "-o", "{t}/nodir/x.png"], "output folder {t}/nodir does not exist"),
    "classic-folder-missing": (["classic", "{picture}", "-o", "{t}/nodir/x.png"], "does not exist"),
    "classic-output-is-a-folder": (["classic", "{picture}", "-o", "{folder}"], "is a folder, expected an output file name"),
    "classic-output-read-only": (["classic", "{picture}", "-o", "{ro}/x.png"], "cannot write in folder {ro}"),
    "demo-out-read-only": (["demo", "--out", "{ro}/demo"], "cannot write in folder {ro}"),
    "output-is-a-folder": (["pack", *FAST, "-o", "{folder}"], "{folder}: is a folder, expected an output file name"),
    "tiles-output-is-a-folder": (["tiles", "convex:3", "-o", "{folder}"], "is a folder, expected an output file name"),
    "output-read-only": (["pack", *FAST, "-o", "{ro}/o.svg"], "cannot write in folder {ro}"),
    "tiles-output-read-only": (["tiles", "convex:3", "-o", "{ro}/x.json"], "cannot write in folder {ro}"),
    "same-output-twice": (["pack", *FAST, "-o", "{t}/o.json", "--json", "{t}/o.json"], "given as two outputs"),
    "output-kind-unknown": (["pack", *FAST, "-o", "{t}/o.txt"], "output must end in .svg, .png or .json"),
    "tiles-output-kind-unknown": (["tiles", "convex:3", "-o", "{t}/o.txt"], "output must end in .png or .json"),
    "domain-is-a-folder": (["pack", "--domain", "{t}", "-o", "{t}/o.svg"], "{t}: is a folder, expected a domain file"),
    "image-is-a-folder": (["classic", "{folder}", "-o", "{t}/o.png"], "{folder}: is a folder, expected a file"),
    "stones-photo-is-a-folder": (["tiles", "stones:{folder}"], "{folder}: is a folder, expected a file"),
    "domain-full-path-named": (["pack", "--domain", "{bow}", "-o", "{t}/o.svg"], "{bow}: domain polygon is not simple"),
    "domain-field-missing": (["pack", "--domain", "{no_exterior}", "-o", "{t}/o.svg"],
                             "{no_exterior}: bad polygon (missing field 'exterior')"),
    "truncated-png-image": (["classic", "{truncated_png}", "-o", "{t}/o.png"], "{truncated_png}: not a readable image"),
    "truncated-png-domain": (["pack", "--domain", "{truncated_png}", "-o", "{t}/o.svg"], "not a readable image"),
    "truncated-jpeg-image": (["classic", "{truncated_jpg}", "-o", "{t}/o.png"], "not a readable image"),
    "missing-image": (["classic", "{t}/none.png", "-o", "{t}/o.png"], "{t}/none.png: no such file"),
    "stages-for-a-baseline": (["pack", "--method", "fritzsche", "--stages", "relax", "-o", "{t}/o.svg"],
                              "--stages: --stages applies to --method hu2016 only"),
    "image-truncated-png": (["image", "{truncated_png}", "-o", "{t}/o.png"], "{truncated_png}: not a readable image"),
    "image-truncated-jpeg": (["image", "{truncated_jpg}", "-o", "{t}/o.png"], "{truncated_jpg}: not a readable image"),
    "image-zero-size-file": (["image", "{empty_png}", "-o", "{t}/o.png"], "{empty_png}: "),
    "image-one-pixel": (["image", "{one_pixel}", "-o", "{t}/o.png"], "{one_pixel}: expected an RGB picture of at least 2x2"),
    "image-missing": (["image", "{t}/none.png", "-o", "{t}/o.png"], "{t}/none.png: no such file"),
    "image-is-a-folder-too": (["image", "{folder}", "-o", "{t}/o.png"], "{folder}: is a folder, expected a file"),
    "image-mask-other-size": (["image", "{picture}", "--mask", "{small_mask}", "-o", "{t}/o.png"],
                              "{small_mask}: mask is 20x20 pixels, the picture 48x40"),
    "image-mask-blank": (["image", "{picture}", "--mask", "{blank_mask}", "-o", "{t}/o.png"], "{blank_mask}: mask has no"),
    "image-tile-larger-than-picture": (["image", "{picture}", "--tile-size", "500", "-o", "{t}/o.png"],
                                       "tile size 500 px exceeds the picture (48x40 px)"),
    "image-features-above-1": (["image", "{picture}", "--features", "1.5", "-o", "{t}/o.png"],
                               "argument --features: must be in [0, 1]"),
    "image-n-and-tile-size": (["image", "{picture}", "--n", "5", "--tile-size", "4"], "not allowed with argument"),
    "image-colour-unknown": (["image", "{picture}", "--colour", "mode"], "argument --colour: invalid choice"),
    "image-output-kind-unknown": (["image", "{picture}", "-o", "{t}/o.gif"], "output must end in .svg, .png or .json"),
    "image-stages-bad": (["image", "{picture}", "--stages", "permute,fill", "-o", "{t}/o.png"], "stages must be a prefix"),
    "unknown-subcommand": (["nonsense"], "invalid choice: 'nonsense'"),
    "compare-report-read-only": (["compare", "quick", "-o", "{ro}"], "cannot write in folder {ro}"),
    "compare-out-is-a-file": (["compare", "quick", "-o", "{bow}"], "{bow}: is a file, expected a folder"),
    "compare-unknown-suite": (["compare", "nosuch"], "nosuch: no such suite"),
    "surface-mesh-is-a-folder": (["surface", "{glb_folder}", "--json", "{t}/o.json"], "{glb_folder}: is a folder"),
    "surface-missing-mesh": (["surface", "{t}/none.obj", "--json", "{t}/o.json"], "{t}/none.obj: no such file"),
    "surface-mesh-without-faces": (["surface", "{point_cloud}", "--json", "{t}/o.json"], "the mesh has no faces"),
    "surface-truncated-glb": (["surface", "{truncated_glb}", "--json", "{t}/o.json"], "{truncated_glb}: not a readable"),
    "surface-output-folder-missing": (["surface", "{cube}", "-o", "{t}/nodir/o.glb"], "output folder {t}/nodir does not exist"),
    "surface-output-is-a-folder": (["surface", "{cube}", "-o", "{glb_folder}"], "is a folder, expected an output file name"),
    "surface-output-read-only": (["surface", "{cube}", "--json", "{ro}/o.json"], "cannot write in folder {ro}"),
    "surface-output-kind-unknown": (["surface", "{cube}", "-o", "{t}/o.png"], "{t}/o.png: must end in .glb"),
    "surface-n-exhausts-memory": (["surface", "{cube}", "--n", "10000000", "--json", "{t}/o.json"],
                                  "--n: 10000000 tiles would need about"),
    "surface-n-negative": (["surface", "{cube}", "--n", "-1"], "argument --n: must be > 0, got -1"),
    "surface-chart-angle-90": (["surface", "{cube}", "--chart-angle", "90", "--json", "{t}/o.json"],
                               "argument --chart-angle: must be between 0 and 90 degrees, got 90"),
    "surface-feature-angle-180": (["surface", "{cube}", "--feature-angle", "180", "--json", "{t}/o.json"],
                                  "--feature-angle: must be below 180 degrees"),
    "surface-tiles-is-a-folder": (["surface", "{cube}", "--tiles", "stones:{folder}", "--json", "{t}/o.json"],
                                  "{folder}: is a folder, expected a file"),
}


@pytest.mark.parametrize("case", list(CASES))
def test_bad_input_gives_one_line_exit_2_and_no_output(tmp_path, files, capfd, monkeypatch, case):
    argv, expected = CASES[case]
    # refused before the work: were a check broken, the engine must not start (--n 10000000 would take 14 GB)
    monkeypatch.setattr(Engine, "__post_init__", refuse_to_start)
    names = {"t": str(tmp_path), "ro": str(unwritable_folder(tmp_path)), **{k: str(v) for k, v in files.items()}}
    argv = [a.format(**names) for a in argv]
    before = outputs_in(tmp_path)
    code = main(argv)
    err = capfd.readouterr().err  # file-descriptor level: also what C libraries (libpng) would print
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert expected.format(**names) in lines[0]
    assert "Traceback" not in err and "Error:" not in lines[0].replace("error:", "")
    assert outputs_in(tmp_path) == before
    assert not (tmp_path / "demo").exists() and not (tmp_path / "b").exists()


def test_a_mask_domain_without_tile_size_gets_400_tiles(files):
    from cli.main import build_parser
    from cli.pack import IMAGE_DEFAULT_TILES, default_count
    from mosaic2d.plane import load_domain

    parser = build_parser()
    mask = str(files["picture"])
    domain = load_domain(mask)
    assert domain.area > 500  # pixels: the tile-unit default would be one tile per pixel
    assert default_count(parser.parse_args(["pack", "--domain", mask]), domain) == IMAGE_DEFAULT_TILES == 400
    assert default_count(parser.parse_args(["pack", "--domain", mask, "--tile-size", "5"]), domain) == round(
        domain.area / 25)
    assert default_count(parser.parse_args(["pack", "--domain", mask, "--n", "7"]), domain) == 7
    assert default_count(parser.parse_args(["pack", "--domain", "rect:4x5"]), load_domain("rect:4x5")) == 20


def test_outputs_are_all_or_nothing(tmp_path, capfd, monkeypatch):
    """The third of three outputs fails to be written: the first two are not left behind (nor temporaries)."""
    import mosaic2d.io.files as fileio

    real = os.replace
    calls = []

    def third_fails(src, dst):
        if not str(dst).startswith(str(tmp_path)):  # numba's cache also renames files; leave it alone
            return real(src, dst)
        calls.append(dst)
        if len(calls) == 3:
            raise OSError(28, "No space left on device", str(dst))
        return real(src, dst)

    old = tmp_path / "o.json"
    old.write_text("previous run")
    monkeypatch.setattr(fileio.os, "replace", third_fails)
    code = main(["pack", *FAST, "--json", str(old), "--svg", str(tmp_path / "o.svg"), "--png", str(tmp_path / "o.png")])
    err = capfd.readouterr().err
    assert code == 2 and len(err.strip().splitlines()) == 1 and "No space left on device" in err
    assert len(calls) == 4  # three writes, the third failing, then the restore of o.json's old content
    assert sorted(p.name for p in tmp_path.iterdir()) == ["o.json"]
    assert old.read_text() == "previous run"  # an overwritten output gets its old content back


def test_no_output_when_the_image_is_unreadable_even_with_every_output(tmp_path, files, capfd):
    outs = [tmp_path / "o.png", tmp_path / "o.json", tmp_path / "o.svg"]
    code = main(["classic", str(files["truncated_png"]), "-o", str(outs[0]), "--json", str(outs[1]), "--svg", str(outs[2])])
    assert code == 2 and len(capfd.readouterr().err.strip().splitlines()) == 1
    assert not any(p.exists() for p in outs)
