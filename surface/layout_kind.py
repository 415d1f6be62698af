"""The ``surface`` domain kind of ``mosaicist.layout/1`` files: reading and checking.

Importing this module registers the kind with :data:`mosaic2d.layout_io.DOMAIN_READERS`
and :data:`mosaic2d.layout_check.KIND_CHECKS`, so ``mosaicist check`` and
:func:`mosaic2d.read_layout` accept surface layouts. The mesh is the
``domain.mesh`` path as the run was given it, looked up as given and then
beside the layout file.
"""

from __future__ import annotations

from pathlib import Path

from mosaic2d.errors import InputError
from mosaic2d.layout_check import KIND_CHECKS
from mosaic2d.layout_io import DOMAIN_READERS, layout_from_dict

from .domain import load_surface


def read_surface_domain(doc: dict, source: str):
    """The :class:`~surface.domain.SurfaceDomain` of a layout's ``domain`` entry."""
    mesh = doc.get("mesh")
    if not isinstance(mesh, str):
        raise InputError("surface domain needs a 'mesh' path", source)
    path = Path(mesh)
    if not path.is_file() and (Path(source).parent / mesh).is_file():
        path = Path(source).parent / mesh
    angle = doc.get("feature_angle", 60.0)
    if isinstance(angle, bool) or not isinstance(angle, (int, float)):
        raise InputError("field 'feature_angle' must be a number", source)
    orient, symmetry = doc.get("orient", "free"), doc.get("symmetry", 4)
    if orient not in ("free", "principal") or symmetry not in (2, 4):
        raise InputError("fields 'orient' and 'symmetry' must be free|principal and 2|4", source)
    domain = load_surface(path, feature_angle=float(angle), adaptive=bool(doc.get("adaptive", True)),
                          orient=orient, symmetry=int(symmetry))
    domain.name = mesh
    return domain


def check_surface(doc: dict, source: str, reference=None) -> tuple[int, float, list[str]]:
    """The geometric checks of a surface layout (:meth:`SurfaceDomain.check`)."""
    layout = layout_from_dict(doc, source)
    report = layout.domain.check(layout, reference)
    problems = report.problems()
    area = doc["domain"].get("area")
    if area is not None and abs(float(area) - layout.domain.area) > 1e-9 * layout.domain.area:
        problems.append(f"mesh area is {layout.domain.area:.6g}, the file says {area!r}")
    return len(layout), report.coverage, problems


DOMAIN_READERS["surface"] = read_surface_domain
KIND_CHECKS["surface"] = check_surface
