"""sparrow as a peer (baselines.sparrow): the same tiles, packed by it into a strip, checked by our invariants."""

from collections import Counter

import numpy as np
import pytest

from baselines import sparrow
from mosaic2d import InputError, load_domain, load_tileset, pack
from mosaic2d.realtiles.fixed_size import real_tiles


@pytest.fixture(scope="module")
def real_layout():
    tiles = load_tileset("convex:6")
    return pack(load_domain("rect:4x4"), tiles, seed=3, sizing=real_tiles(tiles, 0.8), stages="relax",
                barriers=(0.6, 1.0), iterations=2, relax_cycles=0)


def test_sparrow_packs_exactly_our_tiles_into_a_strip_of_the_domain_height(real_layout):
    pytest.importorskip("spyrrow")
    strip = sparrow.strip_pack(real_layout, seconds=1, workers=1, seed=0)
    assert strip.method == "sparrow" and len(strip.tiles) == len(real_layout.tiles)
    assert Counter(t.shape for t in strip.tiles) == Counter(t.shape for t in real_layout.tiles)
    ours = sorted(round(t.area, 9) for t in real_layout.tiles)
    assert sorted(round(t.area, 9) for t in strip.tiles) == ours  # every tile at its own size, never scaled
    _, _, length, height = strip.domain.geometry.bounds
    assert height == pytest.approx(4.0) and length == pytest.approx(strip.stats["length"])
    # coverage is recomputed from the placed outlines, and is sparrow's own density
    assert strip.coverage == pytest.approx(sum(ours) / (length * height))
    assert strip.coverage == pytest.approx(strip.stats["density"], abs=1e-6)


def test_without_spyrrow_the_peer_is_a_one_line_input_error(real_layout, monkeypatch):
    import builtins

    real_import = builtins.__import__
    monkeypatch.setattr(builtins, "__import__",
                        lambda name, *a, **k: (_ for _ in ()).throw(ImportError(name)) if name == "spyrrow"
                        else real_import(name, *a, **k))
    assert not sparrow.available()
    with pytest.raises(InputError, match="pip install mosaicist\\[peers\\]"):
        sparrow.strip_pack(real_layout)


def test_item_outlines_are_the_tiles_turned_back_to_angle_zero(real_layout):
    items = sparrow._items(real_layout)
    assert sum(count for _, count in items.values()) == len(real_layout.tiles)
    for t in real_layout.tiles:
        outline, _ = items[(t.shape, round(float(t.scale), 12))]
        c, s = np.cos(t.angle), np.sin(t.angle)
        placed = outline @ np.array([[c, s], [-s, c]]) + t.center
        np.testing.assert_allclose(placed, t.polygon, atol=1e-9)
