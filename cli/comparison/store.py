"""The run cache: one folder per finished job, keyed by a hash of its configuration and the package version.

``DIR/runs/KEY/`` holds ``layout.json`` and ``picture.png`` and, written
last, ``record.json`` (the configuration, status, error, seconds). A job
whose record says ``ok`` is finished and is reused, so a ``compare`` that
was interrupted resumes where it stopped; a job killed midway left no
record and runs again, as does a failed one.
"""

from __future__ import annotations

import hashlib
import json
from importlib import metadata
from pathlib import Path

from mosaic2d.io.files import write_atomic
from mosaic2d.io.layout_file import read_json


def package_version() -> str:
    """The installed mosaicist version (``unknown`` when run from a source tree that is not installed)."""
    try:
        return metadata.version("mosaicist")
    except metadata.PackageNotFoundError:
        return "unknown"


def job_key(config: dict, version: str | None = None) -> str:
    """Hex digest of a job's full configuration and the package version."""
    text = json.dumps({"config": config, "version": version or package_version()}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:20]


class Store:
    """The jobs kept under ``folder/runs``."""

    def __init__(self, folder: str | Path):
        self.root = Path(folder) / "runs"

    def folder(self, key: str) -> Path:
        return self.root / key

    def record(self, key: str) -> dict | None:
        """The job's record, or None if it never finished."""
        path = self.folder(key) / "record.json"
        return read_json(path) if path.is_file() else None

    def finished(self, key: str) -> bool:
        """Whether the job finished without error and its layout is there."""
        record = self.record(key)
        return bool(record and record["status"] == "ok" and (self.folder(key) / record["layout"]).is_file())

    def save(self, result: dict) -> dict:
        """Write a job's result (see :func:`cli.comparison.execute.execute`) and return its record.

        The layout and picture are written before the record, each
        atomically, so an interruption never leaves a record without them.
        """
        folder = self.folder(result["key"])
        folder.mkdir(parents=True, exist_ok=True)
        record = {k: v for k, v in result.items() if k not in ("layout", "picture")}
        for name, field in (("layout.json", "layout"), ("picture.png", "picture")):
            if result.get(field) is not None:
                write_atomic(folder / name, result[field])
            record[field] = name if result.get(field) is not None else None
        write_atomic(folder / "record.json", json.dumps(record, indent=1, sort_keys=True))
        return record
