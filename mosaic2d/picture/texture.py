"""Tile textures: each stone tile shows the photograph it was cut from, tinted to its colour.

A stone meta object is its outline in the photo moved to its centroid and
scaled to unit area (:func:`mosaic2d.tiles.normalize_ring`), so the photo
point under a meta-object point ``m`` is ``c + s m`` (``c`` the outline's
centroid, ``s`` the square root of its area). A placed tile maps ``m`` to
``center + scale R(angle) m``; composing the two gives the affine map from
output pixels to photo pixels that :func:`cv2.warpAffine` samples.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from ..errors import InputError
from ..geometry import ccw, centroid, signed_area, simplify_ring
from ..tilesets import STONE_VERTICES, stone_outlines


@dataclass(frozen=True)
class StoneTextures:
    """The grey photo the stones were cut from, and per stone the place of its meta object in it.

    Attributes
    ----------
    photo : (rows, cols) float32
        Grey levels, each stone's pixels divided by the stone's mean (so a
        tint keeps the tile's colour on average).
    frames : dict of str to ((2,) float, float)
        Stone name to ``(c, s)``: photo pixel = ``c + s * meta point``.
    """

    photo: np.ndarray
    frames: dict

    def apply(self, img: np.ndarray, layout, k: float, lo: np.ndarray, rings: list[np.ndarray], shift: int) -> None:
        """Paint every stone tile of ``layout`` into ``img`` (in place) with its tinted photo texture.

        ``k`` pixels per layout unit, ``lo`` the layout point at pixel
        ``(0, 0)``, ``rings`` the tiles' outlines in ``cv2.fillPoly``
        fixed-point pixels (``shift`` fractional bits).
        """
        rows, cols = img.shape[:2]
        for t, ring in zip(layout.tiles, rings):
            frame = self.frames.get(t.shape)
            if frame is None or t.color is None:
                continue
            c, s = frame
            x0, y0 = np.floor(ring.min(axis=0) / (1 << shift)).astype(int) - 1
            x1, y1 = np.ceil(ring.max(axis=0) / (1 << shift)).astype(int) + 2
            x0, y0, x1, y1 = max(x0, 0), max(y0, 0), min(x1, cols), min(y1, rows)
            if x1 <= x0 or y1 <= y0:
                continue
            # output pixel u -> layout x = lo + u / k -> meta m = R(-a)(x - center) / scale -> photo c + s m
            cos, sin = np.cos(t.angle), np.sin(t.angle)
            inverse = np.array([[cos, sin], [-sin, cos]]) * (s / t.scale)
            a = inverse / k
            b = c + inverse @ (lo - np.asarray(t.center, dtype=np.float64)) + a @ np.array([x0, y0], dtype=np.float64)
            patch = cv2.warpAffine(self.photo, np.hstack([a, b[:, None]]).astype(np.float64), (x1 - x0, y1 - y0),
                                   flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP, borderMode=cv2.BORDER_REFLECT)
            mask = np.zeros((y1 - y0, x1 - x0), dtype=np.uint8)
            offset = (np.array([x0, y0]) * (1 << shift)).astype(np.int32)
            cv2.fillPoly(mask, [ring - offset], 255, cv2.LINE_AA, shift)
            alpha = (mask.astype(np.float32) / 255.0)[..., None]
            tinted = np.clip(patch[..., None] * np.asarray(t.color, dtype=np.float32), 0, 255)
            roi = img[y0:y1, x0:x1].astype(np.float32)
            img[y0:y1, x0:x1] = np.rint(alpha * tinted + (1 - alpha) * roi).astype(np.uint8)


def stone_textures(photo=None) -> StoneTextures:
    """The textures of ``stones[:PHOTO]`` tiles (:func:`mosaic2d.tilesets.stone_outlines`)."""
    grey, rings = stone_outlines(photo)
    normalised = np.array(grey, dtype=np.float32)
    frames = {}
    for name, ring in rings:
        v = simplify_ring(ccw(np.asarray(ring, dtype=np.float64)), STONE_VERTICES)
        c, s = centroid(v), float(np.sqrt(signed_area(v)))
        frames[name] = (c, s)
        # divide the stone's pixels by their mean so the tint keeps the tile's colour on average
        mask = np.zeros(grey.shape, dtype=np.uint8)
        cv2.fillPoly(mask, [np.round(v).astype(np.int32)], 1)
        mean = float(grey[mask.astype(bool)].mean()) if mask.any() else 0.0
        if mean > 0:
            # the stone's own pixels and a margin around it (the warp may sample just outside the outline)
            grown = cv2.dilate(mask, np.ones((5, 5), np.uint8)).astype(bool)
            normalised[grown] = grey[grown] / mean
    return StoneTextures(normalised, frames)


def textures_for(spec: str, tiles) -> StoneTextures:
    """``--texture`` value to textures, checked against the tile set: ``stones`` needs stone tiles."""
    if spec != "stones":
        raise InputError(f"unknown texture {spec!r} (only 'stones' is available)", "--texture")
    name = tiles.name
    if not (name == "stones" or name.startswith("stones:")):
        raise InputError(f"--texture stones needs --tiles stones[:PHOTO] (the tiles cut from a photo), got {name}",
                         "--texture")
    return stone_textures(None if name == "stones" else name[len("stones:"):])
