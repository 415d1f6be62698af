"""Many small linear programmes at once: a batched primal-dual interior-point method.

The containment step (section 5.4) solves one LP per tile, each with four
variables and a few hundred constraints, thousands of times per mosaic.
General solvers (HiGHS via ``scipy.optimize.linprog``) pay a per-call cost
that dominates at this size; here all problems advance together, every
Newton step being a batch of 4x4 solves. The method is Mehrotra's
predictor-corrector on the standard primal-dual central path, which, like
the interior-point solver used by the paper (KNITRO), ends in the middle of
the optimal face rather than at an arbitrary vertex.
"""

from __future__ import annotations

import numpy as np


def batched_lp(G: np.ndarray, h: np.ndarray, c: np.ndarray, fallback: np.ndarray | None = None, tol: float = 1e-8,
               max_iter: int = 60) -> np.ndarray:
    """Maximise ``c_i . x`` subject to ``G_i x <= h_i`` for every problem ``i``.

    Parameters
    ----------
    G : (n, m, k) float
        Constraint matrices; pad unused rows with zeros (and ``h`` with 1).
    h : (n, m) float
    c : (n, k) float
    fallback : (n, k) float, optional
        A feasible point per problem, returned for any problem whose final
        iterate is not finite or violates its constraints (numerical
        breakdown on degenerate data); default zeros.
    tol : float
        Stop when the mean complementarity and the residuals of a problem,
        relative to the scale of its data, are below ``tol``.
    max_iter : int

    Returns
    -------
    (n, k) float
        Primal solutions. Every problem must be feasible and bounded (the
        caller includes bound rows); a problem that does not converge within
        ``max_iter`` returns its last iterate if that is feasible.
    """
    n, m, k = G.shape
    x = np.zeros((n, k))
    s = np.maximum(h - _mv(G, x), 1.0)
    y = np.ones((n, m))
    scale = 1.0 + np.abs(h).max(axis=1) + np.abs(c).max(axis=1)
    Gt = np.ascontiguousarray(G.transpose(0, 2, 1))
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):  # breakdowns are caught here
        x = _iterate(G, Gt, h, c, x, s, y, scale, tol, max_iter)
        violation = np.nan_to_num(_mv(G, x) - h, nan=np.inf).max(axis=1)
    bad = ~(np.isfinite(x).all(axis=1) & (violation <= 1e-6 * scale))
    if bad.any():
        x[bad] = 0.0 if fallback is None else fallback[bad]
    return x


def _iterate(G, Gt, h, c, x, s, y, scale, tol, max_iter):
    """Mehrotra predictor-corrector iterations on all problems still active."""
    n, m, k = G.shape
    active = np.ones(n, dtype=bool)
    for _ in range(max_iter):
        idx = np.flatnonzero(active)
        if len(idx) == 0:
            break
        Gi, Gti, hi, ci, xi, si, yi = G[idx], Gt[idx], h[idx], c[idx], x[idx], s[idx], y[idx]
        r_d = _mv(Gti, yi) - ci  # dual residual  G^T y - c
        r_p = _mv(Gi, xi) + si - hi  # primal residual  G x + s - h
        mu = (si * yi).mean(axis=1)
        done = (mu < tol * scale[idx]) & (np.abs(r_p).max(axis=1) < tol * scale[idx]) & \
               (np.abs(r_d).max(axis=1) < tol * scale[idx])
        active[idx[done]] = False
        si = np.maximum(si, 1e-300)
        w = yi / si
        M = np.matmul(Gti * w[:, None, :], Gi)
        M += (1e-12 * np.trace(M, axis1=1, axis2=2) + 1e-300)[:, None, None] * np.eye(k)

        def direction(target):
            # Newton step for s*y = target: eliminate ds and dy, solve for dx
            rhs = -r_d - _mv(Gti, (target + yi * r_p) / si - yi)
            dx = np.linalg.solve(M, rhs[..., None])[..., 0]
            ds = -r_p - _mv(Gi, dx)
            dy = (target - yi * ds) / si - yi
            return dx, ds, dy

        def step_length(ds, dy):
            # largest alpha <= 1 keeping s + alpha ds >= 0 and y + alpha dy >= 0
            rs = np.divide(-si, ds, out=np.full_like(si, np.inf), where=ds < 0)
            ry = np.divide(-yi, dy, out=np.full_like(yi, np.inf), where=dy < 0)
            return np.minimum(1.0, np.minimum(rs.min(axis=1), ry.min(axis=1)))

        # predictor (affine scaling), then Mehrotra's centring-corrector
        dx, ds, dy = direction(np.zeros_like(si))
        alpha = step_length(ds, dy)
        mu_aff = ((si + alpha[:, None] * ds) * (yi + alpha[:, None] * dy)).mean(axis=1)
        sigma = (mu_aff / np.maximum(mu, 1e-300)) ** 3
        dx, ds, dy = direction(sigma[:, None] * mu[:, None] - ds * dy)
        alpha = np.minimum(1.0, 0.99 * step_length(ds, dy))[:, None]
        keep = ~done[:, None]
        x[idx] = np.where(keep, xi + alpha * dx, xi)
        s[idx] = np.where(keep, si + alpha * ds, si)
        y[idx] = np.where(keep, yi + alpha * dy, yi)
        broken = ~(np.isfinite(x[idx]).all(axis=1) & np.isfinite(s[idx]).all(axis=1) & np.isfinite(y[idx]).all(axis=1))
        active[idx[broken]] = False
    return x


def _mv(A: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Batched matrix-vector product ``A[i] @ v[i]``."""
    return np.matmul(A, v[..., None])[..., 0]
