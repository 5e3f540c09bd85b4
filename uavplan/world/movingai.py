"""Loaders for the MovingAI benchmark formats (movingai.com/benchmarks/formats.html).

``.map`` (2D octile grids) and ``.scen`` (version 1) scenario files. (0, 0) is the
top-left cell, x the column and y the row, so a MovingAI point ``(x, y)`` is the cell
``(row=y, column=x)`` here.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from uavplan.errors import MapFormatError
from uavplan.validation import read_text_file
from uavplan.world.occupancy_grid import OccupancyGrid

PASSABLE = set(".GS")
BLOCKED = set("@OTW")


@dataclass(frozen=True)
class Scenario:
    """One problem of a ``.scen`` file: start and goal as ``(row, column)`` cells."""

    bucket: int
    map_name: str
    width: int
    height: int
    start: tuple[int, int]
    goal: tuple[int, int]
    optimal_length: float


def load_map(path: str | Path) -> OccupancyGrid:
    """Read a MovingAI ``.map`` file into an :class:`OccupancyGrid` (cell size 1).

    ``.``, ``G`` and ``S`` are passable; ``@``, ``O``, ``T`` and ``W`` are blocked
    (water is "not passable from terrain", so for a drone planner it is blocked).
    """
    path = str(path)
    lines = read_text_file(path, "map file").splitlines()
    header: dict[str, str] = {}
    i = 0
    while i < len(lines) and lines[i].strip() != "map":
        key, _, value = lines[i].partition(" ")
        header[key.strip()] = value.strip()
        i += 1
    if i == len(lines):
        raise MapFormatError("no 'map' line before the grid", path, "map")
    try:
        height, width = int(header["height"]), int(header["width"])
    except (KeyError, ValueError):
        raise MapFormatError("missing or non-integer 'height'/'width' header", path, "height/width") from None
    rows = lines[i + 1 : i + 1 + height]
    if len(rows) != height:
        raise MapFormatError(f"expected {height} rows, found {len(rows)}", path, "map")
    for r, row in enumerate(rows):
        if len(row) < width:
            raise MapFormatError(f"row {r} has {len(row)} characters, expected {width}", path, "map")
        unknown = set(row[:width]) - PASSABLE - BLOCKED
        if unknown:
            raise MapFormatError(f"row {r} has unknown terrain {sorted(unknown)}", path, "map")
    blocked = np.array([[ch in BLOCKED for ch in row[:width]] for row in rows], dtype=bool)
    return OccupancyGrid(blocked, 1.0)


def load_scen(path: str | Path) -> list[Scenario]:
    """Read a MovingAI ``.scen`` (version 1) file."""
    path = str(path)
    lines = read_text_file(path, "map file").splitlines()
    if not lines or not lines[0].lower().startswith("version"):
        raise MapFormatError("first line must be 'version 1'", path, "version")
    out = []
    for n, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        parts = line.split("\t") if "\t" in line else line.split()
        if len(parts) != 9:
            raise MapFormatError(f"line {n} has {len(parts)} fields, expected 9", path, f"line {n}")
        try:
            b, w, h, sx, sy, gx, gy = (int(parts[k]) for k in (0, 2, 3, 4, 5, 6, 7))
            opt = float(parts[8])
        except ValueError:
            raise MapFormatError(f"line {n} has a non-numeric field", path, f"line {n}") from None
        out.append(Scenario(b, parts[1], w, h, (sy, sx), (gy, gx), opt))
    return out
