"""The methods of the project, one registry: every command and benchmark suite takes its methods from here.

A method is ``function(*inputs, seed=S, [n=N,] **params) -> Layout``; its
inputs are named by the keys of :data:`cli.comparison.methods.INPUTS` that
build them from a suite's run. Adding a method is one entry::

    METHODS["name"] = Method("package.module:function", ("image", "tiles"), "Author et al. YEAR")

registers a method taking an image and a tile set (as ``image``, the
irregular-tile mosaics of ``mosaicist image``, is); ``command="pack"``
offers it as ``mosaicist pack --method name`` too.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Method:
    """A registered method.

    Attributes
    ----------
    function : str
        ``"package.module:function"``, imported when first run.
    inputs : tuple of str
        Keys of :data:`cli.comparison.methods.INPUTS`, in the order of the positional arguments.
    label : str
        How reports name it.
    counted : bool
        Whether it takes the tile count ``n``.
    command : str, optional
        The ``mosaicist`` command that offers it as a ``--method`` (``pack``,
        ``classic``), under its name here.
    """

    function: str
    inputs: tuple[str, ...]
    label: str
    counted: bool = True
    command: str | None = None


#: Method name -> how to run it.
METHODS: dict[str, Method] = {
    "image": Method("mosaic2d.picture.mosaic:image_mosaic", ("image", "tiles"), "Hu et al. 2016 on a picture"),
    "hu2016": Method("mosaic2d.engine.pipeline:pack", ("domain", "tiles"), "Hu et al. 2016 (this engine)",
                     command="pack"),
    "hu2016-surface": Method("surface.packing:pack_surface", ("mesh", "tiles"), "Hu et al. 2016 on a surface"),
    "fixed-size": Method("mosaic2d.realtiles.fixed_size:pack_real", ("domain", "tiles"), "real fixed-size tiles (this engine)",
                         counted=False),
    "fixed-size-surface": Method("surface.packing:pack_real_surface", ("mesh", "tiles"),
                                 "real fixed-size tiles on a surface", counted=False),
    "sparrow": Method("baselines.sparrow:sparrow_fixed_size", ("domain", "tiles"),
                      "sparrow (Gardeyn et al. 2025) on our real tiles, in a strip", counted=False),
    "animosaics": Method("baselines.cvt:animosaics", ("domain", "tiles"), "Animosaics (Smith et al. 2005)",
                         command="pack"),
    "fritzsche": Method("baselines.cvt:fritzsche", ("domain", "tiles"), "Fritzsche et al. 2005", command="pack"),
    "graphcut": Method("baselines.graphcut:classic_mosaic", ("image",), "Liu et al. 2010 (graph cuts)", counted=False,
                       command="classic"),
    "hausner": Method("baselines.hausner:hausner_mosaic", ("image",), "Hausner 2001", counted=False,
                      command="classic"),
}


def offered_by(command: str) -> dict[str, str]:
    """``--method`` name -> ``"package.module:function"`` of the methods ``mosaicist COMMAND`` offers."""
    return {name: m.function for name, m in METHODS.items() if m.command == command}
