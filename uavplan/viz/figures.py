"""Saving figures where the main job collects them.

Notebooks call :func:`save_figure`; when the environment variable ``UAVPLAN_FIGURES``
names a folder (``uavplan reproduce`` sets it), the figure is written there as PNG,
otherwise nothing is written and the notebook only shows it.
"""

from __future__ import annotations

import os
from pathlib import Path


def figures_dir() -> Path | None:
    """The folder figures go to, or None when figures are only shown."""
    d = os.environ.get("UAVPLAN_FIGURES")
    return Path(d) if d else None


def save_figure(fig, name: str, dpi: int = 120) -> Path | None:
    """Write a matplotlib figure as ``<UAVPLAN_FIGURES>/<name>.png``; returns the path or None."""
    d = figures_dir()
    if d is None:
        return None
    d.mkdir(parents=True, exist_ok=True)
    out = d / f"{name}.png"
    fig.savefig(out, dpi=dpi, bbox_inches="tight")
    return out
