"""Soft feature barriers: the boundaries stop the tiles' cells and the exact check refuses tiles across them,
without being cut out of the picture."""

from __future__ import annotations

import numpy as np
import pytest
import shapely

from mosaic2d.invariants import validate
from mosaic2d.picture.colour import tile_index_map
from mosaic2d.picture.domain import SOFT_CLEARANCE, SOFT_SMOOTHING, image_domain, segment_regions
from mosaic2d.picture.mosaic import image_mosaic, tile_size_for
from mosaic2d.picture.quality import image_quality, straddling_tiles
from mosaic2d.picture.straddle import ACROSS_SHARE, BarrierRegions
from mosaic2d.tilesets import load_tileset


def two_discs() -> np.ndarray:
    y, x = np.mgrid[0:100, 0:140]
    img = np.empty((100, 140, 3), np.uint8)
    img[:] = (30, 60, 200)
    img[(x - 45) ** 2 + (y - 50) ** 2 <= 30 ** 2] = (220, 40, 30)
    img[(x - 105) ** 2 + (y - 50) ** 2 <= 25 ** 2] = (240, 220, 60)
    return img


def test_soft_barriers_keep_the_whole_picture_and_sample_the_boundaries_smoothed():
    img = two_discs()
    soft, slits = (image_domain(img, 12.0, features=0.5, barriers=b) for b in ("soft", "slits"))
    assert soft.area == pytest.approx(140 * 100) and slits.area < soft.area
    # the same boundaries for the partition, simplified at tile scale
    assert shapely.hausdorff_distance(soft.features, slits.features) <= SOFT_SMOOTHING * 12.0
    assert len(shapely.get_coordinates(soft.features)) < len(shapely.get_coordinates(slits.features))
    assert len(soft.barrier_samples(1.0)) == pytest.approx(len(slits.barrier_samples(1.0)), rel=0.1)


def test_barrier_samples_are_made_once_per_spacing():
    domain = image_domain(two_discs(), 12.0, features=0.5)
    first = domain.barrier_samples(1.0)
    assert domain.barrier_samples(1.0) is first and not first.flags.writeable  # the engine asks every step
    assert len(domain.barrier_samples(2.0)) < len(first)


@pytest.fixture(scope="module")
def runs():
    img, tiles = two_discs(), load_tileset("convex:12")
    layouts = {b: image_mosaic(img, tiles, n=60, features=0.5 if b else 0.0, barriers=b or "slits", seed=4,
                               stages="relax") for b in ("soft", None)}
    return img, layouts


def test_soft_barriers_keep_tiles_off_the_boundaries(runs):
    img, layouts = runs
    regions = segment_regions(img, 12.0, 0.5)
    share = {b: image_quality(lay, img, 12.0, regions=regions)["straddling"] for b, lay in layouts.items()}
    for layout in layouts.values():
        validate(layout)
    assert share["soft"] <= 0.5 * share[None] and share[None] > 0, share  # no barriers: tiles do straddle


def halves() -> BarrierRegions:
    """Regions 0 (x < 49.5) and 1 of a 100 x 100 picture, and the line between them."""
    labels = np.zeros((100, 100), dtype=np.int64)
    labels[:, 50:] = 1
    return BarrierRegions(labels, shapely.LineString([(49.5, -0.5), (49.5, 99.5)]))


@pytest.mark.parametrize(("left", "across"), [(30.0, False), (39.0, False), (42.0, True), (44.5, True),
                                              (60.0, False)])
def test_a_tile_is_across_once_a_share_of_it_lies_beyond_the_barrier(left, across):
    # a 10 px square from x = left: none, none, a quarter, half of it beyond x = 49.5; then all of it
    assert halves().across([shapely.box(left, 20.0, left + 10.0, 30.0)]).tolist() == [across]


def test_a_box_is_in_one_region_exactly_when_the_pixels_it_rounds_to_share_a_label():
    # three regions of a 60 x 80 picture (a disc in two half-planes); boxes of every size, some past the edges
    y, x = np.mgrid[0:60, 0:80]
    labels = np.where(x < 37, 0, 1) + 2 * ((x - 50) ** 2 + (y - 25) ** 2 < 12 ** 2)
    regions = BarrierRegions(labels, shapely.LineString())
    rng = np.random.default_rng(3)
    lo = rng.uniform([-3, -3], [80, 60], (400, 2))
    box = np.c_[lo, lo + rng.uniform(0.2, 15, (400, 2))]
    c0, c1 = (np.clip(np.rint(box[:, k]), 0, 79).astype(int) for k in (0, 2))
    r0, r1 = (np.clip(np.rint(box[:, k]), 0, 59).astype(int) for k in (1, 3))
    brute = [len(np.unique(labels[a:b + 1, c:d + 1])) == 1 for a, b, c, d in zip(r0, r1, c0, c1)]
    assert regions.in_one_region(box).tolist() == brute
    assert 50 < sum(brute) < 350  # both answers occur


def test_only_tiles_that_meet_a_barrier_are_measured_and_empty_input_is_fine():
    regions = halves()
    assert regions.across([]).shape == (0,)
    far = [shapely.box(5, 5, 15, 15), shapely.box(80, 5, 95, 20)]
    assert not regions.across(far).any()


def test_soft_domain_refuses_tiles_across_a_barrier_as_outside():
    img = two_discs()
    soft, slits = (image_domain(img, 12.0, features=0.5, barriers=b) for b in ("soft", "slits"))
    assert slits.regions is None and image_domain(img, 12.0, features=0.0, barriers="soft").regions is None
    inside, across = shapely.box(40, 45, 50, 55), shapely.box(70, 45, 82, 57)  # in the red disc; over its edge
    pairs, outside = soft.conflicts([inside, across])
    assert len(pairs) == 0 and outside.tolist() == [1]
    assert soft.conflicts([inside, across], among=np.array([False, True]))[1].tolist() == [1]
    assert soft.conflicts([inside, across], among=np.array([True, False]))[1].tolist() == []


def test_soft_tiles_start_clear_of_the_barriers():
    domain = image_domain(two_discs(), 12.0, features=0.5, barriers="soft")
    start = domain.initial_positions(60, np.random.default_rng(0))
    clearance = SOFT_CLEARANCE * np.sqrt(domain.area / 60)
    assert shapely.distance(domain.regions.lines, shapely.points(start)).min() >= clearance * (1 - 1e-9)


@pytest.mark.parametrize("tiles", ["convex:12", "stones"])
def test_no_stage_leaves_a_tile_across_a_soft_barrier(tiles):
    # without the exact check's refusal, hole filling and the final growth put 3-4 of about 65 tiles across
    img = two_discs()
    layout = image_mosaic(img, load_tileset(tiles), n=60, features=0.5, barriers="soft", seed=1)
    validate(layout)
    size = tile_size_for(img, 60, None)  # the segmentation depends on the tile size: the mosaic's own
    index = tile_index_map([t.polygon for t in layout.tiles], img.shape[:2])
    across = straddling_tiles(index, segment_regions(img, size, 0.5), len(layout.tiles), share=2 * ACROSS_SHARE)
    pixels = np.bincount(index[index >= 0], minlength=len(layout.tiles))
    # pixels and the guard's point grid disagree by a pixel row along the line: a tenth of a small tile
    assert (pixels[across] < 0.25 * np.median(pixels)).all()
    domain = image_domain(img, size, features=0.5, barriers="soft")
    assert not domain.regions.across([shapely.Polygon(t.polygon) for t in layout.tiles]).any()
    assert layout.stats["coverage"]["grow"] > 0.75
