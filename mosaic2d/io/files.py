"""Files in and out: input paths that must be files, output paths checked up front, atomic writes.

Every output is written all or nothing: each file's content goes to a
temporary file in its folder first and replaces the target only once all
of them are complete, so a failure leaves neither partial files nor some
outputs written and others not.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path
from typing import Iterable

from ..errors import InputError


def require_file(path: str | os.PathLike, source: str | None = None) -> Path:
    """``path`` as a :class:`Path` if it is an existing file, else :class:`InputError`.

    ``source`` is how the error names it (default: the path as given).
    """
    path = Path(path)
    name = str(path) if source is None else source
    if path.is_dir():
        raise InputError("is a folder, expected a file", name)
    if not path.is_file():
        raise InputError("no such file", name)
    return path


def check_writable(path: str | os.PathLike, source: str | None = None) -> Path:
    """Raise :class:`InputError` unless a file can be written at ``path``.

    Checked before any work starts: the path must not be a folder, its
    folder must exist, and a file must be creatable in it (probed with a
    temporary file, so permissions, read-only mounts and ownership all count).
    """
    path = Path(path)
    name = str(path) if source is None else source
    if path.is_dir():
        raise InputError("is a folder, expected an output file name", name)
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        what = "is not a folder" if folder.exists() else "does not exist"
        raise InputError(f"output folder {folder} {what}", name)
    if path.exists() and not os.access(path, os.W_OK):
        raise InputError("existing file is not writable", name)
    try:
        fd, probe = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".probe", dir=folder)
    except OSError as exc:
        raise InputError(f"cannot write in folder {folder} ({exc.strerror})", name) from None
    os.close(fd)
    os.unlink(probe)
    return path


def write_all(items: Iterable[tuple[str | os.PathLike, bytes | str]]) -> list[Path]:
    """Write every ``(path, data)`` pair, all or nothing.

    Contents are staged in temporary files beside their targets; the
    targets are then replaced one by one, and if any step fails every
    target already replaced gets its previous content back (or is removed
    if it did not exist) before the error propagates.
    """
    staged: list[tuple[str, Path]] = []
    replaced: list[tuple[Path, str | None]] = []
    try:
        for path, data in items:
            path = Path(path)
            staged.append((_stage(path, data.encode("utf-8") if isinstance(data, str) else data), path))
        for tmp, path in staged:
            backup = _backup(path) if path.exists() else None
            try:
                os.replace(tmp, path)
            except BaseException:
                if backup is not None:  # the hard link kept path's content in place
                    os.unlink(backup)
                raise
            replaced.append((path, backup))
    except BaseException:
        for path, backup in reversed(replaced):
            if backup is not None:
                os.replace(backup, path)
            elif path.exists():
                path.unlink()
        for tmp, _ in staged:
            if os.path.exists(tmp):
                os.unlink(tmp)
        raise
    for _, backup in replaced:
        if backup is not None:
            os.unlink(backup)
    return [path for _, path in staged]


def write_atomic(path: str | os.PathLike, data: bytes | str) -> Path:
    """Write one file through a temporary file and ``os.replace`` (see :func:`write_all`).

    A failure at any point leaves no partial file behind, and an existing
    file at ``path`` is replaced only once the new content is complete.
    """
    return write_all([(path, data)])[0]


def _stage(path: Path, payload: bytes) -> str:
    """``payload`` in a temporary file in ``path``'s folder, with the usual permissions; its name."""
    directory = path.parent if str(path.parent) else Path(".")
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=directory)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(payload)
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600 files; give the usual permissions
    except BaseException:
        os.unlink(tmp)
        raise
    return tmp


def _backup(path: Path) -> str:
    """A second name for the current content of ``path`` (a hard link where possible)."""
    fd, backup = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".bak", dir=path.parent if str(path.parent) else ".")
    os.close(fd)
    os.unlink(backup)
    try:
        os.link(path, backup)
    except OSError:
        shutil.copy2(path, backup)
    return backup


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask
