"""The state of the art in irregular nesting as a peer: sparrow (Gardeyn, Vanden Berghe, Wauters 2025).

sparrow packs irregular items into a strip of fixed height and minimal
length, with free rotation, by guided local search on overlap penalties
(after Egeblad et al. 2007). Its Python binding ``spyrrow`` is an optional
dependency (``pip install mosaicist[peers]``).

:func:`strip_pack` gives it exactly the tiles one of our layouts placed, each
at its own size, in a strip as high as that layout's domain, and returns its
result as a layout of the strip, checked by our own invariants (no overlap,
inside the strip). Its coverage is sparrow's density: tile area over the
strip's area, the figure to set beside ours on the same tiles.
"""

from __future__ import annotations

import time
from collections import defaultdict

import numpy as np

from mosaic2d.errors import InputError
from mosaic2d.invariants import validate
from mosaic2d.layout import Layout, PlacedTile
from mosaic2d.plane import rectangle


def available() -> bool:
    """Whether ``spyrrow`` is installed."""
    try:
        import spyrrow  # noqa: F401
    except ImportError:
        return False
    return True


def _items(layout: Layout) -> dict[tuple[str, float], np.ndarray]:
    """The layout's tiles grouped by shape and size: ``(shape, scale) -> outline about its centre at angle 0``.

    Each outline is the tile's polygon turned back by its angle about its
    centre (its meta object at its own scale), so copies of a real tile are
    one item with a demand.
    """
    items, seen = {}, defaultdict(int)
    for t in layout.tiles:
        key = (t.shape, round(float(t.scale), 12))
        seen[key] += 1
        if key not in items:
            c, s = np.cos(t.angle), np.sin(t.angle)
            d = np.asarray(t.polygon, dtype=np.float64) - np.asarray(t.center, dtype=np.float64)
            items[key] = np.c_[c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]]
    return {key: (items[key], seen[key]) for key in items}


def strip_pack(layout: Layout, *, height: float | None = None, seconds: int = 60, seed: int = 0, workers: int = 2,
               gap: float = 0.0) -> Layout:
    """sparrow on the tiles of ``layout``: the shortest strip of ``height`` that holds them all, free rotation.

    Parameters
    ----------
    layout : Layout
        A planar layout; its tiles (shapes at their sizes) are the items.
    height : float, optional
        Strip height; default the height of the layout's domain.
    seconds : int
        sparrow's wall-clock budget (80% exploration, 20% compression).
    seed, workers : int
        sparrow's random seed and collision-detection threads.
    gap : float
        Minimum separation between items (sparrow's ``min_items_separation``).

    Returns
    -------
    Layout
        Method ``"sparrow"`` on the strip ``[0, length] x [0, height]``,
        validated; ``stats`` has the strip ``length``, sparrow's own
        ``density`` and the ``seconds`` taken.
    """
    try:
        import spyrrow
    except ImportError:
        raise InputError("needs the optional dependency spyrrow (pip install mosaicist[peers])", "sparrow") from None
    if not layout.tiles:
        raise InputError("the layout has no tiles to pack", "sparrow")
    if height is None:
        _, miny, _, maxy = layout.domain.geometry.bounds
        height = maxy - miny
    groups = _items(layout)
    keys = list(groups)
    items = [spyrrow.Item(str(k), [tuple(p) for p in groups[key][0]], demand=groups[key][1], allowed_orientations=None)
             for k, key in enumerate(keys)]
    config = spyrrow.StripPackingConfig(total_computation_time=int(seconds), num_workers=int(workers), seed=int(seed),
                                        min_items_separation=float(gap) if gap > 0 else None)
    t0 = time.perf_counter()
    solution = spyrrow.StripPackingInstance("mosaicist", float(height), items).solve(config)
    seconds_taken = time.perf_counter() - t0
    tiles = []
    for placed in solution.placed_items:
        shape, scale = keys[int(placed.id)]
        outline = groups[(shape, scale)][0]
        angle = np.radians(placed.rotation)
        c, s = np.cos(angle), np.sin(angle)
        center = np.asarray(placed.translation, dtype=np.float64)
        polygon = np.c_[c * outline[:, 0] - s * outline[:, 1], s * outline[:, 0] + c * outline[:, 1]] + center
        tiles.append(PlacedTile(shape, polygon, float(scale), float(angle), center))
    strip = Layout(rectangle(float(solution.width), float(height)), tiles, method="sparrow", seed=seed,
                   params={"height": float(height), "seconds": int(seconds), "workers": int(workers), "gap": float(gap),
                           "source_method": layout.method, "n": len(tiles)},
                   stats={"length": float(solution.width), "density": float(solution.density),
                          "seconds": seconds_taken})
    validate(strip)
    return strip


def sparrow_fixed_size(domain, tiles, *, tile_size: float = 1.0, seed: int = 0, seconds: int = 60, workers: int = 2,
                       **options) -> Layout:
    """Our real-tile run on ``domain``, then sparrow on exactly the tiles it placed (the comparison's peer).

    The engine packs real tiles of ``tile_size`` (``mosaicist pack
    --fixed-size``; ``options`` are its keyword arguments); :func:`strip_pack`
    then packs that multiset into a strip as high as the domain within
    ``seconds``. The strip layout is returned, with our run's coverage,
    seconds and tile count in ``stats["ours"]``.
    """
    from mosaic2d.realtiles.fixed_size import pack_real

    ours = pack_real(domain, tiles, tile_size=tile_size, seed=seed, **options)
    strip = strip_pack(ours, seconds=seconds, seed=seed, workers=workers)
    strip.stats["ours"] = {"coverage": ours.coverage, "seconds": ours.stats["seconds"], "n_tiles": len(ours)}
    return strip
