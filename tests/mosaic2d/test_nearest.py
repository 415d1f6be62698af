import numpy as np
import pytest
from scipy.spatial import cKDTree

from mosaic2d.nearest import k_nearest, k_nearest_more, reached


def test_reached_is_within_reach_of_one_of_the_k_nearest_centres():
    rng = np.random.default_rng(2)
    points, centres, reach = rng.uniform(0, 10, (400, 2)), rng.uniform(0, 10, (12, 2)), rng.uniform(0, 4, 12)
    d = np.linalg.norm(points[:, None] - centres[None], axis=2)
    nearest = np.argsort(d, axis=1)[:, :3]
    expected = (np.take_along_axis(d, nearest, axis=1) <= reach[nearest]).any(axis=1)
    assert 0 < expected.sum() < len(points)
    np.testing.assert_array_equal(reached(points, centres, reach, 3), expected)
    np.testing.assert_array_equal(reached(points, centres[:2], reach[:2], 3), (d[:, :2] <= reach[:2]).any(axis=1))


def test_k_nearest_matches_a_kd_tree_and_pads_short_blocks():
    rng = np.random.default_rng(4)
    points, centres = rng.uniform(0, 1, (300, 3)), rng.uniform(0, 1, (40, 3))
    index, dist = k_nearest(points, centres, 8)
    ref_dist, ref_index = cKDTree(centres).query(points, k=8)
    np.testing.assert_array_equal(index, ref_index)
    np.testing.assert_allclose(dist, ref_dist, rtol=1e-12)
    index, dist = k_nearest(points[:5], centres[:3], 4)
    assert (index[:, 3] == -1).all() and np.isinf(dist[:, 3]).all()
    assert sorted(index[0, :3]) == [0, 1, 2]
    with pytest.raises(ValueError):
        k_nearest(points, centres, 0)


def test_blocks_look_only_among_their_own_centres():
    rng = np.random.default_rng(5)
    points, centres = rng.uniform(0, 1, (100, 2)), rng.uniform(0, 1, (20, 2))
    point_bounds, centre_bounds = np.array([0, 30, 100]), np.array([0, 5, 20])
    index, _ = k_nearest(points, centres, 3, point_bounds, centre_bounds)
    for g in range(2):
        rows = slice(point_bounds[g], point_bounds[g + 1])
        alone, _ = k_nearest(points[rows], centres[centre_bounds[g]:centre_bounds[g + 1]], 3)
        np.testing.assert_array_equal(index[rows], alone + centre_bounds[g])
    reach = rng.uniform(0, 0.3, 20)
    joint = reached(points, centres, reach, 3, point_bounds, centre_bounds)
    first = reached(points[:30], centres[:5], reach[:5], 3)
    np.testing.assert_array_equal(joint[:30], first)


def test_more_centres_update_the_answers_as_if_given_at_once():
    rng = np.random.default_rng(6)
    points, centres = rng.uniform(0, 1, (500, 3)), rng.uniform(0, 1, (60, 3))
    index, dist = k_nearest(points, centres[:3], 8)  # fewer centres than k: padded rows
    for a, b in ((3, 10), (10, 11), (11, 60)):
        k_nearest_more(points, centres[a:b], a, index, dist)
    whole = k_nearest(points, centres, 8)
    np.testing.assert_array_equal(index, whole[0])
    np.testing.assert_array_equal(dist, whole[1])
