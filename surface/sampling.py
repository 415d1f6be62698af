"""Initial tile centres on a surface: n blue-noise points by a density (Hu et al. 2016, section 5.1).

The paper samples with the blue-noise method of its reference [33]; here a
stochastic Lloyd relaxation over random surface samples gives a near-uniform
spacing (by the density) and exactly the number of points asked for.
"""

from __future__ import annotations

import numpy as np
import trimesh
from scipy.spatial import cKDTree

from .mesh import closest_point, interpolate


def random_surface_points(mesh: trimesh.Trimesh, m: int, rng: np.random.Generator, density=None
                          ) -> tuple[np.ndarray, np.ndarray]:
    """``m`` independent random points with probability proportional to a linear density.

    Faces are drawn by ``area x largest corner density``, points uniformly in
    the face, and kept with probability ``density(point) / largest corner
    density`` (rejection), so the distribution follows the piecewise-linear
    density exactly.

    Returns
    -------
    face : (m,) int
    bary : (m, 3) float
    """
    area = mesh.area_faces
    corner = None if density is None else np.asarray(density, dtype=np.float64)[np.asarray(mesh.faces)]
    top = np.ones(len(area)) if corner is None else corner.max(axis=1)
    weight = area * top
    faces, barys, have = [], [], 0
    while have < m:
        draw = int(1.2 * (m - have)) + 16
        face = rng.choice(len(area), size=draw, p=weight / weight.sum())
        r1, r2 = rng.random(draw), rng.random(draw)
        s = np.sqrt(r1)
        bary = np.stack([1 - s, s * (1 - r2), s * r2], axis=1)  # uniform in the triangle
        if corner is not None:
            keep = rng.random(draw) * top[face] <= np.einsum("ij,ij->i", bary, corner[face])
            face, bary = face[keep], bary[keep]
        faces.append(face)
        barys.append(bary)
        have += len(face)
    return np.concatenate(faces)[:m], np.concatenate(barys)[:m]


def initial_points(mesh: trimesh.Trimesh, n: int, density=None, rng=None, *, samples_per_point: int = 30,
                   iterations: int = 20) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Exactly ``n`` well-spread surface points following a density.

    Stochastic Lloyd relaxation: start from ``n`` random points drawn by the
    density; in every iteration draw fresh random surface samples, give each
    to its nearest point and move every point to the weighted mean of its
    samples; every 5 iterations and at the end, project the points back onto
    the surface (`mesh.closest_point`).

    Parameters
    ----------
    mesh : trimesh.Trimesh
    n : int
    density : (V,) float, optional
        Tiles per unit area at the vertices (relative; see `sizing.density`),
        interpolated linearly over faces.  Default uniform.
    rng : int, numpy.random.Generator or None
    samples_per_point : int
        Random samples per point and iteration (at least 2,000 in all).
    iterations : int

    Returns
    -------
    points : (n, 3) float
    face : (n,) int
    bary : (n, 3) float

    Notes
    -----
    The paper uses the blue-noise sampler of its reference [33].  Lloyd on
    one fixed set of samples (`mosaic2d.engine.sampling.blue_noise`) stalls in a
    local optimum of that discrete set (on the bunny, n = 2,000: 5th-percentile
    neighbour distance 0.56 of the ideal spacing against 0.74 here); fresh
    samples each iteration avoid that.  Cells are Euclidean Voronoi cells of
    the samples, not geodesic ones: fine while the spacing is smaller than
    the thickness of thin parts.  The samples follow ``rho`` and are weighted by ``rho``
    again: a centroidal Voronoi tessellation of a 2D density ``w`` puts sites with
    a density proportional to ``sqrt(w)``, so the effective ``rho ** 2`` yields
    points with density ``rho``.
    """
    if not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"n must be a positive integer, got {n!r}")
    rng = np.random.default_rng(rng)
    m = max(samples_per_point * n, 2000)
    face, bary = random_surface_points(mesh, n, rng, density)
    sites = _positions(mesh, face, bary)
    for i in range(iterations):
        f, b = random_surface_points(mesh, m, rng, density)
        samples = _positions(mesh, f, b)
        w = np.ones(m) if density is None else interpolate(mesh, density, f, b)
        _, owner = cKDTree(sites).query(samples)
        mass = np.bincount(owner, weights=w, minlength=n)
        moved = np.stack([np.bincount(owner, weights=w * samples[:, k], minlength=n) for k in range(3)], axis=1)
        has = mass > 0
        sites[has] = moved[has] / mass[has, None]
        if i % 5 == 4 or i == iterations - 1:
            sites, face, bary = closest_point(mesh, sites)
    return sites, face, bary


def _positions(mesh: trimesh.Trimesh, face: np.ndarray, bary: np.ndarray) -> np.ndarray:
    return np.einsum("ij,ijk->ik", bary, mesh.triangles[face])


def spacing_quality(mesh: trimesh.Trimesh, points, face, bary, density=None) -> dict:
    """Nearest-neighbour distances relative to the ideal spacing.

    The ideal spacing at a point is ``1 / sqrt(rho_hat)`` with ``rho_hat`` the
    density scaled to integrate to the number of points (``sqrt(area / n)``
    when uniform).  Distances are Euclidean.

    Returns
    -------
    dict
        ``min``, ``p5`` and ``median`` of the ratio, and ``n``.
    """
    points = np.asarray(points, dtype=np.float64)
    n = len(points)
    if density is None:
        ideal = np.full(n, np.sqrt(mesh.area / n))
    else:
        density = np.asarray(density, dtype=np.float64)
        total = float((mesh.area_faces * density[np.asarray(mesh.faces)].mean(axis=1)).sum())
        ideal = 1.0 / np.sqrt(interpolate(mesh, density, face, bary) * n / total)
    dist, _ = cKDTree(points).query(points, k=2)
    ratio = dist[:, 1] / ideal
    return {"n": n, "min": float(ratio.min()), "p5": float(np.percentile(ratio, 5)),
            "median": float(np.median(ratio))}
