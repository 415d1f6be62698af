"""Palettes of real tiles: every tile of a picture mosaic in a colour one can buy, within the stock.

A palette lists tile colours (a name, an sRGB value and optionally the count
in stock), read from CSV or JSON (:func:`read_palette`) or shipped with the
package (:data:`SHIPPED`). :func:`assign_colours` gives every tile the palette
colour nearest its picture colour in CIEDE2000; where the stock of a colour
binds, the choice is one assignment of all tiles at once (a transportation
problem: each tile takes one colour, no colour more tiles than its stock, the
summed CIEDE2000 is least), not a greedy pass. Optional error diffusion
carries each tile's colour error on to its not-yet-coloured neighbours, so a
flat region between two palette colours mixes them instead of banding.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError

#: Shipped palettes: name -> file under ``mosaic2d/picture/palettes``.
SHIPPED = {"lego": "lego.csv", "gravel": "gravel.csv"}
_PALETTE_DIR = Path(__file__).with_name("palettes")


@dataclass(frozen=True)
class Palette:
    """Tile colours one can buy.

    Attributes
    ----------
    name : str
    names : tuple of str
        Colour names, unique.
    rgb : (k, 3) int
        sRGB 0-255, unique.
    stock : (k,) int
        Tiles in stock per colour, -1 for unlimited.
    source : str
        Where the colours come from.
    """

    name: str
    names: tuple
    rgb: np.ndarray
    stock: np.ndarray
    source: str = ""

    def __len__(self) -> int:
        return len(self.names)

    @property
    def lab(self) -> np.ndarray:
        """CIELAB of each colour, ``(k, 3) float``."""
        return _lab(self.rgb)

    def code(self, k: int) -> str:
        """The label of colour ``k`` on a placement sheet: its 1-based position in the palette."""
        return str(int(k) + 1)

    def to_json(self) -> dict:
        """The ``params.palette`` entry of a layout file."""
        return {"name": self.name, "source": self.source,
                "colours": [{"name": n, "rgb": [int(v) for v in c], **({"count": int(s)} if s >= 0 else {})}
                            for n, c, s in zip(self.names, self.rgb, self.stock)]}


def _lab(rgb) -> np.ndarray:
    from skimage.color import rgb2lab

    return rgb2lab(np.asarray(rgb, dtype=np.float64).reshape(-1, 1, 3) / 255.0).reshape(-1, 3)


def _rgb(value, source: str) -> tuple[int, int, int]:
    """``#rrggbb``, ``rrggbb`` or three 0-255 integers as an RGB triple."""
    if isinstance(value, str):
        text = value.strip().lstrip("#")
        if len(text) == 6:
            try:
                return tuple(int(text[i:i + 2], 16) for i in (0, 2, 4))
            except ValueError:
                pass
        raise InputError(f"bad colour {value!r} (expected #rrggbb)", source)
    try:
        triple = [int(v) for v in value]
    except (TypeError, ValueError):
        raise InputError(f"bad colour {value!r} (expected #rrggbb or [r, g, b])", source) from None
    if len(triple) != 3 or not all(0 <= v <= 255 for v in triple):
        raise InputError(f"bad colour {value!r} (expected three values 0-255)", source)
    return tuple(triple)


def _hex(rgb) -> str:
    r, g, b = (int(v) for v in rgb)
    return f"#{r:02x}{g:02x}{b:02x}"


def _count(value, source: str) -> int:
    if value is None or (isinstance(value, str) and not value.strip()):
        return -1
    try:
        count = int(value)
    except (TypeError, ValueError):
        raise InputError(f"bad stock count {value!r}", source) from None
    if count < 0 or str(value).strip() not in (str(count), f"{count}.0"):
        raise InputError(f"bad stock count {value!r} (expected a whole number >= 0)", source)
    return count


def make_palette(entries, name: str = "palette", source: str = "", where: str | None = None) -> Palette:
    """A palette from ``(name, rgb, count or None)`` entries, checked; errors name ``where`` (default ``name``).

    Raises
    ------
    InputError
        If it is empty, a colour is malformed, or a name or colour repeats.
    """
    where = where or name
    entries = list(entries)
    if not entries:
        raise InputError("palette has no colours", where)
    names = [str(e[0]).strip() for e in entries]
    rgb = np.array([_rgb(e[1], where) for e in entries], dtype=np.int64)
    stock = np.array([_count(e[2] if len(e) > 2 else None, where) for e in entries], dtype=np.int64)
    if "" in names:
        raise InputError("a colour has no name", where)
    seen = {}
    for k, (n, c) in enumerate(zip(names, map(tuple, rgb))):
        if n in seen or c in seen:
            raise InputError(f"colour {n!r} ({_hex(c)}) repeats a name or a value", where)
        seen[n] = seen[c] = k
    return Palette(name, tuple(names), rgb, stock, source)


def parse_palette(text: str, source: str, json_format: bool) -> Palette:
    """A palette from the text of a CSV or JSON file (see :func:`read_palette`)."""
    name = Path(source).stem
    if json_format:
        try:
            doc = json.loads(text)
        except ValueError as exc:
            raise InputError(f"not valid JSON ({exc})", source) from None
        about = doc if isinstance(doc, dict) else {}
        colours = about.get("colours", about.get("colors")) if isinstance(doc, dict) else doc
        if not isinstance(colours, list) or not all(isinstance(c, dict) for c in colours):
            raise InputError('expected {"colours": [{"name": ..., "rgb": ...}, ...]} or a list of such', source)
        try:
            entries = [(c["name"], c["rgb"], c.get("count")) for c in colours]
        except KeyError as exc:
            raise InputError(f"a colour has no {exc.args[0]!r}", source) from None
        return make_palette(entries, str(about.get("name", name)), str(about.get("source", "")), source)
    lines = [ln for ln in text.splitlines() if ln.strip()]
    comments = [ln.lstrip("#").strip() for ln in lines if ln.startswith("#")]
    rows = list(csv.reader(io.StringIO("\n".join(ln for ln in lines if not ln.startswith("#")))))
    if not rows:
        raise InputError("palette has no colours", source)
    header = [h.strip().lower() for h in rows[0]]
    if "name" not in header or not ({"rgb"} <= set(header) or {"r", "g", "b"} <= set(header)):
        raise InputError("expected a header with name and rgb (or r,g,b), optionally count", source)
    at = {h: i for i, h in enumerate(header)}
    entries = []
    for row in rows[1:]:
        if len(row) < len(header):
            row = row + [""] * (len(header) - len(row))
        colour = row[at["rgb"]] if "rgb" in at else [row[at[c]] for c in "rgb"]
        entries.append((row[at["name"]], colour, row[at["count"]] if "count" in at else None))
    source_line = next((c[len("source:"):].strip() for c in comments if c.lower().startswith("source:")), "")
    return make_palette(entries, name, source_line, source)


def read_palette(spec: str) -> Palette:
    """A shipped palette by name (:data:`SHIPPED`) or a palette file.

    CSV: a header ``name,rgb[,count]`` (``rgb`` as ``#rrggbb``; or columns
    ``r,g,b``), one colour a line, ``#`` comment lines (``# source: ...``).
    JSON: ``{"name": ..., "source": ..., "colours": [{"name": ..., "rgb": "#rrggbb" or [r, g, b],
    "count": n}, ...]}`` or just the list. No count: unlimited.

    Raises
    ------
    InputError
        On an unreadable file or a bad entry, naming the file.
    """
    path = _PALETTE_DIR / SHIPPED[spec] if spec in SHIPPED else Path(spec)
    if not path.is_file():
        raise InputError(f"no such palette file (shipped palettes: {', '.join(SHIPPED)})", spec)
    if path.suffix.lower() not in (".csv", ".json"):
        raise InputError("expected a .csv or .json palette", spec)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read ({exc})", spec) from None
    return parse_palette(text, spec, path.suffix.lower() == ".json")


def colour_distances(targets_lab: np.ndarray, palette: Palette) -> np.ndarray:
    """CIEDE2000 between every target and every palette colour, ``(n, k)``."""
    from skimage.color import deltaE_ciede2000

    targets_lab = np.asarray(targets_lab, dtype=np.float64).reshape(-1, 1, 3)
    return deltaE_ciede2000(targets_lab, palette.lab[None, :, :])


def diffused_targets(targets_lab: np.ndarray, centers: np.ndarray, palette: Palette, strength: float,
                     row: float) -> np.ndarray:
    """Targets with the colour error of earlier tiles carried on to their neighbours, ``(n, 3)`` CIELAB.

    Tiles are visited in reading order (rows of height ``row``, alternating
    direction, as serpentine Floyd-Steinberg); each takes its nearest palette
    colour to its carried target, and ``strength`` times the difference is
    shared among its Delaunay neighbours not yet visited, by inverse distance.
    """
    from scipy.spatial import Delaunay

    targets = np.asarray(targets_lab, dtype=np.float64).copy()
    centers = np.asarray(centers, dtype=np.float64).reshape(-1, 2)
    n = len(targets)
    if n < 4 or strength <= 0:
        return targets
    band = np.floor((centers[:, 1] - centers[:, 1].min()) / row)
    x = np.where(band % 2 == 0, centers[:, 0], -centers[:, 0])
    order = np.lexsort((x, band))
    rank = np.empty(n, dtype=np.int64)
    rank[order] = np.arange(n)
    indptr, indices = Delaunay(centers).vertex_neighbor_vertices
    lab = palette.lab
    for i in order:
        nearest = int(np.argmin(colour_distances(targets[i], palette)[0]))
        error = targets[i] - lab[nearest]
        nb = indices[indptr[i]:indptr[i + 1]]
        nb = nb[rank[nb] > rank[i]]
        if len(nb):
            w = 1.0 / np.maximum(np.linalg.norm(centers[nb] - centers[i], axis=1), 1e-9)
            targets[nb] += strength * (w / w.sum())[:, None] * error
    return targets


def assign_colours(targets_lab: np.ndarray, palette: Palette) -> np.ndarray:
    """The palette colour of every target, ``(n,) int``: the nearest in CIEDE2000, within the stock.

    Without binding stock each target takes its nearest colour. Otherwise
    the least total CIEDE2000 over all assignments that respect the stock:
    the transportation problem ``min sum d_ij x_ij``, ``sum_j x_ij = 1``,
    ``sum_i x_ij <= stock_j``, solved as a linear programme (HiGHS); its
    constraint matrix is totally unimodular, so the optimal vertex is the
    optimal assignment.

    Raises
    ------
    InputError
        If the stock holds fewer tiles than there are targets.
    """
    from scipy.optimize import linprog
    from scipy.sparse import coo_matrix

    cost = colour_distances(targets_lab, palette)
    n, k = cost.shape
    choice = np.argmin(cost, axis=1)
    limited = palette.stock >= 0
    used = np.bincount(choice, minlength=k)
    if not np.any(limited & (used > palette.stock)):
        return choice
    if limited.all() and palette.stock.sum() < n:
        raise InputError(f"the palette's stock holds {int(palette.stock.sum())} tiles, the mosaic has {n}",
                         palette.name)
    idx = np.arange(n * k)
    one_each = coo_matrix((np.ones(n * k), (idx // k, idx)), shape=(n, n * k))
    caps = np.flatnonzero(limited)
    cols = (np.arange(n)[:, None] * k + caps[None, :]).ravel()
    within = coo_matrix((np.ones(len(cols)), (np.tile(np.arange(len(caps)), n), cols)), shape=(len(caps), n * k))
    res = linprog(cost.ravel(), A_ub=within.tocsr(), b_ub=palette.stock[caps].astype(float),
                  A_eq=one_each.tocsr(), b_eq=np.ones(n), bounds=(0, 1), method="highs")
    if res.status != 0:
        raise InputError(f"no assignment of the palette's stock to {n} tiles ({res.message})", palette.name)
    x = res.x.reshape(n, k)
    return np.argmax(x, axis=1)


def palette_layout(layout, palette: Palette, diffusion: float = 0.0):
    """The layout with every tile in a palette colour: the nearest to its picture colour, within the stock.

    The tiles' current colours (the picture under them) are the targets;
    ``diffusion`` in [0, 1] carries that share of each tile's colour error
    on to its neighbours (:func:`diffused_targets`) before the assignment.
    The diffusion pass measures each error against the nearest colour
    regardless of stock (a simplification: where stock binds, the assignment
    may then give a tile another colour than the one its error was carried from).
    ``params["palette"]`` records the palette (:meth:`Palette.to_json`).
    """
    if not layout.tiles:
        return layout
    targets = _lab(np.array([t.color for t in layout.tiles], dtype=np.float64))
    if diffusion > 0:
        centers = np.array([np.asarray(t.polygon).mean(axis=0) for t in layout.tiles])
        size = float(np.sqrt(np.mean([t.area for t in layout.tiles])))
        targets = diffused_targets(targets, centers, palette, diffusion, size)
    choice = assign_colours(targets, palette)
    tiles = [dataclasses.replace(t, color=tuple(int(v) for v in palette.rgb[k])) for t, k in zip(layout.tiles, choice)]
    out = dataclasses.replace(layout, tiles=tiles, params={**layout.params, "palette": palette.to_json(),
                                                           "diffusion": float(diffusion)})
    return out


def palette_of(layout) -> Palette:
    """The palette a layout's tiles were coloured from (``params["palette"]``)."""
    doc = layout.params["palette"]
    return make_palette([(c["name"], c["rgb"], c.get("count")) for c in doc["colours"]], doc["name"],
                        doc.get("source", ""))


def tile_palette_indices(layout, palette: Palette) -> np.ndarray:
    """The palette colour of every tile of a palette-coloured layout, ``(n,) int``."""
    code = {tuple(int(v) for v in c): k for k, c in enumerate(palette.rgb)}
    return np.array([code[tuple(int(v) for v in t.color)] for t in layout.tiles], dtype=np.int64)


def colour_bill(layout) -> list[tuple[str, str, int, float]]:
    """Bill of materials of a palette-coloured layout: ``(colour, shape, count, area)`` rows.

    Rows follow the palette's order, shapes by count within a colour; the
    counts sum to the number of tiles, ``area`` is the tiles' total area in
    the layout's units.
    """
    palette = palette_of(layout)
    colour = tile_palette_indices(layout, palette)
    shapes = np.array([t.shape for t in layout.tiles])
    areas = np.array([t.area for t in layout.tiles])
    rows = []
    for k in np.unique(colour):
        mine = colour == k
        names, counts = np.unique(shapes[mine], return_counts=True)
        for j in np.lexsort((names, -counts)):
            rows.append((palette.names[k], str(names[j]), int(counts[j]),
                         float(areas[mine & (shapes == names[j])].sum())))
    return rows


def colour_bill_csv(layout) -> str:
    """The bill of materials as CSV: ``code,colour,rgb,shape,count,area_total``.

    One line per colour and shape, a subtotal per colour (``shape`` = ``all``)
    and a ``total`` line whose count is the number of tiles; ``code`` is the
    label the placement sheet prints on a tile of that colour.
    """
    palette = palette_of(layout)
    index = {n: k for k, n in enumerate(palette.names)}
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(["code", "colour", "rgb", "shape", "count", "area_total"])
    rows = colour_bill(layout)
    for name in dict.fromkeys(r[0] for r in rows):
        k = index[name]
        head = [palette.code(k), name, _hex(palette.rgb[k])]
        mine = [r for r in rows if r[0] == name]
        writer.writerows([head + [shape, count, f"{area:.6g}"] for _, shape, count, area in mine])
        writer.writerow(head + ["all", sum(r[2] for r in mine), f"{sum(r[3] for r in mine):.6g}"])
    writer.writerow(["total", "", "", "", sum(r[2] for r in rows), f"{sum(r[3] for r in rows):.6g}"])
    return out.getvalue()


def colour_sheet(layout) -> str:
    """The placement sheet of a palette-coloured layout (SVG): every tile labelled by its colour's code.

    The codes are those of :func:`colour_bill_csv` (the palette position,
    1-based), so the bill of materials is the sheet's legend.
    """
    from ..realtiles.sheet import plane_panel, sheet_svg

    palette = palette_of(layout)
    order, panel = plane_panel(layout)
    codes = tile_palette_indices(layout, palette)[order]
    panel = dataclasses.replace(panel, title=f"{panel.title}: tiles labelled by {palette.name} colour code",
                                numbers=np.array([palette.code(k) for k in codes], dtype=object))
    return sheet_svg([panel])
