"""Loaders for the MovingAI 3D voxel benchmarks (Warframe maps, Brewer & Sturtevant 2018).

``.3dmap``: a first line ``voxel X Y Z``, then one ``x y z`` line per *blocked* voxel;
every other voxel is free. ``.3dscen``: ``version 1``, the map's name, then one problem
per line, ``sx sy sz gx gy gz optimal_length ratio``. The optimal length is for
26-connected moves costing 1, sqrt 2 and sqrt 3 [voxels], a move being allowed only when
every voxel of its bounding box is free (what ``grid_astar(..., connectivity=26)`` does);
``ratio`` is the optimal length over the 3D octile distance.

Voxels are indexed ``[x, y, z]`` as in the files, so a map loads as a bool array of shape
``(X, Y, Z)``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from uavplan.errors import InvalidInputError, MapFormatError
from uavplan.validation import read_text_file
from uavplan.world.voxel_map import check_voxel_count


@dataclass(frozen=True)
class VoxelScenario:
    """One problem of a ``.3dscen`` file (voxels ``(x, y, z)``; length in voxels)."""

    map_name: str
    start: tuple[int, int, int]
    goal: tuple[int, int, int]
    optimal_length: float
    ratio: float


def _fields(path: str, lines: list[str], first: int, count: int, kind: str) -> list[tuple[int, list[str]]]:
    """The non-blank lines from ``first`` on, split, each checked to have ``count`` fields."""
    out = []
    for n, line in enumerate(lines[first:], start=first + 1):
        parts = line.split()
        if not parts:
            continue
        if len(parts) != count:
            raise MapFormatError(f"line {n} has {len(parts)} fields, expected {count} ({kind})", path, f"line {n}")
        out.append((n, parts))
    return out


def load_3dmap(path: str | Path) -> np.ndarray:
    """Read a ``.3dmap`` file: a bool array of shape ``(X, Y, Z)``, True where blocked.

    Raises
    ------
    MapFormatError
        A missing or bad ``voxel X Y Z`` header, a line that is not three integers, or a
        voxel outside the map (the message names the file and the line).

    Examples
    --------
    >>> import tempfile
    >>> f = Path(tempfile.mkdtemp()) / "tiny.3dmap"
    >>> _ = f.write_text("voxel 3 2 2\\n1 0 1\\n2 1 0\\n")
    >>> blocked = load_3dmap(f)
    >>> blocked.shape, int(blocked.sum()), bool(blocked[1, 0, 1])
    ((3, 2, 2), 2, True)
    """
    path = str(path)
    lines = read_text_file(path, "map file").splitlines()
    header = lines[0].split() if lines else []
    if len(header) != 4 or header[0].lower() != "voxel":
        raise MapFormatError("first line must be 'voxel X Y Z'", path, "voxel")
    try:
        shape = tuple(int(v) for v in header[1:])
    except ValueError:
        raise MapFormatError(f"non-integer map size in {lines[0]!r}", path, "voxel") from None
    if min(shape) <= 0:
        raise MapFormatError(f"map size {shape} must be positive", path, "voxel")
    try:
        check_voxel_count(shape)
    except InvalidInputError as exc:
        raise MapFormatError(str(exc), path, "voxel") from None
    rows = _fields(path, lines, 1, 3, "x y z")
    try:
        cells = np.array([parts for _n, parts in rows], dtype=np.int64).reshape(-1, 3)
    except ValueError:
        n = next(n for n, parts in rows if not all(p.lstrip("-").isdigit() for p in parts))
        raise MapFormatError(f"line {n} is not three integers", path, f"line {n}") from None
    outside = np.flatnonzero(((cells < 0) | (cells >= np.array(shape))).any(axis=1))
    if outside.size:
        n, parts = rows[outside[0]]
        raise MapFormatError(f"line {n}: voxel ({', '.join(parts)}) is outside the {shape} map", path, f"line {n}")
    blocked = np.zeros(shape, bool)
    blocked[cells[:, 0], cells[:, 1], cells[:, 2]] = True
    return blocked


def load_3dscen(path: str | Path) -> list[VoxelScenario]:
    """Read a ``.3dscen`` (version 1) file.

    Raises
    ------
    MapFormatError
        A missing ``version 1`` line or map name, or a problem line that is not six
        integers and two numbers (the message names the file and the line).

    Examples
    --------
    >>> import tempfile
    >>> f = Path(tempfile.mkdtemp()) / "tiny.3dscen"
    >>> _ = f.write_text("version 1\\ntiny.3dmap\\n0 0 0 2 1 1 2.732051 1.0\\n")
    >>> load_3dscen(f)[0].goal
    (2, 1, 1)
    """
    path = str(path)
    lines = read_text_file(path, "map file").splitlines()
    if not lines or lines[0].split()[:2] != ["version", "1"]:
        raise MapFormatError("first line must be 'version 1'", path, "version")
    if len(lines) < 2 or not lines[1].strip():
        raise MapFormatError("second line must name the map", path, "map name")
    map_name = lines[1].strip()
    out = []
    for n, parts in _fields(path, lines, 2, 8, "sx sy sz gx gy gz optimal_length ratio"):
        try:
            sx, sy, sz, gx, gy, gz = (int(p) for p in parts[:6])
            length, ratio = float(parts[6]), float(parts[7])
        except ValueError:
            raise MapFormatError(f"line {n} has a non-numeric field", path, f"line {n}") from None
        out.append(VoxelScenario(map_name, (sx, sy, sz), (gx, gy, gz), length, ratio))
    return out
