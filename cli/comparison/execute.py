"""Running jobs: here, in local processes (``--jobs N``) or on a Dask cluster (``--scheduler ADDRESS``).

A job is one run with one seed. :func:`execute` runs it wherever it is
sent and returns everything as data (the layout JSON text, the picture's
PNG bytes, the seconds, the error if any), so that workers need no access
to the report folder: the caller writes the results (:class:`cli.comparison.store.Store`).
A job is a pure function of its configuration, so the three ways of
running give the same layouts. Its ``execution`` settings only change how
it is timed: ``repeat`` calls (the median is its seconds), a ``warmup``
call at 20 tiles first, and ``process``: a fresh Python process for the
job alone (:func:`execute_in_process`), so that its peak memory is its own.
"""

from __future__ import annotations

import pickle
import statistics
import subprocess
import sys
import time
import traceback
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from multiprocessing import get_context
from typing import Iterable, Iterator

from mosaic2d.errors import InputError

from ..common import resolve

#: Seconds to wait for a Dask scheduler to answer.
DASK_TIMEOUT = 20.0
#: Tiles of the untimed ``warmup`` call.
WARMUP_TILES = 20


@dataclass(frozen=True)
class Job:
    """One run with one seed: its cache key and configuration (:meth:`cli.comparison.suite.Run.config`)."""

    key: str
    config: dict


def execute(job: Job) -> dict:
    """Run a job; never raises for a failure of the method itself.

    Returns
    -------
    dict
        ``key``, ``config``, ``status`` (``ok`` or ``failed``), ``error``
        (one line, or None), ``traceback``, ``seconds`` (the median of the
        timed method calls, not loading the inputs), ``times`` (every
        call's seconds), ``peak_mb`` (the process's peak resident memory
        after the job, its own with ``process``), ``layout`` (JSON text)
        and ``picture`` (PNG bytes), the last two None on failure.
    """
    from mosaic2d.io.layout_file import dumps_layout
    from mosaic2d.io.render import encode_png
    from mosaic2d.timing import peak_memory_mb

    from .methods import INPUTS, METHODS, picture
    from .suite import EXECUTION

    config = job.config
    execution = {**EXECUTION, **config.get("execution", {})}
    out = failed(job)
    try:
        method = METHODS[config["method"]]
        args = [INPUTS[name].load({f: v for f, v in config["inputs"].items() if f in INPUTS[name].fields})
                for name in method.inputs]
        options = dict(config["params"])
        if method.counted and config["n"] is not None:
            options["n"] = config["n"]
        function = resolve(method.function)
        if execution["warmup"]:
            function(*args, seed=config["seed"], **{**options, "n": WARMUP_TILES})
        times = []
        for _ in range(execution["repeat"]):
            t0 = time.perf_counter()
            layout = function(*args, seed=config["seed"], **options)
            times.append(round(time.perf_counter() - t0, 2))
        out.update(seconds=round(statistics.median(times), 2), times=times, peak_mb=round(peak_memory_mb()))
        out["layout"] = dumps_layout(layout)
        shapes = [t.name for t in args[method.inputs.index("tiles")]] if "tiles" in method.inputs else None
        out["picture"] = encode_png(picture(layout, shapes))
        out["status"] = "ok"
    except Exception as exc:  # a crashed run is reported, never dropped
        out.update(error=one_line(exc), traceback=traceback.format_exc(limit=-8), layout=None, picture=None)
    return out


def one_line(exc: BaseException) -> str:
    """``ExceptionType: first line of its message``."""
    lines = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {lines[0]}" if lines else type(exc).__name__


def failed(job: Job, error: str | None = None) -> dict:
    """A job's result before it succeeds: status ``failed``, no layout, no picture."""
    return {"key": job.key, "config": job.config, "status": "failed", "error": error, "traceback": None,
            "seconds": None, "times": None, "peak_mb": None, "layout": None, "picture": None}


def crashed(job: Job, exc: BaseException) -> dict:
    """The result of a job whose worker died or could not run it."""
    return failed(job, f"worker failed: {one_line(exc)}")


def execute_in_process(job: Job, single_thread: bool = False) -> dict:
    """:func:`execute` in a fresh Python process, so that the job's peak memory is its own.

    The job goes to ``python -m cli.comparison.execute`` pickled on stdin,
    its result comes back pickled on stdout; a process that dies is a
    failed job with the last line it wrote to stderr.
    """
    command = [sys.executable, "-m", "cli.comparison.execute"] + (["--single-thread"] if single_thread else [])
    proc = subprocess.run(command, input=pickle.dumps(job), capture_output=True, check=False)
    if proc.returncode != 0:
        last = (proc.stderr.decode(errors="replace").strip().splitlines() or [f"exit code {proc.returncode}"])[-1]
        return failed(job, f"worker process failed: {last}")
    return pickle.loads(proc.stdout)


def _run(job: Job, single_thread: bool = False) -> dict:
    """A job run here, or in a process of its own when its ``execution`` asks for one."""
    if job.config.get("execution", {}).get("process"):
        return execute_in_process(job, single_thread)
    return execute(job)


def _pool_run(job: Job) -> dict:
    return _run(job, single_thread=True)


def run_jobs(jobs: Iterable[Job], *, processes: int = 1, scheduler: str | None = None) -> Iterator[dict]:
    """Results of :func:`execute` on every job, in the order they finish.

    Parameters
    ----------
    jobs : iterable of Job
    processes : int
        Local worker processes; 1 runs in this process.
    scheduler : str, optional
        Address of a ``dask.distributed`` scheduler (e.g. ``tcp://host:8786``);
        the jobs go there instead.

    Raises
    ------
    InputError
        If the scheduler cannot be reached.
    """
    jobs = list(jobs)
    if scheduler:
        yield from _on_dask(jobs, scheduler)
    elif processes > 1:
        yield from _in_processes(jobs, processes)
    else:
        yield from map(_run, jobs)


def _single_thread() -> None:
    """Worker start-up: one compiled-solver thread per process, so N processes use N cores."""
    from mosaic2d.engine.lp_active import set_threads

    set_threads(1)


def _in_processes(jobs: list[Job], processes: int) -> Iterator[dict]:
    # spawn, not fork: the parent may hold threads (numba's, tqdm's) that a fork would copy mid-state
    pool = ProcessPoolExecutor(max_workers=min(processes, len(jobs)) or 1, mp_context=get_context("spawn"),
                               initializer=_single_thread)
    try:
        futures = {pool.submit(_pool_run, job): job for job in jobs}
        for future in as_completed(futures):
            exc = future.exception()
            yield crashed(futures[future], exc) if exc else future.result()
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def _on_dask(jobs: list[Job], address: str) -> Iterator[dict]:
    try:
        from dask.distributed import Client
        from dask.distributed import as_completed as dask_completed
    except ImportError:  # pragma: no cover
        raise InputError("needs dask.distributed (pip install 'dask[distributed]')", "--scheduler") from None
    try:
        client = Client(address, timeout=DASK_TIMEOUT)
    except (OSError, TimeoutError, ValueError) as exc:
        raise InputError(f"cannot reach the Dask scheduler ({exc})", address) from None
    try:
        futures = {client.submit(_run, job, pure=False): job for job in jobs}
        for future in dask_completed(list(futures)):
            exc = future.exception()
            yield crashed(futures[future], exc) if exc else future.result()
    finally:
        client.close()


def _main() -> None:
    """The process of :func:`execute_in_process`: a pickled job on stdin, its pickled result on stdout."""
    if "--single-thread" in sys.argv[1:]:
        _single_thread()
    job = pickle.load(sys.stdin.buffer)
    result, sys.stdout = sys.stdout.buffer, sys.stderr  # anything the method prints goes to stderr
    result.write(pickle.dumps(execute(job)))
    result.flush()


if __name__ == "__main__":
    _main()
