"""Break one feature on purpose and see which test catches it (a hand-made mutation test).

Usage::

    python tools/try_breakage.py FILE OLD NEW [PYTEST_ARGS...]

replaces the first occurrence of the exact text OLD by NEW in FILE, inside a
throw-away copy of the committed tree (``git worktree``, so the working tree
is never touched), runs ``pytest -x -q PYTEST_ARGS`` there (default: the
whole suite) and prints ``caught by TEST`` or ``UNCAUGHT``. Exit code 0 when
caught, 1 when not, 2 when OLD is not in FILE.

Example::

    python tools/try_breakage.py mosaic2d/invariants.py "inter > tol" "inter > 1e9" tests/mosaic2d
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main(argv: list[str]) -> int:
    if len(argv) < 3:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    file, old, new, *pytest_args = argv
    with tempfile.TemporaryDirectory() as tmp:
        copy = Path(tmp) / "tree"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", "-q", str(copy), "HEAD"], check=True)
        try:
            target = copy / file
            text = target.read_text()
            if old not in text:
                print(f"{file}: text to break not found: {old!r}", file=sys.stderr)
                return 2
            target.write_text(text.replace(old, new, 1))
            env = {**os.environ, "PYTHONPATH": str(copy)}
            run = subprocess.run([sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", *pytest_args],
                                 cwd=copy, env=env, capture_output=True, text=True)
            failed = re.search(r"^FAILED (\S+)", run.stdout, re.M)
            summary = run.stdout.strip().splitlines()[-1] if run.stdout.strip() else run.stderr.strip()
            print(f"caught by {failed.group(1)}" if failed else f"UNCAUGHT ({summary})")
            return 0 if failed else 1
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(copy)], check=True)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
