"""A 2D occupancy grid: cells of equal size, each free or blocked (Reibán 2021, Fig. 6-7)."""

from __future__ import annotations

import json
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from uavplan.errors import CellError, InvalidInputError, MapFormatError
from uavplan.validation import atomic_write_text, check_schema, read_json_file
from uavplan.world.json_format import check_format
from uavplan.world.schemas import MAX_CELLS, OCCUPANCY_GRID_SCHEMA, sci

FORMAT = "uavplan.occupancy-grid"


@dataclass(frozen=True, eq=False)
class OccupancyGrid:
    """Boolean occupancy on a regular grid.

    Cells are addressed ``(row, column)``, 0-based, matrix style as in the thesis: row 0
    is the top of the map (largest y), column 0 its left edge (smallest x).

    Attributes
    ----------
    blocked : numpy.ndarray of bool, shape (rows, columns)
        True where the cell is occupied.
    cell_size : float
        Side of a cell [m].
    origin : tuple of float
        ``(x, y)`` of the map's lower-left corner [m].
    """

    blocked: np.ndarray
    cell_size: float = 1.0
    origin: tuple[float, float] = (0.0, 0.0)

    def __post_init__(self) -> None:
        arr = np.asarray(self.blocked, dtype=bool)
        if arr.ndim != 2 or 0 in arr.shape:
            raise InvalidInputError(f"blocked must be a non-empty 2D array, got shape {arr.shape}")
        if not (np.isfinite(self.cell_size) and self.cell_size > 0):
            raise InvalidInputError(f"cell_size must be a positive number of metres, got {self.cell_size!r}")
        arr.setflags(write=False)
        object.__setattr__(self, "blocked", arr)
        object.__setattr__(self, "origin", (float(self.origin[0]), float(self.origin[1])))

    @property
    def shape(self) -> tuple[int, int]:
        return self.blocked.shape

    @property
    def free(self) -> np.ndarray:
        return ~self.blocked

    def graph(self, connectivity: int = 4):
        """This grid as a :class:`uavplan.search.GridGraph` (4- or 8-connected)."""
        from uavplan.world.grid_graph import GridGraph

        return GridGraph(self.blocked, connectivity)

    def cell_center(self, cell: Sequence[int]) -> tuple[float, float]:
        """``(x, y)`` [m] of the centre of ``(row, column)``."""
        r, c = cell
        rows = self.shape[0]
        return (self.origin[0] + (c + 0.5) * self.cell_size,
                self.origin[1] + (rows - r - 0.5) * self.cell_size)

    def cell_at(self, x: float, y: float) -> tuple[int, int]:
        """The ``(row, column)`` containing the point ``(x, y)`` [m]; raises if outside."""
        rows, cols = self.shape
        c = int(np.floor((x - self.origin[0]) / self.cell_size))
        r = rows - 1 - int(np.floor((y - self.origin[1]) / self.cell_size))
        if not (0 <= r < rows and 0 <= c < cols):
            raise CellError(f"point ({x}, {y}) m is outside the grid", (r, c))
        return r, c

    # -- construction -------------------------------------------------------------------
    @classmethod
    def from_polygons(
        cls,
        workspace: Sequence[Sequence[float]] | Sequence[float],
        obstacles: Iterable[Sequence[Sequence[float]]],
        cell_size: float,
    ) -> OccupancyGrid:
        """Rasterise polygon obstacles into a grid covering the workspace.

        Parameters
        ----------
        workspace : (xmin, ymin, xmax, ymax) or a list of (x, y) vertices
            The room [m]; the grid covers its bounding box.
        obstacles : iterable of vertex lists
            Simple polygons [m].
        cell_size : float
            [m].

        Notes
        -----
        A cell is blocked when an obstacle overlaps its *interior* (a shared area; a
        polygon that only touches the cell's edge or corner does not block it), or when
        the cell is not entirely inside the workspace. Uses shapely.
        """
        import shapely
        from shapely.geometry import Polygon, box

        ws = box(*workspace) if len(workspace) == 4 and np.isscalar(workspace[0]) else Polygon(workspace)
        xmin, ymin, xmax, ymax = ws.bounds
        cols = int(np.ceil((xmax - xmin) / cell_size - 1e-9))
        rows = int(np.ceil((ymax - ymin) / cell_size - 1e-9))
        if rows < 1 or cols < 1:
            raise InvalidInputError(f"workspace {ws.bounds} is smaller than one cell of {cell_size} m")
        r, c = np.mgrid[0:rows, 0:cols]
        x0 = xmin + c * cell_size
        y0 = ymin + (rows - 1 - r) * cell_size
        cells = shapely.box(x0, y0, x0 + cell_size, y0 + cell_size)
        blocked = ~shapely.covers(ws, cells)
        for i, vertices in enumerate(obstacles):
            poly = Polygon(vertices)
            if not poly.is_valid or poly.area <= 0:
                raise InvalidInputError(f"obstacle {i} is not a valid simple polygon: {list(vertices)!r}")
            blocked |= shapely.relate_pattern(poly, cells, "T********")
        return cls(blocked, cell_size, (xmin, ymin))

    @classmethod
    def from_strings(cls, rows: Sequence[str], cell_size: float = 1.0, blocked_chars: str = "#@OTW") -> OccupancyGrid:
        """A grid from text rows, one character per cell (``#`` blocked, ``.`` free)."""
        if not rows or len({len(r) for r in rows}) != 1:
            raise InvalidInputError("rows must be non-empty strings of one common length")
        return cls(np.array([[ch in blocked_chars for ch in row] for row in rows]), cell_size)

    def to_strings(self) -> list[str]:
        return ["".join("#" if b else "." for b in row) for row in self.blocked]

    # -- JSON -----------------------------------------------------------------------------
    def to_dict(self) -> dict:
        return {"format": FORMAT, "version": 1, "cell_size_m": self.cell_size,
                "origin_m": list(self.origin), "rows": self.to_strings()}

    def to_json(self, path: str | Path) -> None:
        """Write the grid as JSON (rows as text, ``#`` blocked)."""
        atomic_write_text(path, json.dumps(self.to_dict(), indent=1) + "\n")

    @classmethod
    def from_dict(cls, data: dict, source: str | None = None) -> OccupancyGrid:
        """Build from the dict of :meth:`to_dict`; errors name ``source`` and the field."""
        check_format(data, FORMAT, None, source)
        check_schema(data, OCCUPANCY_GRID_SCHEMA, source)
        rows = data.get("rows")
        if not isinstance(rows, list) or not rows or not all(isinstance(r, str) for r in rows):
            raise MapFormatError("must be a non-empty list of strings", source, "rows")
        widths = {len(r) for r in rows}
        if len(widths) != 1:
            raise MapFormatError(f"rows have different lengths {sorted(widths)}", source, "rows")
        cells = len(rows) * len(rows[0])
        if cells > MAX_CELLS:
            raise MapFormatError(f"grid of {sci(cells)} cells exceeds the {sci(MAX_CELLS)}-cell limit", source, "rows")
        bad = {ch for r in rows for ch in r} - set("#.")
        if bad:
            raise MapFormatError(f"unknown cell characters {sorted(bad)} (use '#' and '.')", source, "rows")
        size = data.get("cell_size_m")
        if isinstance(size, bool) or not isinstance(size, (int, float)) or not size > 0:
            raise MapFormatError(f"must be a positive number of metres, got {size!r}", source, "cell_size_m")
        origin = data.get("origin_m", [0.0, 0.0])
        if (not isinstance(origin, list) or len(origin) != 2
                or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in origin)):
            raise MapFormatError(f"must be [x, y] in metres, got {origin!r}", source, "origin_m")
        return cls(np.array([[ch == "#" for ch in r] for r in rows]), float(size), tuple(origin))

    @classmethod
    def from_json(cls, path: str | Path) -> OccupancyGrid:
        """Read a grid written by :meth:`to_json`."""
        return cls.from_dict(read_json_file(path, "occupancy grid file"), str(path))
