"""The full pipeline of Liu, Veksler and Juan 2010: orientation field, layers, stitching."""

from __future__ import annotations

import time

import numpy as np

from mosaic2d.errors import InputError
from mosaic2d.layout import Layout
from mosaic2d.picture.orientation import orientation_field, refine_field
from mosaic2d.progress import Progress, ensure

from .energy import W_ALIGN, W_AVOID, W_SMOOTH, data_term
from .layers import LayerBuilder, candidate_layers, centre_coverage
from .render import to_layout
from .stitching import MosaicEnergy, stitch_layers
from .tiles import fits, overlap_table


def classic_mosaic(image: np.ndarray, *, tile_size: int = 8, seed: int | None = 0, progress: Progress | None = None,
                   w_e: float = W_ALIGN, w_v: float = W_AVOID, w_s: float = W_SMOOTH, n_orientations: int = 32,
                   stride: int | None = None, max_cycles: int = 4,
                   refine_sweeps: int = 2, max_layers: int | None = None,
                   max_iterations: int | None = 400) -> Layout:
    """Classic mosaic of an RGB image with graph cuts (Liu, Veksler, Juan 2010).

    Parameters
    ----------
    image : (rows, cols, 3) uint8
        RGB picture; tiles are placed in its pixel coordinates (x = col, y = row).
    tile_size : int
        Side tSize of the square tiles, pixels.
    w_e, w_v, w_s : float
        Weights of Eq. 6, 7 and 9 (the paper's defaults: -50, 20, 20).
    n_orientations : int
        Number of orientation labels in [0, pi/2) (the paper: 32).
    stride : int, optional
        Lattice spacing of the alpha-expansion for the orientation field (default
        ``tile_size``; 1 = the paper's formulation on every pixel, very slow).
    max_cycles : int
        Alpha-expansion cycles over all labels (section 6.1).
    refine_sweeps : int
        Sweeps of :func:`mosaic2d.picture.orientation.refine_field` on the full E^o after a coarse
        expansion (0: none).
    max_layers : int, optional
        Cap on the number of candidate layers (default: none, the paper's rule of
        every pixel being a centre in some layer, section 6.2.1).
    max_iterations : int, optional
        Cap on the stitching steps (section 6.2.2); ``None``: until a whole round of
        layers brings no improvement.

    Returns
    -------
    Layout
        ``method="graphcut"``; ``stats`` holds the energy traces (``orientation_energy``
        after each expansion, ``refine_energy`` = full E^o before/after each refinement
        sweep, ``stitching_energy`` after each stitching step), the final energy of
        Eq. 4, the number of layers, the fraction of pixels that are a centre in some
        layer (``centre_coverage``) and the seconds per stage.

    Notes
    -----
    Measured on the three paper-size images (tile 8, seed 0): every pixel becomes a centre after 111-112 layers (the earlier cap of
    48 layers reached 42-48%); building them takes 13-26 s (0.12-0.23 s each).
    Stitching them until a whole round of layers brings no improvement took
    794-898 steps (35-52 s) on Starry Night; after 400 steps the remaining decrease
    was 0.1% of E (0.7% after 300), so ``max_iterations`` defaults to 400 to keep
    the total under a minute (33, 45 and 58 s median in ``mosaicist compare
    classic``); pass ``None`` for the paper's rule alone.

    Compared with colours in [0, 1] (the earlier units, see
    :func:`.energy.data_term`), the gap reward of Eq. 4 (1 per centre) is now
    small against D_p, so tiles with a slightly positive D_p are dropped and the
    field follows the image's edges rather than staying nearly uniform: coverage
    on the bench images fell from 0.71-0.76 to 0.61-0.68.
    """
    img = np.asarray(image)
    if img.ndim != 3 or img.shape[2] != 3 or img.dtype != np.uint8:
        raise InputError(f"expected a (rows, cols, 3) uint8 RGB image, got {img.dtype} {img.shape}", "image")
    if tile_size < 2 or 2 * tile_size > min(img.shape[:2]):
        raise InputError(f"tile size {tile_size} needs 2 <= tile size <= half the shorter image side "
                         f"({min(img.shape[:2])} px)", "--tile-size")
    progress = ensure(progress)
    rng = np.random.default_rng(seed)
    stride = tile_size if stride is None else stride
    seconds = {}

    t0 = time.perf_counter()
    progress.stage("data term (Eq. 5-7)", total=1)
    cost = data_term(img, tile_size, n_orientations, w_e=w_e, w_v=w_v)
    progress.advance()
    seconds["data_term"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    labels, field_trace = orientation_field(cost, tile_size, w_s=w_s, stride=stride, max_cycles=max_cycles, rng=rng,
                                            progress=progress)
    refine_trace: list[float] = []
    if stride > 1 and refine_sweeps > 0:
        progress.stage("orientation field (pixel refinement)", total=1)
        labels, refine_trace = refine_field(labels, cost, tile_size, w_s, sweeps=refine_sweeps)
        progress.advance()
    seconds["orientation"] = time.perf_counter() - t0

    visible, stitch_stats = visibility(cost, labels, tile_size, w_s, max_layers=max_layers,
                                       max_iterations=max_iterations, rng=rng, progress=progress)
    seconds.update(stitch_stats.pop("seconds"))

    params = {"tile_size": tile_size, "w_e": w_e, "w_v": w_v, "w_s": w_s, "n_orientations": n_orientations,
              "stride": stride, "refine_sweeps": refine_sweeps, "max_cycles": max_cycles,
              "max_layers": max_layers, "max_iterations": max_iterations}
    stats = {"energy": stitch_stats["stitching_energy"][-1], "orientation_energy": field_trace,
             "refine_energy": refine_trace, **stitch_stats, "seconds": seconds}
    return to_layout(img, visible, labels, tile_size, n_orientations, seed=seed, params=params, stats=stats)


def visibility(cost: np.ndarray, labels: np.ndarray, tile_size: int, w_s: float, *, max_layers: int | None,
               max_iterations: int | None, rng: np.random.Generator, progress=None) -> tuple[np.ndarray, dict]:
    """Section 6.2 for a fixed field phi*: candidate layers (6.2.1), then stitching (6.2.2).

    Returns v* and the stats (``layers``, ``stitching_accepted``, ``stitching_energy``,
    ``centre_coverage``, ``seconds``).
    """
    n_orientations = cost.shape[0]
    seconds = {}
    t0 = time.perf_counter()
    table = overlap_table(tile_size, n_orientations)
    allowed = np.take_along_axis(fits(*labels.shape, tile_size, n_orientations), labels[None], axis=0)[0]
    layers = candidate_layers(LayerBuilder(labels, allowed, table, tile_size), max_layers=max_layers, rng=rng,
                              progress=progress)
    seconds["layers"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    model = MosaicEnergy(np.take_along_axis(cost, labels[None], axis=0)[0], labels, table, tile_size, w_s)
    visible, stitch_trace, accepted = stitch_layers(model, layers, max_iterations=max_iterations, rng=rng,
                                                    progress=progress)
    seconds["stitching"] = time.perf_counter() - t0

    return visible, {"layers": len(layers), "stitching_accepted": accepted, "stitching_energy": stitch_trace,
                     "centre_coverage": centre_coverage(layers, allowed), "seconds": seconds}
