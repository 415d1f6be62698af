"""The report in headless Chromium with no network: every picture loads (skipped where Chromium is absent)."""

from __future__ import annotations

import pytest

from tools.check_report_in_browser import chromium, loaded_pictures, screenshot

BROWSER = chromium()
pytestmark = pytest.mark.skipif(BROWSER is None, reason="no Chromium (Debian: apt-get install chromium)")


def test_report_opens_offline_with_every_picture(tiny_report, tmp_path):
    loaded, total = loaded_pictures(tiny_report / "report.html", BROWSER)
    assert total == 10 and loaded == total  # 7 thumbnails, 3 plots


def test_screenshot_shows_the_report(tiny_report, tmp_path):
    import cv2

    shot = cv2.imread(str(screenshot(tiny_report / "report.html", tmp_path / "shot.png", BROWSER, (1280, 900))))
    assert shot.shape[:2] == (900, 1280)
    assert (shot.std(axis=2) > 40).mean() > 0.001  # coloured thumbnails, not a blank or error page
