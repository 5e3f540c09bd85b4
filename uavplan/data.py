"""Where data lives: the package's own files, and the shared benchmark folder.

* :func:`path` finds the project's data (``data/environments/…``, sample flights), in a
  source checkout or an installed wheel.
* :func:`shared_path` finds the shared reference data (the thesis's rooms, the published
  benchmarks), which never lives in the repository. One setting says where it is: the
  environment variable ``UAVPLAN_SHARED``, defaulting to ``../shared`` beside the
  repository root.
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["REPO_ROOT", "data_dir", "path", "shared_dir", "shared_path"]

_PACKAGE = Path(__file__).resolve().parent
REPO_ROOT = _PACKAGE.parent


def data_dir() -> Path:
    """The folder of the project's data files."""
    for candidate in (_PACKAGE / "_data", REPO_ROOT / "data"):
        if candidate.is_dir():
            return candidate
    raise FileNotFoundError("uavplan's data folder was not found (neither uavplan/_data nor data/)")


def path(*parts: str) -> Path:
    """Path of a project data file, e.g. ``path("environments", "thesis-1.json")``."""
    p = data_dir().joinpath(*parts)
    if not p.exists():
        raise FileNotFoundError(f"no data file {'/'.join(parts)} in {data_dir()}")
    return p


def shared_dir() -> Path:
    """The shared folder: ``$UAVPLAN_SHARED``, or ``../shared`` beside the repository."""
    env = os.environ.get("UAVPLAN_SHARED")
    return Path(env) if env else REPO_ROOT.parent / "shared"


def shared_path(*parts: str) -> Path:
    """Path inside the shared folder; raises FileNotFoundError saying which setting to fix."""
    p = shared_dir().joinpath(*parts)
    if not p.exists():
        raise FileNotFoundError(
            f"shared data {'/'.join(parts)} not found under {shared_dir()} "
            "(set UAVPLAN_SHARED to the folder that holds benchmarks/ and data/)"
        )
    return p
