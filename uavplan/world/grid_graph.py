"""Grids (2D cells, 3D voxels) as graphs for the reference searches.

Cells are tuples of 0-based indices: ``(row, column)`` in 2D, matrix style as in the
thesis; ``(i, j, k)`` in 3D. A step to a neighbour costs its Euclidean length in cells:
1 along an axis, sqrt 2 across a face diagonal, sqrt 3 across a cube diagonal.

Connectivity: 4 or 8 in 2D; 6, 18 or 26 in 3D. A diagonal step is allowed only when
every cell of its bounding box is free, so a route never cuts the corner (or edge) of a
blocked cell; in 2D this is the MovingAI rule "both orthogonal neighbours free".
"""

from __future__ import annotations

import itertools
import math
import numbers
from collections.abc import Iterable

import numpy as np

from uavplan.errors import CellError, InvalidInputError

_VALID = {2: (4, 8), 3: (6, 18, 26)}


def occupancy(blocked) -> np.ndarray:
    """``blocked`` as a boolean array (True, or any nonzero value, NaN included: occupied); a map
    that is no rectangular array of booleans or real numbers (ragged rows, strings, None, complex
    numbers) raises :class:`InvalidInputError`."""
    try:
        values = np.asarray(blocked)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"the map is not a rectangular array of occupancy values ({exc})") from None
    if values.dtype.kind == "O" and all(isinstance(v, (bool, np.bool_, numbers.Real)) for v in values.flat):
        values = values.astype(float)  # (a list or object array of Python bools and numbers)
    if values.dtype.kind not in "biuf":
        raise InvalidInputError(
            f"the map's values are of type {values.dtype} (not booleans or real numbers): occupancy must be "
            "True/False or 1/0")
    return values.astype(bool, copy=False)


def cell_index(cell, role: str, ints_only: bool = False) -> tuple[int, ...]:
    """``cell`` as a tuple of int: every coordinate a whole number (an int or numpy integer, or a
    float with no fraction); anything else (1.5, NaN, a string, a number alone) raises
    :class:`CellError` naming ``role``. With ``ints_only`` a coordinate that is not an int or a
    numpy integer (as the reference searches need: their nodes are the tuples given) raises too."""
    if isinstance(cell, (str, bytes)):
        raise CellError(f"{role} {cell!r} is not a cell index tuple", cell)
    try:
        values = tuple(cell)
    except TypeError:
        raise CellError(f"{role} {cell!r} is not a cell index tuple", cell) from None
    out = []
    exact = True
    for c in values:
        exact = exact and isinstance(c, (int, np.integer))
        if isinstance(c, np.ndarray) and c.ndim == 0:
            c = c.item()
        if isinstance(c, (int, np.integer, np.bool_)):
            out.append(int(c))
        elif isinstance(c, (float, np.floating)) and math.isfinite(c) and float(c).is_integer():
            out.append(int(c))
        else:
            raise CellError(f"{role} {cell!r} is not a cell index tuple: coordinates are whole numbers", cell)
    if ints_only and not exact:
        raise CellError(f"{role} {cell!r}: the reference searches take cells as tuples of int; pass {tuple(out)!r}",
                        tuple(out))
    return tuple(out)


def neighbour_offsets(ndim: int, connectivity: int) -> list[tuple[int, ...]]:
    """Offsets to the neighbours of a cell, in the fixed order the searches try them.

    Axis moves come first (in 2D: up, right, down, left; in 3D: +x, -y, -x, +y, -z, +z,
    the original planner's order), then diagonals in lexicographic order.
    """
    if connectivity not in _VALID.get(ndim, ()):
        raise InvalidInputError(
            f"connectivity {connectivity!r} is not valid for a {ndim}D grid; "
            f"choose one of {_VALID.get(ndim, 'none: only 2D and 3D grids')}"
        )
    axis = [(-1, 0), (0, 1), (1, 0), (0, -1)] if ndim == 2 else [
        (1, 0, 0), (0, -1, 0), (-1, 0, 0), (0, 1, 0), (0, 0, -1), (0, 0, 1)]
    max_nonzero = {4: 1, 8: 2, 6: 1, 18: 2, 26: 3}[connectivity]
    diagonals = [
        d for d in itertools.product((-1, 0, 1), repeat=ndim)
        if 2 <= sum(map(abs, d)) <= max_nonzero
    ]
    return axis + diagonals


def step_cost(offset: tuple[int, ...]) -> float:
    """Euclidean length of a step, in cells."""
    return math.sqrt(sum(o * o for o in offset))


class GridGraph:
    """A boolean occupancy array seen as a graph.

    Parameters
    ----------
    blocked : array_like of bool, 2D or 3D
        True where a cell is occupied.
    connectivity : int
        4 or 8 (2D); 6, 18 or 26 (3D).

    Examples
    --------
    >>> import numpy as np
    >>> g = GridGraph(np.zeros((2, 2), bool), connectivity=8)
    >>> sorted(g.neighbours((0, 0)))
    [((0, 1), 1.0), ((1, 0), 1.0), ((1, 1), 1.4142135623730951)]
    """

    def __init__(self, blocked: np.ndarray, connectivity: int) -> None:
        self.blocked = occupancy(blocked)
        self.shape = self.blocked.shape
        self.connectivity = connectivity
        self.offsets = neighbour_offsets(self.blocked.ndim, connectivity)
        self._moves = [(o, step_cost(o), self._box(o)) for o in self.offsets]

    @staticmethod
    def _box(offset: tuple[int, ...]) -> list[tuple[int, ...]]:
        """Offsets of the cells a diagonal step sweeps, other than its end (must be free)."""
        ranges = [(0, o) if o else (0,) for o in offset]
        return [c for c in itertools.product(*ranges) if any(c) and c != offset]

    def inside(self, cell: tuple[int, ...]) -> bool:
        return len(cell) == len(self.shape) and all(0 <= c < n for c, n in zip(cell, self.shape))

    def is_free(self, cell: tuple[int, ...]) -> bool:
        return self.inside(cell) and not self.blocked[cell]

    def neighbours(self, cell: tuple[int, ...]) -> Iterable[tuple[tuple[int, ...], float]]:
        """Free neighbours of ``cell`` with their step costs (in cells)."""
        for offset, cost, box in self._moves:
            other = tuple(c + o for c, o in zip(cell, offset))
            if not self.is_free(other):
                continue
            if all(self.is_free(tuple(c + b for c, b in zip(cell, d))) for d in box):
                yield other, cost

    def check_node(self, cell: tuple[int, ...], role: str) -> None:
        """Raise :class:`CellError` naming ``cell`` when it is outside the grid or blocked."""
        cell = cell_index(cell, role, ints_only=True)  # (the compiled searches take whole-number floats)
        size = " x ".join(map(str, self.shape))
        if not self.inside(cell):
            raise CellError(f"{role} cell {cell} is outside the {size} grid", cell)
        if self.blocked[cell]:
            raise CellError(f"{role} cell {cell} is blocked", cell)

    def distance_view(self, values: dict) -> np.ndarray:
        """The node -> value dict as an array of the grid's shape (``inf`` elsewhere)."""
        out = np.full(self.shape, np.inf)
        for cell, v in values.items():
            out[cell] = v
        return out

    def path_cost(self, path: list[tuple[int, ...]]) -> float:
        """Sum of the step costs along ``path`` (in cells)."""
        return sum(step_cost(tuple(b - a for a, b in zip(p, q))) for p, q in zip(path, path[1:]))
