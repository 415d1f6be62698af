"""Ctrl-C that ends a run within a second, even inside compiled code.

Python turns SIGINT into ``KeyboardInterrupt`` only when the main thread
next runs bytecode, which a long compiled loop (numba, Qhull, GEOS) can
delay by minutes. :func:`watched` therefore also hands every signal to a
small watcher process through :func:`signal.set_wakeup_fd` (the byte is
written by the C-level handler, without waiting for the interpreter); if the
command has not ended ``grace`` seconds after a SIGINT, the watcher says so
and terminates it (SIGTERM, then SIGKILL a grace later if that did not end
it). Outputs are written only after the computation, each atomically, so an
interrupted run leaves no file.
"""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys

#: The watcher: reads signal numbers from its pipe until the command closes it (ends) or a SIGINT comes, then
#: gives the command ``grace`` seconds to end by itself before terminating it (SIGTERM, then SIGKILL if it is
#: still there ``grace`` seconds later).
_WATCHER = r"""
import os, select, signal, sys, time
fd, parent, grace = int(sys.argv[1]), int(sys.argv[2]), float(sys.argv[3])

def ended(seconds):
    # whether the command closes the pipe (ends) within ``seconds``
    end = time.monotonic() + seconds
    while (left := end - time.monotonic()) > 0:
        if select.select([fd], [], [], left)[0] and not os.read(fd, 64):
            return True
    return False

while True:
    data = os.read(fd, 64)
    if not data:
        sys.exit(0)
    if signal.SIGINT in data:
        break
if ended(grace):
    sys.exit(0)
try:
    os.kill(parent, signal.SIGTERM)
    os.set_blocking(2, False)  # a full stderr pipe must not hold up the kill, nor keep the watcher alive
    os.write(2, b"mosaicist: interrupted\n")
except OSError:
    pass
if not ended(grace):  # a command that outlives SIGTERM (a handler that hangs, or ignores it) is killed
    os.kill(parent, signal.SIGKILL)
"""

GRACE_SECONDS = 1.0


@contextlib.contextmanager
def watched(grace: float = GRACE_SECONDS):
    """Run the body with a watcher that ends the process ``grace`` s after an unanswered Ctrl-C.

    After a Ctrl-C the pipe stays open until the process is gone, so the
    watcher also ends a process whose shutdown hangs (a thread or an exit
    handler still in compiled code).
    """
    read, write = os.pipe()
    os.set_blocking(write, False)
    watcher = subprocess.Popen([sys.executable, "-S", "-c", _WATCHER, str(read), str(os.getpid()), str(grace)],
                               pass_fds=(read,), stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                               start_new_session=True)
    os.close(read)
    previous = signal.set_wakeup_fd(write, warn_on_full_buffer=False)
    interrupted = False
    try:
        yield
    except KeyboardInterrupt:
        interrupted = True
        raise
    finally:
        signal.set_wakeup_fd(previous)
        if not interrupted:  # after a Ctrl-C the pipe stays open until the process is gone
            os.close(write)
            watcher.wait()
