import numpy as np
import shapely

from mosaic2d.engine.partition import BARRIER, BARRIER_SHARE, chordal_axis, chordal_axis_of_sets
from mosaic2d.engine.placement import initial_state
from mosaic2d.geometry import resample_ring, similarity
from mosaic2d.invariants import overlapping_pairs
from mosaic2d.plane import rectangle
from mosaic2d.tilesets import convex, letters


def _configuration(tiles, n, grow, seed):
    domain = rectangle(6, 6)
    state = initial_state(domain, tiles, n, np.random.default_rng(seed))
    state = state.with_(scales=state.scales * grow)
    polys = state.polygons(domain, tiles)
    assert len(overlapping_pairs(polys)) == 0 and domain.contains(polys).all()
    pts, lab = [], []
    for i in range(n):
        ring = resample_ring(tiles[state.shape[i]].vertices, 40)
        pts.append(similarity(ring, state.scales[i], state.angles[i], state.centers[i]))
        lab.append(np.full(len(ring), i))
    barrier = domain.barrier_samples(0.05)
    axis = chordal_axis(np.vstack(pts + [barrier]), np.concatenate(lab + [np.full(len(barrier), BARRIER)]))
    return axis, polys, domain


def test_cells_are_disjoint_and_contain_their_tiles():
    for tiles, seed in [(convex(20, seed=1), 0), (letters("ACEGKMRSWZ"), 1)]:
        axis, polys, domain = _configuration(tiles, 30, 3.0, seed)
        cells = axis.cells(30)
        assert shapely.is_valid(cells).all()
        assert len(overlapping_pairs(cells)) == 0
        assert shapely.covers(cells, polys).all()
        assert shapely.covers(domain.geometry.buffer(1e-9), shapely.union_all(cells))


def test_directed_segments_have_their_cell_on_the_left():
    axis, polys, _ = _configuration(convex(10, seed=2), 20, 2.5, 3)
    cells = axis.cells(20)
    mid = 0.5 * (axis.start + axis.end)
    e = axis.end - axis.start
    normal = np.c_[-e[:, 1], e[:, 0]] / np.linalg.norm(e, axis=1)[:, None]
    probe = mid + 1e-6 * normal
    inside = shapely.covers(cells[axis.label], shapely.points(probe))
    assert inside.mean() > 0.99  # all but numerically degenerate slivers


def test_a_tile_s_cell_reaches_the_barrier_share_of_the_way_to_it():
    """Tile samples on x = 0, barrier samples on x = 1: chords and the cell end at x = BARRIER_SHARE (section 5.3)."""
    pts = np.array([[0, 0], [0, 1], [0, 2], [1, 0.5], [1, 1.5]], dtype=float)
    axis = chordal_axis(pts, np.array([0, 0, 0, BARRIER, BARRIER]))
    assert set(axis.label.tolist()) == {0}  # a barrier bounds no cell of its own
    xs = np.concatenate([axis.start[:, 0], axis.end[:, 0]])
    np.testing.assert_allclose(xs.max(), BARRIER_SHARE)
    cell = axis.cells(1)[0]
    np.testing.assert_allclose(cell.bounds[2], BARRIER_SHARE)
    # the same between two tiles: the midpoints
    tiles = chordal_axis(pts, np.array([0, 0, 0, 1, 1])).cells(2)
    np.testing.assert_allclose(tiles[0].bounds[2], 0.5)


def test_weights_split_the_gap_between_two_tiles_by_their_ratio():
    pts = np.array([[0, 0], [0, 1], [0, 2], [1, 0.5], [1, 1.5]], dtype=float)
    axis = chordal_axis(pts, np.array([0, 0, 0, 1, 1]), weights=np.array([2.0, 1.0]))
    np.testing.assert_allclose(np.unique(np.round(np.r_[axis.start[:, 0], axis.end[:, 0]], 9)), [2 / 3])
    cells = axis.cells(2)
    np.testing.assert_allclose([cells[0].bounds[2], cells[1].bounds[0]], [2 / 3, 2 / 3])


def test_weighted_cells_are_disjoint_contain_their_tiles_and_lie_left_of_their_chords():
    plain, _, _ = _configuration(convex(20, seed=1), 30, 3.0, 0)
    weights = np.random.default_rng(5).uniform(0.5, 2.0, 30)
    axis = chordal_axis(plain.points, plain.labels, weights=weights)
    cells = axis.cells(30)
    assert len(overlapping_pairs(cells)) == 0
    own = axis.labels >= 0  # every sample lies in its tile's cell (between samples a light tile's may be cut)
    assert shapely.covers(cells[axis.labels[own]], shapely.points(axis.points[own])).all()
    heavy = weights > np.median(weights)  # the heavier tiles take more of the space than without weights
    assert shapely.area(cells[heavy]).sum() > shapely.area(plain.cells(30)[heavy]).sum()
    e = axis.end - axis.start
    normal = np.c_[-e[:, 1], e[:, 0]] / np.linalg.norm(e, axis=1)[:, None]
    probe = 0.5 * (axis.start + axis.end) + 1e-6 * normal
    assert shapely.covers(cells[axis.label], shapely.points(probe)).mean() > 0.99


def test_triangle_classification_on_a_hand_made_case():
    # two tiles (labels 0 and 1) facing each other: every chord separates 0 from 1
    pts = np.array([[0, 0], [0, 1], [0, 2], [1, 0.5], [1, 1.5]], dtype=float)
    lab = np.array([0, 0, 0, 1, 1])
    axis = chordal_axis(pts, lab)
    assert set(np.unique(axis.label)) == {0, 1}
    # chord end points are midpoints of external edges or triangle centroids, all strictly between x=0 and x=1
    xs = np.concatenate([axis.start[:, 0], axis.end[:, 0]])
    assert np.all((xs > 0) & (xs < 1))
    np.testing.assert_allclose(np.unique(np.round(xs, 9)), [0.5])
    assert axis.adjacency().tolist() == [[0, 1]]


def _reference_regions(axis, limit):
    """Section 6.1's region growing as plain set iteration (the specification of the compiled search)."""
    tri, lab, T = axis.triangles, axis.labels, len(axis.triangles)
    own = lab[tri]
    seed = np.flatnonzero((own[:, 0] == own[:, 1]) & (own[:, 1] == own[:, 2]) & (own[:, 0] >= 0))
    region = set((own[seed, 0].astype(np.int64) * T + seed).tolist())
    while True:
        new = set()
        for key in region:
            tile, t = divmod(key, T)
            for k in range(3):
                a, b, across = tri[t, (k + 1) % 3], tri[t, (k + 2) % 3], axis.neighbors[t, k]
                reaches = lab[a] != tile and lab[b] != tile
                if across >= 0 and not reaches and np.linalg.norm(axis.points[a] - axis.points[b]) >= limit:
                    new.add(tile * T + int(across))
        if new <= region:
            return np.array(sorted(region))
        region |= new


def test_hole_region_growing_matches_the_set_iteration():
    from mosaic2d.engine.partition import _grow_regions

    axis, polys, _ = _configuration(convex(10, seed=4), 25, 2.0, 5)
    for limit in (0.0, 0.05, 0.2):
        got = _grow_regions(axis.triangles.astype(np.int64), axis.neighbors.astype(np.int64),
                            axis.labels.astype(np.int64), axis.points, limit, 25)
        np.testing.assert_array_equal(got, _reference_regions(axis, limit))
    holes = axis.hole_regions(25)
    inside = shapely.area(shapely.intersection(holes, polys)) / shapely.area(polys)
    assert inside.min() > 0.999  # a tile's vacancy contains the tile


def test_adjacency_is_every_pair_of_tiles_joined_by_a_delaunay_edge():
    axis, _, _ = _configuration(convex(10, seed=4), 25, 2.0, 5)
    joined = set()
    for t in axis.triangles:
        for a, b in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0])):
            i, j = sorted((int(axis.labels[a]), int(axis.labels[b])))
            if i != j and i >= 0:
                joined.add((i, j))
    assert len(joined) > 25  # tiles have several neighbours each
    assert {tuple(p) for p in axis.adjacency().tolist()} == joined


def test_sets_triangulated_in_batches_give_each_inner_cell_of_the_whole():
    rng = np.random.default_rng(3)
    grid = np.stack(np.meshgrid(np.arange(4.0), np.arange(4.0)), -1).reshape(-1, 2) * 2.0
    inner = np.flatnonzero((grid > 1).all(axis=1) & (grid < 5).all(axis=1))  # the 4 tiles no set's hull meets
    ring = np.linspace(0, 2 * np.pi, 24, endpoint=False)
    sets, labels = [], []
    for k in range(7):  # charts side by side: 16 round tiles each, the inner 4 surrounded by the others
        centres = grid + rng.uniform(-0.2, 0.2, grid.shape) + [40.0 * k, 0.0]
        sets.append((centres[:, None] + 0.7 * np.stack([np.cos(ring), np.sin(ring)], -1)).reshape(-1, 2))
        labels.append(np.repeat(np.arange(16) + 16 * k, 24))
    whole = chordal_axis(np.vstack(sets), np.concatenate(labels))
    joined = chordal_axis_of_sets(sets, labels, batches=3)
    assert np.array_equal(joined.points, whole.points) and np.array_equal(joined.labels, whole.labels)
    t = np.arange(len(joined.triangles))
    for k in range(3):  # neighbours are mutual
        n = joined.neighbors[:, k]
        assert all(row in joined.neighbors[m] for row, m in zip(t[n >= 0], n[n >= 0]))
    alone = chordal_axis_of_sets(sets, labels, batches=7)  # a set per batch: no triangle joins two sets
    of_set = np.repeat(np.arange(7), [len(s) for s in sets])
    assert (of_set[alone.triangles] == of_set[alone.triangles[:, :1]]).all()
    assert not (of_set[whole.triangles] == of_set[whole.triangles[:, :1]]).all()
    own = (inner[None] + 16 * np.arange(7)[:, None]).ravel()
    for axis in (joined, alone):  # the cells of tiles inside a set are the whole's, exactly
        assert all(shapely.equals(a, b) for a, b in zip(whole.cells(112)[own], axis.cells(112)[own]))
