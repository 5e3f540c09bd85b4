"""The code in docs/ runs as written (all but the real-drone and live-widget examples)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

DOCS = Path(__file__).resolve().parents[2] / "docs"
#: examples that need real drones or a live JupyterLab widget backend
NOT_HERE = ("allow_network", "%matplotlib", "FlightRecorder(")
BLOCKS = [(page.name, i, block) for page in sorted(DOCS.glob("*.md"))
          for i, block in enumerate(re.findall(r"```python\n(.*?)```", page.read_text(), re.S))
          if not any(word in block for word in NOT_HERE)]


def test_the_docs_have_examples():
    assert len(BLOCKS) >= 8


@pytest.mark.udp
@pytest.mark.parametrize(("page", "index", "block"), BLOCKS, ids=[f"{p}-{i}" for p, i, _ in BLOCKS])
def test_a_docs_example_runs(page, index, block, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    exec(compile(block, f"docs/{page} example {index}", "exec"), {"__name__": "docs"})
