"""Memory and time a run will need, estimated before it starts: an absurd ``n`` is refused, a long one announced."""

from __future__ import annotations

import os

from .errors import InputError

#: Peak memory per tile of the engine, bytes, at 32 boundary samples per tile. Measured: Algorithm 2
#: on ``convex:20`` at 200 / 800 / 3200 tiles peaks 18 / 56 / 206 MB above the interpreter
#: (90, 70, 64 KB a tile); the figure keeps a margin for the combinatorial stages and the CVT baselines.
BYTES_PER_TILE = 100_000
#: Memory of the interpreter with numpy, scipy, shapely and OpenCV loaded, bytes.
BASE_BYTES = 150_000_000
#: Wall seconds per tile of the full Algorithm 1, on 2 shared cores. Measured (``mosaicist compare paper``,
#: benchmarks/paper/results.json): 400 tiles 20-43 s, 800 to 5,000 convex tiles 0.32-0.38 s a tile; the
#: image timing suite 0.06 s a tile (1,580 stones). The figure sits between: an estimate to a factor of 3.
SECONDS_PER_TILE = 0.15


def estimated_memory(n: int, samples: int = 32) -> float:
    """Peak bytes of packing ``n`` tiles with ``samples`` boundary samples each (linear in both)."""
    return BASE_BYTES + BYTES_PER_TILE * (samples / 32.0) * float(n)


def estimated_seconds(n: int) -> float:
    """Wall seconds of packing ``n`` tiles with every stage (linear: ``mosaicist compare scale``)."""
    return SECONDS_PER_TILE * float(n)


def duration(seconds: float) -> str:
    """``seconds`` in the unit a person reads: ``40 s``, ``12 min``, ``3.5 h``."""
    if seconds < 120:
        return f"{seconds:.0f} s"
    return f"{seconds / 60:.0f} min" if seconds < 7200 else f"{seconds / 3600:.1f} h"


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
        raise InputError(f"{n} tiles would need about {gigabytes(need)} of memory, only {gigabytes(have)} is available", source)


def gigabytes(nbytes: float) -> str:
    """``nbytes`` as ``1.5 GB``."""
    return f"{nbytes / 1e9:,.1f} GB" if nbytes < 1e11 else f"{nbytes / 1e9:,.0f} GB"
