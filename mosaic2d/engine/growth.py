"""Final growth: close the clearance the partition leaves (a stage after Hu et al. 2016's Algorithm 1).

Algorithm 2 keeps every tile inside its chordal-axis cell with a margin
(section 5.4), so a finished layout still has a thin gap between neighbours.
This stage lets every tile grow about its centre until it touches a
neighbour or the domain boundary, by bisection on its scale, and then tries
a cheap local move: a small translation away from one of its nearest
neighbours, kept when the moved tile fits at a larger scale. No two tiles
of one colour class of the neighbour graph can touch, so a whole class is
tested in one call of the domain's exact check (with every tile it can
reach, which stay put): every accepted pose has passed that check against
its neighbours' final poses.

Everything goes through the :class:`~mosaic2d.domain.Domain` protocol
(:meth:`Engine.colliding` builds the outlines with ``tile_polygons`` and
checks them with ``conflicts``; moves go through ``blend``), so the stage
works alike in the plane, in pictures with barrier slits and on surfaces.
This is not part of the paper; it is named ``grow`` in the stage list.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from .placement import TileState

#: Bisection steps on a tile's scale factor (0.09 / 2**8: a tile ends within 0.04% of touching).
BISECTIONS = 8
#: Nearest neighbours a tile tries to move away from, one translation each.
MOVE_DIRECTIONS = 6


def grow(engine, state: TileState) -> TileState:
    """Grow every tile until it touches, with local moves, over ``engine.params.grow_sweeps`` sweeps.

    Parameters (fields of :class:`~mosaic2d.engine.pipeline.EngineParams`):
    ``grow_sweeps`` sweeps; in each a tile may grow by at most ``grow_step``
    (linear, moves included) and never beyond ``grow_limit`` times its
    desired size (the paper's size range, Fig. 5c-d); ``grow_move`` is the
    translation of a move as a fraction of the tile's scale, halved every
    sweep (0: no moves, one sweep suffices); ``move_gain`` the scale gain a
    move must allow.

    The neighbour graph of a sweep pairs tiles that could touch at their
    largest in that sweep (grown to ``top`` and moved), so the tiles a class
    is checked against are all the tiles it can reach.
    """
    p = engine.params
    if p.grow_sweeps == 0 or len(state) == 0:
        return state
    radius = engine.radii[state.shape]
    cap = p.grow_limit * engine.desired(state)
    for sweep in range(p.grow_sweeps if p.grow_move > 0 else 1):
        move = p.grow_move * 0.5**sweep
        top = np.minimum((1.0 + p.grow_step) * state.scales, cap)
        # a move on a surface lands where the domain puts the target back: twice the step bounds it
        reach = (radius + 2.0 * move) * np.maximum(top, state.scales) + engine.clearance
        adjacency = _adjacency(neighbour_pairs(state.centers, reach), len(state))
        order = np.argsort(state.scales / engine.desired(state), kind="stable")  # the smallest first
        for members in colour_classes(adjacency, order):
            members = members[top[members] > state.scales[members] * (1.0 + 1e-9)]
            if len(members) == 0:
                continue
            others = np.setdiff1d(np.concatenate([adjacency[i] for i in members]), members)
            state = _grow(engine, state, members, others, top[members])
            if move > 0:
                state = _move(engine, state, members, others, adjacency, move, top)
    return state


def neighbour_pairs(centers: np.ndarray, reach: np.ndarray) -> np.ndarray:
    """Pairs ``i < j`` whose centres are closer than ``reach[i] + reach[j]``, ``(p, 2)``.

    ``reach`` bounds the distance from a tile's centre to any point of its
    outline, so tiles not paired cannot touch (in 3D too: a tile is planar
    and within ``reach`` of its centre).
    """
    if len(centers) < 2:
        return np.empty((0, 2), dtype=int)
    pairs = cKDTree(centers).query_pairs(2.0 * float(reach.max()), output_type="ndarray")
    d = np.linalg.norm(centers[pairs[:, 0]] - centers[pairs[:, 1]], axis=1)
    return pairs[d < reach[pairs[:, 0]] + reach[pairs[:, 1]]]


def colour_classes(adjacency: list[np.ndarray], order: np.ndarray) -> list[np.ndarray]:
    """Greedy colouring in ``order``: classes of tiles no two of which are adjacent."""
    colour = np.full(len(adjacency), -1)
    for i in order:
        used = colour[adjacency[i]]
        free = np.setdiff1d(np.arange(len(used) + 1), used)
        colour[i] = free[0]
    return [np.flatnonzero(colour == c) for c in range(colour.max() + 1)]


def _adjacency(pairs: np.ndarray, n: int) -> list[np.ndarray]:
    both = np.concatenate([pairs, pairs[:, ::-1]]) if len(pairs) else np.empty((0, 2), dtype=int)
    both = both[np.lexsort((both[:, 1], both[:, 0]))]
    return np.split(both[:, 1], np.searchsorted(both[:, 0], np.arange(1, n)))


def _blocked(engine, state: TileState, members: np.ndarray, others: np.ndarray) -> np.ndarray:
    """Which ``members`` collide (the exact check) with ``others`` or the domain, ``(m,) bool``.

    Only pairs with a member are tested: the others stay put and were valid together.
    """
    among = np.arange(len(members) + len(others)) < len(members)
    return engine.colliding(state.take(np.concatenate([members, others])), among)[:len(members)]


def _scaled(state: TileState, members: np.ndarray, factor: np.ndarray) -> TileState:
    scales = state.scales.copy()
    scales[members] *= factor
    return state.with_(scales=scales)


def _grow(engine, state: TileState, members, others, top: np.ndarray) -> TileState:
    """Each member at the largest scale up to ``top`` the check accepts (bisection on the factor, ``top`` tried first)."""
    lo = np.ones(len(members))
    hi = np.maximum(top / state.scales[members], 1.0)
    for k in range(BISECTIONS):
        open_ = hi - lo > 1e-12
        if not open_.any():
            break
        trial = np.where(open_, hi if k == 0 else 0.5 * (lo + hi), lo)
        blocked = _blocked(engine, _scaled(state, members, trial), members, others) & open_
        hi = np.where(blocked, trial, hi)
        lo = np.where(blocked | ~open_, lo, trial)
    return _scaled(state, members, lo)


def _move(engine, state: TileState, members, others, adjacency, move: float, top: np.ndarray) -> TileState:
    """Translate members away from a near neighbour where that lets them grow, then grow them again.

    Candidate ``k`` of a tile moves it by ``move`` times its scale away from
    its ``k``-th nearest neighbour (nearest relative to the two tiles' sizes)
    and asks for ``1 + move_gain`` times its scale; the first accepted
    candidate is kept.
    """
    p = engine.params
    directions, has = _away(state, members, adjacency, engine.radii)
    moved = np.zeros(len(members), dtype=bool)
    for k in range(directions.shape[1]):
        trying = has[:, k] & ~moved & (state.scales[members] * (1.0 + p.move_gain) <= top[members])
        if not trying.any():
            break
        sub = members[trying]
        target = state.centers[sub] + move * state.scales[sub, None] * directions[trying, k]
        centers, angles = state.centers.copy(), state.angles.copy()
        centers[sub], angles[sub] = engine.domain.blend(state.centers[sub], state.angles[sub], target,
                                                        state.angles[sub], np.ones(len(sub)))
        factor = np.where(trying, 1.0 + p.move_gain, 1.0)
        trial = _scaled(state.with_(centers=centers, angles=angles), members, factor)
        ok = trying & ~_blocked(engine, trial, members, others)
        keep = members[ok]
        state = state.with_(centers=_put(state.centers, keep, trial.centers), angles=_put(state.angles, keep, trial.angles),
                            scales=_put(state.scales, keep, trial.scales))
        moved |= ok
    if not moved.any():
        return state
    again = members[moved]
    return _grow(engine, state, again, others, top[again])


def _put(values: np.ndarray, index: np.ndarray, source: np.ndarray) -> np.ndarray:
    out = values.copy()
    out[index] = source[index]
    return out


def _away(state: TileState, members, adjacency, radii) -> tuple[np.ndarray, np.ndarray]:
    """Unit vectors from each member's nearest neighbours to it, ``(m, K, d)``, and which exist ``(m, K)``."""
    d = state.centers.shape[1]
    directions = np.zeros((len(members), MOVE_DIRECTIONS, d))
    has = np.zeros((len(members), MOVE_DIRECTIONS), dtype=bool)
    size = radii[state.shape] * state.scales
    for row, i in enumerate(members):
        near = adjacency[i]
        if len(near) == 0:
            continue
        v = state.centers[i] - state.centers[near]
        dist = np.linalg.norm(v, axis=1)
        nearest = np.argsort(dist / (size[near] + size[i]), kind="stable")[:MOVE_DIRECTIONS]
        directions[row, :len(nearest)] = v[nearest] / np.maximum(dist[nearest], 1e-300)[:, None]
        has[row, :len(nearest)] = True
    return directions, has
