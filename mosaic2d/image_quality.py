"""Quality figures of a mosaic of a picture, the same for every method that makes one.

- ``coverage``: tile area over the area of the picture (or its mask), so that
  barrier slits and unfillable slivers count as uncovered;
- ``straddling``: the share of tiles that straddle a strong boundary, i.e.
  whose pixels fall in two regions of the reference segmentation
  (:data:`~mosaic2d.image_domain.REFERENCE_FEATURES`) with at least
  :data:`STRADDLE_SHARE` of the tile in each;
- ``delta_e``: colour fidelity, the mean CIEDE2000 difference between the
  rendered mosaic and the picture, both blurred at tile scale (Gaussian of
  ``sigma`` = half the tile size), over the pixels of the domain.
"""

from __future__ import annotations

import numpy as np

from .image_colour import tile_index_map
from .image_domain import REFERENCE_FEATURES, segment_regions
from .render import DEFAULT_GROUT, layout_image

#: A tile straddles a boundary when a second region holds at least this share of its pixels.
STRADDLE_SHARE = 0.1


def straddling_tiles(index: np.ndarray, regions: np.ndarray, n: int, share: float = STRADDLE_SHARE) -> np.ndarray:
    """Tiles whose pixels fall in two regions with at least ``share`` of the tile in each, ``(s,) int``.

    Parameters
    ----------
    index : (rows, cols) int
        Tile per pixel, -1 for none (:func:`~mosaic2d.image_colour.tile_index_map`).
    regions : (rows, cols) int
        Region label per pixel.
    n : int
        Number of tiles.
    """
    covered = index >= 0
    tile, region = index[covered].astype(np.int64), regions[covered].astype(np.int64)
    pairs, counts = np.unique(tile * (int(regions.max()) + 1) + region, return_counts=True)
    owner = pairs // (int(regions.max()) + 1)
    total = np.bincount(owner, weights=counts, minlength=n)
    big = counts >= share * total[owner]
    return np.flatnonzero(np.bincount(owner[big], minlength=n) >= 2)


def colour_fidelity(image: np.ndarray, rendering: np.ndarray, sigma: float, mask: np.ndarray | None = None) -> float:
    """Mean CIEDE2000 between two RGB pictures of one size, both Gaussian-blurred by ``sigma`` pixels."""
    import cv2
    from skimage.color import deltaE_ciede2000, rgb2lab

    if image.shape[:2] != rendering.shape[:2]:
        raise ValueError(f"pictures differ in size: {image.shape[:2]} and {rendering.shape[:2]}")

    def blurred_lab(rgb):
        smooth = cv2.GaussianBlur(np.asarray(rgb[..., :3], dtype=np.float32) / 255.0, (0, 0), float(sigma))
        return rgb2lab(smooth)

    delta = deltaE_ciede2000(blurred_lab(image), blurred_lab(rendering))
    return float(delta[mask].mean() if mask is not None else delta.mean())


def picture_extent(image: np.ndarray) -> tuple[float, float, float, float]:
    """The picture's rectangle in its pixel coordinates, ``(0, 0, cols, rows)``."""
    return 0.0, 0.0, float(image.shape[1]), float(image.shape[0])


def image_quality(layout, image: np.ndarray, tile_size: float, *, rendering: np.ndarray | None = None,
                  grout: str = DEFAULT_GROUT, regions: np.ndarray | None = None, mask: np.ndarray | None = None) -> dict:
    """Coverage, straddling share and colour fidelity of a mosaic of ``image``.

    Parameters
    ----------
    layout : Layout
        In the picture's pixel coordinates.
    image : (rows, cols, 3) uint8 RGB
    tile_size : float
        Tile size in pixels: the scale of the blur and of the reference segmentation.
    rendering : (rows, cols, 3) uint8 RGB, optional
        The mosaic as compared with the picture; default the layout rendered
        at one pixel per picture pixel with ``grout`` between the tiles (and
        where the domain leaves out part of the picture).
    regions : (rows, cols) int, optional
        Reference segmentation; default the picture's segmentation at
        :data:`~mosaic2d.image_domain.REFERENCE_FEATURES` (pass it to compare
        methods at one tile size without segmenting again).
    mask : (rows, cols) bool, optional
        The pixels the mosaic fills (default all); coverage and the colour figure are over them.
    """
    if rendering is None:
        rendering = layout_image(layout, pixel_scale=1.0, grout=grout, background=grout, extent=picture_extent(image))
    rendering = rendering[:image.shape[0], :image.shape[1]]
    if regions is None:
        regions = segment_regions(image, tile_size, REFERENCE_FEATURES)
    index = tile_index_map([t.polygon for t in layout.tiles], image.shape[:2])
    full_area = float(mask.sum()) if mask is not None else float(image.shape[0] * image.shape[1])
    straddling = straddling_tiles(index, regions, len(layout.tiles))
    return {
        "coverage": float(sum(t.area for t in layout.tiles) / full_area),
        "straddling": float(len(straddling) / max(len(layout.tiles), 1)),
        "delta_e": colour_fidelity(image, rendering, 0.5 * tile_size, mask),
        "tile_size": float(tile_size),
    }
