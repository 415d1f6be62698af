"""Suites: runs declared in TOML, checked field by field.

A suite file::

    title = "Hu et al. 2016"
    seeds = [1, 2, 3]                  # every run's seeds, unless a run names its own
    data = "../shared/data"            # what {data} stands for in a value (``--data`` overrides)

    [defaults]                         # fields every run starts from
    method = "hu2016"
    domain = "square"

    [[runs]]
    id = "fig6a-uniform-400"           # unique; names the run in every output
    figure = "Fig. 6"                  # the report has one table per figure
    label = "one shape, 400 tiles"
    tiles = "uniform"
    n = 400
    params = { stages = "relax" }      # keyword arguments of the method
    paper = { value = 78.3, source = "Hu et al. 2016, Fig. 6a" }   # metric = "coverage" (default) or "minutes"
    repeat = 3                         # timed calls per job; its seconds are their median (default 1)
    process = true                     # each job in a fresh process, so its peak memory is its own
    warmup = true                      # one untimed 20-tile call first, to load the compiled code
    quality_tiles = 1500               # score the picture: reference tile size sqrt(pixels / 1500)

    [[plots]]
    kind = "coverage-vs-tiles"         # see comparison.plots.PLOTS
    figure = "Fig. 11"                 # or runs = ["id", ...]

A run reads the fields of its method's inputs (:data:`cli.comparison.methods.INPUTS`);
any other field is an error. ``{data}`` in a value is the data folder,
``{suite}`` the folder of the suite file (for files shipped beside it),
relative to the current folder (so that a job's key does not depend on
where the repository is). Shipped suites live in ``cli/comparison/suites/``;
``SUITE`` is such a name or the path of a ``.toml`` file.
"""

from __future__ import annotations

import dataclasses
import os
import re
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mosaic2d.errors import InputError

from ..common import DEFAULT_DATA
from .methods import INPUTS, METHODS

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

#: Folder of the shipped suites.
SHIPPED = Path(__file__).resolve().parent / "suites"
#: What a published figure can measure -> how the report names it.
PAPER_METRICS = {"coverage": "coverage %", "minutes": "minutes"}
#: Plot kinds (drawn by :mod:`cli.comparison.plots`).
PLOT_KINDS = ("coverage-vs-tiles", "method-bars", "tile-frequency", "size-ratio")

_ID = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]*\Z")
_RUN_FIELDS = {"id": str, "figure": str, "label": str, "method": str, "seeds": list, "n": int, "params": dict,
               "paper": dict, "repeat": int, "process": bool, "warmup": bool, "quality_tiles": int}
#: How a job is timed -> its default (:func:`cli.comparison.execute.execute`); none changes a layout.
EXECUTION = {"repeat": 1, "process": False, "warmup": False}


@dataclass(frozen=True)
class Paper:
    """A published figure: its value, what it measures (a key of :data:`PAPER_METRICS`), where it is printed."""

    value: float
    metric: str
    source: str


@dataclass(frozen=True)
class Run:
    """One run of a suite: a method on its inputs, once per seed."""

    id: str
    figure: str
    label: str
    method: str
    inputs: dict[str, Any]
    n: int | None
    params: dict[str, Any]
    seeds: tuple[int, ...]
    paper: Paper | None
    execution: dict[str, Any] = dataclasses.field(default_factory=dict)
    quality_tiles: int | None = None

    def config(self, seed: int) -> dict:
        """Everything that decides the result of this run for ``seed`` (the cache key hashes it).

        ``execution`` holds the timing fields that differ from :data:`EXECUTION`
        (left out when none does, so a job's key stays that of a run without them).
        """
        config = {"method": self.method, "inputs": self.inputs, "n": self.n, "params": self.params, "seed": seed}
        if self.execution:
            config["execution"] = self.execution
        return config


@dataclass(frozen=True)
class Plot:
    """A plot of some runs (``kind`` one of :data:`PLOT_KINDS`)."""

    kind: str
    title: str
    runs: tuple[str, ...]


@dataclass(frozen=True)
class Suite:
    name: str
    title: str
    description: str
    source: str
    runs: tuple[Run, ...]
    plots: tuple[Plot, ...]

    def figures(self) -> dict[str, list[Run]]:
        """Runs grouped by figure, in the order the suite first names each figure."""
        groups: dict[str, list[Run]] = {}
        for run in self.runs:
            groups.setdefault(run.figure, []).append(run)
        return groups


def shipped_suites() -> list[str]:
    """Names of the suites the package ships."""
    return sorted(p.stem for p in SHIPPED.glob("*.toml"))


def suite_path(spec: str) -> Path:
    """The file of a shipped suite's name, or the ``.toml`` path given."""
    if (SHIPPED / f"{spec}.toml").is_file():
        return SHIPPED / f"{spec}.toml"
    path = Path(spec)
    if path.suffix.lower() != ".toml" or not path.is_file():
        raise InputError(f"no such suite (shipped: {', '.join(shipped_suites())}; or give a .toml file)", spec)
    return path


def load_suite(spec: str, *, data: str | None = None, seeds: int | None = None) -> Suite:
    """Read and check a suite.

    Parameters
    ----------
    spec : str
        A shipped suite's name or a ``.toml`` path.
    data : str, optional
        The data folder ``{data}`` stands for (default the suite's ``data``,
        else :data:`DEFAULT_DATA`), relative to the current folder.
    seeds : int, optional
        Run every run with seeds ``1..seeds`` instead of the suite's.

    Raises
    ------
    InputError
        Naming the file, on unreadable TOML or any bad field.
    """
    path = suite_path(spec)
    source = str(path) if not path.is_relative_to(SHIPPED) else f"suite {path.stem}"
    try:
        doc = tomllib.loads(path.read_text(encoding="utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise InputError(f"not valid TOML ({exc})", source) from None
    try:
        return _suite(doc, path.stem, source, path, data, seeds)
    except InputError as exc:
        raise InputError(exc.message if exc.source is None else f"{exc.source}: {exc.message}", source) from None


def _suite(doc: dict, name: str, source: str, source_path: Path, data: str | None, seeds: int | None) -> Suite:
    _known(doc, {"title": str, "description": str, "seeds": list, "data": str, "defaults": dict, "runs": list,
                 "plots": list}, "")
    default_seeds = _seeds(doc.get("seeds", [1]), "seeds")
    _known(doc.get("defaults", {}), {**_RUN_FIELDS, **{f: t for i in INPUTS.values() for f, t in i.fields.items()}},
           "defaults")
    folder = {"data": str(Path(data or doc.get("data", DEFAULT_DATA)).resolve()),
              "suite": os.path.relpath(Path(source_path).resolve().parent)}
    entries = doc.get("runs", [])
    if not entries:
        raise InputError("a suite needs at least one [[runs]] entry")
    runs: list[Run] = []
    for k, entry in enumerate(entries):
        if not isinstance(entry, dict):
            raise InputError("each [[runs]] entry must be a table", f"runs[{k}]")
        run = _run(entry, doc.get("defaults", {}), k, default_seeds, folder)
        if run.id in {r.id for r in runs}:
            raise InputError("run id used twice", f"run {run.id!r}")
        if seeds is not None:
            run = dataclasses.replace(run, seeds=tuple(range(1, seeds + 1)))
        runs.append(run)
    plots = tuple(_plot(entry, k, runs) for k, entry in enumerate(doc.get("plots", [])))
    return Suite(name, doc.get("title", name), doc.get("description", ""), source, tuple(runs), plots)


def _run(entry: dict, defaults: dict, k: int, seeds: tuple[int, ...], data: dict[str, str]) -> Run:
    """One ``[[runs]]`` entry; ``defaults`` fill the fields its method reads and the entry leaves out."""
    where = f"run {entry['id']!r}" if isinstance(entry.get("id"), str) else f"runs[{k}]"
    method_name = entry.get("method", defaults.get("method"))
    if method_name not in METHODS:
        raise InputError(f"unknown method {method_name!r} (known: {', '.join(METHODS)})", where)
    method = METHODS[method_name]
    input_fields = {f: t for name in method.inputs for f, t in INPUTS[name].fields.items()}
    allowed = {**_RUN_FIELDS, **input_fields}
    if not method.counted:
        del allowed["n"]
    _known(entry, allowed, where, f" for method {method_name}")
    entry = {**{k: v for k, v in defaults.items() if k in allowed and k != "id"}, **entry}
    for key in ("id", *(next(iter(INPUTS[name].fields)) for name in method.inputs)):
        if key not in entry:
            raise InputError(f"missing field {key!r}", where)
    if not _ID.match(entry["id"]):
        raise InputError("id must be letters, digits, '.', '_' or '-'", where)
    inputs = {f: _expand(entry[f], data) for f in input_fields if f in entry}
    n = entry.get("n")
    if n is not None and n <= 0:
        raise InputError(f"n must be > 0, got {n}", where)
    paper = _paper(entry["paper"], where) if "paper" in entry else None
    if entry.get("repeat", 1) < 1 or entry.get("quality_tiles", 1) < 1:
        raise InputError("repeat and quality_tiles must be > 0", where)
    if entry.get("warmup") and not method.counted:
        raise InputError(f"warmup needs a method that takes n ({method_name} does not)", where)
    if "quality_tiles" in entry and "image" not in method.inputs:
        raise InputError(f"quality_tiles needs a method of a picture ({method_name} is not)", where)
    execution = {f: entry[f] for f, default in EXECUTION.items() if entry.get(f, default) != default}
    return Run(entry["id"], entry.get("figure", "other"), entry.get("label", entry["id"]), method_name, inputs, n,
               _expand(entry.get("params", {}), data), _seeds(entry["seeds"], where) if "seeds" in entry else seeds,
               paper, execution, entry.get("quality_tiles"))


def check_inputs(suite: Suite) -> None:
    """Load or find every distinct input of the suite once (tile sets, domains, files), before any run.

    Raises
    ------
    InputError
        Naming the suite file and the first run whose input is bad.
    """
    seen = set()
    for run in suite.runs:
        for name in METHODS[run.method].inputs:
            values = {f: run.inputs[f] for f in INPUTS[name].fields if f in run.inputs}
            key = (name, repr(sorted(values.items())))
            if key in seen:
                continue
            seen.add(key)
            try:
                INPUTS[name].validate(values)
            except InputError as exc:
                raise InputError(f"run {run.id!r}: {name}: {exc}", suite.source) from None


def _paper(doc: dict, where: str) -> Paper:
    _known(doc, {"value": float, "metric": str, "source": str}, f"{where}: paper")
    if "value" not in doc or "source" not in doc:
        raise InputError("paper needs a value and its source (figure or table)", where)
    metric = doc.get("metric", "coverage")
    if metric not in PAPER_METRICS:
        raise InputError(f"unknown paper metric {metric!r} (known: {', '.join(PAPER_METRICS)})", where)
    return Paper(float(doc["value"]), metric, doc["source"])


def _plot(doc: dict, k: int, runs: list[Run]) -> Plot:
    where = f"plots[{k}]"
    if not isinstance(doc, dict):
        raise InputError("each [[plots]] entry must be a table", where)
    _known(doc, {"kind": str, "title": str, "figure": str, "runs": list}, where)
    if doc.get("kind") not in PLOT_KINDS:
        raise InputError(f"unknown plot kind {doc.get('kind')!r} (known: {', '.join(PLOT_KINDS)})", where)
    if ("figure" in doc) == ("runs" in doc):
        raise InputError("give either figure or runs", where)
    ids = [r.id for r in runs]
    chosen = [r.id for r in runs if r.figure == doc["figure"]] if "figure" in doc else doc["runs"]
    unknown = [i for i in chosen if i not in ids]
    if unknown or not chosen:
        raise InputError(f"no such run {unknown[0]!r}" if unknown else f"no run of figure {doc['figure']!r}", where)
    return Plot(doc["kind"], doc.get("title", doc.get("figure", doc["kind"])), tuple(chosen))


def _known(doc: dict, fields: dict[str, type], where: str, context: str = "") -> None:
    """Every key of ``doc`` is one of ``fields`` and of its type (an int passes for a float)."""
    for key, value in doc.items():
        if key not in fields:
            raise InputError(f"unknown field {key!r}{context} (known: {', '.join(fields)})", where or None)
        kind = fields[key]
        ok = isinstance(value, (int, float)) if kind is float else isinstance(value, kind)
        if not ok or (isinstance(value, bool) and kind in (int, float)):
            raise InputError(f"field {key!r} must be {_TYPE_NAMES[kind]}, got {value!r}", where or None)


_TYPE_NAMES = {str: "a string", int: "an integer", float: "a number", list: "a list", dict: "a table",
               bool: "true or false"}


def _seeds(value: list, where: str) -> tuple[int, ...]:
    if not value or not all(isinstance(s, int) and not isinstance(s, bool) for s in value):
        raise InputError(f"seeds must be a non-empty list of integers, got {value!r}", where)
    if len(set(value)) != len(value):
        raise InputError(f"seeds must be distinct, got {value!r}", where)
    return tuple(value)


def _expand(value, folders: dict[str, str]):
    """``{data}`` and ``{suite}`` replaced by their folders, in strings, lists and tables."""
    if isinstance(value, str):
        for name, folder in folders.items():
            value = value.replace("{" + name + "}", folder)
        return value
    if isinstance(value, list):
        return [_expand(v, folders) for v in value]
    if isinstance(value, dict):
        return {k: _expand(v, folders) for k, v in value.items()}
    return value
