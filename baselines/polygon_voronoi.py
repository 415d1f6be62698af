"""Voronoi diagram of polygon sites in a planar domain, and area moments of regions.

Used by the CVT baselines (:mod:`baselines.cvt`): Smith et al. 2005 and
Fritzsche et al. 2005 both tessellate the domain with the *tiles* as Voronoi
sites (Hu et al. 2016, section 7.2), not their centre points.

Method: every site's outline is sampled densely, the ordinary point Voronoi
diagram of all samples is computed (Qhull, through
:class:`scipy.spatial.Voronoi`), the cells of one polygon's samples are
merged, and each merged cell is clipped to the domain. A point's nearest sample
converges to its nearest point on the nearest outline as the sampling gets
denser, so the merged cells converge to the exact polygon-site Voronoi
regions; this is also how Hu et al. approximate their partition (section
5.2).

Why vector rather than raster (a distance transform of the rasterised
tiles): the cells must partition the domain *exactly* so that tiles scaled to
fit their own cells can never overlap one another nor leave the domain, and
:func:`mosaic2d.invariants.validate` checks exact polygons. Sample cells clipped
to the domain form an exact partition (to floating-point round-off, far
below the overlap tolerance of the checks); pixel cells would not. Qhull
rather than GEOS's Voronoi builder: GEOS returned self-intersecting cells for
near-cocircular samples of tiles that nearly touch.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely
from scipy.spatial import Voronoi

from mosaic2d.geometry import resample_ring

#: Outline samples per site unless a site has more vertices than this.
SAMPLES_PER_SITE = 64


@dataclass(frozen=True)
class Moments:
    """Area moments of ``n`` regions.

    Attributes
    ----------
    area : (n,) float
    centroid : (n, 2) float
    covariance : (n, 2, 2) float
        Central second moments divided by the area (the covariance of a
        uniform distribution on the region).
    """

    area: np.ndarray
    centroid: np.ndarray
    covariance: np.ndarray

    def major_axis_angle(self) -> np.ndarray:
        """Direction of the principal (largest-variance) axis, radians in ``(-pi/2, pi/2]``."""
        c = self.covariance
        return 0.5 * np.arctan2(2.0 * c[:, 0, 1], c[:, 0, 0] - c[:, 1, 1])


def moments(geoms) -> Moments:
    """Area, centroid and covariance of each polygonal geometry (holes and parts allowed).

    Vectorised Green's-theorem sums over every ring, after orienting
    exteriors counter-clockwise and holes clockwise so that signed ring
    integrals add up to the region's integrals.
    """
    geoms = shapely.orient_polygons(np.asarray(geoms, dtype=object), exterior_cw=False)
    n = len(geoms)
    rings, owner = shapely.get_rings(geoms, return_index=True)
    coords, ring_of = shapely.get_coordinates(rings, return_index=True)
    # shift each geometry to a local origin for precision
    ref = shapely.get_coordinates(shapely.centroid(shapely.envelope(geoms)))
    pt_owner = owner[ring_of]
    p = coords - ref[pt_owner]
    # consecutive vertex pairs within each closed ring (rings repeat their first point)
    same = ring_of[:-1] == ring_of[1:]
    a, b = p[:-1][same], p[1:][same]
    who = pt_owner[:-1][same]
    cross = a[:, 0] * b[:, 1] - b[:, 0] * a[:, 1]

    def total(values):
        return np.bincount(who, weights=values * cross, minlength=n)

    area = total(np.full(len(a), 0.5))
    sx = total((a[:, 0] + b[:, 0]) / 6.0)
    sy = total((a[:, 1] + b[:, 1]) / 6.0)
    sxx = total((a[:, 0] ** 2 + a[:, 0] * b[:, 0] + b[:, 0] ** 2) / 12.0)
    syy = total((a[:, 1] ** 2 + a[:, 1] * b[:, 1] + b[:, 1] ** 2) / 12.0)
    sxy = total((a[:, 0] * b[:, 1] + 2 * a[:, 0] * a[:, 1] + 2 * b[:, 0] * b[:, 1] + b[:, 0] * a[:, 1]) / 24.0)
    safe = np.where(area > 0, area, 1.0)
    cx, cy = sx / safe, sy / safe
    cov = np.empty((n, 2, 2))
    cov[:, 0, 0] = sxx / safe - cx**2
    cov[:, 1, 1] = syy / safe - cy**2
    cov[:, 0, 1] = cov[:, 1, 0] = sxy / safe - cx * cy
    return Moments(area, np.c_[cx, cy] + ref, cov)


def sample_outlines(outlines: list[np.ndarray], samples: int = SAMPLES_PER_SITE) -> tuple[np.ndarray, np.ndarray]:
    """Points along every outline and the outline each belongs to, ``((m, 2), (m,))``."""
    pts = [resample_ring(v, max(samples, len(v))) for v in outlines]
    owner = np.repeat(np.arange(len(pts)), [len(q) for q in pts])
    return np.vstack(pts), owner


def _point_cells(points: np.ndarray, frame: float) -> np.ndarray:
    """Bounded Voronoi cells of ``points`` as polygons, ``(m,)`` (Qhull).

    Eight far-away guard points bound every cell. Each cell is convex and
    contains its generator, so sorting its vertices by angle about the
    generator orders them; neighbouring cells share Qhull's vertex
    coordinates exactly, so cells of one site merge by exact noding.
    """
    centre = points.mean(axis=0)
    phi = np.arange(8) * np.pi / 4
    guard = centre + 10.0 * frame * np.c_[np.cos(phi), np.sin(phi)]
    vor = Voronoi(np.vstack([points, guard]))
    regions = [vor.regions[r] for r in vor.point_region[:len(points)]]
    owner = np.repeat(np.arange(len(points)), [len(r) for r in regions])
    idx = np.fromiter((v for r in regions for v in r), dtype=np.int64, count=len(owner))
    xy = vor.vertices[idx]
    rel = xy - points[owner]
    order = np.lexsort((np.arctan2(rel[:, 1], rel[:, 0]), owner))
    return shapely.polygons(shapely.linearrings(xy[order], indices=owner[order]))


def polygon_voronoi(outlines: list[np.ndarray], domain, samples: int = SAMPLES_PER_SITE) -> np.ndarray:
    """Voronoi regions of polygon sites inside ``domain`` (see module notes).

    Parameters
    ----------
    outlines : list of (k, 2) float
        Site polygons (pairwise disjoint).
    domain : shapely Polygon or MultiPolygon
        The region to partition.
    samples : int
        Outline samples per site (at least each site's vertex count).

    Returns
    -------
    (n,) object array of shapely geometries
        Region of each site; together they partition ``domain``.
    """
    pts, owner = sample_outlines(outlines, samples)
    minx, miny, maxx, maxy = domain.bounds
    cells = _point_cells(pts, max(maxx - minx, maxy - miny))
    bounds = np.searchsorted(owner, np.arange(len(outlines) + 1))
    merged = np.asarray([shapely.coverage_union_all(cells[bounds[i]:bounds[i + 1]]) for i in range(len(outlines))],
                        dtype=object)
    cross = ~shapely.within(merged, domain)
    merged[cross] = shapely.intersection(merged[cross], domain)
    return merged
