"""The inputs a suite's methods (:data:`cli.methods.METHODS`) are called with, and a run's picture.

A method is ``function(*inputs, seed=S, [n=N,] **params) -> Layout``: its
positional inputs are built from a run's fields by :data:`INPUTS` in the
order the method names them, ``n`` is passed to the methods that count
tiles, ``params`` are the run's ``[params]`` table as keyword arguments.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Mapping

import numpy as np

from mosaic2d.errors import InputError
from mosaic2d.io.files import require_file
from mosaic2d.io.render import layout_image
from mosaic2d.plane import load_domain
from mosaic2d.tilesets import load_tileset

from ..methods import METHODS  # noqa: F401  (the registry, beside the inputs its methods take)

#: Long side, in pixels, of every run's picture.
PICTURE_SIZE = 1024


@dataclass(frozen=True)
class Input:
    """One positional input of a method, built from a run's fields.

    Attributes
    ----------
    fields : mapping of str to type
        The run fields this input reads, with their TOML types; the first
        is required, the others optional.
    load : callable
        ``load(values) -> object``, ``values`` the run's fields of this input.
    check : callable, optional
        ``check(values)``, a cheap check before any run starts, raising
        :class:`~mosaic2d.errors.InputError`; default ``load`` itself.
    """

    fields: Mapping[str, type]
    load: Callable[[dict], Any]
    check: Callable[[dict], Any] | None = None

    def validate(self, values: dict) -> None:
        (self.check or self.load)(values)


def _load_image(values: dict) -> np.ndarray:
    """A run's picture as ``(rows, cols, 3) uint8`` RGB, resized to ``size = [w, h]`` if given.

    ``skimage:NAME`` is one of scikit-image's bundled pictures (``skimage.data.NAME``).
    """
    from mosaic2d.io.raster import load_picture

    return load_picture(values["image"], tuple(values["size"]) if "size" in values else None)


def _check_image(values: dict) -> None:
    spec = values["image"]
    if spec.startswith("skimage:"):
        from skimage import data

        if not callable(getattr(data, spec[len("skimage:"):], None)):
            raise InputError(f"no picture {spec[len('skimage:'):]!r} in skimage.data")
    else:
        require_file(spec)
    size = values.get("size")
    if size is not None and not (isinstance(size, list) and len(size) == 2
                                 and all(isinstance(v, int) and v > 0 for v in size)):
        raise InputError(f"size must be [width, height] in pixels, got {size!r}")


def _load_mesh(values: dict):
    from surface.domain import load_surface

    options = {k: values[k] for k in ("feature_angle", "orient", "adaptive") if k in values}
    return load_surface(values["mesh"], **options)


#: Input name -> how a run's fields make it.
INPUTS: dict[str, Input] = {
    "domain": Input({"domain": str}, lambda v: load_domain(v["domain"])),
    "tiles": Input({"tiles": str}, lambda v: load_tileset(v["tiles"])),
    "mesh": Input({"mesh": str, "feature_angle": float, "orient": str, "adaptive": bool}, _load_mesh, lambda v: require_file(v["mesh"])),
    "image": Input({"image": str, "size": list}, _load_image, _check_image),
}

def picture(layout, shapes: list[str] | None = None) -> np.ndarray:
    """A run's picture, ``(rows, cols, 3) uint8``: the layout drawn flat, or rendered on its mesh.

    On a mesh every tile takes its shape's colour as ``mosaicist surface``
    draws it: the shape's place in its tile set (``shapes``, the set's
    names in order; default the names used, sorted), with the layout's seed.
    """
    mesh = getattr(layout.domain, "mesh", None)
    if mesh is None:
        return layout_image(layout, size=PICTURE_SIZE)
    from surface.colour import palette_colours
    from surface.render import render

    names = {name: k for k, name in enumerate(shapes or sorted({t.shape for t in layout.tiles}))}
    shapes = np.array([names[t.shape] for t in layout.tiles], dtype=int)
    normals = np.array([t.normal for t in layout.tiles]).reshape(-1, 3)
    return render(mesh, [t.polygon for t in layout.tiles], palette_colours(shapes, rng=layout.seed), normals=normals,
                  size=(PICTURE_SIZE, PICTURE_SIZE))

