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


def test_ctrl_c_stops_a_100000_tile_run_within_2_s(tmp_path):
    out = tmp_path / "big.json"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen([sys.executable, "-m", "cli.main", "pack", "--domain", "rect:2x2", "--n", "100000",
                             "--json", str(out), "--quiet"], stderr=subprocess.PIPE, stdout=subprocess.PIPE, env=env)
    try:
        line = _line(proc.stderr, 120)
        assert line.startswith("mosaicist: warning: 100000 tiles: roughly"), line  # the cost, said up front
        time.sleep(3)  # into the placement of the 100,000 tiles
        assert proc.poll() is None
        t0 = time.monotonic()
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=30)
        stopped = time.monotonic() - t0
    finally:
        proc.kill()
        proc.wait()
    assert stopped < 2.0
    assert proc.returncode in (130, -signal.SIGTERM)
    assert "mosaicist: interrupted" in proc.stderr.read().decode()
    assert list(tmp_path.iterdir()) == []


def test_a_command_that_ignores_sigterm_is_killed_a_grace_later():
    """After Ctrl-C, the watcher's SIGTERM is ignored and the command sleeps on: SIGKILL ends it, within 2 graces."""
    script = ("import signal, time\n"
              "from cli.interrupt import watched\n"
              "with watched(grace=0.5):\n"
              "    signal.signal(signal.SIGTERM, signal.SIG_IGN)\n"
              "    signal.signal(signal.SIGINT, lambda *_: None)  # Ctrl-C raises nothing: the command hangs\n"
              "    print('ready', flush=True)\n"
              "    time.sleep(60)\n")
    proc = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            env={**os.environ, "PYTHONPATH": str(ROOT)})
    try:
        assert _line(proc.stdout, 60) == "ready\n"
        t0 = time.monotonic()
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=30)
        stopped = time.monotonic() - t0
    finally:
        proc.kill()
        proc.wait()
    assert proc.returncode == -signal.SIGKILL
    assert 0.9 < stopped < 3.0
    assert "mosaicist: interrupted" in proc.stderr.read().decode()


def test_a_shutdown_that_hangs_after_ctrl_c_is_ended_too():
    """Ctrl-C is answered (KeyboardInterrupt), but the exit then hangs in a thread: the watcher ends the process."""
    script = ("import threading, time\n"
              "from cli.interrupt import watched\n"
              "threading.Thread(target=time.sleep, args=(60,)).start()  # joined at exit: a hanging shutdown\n"
              "with watched(grace=0.5):\n"
              "    print('ready', flush=True)\n"
              "    time.sleep(60)\n")
    proc = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            env={**os.environ, "PYTHONPATH": str(ROOT)})
    try:
        assert _line(proc.stdout, 60) == "ready\n"
        t0 = time.monotonic()
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=30)
        stopped = time.monotonic() - t0
    finally:
        proc.kill()
        proc.wait()
    assert proc.returncode == -signal.SIGTERM
    assert stopped < 3.0
