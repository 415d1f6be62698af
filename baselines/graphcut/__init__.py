"""Classic mosaics with graph cuts (Liu, Veksler, Juan 2010).

Modules: :mod:`.energy` (data term with rotated summed-area box means, Eq. 5-9),
:mod:`.tiles` (square geometry, overlap lookup table), :mod:`.layers` (candidate layers, 6.2.1),
:mod:`.stitching` (binary min-cut stitching, 6.2.2), :mod:`.render` (Layout),
:mod:`.mosaic` (the pipeline). The orientation field (alpha-expansion and its per-pixel
refinement, section 6.1) is :mod:`mosaic2d.picture.orientation`, shared with the
edge-following tiles of :mod:`mosaic2d.picture.flow`.
"""

from .mosaic import classic_mosaic

__all__ = ["classic_mosaic"]
