"""The report files: ``results.csv``, ``results.json``, ``report.md`` and a self-contained ``report.html``.

Each figure of the suite gets a table: per run, ours as the mean and sample
standard deviation over its seeds, the paper's figure with its source, and
ours minus the paper's. A run with a failed seed is marked failed (in red
in the HTML) with every error. ``report.html`` embeds its style, plots and
thumbnails (data URIs), so it opens with no network; each thumbnail links
to the full picture under ``runs/``.
"""

from __future__ import annotations

import base64
import csv
import html
import io
import json
from pathlib import Path

import cv2

from mosaic2d.io.files import write_atomic

from .figures import STAGE_SECONDS, Summary
from .methods import METHODS
from .suite import PAPER_METRICS, Suite

#: Thumbnail height in the HTML tables, pixels.
THUMB = 56
CSV_FIELDS = ("suite", "figure", "run", "label", "method", "seed", "status", "error", "coverage_%", "tiles", "seconds",
              "paper", "paper_metric", "paper_source", "inputs", "n", "params", "key", "layout", "picture")


def _number(value: float | None, digits: int = 2) -> str:
    return "-" if value is None else f"{value:.{digits}f}"


def ours(s: Summary) -> str:
    """``mean ± sd`` of the run's metric over its good seeds (``-`` when none succeeded)."""
    mean, spread = s.mean(), s.spread()
    if mean is None:
        return "-"
    return _number(mean) + (f" ± {spread:.2f}" if spread is not None else "")


def status(s: Summary) -> str:
    return "ok" if not s.failed else f"FAILED {len(s.failed)} of {len(s.outcomes)}"


def _paths(o) -> tuple[str | None, str | None]:
    return (f"runs/{o.key}/layout.json" if o.ok else None, f"runs/{o.key}/picture.png" if o.ok else None)


def rows(suite: Suite, summaries: dict[str, Summary]) -> list[dict]:
    """One row per run and seed (the CSV)."""
    out = []
    for s in summaries.values():
        r = s.run
        for o in s.outcomes:
            layout, picture = _paths(o)
            out.append({
                "suite": suite.name, "figure": r.figure, "run": r.id, "label": r.label, "method": r.method,
                "seed": o.seed, "status": o.status, "error": o.error or "",
                "coverage_%": "" if o.coverage is None else round(o.coverage, 4), "tiles": "" if o.tiles is None else o.tiles,
                "seconds": "" if o.seconds is None else o.seconds, "paper": "" if r.paper is None else r.paper.value,
                "paper_metric": "" if r.paper is None else r.paper.metric,
                "paper_source": "" if r.paper is None else r.paper.source,
                "inputs": json.dumps(r.inputs, sort_keys=True), "n": "" if r.n is None else r.n,
                "params": json.dumps(r.params, sort_keys=True), "key": o.key, "layout": layout or "",
                "picture": picture or "",
            })
    return out


def document(suite: Suite, summaries: dict[str, Summary], plots: list[Path], meta: dict) -> dict:
    """``results.json``: the suite, every run's summary and jobs, the plots."""
    runs = []
    for s in summaries.values():
        r = s.run
        runs.append({
            "id": r.id, "figure": r.figure, "label": r.label, "method": r.method, "inputs": r.inputs, "n": r.n,
            "params": r.params, "seeds": list(r.seeds),
            "paper": None if r.paper is None else {"value": r.paper.value, "metric": r.paper.metric,
                                                   "source": r.paper.source},
            "summary": {"metric": s.metric, "mean": s.mean(), "spread": s.spread(), "difference": s.difference,
                        "coverage_mean": s.mean("coverage"), "coverage_spread": s.spread("coverage"),
                        "seeds_ok": len(s.good), "seeds_failed": len(s.failed), "figures": s.figures()},
            "quality_tiles": r.quality_tiles, "execution": r.execution,
            "jobs": [{"seed": o.seed, "key": o.key, "status": o.status, "error": o.error, "coverage_%": o.coverage,
                      "tiles": o.tiles, "seconds": o.seconds, "shape_frequency": o.shapes,
                      "size_ratio_histogram": o.size_ratio, "size_ratio_bins": o.size_bins,
                      "size_ratio_share_0.7_1.2": o.size_share, "times": o.times, "peak_mb": o.peak_mb,
                      "carried": o.carried, "figures": o.figures(),
                      "layout": _paths(o)[0], "picture": _paths(o)[1]} for o in s.outcomes],
        })
    return {"suite": suite.name, "title": suite.title, "source": suite.source, **meta, "runs": runs,
            "plots": [p.name for p in plots]}


_HEADER = ("run", "method", "seeds", "measure", "ours", "paper", "ours − paper", "source", "coverage %", "tiles",
           "seconds", "status")


def _cells(s: Summary) -> list[str]:
    r = s.run
    return [r.label, METHODS[r.method].label, ", ".join(map(str, r.seeds)), PAPER_METRICS[s.metric], ours(s),
            "-" if r.paper is None else f"{r.paper.value:g}",
            "-" if s.difference is None else f"{s.difference:+.2f}", "-" if r.paper is None else r.paper.source,
            _number(s.mean("coverage")), _number(s.average("tiles"), 0), _number(s.average("seconds"), 1), status(s)]


#: Columns of the seconds-per-stage table: the job's seconds, then each engine stage's (``STAGE_s``), steps, ms a step.
_STAGE_HEADER = ("run", "seconds", *STAGE_SECONDS, "steps", "ms a step")
#: What the seconds-per-stage table says it shows.
_STAGE_NOTE = ("Seconds of each engine stage as the layout records them (``stats.timing``: exclusive wall-clock "
               "seconds, a nested stage charged to itself alone; `step` is the rest of a relaxation step: charts, "
               "samples, mapping tiles back), means over the seeds that succeeded.")


def _stage_rows(suite: Suite, summaries: dict[str, Summary]) -> list[list[str]]:
    """The seconds-per-stage table, one row per run whose layouts record engine stages (none: no table)."""
    out = []
    for r in suite.runs:
        f = summaries[r.id].figures()
        if any(f"{k}_s" in f for k in STAGE_SECONDS):
            out.append([r.label, _number(f.get("seconds"), 1), *(_number(f.get(f"{k}_s"), 1) for k in STAGE_SECONDS),
                        _number(f.get("steps"), 0), _number(f.get("step_ms"), 0)])
    return out


def markdown(suite: Suite, summaries: dict[str, Summary], plots: list[Path], meta: dict) -> str:
    lines = [f"# {suite.title}", "", suite.description, "", _provenance(meta), ""]
    for figure, runs in suite.figures().items():
        lines += [f"## {figure}", "", "| " + " | ".join(_HEADER) + " |", "|" + " --- |" * len(_HEADER)]
        lines += ["| " + " | ".join(_cells(summaries[r.id])) + " |" for r in runs]
        failures = [(r, o) for r in runs for o in summaries[r.id].failed]
        if failures:
            lines += [""] + [f"- **FAILED** `{r.id}` seed {o.seed}: {o.error}" for r, o in failures]
        lines.append("")
    stages = _stage_rows(suite, summaries)
    if stages:
        lines += ["## Seconds per stage", "", _STAGE_NOTE, "", "| " + " | ".join(_STAGE_HEADER) + " |",
                  "|" + " --- |" * len(_STAGE_HEADER)] + ["| " + " | ".join(row) + " |" for row in stages] + [""]
    lines += ["## Plots", ""] + [f"![{p.stem}](plots/{p.name})" for p in plots]
    return "\n".join(lines) + "\n"


def _provenance(meta: dict) -> str:
    carried = sorted(meta.get("carried", []))
    return (f"mosaicist {meta['version']}, `{meta['command']}`. Every coverage, tile count and histogram is "
            "recomputed from the saved layouts, each checked for overlaps and containment; seconds are the "
            "workers' own (the method call alone, the median of a run's repeats), means and sample standard "
            "deviations over the seeds listed."
            + (f" Some jobs' seconds are carried from earlier reports, as each job's record says "
               f"({'; '.join(carried)})." if carried else "")
            + (f" {meta['reused']} jobs were made by earlier code than this report's and reused (`--reuse`): "
               "their layouts are checked and scored by this version, but were not rerun"
               + (f" (runs {', '.join(meta['reused_runs'])})." if meta.get("reused_runs") else ".")
               if meta.get("reused") else ""))


def _data_uri(png: bytes) -> str:
    return "data:image/png;base64," + base64.b64encode(png).decode("ascii")


def _thumbnail(path: Path) -> str | None:
    img = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if img is None:
        return None
    w = max(1, round(img.shape[1] * THUMB / img.shape[0]))
    ok, buf = cv2.imencode(".png", cv2.resize(img, (w, THUMB), interpolation=cv2.INTER_AREA))
    return _data_uri(buf.tobytes()) if ok else None


_STYLE = """
body{font-family:system-ui,-apple-system,"Segoe UI",sans-serif;margin:2em auto;max-width:84em;color:#222;padding:0 1em}
h1{font-size:1.5em}h2{font-size:1.2em;margin-top:1.6em;border-bottom:1px solid #ccc}
table{border-collapse:collapse;font-size:.86em;width:100%}
th,td{border:1px solid #ccc;padding:.3em .5em;text-align:left;vertical-align:middle}
th{background:#f2f2f2}td.num{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap}
td.pictures{white-space:nowrap}
tr.failed td{background:#fde8e8}td.status.ok{color:#1a7f37;font-weight:600}
.failed td.status,.error{color:#b00020;font-weight:600}ul.errors{color:#b00020;font-size:.86em}
img.thumb{height:THUMBpx;margin:1px;border:1px solid #999}.plots img{max-width:48%;margin:.5em 1%}
p.meta{font-size:.86em;color:#555}div.wide{overflow-x:auto}
""".replace("THUMB", str(THUMB))


def page(suite: Suite, summaries: dict[str, Summary], plots: list[Path], meta: dict, folder: Path) -> str:
    """``report.html``, self-contained (style, plots and thumbnails embedded)."""
    esc = html.escape
    out = ["<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">', f"<title>{esc(suite.title)}</title>",
           f"<style>{_STYLE}</style></head><body>", f"<h1>{esc(suite.title)}</h1>", f"<p>{esc(suite.description)}</p>",
           f'<p class="meta">{esc(_provenance(meta))}</p>']
    numeric = {"ours", "paper", "ours − paper", "coverage %", "tiles", "seconds"}
    for figure, runs in suite.figures().items():
        out += [f"<h2>{esc(figure)}</h2>", '<div class="wide"><table><tr>' + "".join(f"<th>{h}</th>" for h in _HEADER)
                + "<th>pictures</th></tr>"]
        failures = []
        for r in runs:
            s = summaries[r.id]
            cells = []
            per_seed = ", ".join(f"seed {o.seed}: {_number(o.metric(s.metric))}" for o in s.outcomes)
            for head, text in zip(_HEADER, _cells(s)):
                kind = "num" if head in numeric else ("status " + ("ok" if not s.failed else "bad")) \
                    if head == "status" else ""
                tip = f' title="{esc(per_seed)}"' if head == "ours" else ""
                cells.append(f'<td class="{kind}"{tip}>{esc(text)}</td>')
            thumbs = []
            for o in s.outcomes:
                uri = _thumbnail(folder / "runs" / o.key / "picture.png") if o.ok else None
                if uri:
                    thumbs.append(f'<a href="runs/{o.key}/picture.png" title="seed {o.seed}">'
                                  f'<img class="thumb" src="{uri}" alt="seed {o.seed}"></a>')
                else:
                    thumbs.append(f'<span class="error">seed {o.seed} failed</span>')
                if not o.ok:
                    failures.append(f"<li><code>{esc(r.id)}</code> seed {o.seed}: {esc(o.error or '')}</li>")
            row_class = ' class="failed"' if s.failed else ""
            out.append(f"<tr{row_class}>" + "".join(cells) + f'<td class="pictures">{" ".join(thumbs)}</td></tr>')
        out.append("</table></div>")
        if failures:
            out.append('<ul class="errors">' + "".join(failures) + "</ul>")
    stages = _stage_rows(suite, summaries)
    if stages:
        out += ["<h2>Seconds per stage</h2>", f"<p>{esc(_STAGE_NOTE)}</p>",
                '<div class="wide"><table><tr>' + "".join(f"<th>{h}</th>" for h in _STAGE_HEADER) + "</tr>"]
        out += ["<tr>" + "".join(f'<td class="{"num" if k else ""}">{esc(c)}</td>' for k, c in enumerate(row))
                + "</tr>" for row in stages]
        out.append("</table></div>")
    if plots:
        out += ["<h2>Plots</h2>", '<div class="plots">']
        out += [f'<a href="plots/{p.name}"><img src="{_data_uri(p.read_bytes())}" alt="{esc(p.stem)}"></a>'
                for p in plots]
        out.append("</div>")
    out.append("</body></html>")
    return "\n".join(out) + "\n"


def write_report(suite: Suite, summaries: dict[str, Summary], plots: list[Path], meta: dict, folder: Path) -> None:
    """Write the four report files into ``folder``."""
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=CSV_FIELDS, lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows(suite, summaries))
    write_atomic(folder / "results.csv", buf.getvalue())
    write_atomic(folder / "results.json", json.dumps(document(suite, summaries, plots, meta), indent=1))
    write_atomic(folder / "report.md", markdown(suite, summaries, plots, meta))
    write_atomic(folder / "report.html", page(suite, summaries, plots, meta, folder))
