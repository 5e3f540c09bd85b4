"""The package's layers import only downwards: import-linter reads every import, lazy ones included.

The layers, bottom to top, are declared once in ``pyproject.toml`` (``[tool.importlinter]``);
these tests run the real checker on the package, and on a copy with one planted upward import
to show that the check can fail.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _lint(root: Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": str(root)}
    code = "import sys; from importlinter.cli import lint_imports_command; sys.exit(lint_imports_command())"
    return subprocess.run([sys.executable, "-c", code], cwd=root, env=env, capture_output=True, text=True,
                          timeout=120)


def test_every_layer_imports_only_downwards():
    r = _lint(ROOT)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "1 kept, 0 broken" in r.stdout


def test_a_lazy_upward_import_breaks_the_contract(tmp_path):
    copy = tmp_path / "tree"
    copy.mkdir()
    shutil.copytree(ROOT / "uavplan", copy / "uavplan", ignore=shutil.ignore_patterns("__pycache__", "_data"))
    shutil.copy(ROOT / "pyproject.toml", copy / "pyproject.toml")
    planted = copy / "uavplan" / "mission" / "translate.py"
    planted.write_text(planted.read_text() + "\n\ndef _fly():\n    from uavplan.tello import Tello  # noqa: F401\n")
    r = _lint(copy)
    assert r.returncode != 0
    assert "uavplan.mission is not allowed to import uavplan.tello" in r.stdout
