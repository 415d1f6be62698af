"""Hausner 2001, "Simulating decorative mosaics": square tiles by a Manhattan-metric CVT.

The method (Hausner, SIGGRAPH 2001, sections 3-4; summarised by Liu et al.
2010, section 2):

1. Feature edges (user-drawn in the original; here an optional mask, else
   Canny edges of the image) give an orientation field: the direction of the
   gradient of their Euclidean distance transform.
2. ``N`` random sites are relaxed into a centroidal Voronoi diagram in which
   the distance from a site is the Manhattan distance measured in a frame
   turned 45 degrees from the site's own orientation. Its level sets are
   squares with sides along the orientation (Hausner's rotated square
   pyramids), so cells come out square and aligned with the field. Feature
   edge pixels belong to no cell, so no tile straddles an edge.
3. One square tile per cell, centred at the site and turned by the field
   there, coloured with the mean colour of the image under it.
"""

from __future__ import annotations

import numpy as np
import shapely
from scipy import ndimage as ndi

from mosaic2d.errors import InputError
from mosaic2d.layout import Layout, PlacedTile
from mosaic2d.picture.colour import colour_means
from mosaic2d.plane import rectangle
from mosaic2d.progress import Progress, ensure

#: Iteration cap of the CVT.
ITERATIONS = 40
#: Convergence: stop once the RMS site move of an iteration is below this fraction of the cell spacing.
TOLERANCE = 0.01
#: Default grout: the cell spacing is the tile size plus this many pixels (one pixel: the thinnest grout the
#: pixel grid can show; with none, every pair of neighbouring tiles would overlap and have to shrink).
GAP = 1.0
#: Window half-width, in cell spacings, over which each site's distance pyramid is rendered.
WINDOW = 2.0
#: Canny smoothing for the default feature edges, as a fraction of the tile size (see hausner_mosaic notes).
CANNY_SIGMA = 0.5
#: Tiles with a smaller half-side (pixels) after edge clearance and overlap removal are dropped.
MIN_HALF = 0.5
#: Bisection halvings of the pairwise overlap removal (factor precision 2^-20).
SEPARATE_STEPS = 20
#: Intersection area (px^2) above which two squares count as overlapping.
OVERLAP_AREA = 0.0


def default_edges(image: np.ndarray, sigma: float = 3.0) -> np.ndarray:
    """Canny edges of the image's luminance, ``(rows, cols) bool`` (stands in for user-drawn edges)."""
    from skimage.color import rgb2gray
    from skimage.feature import canny

    return canny(rgb2gray(image), sigma=sigma)


def orientation_field(edges: np.ndarray) -> np.ndarray:
    """Tile angle per pixel, ``(rows, cols)`` in ``[0, pi/2)``: direction of grad(distance to edges).

    Squares look the same every quarter turn, so angles are reduced mod pi/2.
    Without any edge pixel the field is 0 everywhere.
    """
    if not edges.any():
        return np.zeros(edges.shape)
    dist = ndi.distance_transform_edt(~edges)
    gy, gx = np.gradient(dist)
    return np.mod(np.arctan2(gy, gx), np.pi / 2)


def _window(radius: int) -> np.ndarray:
    r = np.arange(-radius, radius + 1)
    return np.stack(np.meshgrid(r, r, indexing="ij"), -1).reshape(-1, 2)  # (row, col) offsets


def _frame(sites: np.ndarray, angles: np.ndarray, off: np.ndarray, shape):
    """Pixel (flat index, in-image flag) at one window offset, and its Chebyshev distance in each site's frame."""
    rows, cols = shape
    r = np.floor(sites[:, 1]).astype(np.int64) + off[0]
    c = np.floor(sites[:, 0]).astype(np.int64) + off[1]
    inside = (r >= 0) & (r < rows) & (c >= 0) & (c < cols)
    dx, dy = c + 0.5 - sites[:, 0], r + 0.5 - sites[:, 1]
    cos, sin = np.cos(angles), np.sin(angles)
    u, v = cos * dx + sin * dy, -sin * dx + cos * dy
    return np.where(inside, r * cols + c, 0), inside, np.maximum(np.abs(u), np.abs(v))


def assign(sites: np.ndarray, angles: np.ndarray, usable: np.ndarray, radius: int) -> tuple[np.ndarray, np.ndarray]:
    """Manhattan-metric Voronoi labels of the usable pixels (z-buffered pyramids).

    Returns ``(label, dist)``, flat per pixel: the nearest site (-1 where
    unusable or out of every window) and the Chebyshev distance to it in its
    frame (= Manhattan distance in the 45-degree frame over sqrt 2). Ties go
    to the lower site index.
    """
    key = np.full(usable.size, np.iinfo(np.int64).max, dtype=np.int64)
    flat = usable.ravel()
    ids = np.arange(len(sites), dtype=np.int64)
    for off in _window(radius):
        pix, inside, cheb = _frame(sites, angles, off, usable.shape)
        ok = inside & flat[pix]
        # distance quantised to 2^-16 px in the high bits, site index in the low 24 bits
        np.minimum.at(key, pix[ok], (np.round(cheb[ok] * 65536).astype(np.int64) << 24) | ids[ok])
    hit = key != np.iinfo(np.int64).max
    label = np.where(hit, key & ((1 << 24) - 1), -1)
    dist = np.where(hit, (key >> 24) / 65536.0, np.inf)
    return label, dist


def free_half_side(sites: np.ndarray, angles: np.ndarray, blocked: np.ndarray, radius: int) -> np.ndarray:
    """Per site: Chebyshev distance (own frame) to the nearest blocked pixel centre.

    ``blocked`` is a flat bool per pixel (feature-edge pixels); pixels
    outside the image are blocked too. Beyond the window the distance is
    capped at ``radius``.
    """
    rows_cols = blocked.shape
    flat = blocked.ravel()
    best = np.full(len(sites), float(radius))
    for off in _window(radius):
        pix, inside, cheb = _frame(sites, angles, off, rows_cols)
        hit = ~inside | flat[pix]
        best = np.where(hit, np.minimum(best, cheb), best)
    return best


def _squares(sites: np.ndarray, angles: np.ndarray, half: np.ndarray) -> np.ndarray:
    """Shapely squares of half-side ``half`` centred at the sites, turned by ``angles``, ``(n,)``."""
    corners = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])
    c, s = np.cos(angles)[:, None], np.sin(angles)[:, None]
    x = half[:, None] * corners[None, :, 0]
    y = half[:, None] * corners[None, :, 1]
    xy = np.stack([c * x - s * y + sites[:, None, 0], s * x + c * y + sites[:, None, 1]], -1)
    return shapely.polygons(xy)


def separate(sites: np.ndarray, angles: np.ndarray, half: np.ndarray, steps: int = SEPARATE_STEPS) -> np.ndarray:
    """Shrink overlapping squares about their sites until no two overlap; return the new half-sides.

    Each overlapping pair gets the largest common factor ``f`` (bisection,
    ``steps`` halvings) at which the two squares, both scaled by ``f``, are
    interior-disjoint; every square then takes the smallest factor of its
    pairs. Squares scaled about their own centres only shrink, so every
    pair stays disjoint. Squares that overlap nothing keep their size.
    """
    if len(sites) < 2:
        return half.copy()
    squares = _squares(sites, angles, half)
    i, j = shapely.STRtree(squares).query(squares, predicate="intersects")
    keep = i < j
    i, j = i[keep], j[keep]

    def overlap(f):
        a = _squares(sites[i], angles[i], half[i] * f)
        b = _squares(sites[j], angles[j], half[j] * f)
        return shapely.area(shapely.intersection(a, b)) > OVERLAP_AREA

    bad = overlap(np.ones(len(i)))
    i, j = i[bad], j[bad]
    factor = np.ones(len(sites))
    if not len(i):
        return half.copy()
    lo, hi = np.zeros(len(i)), np.ones(len(i))
    for _ in range(steps):
        mid = 0.5 * (lo + hi)
        over = overlap(mid)
        hi = np.where(over, mid, hi)
        lo = np.where(over, lo, mid)
    np.minimum.at(factor, i, lo)
    np.minimum.at(factor, j, lo)
    return half * factor


def hausner_cvt(usable: np.ndarray, field: np.ndarray, n: int, rng: np.random.Generator, *,
                iterations: int = ITERATIONS, tol: float = TOLERANCE, progress: Progress | None = None):
    """Lloyd relaxation of ``n`` sites under each site's own rotated Manhattan metric (Hausner section 3).

    Parameters
    ----------
    usable : (rows, cols) bool
        Pixels that may belong to a cell (not on a feature edge).
    field : (rows, cols) float
        Orientation field; a site's metric is turned by the field at the site.
    n : int
    rng : numpy Generator
        Draws the initial sites uniformly among the usable pixels.
    iterations, tol
        Cap, and the convergence threshold on the RMS site move as a
        fraction of the cell spacing sqrt(usable area / n).

    Returns
    -------
    sites (n, 2) float (x, y), angles (n,), label (rows*cols,) int, dist (rows*cols,) float,
    radius int, and stats {"iterations", "converged", "rms_move"}.
    """
    progress = ensure(progress)
    rows, cols = usable.shape
    spacing = float(np.sqrt(usable.sum() / n))
    radius = int(np.ceil(WINDOW * spacing))
    cand = np.flatnonzero(usable.ravel())
    pick = np.sort(rng.choice(cand, n, replace=False))
    sites = np.c_[pick % cols + rng.uniform(0, 1, n), pick // cols + rng.uniform(0, 1, n)]
    xs = (np.arange(rows * cols) % cols) + 0.5
    ys = (np.arange(rows * cols) // cols) + 0.5

    def angles_at(s):
        return field[np.clip(s[:, 1].astype(int), 0, rows - 1), np.clip(s[:, 0].astype(int), 0, cols - 1)]

    progress.stage("hausner cvt", total=iterations)
    converged, rms, done = False, np.inf, 0
    for done in range(1, iterations + 1):
        angles = angles_at(sites)
        label, _ = assign(sites, angles, usable, radius)
        own = label >= 0
        count = np.bincount(label[own], minlength=n)
        cx = np.bincount(label[own], weights=xs[own], minlength=n)
        cy = np.bincount(label[own], weights=ys[own], minlength=n)
        nonempty = count > 0
        new = sites.copy()
        new[nonempty] = np.c_[cx, cy][nonempty] / count[nonempty, None]
        rms = float(np.sqrt(np.mean(np.sum((new - sites) ** 2, axis=1))))
        sites = new
        progress.advance(move=rms / spacing)
        if rms < tol * spacing:
            converged = True
            break
    angles = angles_at(sites)
    label, dist = assign(sites, angles, usable, radius)
    stats = {"iterations": done, "converged": converged, "rms_move": rms / spacing}
    return sites, angles, label, dist, radius, stats


def hausner_mosaic(image: np.ndarray, *, tile_size: int = 8, seed: int = 0, progress: Progress | None = None,
                   edges: np.ndarray | None = None, n_tiles: int | None = None, iterations: int = ITERATIONS,
                   tol: float = TOLERANCE, gap: float = GAP, edge_sigma: float | None = None) -> Layout:
    """Hausner's decorative mosaic of an RGB image, in pixel coordinates.

    Parameters
    ----------
    image : (rows, cols, 3) uint8
    tile_size : int
        Tile side in pixels.
    seed : int
        Seeds the random initial sites.
    edges : (rows, cols) bool, optional
        Feature edges (Hausner's user-drawn curves); default Canny edges.
    n_tiles : int, optional
        Number of sites ``N``; default: usable pixels / (tile_size + gap)^2,
        so that the cells have the tile's area plus its grout.
    iterations, tol
        CVT iteration cap and convergence threshold (RMS site move below
        ``tol`` times the cell spacing).
    gap : float
        Grout in pixels: the cell spacing is ``tile_size + gap``.
    edge_sigma : float, optional
        Canny smoothing in pixels for the default edges (default
        ``CANNY_SIGMA * tile_size``).

    Notes
    -----
    Deviations from Hausner 2001, and what they cost:

    - Feature edges default to Canny edges instead of user-drawn curves;
      give ``edges`` to use drawn ones. Hausner's user outlines a few
      salient contours (Liu et al. 2010, Fig. 5c: the tree, the largest
      star, the horizon); Canny at a fixed 3 px on Starry Night marks the
      brush strokes too (3.8% of the pixels at 1200x827), and every edge
      pixel belongs to no cell and clips the tiles near it. The smoothing
      is therefore tied to the tile: sigma = ``CANNY_SIGMA`` x tile size
      (4 px for 8 px tiles), i.e. edges of structures about a tile across,
      the finest a row of tiles can follow (1.3% edge pixels).
    - The cell spacing is the tile size plus ``gap`` pixels of grout
      (default 1, the thinnest the pixel grid shows; Hausner's mosaics have
      thin grout). Smaller cells cost the irregular CVT more collisions
      (see the table).
    - The Voronoi diagram is computed on the pixel grid by z-buffering each
      site's distance pyramid over a window of ``WINDOW`` cell spacings, as
      Hausner did in graphics hardware; pixels out of every window belong to
      no cell (rare: only in large edge-free gaps after the first iteration).
    - Hausner's tiles all have the user's size and may overlap where sites
      are close (his problem statement asks for disjoint squares, his
      method does not guarantee it). Here every tile starts at the user's
      size and is shrunk only where it must be: to clear feature-edge pixels
      and the image border (so no tile straddles an edge, Hausner's intent),
      then pairwise with any neighbour it would overlap
      (:func:`separate`); tiles smaller than ``MIN_HALF`` pixels are
      dropped. An earlier version fitted each tile inside its own Voronoi
      cell instead, which shrank a tile wherever its cell was narrower than
      the tile even with no neighbouring tile there (cells are a grout wider
      than their tiles): on Starry Night (1200x827, tile 8, Canny edges)
      23% of the tiles kept their size and coverage was 45.4%; the
      pairwise rule keeps 43% of them at full size, 49.0% coverage.
    - The tile stands at the cell centroid after the last iteration; the CVT
      stops when the RMS site move is below ``tol`` (1% of the spacing, a
      tenth of a pixel for 8 px tiles: below the resolution of the pixel
      diagram). Running on to 0.3% takes 82 instead of 27 iterations, 3x
      the time, for 1.4 points (table).

    Starry Night resized (cv2 INTER_AREA) to 1200x827, the graph-cut
    framing, tile 8, seed 0:

    ========================================  ======  ========  ==========  =======
    variant                                   tiles   coverage  full size   dropped
    ========================================  ======  ========  ==========  =======
    fit in own cell, Canny 3 px, gap 2        9,179   45.4%     23%         371
    pairwise, Canny 3 px, gap 2               9,179   49.0%     43%         371
    pairwise, Canny 3 px, gap 1               11,400  53.6%     14%         390
    pairwise, Canny 4.5 px, gap 2             9,787   58.2%     57%         68
    pairwise, Canny 6 px, gap 2               9,902   60.1%     64%         10
    pairwise, Canny 6 px, gap 2, tol 0.003    9,903   61.5%     74%         9
    pairwise, Canny 6 px, gap 1               12,224  66.8%     27%         13
    default: pairwise, Canny 4 px, gap 1      11,960  61.4%     18%         134
    ========================================  ======  ========  ==========  =======

    "Dropped" tiles are sites left within about a pixel of an edge, in
    strips between close edges too narrow for a tile. ``mosaicist compare
    cvt`` resizes as suite classic does (cubic when the width is kept):
    11,962 tiles, 61.3%, 130 dropped, 39 s.
    """
    image = np.asarray(image)
    if image.ndim != 3 or image.shape[2] != 3:
        raise InputError(f"expected an RGB image (rows, cols, 3), got shape {image.shape}", "image")
    if tile_size <= 0:
        raise InputError(f"tile size must be positive, got {tile_size}", "--tile-size")
    rows, cols = image.shape[:2]
    given = edges is not None
    if not gap >= 0:
        raise InputError(f"grout must be >= 0 pixels, got {gap}", "gap")
    sigma = CANNY_SIGMA * tile_size if edge_sigma is None else float(edge_sigma)
    edges = np.asarray(edges, dtype=bool) if given else default_edges(image, sigma)
    if edges.shape != (rows, cols):
        raise InputError(f"edge mask shape {edges.shape} differs from the image's {(rows, cols)}", "edges")
    usable = ~edges
    n = n_tiles if n_tiles is not None else int(round(usable.sum() / (tile_size + gap) ** 2))
    if not 1 <= n <= usable.sum():
        raise InputError(f"need between 1 and {int(usable.sum())} tiles, got {n}", "n_tiles")
    field = orientation_field(edges)
    rng = np.random.default_rng(seed)
    sites, angles, label, dist, radius, stats = hausner_cvt(usable, field, n, rng, iterations=iterations, tol=tol,
                                                            progress=progress)
    # Hausner's tiles: side tile_size, centred at the site, turned by the field. A blocked pixel square
    # (feature edge, or outside the image) at own-frame Chebyshev distance d from the site is cleared by a
    # square of half-side h when h <= d - (|cos| + |sin|) / 2; squares that would still overlap a
    # neighbour are then shrunk pairwise until disjoint.
    margin = 0.5 * (np.abs(np.cos(angles)) + np.abs(np.sin(angles)))
    reach = int(np.ceil(tile_size / 2.0 + 2.0))
    room = free_half_side(sites, angles, edges, reach) - margin
    half = separate(sites, angles, np.clip(room, 0.0, tile_size / 2.0))
    keep = half >= MIN_HALF
    # colour: mean of the pixel centres under the tile (the site's pixel if it covers none)
    rgb = image.reshape(-1, 3).astype(np.float64)
    pixels, owner = [], []
    for off in _window(reach):
        pix, inside, cheb = _frame(sites, angles, off, (rows, cols))
        under = np.flatnonzero(inside & (cheb <= half))
        pixels.append(pix[under])
        owner.append(under)
    at_site = rgb[np.clip(sites[:, 1].astype(int), 0, rows - 1) * cols + np.clip(sites[:, 0].astype(int), 0, cols - 1)]
    color = colour_means(rgb[np.concatenate(pixels)], np.concatenate(owner), n, fallback=at_site)
    corners = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])
    tiles = []
    for i in np.flatnonzero(keep):
        c, s = np.cos(angles[i]), np.sin(angles[i])
        poly = half[i] * corners @ np.array([[c, -s], [s, c]]).T + sites[i]
        tiles.append(PlacedTile("square", poly, float(2 * half[i]), float(angles[i]), sites[i].copy(),
                                tuple(int(x) for x in color[i])))
    stats.update({"sites": n, "dropped": int(n - len(tiles)), "edge_pixels": int(edges.sum())})
    params = {"tile_size": tile_size, "n_tiles": n, "iterations": iterations, "tol": tol, "gap": gap,
              "window": WINDOW, "edges": "given" if given else f"canny sigma {sigma:g}"}
    return Layout(rectangle(float(cols), float(rows)), tiles, method="hausner", seed=seed, params=params, stats=stats)
