"""``mosaicist compare SUITE``: a suite's runs, cached, then the report (:mod:`cli.comparison`).

Every (run, seed) job not already finished in ``OUT/runs`` runs here, in
``--jobs`` local processes or on the Dask cluster at ``--scheduler``; then
every layout is checked and every figure recomputed from the files, and the
report is written: ``report.html``, ``report.md``, ``results.csv``,
``results.json`` and ``plots/``. Exit code 0 when every job succeeded and
passed its checks, 1 when any failed (the report shows which, and why).
"""

from __future__ import annotations

import sys
import time
from fnmatch import fnmatchcase
from pathlib import Path

from cli.comparison.execute import Job, run_jobs
from cli.comparison.figures import Summary, outcome
from cli.comparison.plots import draw
from cli.comparison.report import ours, status, write_report
from cli.comparison.store import Store, code_version, config_digest, job_key
from cli.comparison.suite import check_inputs, load_suite, shipped_suites
from mosaic2d.errors import InputError
from mosaic2d.io.files import check_writable

from .common import positive_int, say


def add_args(p):
    p.add_argument("suite", help=f"a shipped suite ({', '.join(shipped_suites())}) or a suite .toml file")
    p.add_argument("-o", "--out", help="report folder (default compare-SUITE); finished runs in it are reused")
    p.add_argument("--jobs", type=positive_int, default=1, help="local worker processes (default %(default)s)")
    p.add_argument("--scheduler", help="address of a Dask distributed scheduler to run the jobs on, "
                                       "e.g. tcp://host:8786 (instead of --jobs)")
    p.add_argument("--seeds", type=positive_int, help="run every run with seeds 1..K instead of the suite's")
    p.add_argument("--force", action="store_true", help="rerun every job, even those finished before")
    p.add_argument("--reuse", action="store_true",
                   help="reuse a finished job of the same configuration made by other code (the report counts them) "
                        "instead of rerunning it: to rebuild a report, or add a run, after a code change")
    p.add_argument("--rerun", metavar="RUNS",
                   help="with --reuse: comma-separated run ids (shell patterns, e.g. 'fig11-*') that today's code "
                        "runs instead of reusing them")
    p.add_argument("--data", help="folder {data} stands for in the suite (default the suite's, ../shared/data)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def _command(args) -> str:
    """The command that makes this report (where the jobs ran does not change their results)."""
    return " ".join(["mosaicist compare", args.suite] + ([f"--seeds {args.seeds}"] if args.seeds else [])
                    + (["--reuse"] if args.reuse else []) + ([f"--rerun '{args.rerun}'"] if args.rerun else []))


def _size(job: Job) -> int:
    """How big a job is, to start the big ones first: its tile count, else its picture's pixels."""
    w, h = job.config["inputs"].get("size", (0, 0))
    return job.config["n"] or w * h


def _reruns(suite, patterns: str | None) -> set[str]:
    """Ids of the runs ``--rerun``'s comma-separated shell patterns name; a pattern naming none is an error."""
    if not patterns:
        return set()
    ids = [run.id for run in suite.runs]
    named = set()
    for pattern in filter(None, (p.strip() for p in patterns.split(","))):
        hits = {i for i in ids if fnmatchcase(i, pattern)}
        if not hits:
            raise InputError(f"names no run of suite {suite.name} (its runs: {', '.join(ids)})", f"--rerun {pattern}")
        named |= hits
    return named


def _reused(suite, keys: dict, store: Store, rerun: set[str] = frozenset()) -> dict:
    """``{(run, seed): key}`` of the jobs not finished by today's code that other code finished (``--reuse``).

    Runs named in ``rerun`` are not reused: today's code runs them.
    """
    found = store.finished_by_config()
    reused = {}
    for run in suite.runs:
        if run.id in rerun:
            continue
        for seed in run.seeds:
            other = found.get(config_digest(run.config(seed)))
            if not store.finished(keys[run.id, seed]) and other is not None:
                reused[run.id, seed] = other
    return reused


def run(args) -> int:
    if args.scheduler and args.jobs != 1:
        raise InputError("give --jobs or --scheduler, not both", "--jobs")
    suite = load_suite(args.suite, data=args.data, seeds=args.seeds)
    check_inputs(suite)
    out = Path(args.out or f"compare-{suite.name}")
    if out.exists() and not out.is_dir():
        raise InputError("is a file, expected a folder", str(out))
    out.mkdir(parents=True, exist_ok=True)
    check_writable(out / "report.html")
    store, version = Store(out), code_version()
    if args.reuse and args.force:
        raise InputError("give --reuse or --force, not both", "--reuse")
    if args.rerun and not args.reuse:
        raise InputError("narrows --reuse: give it with --reuse (without, every run is rerun anyway)", "--rerun")
    keys = {(run.id, seed): job_key(run.config(seed), version) for run in suite.runs for seed in run.seeds}
    reused = _reused(suite, keys, store, _reruns(suite, args.rerun)) if args.reuse else {}
    keys.update(reused)
    jobs = {keys[run.id, seed]: Job(keys[run.id, seed], run.config(seed)) for run in suite.runs for seed in run.seeds}
    names = {key: f"{run_id} seed {seed}" for (run_id, seed), key in reversed(keys.items())}  # a shared job: first run
    todo = [job for key, job in jobs.items() if args.force or not store.finished(key)]
    todo.sort(key=_size, reverse=True)  # largest first, so no long job starts last
    say(f"{suite.name}: {len(suite.runs)} runs, {len(jobs)} jobs, {len(jobs) - len(todo)} already done, "
        f"{len(todo)} to run")
    from tqdm import tqdm

    t0 = time.perf_counter()
    with tqdm(total=len(jobs), initial=len(jobs) - len(todo), desc="runs", unit="run", file=sys.stderr,
              disable=args.quiet, dynamic_ncols=True) as bar:
        for result in run_jobs(todo, processes=args.jobs, scheduler=args.scheduler):
            store.save(result)
            bar.set_postfix_str(f"{names[result['key']]}: {result['status']}")
            bar.update()
    summaries = {run.id: Summary(run, tuple(outcome(run, seed, keys[run.id, seed], store) for seed in run.seeds))
                 for run in suite.runs}
    plots = [draw(plot, summaries, out / "plots") for plot in suite.plots]
    carried = {o.carried for s in summaries.values() for o in s.good if o.carried}
    meta = {"version": version, "command": _command(args), **({"carried": sorted(carried)} if carried else {}),
            **({"reused": len(reused), "reused_runs": sorted({run_id for run_id, _ in reused})} if reused else {})}
    write_report(suite, summaries, plots, meta, out)
    for s in summaries.values():
        paper = "" if s.run.paper is None else f" (paper {s.run.paper.value:g})"
        say(f"  {s.run.id}: {ours(s)}{paper} {status(s)}")
    say(f"{len(todo)} jobs run in {time.perf_counter() - t0:.0f} s; report: {out / 'report.html'}")
    return 1 if any(s.failed for s in summaries.values()) else 0
