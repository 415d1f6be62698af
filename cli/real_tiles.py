"""Real fixed-size tiles on the command line, shared by ``mosaicist pack`` and ``mosaicist surface``.

``--fixed-size`` packs real tiles (:mod:`mosaic2d.realtiles.fixed_size`): a shape's
real size is ``--tile-size`` (domain or mesh units) times its ``size`` in
the ``--inventory`` file (default 1), i.e. its real area is
``(tile_size * size) ** 2``; every tile of the result has exactly that
area (within ``--size-tolerance``), and ``--bom`` / ``--sheet`` write the
bill of materials and the numbered placement sheet.
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable

from mosaic2d.errors import InputError
from mosaic2d.realtiles.fixed_size import (
    RealTiles,
    bill_of_materials,
    bom_csv,
    read_inventory,
    real_tiles,
)
from mosaic2d.tiles import TileSet

from .common import non_negative_float, non_negative_int, unit_float, writable

#: Output option -> suffix.
OUTPUTS = {"bom": ".csv", "sheet": ".svg"}


def add_args(p, unit: str) -> None:
    """The real-tile option group; ``unit`` names the length unit of ``--tile-size`` in the help."""
    g = p.add_argument_group("real tiles")
    g.add_argument("--fixed-size", action="store_true",
                   help=f"real tiles: every tile keeps its real size, never scaled (Hu et al. 2016 scale them, "
                        f"section 8). A shape's real area is (--tile-size x its inventory size)^2, --tile-size in "
                        f"{unit} (default 1); tiles that cannot reach it are replaced by a smaller shape that "
                        "fits, or dropped; the count follows from the room (--n: the initial count)")
    g.add_argument("--size-tolerance", type=unit_float, default=0.0,
                   help="allowed relative area error of a tile with --fixed-size (default 0: exact up to "
                        "floating-point rounding, 1e-9)")
    g.add_argument("--inventory", metavar="FILE",
                   help='JSON of the tiles available: {"shape": count, ...} or {"shape": {"count": n, "size": s}}'
                        " (size: relative linear size; no count: unlimited); only the shapes listed are used")
    g.add_argument("--compact", type=non_negative_float, default=0.0, metavar="SECONDS",
                   help="with --fixed-size, then add tiles for this many seconds: one more tile at a time in the "
                        "largest hole, the overlaps it makes pushed apart by local moves, kept only if overlap-free "
                        "(default 0: off; a time budget depends on the machine's speed, see --compact-tries)")
    g.add_argument("--compact-tries", type=non_negative_int, default=None, metavar="N",
                   help="with --compact, try at most N insertions (the same N and --seed give the same result "
                        "when the time budget is not reached first)")
    g.add_argument("--bom", metavar="CSV", help="bill of materials of --fixed-size: tiles per shape (.csv)")
    g.add_argument("--sheet", metavar="SVG", help="numbered placement sheet of --fixed-size (.svg)")


def targets(args, others=()) -> dict[str, Path]:
    """``--bom`` / ``--sheet`` paths, checked writable and apart from ``others`` before any work.

    Raises
    ------
    InputError
        If a real-tile option is given without ``--fixed-size``, or an output is misnamed.
    """
    given = {kind: getattr(args, kind) for kind in OUTPUTS if getattr(args, kind)}
    if not args.fixed_size:
        for option in ("bom", "sheet", "inventory"):
            if getattr(args, option):
                raise InputError("needs --fixed-size", f"--{option}")
        if args.size_tolerance:
            raise InputError("needs --fixed-size", "--size-tolerance")
        if args.compact or args.compact_tries is not None:
            raise InputError("needs --fixed-size", "--compact" if args.compact else "--compact-tries")
    return checked_paths(given, others)


def checked_paths(given: dict[str, str], others=()) -> dict[str, Path]:
    """``{kind: path}`` of ``--bom`` / ``--sheet`` outputs, each with its suffix, writable, apart from the others.

    Raises
    ------
    InputError
        If an output is misnamed, not writable or given twice.
    """
    seen = {Path(p).resolve() for p in others}
    result = {}
    for kind, text in given.items():
        if Path(text).suffix.lower() != OUTPUTS[kind]:
            raise InputError(f"must end in {OUTPUTS[kind]}", text)
        if Path(text).resolve() in seen:
            raise InputError("given as two outputs", text)
        seen.add(Path(text).resolve())
        result[kind] = writable(text)
    return result


def real(args, tiles: TileSet) -> RealTiles | None:
    """The real tiles asked for (None without ``--fixed-size``)."""
    if not args.fixed_size:
        return None
    inventory = read_inventory(args.inventory, tiles) if args.inventory else None
    return real_tiles(tiles, args.tile_size or 1.0, inventory, args.size_tolerance, args.compact, args.compact_tries)


def files(layout, paths: dict[str, Path], sheet: Callable[[object], str]) -> list[tuple[Path, str]]:
    """The bill of materials and the placement sheet (``sheet(layout) -> SVG``) to write."""
    out = []
    if "bom" in paths:
        out.append((paths["bom"], bom_csv(bill_of_materials(layout))))
    if "sheet" in paths:
        out.append((paths["sheet"], sheet(layout)))
    return out


def summary(layout) -> str:
    """``, fixed size: N tiles of K shapes at their real size (T thinned, R replaced, D dropped[, C added ...])``."""
    stats = layout.stats["fixed_size"]
    rows = bill_of_materials(layout)
    compacted = stats.get("compaction")
    more = (f", {compacted['inserted']} added by compaction from {100 * compacted['coverage_before']:.2f}%"
            if compacted else "")
    return (f", fixed size: {sum(r[1] for r in rows)} tiles of {len(rows)} shapes at their real size "
            f"({stats['thinned']} thinned, {stats['replaced']} replaced, {stats['dropped']} dropped{more})")
