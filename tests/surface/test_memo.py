import numpy as np

from surface import memo
from surface.memo import PointMemo


def _compute(calls):
    def compute(points):
        calls.append(len(points))
        return points.sum(axis=1), np.floor(points).astype(np.int64)
    return compute


def test_memo_answers_as_fresh_and_computes_each_point_once():
    rng = np.random.default_rng(0)
    calls = []
    m = PointMemo(_compute(calls))
    a = rng.normal(size=(50, 3))
    b = np.vstack([a[10:30], rng.normal(size=(40, 3)), a[:5], a[:5]])  # seen, new, repeated
    for points in (a, b, b[::-1]):
        s, f = m(points)
        assert np.array_equal(s, points.sum(axis=1)) and np.array_equal(f, np.floor(points).astype(np.int64))
    assert calls == [50, 40]


def test_memo_hash_collision_is_not_an_answer(monkeypatch):
    monkeypatch.setattr(memo, "point_hash", lambda p: np.zeros(len(p), dtype=np.uint64))
    calls = []
    m = PointMemo(_compute(calls))
    a, b = np.array([[1.0, 2.0, 3.0]]), np.array([[4.0, 5.0, 6.0]])
    m(a)
    assert m(b)[0][0] == 15.0 and m(a)[0][0] == 6.0
    assert calls == [1, 1]


def test_memo_restarts_past_its_limit():
    calls = []
    m = PointMemo(_compute(calls), limit=10)
    points = np.arange(36.0).reshape(12, 3)
    m(points[:8])
    m(points[8:])  # 12 > 10: memory restarts with these
    assert len(m) == 4
    assert np.array_equal(m(points)[0], points.sum(axis=1))
