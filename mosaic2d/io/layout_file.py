"""The ``mosaicist.layout/1`` JSON format, shared by every method.

::

    {"format": "mosaicist.layout/1", "method": "hu2016",
     "domain": {"kind": "plane", "polygon": {"exterior": [[x, y], ...],
                "holes": [[[x, y], ...], ...]}, "area": A},
     "tiles": [{"shape": name, "polygon": [[x, y], ...], "scale": s,
                "angle": theta, "center": [x, y], "color": [r, g, b]?}, ...],
     "coverage": c, "n_tiles": n, "seed": S, "params": {...}, "stats": {...}}

``color`` is present only where the method chose tile colours. The
``domain`` entry's ``kind`` names its reader: the entry point of that name
in the ``mosaicist.domains`` group (pyproject.toml: ``plane`` and ``surface``),
a function ``(domain_json, source) -> Domain``.
"""

from __future__ import annotations

import json
from importlib.metadata import entry_points
from pathlib import Path

import numpy as np

from ..domain import Domain
from ..errors import InputError, describe
from ..layout import Layout, PlacedTile
from .files import require_file, write_atomic

FORMAT = "mosaicist.layout/1"

#: Entry-point group of the domain readers, by domain ``kind``.
DOMAIN_KINDS = "mosaicist.domains"


def domain_reader(kind, source: str):
    """The reader ``(domain_json, source) -> Domain`` of a domain ``kind`` (its ``mosaicist.domains`` entry point)."""
    readers = {ep.name: ep for ep in entry_points(group=DOMAIN_KINDS)}
    if kind not in readers:
        raise InputError(f"unknown domain kind {kind!r} (known: {', '.join(sorted(readers))})", source)
    return readers[kind].load()


def read_domain(doc: dict, source: str, reader=None) -> Domain:
    """The domain of a layout's ``domain`` entry, read by its kind's reader."""
    reader = reader or domain_reader(doc.get("kind"), source)
    try:
        return reader(doc, source)
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        if isinstance(exc, InputError):
            raise
        raise InputError(f"malformed domain ({describe(exc)})", source) from None


def _jsonable(x):
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return _jsonable(x.tolist())
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, np.floating):
        return float(x)
    return x


def layout_to_dict(layout: Layout) -> dict:
    """The JSON document of a layout (coverage recomputed from the polygons)."""
    tiles = []
    for t in layout.tiles:
        outline = "polygon" if t.normal is None else "polygon3d"  # a surface tile: planar polygon in 3D
        entry = {
            "shape": t.shape,
            outline: np.asarray(t.polygon, dtype=float).tolist(),
            "scale": float(t.scale),
            "angle": float(t.angle),
            "center": np.asarray(t.center, dtype=float).tolist(),
        }
        if t.normal is not None:
            entry["normal"] = np.asarray(t.normal, dtype=float).tolist()
        if t.color is not None:
            entry["color"] = [int(c) for c in t.color]
        tiles.append(entry)
    return _jsonable({
        "format": FORMAT,
        "method": layout.method,
        "domain": layout.domain.to_json(),
        "tiles": tiles,
        "coverage": layout.coverage,
        "n_tiles": len(layout.tiles),
        "seed": layout.seed,
        "params": layout.params,
        "stats": layout.stats,
    })


def dumps_layout(layout: Layout) -> str:
    """Layout JSON text."""
    return json.dumps(layout_to_dict(layout), separators=(",", ":"))


def write_layout(layout: Layout, path: str | Path) -> Path:
    """Write the layout JSON atomically."""
    return write_atomic(path, dumps_layout(layout))


def layout_from_dict(doc: dict, source: str = "layout") -> Layout:
    """Parse a layout document; raise :class:`InputError` on a malformed one.

    Every field is checked: ``tiles`` is a list; each tile has a ``shape``
    name, a ``polygon`` of at least 3 finite ``[x, y]`` points (on a surface
    a ``polygon3d`` of ``[x, y, z]`` points and a ``normal``), a finite
    positive ``scale``, a finite ``angle``, a finite ``center`` and, if
    present, a ``color`` of three integers 0-255. The message names the
    file, the tile and the field. Geometry (overlaps, simplicity, the pose)
    is not checked here but by :func:`mosaic2d.invariants.check_layout`.
    """
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise InputError(f"not a {FORMAT} document", source)
    dom = doc.get("domain")
    if not isinstance(dom, dict):
        raise InputError("missing or malformed field 'domain'", source)
    reader = domain_reader(dom.get("kind"), source)  # an unknown kind is named before any tile
    entries = doc.get("tiles")
    if not isinstance(entries, list):
        raise InputError("field 'tiles' must be a list", source)
    tiles = [_tile(entry, k, source) for k, entry in enumerate(entries)]
    for key, kind in (("params", dict), ("stats", dict)):
        if not isinstance(doc.get(key, {}), kind):
            raise InputError(f"field {key!r} must be an object", source)
    return Layout(read_domain(dom, source, reader), tiles, method=str(doc.get("method", "?")), seed=doc.get("seed"),
                  params=doc.get("params", {}), stats=doc.get("stats", {}))


def _tile(entry, k: int, source: str) -> PlacedTile:
    """One ``tiles`` entry, every field checked (see :func:`layout_from_dict`)."""
    where = f"{source}: tile {k}"
    if not isinstance(entry, dict):
        raise InputError("must be an object", where)
    surface = "polygon3d" in entry  # a tile on a surface: a planar polygon in 3D with its normal
    outline, dim = ("polygon3d", 3) if surface else ("polygon", 2)
    for key in ("shape", outline, "scale", "angle", "center") + (("normal",) if surface else ()):
        if key not in entry:
            raise InputError(f"missing field {key!r}", where)
    if not isinstance(entry["shape"], str):
        raise InputError("field 'shape' must be a name (string)", where)
    polygon = _array(entry[outline], outline, where)
    if polygon.ndim != 2 or polygon.shape[1] != dim:
        raise InputError(f"field {outline!r} must be a list of {'[x, y, z]' if surface else '[x, y]'} points", where)
    if len(polygon) < 3:
        raise InputError(f"polygon has {len(polygon)} points, at least 3 needed", where)
    center = _array(entry["center"], "center", where)
    if center.ndim != 1 or len(center) != dim:
        raise InputError(f"field 'center' must be one {'[x, y, z]' if surface else '[x, y]'} point", where)
    normal = None
    if surface:
        normal = _array(entry["normal"], "normal", where)
        if normal.shape != (3,) or not np.linalg.norm(normal) > 0:
            raise InputError("field 'normal' must be one non-zero [x, y, z] vector", where)
    scale = _number(entry["scale"], "scale", where)
    if not scale > 0:
        raise InputError(f"field 'scale' must be positive, got {scale:g}", where)
    color = entry.get("color")
    if color is not None:
        if (not isinstance(color, list) or len(color) != 3
                or not all(isinstance(c, int) and not isinstance(c, bool) and 0 <= c <= 255 for c in color)):
            raise InputError("field 'color' must be three integers 0-255", where)
        color = tuple(color)
    return PlacedTile(shape=entry["shape"], polygon=polygon, scale=scale, angle=_number(entry["angle"], "angle", where),
                      center=center, color=color, normal=normal)


def _array(value, key: str, where: str) -> np.ndarray:
    """A JSON list of numbers as a float array, finite; :class:`InputError` otherwise."""
    try:
        arr = np.asarray(value)
    except ValueError:  # ragged nesting
        arr = np.empty(0, dtype=object)
    if arr.dtype.kind not in "iuf" or arr.ndim == 0:  # strings, booleans, nulls, objects
        raise InputError(f"field {key!r} must be a list of numbers", where)
    arr = arr.astype(np.float64)
    if not np.isfinite(arr).all():
        raise InputError(f"field {key!r} has a non-finite value (NaN or infinity)", where)
    return arr


def _number(value, key: str, where: str) -> float:
    """A finite JSON number; :class:`InputError` otherwise."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(f"field {key!r} must be a number", where)
    if not np.isfinite(value):
        raise InputError(f"field {key!r} must be finite, got {value}", where)
    return float(value)


def read_layout(path: str | Path) -> Layout:
    """Read a layout JSON file (errors name the path as given)."""
    return layout_from_dict(read_json(path), str(path))


def read_json(path: str | Path):
    """The JSON document in a file; :class:`InputError` if missing, a folder, unreadable or not JSON."""
    path = require_file(path)
    try:
        return json.loads(path.read_bytes())
    except OSError as exc:
        raise InputError(f"cannot read ({exc.strerror})", str(path)) from None
    except ValueError as exc:  # JSONDecodeError and UnicodeDecodeError
        raise InputError(f"not valid JSON ({describe(exc)})", str(path)) from None
