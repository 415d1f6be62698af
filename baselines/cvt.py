"""CVT tile-packing baselines: Animosaics (Smith et al. 2005) and Fritzsche et al. 2005.

Both are run as Hu et al. 2016 ran them for their comparison (section 7.2,
Fig. 13b-c): each iteration computes a Voronoi tessellation of the domain
with the polygonal tiles themselves as sites, moves every tile to the
centroid of its cell, and re-orients it so that its principal direction
matches

- the orientation of the closest domain boundary (Animosaics [24]), or
- the principal direction of its own Voronoi cell (Fritzsche et al. [40]);

principal directions are estimated by principal component analysis (area
second moments). At the end every tile is scaled up until it touches the
boundary of its Voronoi cell. The two methods share one relaxation loop,
:func:`cvt_pack`, parameterised by the re-orientation rule.

Notes
-----
Tile size during the relaxation. Both originals relax tiles of one fixed,
user-given size (Lloyd's method generalised to shapes, after Hiller et al.
2003); neither resizes a tile from one iteration to the next, and Hu et al.
add a single scaling step at the end "to improve the coverage rate". Here
every tile is relaxed at the nominal size sqrt(area / n) (the engine's
desired size), except that a tile is shrunk where it would not fit its next
cell, because the exact polygon-site diagram needs disjoint sites (the
originals' distance-field rendering tolerates overlaps; ours cannot: run
literally at the nominal size with overlaps, cells fragment and coverage
collapses to 9% on ``convex``). A shrunk tile keeps its smaller size, so
sizes never grow during the relaxation and the loop converges (see
:func:`cvt_pack` for the measured curve). Re-fitting every tile to its cell
in every iteration instead would let tiles grow into any free room: that is
the engine's own relaxation (Algorithm 2) with the CVT moves, not a CVT
baseline, and it does not converge.

Sites much smaller than their cells cannot give the paper's figures: with
point-like sites the cells tend to regular hexagons, and scaling alone fits
a ``convex`` tile into a unit regular hexagon to 53-54% of its area
(``stones``: 51-53%), whatever its orientation; at 10% of the nominal size
(the engine's initial layout) we measured Animosaics 49.5 / 48.7% and
Fritzsche 56.0 / 54.9% (``convex`` / ``stones``), far below Fig. 13. The
paper's 60-68% need tiles big enough for the cells to follow their shapes.

With these defaults (``mosaicist compare cvt``, 400 tiles in ``square``)
Animosaics covers 65.6 / 62.9% and Fritzsche 71.1 / 69.8% (``convex`` /
``stones``; seeds 0-2 stay within 0.6 points: 65.4-65.6 / 62.9-63.5 and
71.0-71.4 / 69.8-70.4), against 60.9 / 68.1 and 59.7 / 64.8 in Fig. 13.

Fritzsche et al.'s tool also lets the user resize tiles, but Hu et al.
describe one relaxation for both methods, differing only in the
orientation rule, with the final scaling their own addition; so Fritzsche
gets no per-cell scaling inside the loop here either.

Remaining deviation from Fig. 13 (see the table in :func:`cvt_pack`):
Fritzsche lands above Animosaics by 4-8 points in every configuration we
tried (site size 0.1-1.0 of nominal, 5-60
iterations, 64 or 128 samples, n = 100 or 400, square or disk, both tile
sets), whereas Fig. 13 has Animosaics ahead by 1.2 and 3.3 points.
Aligning a tile with its own cell's principal axis fits it better for the
final scale-to-cell step, so no relaxation parameter reverses the order.
The likely causes are what section 7.2 does not state: the tile sets (ours
are equally elongated, median PCA aspect 1.53 for ``convex`` and 1.49 for
``stones``, whereas the paper's second set covers 5-7 points more than its
first with both CVT methods), the domain, or details of their
implementation (the order of re-orienting and moving, how the cell's
principal direction is computed: with the PCA of the cell's vertices
instead of its area Fritzsche drops only 0.6-1.2 points).
"""

from __future__ import annotations

from typing import Callable

import numpy as np
import shapely

from mosaic2d.engine.placement import TileState, initial_state, tile_count
from mosaic2d.errors import InputError, InvariantError
from mosaic2d.layout import Layout
from mosaic2d.progress import Progress, ensure
from mosaic2d.tiles import TileSet

from .polygon_voronoi import SAMPLES_PER_SITE, Moments, moments, polygon_voronoi

#: Default iteration cap of the relaxation.
ITERATIONS = 100
#: Convergence: stop once the RMS tile-centre move of an iteration is below this fraction of the nominal size.
TOLERANCE = 0.005
#: Tile size during the relaxation, as a fraction of the nominal size sqrt(area / n).
SITE_SCALE = 1.0
#: Relative gap kept between a relaxing tile and its cell, so samples of neighbouring sites never coincide.
SITE_GAP = 1e-3
#: Bisection steps of the fit-in-cell scaling (geometric, from 1e-6 of the upper bound).
FIT_STEPS = 24

#: ``rule(domain, cells, cell_moments, centers) -> (n,) axis angle`` the tile's principal axis must take.
OrientationRule = Callable[[object, np.ndarray, Moments, np.ndarray], np.ndarray]


def nearest_boundary_axis(domain, cells, cell_moments: Moments, centers: np.ndarray) -> np.ndarray:
    """Animosaics rule: direction of the domain boundary segment closest to each centre."""
    segs = [(r, np.roll(r, -1, axis=0)) for r in domain.rings()]
    a = np.vstack([s[0] for s in segs])
    d = np.vstack([s[1] for s in segs]) - a
    best = np.full(len(centers), np.inf)
    axis = np.zeros(len(centers))
    step = max(1, 2_000_000 // max(len(centers), 1))
    for lo in range(0, len(a), step):
        aa, dd = a[lo:lo + step], d[lo:lo + step]
        rel = centers[:, None, :] - aa[None]
        t = np.clip((rel * dd[None]).sum(-1) / np.maximum((dd * dd).sum(-1), 1e-300)[None], 0.0, 1.0)
        dist = np.linalg.norm(rel - t[..., None] * dd[None], axis=-1)
        k = dist.argmin(axis=1)
        rows = np.arange(len(centers))
        closer = dist[rows, k] < best
        best[closer] = dist[rows, k][closer]
        axis[closer] = np.arctan2(dd[k, 1], dd[k, 0])[closer]
    return axis


def cell_axis(domain, cells, cell_moments: Moments, centers: np.ndarray) -> np.ndarray:
    """Fritzsche et al. rule: principal (major PCA) axis of each tile's Voronoi cell."""
    return cell_moments.major_axis_angle()


def _outlines(verts: list[np.ndarray], owner: np.ndarray, centers, angles, scales) -> np.ndarray:
    """Flat tile vertices ``c + s R(a) v`` for every tile (``verts`` already concatenated)."""
    cos, sin = np.cos(angles)[owner], np.sin(angles)[owner]
    v = verts * scales[owner, None]
    return np.c_[cos * v[:, 0] - sin * v[:, 1], sin * v[:, 0] + cos * v[:, 1]] + centers[owner]


def fit_scales(cells, shapes: list[np.ndarray], centers: np.ndarray, angles: np.ndarray,
               upper: np.ndarray, steps: int = FIT_STEPS) -> np.ndarray:
    """Largest scale in ``(0, upper]`` (to bisection precision) at which each tile lies in its cell.

    Geometric bisection on the scale about the tile's centre; the returned
    scale always passed the exact containment test ``cell.covers(tile)``, so
    tiles never leave their cells. Centres must lie inside their cells.
    """
    verts = np.vstack(shapes)
    owner = np.repeat(np.arange(len(shapes)), [len(v) for v in shapes])

    def fits(s):
        ring = shapely.linearrings(_outlines(verts, owner, centers, angles, s), indices=owner)
        return shapely.covers(cells, shapely.polygons(ring))

    lo, hi = upper * 1e-6, upper.astype(float).copy()
    if not fits(lo).all():
        raise InvariantError("a tile centre is not inside its cell")
    ok = fits(hi)
    lo = np.where(ok, hi, lo)
    todo = ~ok
    for _ in range(steps):
        if not todo.any():
            break
        mid = np.where(todo, np.sqrt(lo * hi), lo)
        good = fits(mid)
        lo = np.where(todo & good, mid, lo)
        hi = np.where(todo & ~good, mid, hi)
    return lo


def _inside_centers(cells, points: np.ndarray) -> np.ndarray:
    """``points``, except those outside their cell, replaced by a point on the cell's surface."""
    out = ~shapely.contains_xy(cells, points[:, 0], points[:, 1])
    if out.any():
        points = points.copy()
        points[out] = shapely.get_coordinates(shapely.point_on_surface(cells[out]))
    return points


def cvt_pack(domain, tiles: TileSet, rule: OrientationRule, *, method: str, n: int | None = None, seed: int = 0,
             progress: Progress | None = None, iterations: int = ITERATIONS, tol: float = TOLERANCE,
             site_scale: float = SITE_SCALE, samples: int = SAMPLES_PER_SITE) -> Layout:
    """Centroidal Voronoi relaxation with polygon sites, then scale-to-cell (Hu et al. section 7.2).

    Parameters
    ----------
    domain : PlaneDomain
    tiles : TileSet
    rule : OrientationRule
        Axis each tile's principal direction is turned to, per iteration.
    method : str
        Name recorded in the layout.
    n : int, optional
        Number of tiles (default: domain area / mean tile area, section 5.1).
    seed : int
        Seeds the initial placement, the engine's (section 5.1), so all
        methods start from the same layout.
    iterations : int
        Iteration cap.
    tol : float
        Convergence threshold: the loop stops when the RMS centre move of an
        iteration is below ``tol`` times the nominal size sqrt(area / n).
        The largest single move does not settle: a few tiles keep flipping
        between two alignments (nearest side, or the cell axis of a nearly
        round cell), so the RMS move levels off near 0.004. Final coverage
        against iterations, 400 tiles in ``square``:

        ==========================  ====  ====  ====  ====  ====  ====
        iterations                     1     5    10    20    40    60
        ==========================  ====  ====  ====  ====  ====  ====
        Animosaics ``convex``       53.2  59.7  62.1  64.0  66.0  66.4
        Animosaics ``stones``       51.0  57.9  60.4  62.3  63.2  63.9
        Fritzsche ``convex``        62.4  68.1  69.5  71.0  71.3  72.1
        Fritzsche ``stones``        59.7  66.4  67.8  69.1  70.3  70.9
        ==========================  ====  ====  ====  ====  ====  ====

        The default 0.005 stops after 20-35 iterations, within about a point
        of the 60-iteration figure; the earlier 0.02 stopped after 4-8, when
        coverage was still rising by 1-2 points every 5 iterations.
    site_scale : float
        Tile size during the relaxation, as a fraction of the nominal size
        (see module notes).
    samples : int
        Outline samples per tile for the polygon-site Voronoi diagram.

    Notes
    -----
    Deviations from Smith et al. and Fritzsche et al., and what they cost:

    - The polygon-site Voronoi diagram is the merged point Voronoi diagram of
      ``samples`` outline samples per tile (:mod:`baselines.polygon_voronoi`),
      not a GPU distance-cone rendering (Animosaics) nor a pixel-based one;
      it is an exact partition, so the result is overlap-free by
      construction, and approximates the true diagram to the sample spacing.
      Coarse samples make the bisector between two nearly touching tiles
      zigzag into their gap; tiles keep a gap to their neighbours, and 128
      samples give the same coverage as 64 (Animosaics ``convex``: 65.6% both).
    - Tiles are shrunk where they would not fit their next cell (less a
      relative gap ``SITE_GAP``), so the sites never overlap and their
      Voronoi diagram stays defined; the originals keep every tile at the
      user's size (module notes).
    - A cell whose centroid lies outside it (possible for concave tiles)
      receives its tile at a point inside the cell instead.
    - A tile's principal axis is undirected, so of the two turns that align
      it the one closer to its current angle is taken.
    - Both start from the engine's initial placement (blue noise, round
      robin shapes, random angles), which neither original prescribes.

    Sensitivity of the two rows (final coverage %, ``convex`` / ``stones``,
    seed 0; Fig. 13: Animosaics 60.9 / 68.1, Fritzsche 59.7 / 64.8):

    ===============================================  ===========  ===========
    configuration                                    Animosaics   Fritzsche
    ===============================================  ===========  ===========
    fixed 0.1 x nominal (initial layout), tol 0.02   49.5 / 48.7  56.0 / 54.9
    fixed 0.1 x nominal, 60 iterations               51.9 / -     56.6 / -
    site_scale 0.5, tol 0.02                         56.0 / 55.6  62.5 / 61.6
    tol 0.01                                         62.9 / 61.8  69.0 / 67.4
    tol 0.005 (default)                              65.6 / 62.7  71.1 / 69.9
    tol 0.01, n = 100                                61.9 / 61.8  68.6 / 66.3
    tol 0.01, disk of area 400                       62.8 / 60.7  70.4 / 69.1
    Fritzsche axis = PCA of cell vertices, tol 0.01  -            67.8 / 66.8
    ===============================================  ===========  ===========

    Fritzsche stays 4-8 points above Animosaics in every row.
    """
    if iterations < 1 or not site_scale > 0 or not tol >= 0:
        raise InputError("iterations must be >= 1, site_scale > 0 and tol >= 0", method)
    progress = ensure(progress)
    n = tile_count(domain, n)
    rng = np.random.default_rng(seed)
    state = initial_state(domain, tiles, n, rng)
    size = np.sqrt(domain.area / n)
    tile_axis = moments([t.polygon for t in tiles]).major_axis_angle()
    shapes = [tiles[int(k)].vertices for k in state.shape]

    def outlines(s: TileState) -> list[np.ndarray]:
        return [np.asarray(p.exterior.coords)[:-1] for p in s.polygons(domain, tiles)]

    progress.stage(f"{method} relaxation", total=iterations)
    converged, done, cells = False, 0, None
    cap = np.full(n, site_scale * size)
    for done in range(1, iterations + 1):
        cells = polygon_voronoi(outlines(state), domain.geometry, samples)
        cm = moments(cells)
        centers = _inside_centers(cells, cm.centroid)
        target = rule(domain, cells, cm, centers) - tile_axis[state.shape]
        angles = target + np.pi * np.round((state.angles - target) / np.pi)
        cap = fit_scales(cells, shapes, centers, angles, cap)  # a shrunk tile keeps its smaller size
        scales = (1.0 - SITE_GAP) * cap
        dist = np.linalg.norm(centers - state.centers, axis=1)
        move = float(np.sqrt(np.mean(dist**2)))
        state = TileState(state.shape, centers, angles, scales)
        progress.advance(move=move / size, maxmove=float(dist.max()/size), cov=float((scales**2).sum()/domain.area))
        if move < tol * size:
            converged = True
            break
    cells = polygon_voronoi(outlines(state), domain.geometry, samples)
    relaxed = float((state.scales**2).sum() / domain.area)
    upper = np.sqrt(shapely.area(cells))
    state = state.with_(scales=fit_scales(cells, shapes, state.centers, state.angles, upper))
    progress.close()
    params = {"n": n, "iterations": iterations, "tol": tol, "site_scale": site_scale, "samples": samples}
    stats = {"iterations": done, "converged": converged, "coverage_before_scaling": relaxed}
    return state.to_layout(domain, tiles, method=method, seed=seed, params=params, stats=stats)


def animosaics(domain, tiles: TileSet, *, n: int | None = None, seed: int = 0, progress: Progress | None = None,
               **options) -> Layout:
    """Animosaics-style CVT packing (Smith, Liu, Klein 2005, as in Hu et al. Fig. 13b).

    Tiles are aligned with the closest domain boundary; see :func:`cvt_pack`
    for the loop, its options and its deviations.
    """
    return cvt_pack(domain, tiles, nearest_boundary_axis, method="animosaics", n=n, seed=seed, progress=progress,
                    **options)


def fritzsche(domain, tiles: TileSet, *, n: int | None = None, seed: int = 0, progress: Progress | None = None,
              **options) -> Layout:
    """Fritzsche, Hellwig, Hiller, Deussen 2005 CVT packing (as in Hu et al. Fig. 13c).

    Tiles are aligned with the principal axis of their Voronoi cell; see
    :func:`cvt_pack` for the loop, its options and its deviations.
    """
    return cvt_pack(domain, tiles, cell_axis, method="fritzsche", n=n, seed=seed, progress=progress, **options)
