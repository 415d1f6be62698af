"""The few nearest of a small set of centres, by brute force, set by set.

The engine asks, at every relaxation step, which of a chart's own tiles lie
nearest to each sample of its support (:func:`reached`). A chart's own
tiles are few (a median of 9 on the bunny with 2,000 stones), so a compiled
scan of all of them is the right tool, and the charts of a surface (about
200 there) are solved in one call, each point against its own block of
centres: one call a step instead of one per chart. A surface also keeps
each tile's 8 nearest chart seeds while orphan tiles become seeds, about
20 times a step (``SurfaceDomain._groups``): :func:`k_nearest_more` adds
the new seeds alone, where a k-d tree was queried for every tile each time.
"""

from __future__ import annotations

import numpy as np
from numba import njit


def k_nearest(points: np.ndarray, centres: np.ndarray, k: int, point_bounds: np.ndarray | None = None,
              centre_bounds: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The ``k`` nearest centres of each point and their distances, nearest first, ``(n, k)`` each.

    Parameters
    ----------
    points : (n, d) float
    centres : (m, d) float
    k : int
        Neighbours wanted; a block with fewer centres pads its rows with
        index ``-1`` and distance ``inf``.
    point_bounds, centre_bounds : (b + 1,) int, optional
        Blocks: the points ``point_bounds[g]:point_bounds[g + 1]`` look only
        among the centres ``centre_bounds[g]:centre_bounds[g + 1]``
        (indices into all of ``centres``). Default: one block.

    Of two centres at the same distance the one listed first comes first.
    """
    if k < 1:
        raise ValueError(f"k must be at least 1, got {k}")
    points = np.ascontiguousarray(points, dtype=np.float64)
    centres = np.ascontiguousarray(centres, dtype=np.float64)
    if point_bounds is None:
        point_bounds, centre_bounds = np.array([0, len(points)]), np.array([0, len(centres)])
    return _k_nearest(points, centres, int(k), np.asarray(point_bounds, dtype=np.int64),
                      np.asarray(centre_bounds, dtype=np.int64))


def k_nearest_more(points: np.ndarray, centres: np.ndarray, first: int, index: np.ndarray, dist: np.ndarray) -> None:
    """Update :func:`k_nearest` answers ``index, dist (n, k)`` in place for more centres, numbered from ``first``.

    The result is what :func:`k_nearest` gives for all the centres at once
    (the new ones are listed after the old), at the cost of the new ones
    alone: a set of chart seeds that grows while tiles are assigned to them.
    """
    _k_nearest_more(np.ascontiguousarray(points, dtype=np.float64), np.ascontiguousarray(centres, dtype=np.float64),
                    int(first), index, dist)


def reached(points: np.ndarray, centres: np.ndarray, reach: np.ndarray, k: int,
            point_bounds: np.ndarray | None = None, centre_bounds: np.ndarray | None = None) -> np.ndarray:
    """Which ``points (n, 2)`` lie within ``reach`` of one of their ``k`` nearest ``centres (m, 2)``, ``(n,) bool``.

    Blocks as :func:`k_nearest` (``reach`` indexed like ``centres``).
    """
    index, dist = k_nearest(points, centres, k, point_bounds, centre_bounds)
    reach = np.asarray(reach, dtype=np.float64)
    return ((index >= 0) & (dist <= reach[np.maximum(index, 0)])).any(axis=1)


@njit(cache=True, nogil=True)
def _k_nearest(points, centres, k, point_bounds, centre_bounds):
    index = np.full((len(points), k), -1, dtype=np.int64)
    best = np.full((len(points), k), np.inf)
    for g in range(len(point_bounds) - 1):
        for i in range(point_bounds[g], point_bounds[g + 1]):
            _scan(points[i], centres, centre_bounds[g], centre_bounds[g + 1], 0, index[i], best[i])
    return index, best


@njit(cache=True, nogil=True)
def _k_nearest_more(points, centres, first, index, best):
    for i in range(len(points)):
        _scan(points[i], centres, 0, len(centres), first, index[i], best[i])


@njit(cache=True, nogil=True)
def _scan(point, centres, c0, c1, offset, index, best):
    """Insert the centres ``c0:c1`` (numbered from ``offset``) into one point's sorted ``best``/``index`` row.

    A free slot holds distance ``inf`` and takes any centre; of two at the
    same distance the one scanned first stays first.
    """
    k = len(index)
    for j in range(c0, c1):
        s = 0.0
        for a in range(len(point)):
            x = point[a] - centres[j, a]
            s += x * x
        dist = np.sqrt(s)
        if dist >= best[k - 1]:
            continue
        at = k - 1
        while at > 0 and best[at - 1] > dist:
            best[at], index[at] = best[at - 1], index[at - 1]
            at -= 1
        best[at], index[at] = dist, offset + j
