"""Soft feature barriers: the boundaries stop the tiles' cells without being cut out of the picture."""

from __future__ import annotations

import numpy as np
import pytest

from mosaic2d.invariants import validate
from mosaic2d.picture.domain import image_domain, segment_regions
from mosaic2d.picture.mosaic import image_mosaic
from mosaic2d.picture.quality import image_quality
from mosaic2d.tilesets import load_tileset


def two_discs() -> np.ndarray:
    y, x = np.mgrid[0:100, 0:140]
    img = np.empty((100, 140, 3), np.uint8)
    img[:] = (30, 60, 200)
    img[(x - 45) ** 2 + (y - 50) ** 2 <= 30 ** 2] = (220, 40, 30)
    img[(x - 105) ** 2 + (y - 50) ** 2 <= 25 ** 2] = (240, 220, 60)
    return img


def test_soft_barriers_keep_the_whole_picture_and_sample_the_boundaries():
    img = two_discs()
    soft, slits = (image_domain(img, 12.0, features=0.5, barriers=b) for b in ("soft", "slits"))
    assert soft.area == pytest.approx(140 * 100) and slits.area < soft.area
    assert len(soft.barrier_samples(1.0)) == len(slits.barrier_samples(1.0))  # the same barriers for the partition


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
