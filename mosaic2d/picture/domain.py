"""A photograph as a packing domain: feature barriers and a detail-driven size field.

Pixel ``(row, col)`` has its centre at ``(x, y) = (col, row)``; the domain is
the image rectangle ``[0, cols] x [0, rows]`` (or the foreground of a mask),
as for the classic mosaics (:mod:`baselines.graphcut`), so every image
method's layout lives in the same coordinates.

Feature barriers (Hu et al. 2016, section 5.3, a sharp feature treated as a
two-sided barrier): the image is segmented (Felzenszwalb's graph method),
adjacent segments whose mean CIELAB colours differ by less than a threshold
are merged (a region adjacency graph cut), and the boundaries left between
regions are cut out of the domain as slits a small fraction of a tile wide.
The slit's two sides are domain boundary, so the engine's barrier samples,
its containment and its exact inside check keep tiles off them, and
``mosaicist check`` verifies that from the layout file alone.

Soft barriers (``barriers="soft"``) keep the same boundaries, smoothed at
tile scale (:data:`SOFT_SMOOTHING`), as barrier samples of the partition
(section 5.3) without cutting them out of the domain: the chordal-axis cells
of Algorithm 2 stop at them, so the continuous optimisation keeps tiles off
them. The exact check refuses a tile once a share of it
(:data:`~mosaic2d.picture.straddle.ACROSS_SHARE`) lies across one, measured on
the pixels of the regions they separate
(:class:`~mosaic2d.picture.straddle.BarrierRegions`), so that hole filling and
the final growth cannot put tiles across them either, while a tile may still
reach over a boundary by a sliver. They trade a few straddling tiles for
coverage (``mosaicist compare image``).

Edge-following tiles (``orient="edges"``): the domain fixes every tile's
angle to the picture's orientation field at its centre
(:func:`mosaic2d.picture.flow.edge_field`), through ``Domain.fixes_angles``
as the surface's principal-direction mode does.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import shapely
from scipy.ndimage import map_coordinates
from shapely.geometry import box

from ..errors import GeometryError
from ..plane import PlaneDomain
from .flow import axis_vectors, edge_field, field_at
from .straddle import BarrierRegions

#: Mean colour gradient along a shared boundary (CIE76 units per pixel) below which adjacent segments
#: merge, at ``--features`` 1 and at ``--features`` -> 0.
MERGE_THRESHOLD = (2.0, 12.0)
#: Regions without an inscribed disc of this radius (in tile sizes) are absorbed by their neighbours.
THIN_RADIUS = 0.6
#: ``--features`` value whose boundaries define "strong boundaries" in the straddling figure of every method.
REFERENCE_FEATURES = 0.5
#: Width of a barrier slit, in tile sizes: its area counts as uncovered, so as thin as robust geometry allows.
SLIT_WIDTH = 0.002
#: Tiles start at least this far (in tile sizes) from the domain boundary and the barrier slits.
BARRIER_CLEARANCE = 0.35
#: Tiles start at least this far (in tile sizes) from soft barriers: clear of them at their initial size (a
#: tenth), yet so close that thin regions between barriers get their share of the tiles.
SOFT_CLEARANCE = 0.1
#: Boundary lines are simplified by this many pixels (the pixel staircase smoothed out) ...
BOUNDARY_TOLERANCE = 0.7
#: ... and soft barriers by this many tile sizes: wiggles finer than a tile would only keep tiles off the line's
#: corners, and the exact check judges a tile across on the pixels (:class:`~mosaic2d.picture.straddle.BarrierRegions`).
SOFT_SMOOTHING = 0.2
#: Smallest-to-largest desired tile size at ``--adaptive`` 1.
ADAPTIVE_RANGE = 3.0
#: ``barriers`` choices: strong boundaries cut out of the domain, or barrier samples alone.
BARRIER_KINDS = ("slits", "soft")
#: ``orient`` choices: tiles rotate freely, or follow the picture's edges.
ORIENTATIONS = ("free", "edges")


def colour_gradient(image: np.ndarray) -> np.ndarray:
    """Per-pixel CIELAB colour gradient magnitude (CIE76 units per pixel), ``(rows, cols) float32``.

    The Sobel derivatives of the three channels (divided by 8, so a ramp of
    slope 1 gives 1), combined as a vector norm.
    """
    import cv2
    from skimage.color import rgb2lab

    lab = rgb2lab(np.asarray(image[..., :3], dtype=np.uint8)).astype(np.float32)
    gx = cv2.Sobel(lab, cv2.CV_32F, 1, 0, ksize=3) / 8.0
    gy = cv2.Sobel(lab, cv2.CV_32F, 0, 1, ksize=3) / 8.0
    return np.sqrt((gx * gx + gy * gy).sum(axis=2))


def segment_regions(image: np.ndarray, tile_size: float, features: float) -> np.ndarray:
    """Regions of the picture separated by boundaries of at least the strength ``features`` asks for.

    Felzenszwalb's graph segmentation at tile scale, then a region
    adjacency graph weighted by the mean colour gradient along each shared
    boundary: segments whose boundary is weaker than the threshold merge.

    Parameters
    ----------
    image : (rows, cols, 3) uint8 RGB
    tile_size : float
        Tile size in pixels: segments smaller than a tile are merged away
        (Felzenszwalb's ``min_size``), since no tile fits in them.
    features : float in (0, 1]
        Strength knob: 1 keeps nearly every segment boundary, smaller values
        only boundaries of a stronger mean gradient (:data:`MERGE_THRESHOLD`).

    Returns
    -------
    (rows, cols) int
        Region label per pixel, ``0 .. k-1``.
    """
    from skimage import graph, segmentation

    if not 0 < features <= 1:
        raise ValueError(f"features must be in (0, 1], got {features}")
    area = float(tile_size) ** 2
    seg = segmentation.felzenszwalb(image[..., :3], scale=area, sigma=0.8, min_size=max(16, int(area)))
    if seg.max() == 0:  # one segment: no boundary at all
        return np.zeros(seg.shape, dtype=np.int64)
    lo, hi = MERGE_THRESHOLD
    threshold = lo + (hi - lo) * (1.0 - features)
    rag = graph.rag_boundary(seg, colour_gradient(image).astype(np.float64))
    merged = graph.cut_threshold(seg, rag, threshold, in_place=False)
    return absorb_thin_regions(merged, THIN_RADIUS * tile_size)


def absorb_thin_regions(labels: np.ndarray, radius: float) -> np.ndarray:
    """Regions with no inscribed disc of ``radius`` pixels given to their nearest wider neighbours.

    A region thinner than a tile can hold no tile of the right size, and its
    two boundaries would cost the tiles beside it room; its pixels go to the
    nearest pixel of a region that is wide enough (one barrier, along its
    middle, remains where it separated two different regions).

    Returns
    -------
    (rows, cols) int
        Labels ``0 .. k-1``.
    """
    from scipy import ndimage

    labels = np.unique(labels, return_inverse=True)[1].reshape(labels.shape)
    edge = np.zeros(labels.shape, dtype=bool)
    edge[:, 1:] |= labels[:, 1:] != labels[:, :-1]
    edge[:, :-1] |= labels[:, 1:] != labels[:, :-1]
    edge[1:, :] |= labels[1:, :] != labels[:-1, :]
    edge[:-1, :] |= labels[1:, :] != labels[:-1, :]
    if not edge.any():
        return labels
    depth = ndimage.distance_transform_edt(~edge)
    count = int(labels.max()) + 1
    inscribed = ndimage.maximum(depth, labels, np.arange(count))
    thin = np.asarray(inscribed) < radius
    if thin.all():  # nothing is wide enough: keep the widest region alone
        return np.zeros_like(labels)
    mask = thin[labels]
    if mask.any():
        _, (r, c) = ndimage.distance_transform_edt(mask, return_indices=True)
        labels = labels[r, c]
    return np.unique(labels, return_inverse=True)[1].reshape(labels.shape)


def region_boundaries(labels: np.ndarray, tolerance: float = BOUNDARY_TOLERANCE) -> shapely.Geometry:
    """The pixel edges between differently labelled pixels, merged into lines and simplified.

    Edges lie half-way between pixel centres (pixel ``(r, c)`` is centred at
    ``(c, r)``); ``tolerance`` (pixels) smooths the staircase.
    """
    labels = np.asarray(labels)
    r, c = np.nonzero(labels[:, 1:] != labels[:, :-1])  # vertical edges at x = c + 0.5
    vertical = np.stack([np.c_[c + 0.5, r - 0.5], np.c_[c + 0.5, r + 0.5]], axis=1)
    r, c = np.nonzero(labels[1:, :] != labels[:-1, :])  # horizontal edges at y = r + 0.5
    horizontal = np.stack([np.c_[c - 0.5, r + 0.5], np.c_[c + 0.5, r + 0.5]], axis=1)
    segments = np.concatenate([vertical, horizontal]).astype(np.float64)
    if len(segments) == 0:
        return shapely.MultiLineString()
    lines = shapely.linestrings(segments.reshape(-1, 2), indices=np.repeat(np.arange(len(segments)), 2))
    merged = shapely.line_merge(shapely.union_all(lines))
    return shapely.simplify(merged, tolerance, preserve_topology=False)


def detail_size_field(image: np.ndarray, tile_size: float, adaptive: float) -> np.ndarray:
    """Relative desired tile size per pixel, smaller where the picture has fine structure.

    Detail is the CIELAB colour gradient magnitude averaged over a
    tile (Gaussian of ``sigma = tile_size``), ``d`` scaled to ``[0, 1]`` by
    its 95th percentile; the size is ``ADAPTIVE_RANGE ** (-adaptive * d)``
    (the future-work remark of Liu et al. 2010, section 8). The field is
    not yet normalised (see :class:`ImageDomain`).
    """
    import cv2

    detail = cv2.GaussianBlur(colour_gradient(image), (0, 0), float(tile_size))
    top = float(np.percentile(detail, 95))
    d = np.clip(detail / top, 0.0, 1.0) if top > 0 else np.zeros_like(detail)
    return ADAPTIVE_RANGE ** (-float(adaptive) * d.astype(np.float64))


@dataclass(frozen=True, eq=False)
class ImageDomain(PlaneDomain):
    """The planar domain of an image mosaic: geometry with barrier slits, and a per-pixel size field.

    Attributes
    ----------
    size_grid : (rows, cols) float or None
        Relative desired tile size per pixel, normalised so that the mean of
        ``size ** -2`` over the domain is 1 (``n`` tiles of the engine's base
        size then still cover its area); ``None`` for a uniform size.
    outline : shapely geometry or None
        The picture (or mask) before any barrier was cut out of it.
    features : shapely lines or None
        The strong boundaries, barriers of the partition.
    axis_field : (rows, cols) float or None
        Angle per pixel the tiles are held at (their principal axis, modulo
        pi); ``None``: tiles rotate freely.
    barriers : {"slits", "soft"}
        Whether the features are cut out of the geometry or only barrier samples.
    regions : BarrierRegions or None
        Soft barriers: the regions the features separate, for the exact
        check (:meth:`conflicts`); ``None`` otherwise.
    """

    size_grid: np.ndarray | None = field(default=None, repr=False)
    outline: shapely.Geometry | None = field(default=None, repr=False)
    features: shapely.Geometry | None = field(default=None, repr=False)
    axis_field: np.ndarray | None = field(default=None, repr=False)
    barriers: str = "slits"
    regions: BarrierRegions | None = field(default=None, repr=False)
    _samples: dict = field(default_factory=dict, init=False, repr=False)  # barrier samples by spacing

    @property
    def fixes_angles(self) -> bool:
        return self.axis_field is not None

    def fixed_angles(self, centers: np.ndarray) -> np.ndarray:
        """The orientation field's angle at ``centers`` (``orient="edges"``), in ``[0, pi)``."""
        return field_at(self._axis_vectors, centers)

    @cached_property
    def _axis_vectors(self) -> np.ndarray:
        return axis_vectors(self.axis_field)

    def held(self, centers: np.ndarray, angles: np.ndarray) -> np.ndarray:
        """The field's angle at ``centers``, turned by a multiple of pi to lie nearest ``angles``.

        The field is an axis (modulo pi); of its two directions a moving tile
        keeps the one nearer its own, so it never flips half a turn.
        """
        field_angle = self.fixed_angles(centers)
        return field_angle + np.pi * np.rint((np.asarray(angles, dtype=np.float64) - field_angle) / np.pi)

    def from_charts(self, charts, centers2d, angles2d):
        poses = super().from_charts(charts, centers2d, angles2d)
        if not self.fixes_angles:
            return poses
        return [(c, self.held(c, a)) for c, a in poses]

    def blend(self, centers, angles, new_centers, new_angles, t):
        c, a = super().blend(centers, angles, new_centers, new_angles, t)
        return (c, self.held(c, a)) if self.fixes_angles else (c, a)

    def barrier_samples(self, spacing: float) -> np.ndarray:
        """Samples of the outline's rings and, once, of every feature line (a two-sided barrier, section 5.3).

        The slits' two sides lie a five-hundredth of a tile apart; sampling their
        centre line instead of both sides halves the barrier points of the
        partition without letting a tile's samples between them. Made once per
        spacing (the engine asks at every step).
        """
        if spacing not in self._samples:
            if self.features is None:
                samples = super().barrier_samples(spacing)
            else:
                rings = PlaneDomain(self.outline, name=self.name).barrier_samples(spacing)
                lines = shapely.segmentize(shapely.intersection(self.features, self.outline), spacing)
                points = shapely.get_coordinates(lines)
                samples = np.vstack([rings, np.unique(points, axis=0)]) if len(points) else rings
            samples.flags.writeable = False
            self._samples[spacing] = samples
        return self._samples[spacing]

    def conflicts(self, polygons, among: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """The plane's exact check; with soft barriers, tiles reaching across one count as outside too.

        A tile across a soft barrier (:meth:`BarrierRegions.across`) is
        refused as one leaving the domain is: the engine pulls it back, or
        undoes the move that put it there.
        """
        pairs, outside = super().conflicts(polygons, among)
        if self.regions is None:
            return pairs, outside
        polys = np.asarray(polygons, dtype=object)
        subjects = np.arange(len(polys)) if among is None else np.flatnonzero(among)
        return pairs, np.union1d(outside, subjects[self.regions.across(polys[subjects])])

    def initial_positions(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """Blue-noise positions at least :data:`BARRIER_CLEARANCE` tile sizes inside the domain and off soft barriers.

        A tile started on a barrier slit has its samples on both sides of it
        and its cell split in two, and cannot grow out of it; so tiles start
        clear of the slits (parts too small for that keep their full extent).
        Soft barriers do not split cells, but the exact check would refuse a
        tile started across one (:meth:`conflicts`): tiles start
        :data:`SOFT_CLEARANCE` tile sizes off them.
        """
        size = float(np.sqrt(self.area / max(n, 1)))
        parts = [p.buffer(-BARRIER_CLEARANCE * size) for p in self.polygons]
        inner = shapely.union_all([q if q.area > 0.05 * p.area else p for p, q in zip(self.polygons, parts)])
        if self.regions is not None:
            clear = shapely.difference(inner, self.regions.lines.buffer(SOFT_CLEARANCE * size))
            inner = clear if clear.area > 0.05 * inner.area else inner
        return self.spread(inner, n, rng)

    def size_field(self, centers: np.ndarray) -> np.ndarray:
        centers = np.asarray(centers, dtype=np.float64)
        if self.size_grid is None:
            return np.ones(len(centers))
        # bilinear at (row, col) = (y, x), nearest pixel beyond the border
        return map_coordinates(self.size_grid, [centers[:, 1], centers[:, 0]], order=1, mode="nearest")


def image_domain(image: np.ndarray, tile_size: float, *, mask: np.ndarray | None = None, features: float = 0.25,
                 adaptive: float = 0.0, barriers: str = "soft", orient: str = "free", seed: int = 0,
                 name: str = "image") -> ImageDomain:
    """The domain of an image mosaic.

    Parameters
    ----------
    image : (rows, cols, 3) uint8 RGB
    tile_size : float
        Tile size in pixels (square root of the area per tile).
    mask : (rows, cols) bool, optional
        Fill only these pixels (default: the whole picture).
    features : float in [0, 1]
        Barrier strength; 0 turns feature barriers off.
    adaptive : float in [0, 1]
        How much smaller tiles get where the picture has detail; 0 uniform.
    barriers : {"soft", "slits"}
        Barrier samples, smoothed at tile scale (:data:`SOFT_SMOOTHING`),
        with the exact check's refusal of tiles across them (soft, the
        default), or strong boundaries cut out of the domain (hard).
    orient : {"free", "edges"}
        ``edges``: the domain holds every tile at the picture's orientation
        field (:func:`~mosaic2d.picture.flow.edge_field`, seeded by ``seed``).

    Raises
    ------
    GeometryError
        If the mask has no foreground.
    ValueError
        On an unknown ``barriers`` or ``orient``.
    """
    if barriers not in BARRIER_KINDS:
        raise ValueError(f"barriers must be one of {BARRIER_KINDS}, got {barriers!r}")
    if orient not in ORIENTATIONS:
        raise ValueError(f"orient must be one of {ORIENTATIONS}, got {orient!r}")
    from ..plane import from_mask

    rows, cols = image.shape[:2]
    geometry = box(0.0, 0.0, float(cols), float(rows))
    if mask is not None:
        # mask contours trace pixel centres; the domain is the mask's pixels' union within the picture
        geometry = from_mask(mask, name=name).geometry.buffer(0.5, join_style="mitre").intersection(geometry)
    outline, slits, regions = geometry, None, None
    if features > 0:
        labels = segment_regions(image, tile_size, features)
        if barriers == "soft":
            slits = region_boundaries(labels, max(BOUNDARY_TOLERANCE, SOFT_SMOOTHING * tile_size))
            regions = BarrierRegions(labels, region_boundaries(labels)) if not slits.is_empty else None
        else:
            slits = region_boundaries(labels)
    if slits is not None and barriers == "slits":
        geometry = shapely.difference(geometry, slits.buffer(0.5 * SLIT_WIDTH * tile_size))
        geometry = shapely.make_valid(geometry)
        geometry = shapely.union_all([p for p in shapely.get_parts(geometry) if p.geom_type == "Polygon"
                                      and p.area >= 0.25 * tile_size ** 2])
    if geometry.is_empty:
        raise GeometryError("nothing of the picture is left to fill", name)
    grid = None
    if adaptive > 0:
        grid = detail_size_field(image, tile_size, adaptive)
        inside = _inside_pixels(geometry, grid.shape)
        grid = grid * np.sqrt(np.mean(grid[inside] ** -2.0))
    axes = edge_field(image, tile_size, seed=seed) if orient == "edges" else None
    return ImageDomain(geometry, name=name, size_grid=grid, outline=outline, features=slits, axis_field=axes,
                       barriers=barriers, regions=regions)


def _inside_pixels(geometry, shape) -> np.ndarray:
    """Pixels whose centre lies in ``geometry`` or on its boundary, ``(rows, cols) bool``."""
    rows, cols = shape
    y, x = np.mgrid[0:rows, 0:cols]
    return shapely.intersects_xy(geometry, x.ravel(), y.ravel()).reshape(shape)
