"""The cells of a vertical decomposition: trapezoids and the vertical boundaries they share.

Plain data returned by :func:`uavplan.decompose.vertical_decomposition` (Reibán 2021,
Algorithm 1, Fig. 28). A cell is bounded left and right by vertical lines and below and
above by pieces of obstacle edges or of the workspace's floor and ceiling; a triangle is a
trapezoid one of whose vertical sides has zero length.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from uavplan.world.polygon_map import PolygonMap

Point = tuple[float, float]
Segment = tuple[Point, Point]

WORKSPACE = -1
"""``EdgeRef.polygon`` of the workspace's own edges (edge 0 the floor, edge 2 the ceiling)."""


@dataclass(frozen=True)
class EdgeRef:
    """Which map edge bounds a cell: obstacle ``polygon`` (or :data:`WORKSPACE`), edge ``edge``.

    Edge ``j`` of an obstacle runs from its vertex ``j`` to vertex ``j + 1``.
    """

    polygon: int
    edge: int


@dataclass(frozen=True)
class Trapezoid:
    """One free cell.

    Attributes
    ----------
    index : int
        Number of the cell, 0-based, left to right (by ``x_left``, then bottom to top) as in
        the thesis's Fig. 28 (which counts from 1).
    x_left, x_right : float
        The vertical sides [map unit].
    lower, upper : ((x, y), (x, y))
        The bounding segments from ``x_left`` to ``x_right`` [map unit].
    lower_edge, upper_edge : EdgeRef
        The map edges the bounding segments lie on.
    """

    index: int
    x_left: float
    x_right: float
    lower: Segment
    upper: Segment
    lower_edge: EdgeRef
    upper_edge: EdgeRef

    @property
    def corners(self) -> tuple[Point, Point, Point, Point]:
        """Lower-left, lower-right, upper-right, upper-left (counter-clockwise; a triangle repeats one)."""
        return (self.lower[0], self.lower[1], self.upper[1], self.upper[0])

    @property
    def area(self) -> float:
        """[map unit squared]: the trapezoid rule, exact for straight sides."""
        (xl, yll), (xr, ylr) = self.lower
        (_, yul), (_, yur) = self.upper
        return 0.5 * (xr - xl) * ((yul - yll) + (yur - ylr))

    @property
    def centre(self) -> Point:
        """The centroid, the node the roadmap puts in the cell (Algorithm 2, step 1)."""
        (xl, yll), (xr, ylr) = self.lower
        (_, yul), (_, yur) = self.upper
        # two triangles (ll, lr, ur) and (ll, ur, ul); their areas weight their centroids
        a1 = (xr - xl) * (yur - ylr)
        a2 = (xr - xl) * (yul - yll)
        x = (a1 * (xl + 2 * xr) + a2 * (2 * xl + xr)) / (3 * (a1 + a2))
        y = (a1 * (yll + ylr + yur) + a2 * (yll + yur + yul)) / (3 * (a1 + a2))
        return (float(x), float(y))

    def lower_y(self, x: float) -> float:
        return _interp(self.lower, x)

    def upper_y(self, x: float) -> float:
        return _interp(self.upper, x)


@dataclass(frozen=True)
class Boundary:
    """A vertical segment shared by two cells: ``left`` closes at ``x`` where ``right`` opens.

    Attributes
    ----------
    index : int
    x, y_low, y_high : float
        The segment from ``(x, y_low)`` to ``(x, y_high)`` [map unit], of positive length.
    left, right : int
        Indices of the cell to its left and the cell to its right.
    """

    index: int
    x: float
    y_low: float
    y_high: float
    left: int
    right: int

    @property
    def midpoint(self) -> Point:
        """The node the roadmap puts on this boundary (Algorithm 2, step 1)."""
        return (self.x, 0.5 * (self.y_low + self.y_high))

    @property
    def length(self) -> float:
        return self.y_high - self.y_low


@dataclass(frozen=True, eq=False)
class CellDecomposition:
    """The free space of a :class:`PolygonMap` as trapezoids and their shared boundaries.

    Attributes
    ----------
    polygon_map : PolygonMap
    cells : tuple of Trapezoid
        ``cells[i].index == i``.
    boundaries : tuple of Boundary
        Every pair of cells that share a vertical segment of positive length, once.
    """

    polygon_map: PolygonMap
    cells: tuple[Trapezoid, ...]
    boundaries: tuple[Boundary, ...]
    _by_cell: dict = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        by_cell: dict[int, list[int]] = {c.index: [] for c in self.cells}
        for b in self.boundaries:
            by_cell[b.left].append(b.index)
            by_cell[b.right].append(b.index)
        object.__setattr__(self, "_by_cell", by_cell)

    def __len__(self) -> int:
        return len(self.cells)

    def __repr__(self) -> str:
        return f"CellDecomposition({len(self.cells)} cells, {len(self.boundaries)} boundaries)"

    def boundaries_of(self, cell: int) -> list[Boundary]:
        """The boundaries of one cell, in the order they were found (left ones first)."""
        return [self.boundaries[k] for k in self._by_cell[cell]]

    def adjacency(self) -> dict[int, list[tuple[int, int]]]:
        """``cell -> [(neighbour cell, boundary index), ...]``."""
        out: dict[int, list[tuple[int, int]]] = {i: [] for i in self._by_cell}
        for b in self.boundaries:
            out[b.left].append((b.right, b.index))
            out[b.right].append((b.left, b.index))
        return out

    def total_area(self) -> float:
        """Sum of the cell areas [map unit squared]; equals the free area."""
        return float(sum(c.area for c in self.cells))

    def locate(self, point: Sequence[float], tol: float | None = None) -> list[int]:
        """Indices of the cells whose closure contains ``point`` (several on a shared side).

        ``tol`` [map unit] defaults to 1e-9 of the room's size. Vectorised over all cells:
        O(number of cells) per call.
        """
        if not self.cells:
            return []
        if tol is None:
            tol = 1e-9 * max(self.polygon_map.width, self.polygon_map.height)
        x, y = float(point[0]), float(point[1])
        a = self._arrays()
        xl, xr = a[:, 0], a[:, 1]
        inside_x = (xl - tol <= x) & (x <= xr + tol)
        w = np.where(xr > xl, xr - xl, 1.0)
        t = np.clip((x - xl) / w, 0.0, 1.0)
        lo = a[:, 2] + t * (a[:, 3] - a[:, 2])
        hi = a[:, 4] + t * (a[:, 5] - a[:, 4])
        hit = inside_x & (lo - tol <= y) & (y <= hi + tol)
        return [int(i) for i in np.flatnonzero(hit)]

    def _arrays(self) -> np.ndarray:
        cached = self.__dict__.get("_array_cache")
        if cached is None:
            cached = np.array([[c.x_left, c.x_right, c.lower[0][1], c.lower[1][1], c.upper[0][1], c.upper[1][1]]
                               for c in self.cells], dtype=float)
            object.__setattr__(self, "_array_cache", cached)
        return cached


def _interp(seg: Segment, x: float) -> float:
    (x0, y0), (x1, y1) = seg
    if x1 == x0:
        return y0
    return y0 + (x - x0) / (x1 - x0) * (y1 - y0)
