"""The run cache: one folder per finished job, keyed by a hash of its configuration and of the code that runs it.

``DIR/runs/KEY/`` holds ``layout.json`` and ``picture.png`` and, written
last, ``record.json`` (the configuration, status, error, seconds). A job
whose record says ``ok`` is finished and is reused, so a ``compare`` that
was interrupted resumes where it stopped; a job killed midway left no
record and runs again, as does a failed one.

The code is the package version and a fingerprint of the source that makes
layouts (:data:`CODE`): any change to the engine, a domain, a baseline or the
method registry gives new keys, so a report never reuses a layout that
today's code would not make. Changes to the report code keep the keys: every
figure is recomputed from the saved layouts anyway.
"""

from __future__ import annotations

import hashlib
import json
from importlib import metadata
from pathlib import Path

from mosaic2d.io.files import write_atomic
from mosaic2d.io.layout_file import read_json


#: What makes a layout: the library packages, and the CLI modules that turn a job's configuration into a call.
CODE = ("mosaic2d", "surface", "baselines", "cli/methods.py", "cli/comparison/methods.py",
        "cli/comparison/execute.py")


def code_fingerprint(root: Path | None = None) -> str:
    """Hex digest of the files under :data:`CODE` (path and bytes of each ``.py``, ``.csv`` and ``.json``).

    ``root`` is the folder holding the packages, by default the one this
    module was imported from; the digest ignores where that folder is.
    """
    root = root or Path(__file__).resolve().parents[2]
    digest = hashlib.sha256()
    for entry in CODE:
        path = root / entry
        files = [path] if path.is_file() else sorted(f for f in path.rglob("*")
                                                     if f.suffix in (".py", ".csv", ".json") and f.is_file())
        for f in files:
            digest.update(f.relative_to(root).as_posix().encode() + b"\0" + f.read_bytes() + b"\0")
    return digest.hexdigest()[:12]


def package_version() -> str:
    """The installed mosaicist version (``unknown`` when run from a source tree that is not installed)."""
    try:
        return metadata.version("mosaicist")
    except metadata.PackageNotFoundError:
        return "unknown"


def code_version() -> str:
    """The package version and the code's fingerprint, e.g. ``0.1.0+3f2a9c0d51e7``: a job's key and a report name it."""
    return f"{package_version()}+{code_fingerprint()}"


def job_key(config: dict, version: str | None = None) -> str:
    """Hex digest of a job's full configuration and the code (:func:`code_version` unless ``version`` is given)."""
    text = json.dumps({"config": config, "version": version or code_version()}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:20]


def config_digest(config: dict) -> str:
    """Canonical text of a job's configuration alone (no code version): how ``--reuse`` matches jobs."""
    return json.dumps(config, sort_keys=True)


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

    def finished_by_config(self) -> dict[str, str]:
        """Key of a finished job for each configuration kept here, whatever code made it (``--reuse``).

        Where several jobs of one configuration were made by different code,
        the last key in sorted order is taken, so the choice is the same on
        every machine.
        """
        found = {}
        for folder in sorted(self.root.glob("*")) if self.root.is_dir() else []:
            if self.finished(folder.name):
                found[config_digest(self.record(folder.name)["config"])] = folder.name
        return found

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
