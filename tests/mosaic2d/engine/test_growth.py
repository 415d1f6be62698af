"""The final growth stage (mosaic2d.engine.growth) and the minimum separation ``gap``."""

import numpy as np
import pytest
import shapely
from shapely.geometry import box

from mosaic2d import check_layout, pack, rectangle
from mosaic2d.engine import Engine, EngineParams
from mosaic2d.engine import growth as grow_module
from mosaic2d.engine.growth import grow
from mosaic2d.engine.placement import TileState, initial_state
from mosaic2d.plane import PlaneDomain
from mosaic2d.realtiles.fixed_size import real_tiles
from mosaic2d.tiles import make_tileset
from mosaic2d.tilesets import convex, stones


def relaxed(domain, tiles, n, seed=1, **params):
    """An engine and an Algorithm 2 layout (a short one) to grow."""
    engine = Engine(domain, tiles, n, EngineParams(iterations=2, relax_cycles=0, **params))
    state = initial_state(domain, tiles, n, np.random.default_rng(seed), shrink=engine.params.initial_size)
    return engine, engine.synthesize(state, ("relax",))[0]


@pytest.fixture(scope="module")
def relaxed_stones():
    return relaxed(rectangle(6, 6), stones(), 36)


def test_growth_closes_the_clearance_and_stays_valid(relaxed_stones):
    engine, state = relaxed_stones
    grown = grow(engine, state)
    assert engine.coverage(grown) > engine.coverage(state) + 0.02
    assert not engine.colliding(grown).any()
    # no tile shrinks, none passes the paper's size range
    assert np.all(grown.scales >= state.scales)
    assert np.all(grown.scales <= engine.params.grow_limit * engine.desired(grown) * (1 + 1e-12))


def test_moves_gain_over_growth_alone(relaxed_stones):
    engine, state = relaxed_stones
    still = Engine(engine.domain, engine.tiles, engine.n, EngineParams(iterations=2, relax_cycles=0, grow_move=0.0))
    assert engine.coverage(grow(engine, state)) > engine.coverage(grow(still, state)) + 0.002


def test_pack_records_the_growth_stage():
    layout = pack(rectangle(5, 5), convex(20, seed=3), n=25, seed=7, iterations=2, relax_cycles=0, permute_rounds=1,
                  replace_rounds=1)
    coverage = layout.stats["coverage"]
    assert list(coverage) == ["relax", "permute", "replace", "fill", "grow"]
    assert coverage["grow"] > coverage["fill"] + 0.01
    assert coverage["grow"] == pytest.approx(layout.coverage, abs=1e-12)
    assert check_layout(layout).ok


def test_a_tile_failing_the_whole_layout_check_is_pulled_back_not_the_whole_growth(monkeypatch):
    """Growth checks each colour class with its neighbours; the whole layout is checked once more, and a
    tile that fails there (its overlap tolerance is relative to the mean area of the tiles checked
    together) goes back toward its pose before the growth while every other tile keeps its growth."""
    real = grow_module.grow

    def grow_then_push(engine, state):
        grown = real(engine, state)
        centers = grown.centers.copy()
        centers[0] = grown.centers[1]  # tile 0 onto tile 1: the candidate is not valid as a whole
        return grown.with_(centers=centers)

    monkeypatch.setattr(grow_module, "grow", grow_then_push)
    layout = pack(rectangle(5, 5), convex(20, seed=3), n=25, seed=7, iterations=2, relax_cycles=0, permute_rounds=1,
                  replace_rounds=1)
    coverage = layout.stats["coverage"]
    assert coverage["grow"] > coverage["fill"] + 0.01 and check_layout(layout).ok


def two_squares(gap_between: float, domain=None):
    """Two unit squares side by side, ``gap_between`` apart, in a 4 x 3 box (or ``domain``)."""
    square = make_tileset("square", [("square", np.array([(0, 0), (1, 0), (1, 1), (0, 1)]))])
    domain = domain or PlaneDomain(box(0, 0, 4, 3))
    centers = np.array([[2.0 - 0.5 - gap_between / 2, 1.5], [2.0 + 0.5 + gap_between / 2, 1.5]])
    state = TileState(np.zeros(2, dtype=int), centers, np.zeros(2), np.ones(2))
    return domain, square, state


def test_growth_stops_where_tiles_touch():
    """Two squares 0.02 apart may grow 9%: together they only have room for 2%, so the check must stop them."""
    domain, square, state = two_squares(0.02)
    engine = Engine(domain, square, 2, EngineParams(grow_move=0.0, grow_limit=2.0))
    engine.base_size = 1.0
    grown = grow(engine, state)
    polys = grown.polygons(domain, square)
    assert not engine.colliding(grown).any()
    assert shapely.area(shapely.intersection(polys[0], polys[1])) == 0.0
    assert float(shapely.distance(polys[0], polys[1])) < 1e-3  # touching, not stopped short
    assert grown.scales.max() > 1.015


def test_growth_keeps_out_of_a_barrier_slit():
    """A slit cut into the domain between the squares is boundary on both sides: nothing grows across it."""
    slit = box(1.995, 0.0, 2.005, 2.8)
    domain, square, state = two_squares(0.04, PlaneDomain(box(0, 0, 4, 3).difference(slit)))
    engine = Engine(domain, square, 2, EngineParams(grow_move=0.0, grow_limit=2.0))
    engine.base_size = 1.0
    grown = grow(engine, state)
    assert not engine.colliding(grown).any() and domain.contains(grown.polygons(domain, square)).all()
    assert grown.scales.min() > 1.005


def test_real_tiles_do_not_grow():
    tiles = convex(20, seed=3)
    layout = pack(rectangle(5, 5), tiles, seed=2, sizing=real_tiles(tiles, 1.0), iterations=2, relax_cycles=0,
                  permute_rounds=1, replace_rounds=1)
    assert "grow" not in layout.stats["coverage"] and check_layout(layout).ok


def pair_distances(layout):
    polys = layout.polygons()
    i, j = np.triu_indices(len(polys), 1)
    return shapely.distance(polys[i], polys[j]), shapely.distance(polys, layout.domain.geometry.boundary)


def test_gap_is_kept_between_tiles_and_half_of_it_from_the_boundary():
    gap = 0.08
    layout = pack(rectangle(5, 5), convex(20, seed=3), n=25, seed=7, iterations=2, relax_cycles=0, permute_rounds=1,
                  replace_rounds=1, min_gap=gap)
    between, boundary = pair_distances(layout)
    assert between.min() >= gap and boundary.min() >= gap / 2
    assert between.min() < 1.2 * gap  # growth closed up to the gap
    assert layout.params["min_gap"] == gap and check_layout(layout).ok


def test_check_finds_tiles_closer_than_the_recorded_gap():
    layout = pack(rectangle(5, 5), convex(20, seed=3), n=25, seed=7, stages="relax", iterations=2, relax_cycles=0)
    assert check_layout(layout).ok
    between, _ = pair_distances(layout)
    layout.params["min_gap"] = 2 * float(between.min()) + 1e-3
    report = check_layout(layout)
    assert not report.ok and len(report.crowded) >= 2 and "gap" in report.describe()


@pytest.mark.parametrize("gap", [0.0, 0.04])
def test_growth_and_gap_on_a_surface(gap):
    """The same stage on a mesh (Domain protocol only): coverage rises, the surface's own check passes, gap kept."""
    import trimesh

    from surface.domain import SurfaceDomain

    hemisphere = trimesh.intersections.slice_mesh_plane(trimesh.creation.icosphere(3), [0, 0, 1], [0, 0, 0])
    domain, tiles = SurfaceDomain(hemisphere), convex(20, seed=3)
    engine, state = relaxed(domain, tiles, 30, min_gap=gap)
    grown = grow(engine, state)
    assert engine.coverage(grown) > engine.coverage(state) + 0.01
    layout = grown.to_layout(domain, tiles, params={"min_gap": gap})
    report = check_layout(layout)
    assert report.ok, report.describe()
    if gap:  # the check sees the gap: asking for twice as much finds crowded tiles
        layout.params["min_gap"] = 2 * gap
        assert len(check_layout(layout).crowded) > 0
