"""The tile-packing engine: Algorithm 2 (and Algorithm 1) of Hu et al. 2016 over any :class:`Domain`.

The engine never asks whether it is on a plane or a surface: it gets local
2D charts from the domain, partitions each chart with the approximate
chordal axis transform (section 5.2), grows every tile inside its cell by
extremal polygon containment (section 5.4) under the active scaling barrier
(Algorithm 2), and maps the moved tiles back through the chart.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field
from typing import Protocol

import numpy as np
import shapely

from ..domain import Domain
from ..errors import InputError
from ..geometry import resample_ring, ring_spacing, transform_rings
from ..progress import Progress, ensure
from ..tiles import TileSet
from ..timing import StageTimer
from ..invariants import GAP_SEGMENTS, grown_rings
from ..nearest import reached
from . import combinatorics, containment, growth
from .diversity import ShapeBudget, frequency_stats
from .matching import ShapeMatcher
from .partition import BARRIER, chordal_axis_of_sets
from .placement import TileState, initial_state, invalid_tiles, tile_count


@dataclass(frozen=True)
class EngineParams:
    """Parameters of the continuous optimisation; defaults follow the paper where it gives values.

    Attributes
    ----------
    barriers : tuple of float
        Scaling-factor barriers ``b_1 < ... < b_l = 1.0`` (Algorithm 2).
    iterations : int
        ``itn_max``, relaxation iterations per barrier phase (Algorithm 2).
        A phase ends early once every tile has reached its barrier.
    samples : int
        Boundary samples per tile (section 5.2: "sufficiently dense and
        uniformly spaced"); every polygon vertex is a sample.
    margin : float
        Clearance between tile samples and cell edges in the containment, as
        a fraction of the tile's sample spacing.
    barrier_spacing : float
        Spacing of the domain-boundary barrier samples (section 5.3), as a
        fraction of the sample spacing of a tile at its desired size.
    initial_size : float
        Initial tiles are this fraction of their desired size (section 5.1: 10%).
    lp_rounds : int
        Containment solves per iteration, updating the ``E_i`` sets in between.
    max_rotation : float
        Largest rotation per containment solve (section 5.4: pi/6). 0 keeps
        every tile at the angle the domain gives it: the anisotropic mode of
        section 7.1, where a direction field fixes the tiles' rotations
        and only translation and scale are optimised.
    lp_solver : str
        The containment LP method (:func:`mosaic2d.engine.containment.solve`):
        ``active-set`` (compiled, centred on the optimal face), ``vertex``
        (the same, uncentred) or ``ipm`` (the batched interior-point reference).
    alpha : float
        Algorithm 1's threshold: a combinatorial stage repeats while a round
        raises coverage by at least this much (the paper gives no value;
        0.001 is a tenth of a point).
    relax_shrink : float
        After every combinatorial pass all tiles are shrunk to this fraction
        ("by a certain percentage", section 4; no value given) ...
    relax_barriers : tuple of float
        ... and regrown through these barriers (Algorithm 2) ...
    relax_iterations : int
        ... with this ``itn_max`` per barrier.
    relax_cycles : int
        Shrink-and-regrow relaxations run right after the first Algorithm 2,
        before any combinatorial move: the continuous stage is Algorithm 2
        followed by this many of section 4's relaxations (each frees jammed
        tiles).
    permute_rounds, replace_rounds : int
        Maximal rounds of permutation and of replacement (section 6.2: at most 3 replacements).
        Permutation normally stops on ``alpha`` first; the cap only bounds the time.
    permute_block : int
        Permutation assigns within spatial blocks of at most this many tiles
        of a colour class (0: the whole class, as in the paper; see
        :func:`mosaic2d.engine.combinatorics.permute`).
    replace_fraction : float
        Fraction of tiles replaced per round, the worst-fitting (section 6.2: 25%).
    hole_area : float
        Holes larger than this fraction of the mean tile area are filled (section 6.2: 50%).
    diversity : float
        Weight of the shape over-use penalty in replacement and hole filling
        (:mod:`mosaic2d.engine.diversity`; 0: shape matching alone, as in the paper).
    shape_weights : tuple of float, optional
        Target share of each meta object (tile-set order); default equal.
    max_share : float, optional
        Hard cap: no move makes a shape exceed this share of the tiles.
    control : bool
        Also run every combinatorial stage's relaxations without its moves
        (same number of rounds, same rollback rule, from the same start) and
        record the coverage in ``stats["control_coverage"]``: a stage's own
        gain is its coverage minus its control's (a shrink-and-regrow alone
        gains too). Costs the stages' relaxation time again; it never
        changes the result.
    grow_sweeps : int
        Sweeps of the final growth (:func:`mosaic2d.engine.growth.grow`, stage
        ``grow``, not in the paper): every tile grows about its centre until
        it touches a neighbour or the boundary, then tries small moves away
        from a neighbour that let it grow further. 0 skips the stage. Four by
        default: the moves halve every sweep (suite ``grow`` has a row with
        three, to show what the fourth adds).
    grow_step : float
        Largest linear growth of a tile per sweep (0.09: 9%).
    grow_limit : float
        No tile grows beyond this multiple of its desired size (1.2, the top
        of the paper's size range, Fig. 5c-d).
    grow_move : float
        Translation of a growth move as a fraction of the tile's scale,
        halved every sweep (0: growth only, in one sweep).
    move_gain : float
        The scale factor a move must allow before it is kept (1 + this).
    min_gap : float
        Minimum separation between tiles in domain units (the grout joint or
        the kerf; 0, as the paper measures): every tile keeps this far from
        every other and half of it from the domain boundary and barriers
        (so tiles on the two sides of a barrier are a full gap apart). The
        exact check tests outlines grown by half the gap
        (:func:`mosaic2d.invariants.grown_rings`), and the containment keeps
        that much more clearance to its cell edges.
    """

    barriers: tuple[float, ...] = (0.3, 0.45, 0.6, 0.7, 0.8, 0.9, 0.95, 1.0)
    iterations: int = 6
    samples: int = 32
    margin: float = 0.05
    barrier_spacing: float = 0.5
    initial_size: float = 0.1
    lp_rounds: int = 2
    max_rotation: float = containment.MAX_ROTATION
    lp_solver: str = "active-set"
    alpha: float = 0.001
    relax_shrink: float = 0.85
    relax_barriers: tuple[float, ...] = (0.9, 0.95, 1.0)
    relax_iterations: int = 3
    relax_cycles: int = 3
    permute_rounds: int = 12
    replace_rounds: int = 3
    permute_block: int = 64
    replace_fraction: float = 0.25
    hole_area: float = 0.5
    diversity: float = 0.0
    shape_weights: tuple[float, ...] | None = None
    max_share: float | None = None
    control: bool = False
    grow_sweeps: int = 4
    grow_step: float = 0.09
    grow_limit: float = 1.2
    grow_move: float = 0.03
    move_gain: float = 0.005
    min_gap: float = 0.0


class SizeHook(Protocol):
    """A tile sizing other than the paper's desired size, plugged into the engine (real tiles).

    :class:`mosaic2d.realtiles.fixed_size.RealTiles` is the one the package
    has: every tile at exactly its shape's real size, from a finite stock.
    """

    def prepare(self, tiles: TileSet, area: float, n: int | None) -> tuple[TileSet, SizeHook, int]:
        """The tile set, hook and initial tile count a run on a domain of ``area`` starts from."""

    def desired(self, shape: np.ndarray) -> np.ndarray:
        """Desired linear scale of tiles of meta objects ``shape``, ``(n,)``."""

    def finish(self, engine: Engine, state: TileState, rng: np.random.Generator) -> tuple[TileState, dict]:
        """The state after Algorithm 1 brought to the hook's sizes, and its ``stats`` entry."""

    def to_json(self) -> dict:
        """What the layout's ``params`` record of the hook (for ``mosaicist check``)."""


@dataclass(frozen=True)
class ChartPartition:
    """A chart with its tiles' samples, and its place in the joint chordal axis of all charts.

    ``c2``, ``a2``: chart poses of the chart's support tiles (``frames``:
    the linear maps from each tile's own plane to the chart); ``local``,
    ``owner``: the boundary samples in the partition, relative to their
    tiles' centres (a neighbour's samples far from every own tile are left
    out); ``outline``: every sample of every support tile, the same way;
    ``pos``: positions of the chart's own tiles within its support.
    ``axis`` is shared by all charts of a step: chart coordinates are moved
    by ``shift`` into it, and support tile ``k`` is its label ``base + k``.
    """

    chart: object
    c2: np.ndarray
    a2: np.ndarray
    frames: np.ndarray
    local: np.ndarray
    owner: np.ndarray
    axis: object
    pos: np.ndarray
    base: int
    shift: np.ndarray
    outline: tuple[np.ndarray, np.ndarray]


@dataclass
class Engine:
    """Packing state and its fixed context: domain, tile set, sample rings, desired size."""

    domain: Domain
    tiles: TileSet
    n: int
    params: EngineParams
    progress: Progress = field(default=None)
    sizing: SizeHook | None = None

    def __post_init__(self):
        if not 0 <= self.params.min_gap < np.inf:
            raise InputError(f"gap must be a non-negative width, got {self.params.min_gap}", "--gap")
        self.progress = ensure(self.progress)
        self.rings = [resample_ring(t.vertices, self.params.samples) for t in self.tiles]
        self.ring_spacing = np.array([ring_spacing(r) for r in self.rings])
        self.base_size = float(np.sqrt(self.domain.area / self.n))
        self.reverted = 0  # tile moves undone by the exact overlap check
        self.round_gains: dict[str, list[float]] = {}  # coverage gain of every combinatorial round
        self.control_coverage: dict[str, float] = {}  # the same relaxations without the moves (params.control)
        self.timer = StageTimer()
        #: Largest distance of a meta object's vertex from its centroid, per shape.
        self.radii = np.array([float(np.hypot(*t.vertices.T).max()) for t in self.tiles])
        #: How far the outlines the exact check tests reach beyond the tiles (half the gap, and the round
        #: corners' chord allowance): the containment's extra margin, and the growth's extra reach.
        self.clearance = 0.5 * self.params.min_gap / np.cos(np.pi / (4 * GAP_SEGMENTS))
        self._meta = np.array([shapely.Polygon(t.vertices) for t in self.tiles], dtype=object)

    def desired(self, state: TileState) -> np.ndarray:
        """Desired linear scale of every tile at its position, ``(n,)`` (the size hook's, where one is given)."""
        if self.sizing is not None:
            return self.sizing.desired(state.shape)
        return self.base_size * self.domain.size_field(state.centers)

    def shape_budget(self, state: TileState) -> ShapeBudget:
        """Shape counts of ``state`` with the diversity objective of :attr:`params`."""
        p = self.params
        return ShapeBudget(state.shape, len(self.tiles), p.diversity, p.shape_weights, p.max_share)

    def coverage(self, state: TileState) -> float:
        """Covered fraction; meta objects have unit area, so a tile covers ``scale**2``."""
        return float(np.sum(state.scales**2) / self.domain.area)

    # -- Algorithm 2 -------------------------------------------------------
    def relax(self, state: TileState, barriers=None, iterations: int | None = None, name: str = "relax") -> TileState:
        """Tile configuration optimisation with synchronised growth (Algorithm 2)."""
        barriers = self.params.barriers if barriers is None else barriers
        iterations = self.params.iterations if iterations is None else iterations
        self.progress.stage(name, len(barriers) * iterations)
        for b in barriers:
            done = 0
            for _ in range(iterations):
                with self.timer("step"):
                    state = self.step(state, b)
                done += 1
                self.progress.advance(1, barrier=b, coverage=self.coverage(state))
                if np.all(state.scales >= b * self.desired(state) * (1 - 1e-9)):
                    break
            self.progress.advance(iterations - done)
        return state

    def partitions(self, state: TileState) -> list[ChartPartition]:
        """The chordal-axis partition of every chart (Algorithm 2, line 4), the charts in two Delaunays.

        The charts are laid side by side, far enough apart that no chart's own
        tiles see another chart (a cell is bounded by the support tiles around
        its tile), and triangulated together, half of them in each of two
        threads (:func:`~mosaic2d.engine.partition.chordal_axis_of_sets`):
        two calls instead of one per chart. The plane has a single chart,
        which keeps its coordinates. The gap between two tiles is split by
        their desired sizes (``chordal_axis`` weights), so in a varying size
        field a tile meant to be larger is not held back by small neighbours.
        """
        spacing = self.params.barrier_spacing * float(np.median(self.ring_spacing)) * self.base_size
        charts = self.domain.charts(state.centers, state.angles, spacing)
        poses = [chart.support_poses if chart.support_poses is not None else
                 chart.to_chart(state.centers[chart.support], state.angles[chart.support]) for chart in charts]
        # every chart's support samples in one pass, then cut chart by chart
        support = np.concatenate([chart.support for chart in charts])
        first = np.cumsum([0] + [len(chart.support) for chart in charts])
        local, owner = self._samples(state.shape[support], state.scales[support], np.vstack([f for _, f in poses]))
        cuts = np.searchsorted(owner, first)
        c2 = np.vstack([c for c, _ in poses])
        pos = [np.searchsorted(chart.support, chart.tiles) for chart in charts]
        desired = self.desired(state)[support]
        keep = _near_own(c2, local, owner, first, pos, desired)
        parts = []
        for g, (chart, (c, frames)) in enumerate(zip(charts, poses)):
            a, b = cuts[g], cuts[g + 1]
            mine, own = local[a:b], owner[a:b] - first[g]
            parts.append((chart, c, np.arctan2(frames[:, 1, 0], frames[:, 0, 0]), frames, mine[keep[a:b]],
                          own[keep[a:b]], pos[g], (mine, own)))
        points = [np.vstack([local + c2[owner], chart.barrier]) for chart, c2, _, _, local, owner, _, _ in parts]
        shifts = _side_by_side(points)
        bases = np.cumsum([0] + [len(p[0].support) for p in parts])
        labels = [np.concatenate([p[5] + base, np.full(len(p[0].barrier), BARRIER)]) for p, base in zip(parts, bases)]
        with self.timer("partition"):
            axis = chordal_axis_of_sets([x + d for x, d in zip(points, shifts)], labels,
                                        weights=desired)
        return [ChartPartition(chart, c2, a2, frames, local, owner, axis, pos, int(base), shift, outline)
                for (chart, c2, a2, frames, local, owner, pos, outline), base, shift in zip(parts, bases, shifts)]

    def hole_regions(self, parts: list[ChartPartition]) -> list[np.ndarray]:
        """Every chart's hole regions (section 6.1) in its own coordinates, one per support tile."""
        if not parts:
            return []
        end = parts[-1].base + len(parts[-1].chart.support)
        chart = np.repeat(np.arange(len(parts)), [len(p.owner) + len(p.chart.barrier) for p in parts])
        regions = parts[0].axis.hole_regions(end, group=chart)
        return [shapely.transform(regions[p.base:p.base + len(p.chart.support)], lambda x, d=p.shift: x - d)
                for p in parts]

    def step(self, state: TileState, barrier: float) -> TileState:
        """One relaxation iteration: partition, contain, cap at the barrier, map back, verify.

        The containment problems of all charts are solved in one batch, so a
        surface with many charts costs about what one chart of the plane does.
        """
        desired = self.desired(state)
        centers = state.centers.copy()
        angles = state.angles.copy()
        scales = state.scales.copy()
        parts = self.partitions(state)
        with self.timer("containment"):
            res = containment.solve(*self._containment_batch(state, parts), rounds=self.params.lp_rounds,
                                    solver=self.params.lp_solver,
                                    max_rotation=0.0 if self.domain.fixes_angles else self.params.max_rotation)
        first = np.cumsum([0] + [len(p.pos) for p in parts])
        moved = [(p.c2[p.pos] + res.translation[a:b], p.a2[p.pos] + res.rotation[a:b])
                 for p, a, b in zip(parts, first[:-1], first[1:])]
        back = self.domain.from_charts([p.chart for p in parts], *zip(*moved)) if parts else []
        for part, (c_new, a_new), a, b in zip(parts, back, first[:-1], first[1:]):
            tiles = part.chart.tiles
            # Algorithm 2, lines 8-12: cap the scale at the active barrier, keep rotation and translation
            cap = barrier * desired[tiles] / state.scales[tiles]
            centers[tiles], angles[tiles] = c_new, a_new
            scales[tiles] = state.scales[tiles] * np.minimum(res.scale[a:b], cap)
        with self.timer("verification"):
            return self._verified(state, TileState(state.shape, centers, angles, scales))

    def _containment_batch(self, state: TileState, parts: list[ChartPartition]) -> tuple:
        """Arguments of :func:`containment.solve` for the own tiles of every chart, in the joint axis.

        Chart ``c``'s own tiles are numbered after those of charts ``0..c-1``;
        samples, centres and cell edges are all in the joint coordinates (the
        containment of a tile only relates its own samples and edges).
        """
        axis = parts[0].axis
        own = np.concatenate([p.base + p.pos for p in parts])
        owner = np.concatenate([p.base + p.owner for p in parts])
        remap = np.full(parts[-1].base + len(parts[-1].chart.support), -1)
        remap[own] = np.arange(len(own))
        wanted = remap[owner] >= 0  # optimise only the charts' own tiles, not their neighbours
        # joint points: each chart's tile samples, then its barrier samples
        first = np.cumsum([0] + [len(p.owner) + len(p.chart.barrier) for p in parts])[:-1]
        sample_at = np.concatenate([f + np.arange(len(p.owner)) for p, f in zip(parts, first)])
        sample_id = np.full(len(axis.points), -1)
        sample_id[sample_at[wanted]] = np.arange(wanted.sum())
        edge_keep = (axis.label >= 0) & (remap[np.maximum(axis.label, 0)] >= 0)
        near = np.where(axis.near[edge_keep] >= 0, sample_id[np.maximum(axis.near[edge_keep], 0)], -1)
        tiles = np.concatenate([p.chart.tiles for p in parts])
        margin = self.params.margin * self.ring_spacing[state.shape[tiles]] * state.scales[tiles] + self.clearance
        local = np.vstack([p.local for p in parts])[wanted]
        centers = np.vstack([p.c2[p.pos] + p.shift for p in parts])
        return (local, remap[owner[wanted]], centers, axis.start[edge_keep], axis.end[edge_keep],
                remap[axis.label[edge_keep]], margin, containment.triangle_pairs(near))

    def chart_polygons(self, part: ChartPartition) -> np.ndarray:
        """Outlines of a chart's support tiles in chart coordinates, ``(m,)`` polygons."""
        local, owner = part.outline
        pts = local + part.c2[owner]
        cuts = np.flatnonzero(np.diff(owner)) + 1
        return np.array([shapely.Polygon(r) for r in np.split(pts, cuts)], dtype=object)

    # -- Algorithm 1 -------------------------------------------------------
    def synthesize(self, state: TileState, stages: tuple[str, ...]) -> tuple[TileState, dict]:
        """Hybrid optimisation (Algorithm 1) up to the last of ``stages``, then the final growth (``grow``).

        Returns the final state and the coverage after each stage run.
        """
        p = self.params
        coverage = {}
        state = self.relax(self._apart(state))
        for k in range(p.relax_cycles):
            candidate = self.shrink_relax(state, f"relax cycle {k + 1}")
            if self._better(candidate, state):
                state = candidate
        coverage["relax"] = self.coverage(state)
        if "permute" in stages or "replace" in stages or "fill" in stages:
            self.matcher = ShapeMatcher(self.tiles)
        if "permute" in stages:
            state = self._until_no_gain(state, lambda s: combinatorics.permute(self, s, self.matcher, block=p.permute_block),
                                        p.permute_rounds,
                                        "permute")
            coverage["permute"] = self.coverage(state)
        if "replace" in stages:
            state = self._until_no_gain(state, lambda s: combinatorics.replace(self, s, self.matcher, p.replace_fraction),
                                        p.replace_rounds, "replace")
            coverage["replace"] = self.coverage(state)
        if "fill" in stages:
            with self.timer("combinatorics"):
                candidate = combinatorics.fill_holes(self, state, self.matcher, p.hole_area)
            candidate = self.relax(candidate, barriers=(1.0,), iterations=self.params.relax_iterations, name="fill")
            if p.control:
                self._control("fill", state, lambda s, j: self.relax(s, barriers=(1.0,), iterations=p.relax_iterations,
                                                                     name="fill control"), 1)
            if self._better(candidate, state):
                state = candidate
            coverage["fill"] = self.coverage(state)
        if "grow" in stages and self.sizing is None:  # tiles of a size hook keep their sizes
            with self.timer("grow"):
                grown = growth.grow(self, state)
            # every step was checked against its neighbours; the whole layout is checked once more, and a
            # tile that fails it there (the overlap tolerance is relative to the mean area of the tiles
            # checked together) is pulled back toward its pose before the growth
            with self.timer("verification"):
                candidate = self._verified(state, grown)
            if self._better(candidate, state):
                state = candidate
            coverage["grow"] = self.coverage(state)
        return state, coverage

    def _apart(self, state: TileState) -> TileState:
        """The initial tiles, those closer than the gap halved until none is (section 5.1's shrinking)."""
        for _ in range(20):
            bad = self.colliding(state)
            if not bad.any():
                return state
            state = state.with_(scales=np.where(bad, 0.5 * state.scales, state.scales))
        raise InputError(f"could not place {len(state)} initial tiles a gap of {self.params.min_gap:g} apart; "
                         "the gap is too wide for the tile count", "--gap")

    def _until_no_gain(self, state: TileState, move, rounds: int, name: str) -> TileState:
        """Repeat ``move`` + shrink-and-relax while coverage grows by at least ``alpha``.

        A round whose relaxed result does not raise coverage is rolled back
        (section 4: "otherwise ... we back track to the configuration before").
        """
        gains = self.round_gains.setdefault(name, [])
        start, ran = state, 0
        for k in range(rounds):
            ran += 1
            with self.timer("combinatorics"):
                moved = move(state)
            candidate = self.shrink_relax(moved, f"{name} {k + 1}")
            gain = self.coverage(candidate) - self.coverage(state)
            gains.append(gain)
            valid = self._valid(candidate)
            if gain > 0 and valid:
                state = candidate
            if gain < self.params.alpha or not valid:
                break
        if self.params.control:
            self._control(name, start, lambda s, j: self.shrink_relax(s, f"{name} control {j + 1}"), ran)
        return state

    def colliding(self, state: TileState, among: np.ndarray | None = None) -> np.ndarray:
        """``(n,) bool``: tiles of ``state`` that overlap another or leave the domain (the exact check).

        With a ``min_gap``, the outlines checked are the tiles grown by half of it
        (:meth:`outlines`): a tile is then also colliding when it comes closer
        than the gap to another, or than half of it to the boundary. With
        ``among`` (``(n,) bool``), only pairs with one of those tiles are tested
        (``Domain.conflicts``).
        """
        return invalid_tiles(self.outlines(state), self.domain, among)

    def outlines(self, state: TileState):
        """The outlines :meth:`colliding` checks (``Domain.tile_polygons``): the tiles, grown by half the gap."""
        if self.params.min_gap == 0:
            return state.polygons(self.domain, self.tiles)
        shapes = grown_rings(self._meta[state.shape], 0.5 * self.params.min_gap / state.scales)
        return self.domain.tile_polygons(state.centers, state.angles, state.scales, shapes)

    def _valid(self, state: TileState) -> bool:
        """Whether ``state`` passes the collision check with its own tiles' tolerance.

        The overlap tolerance is relative to the mean tile area, so a change
        of the tiles (small new ones after hole filling, other shapes after
        replacement) can turn a contact accepted before into an overlap that
        the moved tiles' steps cannot pull apart (their fallback is the old
        pose). Such a round is not taken.
        """
        return not self.colliding(state).any()

    def _better(self, candidate: TileState, state: TileState) -> bool:
        """The rollback rule (section 4): ``candidate`` is kept if it covers more, and is valid."""
        return self.coverage(candidate) > self.coverage(state) and self._valid(candidate)

    def _control(self, name: str, state: TileState, relaxation, rounds: int) -> None:
        """Coverage of ``rounds`` of ``relaxation`` alone from ``state`` (same rollback rule), timed apart."""
        main, self.timer = self.timer, StageTimer()
        reverted, t0 = self.reverted, time.perf_counter()
        try:
            for j in range(rounds):
                candidate = relaxation(state, j)
                if self._better(candidate, state):
                    state = candidate
        finally:
            self.timer, self.reverted = main, reverted
            main.seconds["control"] = main.seconds.get("control", 0.0) + time.perf_counter() - t0
            main.inclusive["control"] = main.seconds["control"]
            main.calls["control"] = main.calls.get("control", 0) + rounds
        self.control_coverage[name] = self.coverage(state)

    def shrink_relax(self, state: TileState, name: str = "relax") -> TileState:
        """The relaxation after a combinatorial pass: shrink every tile, then Algorithm 2 again.

        A tile shrinks about its centroid, so a concave tile (a letter) can
        move into a neighbour it interlocks with; such tiles are pulled back
        toward their unshrunk size (:meth:`_verified`), keeping the layout valid.
        """
        with self.timer("verification"):
            state = self._verified(state, state.with_(scales=state.scales * self.params.relax_shrink))
        return self.relax(state, barriers=self.params.relax_barriers, iterations=self.params.relax_iterations,
                          name=name)

    def _samples(self, shape: np.ndarray, scales: np.ndarray, frames: np.ndarray):
        """Boundary samples of tiles relative to their centres, mapped by ``frames (m, 2, 2)``, and their owners."""
        pts, owner = transform_rings([self.rings[k] for k in shape], np.ones(len(shape)), np.zeros(len(shape)))
        f = frames[owner]
        k = np.asarray(scales, dtype=np.float64)[owner]
        return np.c_[k * (f[:, 0, 0] * pts[:, 0] + f[:, 0, 1] * pts[:, 1]),
                     k * (f[:, 1, 0] * pts[:, 0] + f[:, 1, 1] * pts[:, 1])], owner

    def _verified(self, old: TileState, new: TileState, halvings: int = 3) -> TileState:
        """``new`` with every tile that would overlap another or leave the domain pulled back.

        The containment keeps sample points inside cells; between samples a
        cell vertex may still poke into a tile. This exact check (shapely)
        moves each offending tile back toward its previous, valid pose (half
        the step, a quarter, ..., then all the way), so the layout stays
        overlap-free and inside the domain after every step.
        """
        step = np.ones(len(new))
        current, moved = new, None
        for _ in range(4 * len(new)):
            # after the first test only the tiles just pulled back can collide anew: every other pair is
            # as it was, and was clear (a colliding pair's tiles are both pulled back, or both at ``old``)
            bad = self.colliding(current, moved) & (step > 0)
            if not bad.any():
                return current
            self.reverted += int(bad.sum())
            step[bad] = np.where(step[bad] > 0.5 ** halvings, 0.5 * step[bad], 0.0)
            current, moved = self._blend(old, new, step), bad
        return old

    def _blend(self, old: TileState, new: TileState, step: np.ndarray) -> TileState:
        """Poses a fraction ``step`` of the way from ``old`` to ``new`` per tile (``Domain.blend``)."""
        centers, angles = self.domain.blend(old.centers, old.angles, new.centers, new.angles, step)
        return TileState(new.shape, centers, angles, old.scales + step * (new.scales - old.scales))


#: Algorithm 1's stages, then the final growth (not in the paper: :mod:`mosaic2d.engine.growth`).
STAGES = ("relax", "permute", "replace", "fill", "grow")


def parse_stages(stages: str | tuple | list | None) -> tuple[str, ...]:
    """Validate a stage selection: a prefix of :data:`STAGES` (comma-separated or a sequence).

    ``None`` or ``"all"`` is the full Algorithm 1 and the final growth; a
    single name means the prefix ending at that stage
    (``relax,permute,replace,fill`` is the paper's Algorithm 1 alone).
    """
    if stages is None or stages == "all":
        return STAGES
    names = [s.strip() for s in stages.split(",")] if isinstance(stages, str) else list(stages)
    if len(names) == 1 and names[0] in STAGES:
        return STAGES[:STAGES.index(names[0]) + 1]
    if tuple(names) != STAGES[:len(names)]:
        raise InputError(f"stages must be a prefix of {','.join(STAGES)}, got {','.join(names)}", "--stages")
    return tuple(names)


def pack(domain, tiles: TileSet, *, n: int | None = None, seed: int | np.random.Generator | None = 0,
         tile_size: float = 1.0, stages: str | tuple | None = None, progress: Progress | None = None,
         iterations: int | None = None, sizing: SizeHook | None = None, **params):
    """Pack copies of ``tiles`` into ``domain`` (Hu et al. 2016).

    Parameters
    ----------
    domain : Domain
        Where to pack (a :class:`~mosaic2d.plane.PlaneDomain`, or a surface).
    tiles : TileSet
        The meta objects.
    n : int, optional
        Number of tiles; default domain area / mean tile area (section 5.1),
        a tile being ``tile_size`` units across.
    seed : int or Generator
        Randomness of the initial placement; same seed, same result.
    stages : str or sequence, optional
        Prefix of ``relax,permute,replace,fill,grow`` to run (default all: Algorithm 1, then the
        final growth).
    iterations : int, optional
        ``itn_max`` per barrier phase.
    sizing : SizeHook, optional
        Tile sizes other than the desired size, e.g. real tiles
        (:class:`mosaic2d.realtiles.fixed_size.RealTiles`: every tile ends at
        exactly its shape's real size, within stock; ``n`` is the initial
        count and the final one varies).
    **params
        Fields of :class:`EngineParams`.

    Returns
    -------
    Layout
        With ``stats``: coverage after each stage, seconds, scale-factor
        distribution and the share of tiles within [0.7, 1.2] of their
        desired size (the paper's range, Fig. 5c-d).
    """
    t0 = time.perf_counter()
    stages = parse_stages(stages)
    if sizing is not None:
        tiles, sizing, n = sizing.prepare(tiles, domain.area, n)
    n = tile_count(domain, n, tile_size)
    if iterations is not None:
        params["iterations"] = int(iterations)
    p = EngineParams(**params)
    rng = np.random.default_rng(seed)
    engine = Engine(domain, tiles, n, p, progress, sizing)
    state = initial_state(domain, tiles, n, rng, shrink=p.initial_size)
    state, coverage = engine.synthesize(state, stages)
    extra_params, fixed = {}, None
    if sizing is not None:
        state, fixed = sizing.finish(engine, state, rng)
        coverage["fixed"] = engine.coverage(state)
        extra_params["fixed_size"] = sizing.to_json()
    engine.progress.close()
    relative = state.scales / engine.desired(state)
    counts = np.bincount(state.shape, minlength=len(tiles))
    stats = {
        "coverage": coverage,
        "n_tiles": len(state),
        "seconds": time.perf_counter() - t0,
        "reverted_moves": engine.reverted,
        "round_gains": engine.round_gains,
        "control_coverage": engine.control_coverage,
        "timing": engine.timer.report(),
        "relative_scale": _quantiles(relative),
        "relative_scale_histogram": np.histogram(relative, bins=SIZE_BINS, range=(0.0, 0.1 * SIZE_BINS))[0].tolist(),
        "size_share_0.7_1.2": float(np.mean((relative >= 0.7) & (relative <= 1.2 + 1e-9))),
        "shape_frequency": {tiles[k].name: int(c) for k, c in enumerate(counts) if c},
        "shape_diversity": frequency_stats(state.shape, len(tiles)),
        **({"fixed_size": fixed} if fixed is not None else {}),
    }
    return state.to_layout(domain, tiles, method="hu2016", seed=seed if isinstance(seed, int) else None,
                           params={"n": n, "tiles": tiles.name, "stages": list(stages), **asdict(p), **extra_params},
                           stats=stats)


#: Bins of width 0.1 of the ``relative_scale_histogram``, from 0 to the growth's top of the paper's range (1.2).
SIZE_BINS = 12


#: A chart's partition holds a neighbour's sample only within its own tile's radius and this many desired tile
#: sizes of the centre of one of the chart's own tiles: the samples that can bound an own tile's cell.
NEAR_OWN = 1.0


def _near_own(c2: np.ndarray, local: np.ndarray, owner: np.ndarray, first: np.ndarray, pos: list[np.ndarray],
              desired: np.ndarray) -> np.ndarray:
    """Which samples of the charts' support tiles take part in their partitions, ``(s,) bool``.

    The charts' support tiles come one chart after another (chart ``g``'s
    from ``first[g]``, chart positions ``c2``; sample ``i`` belongs to tile
    ``owner[i]``, ``local`` to its centre), its own tiles at positions
    ``pos[g]`` in its support; ``desired`` is by support tile. Kept: all samples of
    a chart's own tiles, and the neighbours' samples within :data:`NEAR_OWN`
    desired sizes of an own tile's outline radius from its centre (one of
    the three nearest own tiles of that chart): further ones cannot bound an
    own tile's cell. Where every support tile is an own tile (the plane), all.
    """
    own_at = np.concatenate([first[g] + p for g, p in enumerate(pos)])
    own = np.zeros(len(c2), dtype=bool)
    own[own_at] = True
    if own.all():
        return np.ones(len(owner), dtype=bool)
    radius = np.zeros(len(c2))
    np.maximum.at(radius, owner, np.hypot(local[:, 0], local[:, 1]))
    reach = radius[own_at] + NEAR_OWN * desired[own_at]
    point_bounds = np.searchsorted(owner, first)
    centre_bounds = np.cumsum([0] + [len(p) for p in pos])
    return own[owner] | reached(local + c2[owner], c2[own_at], reach, 3, point_bounds, centre_bounds)


def _side_by_side(points: list[np.ndarray]) -> list[np.ndarray]:
    """Translations putting point sets on a square grid of cells with a wide gap; the first stays put.

    Each cell is twice the largest extent of any set, so every set is at
    least its own width away from the next.
    """
    lo = np.array([p.min(axis=0) if len(p) else np.zeros(2) for p in points])
    hi = np.array([p.max(axis=0) if len(p) else np.zeros(2) for p in points])
    cell = 2.0 * float((hi - lo).max(initial=0.0)) + 1e-9
    side = int(np.ceil(np.sqrt(len(points))))
    k = np.arange(len(points))
    corner = np.c_[k % side, k // side] * cell
    return list(corner - lo + lo[0])


def _quantiles(x: np.ndarray) -> dict:
    q = np.quantile(x, [0.0, 0.1, 0.5, 0.9, 1.0])
    return dict(zip(["min", "p10", "median", "p90", "max"], map(float, q)))
