"""The report's plots (matplotlib, no display needed), one function per kind of :data:`cli.comparison.suite.PLOT_KINDS`.

- ``coverage-vs-tiles``: coverage against tile count, one line per method,
  the paper's figures as crosses (Hu et al. 2016 Fig. 11);
- ``method-bars``: coverage per method, grouped by tile set, the paper's
  figures as hatched bars (Fig. 13);
- ``tile-frequency``: how often each shape of the set is used, most used
  first, against the fair share (Fig. 5a-b);
- ``size-ratio``: histogram of tile size over desired size (DTS) on
  surfaces, [0.7, 1.2] shaded (Fig. 5c-d).

Every value is an :class:`~cli.comparison.figures.Outcome`'s, so recomputed
from the layouts; failed jobs are left out of a plot and shown as failed in
the tables.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

from .figures import Summary, tileset_reference
from .methods import METHODS
from .suite import Plot

COLOURS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#17becf")


def _coverage_vs_tiles(fig: Figure, summaries: list[Summary]) -> None:
    ax = fig.subplots()
    methods = list(dict.fromkeys(s.run.method for s in summaries))
    for k, method in enumerate(methods):
        rows = sorted((s for s in summaries if s.run.method == method and s.good), key=lambda s: s.average("tiles"))
        x = [s.average("tiles") for s in rows]
        ax.errorbar(x, [s.mean("coverage") for s in rows], yerr=[s.spread("coverage") or 0 for s in rows],
                    marker="o", capsize=3, color=COLOURS[k % len(COLOURS)], label=f"{METHODS[method].label}, ours")
        paper = [(xi, s.run.paper.value) for xi, s in zip(x, rows) if s.run.paper and s.run.paper.metric == "coverage"]
        if paper:
            ax.plot(*zip(*paper), "x", markersize=9, mew=2, color=COLOURS[k % len(COLOURS)], label="paper")
    ax.set_xlabel("tiles")
    ax.set_ylabel("coverage %")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)


def _group(s: Summary) -> str:
    """What a run shares with the other methods' runs of its bar group: its picture, or its tile set."""
    image = s.run.inputs.get("image")
    if image:
        return image.partition(":")[2] if image.startswith("skimage:") else Path(image).stem
    return s.run.inputs.get("tiles", s.run.id)


def _method_bars(fig: Figure, summaries: list[Summary]) -> None:
    ax = fig.subplots()
    groups = list(dict.fromkeys(map(_group, summaries)))
    methods = list(dict.fromkeys(s.run.method for s in summaries))
    width = 0.8 / (2 * len(methods))
    for k, method in enumerate(methods):
        colour = COLOURS[k % len(COLOURS)]
        for g, group in enumerate(groups):
            s = next((s for s in summaries if s.run.method == method and _group(s) == group), None)
            if s is None:
                continue
            x = g - 0.4 + (2 * k + 0.5) * width
            if s.good:
                ax.bar(x, s.mean("coverage"), width, yerr=s.spread("coverage") or 0, capsize=3, color=colour,
                       label=f"{METHODS[method].label}, ours" if g == 0 else None)
            if s.run.paper and s.run.paper.metric == "coverage":
                ax.bar(x + width, s.run.paper.value, width, color="white", edgecolor=colour, hatch="//",
                       label=f"{METHODS[method].label}, paper" if g == 0 else None)
    ax.set_xticks(range(len(groups)), groups)
    ax.set_ylabel("coverage %")
    ax.set_ylim(0, 100)
    ax.grid(axis="y", alpha=0.3)
    fig.set_size_inches(6.4, 4.8)
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=2)


def _panels(fig: Figure, count: int):
    cols = min(count, 2)
    rows = -(-count // cols)
    fig.set_size_inches(6.4 * cols / 1.3, 3.2 * rows)
    return np.atleast_1d(fig.subplots(rows, cols, squeeze=False).ravel())


def _tile_frequency(fig: Figure, summaries: list[Summary]) -> None:
    for ax, s in zip(_panels(fig, len(summaries)), summaries):
        names = list(tileset_reference(s.run.inputs["tiles"])) if "tiles" in s.run.inputs else []
        counts = {n: 0 for n in names}
        for o in s.good:
            for name, c in o.shapes.items():
                counts[name] = counts.get(name, 0) + c / len(s.good)
        values = np.sort(np.array(list(counts.values()), dtype=float))[::-1]
        ax.bar(np.arange(len(values)), values, width=1.0, color=COLOURS[0])
        if len(values):
            ax.axhline(values.sum() / len(values), color="k", ls="--", lw=1, label="fair share")
            ax.legend(fontsize=7)
        ax.set_title(f"{s.run.label} ({len(s.good)} seed{'s' * (len(s.good) != 1)})", fontsize=9)
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        ax.set_xlabel("shape, most used first")
        ax.set_ylabel("tiles per run")


def _size_ratio(fig: Figure, summaries: list[Summary]) -> None:
    for ax, s in zip(_panels(fig, len(summaries)), summaries):
        runs = [o for o in s.good if o.size_ratio is not None]
        if not runs:
            ax.set_title(f"{s.run.label}: no surface layout", fontsize=9)
            continue
        bins = np.asarray(runs[0].size_bins)
        counts = np.sum([o.size_ratio for o in runs], axis=0)
        share = counts / max(counts.sum(), 1)
        ax.axvspan(0.7, 1.2, color="#dddddd")
        ax.bar(bins[:-1], share, width=np.diff(bins), align="edge", color=COLOURS[2], edgecolor="white")
        inside = np.mean([o.size_share for o in runs])
        ax.set_title(f"{s.run.label}: {100 * inside:.0f}% in [0.7, 1.2]", fontsize=9)
        ax.set_xlabel("tile size / DTS")
        ax.set_ylabel("share of tiles")


PLOTS = {"coverage-vs-tiles": _coverage_vs_tiles, "method-bars": _method_bars, "tile-frequency": _tile_frequency,
         "size-ratio": _size_ratio}


def slug(text: str) -> str:
    return re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-") or "plot"


def draw(plot: Plot, summaries: dict[str, Summary], folder: Path) -> Path:
    """Draw one plot of the suite into ``folder/SLUG.png``; return the path."""
    fig = Figure(figsize=(6.4, 4.0), dpi=110)
    PLOTS[plot.kind](fig, [summaries[r] for r in plot.runs])
    fig.suptitle(plot.title, fontsize=11)
    fig.tight_layout()
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{slug(plot.kind + '-' + plot.title)}.png"
    fig.savefig(path)
    return path
