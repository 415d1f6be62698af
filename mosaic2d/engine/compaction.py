"""Compaction: one tile more, overlap allowed, the overlap then driven back to zero.

Tiles of fixed size cannot grow into the room a layout leaves; the only way
to cover more is to fit more of them. This stage follows the idea of the
overlap minimisation of Egeblad et al. 2007 and of sparrow (Gardeyn, Vanden
Berghe, Wauters 2025): ask for one tile more than fits, let tiles overlap,
and remove the overlap by moving tiles:

1. the new tile goes into the largest hole (:func:`holes`: the free point
   farthest from every tile and from the domain's edge), at the hole, shape
   and angle of least overlap among the few largest holes;
2. projection bursts (:meth:`ChartTiles.project`): every overlapping pair
   is pushed apart across its overlap, all tiles at once, with a turn from
   the torque of the pushes, so the room of many small gaps moves to where
   the new tile needs it;
3. where the pushes jam, a pass of guided local search
   (:meth:`ChartTiles.separate`, after Egeblad et al. and sparrow): each
   colliding tile moves to its best sampled pose under weights that grow
   for pairs that stay in collision; then projection again;
4. the result is kept only when the domain's exact check
   (:meth:`Domain.conflicts`, through :meth:`Engine.colliding`, with its gap)
   finds no overlap and no tile outside; else the layout before the
   insertion stays, and the hole is not tried again until all others were.

This repeats until the time budget (or a cap on tries) is spent. Everything
happens in the domain's local 2D charts (:meth:`Domain.charts`): each tile's
outline in the chart, the chart's region for containment, and
:meth:`Domain.from_charts` to map moved tiles back, so the plane and masks
share it; on a surface chart it runs, and the exact 3D check keeps the
result valid, but it has not been shown to gain there.

Overlap is exact geometry (shapely), not sparrow's pole-based proxy: the
search weighs a pair by the square root of its intersection area (a length,
like a penetration depth, whose slope does not vanish as the overlap closes)
and a tile's protrusion by the square root of its area outside the region;
the projection pushes by the depth of the overlap's minimum rotated
rectangle (:func:`_across`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import shapely
from scipy.spatial import cKDTree

from ..invariants import AREA_TOLERANCE, grown_rings
from .placement import TileState

#: Growth of a colliding pair's weight after every pass of the local search (guided local search).
WEIGHT_GROWTH = 1.3
#: Weight of a pair that stopped colliding decays toward 1 by this factor per pass.
WEIGHT_DECAY = 0.95
#: Candidate poses of a tile per move: Gaussian around its pose, along its push direction, anywhere nearby.
LOCAL_SAMPLES, PUSH_STEPS, WIDE_SAMPLES = 16, (0.02, 0.05, 0.1, 0.2, 0.35), 4
# The projection constants were tuned on the square with convex tiles (seed 1, the layout before compaction,
# 30 s under load 6-9): overshoot 0.1 / rotation share 0.5 / 60 steps inserted 13 tiles, 0.3 / 1.0 / 150 23,
# 0.5 / 1.5 / 150 25, 0.8 / 2.0 / 150 22.
#: A projection step moves a pair this much further apart than its overlap's depth (a fraction of it) ...
PUSH_OVERSHOOT = 0.5
#: ... and this many tile sizes more (so pairs end apart, not touching).
PUSH_MARGIN = 1e-3
#: A projection step also turns each tile by this share of the torque of its pushes over its radius squared.
ROT_SHARE = 1.5
#: Largest projection burst between two passes of the guided local search.
PROJECTION_STEPS = 150
#: A tile not covered by the chart region costs at least this many tile sizes (:meth:`ChartTiles.protrusion`).
SLACK = 1e-6
#: Coordinate-descent refinement of the best candidate: first step (in tile sizes) and halvings.
REFINE_STEP, REFINE_HALVINGS = 0.04, 4


@dataclass
class ChartTiles:
    """The tiles of one chart in its coordinates, their overlaps and the search's weights.

    ``local[i]`` is tile ``i``'s outline about its centre at rotation 0
    (scaled, in the chart's frame), ``centers``/``turn`` its chart position and
    rotation since the start; ``movable`` marks the chart's own tiles (a
    neighbour from another chart is an obstacle).
    """

    local: list
    centers: np.ndarray
    turn: np.ndarray
    movable: np.ndarray
    region: object
    size: float
    radius: np.ndarray = field(init=False)
    polygons: np.ndarray = field(init=False)
    pairs: dict = field(default_factory=dict)
    weights: dict = field(default_factory=dict)
    outside: np.ndarray = field(init=False)
    out_weight: np.ndarray = field(init=False)

    def __post_init__(self):
        self.radius = np.array([float(np.hypot(*v.T).max()) for v in self.local])
        self.polygons = np.empty(len(self.local), dtype=object)
        self.rebuild(np.arange(len(self.local)))
        self.out_weight = np.ones(len(self.local))
        shapely.prepare(self.region)
        self.recount()

    @property
    def tolerance(self) -> float:
        """Overlap depth below which a pair counts as touching: stricter than the exact check's area tolerance."""
        return float(np.sqrt(0.1 * AREA_TOLERANCE) * self.size)

    def rebuild(self, index: np.ndarray) -> None:
        """Outlines of tiles ``index`` at their current poses, all in one vectorised build (prepared)."""
        if not len(index):
            return
        rings = [self.local[i] for i in index]
        counts = np.array([len(r) for r in rings])
        owner = np.repeat(np.arange(len(index)), counts)
        v = np.vstack(rings)
        c, s = np.cos(self.turn[index])[owner], np.sin(self.turn[index])[owner]
        xy = np.c_[c * v[:, 0] - s * v[:, 1], s * v[:, 0] + c * v[:, 1]] + self.centers[index][owner]
        first = np.cumsum(counts) - counts
        closed = np.insert(xy, np.cumsum(counts), xy[first], axis=0)
        polys = shapely.polygons(shapely.linearrings(closed, indices=np.repeat(np.arange(len(index)), counts + 1)))
        shapely.prepare(polys)
        self.polygons[index] = polys

    def candidates(self, i: int, centers: np.ndarray, turns: np.ndarray) -> np.ndarray:
        """Tile ``i``'s outlines at poses ``(centers (k, 2), turns (k,))``."""
        return posed(self.local[i], centers, turns)

    def overlaps(self, i: int, polys: np.ndarray, centers: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Per candidate outline of tile ``i``: the pair overlaps (sqrt of area) with every near tile, and outside.

        Returns ``(near (m,), pair (k, m), outside (k,))``.
        """
        reach = self.radius[i] + self.radius
        d = np.hypot(*(self.centers[None, :, :] - centers[:, None, :]).transpose(2, 0, 1))
        near = np.flatnonzero((d < reach[None, :]).any(axis=0))
        near = near[near != i]
        pair = np.zeros((len(polys), len(near)))
        if len(near):
            a, b = np.nonzero(d[:, near] < reach[near][None, :])
            hit = shapely.intersects(self.polygons[near[b]], polys[a])  # the tiles are prepared: a cheap filter
            a, b = a[hit], b[hit]
            area = shapely.area(shapely.intersection(polys[a], self.polygons[near[b]]))
            pair[a, b] = np.sqrt(np.maximum(area, 0.0))
        return near, pair, self.protrusion(polys)

    def protrusion(self, polys: np.ndarray) -> np.ndarray:
        """Square root of each outline's area outside the region, plus :data:`SLACK` tile sizes if not covered.

        The exact check wants every tile covered by the domain; the slack
        keeps a tile that is out by a rounding error costly until it is in.
        """
        outside = np.zeros(len(polys))
        out = ~shapely.covers(self.region, polys)
        if out.any():
            spill = shapely.area(polys[out]) - shapely.area(shapely.intersection(polys[out], self.region))
            outside[out] = np.sqrt(np.maximum(spill, 0.0)) + SLACK * self.size
        return outside

    def cost(self, i: int, near: np.ndarray, pair: np.ndarray, outside: np.ndarray) -> np.ndarray:
        """Weighted overlap of tile ``i``'s candidates (the guided local search's objective)."""
        w = np.array([self.weights.get(_key(i, j), 1.0) for j in near])
        return pair @ w + self.out_weight[i] * outside

    def update(self, i: int) -> None:
        """Recompute tile ``i``'s overlaps at its current pose."""
        near, pair, outside = self.overlaps(i, self.polygons[i:i + 1], self.centers[i:i + 1])
        for j in list(self.partners(i)):
            self.pairs.pop(_key(i, j), None)
        for j, v in zip(near, pair[0]):
            if v > self.tolerance:
                self.pairs[_key(i, j)] = v
        self.outside[i] = outside[0]

    def partners(self, i: int):
        return [b if a == i else a for a, b in self.pairs if i in (a, b)]

    def colliding(self) -> np.ndarray:
        """Movable tiles with any overlap or protrusion."""
        bad = self.outside > 0
        for a, b in self.pairs:
            bad[a] = bad[b] = True
        return np.flatnonzero(bad & self.movable)

    def total(self) -> float:
        """Unweighted overlap of the chart: what the search must bring to zero."""
        return float(sum(self.pairs.values()) + self.outside.sum())

    def reweigh(self) -> None:
        """Guided local search: weights of colliding pairs (and protrusions) grow, the others decay."""
        for key in list(self.weights):
            if key not in self.pairs:
                self.weights[key] = 1.0 + WEIGHT_DECAY * (self.weights[key] - 1.0)
                if self.weights[key] < 1.01:
                    del self.weights[key]
        for key in self.pairs:
            self.weights[key] = self.weights.get(key, 1.0) * WEIGHT_GROWTH
        self.out_weight = np.where(self.outside > 0, self.out_weight * WEIGHT_GROWTH,
                                   1.0 + WEIGHT_DECAY * (self.out_weight - 1.0))

    def move(self, i: int, rng: np.random.Generator, reach: float) -> bool:
        """Tile ``i`` to its best sampled pose, refined by coordinate descent; whether it moved."""
        near, pair, outside = self.overlaps(i, self.polygons[i:i + 1], self.centers[i:i + 1])
        now = float(self.cost(i, near, pair, outside)[0])
        if now <= 0.0:
            return False
        c0, t0 = self.centers[i], self.turn[i]
        push = self.push(i)
        centers = np.vstack([c0 + rng.normal(0.0, reach * self.size, (LOCAL_SAMPLES, 2)),
                             c0 + np.outer(PUSH_STEPS, push) * self.size,
                             c0 + rng.uniform(-2, 2, (WIDE_SAMPLES, 2)) * self.size])
        turns = np.concatenate([t0 + rng.normal(0.0, 0.3, LOCAL_SAMPLES), np.full(len(PUSH_STEPS), t0),
                                rng.uniform(-np.pi, np.pi, WIDE_SAMPLES)])
        cost = self._cost_at(i, centers, turns)
        k = int(np.argmin(cost))
        best_c, best_t, best = centers[k], turns[k], float(cost[k])
        step = REFINE_STEP * self.size
        for _ in range(REFINE_HALVINGS):
            d = step * np.array([[1, 0], [-1, 0], [0, 1], [0, -1], [0, 0], [0, 0]])
            turn = best_t + np.array([0, 0, 0, 0, 1, -1]) * step / max(self.radius[i], 1e-12)
            cost = self._cost_at(i, best_c + d, turn)
            k = int(np.argmin(cost))
            if cost[k] < best:
                best_c, best_t, best = best_c + d[k], turn[k], float(cost[k])
            else:
                step *= 0.5
        if best >= now:
            return False
        self.centers[i], self.turn[i] = best_c, best_t
        self.rebuild(np.array([i]))
        self.update(i)
        for j in np.flatnonzero(np.hypot(*(self.centers - best_c).T) < self.radius[i] + self.radius):
            if j != i and self.movable[j]:
                self.update(j)
        return True

    def _cost_at(self, i: int, centers: np.ndarray, turns: np.ndarray) -> np.ndarray:
        polys = self.candidates(i, centers, turns)
        return self.cost(i, *self.overlaps(i, polys, centers))

    def push(self, i: int) -> np.ndarray:
        """Unit direction away from tile ``i``'s overlaps (from their centroids toward its centre), weighted."""
        u = np.zeros(2)
        for j in self.partners(i):
            x = shapely.intersection(self.polygons[i], self.polygons[j])
            if not x.is_empty:
                c = np.asarray(shapely.get_coordinates(shapely.centroid(x)))[0]
                u += self.weights.get(_key(i, j), 1.0) * self.pairs[_key(i, j)] * (self.centers[i] - c)
        if self.outside[i] > 0:
            inside = shapely.intersection(self.polygons[i], self.region)
            if not inside.is_empty:
                u += self.out_weight[i] * self.outside[i] * (np.asarray(
                    shapely.get_coordinates(shapely.centroid(inside)))[0] - self.centers[i])
        n = float(np.hypot(*u))
        return u / n if n > 0 else u

    def project(self, steps: int, deadline: float, stall: int = 12) -> bool:
        """Push every overlapping pair apart at once, ``steps`` times; whether no movable tile collides.

        Each overlap (of two tiles, or of a tile and the outside) is a thin
        region whose minimum rotated rectangle gives its depth and the
        direction across it: the two tiles move half that depth apart along
        it (a tile against an obstacle or the edge moves all of it), all
        tiles at once (a Jacobi step of position-based overlap removal), so
        the room of many small gaps moves where the new tile needs it. Stops
        when ``stall`` steps in a row do not reduce the total overlap by 2%.
        """
        best, stale = np.inf, 0
        active = np.flatnonzero(self.movable)
        for _ in range(steps):
            if time.perf_counter() > deadline:
                break
            shift, spin, total = self._pushes(active)
            if total <= 0:
                break
            if total < 0.98 * best:
                best, stale = total, 0
            else:
                stale += 1
                if stale >= stall:
                    break
            step = np.hypot(*shift.T)
            shift *= np.minimum(1.0, 0.25 * self.size / np.maximum(step, 1e-12))[:, None]
            moved = active = np.flatnonzero(step > 0)
            self.centers[moved] += shift[moved] * (1.0 + PUSH_OVERSHOOT)
            self.turn[moved] += np.clip(spin[moved], -0.1, 0.1)
            self.rebuild(moved)
        self.recount()
        return not len(self.colliding())

    def _pushes(self, active: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
        """Every tile's push out of the overlaps of the ``active`` tiles (those that moved), ``(m, 2)``; its
        turn, ``(m,)``; and their total overlap area."""
        polys = self.polygons
        a, b = shapely.STRtree(polys).query(polys[active], predicate="intersects")
        a = active[a]
        a, b = np.minimum(a, b), np.maximum(a, b)
        keep = (a < b) & (self.movable[a] | self.movable[b])
        a, b = np.unique(np.c_[a[keep], b[keep]], axis=0).reshape(-1, 2).T
        x = shapely.intersection(polys[a], polys[b])
        area = shapely.area(x)
        keep = area > self.tolerance ** 2
        a, b, x, area = a[keep], b[keep], x[keep], area[keep]
        out = active[self.movable[active] & ~shapely.covers(self.region, polys[active])]
        y = shapely.difference(polys[out], self.region)
        n, depth = _across(np.concatenate([x, y]))
        k = len(a)
        mid = shapely.centroid(np.concatenate([x, y]))
        centre = np.concatenate([self.centers[a], self.centers[out]])  # where empty (out by a rounding error)
        full = ~shapely.is_empty(mid)
        centre[full] = shapely.get_coordinates(mid[full])
        share_a = np.where(self.movable[b], 0.5, 1.0) * self.movable[a]
        share_b = np.where(self.movable[a], 0.5, 1.0) * self.movable[b]
        side = np.sign(np.einsum("ij,ij->i", self.centers[a] - centre[:k], n[:k]) + 1e-12)
        push = (side * (depth[:k] + PUSH_MARGIN * self.size))[:, None] * n[:k]
        side = np.sign(np.einsum("ij,ij->i", self.centers[out] - centre[k:], n[k:]) + 1e-12)
        inward = (side * (depth[k:] + PUSH_MARGIN * self.size))[:, None] * n[k:]
        who = np.concatenate([a, b, out])
        force = np.vstack([share_a[:, None] * push, -share_b[:, None] * push, inward])
        arm = np.vstack([centre[:k], centre[:k], centre[k:]]) - self.centers[who]
        shift = np.zeros_like(self.centers)
        np.add.at(shift, who, force)
        spin = np.zeros(len(self.centers))
        np.add.at(spin, who, (arm[:, 0] * force[:, 1] - arm[:, 1] * force[:, 0]) / self.radius[who] ** 2)
        return shift, ROT_SHARE * spin, float(area.sum() + shapely.area(y).sum())

    def recount(self) -> None:
        """Recompute every overlap of the movable tiles (after a move of many)."""
        polys = self.polygons
        a, b = shapely.STRtree(polys).query(polys, predicate="intersects")
        keep = (a < b) & (self.movable[a] | self.movable[b])
        a, b = a[keep], b[keep]
        depth = np.sqrt(np.maximum(shapely.area(shapely.intersection(polys[a], polys[b])), 0.0))
        self.pairs = {(int(i), int(j)): float(v) for i, j, v in zip(a, b, depth) if v > self.tolerance}
        self.outside = np.where(self.movable, self.protrusion(polys), 0.0)

    def separate(self, rng: np.random.Generator, deadline: float, passes: int, strikes: int) -> bool:
        """Projection bursts (:meth:`project`) and guided-local-search passes in turn, until no movable tile collides.

        A pass moves every colliding tile to its best sampled pose under the
        current weights (:meth:`move`), then raises the weights of the pairs
        still colliding (:meth:`reweigh`). False after ``passes`` passes, at
        the deadline, or after ``strikes`` passes in a row that do not reduce
        the overlap by 2%.
        """
        best, stale = np.inf, 0
        for k in range(passes):
            if self.project(PROJECTION_STEPS, deadline):
                return True
            if time.perf_counter() > deadline:
                return False
            reach = 0.25 * 0.85 ** min(k, 10)
            for i in rng.permutation(self.colliding()):
                self.move(int(i), rng, reach)
            self.reweigh()
            total = self.total()
            if total < 0.98 * best:
                best, stale = total, 0
            else:
                stale += 1
                if stale >= strikes:
                    return False
        return not len(self.colliding())


def posed(ring: np.ndarray, centers: np.ndarray, turns: np.ndarray) -> np.ndarray:
    """Polygons of outline ``ring (v, 2)`` turned by ``turns (k,)`` about the origin, moved to ``centers (k, 2)``.

    One vectorised build of all ``k`` polygons.
    """
    c, s = np.cos(turns), np.sin(turns)
    x = c[:, None] * ring[None, :, 0] - s[:, None] * ring[None, :, 1] + centers[:, :1]
    y = s[:, None] * ring[None, :, 0] + c[:, None] * ring[None, :, 1] + centers[:, 1:]
    return shapely.polygons(np.stack([x, y], axis=-1))


def _across(regions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit direction across each thin region (along the short side of its minimum rotated rectangle) and its depth."""
    if not len(regions):
        return np.zeros((0, 2)), np.zeros(0)
    rect = shapely.minimum_rotated_rectangle(regions)
    xy = np.zeros((len(regions), 3, 2))
    ok = (shapely.get_type_id(rect) == 3) & (shapely.get_num_coordinates(rect) == 5)  # else a segment or a point
    xy[ok] = shapely.get_coordinates(rect[ok]).reshape(-1, 5, 2)[:, :3]
    e1, e2 = xy[:, 1] - xy[:, 0], xy[:, 2] - xy[:, 1]
    l1, l2 = np.hypot(*e1.T), np.hypot(*e2.T)
    thin = np.where((l1 <= l2)[:, None], e1, e2)
    depth = np.minimum(l1, l2)
    n = thin / np.maximum(depth, 1e-300)[:, None]
    return n, depth


def _key(i: int, j: int) -> tuple[int, int]:
    return (int(i), int(j)) if i < j else (int(j), int(i))


def holes(region, polygons: np.ndarray, size: float, count: int = 8) -> tuple[np.ndarray, np.ndarray]:
    """The ``count`` largest holes: free points of ``region`` farthest from every tile and the region's edge.

    A grid of spacing ``size / 5`` over the region; each point's clearance is
    its distance to the nearest tile outline and to the region boundary (0
    inside a tile), estimated from outline samples for the whole grid and
    computed exactly for the best points; peaks are at least a tile ``size``
    apart.

    Returns ``(points (h, 2), clearance (h,))``, largest first.
    """
    minx, miny, maxx, maxy = region.bounds
    h = size / 5.0
    gx, gy = np.meshgrid(np.arange(minx + h / 2, maxx, h), np.arange(miny + h / 2, maxy, h))
    pts = np.c_[gx.ravel(), gy.ravel()]
    pts = pts[shapely.contains_xy(region, pts[:, 0], pts[:, 1])]
    if not len(pts) or not len(polygons):
        return pts[:0], np.zeros(0)
    tree = shapely.STRtree(polygons)
    inside = np.zeros(len(pts), dtype=bool)
    inside[tree.query(shapely.points(pts), predicate="within")[0]] = True
    pts = pts[~inside]
    if not len(pts):
        return pts, np.zeros(0)
    edges = shapely.segmentize(shapely.boundary(np.append(polygons, region)), h)
    estimate = cKDTree(shapely.get_coordinates(edges)).query(pts)[0]
    best = np.argsort(-estimate, kind="stable")[:max(40 * count, 200)]
    pts = pts[best]
    geoms = shapely.points(pts)
    _, dist = tree.query_nearest(geoms, return_distance=True, all_matches=False)
    clear = np.minimum(dist, shapely.distance(shapely.boundary(region), geoms))
    order = np.argsort(-clear, kind="stable")
    picks = []
    for k in order:
        if clear[k] <= 0 or len(picks) >= count:
            break
        if all(np.hypot(*(pts[k] - pts[p])) >= size for p in picks):
            picks.append(k)
    return pts[picks], clear[picks]


@dataclass
class CompactionStats:
    """What :func:`compact` did: insertions tried, kept, and rejected by the final exact check; seconds spent."""

    attempts: int = 0
    inserted: int = 0
    rejected: int = 0
    seconds: float = 0.0

    def to_json(self) -> dict:
        return {"attempts": self.attempts, "inserted": self.inserted, "rejected_by_check": self.rejected,
                "seconds": self.seconds}


def compact(engine, state: TileState, scales: np.ndarray, left: np.ndarray, rng: np.random.Generator,
            seconds: float, *, tries: int | None = None, holes_tried: int = 4, shapes: int = 24, angles: int = 8,
            passes: int = 200, strikes: int = 30) -> tuple[TileState, CompactionStats]:
    """Insert tiles one at a time and separate the overlaps they make, within ``seconds``.

    Parameters
    ----------
    engine : Engine
        Its domain, tile set and exact check (:meth:`Engine.colliding`, with its gap).
    state : TileState
        A valid layout (no overlap, inside the domain).
    scales : (k,) float
        The linear scale a new tile of each shape has (real tiles: its real size).
    left : (k,) int
        Tiles of each shape still in stock (-1: unlimited); updated in place.
    seconds : float
        Wall-clock budget; an insertion under way when it runs out is dropped.
        A time budget makes the result depend on the machine's speed (as
        sparrow's does); ``tries`` ...
    tries : int, optional
        ... caps the insertions tried instead: with a budget that this cap
        always meets first, the same seed gives the same result.
    holes_tried, shapes, angles : int
        A new tile tries the ``holes_tried`` largest holes, ``shapes`` in-stock
        shapes (seeded draw) at ``angles`` rotations each, and takes the pose of
        least overlap.
    passes, strikes : int
        At most ``passes`` passes of the local search per insertion, and it
        gives up after ``strikes`` passes that do not reduce the overlap by 2%.

    Returns
    -------
    state : TileState
        Valid, with ``stats.inserted`` more tiles.
    stats : CompactionStats
    """
    t0 = time.perf_counter()
    deadline = t0 + seconds
    stats = CompactionStats()
    tabu: list[np.ndarray] = []
    size = float(np.median(state.scales)) if len(state) else 1.0
    while time.perf_counter() < deadline and (left != 0).any() and (tries is None or stats.attempts < tries):
        charts = engine.domain.charts(state.centers, state.angles, 0.5 * size)
        found = _next_holes(engine, state, charts, size, tabu, holes_tried)
        if found is None:
            if not tabu:
                break
            tabu.clear()
            continue
        chart, points = found
        stats.attempts += 1
        tiles = _chart_tiles(engine, state, chart, size)
        shape, point = _insert(tiles, engine, scales, left, points, rng, shapes, angles)
        ok = tiles.separate(rng, deadline, passes, strikes)
        candidate = _mapped_back(engine, state, chart, tiles, shape, scales[shape]) if ok else None
        if candidate is not None and engine.colliding(candidate).any():
            stats.rejected += 1
            candidate = None
        if candidate is None:
            tabu.append(point)
            continue
        state = candidate
        stats.inserted += 1
        if left[shape] > 0:
            left[shape] -= 1
    stats.seconds = time.perf_counter() - t0
    return state, stats


def _next_holes(engine, state: TileState, charts, size: float, tabu: list, count: int):
    """The chart with the largest hole not tried in vain, and its ``count`` largest such holes."""
    best = None
    for chart in charts:
        c2, frames = chart.to_chart(state.centers[chart.support], state.angles[chart.support])
        local = _outlines(engine, state, chart.support, frames)
        pts, clear = holes(chart.region, np.array([shapely.Polygon(v + c) for v, c in zip(local, c2)]), size,
                           count + len(tabu))
        fresh = [k for k, p in enumerate(pts) if all(np.hypot(*(p - t)) >= 0.5 * size for t in tabu)][:count]
        if fresh and (best is None or clear[fresh[0]] > best[2]):
            best = (chart, pts[fresh], clear[fresh[0]])
    return None if best is None else best[:2]


def _outlines(engine, state: TileState, index: np.ndarray, frames: np.ndarray) -> list:
    """Outlines of tiles ``index`` about their centres in a chart (``frames``), grown by half the gap."""
    meta = engine._meta[state.shape[index]]
    if engine.params.min_gap > 0:
        rings = grown_rings(meta, 0.5 * engine.params.min_gap / state.scales[index])
    else:
        rings = [engine.tiles[k].vertices for k in state.shape[index]]
    return [s * np.asarray(r) @ f.T for r, s, f in zip(rings, state.scales[index], frames)]


def _chart_tiles(engine, state: TileState, chart, size: float) -> ChartTiles:
    """The chart's support tiles in its coordinates, its own tiles movable."""
    c2, frames = chart.to_chart(state.centers[chart.support], state.angles[chart.support])
    local = _outlines(engine, state, chart.support, frames)
    movable = np.isin(chart.support, chart.tiles)
    return ChartTiles(local, np.asarray(c2, dtype=np.float64).copy(), np.zeros(len(local)), movable, chart.region, size)


def _insert(tiles: ChartTiles, engine, scales, left, points, rng, shapes, angles) -> tuple[int, np.ndarray]:
    """Add the new tile to ``tiles``: at the hole, in-stock shape and angle of least overlap.

    Every one of ``points (h, 2)`` tries up to ``shapes`` in-stock shapes (a
    seeded draw) at ``angles`` rotations, in one vectorised evaluation.
    Returns the shape and the hole taken.
    """
    stock = np.flatnonzero(left != 0)
    pick = rng.choice(stock, size=min(shapes, len(stock)), replace=False)
    turns = rng.uniform(0, 2 * np.pi) + np.arange(angles) * 2 * np.pi / angles
    rings = [_new_ring(engine, int(k), float(scales[k])) for k in pick]
    centers = np.repeat(points, angles, axis=0)
    polys = np.concatenate([posed(r, centers, np.tile(turns, len(points))) for r in rings])
    reach = max(float(np.hypot(*r.T).max()) for r in rings) + tiles.radius
    d = np.hypot(*(tiles.centers[None, :, :] - points[:, None, :]).transpose(2, 0, 1))  # (h, m)
    a, b = np.nonzero(np.tile(np.repeat(d < reach[None, :], angles, axis=0), (len(rings), 1)))
    cost = np.zeros(len(polys))
    np.add.at(cost, a, np.sqrt(np.maximum(shapely.area(shapely.intersection(polys[a], tiles.polygons[b])), 0.0)))
    k = int(np.argmin(cost + tiles.protrusion(polys)))
    shape, ring = int(pick[k // len(centers)]), rings[k // len(centers)]
    point, turn = centers[k % len(centers)], float(turns[k % angles])
    tiles.local.append(ring)
    tiles.radius = np.append(tiles.radius, float(np.hypot(*ring.T).max()))
    tiles.centers = np.vstack([tiles.centers, point])
    tiles.turn = np.append(tiles.turn, turn)
    tiles.movable = np.append(tiles.movable, True)
    tiles.polygons = np.append(tiles.polygons, None)
    tiles.rebuild(np.array([len(tiles.local) - 1]))
    tiles.outside = np.append(tiles.outside, 0.0)
    tiles.out_weight = np.append(tiles.out_weight, 1.0)
    new = len(tiles.local) - 1
    tiles.update(new)
    for j in tiles.partners(new):
        if tiles.movable[j]:
            tiles.update(j)
    return shape, point


def _new_ring(engine, shape: int, scale: float) -> np.ndarray:
    """A new tile's outline about its centre at rotation 0, at ``scale``, grown by half the gap."""
    if engine.params.min_gap > 0:
        ring = grown_rings(engine._meta[[shape]], np.array([0.5 * engine.params.min_gap / scale]))[0]
    else:
        ring = engine.tiles[shape].vertices
    return scale * np.asarray(ring)


def _mapped_back(engine, state: TileState, chart, tiles: ChartTiles, shape: int, scale: float):
    """The layout with the chart's moved tiles and the new tile mapped back to the domain (``from_charts``)."""
    own = np.flatnonzero(tiles.movable[:-1])
    index = chart.support[own]
    c2, frames = chart.to_chart(state.centers[index], state.angles[index])
    a2 = np.arctan2(frames[:, 1, 0], frames[:, 0, 0]) + tiles.turn[own]
    centers2d = np.vstack([tiles.centers[own], tiles.centers[-1:]])
    angles2d = np.append(a2, tiles.turn[-1])
    (centers, angles), = engine.domain.from_charts([chart], [centers2d], [angles2d])
    new_centers = np.vstack([state.centers, centers[-1:]])
    new_angles = np.append(state.angles, angles[-1])
    new_centers[index], new_angles[index] = centers[:-1], angles[:-1]
    return TileState(np.append(state.shape, shape), new_centers, new_angles, np.append(state.scales, scale))
