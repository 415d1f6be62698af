"""``validate`` / ``check_layout`` on crafted bad layouts: each defect is found, with its reason."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from mosaic2d import InvariantError, validate
from mosaic2d.invariants import check_layout, pose_mismatches
from mosaic2d.io.layout_file import layout_from_dict
from mosaic2d.tilesets import convex

GEOMETRIC = {
    "overlapping": "1 overlapping tile pairs (first: [0, 1])",
    "duplicated": "1 overlapping tile pairs (first: [4, 9], 1 of them duplicated tiles)",
    "outside": "1 tiles outside the domain (first: 0)",
    "self_intersecting": "tiles that are not simple planar polygons (first: 0)",
}
POSE = ["off_centre", "off_scale", "off_angle", "off_shape"]


def test_the_crafted_layouts_are_valid_before_the_defect(grid_doc, holed_grid_doc):
    for doc in (grid_doc, holed_grid_doc):
        layout = layout_from_dict(doc)
        report = validate(layout)
        assert report.ok and report.describe() == "ok"
        assert len(pose_mismatches(layout.tiles)) == 0


@pytest.mark.parametrize("defect", list(GEOMETRIC))
def test_validate_names_each_geometric_defect(grid_doc, crafted, defect):
    layout = layout_from_dict(crafted.defects[defect](grid_doc))
    report = check_layout(layout)
    assert not report.ok
    assert GEOMETRIC[defect] in report.describe()
    with pytest.raises(InvariantError, match="violates its invariants"):
        validate(layout)


def test_a_tile_in_a_hole_of_the_domain_is_outside(holed_grid_doc, crafted):
    holed_grid_doc["tiles"].append(crafted.shifted(holed_grid_doc["tiles"][0], 1.0, 1.0))  # into the hole cell
    report = check_layout(layout_from_dict(holed_grid_doc))
    np.testing.assert_array_equal(report.outside, [8])
    assert report.describe() == "1 tiles outside the domain (first: 8)"


@pytest.mark.parametrize("defect", POSE)
def test_a_polygon_that_disagrees_with_its_pose_is_found(grid_doc, crafted, defect):
    layout = layout_from_dict(crafted.defects[defect](grid_doc))
    report = check_layout(layout)
    np.testing.assert_array_equal(report.mismatched, [3])
    assert report.overlaps.size == 0 and report.outside.size == 0
    assert "1 tiles whose polygon disagrees with their shape, scale, angle and centre (first: 3)" in report.describe()
    with pytest.raises(InvariantError):
        validate(layout)


def test_pose_against_the_tile_set_itself_finds_a_consistently_wrong_shape(grid_doc):
    # every tile of one shape turned by the same extra angle: consistent among themselves, wrong against the set
    for t in grid_doc["tiles"]:
        if t["shape"] == "convex-000":
            t["angle"] += 0.3
    layout = layout_from_dict(grid_doc)
    assert len(pose_mismatches(layout.tiles)) == 0  # siblings agree with each other: only the tile set tells
    reference = {t.name: t.vertices for t in convex(3, seed=5)}
    assert check_layout(layout, reference).mismatched.tolist() == [0, 3, 6]


def test_pose_check_tolerates_rounding_but_not_a_visible_move(grid_doc):
    tile = grid_doc["tiles"][2]
    tile["polygon"] = (np.asarray(tile["polygon"]) + 1e-12).tolist()
    assert check_layout(layout_from_dict(grid_doc)).ok
    tile["polygon"] = (np.asarray(tile["polygon"]) + 1e-4).tolist()
    assert check_layout(layout_from_dict(grid_doc)).mismatched.tolist() == [2]


def test_touching_tiles_are_not_an_overlap():
    from shapely.geometry import box

    from mosaic2d.invariants import check_polygons
    from mosaic2d.plane import PlaneDomain

    polys = np.array([box(0, 0, 1, 1), box(1, 0, 2, 1), box(0, 1, 1, 2)], dtype=object)
    report = check_polygons(polys, PlaneDomain(box(0, 0, 2, 2)))
    assert report.ok and report.coverage == pytest.approx(0.75)


def test_containment_tolerates_rounding_but_not_a_sliver_outside(grid_doc, crafted):
    tile = grid_doc["tiles"][0]
    left = min(x for x, _ in tile["polygon"])
    for poke, outside in ((1e-12, []), (1e-3, [0])):  # a 1e-3 poke leaves about 2e-5 of the tile outside
        doc = copy.deepcopy(grid_doc)
        doc["tiles"][0] = crafted.shifted(tile, -left - poke, 0.0)
        assert check_layout(layout_from_dict(doc)).outside.tolist() == outside


@pytest.mark.parametrize("claim", ["scale", "center"])
def test_a_claim_wrong_for_every_tile_alike_is_found_without_the_tile_set(grid_doc, claim):
    # siblings agree with each other, so only the meta objects' unit area and centroid at the origin tell
    for t in grid_doc["tiles"]:
        if claim == "scale":
            t["scale"] *= 1.01
        else:
            a = t["angle"]
            t["center"] = (np.asarray(t["center"]) + 0.01 * t["scale"] * np.array([np.cos(a), np.sin(a)])).tolist()
    assert pose_mismatches(layout_from_dict(grid_doc).tiles).tolist() == list(range(9))
