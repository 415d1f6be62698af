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
#: Tiles within this many pixels of a barrier line are measured (the lines are the regions' pixel edges
#: simplified by less: :data:`mosaic2d.picture.domain.BOUNDARY_TOLERANCE`).
NEAR_LINE = 1.0


@dataclass(frozen=True, eq=False)
class BarrierRegions:
    """The regions soft barriers separate, and the barrier lines between them.

    Attributes
    ----------
    labels : (rows, cols) int
        Region label per pixel (pixel ``(row, col)`` centred at ``(x, y) = (col, row)``).
    lines : shapely lines
        The boundaries between the regions, within :data:`NEAR_LINE` pixels
        of their pixel edges (not the barriers smoothed for the partition).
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
    def segments(self) -> shapely.STRtree:
        """A tree of the boundaries' single segments (tight boxes: few tiles tested that no boundary is near)."""
        xy, line = shapely.get_coordinates(shapely.get_parts(self.lines), return_index=True)
        joined = np.flatnonzero(line[1:] == line[:-1])
        return shapely.STRtree(shapely.linestrings(np.stack([xy[joined], xy[joined + 1]], axis=1)))

    def across(self, polygons) -> np.ndarray:
        """Which outlines hold at least :attr:`share` of their area in each of two regions, ``(n,) bool``.

        Only outlines within :data:`NEAR_LINE` pixels of a boundary line are
        measured; on those, the ``grid x grid`` points of the bounding box
        that fall inside the outline take the label of their pixel, and the
        shares are counts of points.

        Parameters
        ----------
        polygons : (n,) shapely Polygon
        """
        polys = np.asarray(polygons, dtype=object)
        out = np.zeros(len(polys), dtype=bool)
        if len(polys) == 0:
            return out
        near = np.unique(self.segments.query(polys, predicate="dwithin", distance=NEAR_LINE)[0])
        if len(near) == 0:
            return out
        box = shapely.bounds(polys[near])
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
