"""Independent check of a ``mosaicist.layout/1`` document: what ``mosaicist check`` runs.

Nothing the file claims is trusted. The geometry is re-read and checked
(overlaps, containment, simple polygons, each polygon against its stated
shape, scale, angle and centre), coverage is recomputed from the polygons
and compared with the file's ``coverage`` and with the last stage of its
``stats["coverage"]``, and ``n_tiles`` is compared with the tiles present.
A layout of real tiles (``params["fixed_size"]``) must have every tile at
its real area and stay within its inventory (:func:`mosaic2d.realtiles.fixed_size.size_problems`).

The geometric part is the domain's own (:meth:`mosaic2d.domain.Domain.check`),
so every kind of domain (the plane, a mesh surface) is checked by one code path.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

import numpy as np
import shapely

from .errors import InputError
from .invariants import check_layout
from .io.layout_file import FORMAT, layout_from_dict, read_json
from .realtiles.fixed_size import size_problems


@dataclass(frozen=True)
class DocumentCheck:
    """The outcome of checking one layout document.

    Attributes
    ----------
    n_tiles : int
        Tiles in the file.
    coverage : float
        Coverage recomputed from the tile polygons.
    claimed : float or None
        The file's ``coverage``.
    problems : tuple of str
        Every violated invariant or false claim, one phrase each.
    """

    n_tiles: int
    coverage: float
    claimed: float | None
    problems: tuple[str, ...]

    @property
    def ok(self) -> bool:
        return not self.problems

    def line(self, source: str) -> str:
        """``source: OK: ...`` or ``source: FAIL: ...: problem; problem``."""
        claim = "none" if self.claimed is None else f"{100 * self.claimed:.4f}%"
        text = f"{source}: {'OK' if self.ok else 'FAIL'}: {self.n_tiles} tiles, coverage {100 * self.coverage:.4f}% " \
               f"(claimed {claim})"
        return text if self.ok else f"{text}: {'; '.join(self.problems)}"


def check_document(doc, source: str = "layout", *, tolerance: float = 1e-9,
                   reference: Mapping[str, np.ndarray] | None = None) -> DocumentCheck:
    """Check a parsed layout document (see module doc).

    Parameters
    ----------
    doc : dict
        The JSON document.
    source : str
        How messages name it (the path as the user gave it).
    tolerance : float
        Allowed ``|claimed - recomputed|`` coverage (a fraction, not percent).
    reference : mapping of str to (k, 2) float, optional
        Meta-object vertices by shape name, to check polygons against the
        tile set itself.

    Raises
    ------
    InputError
        On a document that is not a readable layout (one line, naming ``source``).
    """
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise InputError(f"not a {FORMAT} document", source)
    domain = doc.get("domain")
    if not isinstance(domain, dict):
        raise InputError("missing or malformed field 'domain'", source)
    layout = layout_from_dict(doc, source)
    report = check_layout(layout, reference)
    if len(report.invalid):
        k = int(report.invalid[0])
        ring = np.asarray(layout.tiles[k].polygon)
        reason = shapely.is_valid_reason(shapely.Polygon(ring)) if ring.shape[1] == 2 else "self-intersecting or not planar"
        raise InputError(f"tile {k}: polygon is not simple ({reason})", source)
    problems = report.problems()
    area = domain.get("area")
    if area is not None and not _close(area, layout.domain.area, 1e-9 * layout.domain.area):
        problems.append(f"domain area is {layout.domain.area:.6g}, the file says {area!r}")
    n, coverage = len(layout), report.coverage
    claimed = doc.get("coverage")
    if claimed is None:
        problems.append("no coverage claimed")
    elif not _is_number(claimed):
        raise InputError("field 'coverage' must be a number", source)
    elif not _close(claimed, coverage, tolerance):
        problems.append(f"claimed coverage {100 * claimed:.4f}% differs from the recomputed {100 * coverage:.4f}%")
    problems += _count_problems(doc, n, source) + _stats_problems(doc.get("stats", {}), coverage, n, tolerance, source)
    problems += size_problems(doc)
    return DocumentCheck(n, coverage, float(claimed) if _is_number(claimed) else None, tuple(problems))


def check_file(path, *, tolerance: float = 1e-9, reference: Mapping[str, np.ndarray] | None = None) -> DocumentCheck:
    """:func:`check_document` on a file; errors name ``path`` as given."""
    return check_document(read_json(path), str(path), tolerance=tolerance, reference=reference)


def _count_problems(doc: dict, n: int, source: str) -> list[str]:
    if "n_tiles" not in doc:
        return ["no n_tiles given"]
    if not _is_integer(doc["n_tiles"]):
        raise InputError("field 'n_tiles' must be an integer", source)
    return [] if doc["n_tiles"] == n else [f"n_tiles says {doc['n_tiles']}, the file has {n} tiles"]


def _stats_problems(stats: dict, coverage: float, n: int, tolerance: float, source: str) -> list[str]:
    """The run statistics' own claims: ``coverage`` (a number, or per stage: the last one) and ``n_tiles``."""
    problems = []
    stages = stats.get("coverage")
    if isinstance(stages, dict) and stages:
        stage, value = list(stages.items())[-1]
    elif stages is None or (isinstance(stages, dict) and not stages):
        stage, value = None, None
    else:
        stage, value = "", stages
    if value is not None:
        if not _is_number(value):
            raise InputError("field 'stats.coverage' must be a number or an object of numbers", source)
        if not _close(value, coverage, tolerance):
            after = f" after stage {stage!r}" if stage else ""
            problems.append(f"stats coverage{after} {100 * value:.4f}% differs from the recomputed {100 * coverage:.4f}%")
    if "n_tiles" in stats and stats["n_tiles"] != n:
        problems.append(f"stats n_tiles says {stats['n_tiles']}, the file has {n} tiles")
    return problems


def _is_number(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and bool(np.isfinite(x))


def _is_integer(x) -> bool:
    return isinstance(x, int) and not isinstance(x, bool)


def _close(a, b, tol: float) -> bool:
    return _is_number(a) and abs(float(a) - float(b)) <= tol
