"""Render the README's benchmark tables from the committed comparison reports (a developer script).

``python tools/readme.py`` rewrites README.md in place; ``--check`` only
reports (exit 1) when it is stale, as the test suite does. Every table comes
from a report ``benchmarks/SUITE/results.json`` written by ``mosaicist compare
SUITE -o benchmarks/SUITE``: the run labels, the paper's figures and their
sources are the suite's (its TOML file), and every number is the report's
(each recomputed from a saved layout). The README marks each generated part::

    <!-- generated: NAME (tools/readme.py) -->
    ...
    <!-- end: NAME -->

and :func:`render_readme` replaces the text between the markers with
``BLOCKS[NAME]`` rendered from its suite's report. A block names its suite
and its columns (keys of :data:`COLUMNS`), so a report with more runs or
figures renders with no change here; a missing report renders as a note
saying how to make it.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from cli.comparison.methods import METHODS  # noqa: E402
from cli.comparison.suite import PAPER_METRICS  # noqa: E402

MARKER = re.compile(r"(<!-- generated: (?P<name>[\w-]+) \(tools/readme.py\) -->\n)(?P<body>.*?)(<!-- end: (?P=name) -->)",
                    re.S)


def _fmt(value, digits: int) -> str:
    return "-" if not isinstance(value, (int, float)) or isinstance(value, bool) else f"{value:.{digits}f}"


def _figure(name: str, digits: int) -> Callable[[dict], str]:
    """A column of one figure's mean over the run's seeds (:meth:`cli.comparison.figures.Summary.figures`)."""
    return lambda run: _fmt(run["summary"]["figures"].get(name), digits)


def _ours(run: dict) -> str:
    s = run["summary"]
    if s["mean"] is None:
        return "-"
    return f"{s['mean']:.2f}" + (f" ± {s['spread']:.2f}" if s["spread"] is not None else "")


def _paper(run: dict) -> str:
    return "-" if run["paper"] is None else f"{run['paper']['value']:g}"


def _source(run: dict) -> str:
    return "-" if run["paper"] is None else run["paper"]["source"]


def _changed(run: dict) -> str:
    f = run["summary"]["figures"]
    return " / ".join(_fmt(f.get(k), 0) for k in ("thinned", "replaced", "dropped"))


def _size(run: dict) -> str:
    size = run["inputs"].get("size")
    return "-" if not size else f"{size[0]} x {size[1]}"


def _status(run: dict) -> str:
    s = run["summary"]
    return "ok" if not s["seeds_failed"] else f"FAILED {s['seeds_failed']} of {s['seeds_failed'] + s['seeds_ok']}"


#: Column name -> (header, cell of a results.json run).
COLUMNS: dict[str, tuple[str, Callable[[dict], str]]] = {
    "run": ("run", lambda r: r["label"]),
    "method": ("method", lambda r: METHODS[r["method"]].label),
    "seeds": ("seeds", lambda r: ", ".join(map(str, r["seeds"]))),
    "paper": ("paper", _paper),
    "source": ("source", _source),
    "ours": ("ours", _ours),
    "measure": ("measure", lambda r: PAPER_METRICS[r["summary"]["metric"]]),
    "coverage": ("coverage %", _figure("coverage_%", 2)),
    "tiles": ("tiles", _figure("tiles", 0)),
    "seconds": ("seconds", _figure("seconds", 1)),
    "peak_mb": ("peak MB", _figure("peak_mb", 0)),
    "relax": ("relax %", _figure("relax_%", 2)),
    "permute": ("permute %", _figure("permute_%", 2)),
    "replace": ("replace %", _figure("replace_%", 2)),
    "fill": ("fill %", _figure("fill_%", 2)),
    "partition_s": ("partition s", _figure("partition_s", 1)),
    "containment_s": ("containment s", _figure("containment_s", 1)),
    "verification_s": ("verification s", _figure("verification_s", 1)),
    "combinatorics_s": ("combinatorics s", _figure("combinatorics_s", 1)),
    "steps": ("steps", _figure("steps", 0)),
    "step_ms": ("ms / step", _figure("step_ms", 1)),
    "size_share": ("size/DTS in [0.7, 1.2] %", _figure("size_share_%", 1)),
    "picture_coverage": ("picture coverage %", _figure("picture_coverage_%", 2)),
    "straddling": ("straddling %", _figure("straddling_%", 1)),
    "delta_e": ("CIEDE2000", _figure("delta_e", 2)),
    "alignment": ("edge alignment °", _figure("alignment_deg", 1)),
    "grow": ("grow %", _figure("grow_%", 2)),
    "density": ("sparrow's density %", lambda r: _fmt(100 * d, 2) if (d := r["summary"]["figures"].get("stats.density"))
                is not None else "-"),
    "size": ("size", _size),
    "energy": ("final energy", lambda r: "-" if (e := r["summary"]["figures"].get("stats.energy")) is None
               else f"{e:.4g}"),
    "layers": ("layers", _figure("stats.layers", 0)),
    "top_share": ("top share %", _figure("top_share_%", 1)),
    "top_fair": ("top / fair", _figure("top/fair", 2)),
    "distinct": ("shapes used", _figure("distinct", 0)),
    "shapes": ("shapes", _figure("shapes", 0)),
    "entropy": ("entropy", _figure("entropy", 3)),
    "bom_total": ("BOM total", _figure("bom_total", 0)),
    "max_area_error": ("max area error", lambda r: "-" if (e := r["summary"]["figures"].get("max_area_error")) is None
                       else f"{e:.1e}"),
    "changed": ("thinned / replaced / dropped", _changed),
    "status": ("status", _status),
}


@dataclass(frozen=True)
class Block:
    """A generated README table: a suite's runs (those of ``figures``, default all) in ``columns``."""

    suite: str
    columns: tuple[str, ...]
    figures: tuple[str, ...] = ()
    note: str = ""


_STAGES = ("relax", "permute", "replace", "fill")
_STAGE_SECONDS = ("partition_s", "containment_s", "verification_s", "combinatorics_s")

#: Generated README part -> what it shows.
BLOCKS: dict[str, Block] = {
    "paper": Block("paper", ("run", "paper", "source", "ours", *_STAGES, "grow", "tiles", "size_share", "seconds",
                             "seeds"),
                   note="ours: mean ± sample standard deviation of the coverage over the seeds; the stage columns "
                        "are the coverage after that stage of the paper's Algorithm 1, grow after the final "
                        "growth (ours)"),
    "pack": Block("pack", ("run", "coverage", "seconds", *_STAGE_SECONDS[:3], "steps", "step_ms", "peak_mb"),
                  note="seconds: median of three timed runs, each job in a process of its own"),
    "scale": Block("scale", ("run", "coverage", "seconds", *_STAGE_SECONDS[:3], "steps", "step_ms", "peak_mb"),
                   note="a process per size, after a 20-tile warm-up"),
    "cvt": Block("cvt", ("run", "method", "paper", "source", "ours", "tiles", "seconds")),
    "classic": Block("classic", ("run", "size", "tiles", "coverage", "energy", "layers", "paper", "source", "ours",
                                 "measure")),
    "surface-timing": Block("surface-timing", ("run", "coverage", "seconds", *_STAGE_SECONDS),
                            note="the engine alone, on the mesh refined as the command refines it (no picture or GLB), "
                                 "a process per job after a warm-up; seconds per engine stage"),
    "image-timing": Block("image-timing", ("run", "coverage", "seconds", *_STAGE_SECONDS),
                          note="the method call alone, a process after a warm-up; seconds per engine stage"),
    "surface": Block("surface", ("run", "paper", "source", "ours", *_STAGES, "grow", "tiles", "size_share", "seconds"),
                     note="the stage columns are the coverage after that stage, grow after the final growth (ours)"),
    "diversity": Block("diversity", ("run", "shapes", "tiles", "coverage", "top_share", "top_fair", "distinct",
                                     "entropy", "seconds"),
                       note="fair share = 1 / shapes in the set"),
    "image": Block("image", ("run", "tiles", "picture_coverage", "straddling", "delta_e", "alignment", "seconds"),
                   note="edge alignment: near strong boundaries, the mean angle between a tile's long axis and the "
                        "boundary (45° for tiles that ignore the edges, 0° along them)"),
    "grow": Block("grow", ("run", "ours", "fill", "grow", "tiles", "size_share", "seconds", "seeds"),
                  note="fill: the paper's stages alone, in the same runs (the control); grow: after the final growth; "
                       "ours: mean ± sample standard deviation over the seeds; the paper's figures are in the table "
                       "above"),
    "realtiles": Block("realtiles", ("run", "tiles", "coverage", "seconds"),
                       note="coverage: ours of the domain, sparrow's of its strip (its density); sparrow's seconds "
                            "include our run that chose its tiles (sparrow itself: 60 s, 2 threads)"),
    "fixed": Block("fixed", ("run", "tiles", "coverage", "bom_total", "max_area_error", "changed", "seconds")),
}


class Reports:
    """The committed comparison reports under one folder, read on demand (None where a suite has none)."""

    def __init__(self, folder: Path):
        self.folder = Path(folder)
        self._cache: dict[str, dict | None] = {}

    def get(self, suite: str) -> dict | None:
        if suite not in self._cache:
            path = self.folder / suite / "results.json"
            self._cache[suite] = json.loads(path.read_text()) if path.is_file() else None
        return self._cache[suite]

    def layouts(self, suite: str):
        """The layout documents of the suite's report, job by job."""
        for run in (self.get(suite) or {}).get("runs", []):
            for job in run["jobs"]:
                if job["layout"]:
                    yield json.loads((self.folder / suite / job["layout"]).read_text())


WORDS = {1: "one", 2: "two", 3: "three", 4: "four", 5: "five"}


def relax_cycles(reports: Reports) -> str:
    """The shrink-and-regrow relaxations the layouts of the paper and pack reports ran (their ``relax_cycles``)."""
    cycles = sorted({(layout.get("params") or {}).get("relax_cycles") for suite in ("paper", "pack")
                     for layout in reports.layouts(suite)} - {None})
    if not cycles:
        return "(no committed report: run `mosaicist compare paper -o benchmarks/paper`)\n"
    said = " or ".join(f"{WORDS.get(c, c)} shrink-and-regrow relaxation{'' if c == 1 else 's'}" for c in cycles)
    return (f"The continuous stage of the committed benchmarks runs {said} after Algorithm 2 (section 4's "
            "relaxation, without combinatorial moves; `EngineParams.relax_cycles`).\n")


def straddle_cost(reports: Reports) -> str:
    """What keeping tiles off strong boundaries costs, per picture of the image report, against barriers off.

    For each engine row with stones and free angles, its coverage below the
    picture's row with barriers off (points) and its straddling share as a
    fraction of that row's; a row "halves" the straddling when the fraction is
    at most one half, and the picture's cost of halving is the least cost of
    such rows. Rows made before the final growth stage (no ``grow_%``) say so
    and do not count.
    """
    report = reports.get("image")
    if report is None:
        return "(no committed report: run `mosaicist compare image -o benchmarks/image`)\n"
    rows = [r for r in report["runs"] if r["method"] == "image" and r["inputs"].get("tiles") == "stones"
            and r["params"].get("orient", "free") == "free"]
    off = {r["inputs"]["image"]: r for r in rows if r["params"].get("features") == 0}
    lines = ["| picture | barriers | final growth | coverage % | straddling % | cost (points) | straddling / off |",
             "| --- | --- | --- | --- | --- | --- | --- |"]
    best = {}
    for r in rows:
        base = off.get(r["inputs"]["image"])
        if base is None or r is base:
            continue
        f, b = r["summary"]["figures"], base["summary"]["figures"]
        cost = b["picture_coverage_%"] - f["picture_coverage_%"]
        share = f["straddling_%"] / b["straddling_%"] if b["straddling_%"] else float("nan")
        name = r["params"]["name"].split(".")[0]
        grown = "yes" if "grow_%" in f else "no (earlier code)"
        lines.append(f"| {name} | {r['params'].get('barriers', 'slits')} {r['params']['features']:g} | {grown} | "
                     f"{f['picture_coverage_%']:.2f} | {f['straddling_%']:.2f} | {cost:.2f} | {share:.2f} |")
        if share <= 0.5 and "grow_%" in f and "grow_%" in b:
            best[name] = min(best.get(name, cost), cost)
    said = "; ".join(f"{name} {cost:.2f}" for name, cost in sorted(best.items()))
    return ("\n".join(lines) + "\n\nCost of halving the straddling share (the least cost of a row with the final "
            "growth that halves it): " + (said or "no row halves it") + ".\n")


def pictures(suite: str, rows: list[list[str]], width: str) -> Callable[[Reports], str]:
    """Rows of the report's own renderings of the committed layouts of ``suite``'s runs (their first seed)."""

    def render(reports: Reports) -> str:
        report = reports.get(suite)
        if report is None:
            return f"(no committed report: run `mosaicist compare {suite} -o benchmarks/{suite}`)\n"
        picture = {run["id"]: run["jobs"][0].get("picture") for run in report["runs"] if run["jobs"]}
        missing = [i for row in rows for i in row if not picture.get(i)]
        if missing:
            raise KeyError(f"README: the {suite} report has no picture of run(s) {', '.join(missing)}")
        return "".join(" ".join(f'<img src="benchmarks/{suite}/{picture[i]}" width="{width}">' for i in row) + "\n"
                       for row in rows)

    return render


#: Which runs' pictures the README shows: three pictures, each with stones, convex tiles and graph cuts.
IMAGE_PICTURES = [[f"{name}-barriers-0.25-stones", f"{name}-barriers-0.25-convex", f"{name}-graphcut"]
                  for name in ("starry", "astronaut", "chelsea")]


#: Generated README sentences -> their renderer.
SENTENCES: dict[str, Callable[[Reports], str]] = {
    "relax-cycles": relax_cycles,
    "straddle-cost": straddle_cost,
    "image-pictures": pictures("image", IMAGE_PICTURES, "32%"),
    "surface-pictures": pictures("surface", [["bunny-2000", "fig8-double-torus-1530"]], "49%"),
}


def table(block: Block, reports: Reports) -> str:
    """A block as a Markdown table under the command that makes its report."""
    report = reports.get(block.suite)
    if report is None:
        return f"(no committed report: run `mosaicist compare {block.suite} -o benchmarks/{block.suite}`)\n"
    runs = [r for r in report["runs"] if not block.figures or r["figure"] in block.figures]
    heads = [COLUMNS[c][0] for c in block.columns]
    lines = [f"**{report['title']}** (`{report['command']} -o benchmarks/{block.suite}`"
             + (f"; {block.note}" if block.note else "") + "):", "",
             "| " + " | ".join(heads) + " |", "|" + " --- |" * len(heads)]
    lines += ["| " + " | ".join(COLUMNS[c][1](r) for c in block.columns) + " |" for r in runs]
    jobs = [job for r in runs for job in r["jobs"]]
    carried = sorted({job["carried"] for job in jobs if job.get("carried")})
    if carried:
        count = sum(bool(job.get("carried")) for job in jobs)
        lines += ["", f"The seconds of {count} of these {len(jobs)} jobs are carried from the earlier harness's "
                      f"reports ({'; '.join(carried)}); the other jobs were timed by this one."
                  if count < len(jobs) else f"Seconds carried from the earlier harness's reports: {'; '.join(carried)}."]
    if report.get("reused"):
        runs = report.get("reused_runs")
        lines += ["", f"{report['reused']} of the report's jobs were made by earlier code than its version "
                      f"({report['version']}) and reused (`--reuse`"
                      + (f"; runs {', '.join(runs)}" if runs else "") + "); the others were run by it."]
    return "\n".join(lines) + "\n"


def render_readme(text: str, benchmarks: Path) -> str:
    """``text`` with every generated part re-rendered from the reports under ``benchmarks``.

    Raises
    ------
    KeyError
        If the text names a generated part neither :data:`BLOCKS` nor :data:`SENTENCES` knows.
    """
    reports = Reports(benchmarks)

    def body(match: re.Match) -> str:
        name = match.group("name")
        if name in SENTENCES:
            return match.group(1) + SENTENCES[name](reports) + match.group(4)
        if name not in BLOCKS:
            raise KeyError(f"README: unknown generated part {name!r} (known: {', '.join([*BLOCKS, *SENTENCES])})")
        return match.group(1) + table(BLOCKS[name], reports) + match.group(4)

    return MARKER.sub(body, text)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--readme", default=str(ROOT / "README.md"), help="the README to update (default: the repository's)")
    p.add_argument("--benchmarks", default=str(ROOT / "benchmarks"), help="folder of the committed reports")
    p.add_argument("--check", action="store_true", help="only check: exit 1 if the README is stale")
    args = p.parse_args(argv)
    path = Path(args.readme)
    text = path.read_text()
    new = render_readme(text, Path(args.benchmarks))
    if args.check:
        print(f"{args.readme}: {'up to date' if new == text else 'STALE: run python tools/readme.py'}")
        return 0 if new == text else 1
    if new != text:
        path.write_text(new)
    print(f"{args.readme}: {'updated' if new != text else 'already up to date'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
