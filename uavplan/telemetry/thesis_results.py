"""What the thesis reports of its experiments, read from its text (Reibán 2021, section IX).

Tables IV, VI and VIII give the start and goal voxels of the four drones of each room,
Tables V, VII and IX the route lengths. The execution times (Fig. 59, 63, 67) and the
RMSE per axis (Fig. 60, 64, 68) are bar charts: their values are printed only on the
figures, which the thesis's text does not carry, so they cannot be read here and no
number is made up for them (:data:`FIGURE_ONLY`).

>>> rows = parse_tables(TABLES_SAMPLE)
>>> rows[0]
{'environment': 1, 'route': 1, 'start': (0, 0, 0), 'goal': (5, 0, 0), 'length_m': 5.0}
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

from uavplan.errors import InvalidInputError

THESIS_TEXT = ("seed", "thesis-reiban-2021.txt")
#: environment -> (table of coordinates, table of lengths)
TABLES = {1: ("IV", "V"), 2: ("VI", "VII"), 3: ("VIII", "IX")}
#: what the thesis shows only in figures, by environment: (times, RMSE)
FIGURE_ONLY = {1: ("Fig. 59", "Fig. 60"), 2: ("Fig. 63", "Fig. 64"), 3: ("Fig. 67", "Fig. 68")}

_POINT = r"\((\d+),\s*(\d+),\s*(\d+)\)"
TABLES_SAMPLE = """TABLA IV. COORDENADAS DE INICIO Y DESTINO DEL ENTORNO 1

Coordenadas de inicio\tCoordenadas de destino
(0, 0, 0)\t(5, 0, 0)

TABLA V. LONGITUDES DE LAS RUTAS DE VUELO DEL ENTORNO 1

Rutas de vuelo referenciales\tLongitud
Ruta 1\t5m
"""


def _table_body(text: str, name: str) -> list[str]:
    """The lines of table ``name`` (``"IV"``): from its title to the first blank line after its rows."""
    m = re.search(rf"^TABLA {name}\.[^\n]*\n", text, flags=re.MULTILINE)
    if m is None:
        raise InvalidInputError(f"thesis text: table {name} not found")
    lines, started = [], False
    for line in text[m.end():].splitlines():
        if not line.strip():
            if started:
                break
            continue
        started = True
        lines.append(line)
    return lines[1:]  # without the header row


def parse_tables(text: str) -> list[dict[str, Any]]:
    """One row per route of Tables IV–IX found in ``text``: environment, route, start, goal, length [m]."""
    rows = []
    for env, (coords, lengths) in TABLES.items():
        if f"TABLA {coords}." not in text:
            continue
        points = [re.findall(_POINT, line) for line in _table_body(text, coords)]
        metres = [re.fullmatch(r"Ruta (\d+)\s+([\d.]+)\s*m", line.strip()) for line in _table_body(text, lengths)]
        if any(len(p) != 2 for p in points) or any(m is None for m in metres) or len(points) != len(metres):
            raise InvalidInputError(f"thesis text: tables {coords} and {lengths} do not have the expected rows")
        for k, (pair, length) in enumerate(zip(points, metres), start=1):
            start, goal = (tuple(int(c) for c in p) for p in pair)
            rows.append({"environment": env, "route": int(length.group(1)), "start": start, "goal": goal,
                         "length_m": float(length.group(2))})
            if int(length.group(1)) != k:
                raise InvalidInputError(f"thesis text: table {lengths} lists route {length.group(1)} as row {k}")
    return rows


def thesis_tables(path: str | Path | None = None) -> Any:
    """Tables IV–IX of the thesis as a DataFrame (read from the shared thesis text).

    Columns ``environment, route, start, goal, length_m``; voxel coordinates ``(i, j, k)``.
    """
    import pandas as pd

    from uavplan.data import shared_path

    source = Path(path) if path is not None else shared_path(*THESIS_TEXT)
    rows = parse_tables(source.read_text(encoding="utf-8"))
    if len(rows) != 12:
        raise InvalidInputError(f"thesis text {source}: expected 12 routes in Tables IV-IX, found {len(rows)}")
    return pd.DataFrame(rows)
