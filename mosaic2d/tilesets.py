"""Built-in tile-set generators and tile-set files (Hu et al. 2016, Fig. 7).

A tile-set *spec* is a generator name with an optional argument
(``convex``, ``convex:40``, ``letters``, ``stones``, ``stones:PHOTO``,
``clipart:FOLDER``, ``uniform``, ``uniform:SPEC``) or the path of a file or
folder (``.json``, ``.svg``, an image, or a folder of those).
"""

from __future__ import annotations

import json
import unicodedata
from pathlib import Path

import numpy as np
import shapely
from shapely.geometry import MultiPoint

from .data import data_folder
from .errors import InputError, describe
from .geometry import outer_ring
from .io.raster import IMAGE_SUFFIXES, mask_to_geometry, read_image, silhouette_mask
from .io.svg import read_svg_polygons
from .tiles import TileSet, make_tileset

TILES_FORMAT = "mosaicist.tiles/1"

#: Vertex budget of a stone outline: smooth pebbles need fewer than glyphs,
#: and a coarser outline drops the pixel noise of the segmentation.
STONE_VERTICES = 24


def convex(count: int = 100, seed: int = 2016) -> TileSet:
    """Random convex polygons (Fig. 7a: 100 of them).

    Each is the convex hull of 5-10 points on an ellipse of aspect ratio
    1-2, one point per equal angular sector (so no polygon degenerates to a
    sliver), with jittered radii, at a random orientation. Deterministic
    for a seed.
    """
    rng = np.random.default_rng(seed)
    rings = []
    for k in range(count):
        m = rng.integers(5, 11)
        phi = (np.arange(m) + rng.uniform(0.1, 0.9, m)) * (2 * np.pi / m)
        radius = rng.uniform(0.75, 1.0, m)
        aspect = rng.uniform(1.0, 2.0)
        pts = np.c_[aspect * radius * np.cos(phi), radius * np.sin(phi)]
        rot = rng.uniform(0, np.pi)
        c, s = np.cos(rot), np.sin(rot)
        pts = pts @ np.array([[c, -s], [s, c]]).T
        hull = MultiPoint(pts).convex_hull
        rings.append((f"convex-{k:03d}", outer_ring(hull)))
    return make_tileset(f"convex:{count}", rings)


#: Font files ``letters:CHARS@FONT`` accepts.
FONT_SUFFIXES = (".ttf", ".otf", ".ttc")
#: Width of the bar joining an accent to its letter, in font units (the glyphs are 1 unit tall).
ACCENT_BRIDGE = 0.04


def letters(chars: str = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789",
            font: str | Path | None = None) -> TileSet:
    """Glyph outlines (Fig. 9), concave, from DejaVu Sans Bold or the font file ``font``.

    The default font is the DejaVu bundled with matplotlib (free licence).
    The outer contour of each glyph's largest component is kept, counters
    (holes) and the dots of i and j are dropped; the accents of a letter
    (the combining marks of its Unicode decomposition, as in é) are joined to
    it by a thin bar, so that é stays distinct from e.

    Raises
    ------
    InputError
        The font file is missing or unreadable, or has no glyph for one of
        ``chars`` (named in the message).
    """
    from matplotlib.font_manager import FontProperties, findfont
    from matplotlib.ft2font import FT2Font
    from matplotlib.textpath import TextPath

    source = "letters" if font is None else str(font)
    if font is None:
        path = findfont(FontProperties(family="DejaVu Sans", weight="bold"), fallback_to_default=False)
    elif not Path(font).is_file():
        raise InputError("no such font file", source)
    else:
        path = str(font)
    try:
        face = FT2Font(path)
    except (RuntimeError, OSError, ValueError) as exc:
        raise InputError(f"not a readable font ({exc})", source) from None
    missing = [ch for ch in dict.fromkeys(chars) if face.get_char_index(ord(ch)) == 0]
    if missing:
        raise InputError(f"the font {Path(path).name} has no glyph for {missing[0]!r} (U+{ord(missing[0]):04X})"
                         + (f" nor {''.join(missing[1:])!r}" if len(missing) > 1 else "")
                         + "; give a font that has it as letters:CHARS@FONT.ttf", source)
    prop = FontProperties(fname=path)
    rings = []
    for ch in chars:
        geom = None
        for ring in TextPath((0, 0), ch, size=1.0, prop=prop).to_polygons():
            if len(ring) < 4:
                continue
            poly = shapely.make_valid(shapely.Polygon(ring))
            geom = poly if geom is None else shapely.symmetric_difference(geom, poly)
        if geom is not None and geom.area > 0:
            rings.append((f"glyph-{ch}", outer_ring(_with_accents(geom, ch), ch)))
    return make_tileset("letters", rings)


def _with_accents(geom, ch: str):
    """``geom`` with its smaller components bridged to the largest if ``ch`` carries combining marks."""
    if not any(unicodedata.combining(c) for c in unicodedata.normalize("NFD", ch)):
        return geom
    parts = sorted(shapely.get_parts(shapely.make_valid(geom)), key=lambda g: -g.area)
    body = parts[0]
    for part in parts[1:]:
        bar = shapely.shortest_line(body, part).buffer(ACCENT_BRIDGE / 2)
        body = shapely.union_all([body, bar, part])
    return body


def _letters(arg: str | None) -> TileSet:
    """``letters``, ``letters:CHARS`` or ``letters:CHARS@FONT`` (a font file)."""
    if not arg:
        return letters()
    chars, at, font = arg.rpartition("@")
    if at and chars and Path(font).suffix.lower() in FONT_SUFFIXES:
        return letters(chars, font)
    return letters(arg)


def stones(photo: str | Path | None = None, count: int = 60) -> TileSet:
    """Stone outlines segmented from a photograph (Fig. 7f-g), see :func:`stone_outlines`."""
    _, rings = stone_outlines(photo, count)
    name = "stones" if photo is None else f"stones:{photo}"
    return make_tileset(name, rings, max_vertices=STONE_VERTICES)


def stone_outlines(photo: str | Path | None = None, count: int = 60) -> tuple[np.ndarray, list[tuple[str, np.ndarray]]]:
    """The grey photograph and its stones' outlines, in its pixel coordinates (``x`` = column).

    Default photo: scikit-image's bundled CC0 ``gravel`` image. Segmentation:
    Gaussian smoothing, Otsu threshold (stones are the brighter class),
    distance-transform watershed to split touching stones, then keep the
    ``count`` largest regions that are compact (solidity >= 0.9) and do not
    touch the photo's border; outlines are smoothed by a morphological
    open-close of 8% of the stone's size.

    Returns
    -------
    grey : (rows, cols) float
    rings : list of (name, (k, 2) float)
    """
    from scipy import ndimage as ndi
    from skimage import data, feature, filters, measure, segmentation

    if photo is None:
        grey, source = data.gravel().astype(np.float64), "gravel"
    else:
        img = read_image(photo)
        grey = img if img.ndim == 2 else img[..., :3].astype(np.float64).mean(axis=2)
        grey, source = grey.astype(np.float64), str(photo)
    smooth = filters.gaussian(grey, sigma=2.0, preserve_range=True)
    fg = smooth > filters.threshold_otsu(smooth)
    fg = ndi.binary_opening(fg, iterations=2)
    dist = ndi.distance_transform_edt(fg)
    min_dist = max(3, int(0.02 * max(grey.shape)))
    peaks = feature.peak_local_max(dist, min_distance=min_dist, labels=measure.label(fg), exclude_border=False)
    markers = np.zeros(grey.shape, dtype=np.int32)
    markers[tuple(peaks.T)] = np.arange(1, len(peaks) + 1)
    labels = segmentation.watershed(-dist, markers, mask=fg)
    labels = segmentation.clear_border(labels)
    regions = [r for r in measure.regionprops(labels) if r.area >= 100 and r.solidity >= 0.9]
    regions.sort(key=lambda r: -r.area)
    rings = []
    for r in regions[:count]:
        # open-close by a few pixels smooths the pixel staircase of the contour
        radius = 0.08 * np.sqrt(r.area)
        geom = mask_to_geometry(labels == r.label).buffer(radius).buffer(-2 * radius).buffer(radius)
        if not geom.is_empty:
            rings.append((f"stone-{r.label:03d}", outer_ring(geom)))
    if not rings:
        raise InputError("no stone outlines found in photo", source)
    return grey, rings


def uniform(spec: str = "convex") -> TileSet:
    """One shape repeated (Fig. 6a): the first tile of the set ``spec``."""
    first = load_tileset(spec)[0]
    return TileSet(f"uniform:{spec}", (first,))


def _silhouette_rings(path: Path) -> list[tuple[str, np.ndarray]]:
    """Outer contour of the largest foreground component of a silhouette image."""
    geom = mask_to_geometry(silhouette_mask(read_image(path)))
    if geom.is_empty:
        raise InputError("no silhouette found in image", str(path))
    return [(path.stem, outer_ring(geom, str(path)))]


def _svg_rings(path: Path) -> list[tuple[str, np.ndarray]]:
    """One tile per SVG element, skipping elements under 1% of the largest one."""
    geoms = read_svg_polygons(path)
    largest = max(g.area for _, g in geoms)
    keep = [(name, g) for name, g in geoms if g.area >= 0.01 * largest]
    stem = path.stem
    if len(keep) == 1:
        return [(stem, outer_ring(keep[0][1], str(path)))]
    return [(f"{stem}:{name}", outer_ring(g, str(path))) for name, g in keep]


def _json_rings(path: Path) -> list[tuple[str, np.ndarray]]:
    try:
        doc = json.loads(path.read_text())
        entries = doc["tiles"]
        return [(str(e.get("name", f"tile-{k}")), np.asarray(e["polygon"], dtype=float)) for k, e in enumerate(entries)]
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise InputError(f"not a {TILES_FORMAT} file ({describe(exc)})", str(path)) from None


def _file_rings(path: Path) -> list[tuple[str, np.ndarray]]:
    suffix = path.suffix.lower()
    if suffix == ".json":
        return _json_rings(path)
    if suffix == ".svg":
        return _svg_rings(path)
    if suffix in IMAGE_SUFFIXES:
        return _silhouette_rings(path)
    raise InputError(f"unknown tile file type {suffix!r} (use .json, .svg or an image)", str(path))


def clipart(folder: str | Path) -> TileSet:
    """Silhouettes from every SVG in a folder (recursively), else every image.

    SVG is preferred where a folder has both (for example ``svg/`` and
    ``png/`` copies of the same icons), since it is the exact outline.
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise InputError("not a folder", str(folder))
    files = sorted(p for p in folder.rglob("*.svg"))
    if not files:
        files = sorted(p for p in folder.rglob("*") if p.suffix.lower() in IMAGE_SUFFIXES)
    if not files:
        raise InputError("no SVG or image files in folder", str(folder))
    rings = [r for p in files for r in _file_rings(p)]
    return make_tileset(f"clipart:{folder}", rings)


def write_tiles_json(tileset: TileSet) -> str:
    """Serialise a tile set as ``mosaicist.tiles/1`` JSON text."""
    doc = {
        "format": TILES_FORMAT,
        "name": tileset.name,
        "tiles": [{"name": t.name, "polygon": np.round(t.vertices, 9).tolist()} for t in tileset],
    }
    return json.dumps(doc, indent=1)


#: Generator name -> (function taking the optional spec argument, help text).
GENERATORS = {
    "convex": (lambda arg: convex(int(arg)) if arg else convex(), "random convex polygons [:COUNT] (Fig. 7a)"),
    "letters": (_letters, "alphanumeric glyphs [:CHARS[@FONT.ttf]] (Fig. 9)"),
    "stones": (lambda arg: stones(arg) if arg else stones(), "stones segmented from a photo [:PHOTO] (Fig. 7f-g)"),
    "clipart": (lambda arg: clipart(arg or _default_clipart()), "silhouettes from a folder [:FOLDER]"),
    "uniform": (lambda arg: uniform(arg) if arg else uniform(), "one shape repeated [:SPEC] (Fig. 6a)"),
}


def _default_clipart() -> Path:
    folder = data_folder()
    if folder is None or not (folder / "clipart").is_dir():
        raise InputError("no clip-art folder found; give one as clipart:FOLDER", "clipart")
    return folder / "clipart"


def load_tileset(spec: str) -> TileSet:
    """Tile set from a generator spec or a file / folder path (see module doc).

    Raises
    ------
    InputError
        Unknown generator, unreadable file, or a file without usable shapes.
    """
    name, _, arg = spec.partition(":")
    if name in GENERATORS and not Path(spec).exists():
        try:
            return GENERATORS[name][0](arg or None)
        except ValueError as exc:
            if isinstance(exc, InputError):
                raise
            raise InputError(str(exc), spec) from None
    path = Path(spec)
    if path.is_dir():
        return clipart(path)
    if path.is_file():
        return make_tileset(str(path), _file_rings(path))
    raise InputError(f"no such file, and not a tile set name ({', '.join(GENERATORS)})", spec)
