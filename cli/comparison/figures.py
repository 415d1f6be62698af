"""The report's numbers, recomputed from the saved layouts after checking each of them.

Nothing a run claims about itself is used: each layout file is re-read and
checked by :func:`mosaic2d.layout_check.check_file` (no overlaps, every tile
inside its domain, simple polygons, every polygon its meta object at its
stated pose, checked against the tile set itself where the run names one,
and the file's claimed coverage against the recomputed one). Coverage,
tile count and tile frequencies (Fig. 5a-b, with the top share and the
normalised entropy) come from the tile polygons and names, size/DTS ratios
on surfaces (Fig. 5c-d) from the tiles and the mesh, the bill of materials
and each real tile's area error from the tiles (real fixed-size tiles), and
the picture's coverage, boundary straddling and CIEDE2000 fidelity from the
tiles and the picture (runs with ``quality_tiles``). What the layout
records of its own run is reported as such: the coverage after each stage
and the seconds of each engine stage (``stats.timing``). The seconds,
their repeats and the peak memory come from the job's record (the worker
measured them; a record carried from an earlier harness names where from).
A job that crashed, or whose layout fails a check, is an :class:`Outcome`
with status ``failed`` and its error.
"""

from __future__ import annotations

import statistics
from collections import Counter
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from mosaic2d.errors import InputError
from mosaic2d.io.layout_file import layout_from_dict, read_json
from mosaic2d.layout_check import check_document
from mosaic2d.size_ratio import size_ratio_stats
from mosaic2d.tilesets import load_tileset

from .store import Store
from .suite import Run


@dataclass(frozen=True)
class Outcome:
    """One job (a run with one seed) as the report shows it; every number recomputed.

    ``coverage`` is in percent; ``size_ratio`` is the Fig. 5c-d histogram
    (counts per bin of ``size_bins``) on surfaces, else None, and
    ``size_share`` the share of tiles whose ratio is in [0.7, 1.2].
    """

    run: Run
    seed: int
    key: str
    status: str
    error: str | None = None
    seconds: float | None = None
    coverage: float | None = None
    tiles: int | None = None
    shapes: dict[str, int] = field(default_factory=dict)
    size_ratio: list[int] | None = None
    size_bins: list[float] | None = None
    size_share: float | None = None
    times: list[float] | None = None
    peak_mb: float | None = None
    carried: str | None = None
    stages: dict[str, float] = field(default_factory=dict)
    stage_seconds: dict[str, float] = field(default_factory=dict)
    diversity: dict[str, float] = field(default_factory=dict)
    real_tiles: dict[str, float] = field(default_factory=dict)
    quality: dict[str, float] = field(default_factory=dict)
    stats: dict[str, float] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    def metric(self, name: str) -> float | None:
        """The value of a paper metric (:data:`cli.comparison.suite.PAPER_METRICS`) for this job."""
        if not self.ok:
            return None
        return self.coverage if name == "coverage" else self.seconds / 60.0

    def figures(self) -> dict[str, float]:
        """Every scalar figure the job has, by name (``coverage_%``, ``relax_%``, ``partition_s``, ``delta_e``, ...)."""
        out = {"coverage_%": self.coverage, "tiles": self.tiles, "seconds": self.seconds, "peak_mb": self.peak_mb,
               "size_share_%": None if self.size_share is None else 100 * self.size_share}
        out.update({f"{k}_%": v for k, v in self.stages.items()})
        out.update(self.stage_seconds)
        for group in (self.diversity, self.real_tiles, self.quality, self.stats):
            out.update(group)
        return {k: v for k, v in out.items() if v is not None}


#: Engine stages whose seconds a layout records (``stats.timing``, :class:`mosaic2d.timing.StageTimer`); ``step`` is
#: what a relaxation step spends outside the others (charts, their samples, mapping tiles back), ``grow`` the final growth.
STAGE_SECONDS = ("partition", "containment", "verification", "step", "combinatorics", "grow")


def stage_figures(doc: dict) -> tuple[dict[str, float], dict[str, float]]:
    """Coverage % after each engine stage (``STAGE``, its control ``STAGE_ctrl``), and ``STAGE_s`` seconds, steps, ms a step."""
    stats = doc.get("stats") or {}
    stages = {k: 100.0 * v for k, v in (stats.get("coverage") or {}).items() if isinstance(v, (int, float))}
    stages.update({f"{k}_ctrl": 100.0 * v for k, v in (stats.get("control_coverage") or {}).items()})
    timing = stats.get("timing") or {}
    seconds = {f"{k}_s": timing[k]["seconds"] for k in STAGE_SECONDS if k in timing}
    step = timing.get("step")
    if step and step.get("calls"):
        seconds.update(steps=step["calls"], step_ms=1000.0 * step["inclusive"] / step["calls"])
    return stages, seconds


def diversity_figures(shapes: Counter, names: list[str]) -> dict[str, float]:
    """Fig. 5a-b: top shape's share and the fair share (%), shapes used, normalised entropy, over the set's shapes."""
    from mosaic2d.engine.diversity import frequency_stats

    index = {name: k for k, name in enumerate(names)}
    d = frequency_stats(np.repeat([index[s] for s in shapes], list(shapes.values())), len(names))
    return {"shapes": len(names), "top_share_%": 100 * d["top_share"], "fair_share_%": 100 * d["fair_share"],
            "top/fair": d["top_share"] / d["fair_share"] if d["fair_share"] else None,
            "distinct": d["distinct"], "entropy": d["entropy"]}


def real_tile_figures(layout) -> dict[str, float]:
    """Real fixed-size tiles: bill of materials total and shapes, largest relative area error, what was changed
    (and what the compaction did: ``compaction_inserted``, ``compaction_coverage_before``, ...)."""
    from mosaic2d.realtiles.fixed_size import bill_of_materials

    areas = layout.params["fixed_size"]["real_area"]
    error = max((abs(t.area / areas[t.shape] - 1.0) for t in layout.tiles), default=0.0)
    bom = bill_of_materials(layout)
    fixed = dict(layout.stats.get("fixed_size", {}))
    compacted = fixed.pop("compaction", None) or {}  # off: None
    return {"bom_total": sum(r[1] for r in bom), "bom_shapes": len(bom), "max_area_error": float(error),
            "initial_tiles": layout.params["n"], **fixed, **{f"compaction_{k}": v for k, v in compacted.items()}}


@lru_cache(maxsize=8)
def _picture(spec: str, size: tuple[int, int] | None, tiles: int):
    """A run's picture, its reference tile size and reference segmentation (shared by every method of it)."""
    from mosaic2d.picture.domain import REFERENCE_FEATURES, segment_regions

    from .methods import INPUTS

    image = INPUTS["image"].load({"image": spec, **({"size": list(size)} if size else {})})
    tile = float(np.sqrt(image.shape[0] * image.shape[1] / tiles))
    return image, tile, segment_regions(image, tile, REFERENCE_FEATURES)


def quality_figures(run: Run, layout) -> dict[str, float]:
    """:func:`mosaic2d.picture.quality.image_quality` of a mosaic of the run's picture, in percent where a share."""
    from mosaic2d.picture.quality import image_quality

    size = run.inputs.get("size")
    image, tile, regions = _picture(run.inputs["image"], tuple(size) if size else None, run.quality_tiles)
    q = image_quality(layout, image, tile, regions=regions)
    return {"picture_coverage_%": 100 * q["coverage"], "straddling_%": 100 * q["straddling"],
            "delta_e": q["delta_e"], "alignment_deg": q["alignment"]}


def scalar_stats(doc: dict) -> dict[str, float]:
    """The layout's own scalar statistics (a method's energy, layers, ...), as ``stats.NAME``."""
    return {f"stats.{k}": v for k, v in (doc.get("stats") or {}).items()
            if isinstance(v, (int, float)) and not isinstance(v, bool) and k not in ("seconds", "n_tiles")}


@lru_cache(maxsize=None)
def tileset_reference(spec: str) -> dict:
    """Meta-object vertices by shape name, for the pose check against the tile set itself."""
    return {t.name: t.vertices for t in load_tileset(spec)}


def outcome(run: Run, seed: int, key: str, store: Store) -> Outcome:
    """Check a job's saved layout and recompute its figures."""
    record = store.record(key)
    if record is None:
        return Outcome(run, seed, key, "failed", error="did not run (interrupted)")
    if record["status"] != "ok":
        return Outcome(run, seed, key, "failed", error=record["error"], seconds=record["seconds"])
    path = store.folder(key) / record["layout"]
    try:
        doc = read_json(path)
        reference = tileset_reference(run.inputs["tiles"]) if "tiles" in run.inputs else None
        report = check_document(doc, str(path), reference=reference)
    except InputError as exc:
        return Outcome(run, seed, key, "failed", error=f"unreadable layout: {exc}", seconds=record["seconds"])
    if not report.ok:
        return Outcome(run, seed, key, "failed", error="check failed: " + "; ".join(report.problems),
                       seconds=record["seconds"])
    counts = Counter(t["shape"] for t in doc["tiles"])
    ratio = bins = share = None
    layout = layout_from_dict(doc, str(path))
    params = doc.get("params") or {}
    if doc.get("method") == "hu2016" and "n" in params and not params.get("fixed_size"):  # scaled tiles (Fig. 5c-d)
        stats = size_ratio_stats(layout.domain, layout)["size_ratio"]
        ratio, bins, share = stats["histogram"], stats["bins"], stats["share_0.7_1.2"]
    stages, stage_seconds = stage_figures(doc)
    return Outcome(run, seed, key, "ok", seconds=record["seconds"], coverage=100.0 * report.coverage,
                   tiles=report.n_tiles, shapes=dict(sorted(counts.items())), size_ratio=ratio, size_bins=bins,
                   size_share=share, times=record.get("times"), peak_mb=record.get("peak_mb"),
                   carried=record.get("carried"), stages=stages, stage_seconds=stage_seconds,
                   diversity=diversity_figures(counts, list(reference)) if reference else {},
                   real_tiles=real_tile_figures(layout) if "fixed_size" in layout.params else {},
                   quality=quality_figures(run, layout) if run.quality_tiles else {}, stats=scalar_stats(doc))


@dataclass(frozen=True)
class Summary:
    """A run over its seeds: mean and sample standard deviation of what its paper figure measures."""

    run: Run
    outcomes: tuple[Outcome, ...]

    @property
    def metric(self) -> str:
        return self.run.paper.metric if self.run.paper else "coverage"

    @property
    def good(self) -> list[Outcome]:
        return [o for o in self.outcomes if o.ok]

    @property
    def failed(self) -> list[Outcome]:
        return [o for o in self.outcomes if not o.ok]

    def mean(self, name: str | None = None) -> float | None:
        values = [o.metric(name or self.metric) for o in self.good]
        return statistics.fmean(values) if values else None

    def spread(self, name: str | None = None) -> float | None:
        """Sample standard deviation over the seeds that succeeded (None with fewer than two)."""
        values = [o.metric(name or self.metric) for o in self.good]
        return statistics.stdev(values) if len(values) > 1 else None

    @property
    def difference(self) -> float | None:
        """Ours minus the paper's, in the paper's metric."""
        mean = self.mean()
        return None if mean is None or self.run.paper is None else mean - self.run.paper.value

    def figures(self) -> dict[str, float]:
        """Each figure's mean over the seeds that succeeded (:meth:`Outcome.figures`), in the order first seen."""
        names = list(dict.fromkeys(k for o in self.good for k in o.figures()))
        return {k: statistics.fmean(v) for k in names
                if (v := [o.figures()[k] for o in self.good if k in o.figures()])}

    def average(self, attribute: str) -> float | None:
        values = [getattr(o, attribute) for o in self.good]
        return statistics.fmean(values) if values else None
