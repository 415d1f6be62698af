"""SVG and PNG pictures of layouts and tile sets."""

from __future__ import annotations

import colorsys
import zlib
from pathlib import Path

import cv2
import numpy as np

from .files import write_atomic

DEFAULT_GROUT = "#3b3b3b"
DEFAULT_BACKGROUND = "#ffffff"


def parse_color(text: str) -> tuple[int, int, int]:
    """``#rrggbb`` or ``#rgb`` to an RGB tuple; raise ValueError otherwise."""
    h = text.strip().lstrip("#")
    if len(h) == 3:
        h = "".join(c * 2 for c in h)
    if len(h) != 6 or any(c not in "0123456789abcdefABCDEF" for c in h):
        raise ValueError(f"not a colour: {text!r} (use #rrggbb)")
    return tuple(int(h[i:i + 2], 16) for i in (0, 2, 4))


def shape_color(name: str) -> tuple[int, int, int]:
    """A stable, pleasant colour per meta-object name (hue from a CRC of the name)."""
    h = zlib.crc32(name.encode()) / 2**32
    r, g, b = colorsys.hls_to_rgb(h, 0.62, 0.55)
    return int(255 * r), int(255 * g), int(255 * b)


def _tile_colors(layout) -> list[tuple[int, int, int]]:
    return [t.color if t.color is not None else shape_color(t.shape) for t in layout.tiles]


def _hex(rgb) -> str:
    return "#%02x%02x%02x" % tuple(int(c) for c in rgb)


def _ring_path(ring: np.ndarray) -> str:
    return "M" + "L".join(f"{x:.6g},{y:.6g}" for x, y in ring) + "Z"


def layout_svg(layout, grout: str = DEFAULT_GROUT, stroke: float | None = None) -> str:
    """SVG text: the domain filled with the grout colour, tiles as filled polygons.

    Coordinates are the layout's own (``y`` down, as in images).
    """
    dom = layout.domain.to_json()
    parts = dom.get("polygons") or [dom["polygon"]]
    xs = np.concatenate([np.asarray(p["exterior"])[:, 0] for p in parts])
    ys = np.concatenate([np.asarray(p["exterior"])[:, 1] for p in parts])
    x0, y0, w, h = xs.min(), ys.min(), np.ptp(xs), np.ptp(ys)
    pad = 0.01 * max(w, h)
    dom_path = "".join(_ring_path(np.asarray(p["exterior"])) + "".join(_ring_path(np.asarray(r)) for r in p["holes"])
                       for p in parts)
    sw = stroke if stroke is not None else 0.0
    out = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="{x0 - pad:.6g} {y0 - pad:.6g} {w + 2 * pad:.6g} '
        f'{h + 2 * pad:.6g}" width="{800 * w / max(w, h):.0f}" height="{800 * h / max(w, h):.0f}">',
        f'<path d="{dom_path}" fill="{grout}" fill-rule="evenodd"/>',
        '<g stroke-linejoin="round">',
    ]
    for t, c in zip(layout.tiles, _tile_colors(layout)):
        extra = f' stroke="{grout}" stroke-width="{sw:.4g}"' if sw > 0 else ""
        out.append(f'<path d="{_ring_path(t.polygon)}" fill="{_hex(c)}"{extra}><title>{t.shape}</title></path>')
    out += ["</g>", "</svg>"]
    return "\n".join(out)


def layout_image(layout, size: int = 1024, grout: str = DEFAULT_GROUT, background: str = DEFAULT_BACKGROUND,
                 pixel_scale: float | None = None, grout_width: float = 0.0, bevel: float = 0.0,
                 extent: tuple[float, float, float, float] | None = None, texture=None) -> np.ndarray:
    """Anti-aliased RGB picture of a layout, ``(rows, cols, 3) uint8``.

    Parameters
    ----------
    pixel_scale : float, optional
        Pixels per domain unit; overrides ``size`` (the long side in pixels).
    grout_width : float
        Joint drawn over every tile outline, in domain units (half of it
        eats into each tile), so even touching tiles show grout.
    bevel : float
        Strength of a light bevel shading in [0, 1]: tile edges facing the
        light (from the top left) lighter, the others darker (:func:`bevel_shading`).
    extent : (x0, y0, x1, y1), optional
        The part of the plane shown (default the domain's bounding box), e.g.
        a whole picture of which the domain fills a mask.
    texture : object, optional
        Paints textured tiles over their flat fill, before grout and bevel
        (:class:`mosaic2d.picture.texture.StoneTextures`).
    """
    dom = layout.domain.to_json()
    parts = dom.get("polygons") or [dom["polygon"]]
    ext = np.vstack([np.asarray(p["exterior"]) for p in parts])
    if extent is not None:
        ext = np.asarray(extent, dtype=np.float64).reshape(2, 2)
    lo = ext.min(axis=0)
    span = np.ptp(ext, axis=0)
    k = pixel_scale if pixel_scale is not None else size / float(span.max())
    shape = (max(1, int(np.ceil(span[1] * k))), max(1, int(np.ceil(span[0] * k))))
    img = np.empty(shape + (3,), dtype=np.uint8)
    img[:] = parse_color(background)
    shift = 4  # sub-pixel precision bits for cv2.fillPoly

    def pix(ring):
        return np.round((np.asarray(ring) - lo) * k * (1 << shift)).astype(np.int32)

    for p in parts:  # exterior and holes in one call (even-odd), so a part inside another part's hole stays filled
        cv2.fillPoly(img, [pix(p["exterior"]), *map(pix, p["holes"])], parse_color(grout), cv2.LINE_AA, shift)
    rings = [pix(t.polygon) for t in layout.tiles]
    for ring, c in zip(rings, _tile_colors(layout)):
        cv2.fillPoly(img, [ring], tuple(int(v) for v in c), cv2.LINE_AA, shift)
    if texture is not None:
        texture.apply(img, layout, k, lo, rings, shift)
    thickness = max(1, int(round(grout_width * k)))
    if grout_width > 0 and rings:
        cv2.polylines(img, rings, True, parse_color(grout), thickness, cv2.LINE_AA, shift)
    if bevel > 0 and rings:
        inside = np.zeros(shape, dtype=np.uint8)
        cv2.fillPoly(inside, rings, 1, cv2.LINE_8, shift)
        if grout_width > 0:
            cv2.polylines(inside, rings, True, 0, thickness, cv2.LINE_8, shift)
        width = 0.12 * k * float(np.sqrt(np.median([t.area for t in layout.tiles])))
        img = bevel_shading(img, inside.astype(bool), width, bevel)
    return img


def bevel_shading(img: np.ndarray, inside: np.ndarray, width: float, strength: float,
                  light: tuple[float, float] = (-1.0, -1.0)) -> np.ndarray:
    """Shade a band of ``width`` pixels inside every tile as a bevel lit from ``light`` (x, y; y down).

    The bevel's slope faces away from the tile's interior: its outward
    direction is minus the gradient of the distance to the tile's edge, and
    its brightness follows that direction's cosine with the light, fading
    from the edge to the inner end of the band.
    """
    dist = cv2.distanceTransform(inside.astype(np.uint8), cv2.DIST_L2, 5)
    smooth = cv2.GaussianBlur(dist, (0, 0), max(0.5, 0.25 * width))
    gx = cv2.Sobel(smooth, cv2.CV_32F, 1, 0, ksize=3)
    gy = cv2.Sobel(smooth, cv2.CV_32F, 0, 1, ksize=3)
    norm = np.hypot(gx, gy) + 1e-6
    lx, ly = np.asarray(light, dtype=np.float64) / np.hypot(*light)
    facing = -(gx * lx + gy * ly) / norm
    band = np.clip(1.0 - dist / max(width, 1e-6), 0.0, 1.0) * inside
    factor = 1.0 + 0.6 * float(strength) * facing * band
    return np.clip(img.astype(np.float32) * factor[..., None], 0, 255).astype(np.uint8)


def encode_png(img: np.ndarray) -> bytes:
    """PNG file content of an RGB image ``(rows, cols, 3) uint8``."""
    ok, buf = cv2.imencode(".png", cv2.cvtColor(img, cv2.COLOR_RGB2BGR))
    if not ok:
        raise OSError("PNG encoding failed")
    return buf.tobytes()


def write_png(img: np.ndarray, path: str | Path) -> Path:
    """Write an RGB image as PNG atomically."""
    return write_atomic(path, encode_png(img))


def write_layout_svg(layout, path: str | Path, grout: str = DEFAULT_GROUT) -> Path:
    return write_atomic(path, layout_svg(layout, grout=grout))


def write_layout_png(layout, path: str | Path, size: int = 1024, grout: str = DEFAULT_GROUT) -> Path:
    return write_png(layout_image(layout, size=size, grout=grout), path)


def tileset_sheet(tileset, cell: int = 96, columns: int | None = None) -> np.ndarray:
    """Contact sheet of a tile set: every meta object in its own cell, with its name."""
    n = len(tileset)
    columns = columns or int(np.ceil(np.sqrt(n)))
    rows = int(np.ceil(n / columns))
    label = 14
    img = np.full((rows * (cell + label), columns * cell, 3), 255, dtype=np.uint8)
    for k, tile in enumerate(tileset):
        r, c = divmod(k, columns)
        v = tile.vertices * np.array([1.0, -1.0])  # y up for glyphs and generated shapes
        lo, span = v.min(axis=0), np.ptp(v, axis=0).max()
        pts = (v - lo) / span * (cell * 0.8) + cell * 0.1 + np.array([c * cell, r * (cell + label)])
        cv2.fillPoly(img, [np.round(pts * 16).astype(np.int32)], shape_color(tile.name), cv2.LINE_AA, 4)
        cv2.polylines(img, [np.round(pts * 16).astype(np.int32)], True, (40, 40, 40), 1, cv2.LINE_AA, 4)
        cv2.putText(img, tile.name[:14], (c * cell + 3, r * (cell + label) + cell + 8),
                    cv2.FONT_HERSHEY_SIMPLEX, 0.3, (0, 0, 0), 1, cv2.LINE_AA)
    return img

