"""The notebooks teach with the public API only, and every subpackage says what that API is.

Public means: a name listed in ``__all__`` of a subpackage (``uavplan.fleet``, ``uavplan.fleet.spacetime``,
...) or of a top-level module (``uavplan.data``, ``uavplan.constraints``, ``uavplan.experiments``, ...).
"""

from __future__ import annotations

import ast
import importlib
import pkgutil
from pathlib import Path

import pytest

import uavplan

ROOT = Path(__file__).resolve().parents[2]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.py"))
PACKAGES = sorted(m.name for m in pkgutil.walk_packages(uavplan.__path__, "uavplan.") if m.ispkg)
TOP_MODULES = ("uavplan.constraints", "uavplan.data", "uavplan.errors", "uavplan.experiments", "uavplan.reproduce")


def _public(module: str) -> set[str] | None:
    """``__all__`` of a public module, or ``None`` for a module that is not public."""
    if module not in PACKAGES and module not in TOP_MODULES:
        return None
    return set(getattr(importlib.import_module(module), "__all__", ()))


def _uavplan_imports(path: Path):
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.split(".")[0] == "uavplan":
            yield node.lineno, node.module, [a.name for a in node.names]
        elif isinstance(node, ast.Import):
            for a in node.names:
                if a.name.split(".")[0] == "uavplan":
                    yield node.lineno, a.name, None


@pytest.mark.parametrize("notebook", NOTEBOOKS, ids=lambda p: p.stem)
def test_notebooks_import_only_the_public_api(notebook):
    problems = []
    for line, module, names in _uavplan_imports(notebook):
        public = _public(module)
        if public is None:
            problems.append(f"line {line}: {module} is not a public module")
        elif names is not None:
            problems += [f"line {line}: {module}.{n} is not in its __all__" for n in names if n not in public]
    assert not problems, f"{notebook.name}:\n" + "\n".join(problems)


def test_the_check_catches_a_private_import(tmp_path):
    fake = tmp_path / "99_fake.py"
    fake.write_text("from uavplan.fleet.sequential import plan_sequential\nfrom uavplan.fleet import plan_fleet\n")
    found = [(m, _public(m)) for _, m, _ in _uavplan_imports(fake)]
    assert found[0][1] is None and found[1][1] is not None and "plan_fleet" in found[1][1]


@pytest.mark.parametrize("package", PACKAGES)
def test_every_subpackage_lists_its_public_names(package):
    module = importlib.import_module(package)
    names = getattr(module, "__all__", None)
    assert names, f"{package} has no __all__"
    doc = module.__doc__ or ""
    missing = [n for n in names if n not in doc]
    assert not missing, f"{package}'s docstring does not name {missing}"
    for n in names:
        assert getattr(module, n, None) is not None, f"{package}.{n} is listed but missing"
