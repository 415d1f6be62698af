"""Open a report in headless Chromium with the network cut off: every picture must still load.

A developer script: ``python tools/check_report_in_browser.py OUT/report.html shot.png`` writes a
screenshot (the README's) and prints how many of the page's pictures
loaded. Chromium is sent through a proxy that does not exist, so anything
the page fetched from the network would fail; the page is opened from a
copy with a small script appended that counts the pictures decoded.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

#: Chromium executables tried, in order (Debian's package installs ``chromium``).
NAMES = ("chromium", "chromium-browser", "google-chrome")
_OFFLINE = ["--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars", "--proxy-server=127.0.0.1:9",
            "--proxy-bypass-list=<-loopback>", "--virtual-time-budget=10000"]
_COUNT = ("<script>window.addEventListener('load',()=>{const i=[...document.images];"
          "document.body.insertAdjacentHTML('beforeend','<p id=\"loaded\">'+i.filter(x=>x.complete&&x.naturalWidth>0)"
          ".length+' of '+i.length+' pictures</p>')});</script>")


def chromium() -> str | None:
    """Path of a Chromium executable, or None."""
    return next((p for p in map(shutil.which, NAMES) if p), None)


def loaded_pictures(page: Path, browser: str) -> tuple[int, int]:
    """``(loaded, total)`` pictures of ``page`` in headless Chromium, offline."""
    with tempfile.TemporaryDirectory() as tmp:
        copy = Path(page).with_name(f".loaded-{Path(tmp).name}.html")  # beside the page: its relative links resolve
        try:
            copy.write_text(Path(page).read_text(encoding="utf-8").replace("</body>", _COUNT + "</body>"),
                            encoding="utf-8")
            dom = subprocess.run([browser, *_OFFLINE, f"--user-data-dir={tmp}", "--dump-dom", copy.resolve().as_uri()],
                                 capture_output=True, text=True, timeout=120, check=True).stdout
        finally:
            copy.unlink(missing_ok=True)
    found = re.search(r'id="loaded">(\d+) of (\d+) pictures', dom)
    if not found:
        raise RuntimeError("the page did not finish loading in Chromium")
    return int(found[1]), int(found[2])


def screenshot(page: Path, png: Path, browser: str, size: tuple[int, int] = (1280, 1000)) -> Path:
    """A PNG of ``page`` as headless Chromium draws it, offline."""
    with tempfile.TemporaryDirectory() as tmp:
        subprocess.run([browser, *_OFFLINE, f"--user-data-dir={tmp}", f"--window-size={size[0]},{size[1]}",
                        f"--screenshot={Path(png).resolve()}", Path(page).resolve().as_uri()],
                       capture_output=True, timeout=120, check=True)
    return Path(png)


def main(argv: list[str] | None = None) -> int:
    page, png = (argv if argv is not None else sys.argv[1:])[:2]
    browser = chromium()
    if browser is None:
        print("no Chromium found (Debian: apt-get install chromium)", file=sys.stderr)
        return 2
    loaded, total = loaded_pictures(Path(page), browser)
    screenshot(Path(page), Path(png), browser)
    print(f"{page}: {loaded} of {total} pictures loaded offline; screenshot {png}")
    return 0 if loaded == total else 1


if __name__ == "__main__":
    sys.exit(main())
