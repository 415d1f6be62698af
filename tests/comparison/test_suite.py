"""Suites: the shipped ones load, a bad one is one line naming the file and the problem, exit code 2."""

from __future__ import annotations

import pytest

from cli.comparison.methods import INPUTS, METHODS
from cli.comparison.plots import PLOTS
from cli.comparison.suite import PLOT_KINDS, load_suite, shipped_suites
from cli.main import main

from .conftest import TINY


@pytest.mark.parametrize("name", shipped_suites())
def test_shipped_suites_load_and_cite_their_figures(name):
    suite = load_suite(name, data="/nonexistent")
    assert suite.runs and all(r.method in METHODS for r in suite.runs)
    assert all(r.paper.source for r in suite.runs if r.paper)
    assert len({r.id for r in suite.runs}) == len(suite.runs)


def test_shipped_suites_are_the_benchmarks_and_quick():
    assert set(shipped_suites()) == {"classic", "cvt", "diversity", "fixed", "grow", "image", "pack", "paper", "quick",
                                     "realtiles", "scale", "surface", "surface-timing", "image-timing"}


def test_each_paper_figure_is_given_once():
    """A published figure (value and source) is typed in one suite, for one run, or runs that are one job."""
    seen: dict[tuple, set] = {}
    for name in shipped_suites():
        if name == "quick":  # its figures are quoted beside small runs, named as the larger runs' in the source
            continue
        for run in load_suite(name, data="/nonexistent").runs:
            if run.paper:
                seen.setdefault((run.paper.value, run.paper.source), set()).add(
                    (name, repr(sorted(run.config(1).items()))))
    assert seen and all(len(jobs) == 1 for jobs in seen.values())


def test_every_plot_kind_is_drawn_and_every_method_input_is_known():
    assert set(PLOT_KINDS) == set(PLOTS)
    assert all(name in INPUTS for m in METHODS.values() for name in m.inputs)


def test_defaults_fill_only_what_a_method_reads(tiny):
    suite = load_suite(str(tiny))
    runs = {r.id: r for r in suite.runs}
    assert runs["hu-convex-30"].inputs == {"domain": "rect:6x6", "tiles": "convex"}
    assert runs["graphcut-astronaut"].inputs == {"image": "skimage:astronaut", "size": [48, 40]}
    assert runs["graphcut-astronaut"].n is None and runs["graphcut-astronaut"].seeds == (1,)
    assert runs["fritzsche-convex-20"].params == {"iterations": 5} and runs["hu-convex-20"].params["stages"] == "relax"
    assert list(suite.figures()) == ["Fig. A", "Fig. B", "Fig. C"]
    assert all(r.seeds == (1, 2, 3) for r in load_suite(str(tiny), seeds=3).runs)


def test_data_placeholder_is_the_data_folder(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text('[[runs]]\nid = "a"\nmethod = "hausner"\nimage = "{data}/images/x.png"\n')
    run = load_suite(str(path), data=str(tmp_path)).runs[0]
    assert run.inputs["image"] == f"{tmp_path.resolve()}/images/x.png"


BAD = {
    "toml": ("[[runs]\nid = 1", "not valid TOML"),
    "method": (TINY.replace('method = "fritzsche"', 'method = "nosuch"'), "run 'fritzsche-convex-20': unknown method 'nosuch'"),
    "field": (TINY.replace('label = "convex, 20 tiles"', 'colour = "red"'), "run 'hu-convex-20': unknown field 'colour'"),
    "field for method": (TINY.replace('params = { tile_size = 8 }', 'n = 3'), "unknown field 'n' for method graphcut"),
    "type": (TINY.replace("n = 30", 'n = "30"'), "field 'n' must be an integer"),
    "paper source": (TINY.replace(', source = "Fig. 13"', ""), "paper needs a value and its source"),
    "metric": (TINY.replace('metric = "minutes"', 'metric = "speed"'), "unknown paper metric 'speed'"),
    "duplicate": (TINY.replace('id = "hu-convex-30"', 'id = "hu-convex-20"'), "run 'hu-convex-20': run id used twice"),
    "plot": (TINY.replace('kind = "tile-frequency"', 'kind = "pie"'), "plots[2]: unknown plot kind 'pie'"),
    "plot run": (TINY.replace('runs = ["hu-convex-20"]', 'runs = ["nosuch"]'), "plots[2]: no such run 'nosuch'"),
    "seeds": (TINY.replace("seeds = [1, 2]", "seeds = []"), "seeds must be a non-empty list"),
    "tile set": (TINY.replace('tiles = "convex"\nparams = { iterations', 'tiles = "nosuchset"\nparams = { iterations'),
                 "run 'fritzsche-convex-20': tiles: "),
    "picture": (TINY.replace("skimage:astronaut", "missing.png"), "run 'graphcut-astronaut': image: "),
    "repeat": (TINY.replace('tiles = "convex"\npaper = { value = 80.0', 'repeat = 0\ntiles = "convex"\npaper = { value = 80.0'),
               "run 'hu-convex-20': repeat and quality_tiles must be > 0"),
    "process": (TINY.replace('tiles = "convex"\npaper = { value = 80.0', 'process = 1\ntiles = "convex"\npaper = { value = 80.0'),
                "field 'process' must be true or false"),
    "warmup": (TINY.replace("params = { tile_size = 8 }", "params = { tile_size = 8 }\nwarmup = true"),
               "run 'graphcut-astronaut': warmup needs a method that takes n"),
    "quality": (TINY.replace('tiles = "convex"\npaper = { value = 80.0', 'quality_tiles = 9\ntiles = "convex"\npaper = { value = 80.0'),
                "run 'hu-convex-20': quality_tiles needs a method of a picture"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_suite_is_one_line_naming_the_file(case, tmp_path, capsys):
    text, message = BAD[case]
    path = tmp_path / "bad.toml"
    path.write_text(text)
    assert main(["compare", str(path), "-o", str(tmp_path / "out"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"mosaicist: error: {path}: ") and message in err and err.count("\n") == 1
    assert not (tmp_path / "out" / "runs").exists()


def test_unknown_suite_names_the_shipped_ones(capsys):
    assert main(["compare", "nosuch", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("mosaicist: error: nosuch: no such suite (shipped: ") and "paper" in err


def test_bad_picture_size_is_reported_once(tmp_path, capsys):
    path = tmp_path / "s.toml"
    path.write_text('[[runs]]\nid = "a"\nmethod = "hausner"\nimage = "skimage:astronaut"\nsize = [0, 5]\n')
    assert main(["compare", str(path), "-o", str(tmp_path / "out"), "--quiet"]) == 2
    assert capsys.readouterr().err == (f"mosaicist: error: {path}: run 'a': image: size must be [width, height] in "
                                       "pixels, got [0, 5]\n")
