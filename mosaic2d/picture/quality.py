"""Quality figures of a mosaic of a picture, the same for every method that makes one.

- ``coverage``: tile area over the area of the picture (or its mask), so that
  barrier slits and unfillable slivers count as uncovered;
- ``straddling``: the share of tiles that straddle a strong boundary, i.e.
  whose pixels fall in two regions of the reference segmentation
  (:data:`~mosaic2d.picture.domain.REFERENCE_FEATURES`) with at least
  :data:`STRADDLE_SHARE` of the tile in each;
- ``delta_e``: colour fidelity, the mean CIEDE2000 difference between the
  rendered mosaic and the picture, both blurred at tile scale (Gaussian of
  ``sigma`` = half the tile size), over the pixels of the domain; for a
  palette-coloured layout ``delta_e_free`` is the same figure with every tile
  in its free colour (the picture under it), the palette's cost in fidelity;
- ``alignment``: near strong boundaries, the mean angle in degrees between an
  elongated tile's principal axis and the boundary's tangent (45 for tiles
  that ignore the edges, 0 for tiles along them; :func:`edge_alignment`).
"""

from __future__ import annotations

import numpy as np

from ..io.render import DEFAULT_GROUT, layout_image
from .colour import colour_layout, tile_index_map
from .domain import REFERENCE_FEATURES, region_boundaries, segment_regions
from .flow import principal_axes
from .straddle import in_two_regions

#: A tile straddles a boundary when a second region holds at least this share of its pixels.
STRADDLE_SHARE = 0.1
#: Tiles count in the alignment figure when their centroid lies within this many tile sizes of a strong
#: boundary and their principal moments differ enough to give them an axis (elongation at least this).
NEAR_EDGE = 1.0
MIN_ELONGATION = 1.15


def straddling_tiles(index: np.ndarray, regions: np.ndarray, n: int, share: float = STRADDLE_SHARE) -> np.ndarray:
    """Tiles whose pixels fall in two regions with at least ``share`` of the tile in each, ``(s,) int``.

    Parameters
    ----------
    index : (rows, cols) int
        Tile per pixel, -1 for none (:func:`~mosaic2d.picture.colour.tile_index_map`).
    regions : (rows, cols) int
        Region label per pixel.
    n : int
        Number of tiles.
    """
    covered = index >= 0
    return np.flatnonzero(in_two_regions(index[covered], regions[covered], n, share))


def edge_alignment(layout, regions: np.ndarray, tile_size: float,
                   near: float = NEAR_EDGE) -> tuple[float | None, int]:
    """Mean angle (degrees) between the principal axis of tiles near a strong boundary and its tangent.

    For every tile with an axis (elongation at least :data:`MIN_ELONGATION`:
    squares have none) whose centroid lies within ``near`` tile sizes of a
    boundary of ``regions`` (the reference segmentation), the angle in
    ``[0, 90]`` between the tile's long axis (:func:`~mosaic2d.picture.flow.principal_axes`)
    and the boundary's tangent at the nearest point, the chord of the boundary
    one tile long centred there (the pixel staircase averaged out); tiles
    that ignore the edges average 45. Returns the mean and the number of tiles
    it is over (``None, 0`` if none).
    """
    import shapely

    lines = shapely.get_parts(region_boundaries(regions))
    if not len(layout.tiles) or not len(lines):
        return None, 0
    rings = [np.asarray(t.polygon)[:, :2] for t in layout.tiles]
    axes, elongation = principal_axes(rings)
    centres = shapely.centroid(layout.polygons())
    tile, line = shapely.STRtree(lines).query_nearest(centres, max_distance=near * tile_size, all_matches=False)
    keep = elongation[tile] >= MIN_ELONGATION
    tile, line = tile[keep], line[keep]
    if not len(tile):
        return None, 0
    at = shapely.line_locate_point(lines[line], centres[tile])
    ends = [shapely.get_coordinates(shapely.line_interpolate_point(lines[line], at + h)) for h in
            (-0.5 * tile_size, 0.5 * tile_size)]
    d = ends[1] - ends[0]
    gap = np.abs(axes[tile] - np.arctan2(d[:, 1], d[:, 0])) % np.pi
    return float(np.degrees(np.minimum(gap, np.pi - gap)).mean()), int(len(tile))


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
        :data:`~mosaic2d.picture.domain.REFERENCE_FEATURES` (pass it to compare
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
    alignment, aligned = edge_alignment(layout, regions, tile_size)
    quality = {
        "coverage": float(sum(t.area for t in layout.tiles) / full_area),
        "straddling": float(len(straddling) / max(len(layout.tiles), 1)),
        "delta_e": colour_fidelity(image, rendering, 0.5 * tile_size, mask),
        "tile_size": float(tile_size),
        "alignment": alignment,
        "alignment_tiles": aligned,
    }
    if "palette" in layout.params:
        free = colour_layout(layout, image, layout.params.get("colour", "mean"))
        free_rendering = layout_image(free, pixel_scale=1.0, grout=grout, background=grout,
                                      extent=picture_extent(image))[:image.shape[0], :image.shape[1]]
        quality["delta_e_free"] = colour_fidelity(image, free_rendering, 0.5 * tile_size, mask)
    return quality
