"""Tile combination optimisation (Hu et al. 2016, section 6, Algorithm 3).

Three moves on a layout, each returning a new :class:`TileState` whose
changed tiles are placed small (the relaxation that follows grows them):

- :func:`permute`: tile permutation (Algorithm 3.1, section 6.1), the best
  assignment of tiles to the hole regions of a set of pairwise non-adjacent
  tiles, by the Hungarian method;
- :func:`replace`: tile replacement (Algorithm 3.2, section 6.2) of the
  tiles that fill their hole region worst by the best-matching meta object;
- :func:`fill_holes`: hole filling (Algorithm 3.3, section 6.2), a new
  best-matching tile in every uncovered hole larger than a fraction of the
  mean tile area.

All work in the engine's charts, so they apply unchanged on any domain.
"""

from __future__ import annotations

import numpy as np
import shapely
from numba import njit
from scipy.optimize import linear_sum_assignment

from .containment import largest_inside
from .placement import TileState


def colour_classes(pairs: np.ndarray, n: int) -> list[np.ndarray]:
    """Split ``0..n-1`` into classes with no two members adjacent (greedy colouring).

    Nodes are coloured in order of decreasing degree (ties by index), each
    with the smallest colour none of its neighbours has (Welsh-Powell).
    """
    if n == 0:
        return []
    pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    colour = _greedy_colour(np.r_[pairs[:, 0], pairs[:, 1]], np.r_[pairs[:, 1], pairs[:, 0]], n)
    return [np.flatnonzero(colour == c) for c in range(colour.max() + 1)]


@njit(cache=True)
def _greedy_colour(src, dst, n):
    order = np.argsort(src, kind="mergesort")
    src, dst = src[order], dst[order]
    start = np.searchsorted(src, np.arange(n + 1))
    degree = start[1:] - start[:-1]
    colour = np.full(n, -1, dtype=np.int64)
    used = np.full(n + 1, -1, dtype=np.int64)  # used[c] == v: colour c taken by a neighbour of v
    for v in np.argsort(-degree, kind="mergesort"):
        for e in range(start[v], start[v + 1]):
            c = colour[dst[e]]
            if c >= 0:
                used[c] = v
        c = 0
        while used[c] == v:
            c += 1
        colour[v] = c
    return colour


def _anchor(region) -> np.ndarray:
    """Centroid of a region, or a point inside it where the centroid is not."""
    c = region.centroid
    if not region.contains(c):
        c = shapely.point_on_surface(region)
    return np.array([c.x, c.y])


def _place(engine, state: TileState, changes: dict) -> TileState:
    """Apply ``{tile: (shape, center, angle, scale)}``; shrink changed tiles until none overlaps.

    A changed tile that still collides after 12 halvings keeps its old
    configuration; a kept change that collides with such a restored tile is
    undone too, until none collides, so the result is always a valid layout
    (the old one is).
    """
    if not changes:
        return state
    idx = np.array(sorted(changes))
    shape, centers, angles, scales = state.shape.copy(), state.centers.copy(), state.angles.copy(), state.scales.copy()
    for i in idx:
        shape[i], centers[i], angles[i], scales[i] = changes[i]
    new = TileState(shape, centers, angles, scales)
    changed = np.zeros(len(new), dtype=bool)
    changed[idx] = True
    for _ in range(12):
        bad = engine.colliding(new) & changed
        if not bad.any():
            return new
        new = new.with_(scales=np.where(bad, 0.5 * new.scales, new.scales))
    keep = changed
    while True:
        mixed = TileState(np.where(keep, new.shape, state.shape), np.where(keep[:, None], new.centers, state.centers),
                          np.where(keep, new.angles, state.angles), np.where(keep, new.scales, state.scales))
        bad = engine.colliding(mixed) & keep
        if not bad.any():
            return mixed
        keep = keep & ~bad


def _matched_poses(engine, matches: list, shrink: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Domain poses of meta objects matched to hole regions, all in one ``Domain.from_charts`` call.

    ``matches``: ``(part, region, shape_angle)`` per match, the region in
    its chart partition's coordinates. Returns centres ``(m, d)``, angles and
    scales ``(m,)``: each at its region's anchor, ``shrink`` times the
    region's size.
    """
    back = engine.domain.from_charts([part.chart for part, _, _ in matches], [_anchor(r)[None] for _, r, _ in matches],
                                     [np.array([a]) for _, _, a in matches])
    scales = shrink * np.sqrt(np.array([r.area for _, r, _ in matches]))
    return np.vstack([c for c, _ in back]), np.concatenate([a for _, a in back]), scales


def assign(matcher, regions, shapes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Best permutation of meta objects ``shapes`` over hole ``regions`` (Hungarian method).

    Each region is scored once against each distinct meta object among
    ``shapes`` (tiles of one meta object share a score).

    Returns
    -------
    cols : (k,) int
        Region ``r`` receives ``shapes[cols[r]]``; the total shape-matching
        score is minimal (section 6.1).
    angle : (k,) float
        The matched orientation of that meta object in region ``r``.
    """
    distinct, which = np.unique(shapes, return_inverse=True)
    score = np.empty((len(regions), len(distinct)))
    turn = np.empty_like(score)
    for r, region in enumerate(regions):
        score[r], turn[r] = matcher.scores(region, distinct)
    cost, angles = score[:, which], turn[:, which]
    rows, cols = linear_sum_assignment(cost)
    return cols[np.argsort(rows)], angles[rows, cols][np.argsort(rows)]


def spatial_blocks(points: np.ndarray, size: int) -> list[np.ndarray]:
    """Split ``(k, 2)`` points into groups of at most ``size`` neighbours (median splits, k-d tree style).

    Each split halves a group across the wider extent of its points;
    deterministic. ``size <= 0`` keeps one group.
    """
    groups, todo = [], [np.arange(len(points))]
    while todo:
        idx = todo.pop()
        if size <= 0 or len(idx) <= size:
            groups.append(idx)
            continue
        p = points[idx]
        axis = int(np.argmax(np.ptp(p, axis=0)))
        order = idx[np.argsort(p[:, axis], kind="stable")]
        half = len(order) // 2
        todo.extend([order[half:], order[:half]])
    return groups


def permute(engine, state: TileState, matcher, shrink: float = 0.5, block: int = 64) -> TileState:
    """Tile permutation (Algorithm 3.1): Hungarian assignment within non-adjacent subsets.

    For every colour class of the adjacency graph (tiles joined by a
    Delaunay edge are adjacent, section 6.1), the cost of putting tile ``t``'s
    meta object into tile ``r``'s hole region is their shape-matching score
    (section 6.3); the minimum-cost assignment is applied. The graph and its
    classes span every chart (:func:`tile_adjacency`): a shape-matching score
    is intrinsic to a region, so a tile's meta object may move to a region of
    another chart, where it is placed in that chart. On a surface the
    assignment thus chooses among as many tiles as in the plane, not among
    the few of one chart's class.

    Notes
    -----
    Simplification for scale: the paper assigns over a whole class; here a
    class is split into spatial blocks of at most ``block`` tiles
    (:func:`spatial_blocks`, on the tiles' domain positions), each assigned
    on its own, so a hole is scored only against tiles near it and the cost
    grows linearly with the tile count (``block=0``: one assignment per
    class, as in the paper).
    """
    parts = engine.partitions(state)
    chart_of = np.full(len(state), -1)
    region = np.full(len(state), None, dtype=object)
    for c, (part, regions) in enumerate(zip(parts, engine.hole_regions(parts))):
        chart_of[part.chart.tiles] = c
        region[part.chart.tiles] = regions[part.pos]
    usable = chart_of >= 0
    usable[usable] = ~shapely.is_empty(region[usable].astype(object))
    moves, matches = [], []
    for cls in colour_classes(tile_adjacency(parts), len(state)):
        cls = cls[usable[cls]]
        for group in spatial_blocks(state.centers[cls], block):
            tiles = cls[group]
            if len(tiles) < 2:
                continue
            shapes = state.shape[tiles]
            cols, angle = assign(matcher, region[tiles], shapes)
            for r, t in enumerate(cols):
                if shapes[t] != shapes[r]:
                    moves.append((int(tiles[r]), shapes[t]))
                    matches.append((parts[chart_of[tiles[r]]], region[tiles[r]], angle[r]))
    return _place(engine, state, _changes(engine, state, moves, matches, shrink))


def tile_adjacency(parts) -> np.ndarray:
    """Pairs of tiles joined by a Delaunay edge within one chart, over all charts, ``(m, 2)`` tile indices.

    The joint triangulation labels support tile ``k`` of a chart ``base + k``
    (:class:`~mosaic2d.engine.pipeline.ChartPartition`); an edge between two
    charts laid side by side is no adjacency and is dropped.
    """
    if not parts:
        return np.empty((0, 2), dtype=np.int64)
    tile_of = np.concatenate([p.chart.support for p in parts]).astype(np.int64)
    chart_of = np.repeat(np.arange(len(parts)), [len(p.chart.support) for p in parts])
    joint = parts[0].axis.adjacency()
    joint = joint[(joint < len(tile_of)).all(axis=1)]
    joint = joint[chart_of[joint[:, 0]] == chart_of[joint[:, 1]]]
    pairs = tile_of[joint]
    return pairs[pairs[:, 0] != pairs[:, 1]]


def replace(engine, state: TileState, matcher, fraction: float = 0.25, shrink: float = 0.5) -> TileState:
    """Tile replacement (Algorithm 3.2): the worst-fitting ``fraction`` of tiles get the best meta object.

    Tiles are ranked by the ratio of their area to their hole region's
    area (section 6.2); the lowest ``fraction`` are replaced by the
    best-matching meta object of the whole set, at its matched orientation
    (with ``EngineParams.diversity``, best by :class:`~mosaic2d.engine.diversity.ShapeBudget`'s cost).
    """
    moves, matches = [], []
    budget = engine.shape_budget(state)
    parts = engine.partitions(state)
    for part, regions in zip(parts, engine.hole_regions(parts)):
        regions = regions[part.pos]
        tiles = part.chart.tiles
        area = shapely.area(regions)
        ok = area > 0
        ratio = np.where(ok, state.scales[tiles] ** 2 / np.where(ok, area, 1.0), np.inf)
        worst = np.argsort(ratio, kind="stable")[:int(np.ceil(fraction * len(tiles)))]
        for k in worst[np.isfinite(ratio[worst])]:
            score, angle = matcher.scores(regions[k])
            best = budget.choose(score, area[k], current=int(state.shape[tiles[k]]))
            moves.append((int(tiles[k]), best))
            matches.append((part, regions[k], angle[best]))
    return _place(engine, state, _changes(engine, state, moves, matches, shrink))


def _changes(engine, state: TileState, moves: list, matches: list, shrink: float) -> dict:
    """``{tile: (shape, center, angle, scale)}`` of tiles ``moves`` ``(tile, new shape)`` put in their ``matches``.

    A changed tile is never larger than it was.
    """
    if not moves:
        return {}
    centers, angles, scales = _matched_poses(engine, matches, shrink)
    return {t: (shape, c, float(a), min(float(k), state.scales[t]))
            for (t, shape), c, a, k in zip(moves, centers, angles, scales)}


def uncovered_holes(region, tile_polygons, opening: float, min_area: float) -> list:
    """Uncovered holes: components of the vacant space larger than ``min_area``.

    The vacancy (``region`` minus the tiles) is opened morphologically by
    ``opening`` (erode, then dilate) so that the narrow grout channels
    between tiles split it into separate holes; each component keeps only
    what is actually vacant.

    Notes
    -----
    Section 6.2 extracts holes by the region growing of section 6.1; in
    vacant space every Delaunay edge ends on some tile, so the growth rule
    cannot separate holes there. The opening is our stand-in: it is exact
    geometry and separates holes at channels narrower than ``2 * opening``.
    """
    vacant = shapely.difference(region, shapely.union_all(tile_polygons))
    opened = shapely.buffer(shapely.buffer(vacant, -opening, join_style="mitre"), opening, join_style="mitre")
    holes = []
    for part in shapely.get_parts(shapely.intersection(opened, vacant)):
        if part.geom_type == "Polygon" and part.area > min_area:
            holes.append(part)
    return holes


def fill_holes(engine, state: TileState, matcher, min_area: float = 0.5, opening: float = 0.1) -> TileState:
    """Hole filling (Algorithm 3.3): a best-matching new tile in every large uncovered hole.

    Holes larger than ``min_area`` times the mean tile area (section 6.2:
    50%) get the meta object whose shape matches them best, placed as the
    largest copy inside the hole (extremal containment, section 5.4), at
    most at its desired size.
    """
    mean_area = float(np.mean(state.scales**2))  # meta objects have unit area
    budget = engine.shape_budget(state)
    found = []  # (chart, shape, scale, chart angle, chart centre) of every new tile
    for part in engine.partitions(state):
        chart_polys = engine.chart_polygons(part)
        holes = uncovered_holes(part.chart.region, chart_polys, opening * engine.base_size, min_area * mean_area)
        for hole in holes:
            score, angle = matcher.scores(hole)
            best = budget.choose(score, hole.area)
            start = _anchor(hole)
            try:
                s, a, c = largest_inside(engine.tiles[best].vertices, hole, start, float(angle[best]),
                                         samples=engine.params.samples)
            except ValueError:
                continue
            found.append((part.chart, best, s, a, c))
    if not found:
        return state
    back = engine.domain.from_charts([f[0] for f in found], [f[4][None] for f in found],
                                     [np.array([f[3]]) for f in found])
    shape, size = np.array([f[1] for f in found]), np.array([f[2] for f in found])
    centers, angles = np.vstack([c for c, _ in back]), np.concatenate([a for _, a in back])
    size = np.minimum(size, engine.desired(TileState(shape, centers, angles, size)))
    added = [(b, c, float(a), float(k)) for b, c, a, k in zip(shape, centers, angles, size)]
    k = len(state)
    grown = TileState(np.concatenate([state.shape, [a[0] for a in added]]),
                      np.vstack([state.centers, [a[1] for a in added]]),
                      np.concatenate([state.angles, [a[2] for a in added]]),
                      np.concatenate([state.scales, np.zeros(len(added))]))
    grown = _place(engine, grown, {k + j: a for j, a in enumerate(added)})
    return grown.take(grown.scales > 0)  # a new tile that found no room is not added
