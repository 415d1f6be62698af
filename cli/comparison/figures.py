"""The report's numbers, recomputed from the saved layouts after checking each of them.

Nothing a run claims about itself is used: each layout file is re-read and
checked by :func:`mosaic2d.layout_check.check_file` (no overlaps, every tile
inside its domain, simple polygons, every polygon its meta object at its
stated pose, checked against the tile set itself where the run names one,
and the file's claimed coverage against the recomputed one). Coverage,
tile count and tile frequencies (Fig. 5a-b) come from the tile polygons and
names, size/DTS ratios on surfaces (Fig. 5c-d) from the tiles and the mesh.
Only the seconds come from the job's record (the worker measured them).
A job that crashed, or whose layout fails a check, is an :class:`Outcome`
with status ``failed`` and its error.
"""

from __future__ import annotations

import statistics
from collections import Counter
from dataclasses import dataclass, field
from functools import lru_cache

import surface.layout_kind  # noqa: F401  (registers the surface layout kind)
from mosaic2d.errors import InputError
from mosaic2d.layout_check import check_document
from mosaic2d.layout_io import layout_from_dict, read_json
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

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    def metric(self, name: str) -> float | None:
        """The value of a paper metric (:data:`cli.comparison.suite.PAPER_METRICS`) for this job."""
        if not self.ok:
            return None
        return self.coverage if name == "coverage" else self.seconds / 60.0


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
    shapes = dict(sorted(Counter(t["shape"] for t in doc["tiles"]).items()))
    ratio = bins = share = None
    if doc["domain"]["kind"] == "surface":
        from cli.surface import surface_stats  # the Fig. 5c-d statistics mosaicist surface reports

        layout = layout_from_dict(doc, str(path))
        stats = surface_stats(layout.domain, layout)["size_ratio"]
        ratio, bins, share = stats["histogram"], stats["bins"], stats["share_0.7_1.2"]
    return Outcome(run, seed, key, "ok", seconds=record["seconds"], coverage=100.0 * report.coverage,
                   tiles=report.n_tiles, shapes=shapes, size_ratio=ratio, size_bins=bins, size_share=share)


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

    def average(self, attribute: str) -> float | None:
        values = [getattr(o, attribute) for o in self.good]
        return statistics.fmean(values) if values else None
