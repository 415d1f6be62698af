"""Stitching candidate layers by binary min-cuts (Liu et al. 2010, section 6.2.2, Eq. 12-16)."""

from __future__ import annotations

from dataclasses import dataclass

import maxflow
import numpy as np
from scipy.spatial import cKDTree

from mosaic2d.picture.orientation import label_distance
from .tiles import reach

#: Stands for the infinite V_pq of overlapping tiles (Eq. 8) in the min-cut.
BIG = 1e9


@dataclass(frozen=True)
class MosaicEnergy:
    """Everything Eq. 4 needs with phi fixed to phi*.

    Attributes
    ----------
    cost : (rows, cols) float
        ``D_p(phi*_p)``.
    labels : (rows, cols) int
        phi* labels.
    table : overlap lookup table (:func:`tiles.overlap_table`).
    """

    cost: np.ndarray
    labels: np.ndarray
    table: np.ndarray
    tile_size: int
    w_s: float

    @property
    def radius(self) -> float:
        """Neighbourhood N of section 5.2: centres within ``sqrt(2) * tSize``."""
        return np.sqrt(2.0) * self.tile_size

    def pair_terms(self, pa: np.ndarray, pb: np.ndarray, pairs: np.ndarray) -> np.ndarray:
        """V_pq (Eq. 8, both tiles present) of index pairs into centre arrays ``pa``, ``pb`` (rows, cols)."""
        r = reach(self.tile_size)
        n, w = self.table.shape[0], 2 * r + 1
        a, b = pa[pairs[:, 0]], pb[pairs[:, 1]]
        la, lb = self.labels[a[:, 0], a[:, 1]], self.labels[b[:, 0], b[:, 1]]
        code = ((la * n + lb) * w + (b[:, 0] - a[:, 0] + r)) * w + (b[:, 1] - a[:, 1] + r)
        overlap = self.table.reshape(-1)[code]
        v = (self.w_s * label_distance(n)).reshape(-1)[la * n + lb]
        return np.where(overlap, np.inf, v)

    def energy(self, v: np.ndarray) -> float:
        """Exact E(v, phi*) of Eq. 4 (differences equal those of Eq. 12 over S)."""
        pts = np.argwhere(v)
        e = float(v.size - len(pts)) + float(self.cost[v].sum(dtype=np.float64))
        if len(pts) > 1:
            pairs = cKDTree(pts).query_pairs(self.radius + 1e-9, output_type="ndarray")
            e += float(self.pair_terms(pts, pts, pairs).sum())
        return e


@dataclass
class Mosaic:
    """A visibility map with what its exact energy needs: centres, neighbour pairs and their V_pq.

    Attributes
    ----------
    v : (rows, cols) bool
    pts : (m, 2) int
        Centres ``(row, col)`` in row-major order.
    pairs : (k, 2) int
        Flat pixel ids ``row * cols + col`` of every pair of centres within ``sqrt(2) tSize``.
    values : (k,) float
        V_pq of Eq. 8 of each pair (both tiles present).
    energy : float
        E(v, phi*) of Eq. 4.
    pair_index : (k, 2) int, optional
        The pairs as indices into ``pts`` (kept for the candidate layers).
    """

    v: np.ndarray
    pts: np.ndarray
    pairs: np.ndarray
    values: np.ndarray
    energy: float
    pair_index: np.ndarray | None = None

    @classmethod
    def of(cls, model: MosaicEnergy, v: np.ndarray) -> "Mosaic":
        """Build from a visibility map (one neighbour search)."""
        pts = np.argwhere(v)
        pairs = cKDTree(pts).query_pairs(model.radius + 1e-9, output_type="ndarray") if len(pts) > 1 \
            else np.zeros((0, 2), dtype=np.intp)
        values = model.pair_terms(pts, pts, pairs)
        flat = pts[:, 0] * v.shape[1] + pts[:, 1]
        energy = float(v.size - len(pts)) + float(model.cost[v].sum(dtype=np.float64)) + float(values.sum())
        return cls(v, pts, flat[pairs].reshape(-1, 2), values, energy, pairs)


def _knn_pairs(tree: cKDTree, pts: np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """All ``(i, j)``: ``pts[i]`` and tree point ``j`` within ``radius``, by a growing k-nearest query."""
    k = 16
    while True:
        d, j = tree.query(pts, k=min(k, tree.n), distance_upper_bound=radius)
        d, j = d.reshape(len(pts), -1), j.reshape(len(pts), -1)
        if k >= tree.n or not np.isfinite(d[:, -1]).any():
            break
        k *= 2
    i, col = np.nonzero(np.isfinite(d))
    return i, j[i, col]


def stitch_state(model: MosaicEnergy, current: Mosaic, layer: Mosaic, tree: cKDTree) -> Mosaic:
    """Optimal stitching of ``current`` with ``layer`` under Eq. 13, with its exact energy (Eq. 4).

    Variables t_p = v_p on P_c and t_p = 1 - v_p on P_i (Eq. 14-16); pixels in both
    are treated as P_c. Only pairs p in P_c, q in P_i enter, each as
    ``V'(t_p = 1, t_q = 0) = V_pq`` (infinite on overlap), which is submodular, so
    one min-cut gives the exact minimiser. Source side is ``t = 1``.

    The exact energy of the result needs its pairs: those inside P_c are a subset of
    ``current.pairs``, those inside P_i of ``layer.pairs`` and those across are the
    min-cut's own pairs, so no further neighbour search is needed. ``tree`` is the
    :class:`cKDTree` of ``layer.pts``.
    """
    cols = current.v.shape[1]
    pc = current.pts
    in_i = ~current.v[layer.pts[:, 0], layer.pts[:, 1]]
    pi = layer.pts[in_i]
    if len(pi) == 0 or len(pc) == 0:
        return current if len(pi) == 0 else layer
    # cross pairs P_c x P_i: neighbours of each current centre among the layer's centres not in P_c
    ii, jl = _knn_pairs(tree, pc, model.radius + 1e-9)
    remap = np.full(len(layer.pts), -1)
    remap[in_i] = np.arange(len(pi))
    jj = remap[jl]
    ii, jj = ii[jj >= 0], jj[jj >= 0]
    ij = np.stack([ii, jj], axis=1)
    v = model.pair_terms(pc, pi, ij)
    dc = model.cost[pc[:, 0], pc[:, 1]].astype(np.float64)
    di = model.cost[pi[:, 0], pi[:, 1]].astype(np.float64)
    g = maxflow.Graph[float]()
    nodes = g.add_nodes(len(pc) + len(pi))
    # unary D'_p: cost(t = 0), cost(t = 1); tedges(source cap paid at t = 0, sink cap paid at t = 1)
    cost0 = np.concatenate([np.ones(len(pc)), di])  # P_c: t=0 -> gap 1; P_i: t=0 -> tile D_p
    cost1 = np.concatenate([dc, np.ones(len(pi))])
    low = np.minimum(cost0, cost1)
    g.add_grid_tedges(nodes, cost0 - low, cost1 - low)
    if len(ij):
        vb = np.minimum(v, BIG)
        g.add_edges(nodes[ii], nodes[len(pc) + jj], vb, np.zeros_like(vb))  # cut iff t_p=1, t_q=0
    g.maxflow()
    sink = g.get_grid_segments(nodes)  # True = sink = t 0
    keep_c, keep_i = ~sink[:len(pc)], sink[len(pc):]  # t = 0 on P_i means v = 1
    out = np.zeros_like(current.v)
    out[pc[keep_c, 0], pc[keep_c, 1]] = True
    out[pi[keep_i, 0], pi[keep_i, 1]] = True
    flat = out.reshape(-1)
    both = lambda p: flat[p[:, 0]] & flat[p[:, 1]]  # noqa: E731
    from_c = both(current.pairs)
    li = in_i[layer.pair_index]  # endpoints in P_i
    from_i = both(layer.pairs) & li[:, 0] & li[:, 1]
    cross = keep_c[ii] & keep_i[jj]
    fc, fi = pc[:, 0] * cols + pc[:, 1], pi[:, 0] * cols + pi[:, 1]
    pairs = np.concatenate([current.pairs[from_c], layer.pairs[from_i],
                            np.stack([fc[ii[cross]], fi[jj[cross]]], axis=1)])
    values = np.concatenate([current.values[from_c], layer.values[from_i], v[cross]])
    pts = np.concatenate([pc[keep_c], pi[keep_i]])
    pts = pts[np.argsort(pts[:, 0] * cols + pts[:, 1], kind="stable")]
    energy = (float(out.size - len(pts)) + float(dc[keep_c].sum()) + float(di[keep_i].sum())
              + float(values.sum()))
    return Mosaic(out, pts, pairs, values, energy)


def stitch(model: MosaicEnergy, current: np.ndarray, layer: np.ndarray) -> np.ndarray:
    """Optimal stitching (Eq. 13) of two visibility maps, see :func:`stitch_state`."""
    lay = Mosaic.of(model, layer)
    return stitch_state(model, Mosaic.of(model, current), lay, cKDTree(lay.pts)).v.copy()


def stitch_layers(model: MosaicEnergy, layers: list[np.ndarray], *, max_iterations: int | None,
                  rng: np.random.Generator, progress=None) -> tuple[np.ndarray, list[float], int]:
    """Iterated stitching (section 6.2.2): current mosaic with a random layer, while it helps.

    Starts from a random layer; each step stitches a random layer (a fresh random
    permutation of the layers per pass) and keeps the result only if the exact
    energy of Eq. 12 (computed as Eq. 4, which differs by a constant) decreases.
    Stops after ``len(layers)`` consecutive steps without an improvement (every layer
    tried on the current mosaic), or after ``max_iterations`` steps (``None``: no cap).

    Returns the final visibility v*, the energy after every step (starting with the
    initial layer's) and the number of accepted steps.
    """
    states = [Mosaic.of(model, layer) for layer in layers]
    trees = [cKDTree(s.pts) for s in states]
    first = int(rng.integers(len(layers)))
    current = states[first]
    trace, accepted, since, steps = [current.energy], 0, 0, 0
    cap = np.inf if max_iterations is None else max_iterations
    if progress is not None:
        progress.stage("stitching layers (min-cut)", total=max_iterations)
    while steps < cap and since < len(layers):
        for i in rng.permutation(len(layers)):
            if steps >= cap or since >= len(layers):
                break
            steps += 1
            proposal = stitch_state(model, current, states[i], trees[i])
            if proposal.energy < current.energy:
                current, since = proposal, 0
                accepted += 1
            else:
                since += 1
            trace.append(current.energy)
            if progress is not None:
                progress.advance(energy=current.energy)
    return current.v.copy(), trace, accepted
