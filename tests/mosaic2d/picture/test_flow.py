"""The picture's edge-following field and tiles held along it (``orient="edges"``)."""

from __future__ import annotations

import numpy as np
import pytest

from mosaic2d.invariants import validate
from mosaic2d.picture.domain import segment_regions
from mosaic2d.picture.flow import axis_cost, axis_vectors, edge_field, field_at, principal_axes
from mosaic2d.picture.mosaic import image_mosaic
from mosaic2d.picture.orientation import (
    block_cost,
    block_pair_weights,
    field_energy,
    full_field_energy,
    label_distance,
)
from mosaic2d.picture.quality import edge_alignment
from mosaic2d.tilesets import load_tileset

CENTRE, RADIUS = (80.0, 80.0), 50.0


def disc_picture(size: int = 160) -> np.ndarray:
    y, x = np.mgrid[0:size, 0:size]
    img = np.empty((size, size, 3), np.uint8)
    img[:] = (30, 60, 200)
    img[(x - CENTRE[0]) ** 2 + (y - CENTRE[1]) ** 2 <= RADIUS ** 2] = (220, 40, 30)
    return img


def tangent_error(points: np.ndarray, angles: np.ndarray) -> np.ndarray:
    """Degrees between each angle and the disc's tangent at the point's polar angle, in [0, 90]."""
    radial = np.arctan2(points[:, 1] - CENTRE[1], points[:, 0] - CENTRE[0])
    gap = np.abs(angles - (radial + np.pi / 2)) % np.pi
    return np.degrees(np.minimum(gap, np.pi - gap))


def ring_points(radius: float, k: int = 48) -> np.ndarray:
    t = np.linspace(0, 2 * np.pi, k, endpoint=False)
    return np.c_[CENTRE[0] + radius * np.cos(t), CENTRE[1] + radius * np.sin(t)]


def test_the_field_follows_the_edge_and_carries_it_into_flat_regions():
    img = disc_picture()
    field = edge_field(img, 10.0)
    near = ring_points(RADIUS + 3)
    assert tangent_error(near, field_at(axis_vectors(field), near)).mean() < 8
    # 2.5 tiles inside the disc the picture is flat: the data term says nothing, the smoothness carries the edge
    inner = ring_points(RADIUS - 25)
    cost = axis_cost(img, 10)
    r, c = np.rint(inner[:, 1]).astype(int), np.rint(inner[:, 0]).astype(int)
    assert np.ptp(cost[:, r, c], axis=0).max() < 0.01 * np.ptp(cost)  # next to no evidence there
    # 45 for any field that ignores the disc
    assert tangent_error(inner, field_at(axis_vectors(field), inner)).mean() < 25


def test_axis_labels_are_a_metric_and_the_block_lattice_is_exact_for_them():
    d = label_distance(16, np.pi)
    assert d.max() == pytest.approx(np.pi / 2) and np.allclose(d, d.T)
    assert np.all(d[:, None, :] <= d[:, :, None] + d[None, :, :] + 1e-12)  # Eq. 11 for the period pi
    cost = axis_cost(disc_picture(48), 6, 16).astype(np.float64)
    labels = np.random.default_rng(0).integers(0, 16, (8, 8))
    offsets, weights = block_pair_weights(6, 6, 20.0)
    full = np.repeat(np.repeat(labels, 6, 0), 6, 1)
    assert field_energy(labels, block_cost(cost, 6), d, offsets, weights) == pytest.approx(
        full_field_energy(full, cost, 6, 20.0, np.pi), rel=1e-9)


def test_principal_axes_of_turned_rectangles():
    rect = np.array([[-2.0, -0.5], [2.0, -0.5], [2.0, 0.5], [-2.0, 0.5]])
    for turn in (0.0, 0.4, 1.9, 3.0):
        c, s = np.cos(turn), np.sin(turn)
        ring = rect @ np.array([[c, s], [-s, c]])
        angle, elongation = principal_axes([ring, ring[::-1]])
        assert np.allclose(angle, turn % np.pi) and np.allclose(elongation, 4.0)


@pytest.fixture(scope="module")
def oriented():
    img, tiles = disc_picture(), load_tileset("stones")
    runs = {orient: image_mosaic(img, tiles, n=60, features=0.0, seed=2, orient=orient, stages="relax") for orient in ("edges", "free")}
    return img, runs


def test_edge_oriented_tiles_hold_the_field_angle_by_their_principal_axis(oriented):
    img, runs = oriented
    layout = runs["edges"]
    validate(layout)
    field = edge_field(img, layout.params["tile_size_px"], seed=2)  # the field of the run (same seed)
    rings = [np.asarray(t.polygon) for t in layout.tiles]
    centres = np.array([t.center for t in layout.tiles])
    axis, _ = principal_axes(rings)
    gap = np.abs(axis - field_at(axis_vectors(field), centres)) % np.pi
    assert np.degrees(np.minimum(gap, np.pi - gap)).max() < 0.5


def test_edge_oriented_tiles_line_up_with_the_edge_and_free_ones_do_not(oriented):
    img, runs = oriented
    regions = segment_regions(img, 14.0, 0.5)
    edges, n_edges = edge_alignment(runs["edges"], regions, 14.0)
    free, n_free = edge_alignment(runs["free"], regions, 14.0)
    assert n_edges >= 10 and n_free >= 10
    assert edges < 15 and free > 30, (edges, free)
