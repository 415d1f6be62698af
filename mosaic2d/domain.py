"""The contract between the tile-packing engine and the domains it packs.

The engine (:mod:`mosaic2d.engine`) sees a domain only through the
:class:`Domain` protocol, so the plane (:class:`mosaic2d.plane.PlaneDomain`),
a picture (:mod:`mosaic2d.picture.domain`) and a mesh surface
(``surface.SurfaceDomain``) share one code path: initial sample points,
barrier samples (section 5.3), local 2D charts of groups of tiles and their
neighbours, the mapping of a moved tile back, the desired tile size, the
area, the exact collision check, and the layout file entry and its check.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING, Protocol

import numpy as np

if TYPE_CHECKING:
    from .invariants import LayoutCheck
    from .layout import Layout


@dataclass(frozen=True)
class Chart:
    """A local 2D chart covering a group of tiles (Algorithm 2, line 4).

    Attributes
    ----------
    tiles : (k,) int
        Tiles whose cells are computed and optimised in this chart.
    support : (m,) int
        Tiles whose samples take part in the chart's partition (``tiles``
        plus their neighbours).
    to_chart : callable
        ``(centers (m, d), angles (m,)) -> (centers2d (m, 2), frames (m, 2, 2))``:
        each tile's centre in the chart and the linear map from the tile's own
        plane (its meta object's axes) to the chart; a rotation by the tile's
        angle in the plane, the projection of the tangent axes on a surface.
    frame : object
        What the domain's :meth:`Domain.from_charts` needs to map poses of
        this chart back (``None`` in the plane).
    barrier : (b, 2) float
        Barrier samples (boundaries, features) expressed in the chart.
    region_of : callable
        ``() -> shapely geometry``: the part of the domain the chart covers, in
        chart coordinates (where uncovered holes are looked for, section 6.2);
        evaluated once, on first use of :attr:`region`.
    support_poses : tuple, optional
        ``to_chart`` of the support tiles at the poses the chart was made
        from, where the domain computed it along with the chart (all charts
        in one batch); ``None``: call ``to_chart``.
    """

    tiles: np.ndarray
    support: np.ndarray
    to_chart: object
    frame: object
    barrier: np.ndarray
    region_of: object
    support_poses: tuple | None = None

    @cached_property
    def region(self):
        """The chart's part of the domain, in chart coordinates."""
        return self.region_of()


class Domain(Protocol):
    """What the tile-packing engine needs to know about where it packs."""

    area: float

    def initial_positions(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """Blue-noise tile positions (section 5.1), ``(n, d)``."""

    def size_field(self, centers: np.ndarray) -> np.ndarray:
        """Relative desired tile size at ``centers``, ``(n,)``, mean about 1."""

    def charts(self, centers: np.ndarray, angles: np.ndarray, spacing: float) -> list[Chart]:
        """Charts covering every tile; ``spacing`` is the barrier sample spacing."""

    def tile_polygons(self, centers, angles, scales, shapes):
        """Tile outlines in the domain's own geometry (``len()`` = tile count).

        The plane gives shapely polygons; a surface gives planar 3D polygons on
        the tangent planes. Whatever it is, :meth:`conflicts` checks it and the
        layout is built from it.
        """

    def conflicts(self, polygons, among: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Exact invariant check of tile outlines.

        Returns ``(pairs (p, 2) int, outside (q,) int)``: pairs ``i < j`` of
        overlapping tiles, and tiles not inside the domain (or crossing a barrier).
        With ``among`` (``(n,) bool``), only pairs with at least one of those
        tiles, and only those tiles' containment, are tested: the verdicts on
        them are the same as in a call without it.
        """

    def from_charts(self, charts: list[Chart], centers2d: list, angles2d: list) -> list[tuple[np.ndarray, np.ndarray]]:
        """Chart poses back to the domain, ``(centers (m, d), angles (m,))`` per chart.

        The inverse of each chart's ``to_chart`` for moved tiles (Algorithm 2,
        line 14: project the centroids back, align with the tangent planes);
        all charts at once, since a surface has many.
        """

    #: True where the domain fixes every tile's angle (:meth:`fixed_angles`): the engine then never rotates tiles.
    fixes_angles: bool

    def fixed_angles(self, centers: np.ndarray) -> np.ndarray:
        """The angles a domain that fixes them gives tiles at ``centers`` (asked only if :attr:`fixes_angles`)."""

    def blend(self, centers, angles, new_centers, new_angles, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Poses a fraction ``t (n,)`` of the way from each old pose to its new one, on the domain."""

    def tile_records(self, polygons) -> list[dict]:
        """Per tile, the :class:`~mosaic2d.layout.PlacedTile` fields of its outline (``polygon``, ...)."""

    def to_json(self) -> dict:
        """The ``domain`` entry of a ``mosaicist.layout/1`` file (its ``kind`` names the reader)."""

    def check(self, layout: Layout, reference=None) -> LayoutCheck:
        """Every invariant of ``layout`` on this domain, recomputed from its geometry.

        ``reference`` (meta-object vertices by shape name) makes the pose
        check compare against the tile set itself.
        """
