"""Where the time goes: exclusive wall-clock seconds per named stage, and the peak memory.

The engine wraps its stages (partition, containment, verification,
combinatorics, ...) in ``with timer("name"):``; nested stages are charged
to the innermost one only, so the stage seconds add up to the time spent
inside any stage (``mosaicist compare`` reports them beside coverage).
"""

from __future__ import annotations

import resource
import sys
import time
from contextlib import contextmanager


class StageTimer:
    """Accumulates exclusive seconds and call counts per stage name."""

    def __init__(self):
        self.seconds: dict[str, float] = {}
        self.calls: dict[str, int] = {}
        self.inclusive: dict[str, float] = {}  # seconds including nested stages
        self._children: list[float] = []  # time spent in nested stages, per open stage

    @contextmanager
    def __call__(self, name: str):
        t0 = time.perf_counter()
        self._children.append(0.0)
        try:
            yield
        finally:
            elapsed = time.perf_counter() - t0
            nested = self._children.pop()
            self.seconds[name] = self.seconds.get(name, 0.0) + elapsed - nested
            self.calls[name] = self.calls.get(name, 0) + 1
            self.inclusive[name] = self.inclusive.get(name, 0.0) + elapsed
            if self._children:
                self._children[-1] += elapsed

    def report(self) -> dict:
        """``{name: {"seconds": exclusive, "inclusive": with nested stages, "calls": k}}``, rounded."""
        return {k: {"seconds": round(v, 3), "inclusive": round(self.inclusive[k], 3), "calls": self.calls[k]}
                for k, v in self.seconds.items()}


def peak_memory_mb() -> float:
    """Peak resident memory of this process so far, in MiB (``getrusage``'s ``ru_maxrss``)."""
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return peak / (2**20 if sys.platform == "darwin" else 2**10)  # bytes on macOS, KiB on Linux
