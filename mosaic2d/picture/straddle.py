"""Which tiles reach across a soft feature barrier: the engine's side of the straddling figure.

A soft barrier (:mod:`mosaic2d.picture.domain`) is not cut out of the
domain, so nothing in the geometry stops a tile that the combinatorial moves
or the final growth put across it. :class:`BarrierRegions` measures, for tile
outlines, how much of each lies in which region of the segmentation the
barriers bound, as the straddling figure of :mod:`mosaic2d.picture.quality`
does with the rendered pixels: the picture domain's exact check
(``ImageDomain.conflicts``) then refuses a tile with a share of at least
:data:`ACROSS_SHARE` in a second region, so that every stage keeps tiles
(nearly) on one side (Hu et al. 2016, section 5.3, a feature as a two-sided
barrier).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import shapely

#: A tile may reach across a soft barrier by less than this share of its area (the straddling figure counts
#: a tile from a tenth, :data:`mosaic2d.picture.quality.STRADDLE_SHARE`).
ACROSS_SHARE = 0.05
#: Points per side of the grid over a tile's bounding box at which its regions are looked up.
SHARE_GRID = 10


@dataclass(frozen=True, eq=False)
class BarrierRegions:
    """The regions soft barriers separate, and the barrier lines between them.

    Attributes
    ----------
    labels : (rows, cols) int
        Region label per pixel (pixel ``(row, col)`` centred at ``(x, y) = (col, row)``).
    lines : shapely lines
        The boundaries between the regions, near their pixel edges (not
        the barriers smoothed for the partition): the start positions keep
        off them (:meth:`~mosaic2d.picture.domain.ImageDomain.initial_positions`).
    share : float
        A tile with at least this share of its area in each of two regions reaches across.
    grid : int
        Grid points per side of a tile's bounding box (the area shares are
        counts of the grid points inside the tile).

    Notes
    -----
    Not in the paper, whose barriers (section 5.3) are samples of the
    partition alone; the straddling figure's pixels are the tile's
    rasterisation, here a ``grid x grid`` sampling of its box (about 60
    points inside a stone), so the two shares agree to a few percent.
    """

    labels: np.ndarray
    lines: shapely.Geometry
    share: float = ACROSS_SHARE
    grid: int = SHARE_GRID

    @cached_property
    def changes(self) -> tuple[np.ndarray, np.ndarray]:
        """Summed-area tables of the label changes between column and between row neighbours.

        Shapes ``(rows + 1, cols)`` and ``(rows, cols + 1)``: entry ``[r, c]``
        counts the changes above row ``r`` and left of column ``c``, so the
        changes inside any pixel rectangle are four lookups
        (:meth:`in_one_region`).
        """
        labels = self.labels
        return _summed_area(labels[:, 1:] != labels[:, :-1]), _summed_area(labels[1:, :] != labels[:-1, :])

    def in_one_region(self, bounds: np.ndarray) -> np.ndarray:
        """Whether every pixel a box's points round to has one label, ``(n,) bool`` for ``bounds (n, 4)``.

        A tile whose box is in one region has all its sample points there,
        so it is not across (exactly, and without a tree query): the box's
        corners round to the pixel rectangle, inside which no two row or
        column neighbours differ.
        """
        rows, cols = self.labels.shape
        c0, c1 = (np.clip(np.rint(bounds[:, k]), 0, cols - 1).astype(np.int64) for k in (0, 2))
        r0, r1 = (np.clip(np.rint(bounds[:, k]), 0, rows - 1).astype(np.int64) for k in (1, 3))
        across_cols, across_rows = self.changes
        beside = (across_cols[r1 + 1, c1] - across_cols[r0, c1] - across_cols[r1 + 1, c0] + across_cols[r0, c0])
        above = (across_rows[r1, c1 + 1] - across_rows[r0, c1 + 1] - across_rows[r1, c0] + across_rows[r0, c0])
        return (beside == 0) & (above == 0)

    def across(self, polygons) -> np.ndarray:
        """Which outlines hold at least :attr:`share` of their area in each of two regions, ``(n,) bool``.

        Only outlines whose boxes are not in one region are measured
        (:meth:`in_one_region`, four lookups a tile); on those (prepared in
        place, for the point lookups), the ``grid x grid`` points of the
        bounding box that fall inside the outline take the label of their
        pixel, and the shares are counts of points.

        Parameters
        ----------
        polygons : (n,) shapely Polygon
        """
        polys = np.asarray(polygons, dtype=object)
        out = np.zeros(len(polys), dtype=bool)
        if len(polys) == 0:
            return out
        box = shapely.bounds(polys)
        near = np.flatnonzero(~self.in_one_region(box))
        if len(near) == 0:
            return out
        shapely.prepare(polys[near])
        box = box[near]
        t = (np.arange(self.grid) + 0.5) / self.grid
        x = box[:, 0, None, None] + (box[:, 2] - box[:, 0])[:, None, None] * t[None, None, :]
        y = box[:, 1, None, None] + (box[:, 3] - box[:, 1])[:, None, None] * t[None, :, None]
        x, y = (v.ravel() for v in np.broadcast_arrays(x, y))
        owner = np.repeat(np.arange(len(near)), self.grid * self.grid)
        inside = shapely.contains_xy(polys[near][owner], x, y)
        rows, cols = self.labels.shape
        label = self.labels[np.clip(np.rint(y[inside]).astype(np.int64), 0, rows - 1),
                            np.clip(np.rint(x[inside]).astype(np.int64), 0, cols - 1)].astype(np.int64)
        out[near[in_two_regions(owner[inside], label, len(near), self.share)]] = True
        return out


def in_two_regions(owner: np.ndarray, label: np.ndarray, n: int, share: float) -> np.ndarray:
    """Which of ``n`` owners have at least ``share`` of their points in each of two regions, ``(n,) bool``.

    ``owner (m,)`` and ``label (m,)`` give each point's owner and region
    (pixels of a rendered tile, or points sampled inside an outline).
    """
    owner, label = np.asarray(owner, dtype=np.int64), np.asarray(label, dtype=np.int64)
    span = int(label.max(initial=0)) + 1
    pairs, counts = np.unique(owner * span + label, return_counts=True)
    tile = pairs // span
    total = np.bincount(tile, weights=counts, minlength=n)
    big = counts >= share * total[tile]
    return np.bincount(tile[big], minlength=n) >= 2


def _summed_area(mask: np.ndarray) -> np.ndarray:
    """Summed-area table of ``mask (h, w)``, ``(h + 1, w + 1) int64`` with a zero first row and column."""
    table = np.zeros((mask.shape[0] + 1, mask.shape[1] + 1), dtype=np.int64)
    np.cumsum(np.cumsum(mask, axis=0, dtype=np.int64), axis=1, out=table[1:, 1:])
    return table
