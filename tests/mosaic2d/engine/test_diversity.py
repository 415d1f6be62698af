"""Shape diversity: the over-use penalty, the cap, the frequency figures, and the engine with the knob."""

from __future__ import annotations

import numpy as np
import pytest

from mosaic2d.engine.diversity import ShapeBudget, frequency_stats, shape_weights
from mosaic2d.engine.pipeline import pack
from mosaic2d.plane import rectangle
from mosaic2d.tiles import make_tileset

# a square fits the square-ish hole regions of a square packing far better than a sliver or a spike
FAVOURED = make_tileset("favoured", [
    ("square", np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)),
    ("sliver", np.array([[0, 0], [6, 0], [6, 1], [0, 1]], float)),
    ("spike", np.array([[0, 0], [4, 0], [0.3, 1.0]], float)),
    ("ell", np.array([[0, 0], [3, 0], [3, 1], [1, 1], [1, 3], [0, 3]], float)),
])


def test_no_diversity_is_pure_shape_matching():
    budget = ShapeBudget(np.zeros(50, dtype=int), 4)
    score = np.array([0.3, 0.1, 0.2, 0.4])
    assert budget.choose(score, area=1.0, current=0) == 1
    assert budget.choose(score, area=1.0) == 1
    assert budget.counts.tolist() == [49, 2, 0, 0]


def test_an_over_used_shape_gives_way_to_a_slightly_worse_fit():
    shapes = np.r_[np.zeros(40, dtype=int), np.arange(1, 4).repeat(4)]  # shape 0 holds 40 of 52 tiles
    score = np.array([0.10, 0.15, 0.5, 0.5])  # shape 0 fits best
    assert ShapeBudget(shapes, 4, diversity=0.0).choose(score, area=1.0) == 0
    assert ShapeBudget(shapes, 4, diversity=0.1).choose(score, area=1.0) == 1
    # weights: asking for many of shape 0 makes it fair again
    assert ShapeBudget(shapes, 4, diversity=0.1, weights=[10, 1, 1, 1]).choose(score, area=1.0) == 0


def test_the_cap_is_never_exceeded():
    rng = np.random.default_rng(0)
    budget = ShapeBudget(np.arange(20) % 5, 5, max_share=0.25)
    for _ in range(200):
        current = None if rng.random() < 0.5 else int(rng.choice(np.flatnonzero(budget.counts)))
        budget.choose(rng.random(5) * np.array([0.1, 1, 1, 1, 1]), area=1.0, current=current)
        assert budget.counts.max() <= max(4, 0.25 * budget.counts.sum())  # 4 each at the start (20%)


def test_frequency_figures():
    assert frequency_stats(np.arange(40) % 4, 4) == {"top_share": 0.25, "fair_share": 0.25, "distinct": 4,
                                                    "entropy": pytest.approx(1.0)}
    one = frequency_stats(np.zeros(10, dtype=int), 4)
    assert one["top_share"] == 1.0 and one["distinct"] == 1 and one["entropy"] == 0.0


def test_weights_from_names():
    assert shape_weights(["a", "b", "c"], {"b": 3}).tolist() == [1.0, 3.0, 1.0]
    assert shape_weights(["a"], None) is None
    with pytest.raises(ValueError, match="no shape named 'z'"):
        shape_weights(["a", "b"], {"z": 1})
    with pytest.raises(ValueError, match="non-negative"):
        shape_weights(["a", "b"], {"a": -1})


def _run(**params):
    return pack(rectangle(8, 8), FAVOURED, n=48, seed=2, stages="replace", iterations=2, relax_cycles=0,
                relax_iterations=2, **params)


def test_with_the_knob_up_the_other_shapes_are_used():
    plain, varied = _run(), _run(diversity=1.0)
    top = lambda layout: layout.stats["shape_diversity"]["top_share"]
    assert plain.stats["shape_frequency"].get("square", 0) > 12  # replacement favours the square (fair: 12)
    assert top(varied) < top(plain)
    assert varied.stats["shape_diversity"]["entropy"] > plain.stats["shape_diversity"]["entropy"]


def test_the_cap_holds_through_the_engine():
    layout = _run(max_share=0.3)
    counts = layout.stats["shape_frequency"]
    assert max(counts.values()) <= max(0.3 * len(layout), 12)  # round-robin start: 12 each
