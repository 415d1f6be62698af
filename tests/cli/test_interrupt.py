"""Ctrl-C during a long run: the command ends within 2 s and leaves no output (cli/interrupt.py)."""

from __future__ import annotations

import os
import select
import signal
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _line(stream, timeout: float) -> str:
    """The next line of ``stream`` within ``timeout`` seconds ("" if none came)."""
    if not select.select([stream], [], [], timeout)[0]:
        return ""
    return stream.readline().decode()


#: A job started in the background of a shell inherits SIGINT ignored, and so would the commands these tests
#: start (a test run in the background then fails): this prefix gives a command Ctrl-C's default action, as at a
#: terminal, before it runs (an exec, so no Python code runs in a forked child of this threaded process).
_AT_A_TERMINAL = [sys.executable, "-c", "import os, signal, sys; signal.signal(signal.SIGINT, signal.SIG_DFL); "
                  "os.execv(sys.argv[1], sys.argv[1:])"]


def _ctrl_c(argv: list[str], ready, stream: str = "stderr") -> tuple[int, float, str]:
    """Start ``argv``, hand the first line of its ``stream`` to ``ready`` (which checks it, then waits), Ctrl-C it.

    Returns its exit code, the seconds from the Ctrl-C to its end (it is
    killed after 30), and the rest of its stderr.
    """
    proc = subprocess.Popen([*_AT_A_TERMINAL, *argv], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            env={**os.environ, "PYTHONPATH": str(ROOT)})
    try:
        ready(_line(getattr(proc, stream), 120))
        assert proc.poll() is None
        t0 = time.monotonic()
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=30)
        stopped = time.monotonic() - t0
    finally:
        proc.kill()
        proc.wait()
    return proc.returncode, stopped, proc.stderr.read().decode()


def test_ctrl_c_stops_a_100000_tile_run_within_2_s(tmp_path):
    def ready(line):
        assert line.startswith("mosaicist: warning: 100000 tiles: roughly"), line  # the cost, said up front
        time.sleep(3)  # into the placement of the 100,000 tiles

    code, stopped, err = _ctrl_c([sys.executable, "-m", "cli.main", "pack", "--domain", "rect:2x2", "--n", "100000",
                                  "--json", str(tmp_path / "big.json"), "--quiet"], ready)
    assert stopped < 2.0
    assert code in (130, -signal.SIGTERM)
    assert "mosaicist: interrupted" in err
    assert list(tmp_path.iterdir()) == []


def _interrupt_script(body: str) -> tuple[int, float, str]:
    """Run ``body`` (Python, after the imports it needs) until it prints ``ready``, then Ctrl-C it (:func:`_ctrl_c`)."""
    script = "import signal, threading, time\nfrom cli.interrupt import watched\n" + body
    return _ctrl_c([sys.executable, "-c", script], lambda line: _expect(line, "ready\n"), stream="stdout")


def _expect(line: str, expected: str) -> None:
    assert line == expected, line


def test_a_command_that_ignores_sigterm_is_killed_a_grace_later():
    """After Ctrl-C, the watcher's SIGTERM is ignored and the command sleeps on: SIGKILL ends it, within 2 graces."""
    code, stopped, err = _interrupt_script(
        "with watched(grace=0.5):\n"
        "    signal.signal(signal.SIGTERM, signal.SIG_IGN)\n"
        "    signal.signal(signal.SIGINT, lambda *_: None)  # Ctrl-C raises nothing: the command hangs\n"
        "    print('ready', flush=True)\n"
        "    time.sleep(60)\n")
    assert code == -signal.SIGKILL and 0.9 < stopped < 3.0
    assert "mosaicist: interrupted" in err


def test_a_shutdown_that_hangs_after_ctrl_c_is_ended_too():
    """Ctrl-C is answered (KeyboardInterrupt), but the exit then hangs in a thread: the watcher ends the process."""
    code, stopped, _ = _interrupt_script(
        "threading.Thread(target=time.sleep, args=(60,)).start()  # joined at exit: a hanging shutdown\n"
        "with watched(grace=0.5):\n"
        "    print('ready', flush=True)\n"
        "    time.sleep(60)\n")
    assert code == -signal.SIGTERM and stopped < 3.0
