import numpy as np
from scipy.optimize import linprog

from mosaic2d.engine.lp import batched_lp


def test_batched_interior_point_agrees_with_highs():
    rng = np.random.default_rng(5)
    n, m, k = 30, 60, 4
    G = rng.normal(size=(n, m, k))
    h = rng.uniform(0.5, 1.5, (n, m))
    box = np.concatenate([np.eye(k), -np.eye(k)])
    G = np.concatenate([G, np.broadcast_to(box, (n, 2 * k, k))], axis=1)
    h = np.concatenate([h, np.full((n, 2 * k), 3.0)], axis=1)
    c = rng.normal(size=(n, k))
    x = batched_lp(G, h, c)
    for i in range(n):
        ref = linprog(-c[i], A_ub=G[i], b_ub=h[i], bounds=(None, None), method="highs")
        assert abs(c[i] @ x[i] - (-ref.fun)) < 1e-6 * (1 + abs(ref.fun))
    assert (np.einsum("nmk,nk->nm", G, x) - h).max() < 1e-7


def test_padding_rows_are_inert_and_optimum_is_centred_on_a_flat_face():
    # maximise x0 over the box [0,1]^2: every x1 is optimal; an interior point method ends mid-face
    G = np.array([[[1, 0], [-1, 0], [0, 1], [0, -1], [0, 0], [0, 0]]], dtype=float)
    h = np.array([[1, 0, 1, 0, 1, 1]], dtype=float)
    x = batched_lp(G, h, np.array([[1.0, 0.0]]))
    np.testing.assert_allclose(x[0], [1.0, 0.5], atol=1e-5)


# -- the compiled active-set method (mosaic2d.engine.lp_active) ----------------------------------------------

import subprocess
import sys
from pathlib import Path

import pytest

from mosaic2d.engine import containment
from mosaic2d.engine.lp_active import active_set_lp


def _random_problems(n, m, k, seed):
    rng = np.random.default_rng(seed)
    G = rng.normal(size=(n, m, k))
    h = rng.uniform(0.5, 1.5, (n, m))
    box = np.concatenate([np.eye(k), -np.eye(k)])
    G = np.concatenate([G, np.broadcast_to(box, (n, 2 * k, k))], axis=1)
    h = np.concatenate([h, np.full((n, 2 * k), 3.0)], axis=1)
    return G, h, rng.normal(size=(n, k))


def _highs(c, G, h):
    return -linprog(-c, A_ub=G, b_ub=h, bounds=(None, None), method="highs").fun


@pytest.mark.parametrize("centre", [True, False])
def test_active_set_agrees_with_highs_and_the_interior_point_on_random_problems(centre):
    G, h, c = _random_problems(40, 80, 4, seed=11)
    n, m, k = G.shape
    x = active_set_lp(G.reshape(-1, k), h.ravel(), np.arange(n + 1) * m, c, np.zeros((n, k)), centre=centre)
    ipm = batched_lp(G, h, c)
    for i in range(n):
        ref = _highs(c[i], G[i], h[i])
        assert abs(c[i] @ x[i] - ref) < 1e-6 * (1 + abs(ref))
        assert abs(c[i] @ ipm[i] - ref) < 1e-6 * (1 + abs(ref))
    assert (np.einsum("nmk,nk->nm", G, x) - h).max() < 1e-9


def test_centring_ends_in_the_analytic_centre_of_a_flat_optimal_face():
    # maximise x0 over a box: the optimal face is {1} x [-1,2] x [-1,3] x [-1,4], its centre (1, .5, 1, 1.5)
    G = np.concatenate([np.eye(4), -np.eye(4)])
    h = np.array([1, 2, 3, 4, 1, 1, 1, 1.0])
    c = np.array([[1.0, 0, 0, 0]])
    x = active_set_lp(G, h, np.array([0, 8]), c, np.zeros((1, 4)))
    np.testing.assert_allclose(x[0], [1, 0.5, 1, 1.5], atol=1e-7)
    vertex = active_set_lp(G, h, np.array([0, 8]), c, np.zeros((1, 4)), centre=False)
    assert vertex[0, 0] == pytest.approx(1.0) and np.abs(vertex[0] - x[0]).max() > 0.4  # a corner, not the centre
    # a face tilted against the axes, with a redundant row tight on all of it (an implicit equality)
    G2 = np.array([[1, 1], [1, 1], [-1, 0], [0, -1], [2, 2]], dtype=float)
    h2 = np.array([1, 1, 0, 0, 2.0])
    x2 = active_set_lp(G2, h2, np.array([0, 5]), np.array([[1.0, 1.0]]), np.zeros((1, 2)))
    np.testing.assert_allclose(x2[0], [0.5, 0.5], atol=1e-7)


def test_problems_of_different_sizes_in_one_call_and_a_bad_start_falls_back():
    G, h, c = _random_problems(3, 30, 4, seed=2)
    sizes = [38, 20 + 8, 12 + 8]
    rows = [G[0][:38], np.r_[G[1][:20], G[1][30:]], np.r_[G[2][:12], G[2][30:]]]
    rhs = [h[0][:38], np.r_[h[1][:20], h[1][30:]], np.r_[h[2][:12], h[2][30:]]]
    x = active_set_lp(np.vstack(rows), np.concatenate(rhs), np.r_[0, np.cumsum(sizes)], c, np.zeros((3, 4)))
    for i in range(3):
        assert abs(c[i] @ x[i] - _highs(c[i], rows[i], rhs[i])) < 1e-6
    # an unbounded problem (no bound rows) returns its start point
    x = active_set_lp(np.array([[1.0, 0.0]]), np.array([1.0]), np.array([0, 1]), np.array([[0.0, 1.0]]),
                      np.array([[0.25, 0.5]]))
    np.testing.assert_array_equal(x[0], [0.25, 0.5])


def test_real_containment_lps_agree_with_highs(monkeypatch):
    """LPs dumped from an engine run (generated here, not stored) against HiGHS and the interior point."""
    from mosaic2d.engine.pipeline import pack
    from mosaic2d.plane import rectangle
    from mosaic2d.tilesets import convex

    dumped = []

    def spy(G, h, offsets, c, x0, centre=True):
        dumped.append((G.copy(), h.copy(), offsets.copy(), c.copy(), x0.copy()))
        return active_set_lp(G, h, offsets, c, x0, centre)

    monkeypatch.setattr(containment, "active_set_lp", spy)
    pack(rectangle(8, 6), convex(20, seed=3), n=48, seed=4, stages="relax", barriers=(0.5, 1.0), iterations=2,
         relax_cycles=0)
    assert len(dumped) >= 4
    checked = 0
    for G, h, offsets, c, x0 in dumped[::2]:
        x = active_set_lp(G, h, offsets, c, x0)
        for i in range(0, len(c), 5):
            Gi, hi = G[offsets[i]:offsets[i + 1]], h[offsets[i]:offsets[i + 1]]
            ref = _highs(c[i], Gi, hi)
            assert abs(c[i] @ x[i] - ref) < 1e-6 * (1 + abs(ref))
            assert (Gi @ x[i] - hi).max() < 1e-7
            ipm = batched_lp(Gi[None], hi[None], c[i][None])[0]
            assert abs(c[i] @ ipm - ref) < 1e-6 * (1 + abs(ref))
            checked += 1
    assert checked > 20


def test_same_layout_whatever_the_thread_count():
    code = ("import hashlib, numpy as np; from mosaic2d.plane import rectangle; from mosaic2d.engine import pack;"
            "from mosaic2d.tilesets import convex;"
            "L = pack(rectangle(8, 6), convex(20, seed=3), n=48, seed=4, stages='permute', barriers=(0.5, 1.0),"
            " iterations=2, relax_cycles=0, permute_rounds=1);"
            "print(hashlib.sha1(np.concatenate([t.polygon for t in L.tiles]).tobytes()).hexdigest())")
    root = Path(__file__).resolve().parents[3]
    out = []
    for threads in ("1", "2"):
        env = {**__import__("os").environ, "NUMBA_NUM_THREADS": threads, "PYTHONPATH": str(root)}
        proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=root)
        assert proc.returncode == 0, proc.stderr
        out.append(proc.stdout.strip())
    assert out[0] == out[1]


def test_fixed_rotation_lps_agree_with_highs_and_keep_every_angle(monkeypatch):
    """``max_rotation=0`` (the anisotropic mode): b = 0 at the optimum, which matches HiGHS, and angles stay put."""
    from mosaic2d.engine.pipeline import pack
    from mosaic2d.engine.placement import initial_state
    from mosaic2d.plane import rectangle
    from mosaic2d.tilesets import convex

    dumped = []

    def spy(G, h, offsets, c, x0, centre=True):
        x = active_set_lp(G, h, offsets, c, x0, centre)
        dumped.append((G.copy(), h.copy(), offsets.copy(), c.copy(), x.copy()))
        return x

    monkeypatch.setattr(containment, "active_set_lp", spy)
    domain, tiles = rectangle(8, 6), convex(20, seed=3)
    fixed = pack(domain, tiles, n=48, seed=4, stages="relax", barriers=(0.5, 1.0), iterations=2, relax_cycles=0,
                 max_rotation=0.0)
    start = initial_state(domain, tiles, 48, np.random.default_rng(4))
    np.testing.assert_allclose([t.angle for t in fixed.tiles], start.angles, atol=1e-12)
    checked = 0
    for G, h, offsets, c, x in dumped[::2]:
        assert np.abs(x[:, 1]).max() < 1e-9  # no rotation
        for i in range(0, len(c), 5):
            Gi, hi = G[offsets[i]:offsets[i + 1]], h[offsets[i]:offsets[i + 1]]
            ref = _highs(c[i], Gi, hi)
            assert abs(c[i] @ x[i] - ref) < 1e-6 * (1 + abs(ref))
            assert (Gi @ x[i] - hi).max() < 1e-7
            checked += 1
    assert checked > 20
