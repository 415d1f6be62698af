"""The import layers of pyproject.toml's import-linter contracts hold.

mosaic2d imports no other package of ours, surface and baselines import only
mosaic2d, cli may import all, and no package has an import cycle among its
modules and subpackages.
"""

from pathlib import Path

from importlinter.cli import lint_imports

ROOT = Path(__file__).resolve().parents[1]


def test_the_import_contracts_are_kept(monkeypatch):
    monkeypatch.chdir(ROOT)
    assert lint_imports(config_filename=str(ROOT / "pyproject.toml"), no_cache=True, no_logo=True) == 0, \
        "an import crosses the package layers or closes a cycle (run lint-imports for the details)"
