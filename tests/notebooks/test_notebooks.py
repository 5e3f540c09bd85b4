"""Every notebook executes top to bottom, headless, and its closing assertions hold."""

from __future__ import annotations

from pathlib import Path

import pytest

from uavplan.notebook_runner import execute

NOTEBOOKS = sorted((Path(__file__).resolve().parents[2] / "notebooks").glob("[0-9][0-9]_*.py"))
#: executed, with its closing assertions, by ``uavplan reproduce --only 09_experiments`` in
#: tests/notebooks/test_reproduce.py (running it twice would add 45 s to the suite)
BY_REPRODUCE = {"09_experiments"}


@pytest.mark.notebook
@pytest.mark.parametrize("path", [p for p in NOTEBOOKS if p.stem not in BY_REPRODUCE],
                         ids=[p.stem for p in NOTEBOOKS if p.stem not in BY_REPRODUCE])
def test_notebook_executes(path, tmp_path, shared):
    nb = execute(path, figures_dir=tmp_path / "figures", env={"UAVPLAN_FAST": "1"})
    assert any(c.cell_type == "code" for c in nb.cells)
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", []) if o.output_type == "error"]
    assert not errors


def test_there_are_notebooks():
    assert len(NOTEBOOKS) >= 2
    assert BY_REPRODUCE <= {p.stem for p in NOTEBOOKS}
