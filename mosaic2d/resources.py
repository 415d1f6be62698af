"""Memory a run will need, estimated before it starts, so that an absurd ``n`` is refused up front."""

from __future__ import annotations

import os

from .errors import InputError

#: Peak memory per tile of the engine, bytes, at 32 boundary samples per tile. Measured: Algorithm 2
#: on ``convex:20`` at 200 / 800 / 3200 tiles peaks 18 / 56 / 206 MB above the interpreter
#: (90, 70, 64 KB a tile); the figure keeps a margin for the combinatorial stages and the CVT baselines.
BYTES_PER_TILE = 100_000
#: Memory of the interpreter with numpy, scipy, shapely and OpenCV loaded, bytes.
BASE_BYTES = 150_000_000


def estimated_memory(n: int, samples: int = 32) -> float:
    """Peak bytes of packing ``n`` tiles with ``samples`` boundary samples each (linear in both)."""
    return BASE_BYTES + BYTES_PER_TILE * (samples / 32.0) * float(n)


def available_memory() -> float | None:
    """Bytes of memory available to this process (Linux ``MemAvailable``, else physical), or None."""
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return float(line.split()[1]) * 1024.0
    except OSError:
        pass
    try:
        return float(os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):
        return None


def check_memory(n: int, source: str = "--n", samples: int = 32) -> None:
    """Raise :class:`InputError` if packing ``n`` tiles would need more memory than is available."""
    need = estimated_memory(n, samples)
    have = available_memory()
    if have is not None and need > have:
        raise InputError(f"{n} tiles would need about {_gb(need)} of memory, only {_gb(have)} is available", source)


def _gb(nbytes: float) -> str:
    return f"{nbytes / 1e9:,.1f} GB" if nbytes < 1e11 else f"{nbytes / 1e9:,.0f} GB"
