"""Property-based tests (hypothesis): every engine and baseline output passes ``validate``.

Random polygonal domains (star-shaped outlines, with or without holes) and random tile sets (convex,
or concave star-shaped outlines); each method runs with small ``n`` and short phases so the whole
file stays within about a minute. ``derandomize=True``: the examples are the same on every run.
"""

from __future__ import annotations

import numpy as np
import shapely
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from shapely.geometry import Polygon

from mosaic2d import validate
from mosaic2d.engine.pipeline import pack
from mosaic2d.io.layout_file import layout_from_dict, layout_to_dict
from mosaic2d.plane import PlaneDomain
from mosaic2d.tiles import make_tileset
from mosaic2d.tilesets import convex

SETTINGS = dict(deadline=None, derandomize=True, database=None, suppress_health_check=[HealthCheck.too_slow])


def star(rng: np.random.Generator, k: int, r_min: float) -> np.ndarray:
    """A star-shaped ring: ``k`` vertices at increasing angles, radii in ``[r_min, 1]``."""
    phi = np.sort(rng.uniform(0, 2 * np.pi, k))
    phi = np.unique(np.round(phi, 3))
    r = rng.uniform(r_min, 1.0, len(phi))
    return np.c_[r * np.cos(phi), r * np.sin(phi)]


@st.composite
def domains(draw, n: int) -> PlaneDomain:
    """A star-shaped domain with 0-2 holes, scaled so that ``n`` unit-area tiles would cover it."""
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    outline = Polygon(star(rng, draw(st.integers(5, 12)), 0.6))
    assume(outline.is_valid and outline.area > 1.0)
    holes = []
    for _ in range(draw(st.integers(0, 2))):
        centre = rng.uniform(-0.4, 0.4, 2)
        hole = Polygon(centre + 0.15 * star(rng, draw(st.integers(3, 6)), 0.5))
        if hole.is_valid and outline.buffer(-0.05).contains(hole) and all(hole.distance(h) > 0.05 for h in holes):
            holes.append(hole)
    geom = Polygon(outline.exterior.coords, [h.exterior.coords for h in holes])
    assume(geom.is_valid)
    geom = shapely.affinity.scale(geom, *(2 * [np.sqrt(n / geom.area)]), origin=(0, 0))
    return PlaneDomain(geom, name="random")


@st.composite
def tilesets(draw):
    """``convex:k`` (seeded) or a few concave star-shaped outlines."""
    seed = draw(st.integers(0, 10**6))
    if draw(st.booleans()):
        return convex(draw(st.integers(1, 6)), seed=seed)
    rng = np.random.default_rng(seed)
    rings = [(f"star-{k}", star(rng, int(rng.integers(5, 10)), 0.35)) for k in range(draw(st.integers(1, 4)))]
    rings = [(name, ring) for name, ring in rings if Polygon(ring).is_valid and Polygon(ring).area > 0.1]
    assume(rings)
    return make_tileset("stars", rings)


def assert_valid(layout):
    report = validate(layout)
    assert report.ok and len(layout) >= 1
    again = layout_from_dict(layout_to_dict(layout))  # what is written reads back to the same valid layout
    assert validate(again).coverage == report.coverage


@settings(max_examples=12, **SETTINGS)
@given(data=st.data(), n=st.integers(3, 10), seed=st.integers(0, 1000))
def test_algorithm_2_output_is_valid(data, n, seed):
    domain, tiles = data.draw(domains(n)), data.draw(tilesets())
    layout = pack(domain, tiles, n=n, seed=seed, stages="relax", iterations=2,
                  relax_cycles=1, relax_iterations=1)
    assert_valid(layout)
    assert len(layout) == n


@settings(max_examples=8, **SETTINGS)
@given(data=st.data(), n=st.integers(3, 8), seed=st.integers(0, 1000))
def test_algorithm_1_output_is_valid(data, n, seed):
    layout = pack(data.draw(domains(n)), data.draw(tilesets()), n=n, seed=seed, iterations=1,
                  barriers=(0.5, 1.0), relax_cycles=0, relax_iterations=1, permute_rounds=1, replace_rounds=1)
    assert_valid(layout)


@settings(max_examples=8, **SETTINGS)
@given(data=st.data(), n=st.integers(3, 8), seed=st.integers(0, 1000), method=st.sampled_from(["animosaics",
                                                                                               "fritzsche"]))
def test_cvt_baseline_output_is_valid(data, n, seed, method):
    from baselines import cvt

    layout = getattr(cvt, method)(data.draw(domains(n)), data.draw(tilesets()), n=n, seed=seed, iterations=3)
    assert_valid(layout)


@st.composite
def pictures(draw) -> np.ndarray:
    """A small RGB picture of random rectangles and discs, ``(rows, cols, 3) uint8``."""
    import cv2

    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    rows, cols = draw(st.integers(24, 40)), draw(st.integers(24, 40))
    img = np.full((rows, cols, 3), rng.integers(0, 256, 3), np.uint8)
    for _ in range(draw(st.integers(1, 4))):
        colour = tuple(int(c) for c in rng.integers(0, 256, 3))
        x, y = int(rng.integers(0, cols)), int(rng.integers(0, rows))
        if rng.random() < 0.5:
            cv2.circle(img, (x, y), int(rng.integers(3, 12)), colour, -1)
        else:
            cv2.rectangle(img, (x, y), (x + int(rng.integers(4, 20)), y + int(rng.integers(4, 20))), colour, -1)
    return img


@settings(max_examples=4, **SETTINGS)
@given(image=pictures(), tile=st.integers(4, 6), seed=st.integers(0, 1000))
def test_classic_mosaics_are_valid(image, tile, seed):
    from baselines.graphcut import classic_mosaic
    from baselines.hausner import hausner_mosaic

    assert_valid(classic_mosaic(image, tile_size=tile, seed=seed, max_cycles=1, refine_sweeps=1, max_iterations=20))
    assert_valid(hausner_mosaic(image, tile_size=tile, seed=seed, iterations=5))
