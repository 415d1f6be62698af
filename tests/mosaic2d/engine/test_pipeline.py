import numpy as np
import pytest

from mosaic2d import InputError, load_domain, pack, rectangle, validate
from mosaic2d.engine.pipeline import parse_stages
from mosaic2d.geometry import signed_area
from mosaic2d.io.layout_file import layout_from_dict, layout_to_dict
from mosaic2d.tilesets import convex, letters


@pytest.fixture(scope="module")
def small_layout():
    return pack(rectangle(5, 5), convex(20, seed=3), n=25, seed=7, stages="relax", iterations=3)


def test_small_pack_is_valid_and_reports_recomputed_coverage(small_layout):
    report = validate(small_layout)
    assert report.ok and len(small_layout) == 25
    areas = sum(signed_area(t.polygon) for t in small_layout.tiles)
    assert small_layout.coverage == pytest.approx(areas / 25.0)
    assert 0.4 < small_layout.coverage < 1.0


def test_same_seed_same_layout_other_seed_other_layout(small_layout):
    again = pack(rectangle(5, 5), convex(20, seed=3), n=25, seed=7, stages="relax", iterations=3)
    for a, b in zip(small_layout.tiles, again.tiles):
        np.testing.assert_array_equal(a.polygon, b.polygon)
    other = pack(rectangle(5, 5), convex(20, seed=3), n=25, seed=8, stages="relax", iterations=3)
    assert not np.allclose(other.tiles[0].center, small_layout.tiles[0].center)


def test_concave_tiles_in_a_domain_with_a_hole():
    from shapely.geometry import Polygon

    from mosaic2d.plane import PlaneDomain

    domain = PlaneDomain(Polygon([(0, 0), (6, 0), (6, 6), (0, 6)], [[(2, 2), (4, 2), (4, 4), (2, 4)]]))
    layout = pack(domain, letters("CLTUV"), n=20, seed=1, stages="relax", iterations=3)
    assert validate(layout).ok


def test_layout_json_round_trip(small_layout):
    doc = layout_to_dict(small_layout)
    assert doc["format"] == "mosaicist.layout/1" and doc["domain"]["kind"] == "plane"
    back = layout_from_dict(doc)
    assert len(back) == len(small_layout)
    assert back.coverage == pytest.approx(small_layout.coverage, abs=1e-12)
    assert layout_to_dict(back) == doc


@pytest.mark.parametrize("bad", ["relax,replace", "fill,relax", "nonsense"])
def test_stage_selection_must_be_a_prefix(bad):
    with pytest.raises(InputError, match="prefix"):
        parse_stages(bad)


def test_stage_names_select_prefixes():
    assert parse_stages("replace") == ("relax", "permute", "replace")
    assert parse_stages(None) == ("relax", "permute", "replace", "fill", "grow")


def test_non_positive_n_is_an_input_error():
    with pytest.raises(InputError, match="n must be positive"):
        pack(load_domain("square"), convex(5), n=0)


def test_a_round_whose_result_overlaps_is_not_kept():
    """The rollback rule keeps a candidate only if it covers more *and* passes the collision check."""
    from mosaic2d.engine.pipeline import Engine, EngineParams
    from mosaic2d.engine.placement import TileState

    domain, tiles = rectangle(6, 6), convex(3, seed=1)
    engine = Engine(domain, tiles, 4, EngineParams())
    shape = np.zeros(4, dtype=int)
    centers = np.array([[1.5, 1.5], [4.5, 1.5], [1.5, 4.5], [4.5, 4.5]])
    state = TileState(shape, centers, np.zeros(4), np.full(4, 0.5))
    grown = state.with_(scales=np.full(4, 0.8))
    clash = grown.with_(centers=np.array([[1.5, 1.5], [1.9, 1.5], [1.5, 4.5], [4.5, 4.5]]))  # tiles 0 and 1 overlap
    assert engine._better(grown, state)
    assert not engine._better(clash, state) and engine.coverage(clash) > engine.coverage(state)
