"""The shared data folder: real meshes, photos and clip art that benchmarks and optional tests read.

The package ships none of it (licences differ). It is looked up, in this
order: ``$MOSAICIST_DATA``; a ``shared/data`` folder in the current folder,
beside it or beside one of its parents (a checkout next to ``../shared``);
the same beside this package's own checkout.
"""

from __future__ import annotations

import os
from pathlib import Path

#: Environment variable naming the data folder.
ENVIRONMENT = "MOSAICIST_DATA"


def data_folder() -> Path | None:
    """The shared data folder (see module doc), or None where there is none."""
    if os.environ.get(ENVIRONMENT):
        path = Path(os.environ[ENVIRONMENT])
        return path if path.is_dir() else None
    here = Path.cwd().resolve()
    for base in (here, *here.parents, *Path(__file__).resolve().parents[1:]):
        for candidate in (base / "shared" / "data", base.parent / "shared" / "data"):
            if candidate.is_dir():
                return candidate
    return None
