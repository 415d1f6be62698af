"""mosaic2d: planar mosaics and the shared tile-packing engine (Hu et al. 2016).

The public API::

    layout = mosaic2d.pack(mosaic2d.load_domain("square"), mosaic2d.load_tileset("convex"), n=400, seed=1)
    layout.coverage, mosaic2d.validate(layout)

The package, by role:

- the contract and the plane: :mod:`.domain` (the :class:`Domain` protocol the engine packs through),
  :mod:`.plane` (:class:`PlaneDomain` and the ``square`` / ``rect:WxH`` / file specs);
- tiles: :mod:`.tiles` (meta objects), :mod:`.tilesets` (the built-in sets and tile files),
  :mod:`.geometry` (polygon helpers);
- :mod:`.engine`: the pipeline of the paper, placement to hole filling;
- results and their checks: :mod:`.layout`, :mod:`.invariants` (overlap, containment, pose),
  :mod:`.layout_check` (the independent check of a layout file, ``mosaicist check``);
- :mod:`.io`: layout files, SVG and raster input, pictures of layouts;
- applications: :mod:`.picture` (mosaics of a photograph), :mod:`.realtiles` (real tiles of fixed size);
- support: :mod:`.errors`, :mod:`.progress`, :mod:`.timing`, :mod:`.resources`.
"""

from .domain import Domain
from .engine import pack
from .errors import GeometryError, InputError, InvariantError, MosaicistError
from .invariants import check_layout, validate
from .io.layout_file import read_layout, write_layout
from .io.render import write_layout_png, write_layout_svg
from .layout import Layout, PlacedTile
from .plane import PlaneDomain, from_mask, load_domain, rectangle
from .tiles import MetaTile, TileSet, make_tileset
from .tilesets import load_tileset

__all__ = [
    "Domain", "PlaneDomain", "from_mask", "load_domain", "rectangle", "pack", "GeometryError", "InputError",
    "InvariantError", "MosaicistError", "Layout", "PlacedTile", "read_layout", "write_layout", "check_layout",
    "validate", "write_layout_png", "write_layout_svg", "MetaTile", "TileSet", "make_tileset", "load_tileset",
]
