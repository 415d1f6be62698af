"""CVT baselines (Hu et al. 2016 section 7.2): polygon-site Voronoi, fit-to-cell scaling, full runs."""

from __future__ import annotations

import json

import numpy as np
import pytest
import shapely
from shapely.geometry import box

from baselines.cvt import (
    animosaics,
    cell_axis,
    cvt_pack,
    fit_scales,
    fritzsche,
    nearest_boundary_axis,
)
from baselines.polygon_voronoi import moments, polygon_voronoi
from mosaic2d.engine.placement import initial_state
from mosaic2d.invariants import validate
from mosaic2d.plane import PlaneDomain, load_domain
from mosaic2d.tilesets import convex, letters


def _outlines(state, domain, tiles):
    return [np.asarray(p.exterior.coords)[:-1] for p in state.polygons(domain, tiles)]


def test_moments_of_rectangle_and_holed_square():
    m = moments([box(1, 2, 5, 3), box(0, 0, 4, 4).difference(box(0.5, 0.5, 1.5, 1.5))])
    assert np.allclose(m.area, [4.0, 15.0])
    assert np.allclose(m.centroid[0], [3.0, 2.5])
    assert np.allclose(m.covariance[0], [[16 / 12, 0], [0, 1 / 12]])
    assert m.major_axis_angle()[0] == pytest.approx(0.0)
    # square minus an off-centre hole: (16 * 2 - 1 * 1) / 15 on both axes
    assert np.allclose(m.centroid[1], [31 / 15, 31 / 15])


def test_voronoi_cells_partition_domain_and_contain_their_sites():
    domain = PlaneDomain(box(0, 0, 6, 4).difference(box(2.5, 1.5, 3.5, 2.5)))
    tiles = letters("LTCS")
    state = initial_state(domain, tiles, 24, np.random.default_rng(3))
    polys = state.polygons(domain, tiles)
    cells = polygon_voronoi(_outlines(state, domain, tiles), domain.geometry)
    assert shapely.area(cells).sum() == pytest.approx(domain.area, rel=1e-9)
    assert shapely.area(shapely.union_all(cells)) == pytest.approx(domain.area, rel=1e-9)
    assert shapely.covers(cells, polys).all()


def test_final_scaling_never_leaves_the_cell_and_touches_it():
    domain = load_domain("rect:8x8")
    tiles = letters("ACEGKMRWZ")  # concave tiles: containment is not just convexity
    state = initial_state(domain, tiles, 40, np.random.default_rng(7))
    cells = polygon_voronoi(_outlines(state, domain, tiles), domain.geometry)
    shapes = [tiles[int(k)].vertices for k in state.shape]
    scales = fit_scales(cells, shapes, state.centers, state.angles, np.sqrt(shapely.area(cells)))
    grown = state.with_(scales=scales)
    assert (scales > state.scales).all()
    assert shapely.covers(cells, grown.polygons(domain, tiles)).all()
    # maximal: 0.1% larger and most tiles poke out of their cell
    bigger = state.with_(scales=scales * 1.001).polygons(domain, tiles)
    assert (~shapely.covers(cells, bigger)).mean() > 0.9


def test_animosaics_aligns_tiles_with_nearest_boundary():
    domain = load_domain("rect:6x6")
    axis = nearest_boundary_axis(domain, None, None, np.array([[3.0, 0.5], [0.4, 3.0], [5.9, 2.0]]))
    assert np.allclose(np.mod(axis, np.pi), [0.0, np.pi / 2, np.pi / 2])
    layout = animosaics(domain, convex(20), n=30, seed=1, iterations=5)
    tile_axis = moments([t.polygon for t in convex(20)]).major_axis_angle()
    names = convex(20).names
    for t in layout.tiles:
        world = t.angle + tile_axis[names.index(t.shape)]
        # every tile's principal axis is parallel to a side of the square (mod pi/2)
        assert min(np.mod(world, np.pi / 2), np.pi / 2 - np.mod(world, np.pi / 2)) < 1e-9


@pytest.mark.parametrize("method", [animosaics, fritzsche])
def test_runs_are_valid_deterministic_and_scaled_up(method):
    domain = load_domain("rect:6x6")
    tiles = convex(30)
    a = method(domain, tiles, n=30, seed=5, iterations=8)
    b = method(domain, tiles, n=30, seed=5, iterations=8)
    validate(a)
    assert len(a) == 30
    assert [t.polygon.tolist() for t in a.tiles] == [t.polygon.tolist() for t in b.tiles]
    assert a.coverage > a.stats["coverage_before_scaling"]
    assert 0.45 < a.coverage < 0.9


def test_relaxation_never_grows_tiles_and_converges():
    domain = load_domain("rect:6x6")
    tiles = convex(30)

    def relaxed(k):
        run = cvt_pack(domain, tiles, cell_axis, method="f", n=30, seed=2, iterations=k, tol=0.0)
        return run.stats["coverage_before_scaling"]

    # tile sizes are fixed during the relaxation, except where a tile must shrink to fit its next cell
    fixed = [relaxed(k) for k in (1, 3, 6)]
    assert fixed[0] >= fixed[1] >= fixed[2]
    run = fritzsche(domain, tiles, n=30, seed=2)
    assert run.stats["converged"] and run.stats["iterations"] < 100


def test_cvt_pack_rejects_bad_options():
    from mosaic2d.errors import InputError

    with pytest.raises(InputError):
        cvt_pack(load_domain("rect:4x4"), convex(5), nearest_boundary_axis, method="x", n=5, iterations=0)


def test_cli_pack_animosaics(tmp_path):
    from cli.main import main

    p = tmp_path / "a.json"
    assert main(["pack", "--method", "animosaics", "--domain", "rect:6x6", "--n", "30", "--iterations", "5",
                 "--quiet", "--json", str(p)]) == 0
    doc = json.loads(p.read_text())
    assert doc["method"] == "animosaics" and doc["n_tiles"] == 30
    assert main(["check", str(p)]) == 0
