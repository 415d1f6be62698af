"""Many tiny linear programmes: a primal active-set method, compiled with numba, then centred.

The containment step (section 5.4) solves one LP per tile, each with four
variables and a few hundred constraints. For that size a dense primal
active-set method (the simplex method on the inequality form, walking from
a known feasible point) needs a handful of ``O(m)`` iterations, against an
interior-point method's few dozen ``O(m k^2)`` Newton steps.

Centring
--------
An interior-point method (KNITRO in the paper, :func:`mosaic2d.engine.lp.batched_lp`
here) ends in the analytic centre of the optimal face; a simplex method ends
at one of its vertices. Where the optimum is not unique (a tile that can
still slide after reaching its largest size, or one stopped by the scale
bound) the vertex is an arbitrary corner of its room. So after the optimum
we centre: rows with a positive multiplier are tight on the whole optimal
face; the face's other vertices along ``2 d`` directions of its ``d``-dim
affine hull give a relative-interior point; rows still tight there are
tight on the whole face; and damped Newton steps on the log barrier of the
remaining rows, restricted to the face, reach its analytic centre, the
limit of the interior-point method's central path.

Problems are independent, so the batch runs under ``numba.prange`` and the
result does not depend on the number of threads.
"""

from __future__ import annotations

import numba
import numpy as np
from numba import njit, prange

#: Iteration cap of one active-set run, on top of the row count (anti-cycling safety net).
_MAX_ITER = 200


@njit(cache=True)
def _gram_schmidt(A, rows, count, Q):
    """Orthonormal basis ``Q[:r]`` of the rows ``A[rows[:count]]``; returns ``r``."""
    k = A.shape[1]
    r = 0
    for j in range(count):
        v = A[rows[j]].copy()
        for _ in range(2):  # re-orthogonalise once for stability
            for i in range(r):
                d = 0.0
                for t in range(k):
                    d += Q[i, t] * v[t]
                for t in range(k):
                    v[t] -= d * Q[i, t]
        nv = np.sqrt(np.sum(v * v))
        if nv > 1e-10:
            Q[r] = v / nv
            r += 1
    return r


@njit(cache=True)
def _small_solve(M, b):
    """Solve the small dense system ``M x = b`` by Gaussian elimination with partial pivoting."""
    n = len(b)
    A = M.copy()
    x = b.copy()
    for col in range(n):
        piv = col
        for r in range(col + 1, n):
            if abs(A[r, col]) > abs(A[piv, col]):
                piv = r
        if piv != col:
            for t in range(n):
                A[col, t], A[piv, t] = A[piv, t], A[col, t]
            x[col], x[piv] = x[piv], x[col]
        d = A[col, col]
        if abs(d) < 1e-300:
            d = 1e-300
        for r in range(col + 1, n):
            f = A[r, col] / d
            for t in range(col, n):
                A[r, t] -= f * A[col, t]
            x[r] -= f * x[col]
    for col in range(n - 1, -1, -1):
        s = x[col]
        for t in range(col + 1, n):
            s -= A[col, t] * x[t]
        d = A[col, col]
        x[col] = s / (d if abs(d) >= 1e-300 else 1e-300)
    return x


@njit(cache=True)
def _multipliers(G, work, nw, c):
    """``lam`` with ``G[work]^T lam = c`` in the least-squares sense (normal equations)."""
    k = G.shape[1]
    M = np.empty((nw, nw))
    b = np.empty(nw)
    for i in range(nw):
        for j in range(nw):
            s = 0.0
            for t in range(k):
                s += G[work[i], t] * G[work[j], t]
            M[i, j] = s
        s = 0.0
        for t in range(k):
            s += G[work[i], t] * c[t]
        b[i] = s
    return _small_solve(M, b)


@njit(cache=True)
def _active_set(G, h, c, x, work, nw, nfixed):
    """Maximise ``c.x`` over ``G x <= h`` from the feasible ``x`` (updated in place).

    ``work[:nw]`` is the working set, its first ``nfixed`` rows equalities
    that are never dropped. Rows of ``G`` must have unit norm. Returns the
    final working-set size, or ``-1`` if the problem is unbounded.
    """
    m, k = G.shape
    Q = np.empty((k, k))
    p = np.empty(k)
    inset = np.zeros(m, dtype=np.bool_)
    for i in range(nw):
        inset[work[i]] = True
    cn = np.sqrt(np.sum(c * c)) + 1e-300
    for it in range(_MAX_ITER + 4 * m):
        r = _gram_schmidt(G, work, nw, Q)
        for t in range(k):
            p[t] = c[t]
        for i in range(r):
            d = 0.0
            for t in range(k):
                d += Q[i, t] * c[t]
            for t in range(k):
                p[t] -= d * Q[i, t]
        pn = np.sqrt(np.sum(p * p))
        if pn <= 1e-11 * cn:
            if nw == nfixed:
                return nw
            lam = _multipliers(G, work, nw, c)
            drop = -1
            best = -1e-11 * cn
            bland = it > 50  # Bland's rule (lowest row index) once cycling is possible
            for i in range(nfixed, nw):
                if lam[i] < -1e-11 * cn:
                    if bland:
                        if drop < 0 or work[i] < work[drop]:
                            drop = i
                    elif lam[i] < best:
                        best = lam[i]
                        drop = i
            if drop < 0:
                return nw
            inset[work[drop]] = False
            for i in range(drop, nw - 1):
                work[i] = work[i + 1]
            nw -= 1
            continue
        # ratio test: the first row the ray x + alpha p meets
        alpha = np.inf
        enter = -1
        for i in range(m):
            if inset[i]:
                continue
            gp = 0.0
            gx = 0.0
            for t in range(k):
                gp += G[i, t] * p[t]
                gx += G[i, t] * x[t]
            if gp > 1e-9 * pn:  # a row this far from the working rows' span is independent of them
                a = max(h[i] - gx, 0.0) / gp
                if a < alpha:
                    alpha = a
                    enter = i
        if enter < 0:
            return -1
        if nw == k:  # cannot happen for independent rows; numerical safety
            return nw
        for t in range(k):
            x[t] += alpha * p[t]
        work[nw] = enter
        inset[enter] = True
        nw += 1
    return nw


@njit(cache=True)
def _null_basis(G, rows, count, N):
    """Orthonormal basis of the null space of ``G[rows[:count]]`` in ``N[:, :d]``; returns ``d``."""
    k = G.shape[1]
    Q = np.empty((k, k))
    r = _gram_schmidt(G, rows, count, Q)
    d = 0
    for e in range(k):
        if r + d >= k:
            break
        v = np.zeros(k)
        v[e] = 1.0
        for _ in range(2):
            for i in range(r):
                s = 0.0
                for t in range(k):
                    s += Q[i, t] * v[t]
                for t in range(k):
                    v[t] -= s * Q[i, t]
            for i in range(d):
                s = 0.0
                for t in range(k):
                    s += N[t, i] * v[t]
                for t in range(k):
                    v[t] -= s * N[t, i]
        nv = np.sqrt(np.sum(v * v))
        if nv > 1e-6:
            N[:, d] = v / nv
            d += 1
    return d


@njit(cache=True)
def _centre(G, h, c, x, work, nw):
    """Move the optimum ``x`` to the analytic centre of the optimal face (module doc)."""
    m, k = G.shape
    cn = np.sqrt(np.sum(c * c)) + 1e-300
    lam = _multipliers(G, work, nw, c)
    eq = np.empty(m, dtype=np.int64)
    ne = 0
    for i in range(nw):
        if lam[i] > 1e-9 * cn:
            eq[ne] = work[i]
            ne += 1
    N = np.zeros((k, k))
    d = _null_basis(G, eq, ne, N)
    if d == 0:
        return
    # a relative-interior point: the mean of the face's extreme points along +-N_j
    mean = np.zeros(k)
    w = np.empty(k, dtype=np.int64)
    for j in range(d):
        for sign in (1.0, -1.0):
            v = x.copy()
            w[:ne] = eq[:ne]
            if _active_set(G, h, sign * N[:, j], v, w, ne, ne) < 0:
                return
            mean += v
    mean /= 2 * d
    # rows tight at that point are tight on the whole face: equalities, not barrier terms
    slack = h - G @ mean
    barrier = np.ones(m, dtype=np.bool_)
    rows = np.empty(m + k, dtype=np.int64)
    rows[:ne] = eq[:ne]
    nr = ne
    for i in range(ne):
        barrier[eq[i]] = False
    for i in range(m):
        if barrier[i] and slack[i] <= 1e-9:
            barrier[i] = False
            rows[nr] = i
            nr += 1
    d = _null_basis(G, rows, nr, N)
    for t in range(k):
        x[t] = mean[t]
    if d == 0:
        return
    Nd = N[:, :d].copy()
    A = G @ Nd  # (m, d): the rows restricted to the face
    y = np.zeros(d)
    for _ in range(60):
        grad = np.zeros(d)
        H = np.zeros((d, d))
        for i in range(m):
            if not barrier[i]:
                continue
            inv = 1.0 / slack[i]
            for a in range(d):
                grad[a] += A[i, a] * inv
                for b in range(d):
                    H[a, b] += A[i, a] * A[i, b] * inv * inv
        step = _small_solve(H, -grad)
        dec = -np.sum(grad * step)  # Newton decrement squared
        if not dec > 1e-18:
            break
        t = 1.0 if dec < 0.04 else 1.0 / (1.0 + np.sqrt(dec))
        for _ in range(30):  # stay strictly feasible
            ok = True
            for i in range(m):
                if barrier[i]:
                    s = 0.0
                    for a in range(d):
                        s += A[i, a] * step[a]
                    if slack[i] - t * s <= 0.0:
                        ok = False
                        break
            if ok:
                break
            t *= 0.5
        y += t * step
        for i in range(m):
            if barrier[i]:
                s = 0.0
                for a in range(d):
                    s += A[i, a] * step[a]
                slack[i] -= t * s
        if dec < 1e-16:
            break
    for t in range(k):
        x[t] = mean[t] + np.sum(Nd[t] * y)


@njit(parallel=True, cache=True)
def _solve_all(G, h, offsets, c, x0, centre):
    n, k = c.shape
    x = x0.copy()
    for i in prange(n):
        lo, hi = offsets[i], offsets[i + 1]
        # unit rows, so that the tolerances are relative; zero rows are inert (or infeasible: caught below)
        Gi = np.empty((hi - lo, k))
        hi_ = np.empty(hi - lo)
        m = 0
        for r in range(lo, hi):
            norm = np.sqrt(np.sum(G[r] * G[r]))
            if norm > 0:
                Gi[m] = G[r] / norm
                hi_[m] = h[r] / norm
                m += 1
        Gi, hi_ = Gi[:m], hi_[:m]
        work = np.empty(k, dtype=np.int64)
        xi = x0[i].copy()
        nw = _active_set(Gi, hi_, c[i], xi, work, 0, 0)
        if nw < 0:
            continue
        if centre:
            _centre(Gi, hi_, c[i], xi, work, nw)
        ok = True
        for r in range(lo, hi):
            v = np.sum(G[r] * xi) - h[r]
            if not v <= 1e-7 * (1.0 + abs(h[r])):  # also catches NaN
                ok = False
                break
        if ok:
            x[i] = xi
    return x


def active_set_lp(G: np.ndarray, h: np.ndarray, offsets: np.ndarray, c: np.ndarray, x0: np.ndarray,
                  centre: bool = True) -> np.ndarray:
    """Maximise ``c_i . x`` subject to ``G[rows of i] x <= h[rows of i]``, for every problem ``i``.

    Parameters
    ----------
    G : (R, k) float
        Constraint rows of all problems, problem ``i`` owning rows
        ``offsets[i]:offsets[i+1]`` (no padding needed; zero rows are ignored).
    h : (R,) float
    offsets : (n + 1,) int
    c : (n, k) float
    x0 : (n, k) float
        A feasible point per problem (where the walk starts). Every problem
        must be bounded (the caller includes bound rows).
    centre : bool
        Return the analytic centre of the optimal face (as an
        interior-point method does) rather than a vertex.

    Returns
    -------
    (n, k) float
        Optimal points; a problem found unbounded, or whose result breaks
        down numerically (not finite, or violating a row by more than
        ``1e-7 (1 + |h|)``), returns ``x0``.
    """
    return _solve_all(np.ascontiguousarray(G, dtype=np.float64), np.ascontiguousarray(h, dtype=np.float64),
                      np.ascontiguousarray(offsets, dtype=np.int64), np.ascontiguousarray(c, dtype=np.float64),
                      np.ascontiguousarray(x0, dtype=np.float64), bool(centre))


def set_threads(count: int) -> None:
    """Threads used by the compiled solvers (results do not depend on it)."""
    numba.set_num_threads(int(count))
