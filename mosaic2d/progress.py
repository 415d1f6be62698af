"""Progress reporting for long runs, kept out of the algorithms' signatures' way.

Algorithms accept ``progress: Progress | None`` and call ``stage`` once per
stage and ``advance`` per step; the CLI passes a tqdm-backed reporter that
draws on stderr, library users pass nothing.
"""

from __future__ import annotations

import sys
import threading
from typing import Protocol


class Progress(Protocol):
    def stage(self, name: str, total: int | None = None) -> None:
        """Start a stage of ``total`` steps (None if unknown)."""

    def advance(self, steps: int = 1, **info) -> None:
        """Finish ``steps`` steps; ``info`` (e.g. ``coverage=0.8``) is shown beside the bar."""

    def close(self) -> None:
        """End the last stage."""


class NullProgress:
    """Reports nothing."""

    def stage(self, name, total=None):
        pass

    def advance(self, steps=1, **info):
        pass

    def close(self):
        pass


class TqdmProgress:
    """One tqdm bar per stage, on stderr, redrawn every ``heartbeat`` seconds.

    The redraw (from a daemon thread) keeps the elapsed time of a stage
    moving while one of its steps runs long, so a busy run never looks hung.
    """

    def __init__(self, stream=None, disable: bool = False, heartbeat: float = 1.0):
        self._stream = stream or sys.stderr
        self._disable = disable
        self._bar = None
        self._lock = threading.Lock()
        self._heartbeat = heartbeat
        self._stopped = threading.Event()
        self._thread = None

    def stage(self, name, total=None):
        from tqdm import tqdm

        with self._lock:
            self._end_bar()
            self._bar = tqdm(total=total, desc=name, file=self._stream, disable=self._disable, leave=False,
                             dynamic_ncols=True)
        if self._thread is None and not self._disable:
            self._stopped.clear()
            self._thread = threading.Thread(target=self._beat, name="progress heartbeat", daemon=True)
            self._thread.start()

    def advance(self, steps=1, **info):
        with self._lock:
            if self._bar is not None:
                if info:
                    self._bar.set_postfix({k: (f"{v:.4g}" if isinstance(v, float) else v) for k, v in info.items()},
                                          refresh=False)
                self._bar.update(steps)

    def close(self):
        if self._thread is not None:
            self._stopped.set()
            self._thread.join()
            self._thread = None
        with self._lock:
            self._end_bar()

    def _end_bar(self):
        if self._bar is not None:
            self._bar.close()
            self._bar = None

    def _beat(self):
        while not self._stopped.wait(self._heartbeat):
            with self._lock:
                if self._bar is not None:
                    self._bar.refresh()


def ensure(progress: Progress | None) -> Progress:
    """``progress`` itself, or a :class:`NullProgress`."""
    return progress if progress is not None else NullProgress()
