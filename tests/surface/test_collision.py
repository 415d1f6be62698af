"""The exact 3D collision test of planar tiles: crafted pairs at a crease, across a fold, stacked."""

from __future__ import annotations

import numpy as np
import pytest

from surface.collision import SLAB, _candidates, collisions

SQUARE = np.array([[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]])
#: A concave tile: a U (the notch between its arms is 0.4 wide and 0.6 deep).
U_SHAPE = np.array([[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [0.2, 0.5], [0.2, -0.1], [-0.2, -0.1], [-0.2, 0.5],
                    [-0.5, 0.5]])


def tile(center, normal, u, outline=SQUARE):
    """One tile: its outline in its frame, centre, unit normal and axes ``u``, ``v = n x u``."""
    n = np.asarray(normal, dtype=np.float64)
    n = n / np.linalg.norm(n)
    u = np.asarray(u, dtype=np.float64)
    u = u - (u @ n) * n
    u = u / np.linalg.norm(u)
    return outline, np.asarray(center, dtype=np.float64), n, u, np.cross(n, u)


def pairs_of(*tiles) -> list[list[int]]:
    local, c, n, u, v = zip(*tiles)
    return collisions(list(local), np.array(c), np.array(n), np.array(u), np.array(v)).tolist()


def tilted(angle_deg: float) -> tuple[np.ndarray, np.ndarray]:
    """Normal and in-plane axis of a plane through the x axis at ``angle_deg`` to z = 0."""
    a = np.radians(angle_deg)
    return np.array([0.0, -np.sin(a), np.cos(a)]), np.array([1.0, 0.0, 0.0])


def test_tiles_crossing_at_70_degrees_collide():
    n, u = tilted(70)
    assert pairs_of(tile([0, 0, 0], [0, 0, 1], [1, 0, 0]), tile([0.3, 0, 0], n, u)) == [[0, 1]]


def test_perpendicular_tiles_crossing_collide():
    # edge-on, neither tile has area in the other's slab: only the cut along the common line sees them
    assert pairs_of(tile([0, 0, 0], [0, 0, 1], [1, 0, 0]), tile([0.3, 0, 0], *tilted(90))) == [[0, 1]]
    assert pairs_of(tile([0, 0, 0], [0, 0, 1], [1, 0, 0]), tile([0.3, 0, 0.51], *tilted(90))) == []  # over it


def test_a_crossing_is_the_overlap_on_the_common_line():
    # steeper than FACING, so that only the crossing and slab tests apply
    # both squares reach the line y = z = 0, but over x in [-0.5, 0.5] and [0.55, 1.55]: no common point
    n, u = tilted(85)
    assert pairs_of(tile([0, 0, 0], [0, 0, 1], [1, 0, 0]), tile([1.05, 0, 0], n, u)) == []
    # a concave tile whose notch lets the other pass through the line: disjoint cuts
    bar = np.array([[-0.1, -0.5], [0.1, -0.5], [0.1, 0.5], [-0.1, 0.5]])
    notch = tile([0, 0.3, 0], [0, 0, 1], [1, 0, 0], U_SHAPE)  # the notch spans x in [-0.2, 0.2], y up to 0.3 + 0.5
    crossing_bar = tile([0, 0.5, 0], *tilted(85), bar)  # cuts z = 0 along y = 0.5, inside the notch
    assert pairs_of(notch, crossing_bar) == []
    assert pairs_of(notch, tile([0.35, 0.5, 0], *tilted(85), bar)) == [[0, 1]]  # the same bar through an arm


def test_a_concave_crease_keeps_slabs_apart():
    # a valley: a steep tile comes down to within the flat one's slab, over it, without reaching its plane
    n, u = tilted(-75)
    v = np.cross(n, u)  # points down the steep tile
    flat = tile([0, 0, 0], [0, 0, 1], [1, 0, 0])
    for lift, expected in ((0.5 * SLAB, [[0, 1]]), (2.5 * SLAB, [])):
        edge = np.array([0.0, 0.3, lift])  # middle of the steep tile's lower edge
        assert pairs_of(flat, tile(edge - 0.5 * v, n, u)) == expected


def test_tiles_facing_apart_across_a_thin_fold_collide():
    # the two sides of a fold thinner than the slab: normals 180 degrees apart, outlines over each other
    gap = 0.5 * SLAB
    assert pairs_of(tile([0, 0, 0], [0, 0, -1], [1, 0, 0]), tile([0.2, 0.1, gap], [0, 0, 1], [0, 1, 0])) == [[0, 1]]
    # a fold wider than the slab: apart
    assert pairs_of(tile([0, 0, 0], [0, 0, -1], [1, 0, 0]), tile([0.2, 0.1, 3 * SLAB], [0, 0, 1], [0, 1, 0])) == []


@pytest.mark.parametrize("tilt", [0.0, 3.0])
def test_stacked_tiles_collide(tilt):
    n, u = tilted(tilt)
    base = tile([0, 0, 0], [0, 0, 1], [1, 0, 0])
    assert pairs_of(base, tile([0.3, 0, 0.5 * SLAB], n, u)) == [[0, 1]]  # in its slab
    assert pairs_of(base, tile([0.3, 0, 3 * SLAB], n, u)) == [[0, 1]]  # above the slab, still covering it
    assert pairs_of(base, tile([1.2, 0, 0.5 * SLAB], n, u)) == []  # beside it


def test_a_tile_hovering_over_another_collides():
    # facing the same way, 30 degrees apart, far above the other's slab: one still covers the other
    n, u = tilted(30)
    assert pairs_of(tile([0, 0, 0], [0, 0, 1], [1, 0, 0]), tile([0.2, 0, 0.5], n, u)) == [[0, 1]]
    assert pairs_of(tile([0, 0, 0], [0, 0, 1], [1, 0, 0]), tile([1.2, 0, 0.5], n, u)) == []


def test_touching_tiles_do_not_collide():
    base = tile([0, 0, 0], [0, 0, 1], [1, 0, 0])
    assert pairs_of(base, tile([1.0, 0, 0], [0, 0, 1], [1, 0, 0])) == []  # sharing an edge
    assert pairs_of(base, tile([1.0 - 1e-3, 0.0, 0.0], [0, 0, 1], [1, 0, 0])) == [[0, 1]]


def test_pairs_among_some_tiles_are_all_pairs_with_one_of_them():
    rng = np.random.default_rng(5)
    centers = rng.uniform(0, 6, size=(120, 3)) * [1, 1, 0.2]
    normals = rng.normal([0, 0, 1], 0.4, size=(120, 3))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    u = np.cross(normals, [1.0, 0.0, 0.0])
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    v = np.cross(normals, u)
    local = [SQUARE * s for s in rng.uniform(0.3, 0.9, 120)]
    every = collisions(local, centers, normals, u, v)
    among = rng.random(120) < 0.2
    assert len(every) > 10
    assert np.array_equal(collisions(local, centers, normals, u, v, among=among), every[among[every].any(axis=1)])


@pytest.mark.parametrize("share", [1.0, 0.3, 0.01])
def test_candidate_pairs_are_exactly_the_pairs_within_their_summed_reach(share):
    rng = np.random.default_rng(11)
    centers = rng.uniform(0, 1, size=(800, 3))
    reach = 0.005 + 0.08 * rng.random(800) ** 6  # a few tiles many times the size of the others
    reach[:50] = reach[50]  # ties of reach are found once too
    among = rng.random(800) < share
    d = np.linalg.norm(centers[:, None] - centers[None], axis=2)
    i, j = np.nonzero(np.triu(d < reach[:, None] + reach[None], k=1))
    expected = np.c_[i, j][among[i] | among[j]]
    assert len(expected) > 0
    assert np.array_equal(_candidates(centers, reach, among), expected)
