"""The command line's progress bars (mosaic2d/progress.py): the elapsed time moves during a long step."""

from __future__ import annotations

import io
import time

from mosaic2d.progress import TqdmProgress


def test_a_long_step_is_redrawn_by_the_heartbeat():
    stream = io.StringIO()
    progress = TqdmProgress(stream=stream, heartbeat=0.1)
    progress.stage("initial placement")
    time.sleep(1.2)  # one step that runs long: nothing advances the bar
    drawn = stream.getvalue().count("initial placement")
    progress.close()
    assert drawn >= 5, stream.getvalue()
    assert "00:01" in stream.getvalue()  # the elapsed time moved on


def test_quiet_draws_nothing():
    stream = io.StringIO()
    progress = TqdmProgress(stream=stream, disable=True, heartbeat=0.1)
    progress.stage("initial placement", total=2)
    progress.advance(coverage=0.5)
    time.sleep(0.3)
    progress.close()
    assert stream.getvalue() == ""
