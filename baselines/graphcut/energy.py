"""Data and smoothness terms of the classic-mosaic energy (Liu et al. 2010, section 5).

Coordinates: a tile centred at pixel ``p = (row, col)`` has its centre at the
pixel *corner* ``(x, y) = (col, row)``, so a tile of even side ``t`` at
orientation 0 covers exactly ``t x t`` pixels. Orientation ``phi`` rotates the
tile counter-clockwise on screen-up axes, i.e. its corners are
``c + Rot(phi) (+-t/2, +-t/2)`` in ``(x, y)``.
"""

from __future__ import annotations

import cv2
import numpy as np

from mosaic2d.picture.orientation import orientations

#: The paper's weights (section 7): edge alignment, edge avoidance, smoothness.
W_ALIGN = -50.0
W_AVOID = 20.0
W_SMOOTH = 20.0


def gradient_magnitude(rgb: np.ndarray) -> np.ndarray:
    """Sobel gradient magnitude ``||g||`` of a float RGB image (Eq. 7), ``(rows, cols)``, same units.

    The 3x3 Sobel responses are divided by 8 so they are derivatives per pixel;
    the magnitude is the Euclidean norm over the three channels' x and y derivatives.
    """
    gx = cv2.Sobel(rgb, cv2.CV_32F, 1, 0, ksize=3, borderType=cv2.BORDER_REPLICATE) / 8.0
    gy = cv2.Sobel(rgb, cv2.CV_32F, 0, 1, ksize=3, borderType=cv2.BORDER_REPLICATE) / 8.0
    return np.sqrt((gx * gx + gy * gy).sum(axis=2)).astype(np.float32)


def _rotation(phi: float, rows: int, cols: int, pad: int) -> tuple[np.ndarray, np.ndarray, tuple[int, int]]:
    """Affine map ``u = R x + b`` (corner coordinates) that axis-aligns tiles of orientation ``phi``.

    Returns ``R (2, 2)``, ``b (2,)`` and the canvas shape ``(rows, cols)``; the canvas holds the
    whole rotated image plus ``pad`` pixels on every side.
    """
    c, s = np.cos(phi), np.sin(phi)
    rot = np.array([[c, s], [-s, c]])  # Rot(-phi) in (x, y)
    half = 0.5 * np.abs(rot) @ np.array([cols, rows], dtype=np.float64)
    size = np.ceil(2 * half).astype(int) + 2 * pad
    b = size / 2.0 - rot @ np.array([cols / 2.0, rows / 2.0])
    return rot, b, (int(size[1]), int(size[0]))


def data_term(image: np.ndarray, tile_size: int, n_orientations: int = 32, *, w_e: float = W_ALIGN,
              w_v: float = W_AVOID) -> np.ndarray:
    """``D_p(phi)`` of Eq. 5-7 for every pixel and label, ``(n, rows, cols) float32``.

    For each orientation the image and its gradient magnitude are rotated so that
    the tiles become axis-aligned; there every box mean of Eq. 6 and 7 is a shifted
    read of one box filter (a summed-area computation, constant time per pixel and
    label, independent of ``tile_size``); the result is read back at every pixel's
    tile centre.

    Notes
    -----
    * Units (the paper does not state them): colours are 8-bit values in [0, 255]
      and the gradient is the Sobel response of those divided by 8 (a derivative
      per pixel); the sums of Eq. 6 and 7 are sums over the boxes' pixels, as
      written. Why these, measured with the paper's weights (-50, 20, 20):
      with colours in [0, 1] the smoothness of Eq. 10 outweighs the data term
      by ~255x and the exact minimiser of E^o on the red-disc image (160 px,
      radius 55, tile 8; block lattices of stride 8, 4 and 2 alike) is a
      single constant orientation, so no tile can follow the circle, against
      the paper's Fig. 1; in 8-bit units the field follows it. The unscaled
      ("standard") Sobel response makes D_avoid 8x stronger: on a 256 px crop
      of Starry Night only 0.7% of the pixels then have any label with
      D_p < 1 (the gain of placing a tile), so the stitching would leave the
      picture almost empty, against the paper's dense Fig. 5; with the
      per-pixel derivative 99.9% have. The ratio of D_align to D_avoid does not
      depend on the colour unit, only on this gradient scale.
    * The rotated images are resampled bilinearly and each tile centre is read at
      the nearest canvas corner (up to half a pixel of rounding).
    * For odd ``tile_size`` the halves R_i are ``tile_size // 2`` wide (the middle
      row/column of the tile belongs to neither half).
    """
    t = int(tile_size)
    rows, cols = image.shape[:2]
    rgb = image.astype(np.float32)  # 8-bit colour values, see Notes
    stack = np.dstack([rgb, gradient_magnitude(rgb)])
    h1, h2, hb = t // 2, t - t // 2, t // 2  # tile spans [-h1, h2); half-box width hb
    pad = 2 * t + 2
    out = np.empty((n_orientations, rows, cols), dtype=np.float32)
    for k, phi in enumerate(orientations(n_orientations)):
        rot, b, shape = _rotation(phi, rows, cols, pad)
        m_cv = np.hstack([rot, (rot @ np.full(2, 0.5) + b - 0.5)[:, None]])  # cv2 uses pixel-centre coords
        canvas = cv2.warpAffine(stack, m_cv, (shape[1], shape[0]), flags=cv2.INTER_LINEAR,
                                borderMode=cv2.BORDER_REPLICATE)
        col_rgb = np.ascontiguousarray(canvas[:, :, :3])
        # box means with anchor at the top-left: M[i, j] = mean(rows i..i+h-1, cols j..j+w-1)
        tall = cv2.blur(col_rgb, (hb, t), anchor=(0, 0), borderType=cv2.BORDER_REPLICATE)  # hb wide, t high
        wide = cv2.blur(col_rgb, (t, hb), anchor=(0, 0), borderType=cv2.BORDER_REPLICATE)
        grad = cv2.blur(np.ascontiguousarray(canvas[:, :, 3]), (t, t), anchor=(0, 0),
                        borderType=cv2.BORDER_REPLICATE)
        # the tile centred at canvas corner (v, u) spans rows/cols [v - h1, v + h2); `at` reads a
        # box mean map shifted by (dr, dc) for every corner of the inner canvas (pad excluded)
        lo = 2 * t
        def at(m, dr, dc):
            return m[lo + dr: shape[0] - lo + dr, lo + dc: shape[1] - lo + dc]

        sides = [
            (at(tall, -h1, 0), at(tall, -h1, h2)),            # R1 right half, B1 right of the tile
            (at(wide, 0, -h1), at(wide, h2, -h1)),            # R2 lower half, B2 below
            (at(tall, -h1, -hb), at(tall, -h1, -h1 - hb)),    # R3 left half, B3 left of the tile
            (at(wide, -hb, -h1), at(wide, -h1 - hb, -h1)),    # R4 upper half, B4 above
        ]
        contrast2 = np.zeros(sides[0][0].shape[:2], dtype=np.float32)
        for r, bb in sides:
            diff = r - bb
            np.maximum(contrast2, np.einsum("ijc,ijc->ij", diff, diff), out=contrast2)
        d = (w_e * t * hb) * np.sqrt(contrast2) + (w_v * t * t) * at(grad, -h1, -h1)
        # read back at every pixel's tile centre, corner (col, row) -> canvas corner R x + b (nearest)
        m_back = np.hstack([rot, (b - lo)[:, None]])
        out[k] = cv2.warpAffine(np.ascontiguousarray(d), m_back, (cols, rows),
                                flags=cv2.INTER_NEAREST | cv2.WARP_INVERSE_MAP)
    return out
