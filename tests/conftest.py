"""Shared fixtures: a small geometry catalogue and the optional shared data folder."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from shapely.geometry import Polygon, box

from mosaic2d.data import data_folder

CATALOGUE = {
    "square": box(0, 0, 2, 2),
    "rectangle": box(0, 0, 3, 1),
    "square_with_hole": Polygon([(0, 0), (4, 0), (4, 4), (0, 4)], [[(1.5, 1.5), (2.5, 1.5), (2.5, 2.5), (1.5, 2.5)]]),
    "concave_l": Polygon([(0, 0), (4, 0), (4, 1.2), (1.2, 1.2), (1.2, 4), (0, 4)]),
    "star": Polygon([(np.cos(t) * (2 if k % 2 == 0 else 1), np.sin(t) * (2 if k % 2 == 0 else 1))
                     for k, t in enumerate(np.linspace(0, 2 * np.pi, 10, endpoint=False))]),
}


@pytest.fixture(params=sorted(CATALOGUE))
def container(request):
    """Every polygon of the catalogue in turn."""
    return CATALOGUE[request.param]


@pytest.fixture
def shared_data() -> Path:
    """The shared data folder (:func:`mosaic2d.data.data_folder`); skips the test where it is absent (a fresh clone)."""
    folder = data_folder()
    if folder is None:
        pytest.skip("shared data folder not present")
    return folder


def _grid_doc(hole: bool = False) -> dict:
    """A valid layout document: convex tiles at the centres of a 3x3 grid of unit cells.

    With ``hole``, the middle cell is a hole of the domain and has no tile.
    """
    from mosaic2d.engine.placement import TileState
    from mosaic2d.io.layout_file import layout_to_dict
    from mosaic2d.plane import PlaneDomain
    from mosaic2d.tilesets import convex

    outer = [(0, 0), (3, 0), (3, 3), (0, 3)]
    domain = PlaneDomain(Polygon(outer, [[(1, 1), (2, 1), (2, 2), (1, 2)]] if hole else []), name="grid")
    cells = [(i, j) for j in range(3) for i in range(3) if not (hole and (i, j) == (1, 1))]
    k = len(cells)
    state = TileState(np.arange(k) % 3, np.array(cells, dtype=float) + 0.5, np.linspace(0.0, 2.5, k), np.full(k, 0.55))
    doc = layout_to_dict(state.to_layout(domain, convex(3, seed=5), method="hu2016", seed=0,
                                         stats={"coverage": {"relax": 0.0}, "n_tiles": k}))
    return consistent(doc)


def consistent(doc: dict) -> dict:
    """``doc`` with its claims (coverage, n_tiles, stats) made true for its tiles, so only a crafted defect is left."""
    from mosaic2d.io.layout_file import layout_from_dict

    coverage = layout_from_dict(doc).coverage
    doc["coverage"] = coverage
    doc["n_tiles"] = len(doc["tiles"])
    doc["stats"] = {"coverage": {"relax": coverage}, "n_tiles": len(doc["tiles"])}
    return doc


def _shifted(tile: dict, dx: float, dy: float) -> dict:
    """The tile moved rigidly (polygon and centre together, so its pose stays consistent)."""
    out = dict(tile)
    out["polygon"] = (np.asarray(tile["polygon"]) + (dx, dy)).tolist()
    out["center"] = (np.asarray(tile["center"]) + (dx, dy)).tolist()
    return out


def _set(doc: dict, k: int, key: str, value) -> dict:
    doc["tiles"][k][key] = value
    return doc


def _swap_first_vertices(doc: dict) -> dict:
    ring = doc["tiles"][0]["polygon"]
    ring[0], ring[1] = ring[1], ring[0]
    return doc


#: Defects crafted into a valid grid layout (:func:`grid_doc`); each leaves its claims true where it can.
DEFECTS = {
    "overlapping": lambda d: consistent(_replace_tile(d, 0, _shifted(d["tiles"][0], 1.1, 0.0))),
    "duplicated": lambda d: consistent({**d, "tiles": d["tiles"] + [dict(d["tiles"][4])]}),
    "outside": lambda d: consistent(_replace_tile(d, 0, _shifted(d["tiles"][0], -0.45, 0.0))),
    "self_intersecting": _swap_first_vertices,
    "off_centre": lambda d: _set(d, 3, "center", (np.asarray(d["tiles"][3]["center"]) + (0.01, 0.0)).tolist()),
    "off_scale": lambda d: _set(d, 3, "scale", d["tiles"][3]["scale"] * 1.01),
    "off_angle": lambda d: _set(d, 3, "angle", d["tiles"][3]["angle"] + 0.05),
    "off_shape": lambda d: _set(d, 3, "shape", d["tiles"][4]["shape"]),
}


def _replace_tile(doc: dict, k: int, tile: dict) -> dict:
    doc["tiles"][k] = tile
    return doc


@pytest.fixture
def crafted():
    """Namespace of layout-crafting helpers: ``defects`` (name -> doc -> doc), ``shifted``, ``consistent``."""
    from types import SimpleNamespace

    return SimpleNamespace(defects=DEFECTS, shifted=_shifted, consistent=consistent)


@pytest.fixture
def grid_doc() -> dict:
    """A valid 9-tile layout document (see :func:`_grid_doc`)."""
    return _grid_doc()


@pytest.fixture
def holed_grid_doc() -> dict:
    """A valid 8-tile layout document on a domain with a hole in the middle."""
    return _grid_doc(hole=True)
