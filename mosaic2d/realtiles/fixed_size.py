"""Real tiles: every tile at exactly its real size, from a finite stock (beyond Hu et al. 2016, section 8).

The paper scales every copy of a meta object to the desired size at its
position, which is "not applicable to generating mosaic patterns on real
physical objects with real tiles" (section 8). Here a meta object can have
a real size instead:

- **real size**: meta objects have unit area (:mod:`mosaic2d.tiles`); a
  shape's real linear scale is ``tile_size * size`` (``tile_size`` in domain
  units, ``size`` an optional per-shape factor from the inventory, default
  1), so its real area is ``(tile_size * size) ** 2``;
- **inventory** (optional): how many tiles of each shape there are; an
  inventory lists everything available, shapes it does not name are not used;
- **tolerance**: a tile's area must equal its shape's real area within a
  relative ``tolerance`` (0: exact up to floating-point rounding,
  :data:`FLOAT_TOLERANCE`).

The engine grows tiles toward their real size (it is their desired size,
Algorithm 2's barriers cap at it) from fewer tiles than would fill the
domain (:data:`DENSITY`), then `finish` makes the result exact: a tile
short of its size is replaced, at its centre, by a shape of at most its
real area that fits at full size, or dropped, never shrunk; hole filling
and a relaxation at full size then add tiles while coverage grows.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..engine import combinatorics, compaction
from ..engine.matching import ShapeMatcher
from ..engine.placement import TileState
from ..errors import InputError
from ..geometry import polygon_area
from ..io.layout_file import read_json
from ..tiles import TileSet

#: "Exact" size: relative area error allowed at ``tolerance = 0`` (floating-point rounding of the outlines).
FLOAT_TOLERANCE = 1e-9

#: Share of the domain the initial tiles would cover at their real size (room for them to grow; on the
#: 10 x 10 square with convex tiles, seed 1, 0.6 / 0.8 / 0.9 / 1.0 ended at 60 / 77 / 66 / 57% coverage).
DENSITY = 0.8


@dataclass(frozen=True)
class RealTiles:
    """Real sizes and stock of a tile set's meta objects.

    Attributes
    ----------
    names : tuple of str
        The tile set's shape names, in its order.
    scales : (k,) float
        Linear scale of each meta object at its real size (real area ``scales ** 2``).
    stock : (k,) int
        Tiles available per shape; -1 where unlimited.
    tolerance : float
        Allowed relative area error of a tile (:data:`FLOAT_TOLERANCE` at least).
    compact : float
        Wall-clock seconds of the compaction that ends `finish`
        (:func:`mosaic2d.engine.compaction.compact`: a tile more at a time,
        overlaps separated by guided local search); 0 skips it.
    compact_tries : int, optional
        At most this many insertions tried by the compaction (a reproducible budget).
    """

    names: tuple[str, ...]
    scales: np.ndarray
    stock: np.ndarray
    tolerance: float = 0.0
    compact: float = 0.0
    compact_tries: int | None = None

    @property
    def areas(self) -> np.ndarray:
        return self.scales**2

    @property
    def allowed(self) -> float:
        """The relative area error a tile may have: ``max(tolerance, FLOAT_TOLERANCE)``."""
        return max(self.tolerance, FLOAT_TOLERANCE)

    def count(self, domain_area: float, n: int | None = None) -> int:
        """Initial tile count: ``n``, else :data:`DENSITY` of the domain over the mean real area of the
        available shapes, and never more than the stock."""
        available = self.stock != 0
        if n is None:
            n = max(1, int(round(DENSITY * domain_area / float(self.areas[available].mean()))))
        if (self.stock[available] >= 0).all():
            n = min(n, int(self.stock[available].sum()))
        return int(n)

    def take(self, keep) -> "RealTiles":
        """The sizes and stock of the shapes ``keep`` (bool mask or indices), in order."""
        return RealTiles(tuple(np.asarray(self.names, dtype=object)[keep]), self.scales[keep], self.stock[keep],
                         self.tolerance, self.compact, self.compact_tries)

    def prepare(self, tiles: TileSet, area: float, n: int | None) -> tuple[TileSet, RealTiles, int]:
        """Only the shapes in stock take part; ``n`` defaults to :meth:`count` (the engine's size hook)."""
        keep = self.stock != 0
        real = self.take(keep)
        return TileSet(tiles.name, tuple(t for t, k in zip(tiles, keep) if k)), real, real.count(area, n)

    def desired(self, shape: np.ndarray) -> np.ndarray:
        """Every tile's real linear scale (the engine's size hook)."""
        return self.scales[shape]

    def finish(self, engine, state: TileState, rng: np.random.Generator) -> tuple[TileState, dict]:
        """:func:`finish`, the engine's size hook."""
        return finish(engine, state, self, rng)

    def to_json(self) -> dict:
        """What a layout records (``params["fixed_size"]``) for `size_problems` to check."""
        return {"tolerance": self.tolerance,
                "real_area": {name: float(a) for name, a, s in zip(self.names, self.areas, self.stock) if s != 0},
                "inventory": {name: int(s) for name, s in zip(self.names, self.stock) if s >= 0}}


def real_tiles(tiles: TileSet, tile_size: float = 1.0, inventory: dict | None = None, tolerance: float = 0.0,
               compact: float = 0.0, compact_tries: int | None = None) -> RealTiles:
    """:class:`RealTiles` of a tile set: ``tile_size`` times the inventory's per-shape sizes.

    Parameters
    ----------
    tiles : TileSet
    tile_size : float
        Linear size of a unit-size shape in domain units (its real area is ``tile_size ** 2``).
    inventory : dict, optional
        Shape name -> ``count`` (int), or -> ``{"count": int, "size": float}`` (either key optional;
        no count: unlimited); see `parse_inventory`. Default: every shape, unlimited, size 1.
    tolerance : float
        Relative area tolerance.
    compact : float
        Seconds of compaction at the end (0: none).
    compact_tries : int, optional
        Cap on the compaction's insertion tries.

    Raises
    ------
    InputError
        On a negative or non-finite ``compact``, or a negative ``compact_tries``.
    """
    if not 0 <= compact < np.inf:
        raise InputError(f"compaction seconds must be a non-negative number, got {compact}", "--compact")
    if compact_tries is not None and compact_tries < 0:
        raise InputError(f"compaction tries must be a non-negative count, got {compact_tries}", "--compact-tries")
    k = len(tiles)
    size, stock = (np.ones(k), np.full(k, -1)) if inventory is None else parse_inventory(inventory, tiles)
    return RealTiles(tuple(tiles.names), float(tile_size) * size, stock, float(tolerance), float(compact),
                     None if compact_tries is None else int(compact_tries))


def parse_inventory(doc, tiles: TileSet, source: str = "--inventory") -> tuple[np.ndarray, np.ndarray]:
    """Per-shape sizes ``(k,)`` and stock ``(k,)`` (0 for shapes not listed) from an inventory document.

    Raises
    ------
    InputError
        On a document that is not an object of shape names, an unknown
        name, a count that is not a non-negative integer, a size that is
        not a positive number, or an inventory with no tile at all.
    """
    if not isinstance(doc, dict) or not doc:
        raise InputError("an inventory is a JSON object: shape name -> count, or -> {\"count\": n, \"size\": s}",
                         source)
    names = {name: k for k, name in enumerate(tiles.names)}
    size, stock = np.ones(len(tiles)), np.zeros(len(tiles), dtype=np.int64)
    for name, entry in doc.items():
        if name not in names:
            shown = ", ".join(tiles.names[:5]) + (", ..." if len(tiles) > 5 else "")
            raise InputError(f"unknown shape {name!r} (the tile set {tiles.name!r} has: {shown})", source)
        entry = {"count": entry} if not isinstance(entry, dict) else entry
        extra = set(entry) - {"count", "size"}
        if extra:
            raise InputError(f"shape {name!r}: unknown field {sorted(extra)[0]!r} (use count, size)", source)
        count, factor = entry.get("count", -1), entry.get("size", 1.0)
        if isinstance(count, bool) or not isinstance(count, int) or (count < 0 and "count" in entry):
            raise InputError(f"shape {name!r}: count must be a non-negative integer, got {count!r}", source)
        if isinstance(factor, bool) or not isinstance(factor, (int, float)) or not np.isfinite(factor) or factor <= 0:
            raise InputError(f"shape {name!r}: size must be a positive number, got {factor!r}", source)
        size[names[name]], stock[names[name]] = float(factor), count
    if not (stock != 0).any():
        raise InputError("the inventory has no tiles (every count is 0)", source)
    return size, stock


def read_inventory(path, tiles: TileSet) -> dict:
    """The inventory JSON in ``path``, checked against ``tiles`` (:class:`InputError` naming the file)."""
    doc = read_json(path)
    parse_inventory(doc, tiles, str(path))
    return doc


def enforce(engine, state: TileState, real: RealTiles, rng: np.random.Generator, *, shapes: int = 6,
            angles: int = 8) -> tuple[TileState, dict]:
    """Every tile at its real size and within stock: the others replaced by a shape that fits, or dropped.

    A tile within tolerance of its real size is set to exactly it (kept as
    it is if that would collide); tiles beyond their shape's stock, and
    tiles short of their size, try at their centre the ``shapes`` largest
    in-stock shapes of at most their real area (ties in a seeded random
    order) at full size, each at ``angles`` rotations (their own first);
    all short tiles try at once, a try that collides is not taken, and
    whatever finds no fit is dropped.

    Returns
    -------
    state : TileState
        Only full-size tiles.
    counts : dict
        ``replaced`` and ``dropped`` tiles.
    """
    target = real.scales[state.shape]
    full = state.scales >= target * np.sqrt(1.0 - real.allowed)
    snapped = state.with_(scales=np.where(full, target, state.scales))
    clash = engine.colliding(snapped) & full & (state.scales != target)
    state = snapped.with_(scales=np.where(clash, state.scales, snapped.scales))
    left = np.where(real.stock < 0, len(state) + 1, real.stock)  # unlimited: more than can be used
    for k in np.flatnonzero(full):  # the first tiles of a shape take its stock
        full[k] = left[state.shape[k]] != 0
        left[state.shape[k]] -= full[k]
    short = np.flatnonzero(~full)
    tie = rng.permutation(len(real.areas))
    offsets = np.arange(angles) * 2 * np.pi / angles
    shape, centers, turn, scales = state.shape.copy(), state.centers, state.angles.copy(), state.scales.copy()
    replaced = np.zeros(len(state), dtype=bool)
    for rank in range(shapes):
        for offset in offsets:
            trying = short[~replaced[short]]
            table = np.array([_candidate(real, left, s, tie, rank) for s in range(len(real.areas))], dtype=np.int64)
            choice = table[state.shape[trying]]  # a candidate depends on the shape alone: one per shape
            trying, choice = trying[choice >= 0], choice[choice >= 0]
            if not len(trying):
                continue
            trial = TileState(shape.copy(), centers, turn.copy(), scales.copy())
            trial.shape[trying], trial.scales[trying] = choice, real.scales[choice]
            trial.angles[trying] = state.angles[trying] + offset
            fits = ~engine.colliding(trial)[trying]
            for i, c in zip(trying[fits], choice[fits]):  # stock may run out within one try
                if left[c] != 0:
                    left[c] -= 1
                    replaced[i] = True
                    shape[i], scales[i], turn[i] = c, real.scales[c], trial.angles[i]
    keep = full | replaced
    result = TileState(shape, centers, turn, scales).take(keep)
    return result, {"replaced": int(replaced.sum()), "dropped": int((~keep).sum())}


def _candidate(real: RealTiles, left: np.ndarray, shape: int, tie: np.ndarray, rank: int) -> int:
    """The ``rank``-th largest in-stock shape of at most ``shape``'s real area (-1 if none)."""
    area = real.areas
    ok = (left != 0) & (area <= area[shape] * (1 + FLOAT_TOLERANCE))
    order = np.lexsort((tie[ok], -area[ok]))
    index = np.flatnonzero(ok)[order]
    return int(index[rank]) if rank < len(index) else -1


def finish(engine, state: TileState, real: RealTiles, rng: np.random.Generator, *, thin_rounds: int = 30,
           thin_share: float = 0.05, thin_iterations: int | None = None, fill_rounds: int = 3
           ) -> tuple[TileState, dict]:
    """Bring every tile to its real size: thin out the short ones, make the rest exact, fill holes.

    1. Thinning: while tiles are short of their size, the ``thin_share``
       shortest of them (relative to their real size) are taken out and the
       others relax at full size for ``thin_iterations`` (default twice
       ``itn_max``; Algorithm 2 with the single barrier 1, so a barrier
       scales no tile below its size), growing into the room; at most
       ``thin_rounds`` times;
    2. `enforce`: the tiles still short are replaced by a shape that fits at
       full size, or dropped;
    3. hole filling: a tile in every large hole (:func:`combinatorics.fill_holes`),
       a relaxation at full size and `enforce` again, while coverage grows
       (section 4's rollback rule);
    4. compaction for ``real.compact`` seconds (:func:`compaction.compact`):
       one in-stock tile more at a time, at its real size, in the largest
       hole, the overlaps it makes separated by moving tiles; only
       overlap-free results are kept.

    Returns
    -------
    state : TileState
    stats : dict
        ``thinned`` tiles, ``replaced`` and ``dropped`` ones over all
        enforcements, the hole-filling rounds kept (``fill_rounds``) and the
        ``compaction`` (attempts, inserted tiles, seconds, the coverage
        before it: the same run without it; ``None`` if off).

    Notes
    -----
    With these defaults, ``mosaicist compare fixed`` (benchmarks/fixed, seed 1)
    reaches 77.75% on the square with convex tiles and 75.50% with stones;
    thinning 25% at a time with 6 iterations did worse in tuning runs that
    were not kept.
    """
    p = engine.params
    thinned = 0
    for k in range(thin_rounds):
        ratio = state.scales / real.scales[state.shape]
        short = np.flatnonzero(ratio < np.sqrt(1.0 - real.allowed))
        if not len(short):
            break
        out = short[np.argsort(ratio[short], kind="stable")[:max(1, int(np.ceil(thin_share * len(short))))]]
        thinned += len(out)
        state = engine.relax(state.take(np.setdiff1d(np.arange(len(state)), out)), barriers=(1.0,),
                             iterations=thin_iterations or 2 * p.iterations, name=f"thinning {k + 1}")
    state, counts = enforce(engine, state, real, rng)
    matcher = getattr(engine, "matcher", None) or ShapeMatcher(engine.tiles)
    kept = 0
    for k in range(fill_rounds):
        grown = combinatorics.fill_holes(engine, state, matcher, p.hole_area)
        if len(grown) == len(state):
            break
        grown = engine.relax(grown, barriers=(1.0,), iterations=p.iterations, name=f"fixed-size fill {k + 1}")
        grown, more = enforce(engine, grown, real, rng)
        if not engine._better(grown, state):
            break
        state, kept = grown, kept + 1
        counts = {key: counts[key] + more[key] for key in counts}
    compacted = None
    if real.compact > 0:
        used = np.bincount(state.shape, minlength=len(real.stock))
        left = np.where(real.stock < 0, -1, np.maximum(real.stock - used, 0))
        before = engine.coverage(state)
        state, done = compaction.compact(engine, state, real.scales, left, rng, real.compact, tries=real.compact_tries)
        compacted = {**done.to_json(), "coverage_before": before}
    return state, {"thinned": thinned, **counts, "fill_rounds": kept, "compaction": compacted}


def bill_of_materials(layout) -> list[tuple[str, int, float]]:
    """Tiles per shape of a fixed-size layout: ``(shape, count, real area)`` rows, most used first.

    The counts sum to the number of tiles in the layout.
    """
    areas = layout.params["fixed_size"]["real_area"]
    names, counts = np.unique([t.shape for t in layout.tiles], return_counts=True)
    order = np.lexsort((names, -counts))
    return [(str(names[k]), int(counts[k]), float(areas[names[k]])) for k in order]


def bom_csv(rows) -> str:
    """A bill of materials as CSV: ``shape,count,area_each,area_total`` and a ``total`` line."""
    lines = ["shape,count,area_each,area_total"]
    lines += [f"{name},{count},{area:.6g},{count * area:.6g}" for name, count, area in rows]
    lines.append(f"total,{sum(r[1] for r in rows)},,{sum(r[1] * r[2] for r in rows):.6g}")
    return "\n".join(lines) + "\n"


def size_problems(doc: dict) -> list[str]:
    """What `mosaicist check` finds wrong with a fixed-size layout document (nothing if it is not one).

    Every tile's area, recomputed from its polygon, must equal its shape's
    real area (``params.fixed_size.real_area``) within the tolerance, and
    the shape counts must stay within the inventory.
    """
    spec = doc.get("params", {}).get("fixed_size")
    if spec is None:
        return []
    if not isinstance(spec, dict) or not isinstance(spec.get("real_area"), dict):
        return ["params.fixed_size has no real_area table"]
    allowed = max(float(spec.get("tolerance", 0.0)), FLOAT_TOLERANCE)
    problems, wrong, unknown = [], [], []
    counts: dict[str, int] = {}
    for k, tile in enumerate(doc["tiles"]):
        counts[tile["shape"]] = counts.get(tile["shape"], 0) + 1
        real = spec["real_area"].get(tile["shape"])
        if real is None:
            unknown.append(k)
            continue
        area = polygon_area(np.asarray(tile.get("polygon", tile.get("polygon3d")), dtype=np.float64))
        if abs(area / real - 1.0) > allowed:
            wrong.append((k, area, real))
    if unknown:
        problems.append(f"{len(unknown)} tile(s) of a shape without a real size (tile {unknown[0]})")
    if wrong:
        k, area, real = max(wrong, key=lambda w: abs(w[1] / w[2] - 1))
        problems.append(f"{len(wrong)} tile(s) not at their real size within {allowed:g} (worst: tile {k}, "
                        f"area {area:.6g}, real {real:.6g})")
    over = [(name, counts.get(name, 0), limit) for name, limit in spec.get("inventory", {}).items()
            if counts.get(name, 0) > limit]
    if over:
        problems.append("more tiles than the inventory has: " + ", ".join(f"{n} {c} > {lim}" for n, c, lim in over))
    return problems


def pack_real(domain, tiles: TileSet, *, tile_size: float = 1.0, seed: int = 0, compact: float = 0.0,
              compact_tries: int | None = None, **options):
    """The engine with real tiles of ``tile_size`` (``mosaicist pack --fixed-size``): one call, as the suites run it.

    The tile count follows from the room (:meth:`RealTiles.count`); ``compact``
    is the compaction's budget in seconds (0: none) and ``compact_tries`` its
    cap on insertions; ``options`` are the engine's keyword arguments.
    """
    from ..engine import pack

    return pack(domain, tiles, seed=seed, sizing=real_tiles(tiles, tile_size, compact=compact,
                                                            compact_tries=compact_tries), **options)
