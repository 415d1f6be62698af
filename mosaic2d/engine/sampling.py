"""Blue-noise point selection (Hu et al. 2016, section 5.1)."""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree


def blue_noise(candidates: np.ndarray, n: int, rng: np.random.Generator, iterations: int = 20,
               weights: np.ndarray | None = None) -> np.ndarray:
    """``n`` well-spread points from dense samples of a domain, ``(n, d)``.

    Lloyd relaxation on the discrete samples: start from ``n`` random
    samples, then repeatedly move every site to the (weighted) mean of the
    samples closest to it; finally snap every site to its nearest sample so it
    lies in the domain (which may be non-convex or a surface). ``weights`` (density,
    e.g. from a desired-size field) shift sites toward dense regions.

    This stands in for the paper's blue-noise sampler [33]; both produce
    points with a near-uniform spacing and no clusters.
    """
    candidates = np.asarray(candidates, dtype=np.float64)
    m = len(candidates)
    if n > m:
        raise ValueError(f"need at least {n} candidate samples, got {m}")
    w = np.ones(m) if weights is None else np.asarray(weights, dtype=np.float64)
    sites = candidates[rng.choice(m, n, replace=False)]
    tree = cKDTree(candidates)
    for _ in range(iterations):
        _, owner = cKDTree(sites).query(candidates)
        mass = np.bincount(owner, weights=w, minlength=n)
        moved = np.stack([np.bincount(owner, weights=w * candidates[:, k], minlength=n)
                          for k in range(candidates.shape[1])], axis=1)
        has = mass > 0
        sites[has] = moved[has] / mass[has, None]
    _, snap = tree.query(sites)
    return candidates[snap]
