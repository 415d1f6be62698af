import numpy as np
import pytest
import shapely
from shapely.geometry import Polygon, box

from mosaic2d.engine.containment import (
    MAX_ROTATION,
    container_edges,
    largest_inside,
    nearest_pairs,
    solve,
)
from mosaic2d.geometry import resample_ring, similarity
from mosaic2d.tilesets import convex, letters

CONVEX = convex(12, seed=7)
LETTERS = letters("ACFLSTUVXZ")


def test_unit_square_grows_to_fill_square_container():
    tile = np.array([[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]])
    s, a, c = largest_inside(tile, box(0, 0, 2, 2), (1.0, 1.0), scale=0.2)
    assert s == pytest.approx(2.0, rel=0.03)
    assert abs(a) < 1e-6
    np.testing.assert_allclose(c, [1.0, 1.0], atol=0.05)


@pytest.mark.parametrize("tile", list(CONVEX) + list(LETTERS), ids=lambda t: t.name)
def test_result_stays_inside_every_catalogue_container(tile, container):
    start = shapely.point_on_surface(container)
    s, a, c = largest_inside(tile.vertices, container, (start.x, start.y))
    placed = Polygon(similarity(tile.vertices, s, a, c))
    assert container.covers(placed)
    assert s > 0


def test_random_containers_property():
    rng = np.random.default_rng(3)
    for trial in range(12):
        tile = (CONVEX if trial % 2 else LETTERS)[trial % 10]
        pts = rng.uniform(-1, 1, (12, 2))
        cell = shapely.concave_hull(shapely.MultiPoint(pts), ratio=0.6)
        if cell.geom_type != "Polygon" or cell.area < 0.3:
            cell = shapely.convex_hull(shapely.MultiPoint(pts))
        start = shapely.point_on_surface(cell)
        s, a, c = largest_inside(tile.vertices, cell, (start.x, start.y))
        assert cell.covers(Polygon(similarity(tile.vertices, s, a, c)))


def test_solve_never_shrinks_and_respects_rotation_bound():
    rng = np.random.default_rng(0)
    cell = box(-1, -1, 1, 1)
    start, end = container_edges(cell, 0.05)
    rings, owners, centers = [], [], []
    for k, tile in enumerate(CONVEX[:6]):
        ring = resample_ring(tile.vertices, 40)
        rings.append(similarity(ring, 0.3, rng.uniform(-3, 3), (0, 0)))
        owners.append(np.full(len(ring), k))
        centers.append(rng.uniform(-0.3, 0.3, 2))
    # the same square cell for six independent tiles: the LPs are separate blocks
    K = len(start)
    start6, end6 = np.tile(start, (6, 1)), np.tile(end, (6, 1))
    label6 = np.repeat(np.arange(6), K)
    local, owner, centers = np.vstack(rings), np.concatenate(owners), np.array(centers)
    res = solve(local, owner, centers, start6, end6, label6, margin=np.full(6, 1e-3))
    assert np.all(res.scale >= 1.0)
    assert np.all(np.abs(res.rotation) <= MAX_ROTATION + 1e-9)
    assert np.all(res.scale > 1.5)  # plenty of room in the square


def test_nearest_pairs_match_only_own_tile():
    samples = np.array([[0.0, 0.0], [1.0, 0.0], [0.1, 0.0]])
    owner = np.array([0, 0, 1])
    start = np.array([[0.2, 1.0], [0.9, 1.0]])
    end = np.array([[0.3, 1.0], [1.0, 1.0]])
    pairs = nearest_pairs(samples, owner, start, end, np.array([0, 1]))
    assert set(map(tuple, pairs)) == {(0, 0), (2, 1)}


def test_a_tile_with_room_to_slide_ends_in_the_middle_of_its_room():
    # a square half the height of a 3x1 cell grows to the full height, then is free only along x:
    # the default solver ends in the centre of that optimal face, not at one end of it (section 5.4)
    square = resample_ring(np.array([[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]]), 32) * 0.5
    start, end = container_edges(box(0, 0, 3, 1), 0.05)
    res = solve(square, np.zeros(len(square), dtype=int), np.array([[0.5, 0.5]]), start, end,
                np.zeros(len(start), dtype=int), np.array([0.0]))
    assert res.scale[0] == pytest.approx(2.0)
    assert 0.5 + res.translation[0, 0] == pytest.approx(1.5, abs=0.05)
    assert res.translation[0, 1] == pytest.approx(0.0, abs=1e-6)


def test_updating_the_E_i_sets_keeps_grown_tiles_inside_concave_cells():
    # section 5.4: E_i must follow the moving tile. With the first solve's sets alone, 8 of these 60
    # tiles end with more than 1e-4 of their area outside the cell (up to 5%); with the update none do.
    # Not a guarantee (over seeds 0-199, 7 still do, up to 1.4%): the engine's exact check pulls those back.
    tiles = list(CONVEX) + list(LETTERS)
    spill = []
    for trial in range(60):
        cell = shapely.concave_hull(shapely.MultiPoint(np.random.default_rng(trial).uniform(-1, 1, (12, 2))), ratio=0.5)
        if cell.geom_type != "Polygon" or cell.area < 0.3:
            continue
        ring = resample_ring(tiles[trial % len(tiles)].vertices, 32)
        centre = np.array(shapely.point_on_surface(cell).coords[0])
        scale = 0.3
        while not cell.covers(Polygon(similarity(ring, scale, 0.0, centre))):
            scale *= 0.7
        local = similarity(ring, scale, 0.0, (0, 0))
        start, end = container_edges(cell, 0.05)
        res = solve(local, np.zeros(len(ring), dtype=int), centre[None], start, end,
                    np.zeros(len(start), dtype=int), np.array([0.0]))
        grown = Polygon(similarity(local, res.scale[0], res.rotation[0], centre + res.translation[0]))
        spill.append(shapely.area(shapely.difference(grown, cell)) / grown.area)
    assert max(spill) < 1e-4
