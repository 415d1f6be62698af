"""Liu et al. 2010 graph-cut classic mosaics: properties of each stage and of the pipeline."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import cKDTree
from shapely.geometry import Point, Polygon

from baselines.graphcut import classic_mosaic
from baselines.graphcut.energy import data_term
from baselines.graphcut.layers import LayerBuilder, candidate_layers, centre_coverage
from baselines.graphcut.stitching import (
    Mosaic,
    MosaicEnergy,
    stitch,
    stitch_layers,
    stitch_state,
)
from baselines.graphcut.tiles import corners, fits, overlap_table, reach
from mosaic2d.invariants import validate
from mosaic2d.io.layout_file import layout_from_dict, layout_to_dict
from mosaic2d.picture.orientation import (
    angle_distance,
    block_cost,
    block_pair_weights,
    expansion_move,
    field_energy,
    full_field_energy,
    label_distance,
    neighbourhood,
    orientation_field,
    refine_field,
)

T = 8


def disc_image(n: int = 160, radius: float = 55.0) -> np.ndarray:
    yy, xx = np.mgrid[0:n, 0:n] + 0.5
    img = np.zeros((n, n, 3), np.uint8)
    img[:] = (0, 0, 255)
    img[(xx - n / 2) ** 2 + (yy - n / 2) ** 2 <= radius * radius] = (255, 0, 0)
    return img


def noisy_image(n: int = 96, seed: int = 3) -> np.ndarray:
    rng = np.random.default_rng(seed)
    img = np.zeros((n, n, 3), np.uint8)
    img[:, : n // 2] = (200, 180, 40)
    img[n // 3:, :] = (30, 60, 160)
    return np.clip(img + rng.normal(0, 12, img.shape), 0, 255).astype(np.uint8)


@pytest.fixture(scope="module")
def disc_layout():
    return classic_mosaic(disc_image(), tile_size=T, seed=1)


def test_overlap_table_matches_exact_polygon_overlap():
    table, r = overlap_table(T, 32), reach(T)
    rng = np.random.default_rng(0)
    for k1, k2, dx, dy in zip(*(rng.integers(0, 32, 400) for _ in range(2)), *(rng.integers(-r, r + 1, (2, 400)))):
        quad = corners(np.array([[0.0, 0.0], [dx, dy]]), np.array([k1, k2]) * np.pi / 64, T)
        area = Polygon(quad[0]).intersection(Polygon(quad[1])).area
        assert table[k1, k2, dy + r, dx + r] == (area > 1e-9)


def test_alpha_expansion_never_increases_field_energy():
    cost = data_term(noisy_image(), T).astype(np.float64)[:, 2::4, 2::4]
    vdist, offs = label_distance(32), neighbourhood(np.sqrt(2) * T / 4)
    labels = np.argmin(cost, axis=0)
    energy = field_energy(labels, cost, vdist, offs, 20.0)
    for alpha in np.random.default_rng(0).permutation(32):
        labels = expansion_move(labels, int(alpha), cost, vdist, offs, 20.0)
        e = field_energy(labels, cost, vdist, offs, 20.0)
        assert e <= energy + 1e-6 * abs(energy)
        energy = e
    _, trace = orientation_field(data_term(noisy_image(), T), T, w_s=20.0, stride=T, rng=np.random.default_rng(0))
    assert np.all(np.diff(trace) <= 0)


def test_block_lattice_energy_is_the_full_energy_of_block_constant_fields():
    cost = data_term(noisy_image(), T).astype(np.float64)
    stride = 4
    lat = block_cost(cost, stride)
    offs, wts = block_pair_weights(T, stride, 20.0)
    labels = np.random.default_rng(0).integers(0, 32, lat.shape[1:])
    full = np.repeat(np.repeat(labels, stride, 0), stride, 1)
    assert field_energy(labels, lat, label_distance(32), offs, wts) == pytest.approx(
        full_field_energy(full, cost, T, 20.0), rel=1e-9)


def test_pixel_refinement_lowers_the_full_field_energy():
    cost = data_term(disc_image(64, 22.0), T)
    coarse, _ = orientation_field(cost, T, w_s=20.0, stride=T, rng=np.random.default_rng(0), smooth_upsample=False)
    fine, trace = refine_field(coarse, cost, T, 20.0, sweeps=3)
    assert trace[0] == pytest.approx(full_field_energy(coarse, cost.astype(np.float64), T, 20.0), rel=1e-6)
    assert trace[-1] == pytest.approx(full_field_energy(fine, cost.astype(np.float64), T, 20.0), rel=1e-6)
    assert len(trace) >= 2 and np.all(np.diff(trace) < 0)


def test_stitching_energy_never_increases_and_no_overlap():
    img = noisy_image()
    cost = data_term(img, T)
    labels, _ = orientation_field(cost, T, w_s=20.0, stride=T, rng=np.random.default_rng(0))
    table = overlap_table(T, 32)
    allowed = np.take_along_axis(fits(*labels.shape, T, 32), labels[None], axis=0)[0]
    layers = candidate_layers(LayerBuilder(labels, allowed, table, T), rng=np.random.default_rng(1))
    # section 6.2.1: as many layers as it takes for every pixel to be a tile centre in some layer
    assert centre_coverage(layers, allowed) == 1.0
    assert len(layers) < 2 * T * T  # the preference for uncovered centres keeps the count near t^2 / packing
    model = MosaicEnergy(np.take_along_axis(cost, labels[None], axis=0)[0], labels, table, T, 20.0)
    for layer in layers:
        assert np.isfinite(model.energy(layer))  # every candidate layer is overlap-free
    one = stitch(model, layers[0], layers[1])
    assert np.isfinite(model.energy(one))
    # the incremental exact energy of a stitching equals a full recomputation of Eq. 4
    cur = Mosaic.of(model, layers[0])
    for layer in layers[1:6]:
        lay = Mosaic.of(model, layer)
        prop = stitch_state(model, cur, lay, cKDTree(lay.pts))
        assert prop.energy == pytest.approx(model.energy(prop.v), rel=1e-12, abs=1e-6)
        cur = prop if prop.energy < cur.energy else cur
    v, trace, accepted = stitch_layers(model, layers, max_iterations=None, rng=np.random.default_rng(2))
    assert accepted > 0 and np.all(np.diff(trace) <= 0) and trace[-1] < trace[0]
    assert trace[-1] == pytest.approx(model.energy(v), rel=1e-12, abs=1e-6)
    # stopped because a whole round of layers brought no improvement
    assert len(trace) - 1 >= len(layers) and np.all(np.diff(trace[-len(layers):]) == 0)


def test_disc_tiles_follow_the_circle_and_do_not_straddle_it(disc_layout):
    n, radius = 160, 55.0
    validate(disc_layout)
    centres = np.array([t.center for t in disc_layout.tiles])
    angles = np.array([t.angle for t in disc_layout.tiles])
    dist = np.hypot(*(centres - n / 2).T)
    ring = (dist > radius - T) & (dist < radius)  # tiles just inside the circle
    tangent = np.arctan2(centres[:, 1] - n / 2, centres[:, 0] - n / 2) + np.pi / 2
    error = angle_distance(angles[ring], tangent[ring])
    assert ring.sum() >= 20
    # measured 0.045-0.059 rad over seeds 0-5 (90% quantile 0.09-0.10) (uniformly random orientations give pi / 8 = 0.39)
    assert error.mean() < 0.08
    assert np.quantile(error, 0.9) < 0.15
    disc = Point(n / 2, n / 2).buffer(radius, 256)
    inside = np.array([Polygon(t.polygon).intersection(disc).area for t in disc_layout.tiles]) / T**2
    straddling = (inside > 0.1) & (inside < 0.9)  # more than a tenth of the tile on each side
    assert straddling.sum() == 0


def test_layout_is_valid_deterministic_and_round_trips(disc_layout):
    small = classic_mosaic(noisy_image(), tile_size=T, seed=5)
    again = classic_mosaic(noisy_image(), tile_size=T, seed=5)
    validate(small)
    assert [t.center.tolist() for t in small.tiles] == [t.center.tolist() for t in again.tiles]
    back = layout_from_dict(layout_to_dict(small))
    assert len(back) == len(small) and back.coverage == pytest.approx(small.coverage)
    assert back.stats["energy"] == small.stats["energy"]
    assert all(t.shape == "square" and t.scale == T and t.color is not None for t in small.tiles)
    assert all(Polygon(t.polygon).exterior.is_ccw for t in small.tiles)
