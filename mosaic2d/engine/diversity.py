"""Shape diversity: tile frequency as a second objective of the combinatorial moves.

Hu et al. 2016 (section 6.2, Fig. 5a-b, and section 8) note that replacement
favours some meta objects over others until a few shapes fill the layout,
and name tile distribution as a criterion "worth exploration". Here the
shape-matching cost of replacement and hole filling gets a penalty for a
shape's over-use:

    cost(s) = score(s) / area(region) + diversity * max(0, n_s / (w_s N) - 1)

``score / area`` is the symmetric-difference mismatch as a fraction of the
region (section 6.3), ``n_s`` the number of tiles of shape ``s`` after the
move, ``N`` the tile count and ``w_s`` the shape's target share (equal
shares unless weights are given). A shape one fair share over its own
share costs ``diversity`` of region mismatch. An optional hard cap,
``max_share``, excludes shapes already at that share of the tiles.
Permutation only exchanges shapes between tiles, so it cannot change the
frequencies and needs no term.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np


class ShapeBudget:
    """Shape counts of a layout and the diversity cost of adding one more tile of each shape.

    Parameters
    ----------
    shapes : (n,) int
        Shape index of every tile now.
    count : int
        Number of meta objects in the tile set.
    diversity : float
        Weight of the over-use penalty (0: pure shape matching, as in the paper).
    weights : (count,) float, optional
        Target share of each shape (normalised here); default equal shares.
    max_share : float, optional
        No move makes a shape exceed this share of the tiles.
    """

    def __init__(self, shapes: np.ndarray, count: int, diversity: float = 0.0, weights=None,
                 max_share: float | None = None):
        self.counts = np.bincount(np.asarray(shapes, dtype=np.int64), minlength=count).astype(np.int64)
        w = np.ones(count) if weights is None else np.asarray(weights, dtype=np.float64)
        self.share = w / w.sum()
        self.diversity = float(diversity)
        self.max_share = max_share

    def choose(self, score: np.ndarray, area: float, current: int | None = None) -> int:
        """The shape of least cost for a region of ``area`` whose matching ``score`` is given per shape.

        ``current`` is the shape the region's tile has now (replacement) or
        ``None`` for a new tile (hole filling). The counts are updated for the
        choice. Where the cap excludes every shape, ``current`` (or the best
        match) is kept.
        """
        after = self.counts + 1
        total = self.counts.sum() + (current is None)
        if current is not None:
            after[current] -= 1
        cost = np.asarray(score, dtype=np.float64)
        if self.diversity > 0:
            cost = cost / max(area, 1e-300) + self.diversity * np.maximum(0.0, after / (self.share * total) - 1.0)
        if self.max_share is not None:
            allowed = after <= self.max_share * total
            if current is not None:
                allowed[current] = True
            cost = np.where(allowed, cost, np.inf)
        best = int(np.argmin(cost))
        if not np.isfinite(cost[best]):
            best = int(np.argmin(score)) if current is None else current
        if current is not None:
            self.counts[current] -= 1
        self.counts[best] += 1
        return best


def shape_weights(names: list[str], given: Mapping[str, float] | None) -> np.ndarray | None:
    """Per-shape target weights in tile-set order from ``{name: weight}`` (unnamed shapes weigh 1).

    Raises
    ------
    ValueError
        If a name is not in the tile set or a weight is negative or not finite.
    """
    if not given:
        return None
    unknown = sorted(set(given) - set(names))
    if unknown:
        raise ValueError(f"no shape named {unknown[0]!r} in the tile set")
    w = np.array([float(given.get(name, 1.0)) for name in names])
    if not np.all(np.isfinite(w)) or (w < 0).any() or w.sum() <= 0:
        raise ValueError("weights must be finite, non-negative and not all zero")
    return w


def frequency_stats(shapes: np.ndarray, count: int) -> dict:
    """Fig. 5a-b figures of a layout: top shape share, fair share, distinct shapes, normalised entropy.

    The entropy is that of the shape distribution over the ``count`` meta
    objects divided by ``log(count)``: 1 when every shape is used equally,
    0 when one shape takes every tile.
    """
    counts = np.bincount(np.asarray(shapes, dtype=np.int64), minlength=count)
    n = int(counts.sum())
    if n == 0 or count < 1:
        return {"top_share": 0.0, "fair_share": 0.0, "distinct": 0, "entropy": 0.0}
    p = counts[counts > 0] / n
    entropy = float(-(p * np.log(p)).sum() / np.log(count)) if count > 1 else 1.0
    return {"top_share": float(counts.max() / n), "fair_share": 1.0 / count, "distinct": int((counts > 0).sum()),
            "entropy": entropy}
