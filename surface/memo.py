"""A vectorised memo of a per-point function of 3D points, keyed by the points' exact bits.

The surface domain asks where the same tile centres lie on the mesh many
times per relaxation step, in different subsets (:meth:`surface.domain.SurfaceDomain.locate`).
:class:`PointMemo` answers the points it has seen from arrays, with one
sorted search per call instead of a dictionary lookup per point.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

#: Odd 64-bit multipliers mixing a point's three coordinates into one hash (wrapping products).
_MIX = np.array([0x9E3779B97F4A7C15, 0xC2B2AE3D27D4EB4F, 0x165667B19E3779F9], dtype=np.uint64)


def point_hash(points: np.ndarray) -> np.ndarray:
    """A 64-bit hash of each row's exact bits, ``(m,) uint64`` (equal rows, equal hashes)."""
    bits = np.ascontiguousarray(points, dtype=np.float64).reshape(-1, 3).view(np.uint64)
    h = bits * _MIX
    h = h[:, 0] ^ (h[:, 1] >> np.uint64(1)) ^ (h[:, 2] >> np.uint64(2))
    return h ^ (h >> np.uint64(31))


#: Most hashes in the index of the latest arrivals (kept sorted by insertion) before it is merged into the large one.
SMALL_INDEX = 4096


class PointMemo:
    """``compute(points) -> tuple of (m, ...) arrays``, remembered per point (bitwise equal rows).

    ``compute`` must answer each point on its own (its row of every output
    depends on that point alone), so an answer from memory equals a fresh
    one. At most ``limit`` points are kept; past it the memory restarts.

    Answers are stored in arrival order; two sorted indexes of their hashes
    find them: a large one, and a small one of the latest arrivals that is
    merged into the large one once it holds a quarter as many or
    :data:`SMALL_INDEX`, so that storing a point never re-sorts everything.
    """

    def __init__(self, compute: Callable[[np.ndarray], tuple], limit: int = 200_000):
        self.compute = compute
        self.limit = limit
        self._restart()

    def _restart(self) -> None:
        self.size = 0
        self.points = np.empty((0, 3))
        self.values: tuple | None = None
        self.index = [(np.empty(0, dtype=np.uint64), np.empty(0, dtype=np.int64))] * 2  # (sorted hashes, rows)

    def __len__(self) -> int:
        return self.size

    def __call__(self, points: np.ndarray) -> tuple:
        points = np.ascontiguousarray(points, dtype=np.float64).reshape(-1, 3)
        h = point_hash(points)
        row = np.full(len(points), -1, dtype=np.int64)
        for keys, rows in self.index:
            if len(keys):
                at = np.minimum(np.searchsorted(keys, h), len(keys) - 1)
                hit = (keys[at] == h) & (row < 0)
                row[hit] = rows[at[hit]]
        found = row >= 0
        found[found] = (self.points[row[found]] == points[found]).all(axis=1)  # a hash collision is no answer
        missing = np.flatnonzero(~found)
        fresh = self.compute(points[missing]) if len(missing) else None
        if self.values is None:
            self.values = tuple(np.empty((0, *v.shape[1:]), dtype=v.dtype) for v in fresh)
        out = []
        for k, stored in enumerate(self.values):
            value = np.empty((len(points), *stored.shape[1:]), dtype=stored.dtype)
            value[found] = stored[row[found]]
            if fresh is not None:
                value[missing] = fresh[k]
            out.append(value)
        if fresh is not None:
            self._remember(h[missing], points[missing], fresh)
        return tuple(out)

    def _remember(self, h: np.ndarray, points: np.ndarray, values: tuple) -> None:
        """Store new points (the first of each hash not yet indexed) and index them."""
        if self.size + len(h) > self.limit:
            self._restart()
            self.values = tuple(np.empty((0, *v.shape[1:]), dtype=v.dtype) for v in values)
        h, first = np.unique(h, return_index=True)
        new = np.ones(len(h), dtype=bool)
        for keys, _ in self.index:  # a hash already indexed (a collision) keeps its first point
            if len(keys):
                new &= keys[np.minimum(np.searchsorted(keys, h), len(keys) - 1)] != h
        h, first = h[new], first[new]
        rows = self.size + np.arange(len(h))
        end = self.size + len(h)
        if end > len(self.points):  # capacity doubling
            cap = max(2 * len(self.points), end, 1024)
            self.points = _grown(self.points, cap)
            self.values = tuple(_grown(v, cap) for v in self.values)
        self.points[self.size:end] = points[first]
        for v, f in zip(self.values, values):
            v[self.size:end] = f[first]
        self.size = end
        (big, big_rows), (small, small_rows) = self.index
        at = np.searchsorted(small, h)
        small, small_rows = np.insert(small, at, h), np.insert(small_rows, at, rows)
        if len(small) > min(len(big) // 4, SMALL_INDEX):
            keys = np.concatenate([big, small])
            order = np.argsort(keys, kind="stable")
            big, big_rows = keys[order], np.concatenate([big_rows, small_rows])[order]
            small, small_rows = small[:0], small_rows[:0]
        self.index = [(big, big_rows), (small, small_rows)]


def _grown(a: np.ndarray, rows: int) -> np.ndarray:
    """``a`` with room for ``rows`` rows, its rows first."""
    out = np.empty((rows, *a.shape[1:]), dtype=a.dtype)
    out[:len(a)] = a
    return out
