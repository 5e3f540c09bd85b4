"""What a user meets first: a light import, the command line, the data paths."""

from __future__ import annotations

import subprocess
import sys

import uavplan
from uavplan.cli import main

HEAVY = ("matplotlib", "vedo", "trimesh", "ipywidgets", "pandas", "vtk")

_BLOCKER = """
import sys, importlib.abc
HEAVY = {heavy!r}
class Block(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.split('.')[0] in HEAVY:
            raise ImportError('blocked for the test: ' + name)
sys.meta_path.insert(0, Block())
import uavplan, uavplan.search, uavplan.world, uavplan.data, uavplan.cli
{extra}
loaded = [m for m in sys.modules if m.split('.')[0] in HEAVY]
assert not loaded, loaded
print('ok')
"""


def _run_clean(extra: str = ""):
    code = _BLOCKER.format(heavy=HEAVY, extra=extra)
    return subprocess.run([sys.executable, "-W", "error", "-c", code], capture_output=True, text=True, timeout=120)


def test_import_is_light_and_warning_free():
    r = _run_clean()
    assert r.returncode == 0 and r.stdout.strip() == "ok", r.stderr


def test_core_modules_work_without_the_extras():
    extra = "\n".join([
        "import numpy as np",
        "from uavplan.search import astar",
        "from uavplan.world import GridGraph",
        "assert astar(GridGraph(np.zeros((4, 4), bool), 4), (0, 0), (3, 3), 'manhattan').cost == 6",
        "for sub in ('decompose', 'route', 'fleet', 'sdk', 'mission', 'tello', 'flight', 'telemetry', 'constraints'):",
        "    try:",
        "        __import__('uavplan.' + sub)",
        "    except ModuleNotFoundError as e:",
        "        assert e.name == 'uavplan.' + sub, e",
    ])
    r = _run_clean(extra)
    assert r.returncode == 0 and r.stdout.strip() == "ok", r.stderr


def test_version_and_help(capsys):
    assert main([]) == 0
    assert "usage: uavplan" in capsys.readouterr().out
    r = subprocess.run([sys.executable, "-m", "uavplan", "--version"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0 and r.stdout.strip() == f"uavplan {uavplan.__version__}"
    assert uavplan.__version__ != "0.0.0+unknown"


def test_shared_data_is_found_through_one_setting(shared, monkeypatch, tmp_path):
    from uavplan.data import shared_path

    assert shared_path("benchmarks", "README.md").is_file()
    monkeypatch.setenv("UAVPLAN_SHARED", str(tmp_path))
    try:
        shared_path("benchmarks", "README.md")
    except FileNotFoundError as err:
        assert "UAVPLAN_SHARED" in str(err)
    else:
        raise AssertionError("a missing shared folder must raise")
