"""Images to masks and masks to polygons (OpenCV contours)."""

from __future__ import annotations

import contextlib
import os
import sys
import tempfile
from pathlib import Path

import cv2
import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon

from ..errors import InputError
from .files import require_file

IMAGE_SUFFIXES = {".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".webp"}


def read_image(path: str | Path, flags: int = cv2.IMREAD_UNCHANGED) -> np.ndarray:
    """Read an image with OpenCV; raise :class:`InputError` if unreadable.

    The decoders' own messages (libpng, libjpeg, OpenCV's log) are caught
    instead of reaching the terminal; a file whose decoder complained, for
    example a truncated PNG or JPEG, is refused with the first complaint.
    """
    path = require_file(path)
    with _captured_stderr() as complaints:
        img = cv2.imread(str(path), flags)
    said = [line.strip() for line in complaints() if line.strip()]
    if img is None or img.size == 0 or said:
        detail = f" ({_short(said[-1])})" if said else ""
        raise InputError(f"not a readable image{detail}", str(path))
    return img



def read_rgb(path: str | Path) -> np.ndarray:
    """A picture file as ``(rows, cols, 3)`` RGB uint8 (:func:`read_image`'s errors)."""
    return cv2.cvtColor(read_image(path, cv2.IMREAD_COLOR), cv2.COLOR_BGR2RGB)


def load_picture(spec: str, size: tuple[int, int] | None = None, max_side: int | None = None) -> np.ndarray:
    """A picture file, or ``skimage:NAME`` (scikit-image's bundled ``skimage.data.NAME``), as RGB uint8.

    Resized to ``size = (width, height)`` if given, then shrunk to at most
    ``max_side`` pixels on the long side: area averaging when shrinking,
    bicubic when enlarging (every comparison suite loads its pictures here,
    so all methods see the same pixels).
    """
    if spec.startswith("skimage:"):
        from skimage import data

        image = getattr(data, spec[len("skimage:"):])()
    else:
        image = read_rgb(spec)
    image = np.ascontiguousarray(image[..., :3])
    w, h = size or image.shape[1::-1]
    if max_side and max(w, h) > max_side:
        size = (max(2, round(w * max_side / max(w, h))), max(2, round(h * max_side / max(w, h))))
    if size is not None and (image.shape[1], image.shape[0]) != tuple(size):
        shrink = size[0] < image.shape[1]
        image = cv2.resize(image, tuple(int(v) for v in size), interpolation=cv2.INTER_AREA if shrink else cv2.INTER_CUBIC)
    return image

def _short(line: str) -> str:
    """A decoder message without OpenCV's ``[ERROR:0@0.08] global file.cpp:296 func`` prefix."""
    if line.startswith("[") and "] " in line:
        line = line.split("] ", 1)[1]
        parts = line.split(" ", 3)
        if len(parts) == 4 and parts[0] == "global":
            line = parts[3]
    return line


@contextlib.contextmanager
def _captured_stderr():
    """Redirect file descriptor 2 (C libraries write there) into a buffer; yield a reader of its lines."""
    sys.stderr.flush()
    saved = os.dup(2)
    with tempfile.TemporaryFile(mode="w+b") as buf:
        os.dup2(buf.fileno(), 2)
        lines: list[str] = []
        try:
            yield lambda: lines
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            buf.seek(0)
            lines.extend(buf.read().decode("utf-8", "replace").splitlines())


def silhouette_mask(img: np.ndarray) -> np.ndarray:
    """Foreground mask of a silhouette image, ``(rows, cols) bool``.

    Uses the alpha channel where it varies, else an Otsu threshold of the
    grey levels, taking as foreground the class that touches the border less.
    """
    if img.ndim == 3 and img.shape[2] == 4 and np.ptp(img[..., 3]) > 0:
        return img[..., 3] > 127
    grey = img if img.ndim == 2 else cv2.cvtColor(img[..., :3], cv2.COLOR_BGR2GRAY)
    if grey.dtype != np.uint8:
        grey = cv2.normalize(grey, None, 0, 255, cv2.NORM_MINMAX).astype(np.uint8)
    _, binary = cv2.threshold(grey, 0, 1, cv2.THRESH_BINARY + cv2.THRESH_OTSU)
    mask = binary.astype(bool)
    border = np.concatenate([mask[0], mask[-1], mask[:, 0], mask[:, -1]])
    return ~mask if border.mean() > 0.5 else mask


def mask_to_geometry(mask: np.ndarray, min_area: float = 4.0) -> shapely.Geometry:
    """Polygons (with holes) of a boolean mask, in pixel ``(x, y) = (col, row)``.

    Components and holes smaller than ``min_area`` pixels are dropped.
    """
    m = np.ascontiguousarray(mask.astype(np.uint8))
    contours, hierarchy = cv2.findContours(m, cv2.RETR_CCOMP, cv2.CHAIN_APPROX_SIMPLE)
    if hierarchy is None:
        return MultiPolygon()
    hierarchy = hierarchy[0]
    polys = []
    for i, (_, _, child, parent) in enumerate(hierarchy):
        if parent >= 0 or len(contours[i]) < 3:
            continue
        shell = contours[i][:, 0, :].astype(np.float64)
        holes = []
        while child >= 0:
            ring = contours[child][:, 0, :].astype(np.float64)
            if len(ring) >= 3 and cv2.contourArea(contours[child]) >= min_area:
                holes.append(ring)
            child = hierarchy[child][0]
        poly = shapely.make_valid(Polygon(shell, holes))
        if poly.area >= min_area:
            polys.append(poly)
    return shapely.union_all(polys) if polys else MultiPolygon()
