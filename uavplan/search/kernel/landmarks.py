"""Landmarks: a per-map table of least costs that makes A* on one map expand far fewer cells.

The *differential heuristic* (Goldberg and Harrelson 2005, *Computing the shortest path: A*
search meets graph theory*, SODA; Sturtevant, Felner, Barrer, Schaeffer and Burch 2009,
*Memory-based heuristics for explicit state spaces*, IJCAI): with ``d(L, n)`` the least cost
from a landmark ``L`` to every cell ``n``, the triangle inequality gives

    d(n, goal) >= |d(L, n) - d(L, goal)|

for every landmark, so the largest of these, and the larger of it and the obstacle-free
distance, is still a lower bound of the cost to the goal, and consistent; A* with it returns
a least-cost route. Where walls make routes detour it is far tighter than the obstacle-free
distance, so A* expands far fewer cells. The price: one Dijkstra search of the whole map per
landmark, made once, and a table of ``8`` bytes per cell and landmark.

Landmarks are chosen by farthest-point selection (each next one the cell farthest from those
chosen), which puts them at the map's extremities, where they tell most.

:class:`LandmarkGrid` is the compiled A* (:func:`~uavplan.search.kernel.grid.grid_astar`) with
this heuristic, for 2D and 3D maps; :class:`~uavplan.search.kernel.jps.JumpPointGrid` takes
``landmarks=k`` too. Both return the same least cost as ``grid_astar``, but neither the
reference's expansion order nor, where several routes tie, necessarily its route.

Why hand-written: the table is one run of our own compiled Dijkstra per landmark
(:func:`~uavplan.search.kernel.grid.grid_distances`); the bound is three lines inside the
compiled search loop (:func:`~uavplan.search.kernel._loop.landmark_bound`), where a library
call cannot go.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import numpy as np

from uavplan.errors import InvalidInputError
from uavplan.search.kernel.grid import _cell, _layout, _run, grid_distances
from uavplan.search.result import SearchResult
from uavplan.world.grid_graph import occupancy

MAX_LANDMARKS = 32
#: the largest table a LandmarkGrid builds unless told otherwise [bytes]
MAX_TABLE_BYTES = 2 << 30


def _check_count(count, low: int) -> None:
    """``count`` landmarks: a whole number from ``low`` to :data:`MAX_LANDMARKS`."""
    if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or not low <= count <= MAX_LANDMARKS:
        raise InvalidInputError(f"landmarks {count!r}: must be a whole number from {low} to {MAX_LANDMARKS}")


def choose_landmarks(blocked: np.ndarray, count: int, connectivity: int, max_bytes: int = MAX_TABLE_BYTES
                     ) -> tuple[list[tuple[int, ...]], np.ndarray | None, float]:
    """Up to ``count`` landmarks by farthest-point selection, and their distance table.

    The landmarks go into the map's largest connected part (face-connected free cells, labelled by
    :func:`scipy.ndimage.label`: the diagonal moves need their bounding box free, so they join
    no cells that axis moves do not). The first landmark is the cell of that part farthest from
    its first cell (C order); each next one the cell farthest from every landmark chosen so far
    (ties: the first in C order), until ``count`` or until every cell of the part is a landmark.
    Elsewhere the bound proves nothing and the plain heuristic alone guides the search.

    The build takes ``count + 1`` searches of the whole map (one from the part's first cell) and,
    beside the table's ``8 count`` bytes a cell, about 45 more while it runs.

    Returns ``(cells, table, tol)``: ``table[cell, k]`` the least cost [cells] from landmark ``k``
    to the flat (C-order) ``cell`` (inf where unreachable; None for no landmark), float64 so that
    a cell's entries share a cache line; and ``tol``, an upper bound of the rounding in the
    difference of two entries (each is a float sum of at most ``d`` steps, ``d`` the largest
    entry), which the bound subtracts to stay a lower bound; 0 at 4 and 6 neighbours, where every
    entry is an exact whole number (so the bound is one too, and A* keeps its bucket queue).

    Raises
    ------
    InvalidInputError
        ``count`` is not a whole number from 0 to :data:`MAX_LANDMARKS`; a bad connectivity; a
        table larger than ``max_bytes`` (refused before anything is built).
    """
    _check_count(count, 0)
    if isinstance(max_bytes, bool) or not isinstance(max_bytes, (int, np.integer)) or max_bytes < 0:
        raise InvalidInputError(f"max_bytes {max_bytes!r}: must be a whole number of bytes, 0 or more")
    blocked = occupancy(blocked)
    _layout(blocked.shape, connectivity)  # a bad ndim or connectivity raises here, before any search
    needed = 8 * int(count) * blocked.size
    if needed > max_bytes:
        raise InvalidInputError(
            f"landmarks {count}: the table for {blocked.size:,} cells would take {needed / 2**30:.1f} GiB, "
            f"over max_bytes ({max_bytes / 2**30:.1f} GiB); use fewer landmarks or raise max_bytes")
    if count == 0 or blocked.all():  # (no pass over the map for a search without landmarks)
        return [], None, 0.0
    first = np.unravel_index(int(np.argmax(largest_part(blocked).ravel())), blocked.shape)
    far = _or_minus_one(grid_distances(blocked, first, connectivity).ravel())
    cells: list[tuple[int, ...]] = []
    table = np.empty((blocked.size, count))  # filled column by column, no second copy
    nearest = None
    while len(cells) < count:
        at = int(np.argmax(far))
        if far[at] <= 0.0 and cells:
            break  # every reachable cell is a landmark already
        cells.append(tuple(int(v) for v in np.unravel_index(at, blocked.shape)))
        column = table[:, len(cells) - 1]
        column[:] = grid_distances(blocked, cells[-1], connectivity).ravel()
        if nearest is None:
            nearest = column.copy()
        else:
            np.minimum(nearest, column, out=nearest)
        far = _or_minus_one(nearest)
    if len(cells) < count:
        table = np.ascontiguousarray(table[:, :len(cells)])
    longest = float(np.max(table, where=np.isfinite(table), initial=0.0))
    tol = 4.0 * longest * float(np.spacing(longest)) if longest > 0 else 0.0
    if connectivity in (4, 6):
        tol = 0.0  # unit steps: every entry is a whole number, summed exactly (below 2**53)
    return cells, table, tol


def largest_part(blocked: np.ndarray) -> np.ndarray:
    """The free cells of the map's largest face-connected part (bool, the map's shape; the first
    such part in C order when two tie), by :func:`scipy.ndimage.label`. At least one cell must be
    free."""
    from scipy import ndimage  # (lazily: only a prepared map needs it)

    labels, _n = ndimage.label(~blocked)  # face-connected parts, numbered 1, 2, ...
    return labels == int(np.argmax(np.bincount(labels.ravel())[1:])) + 1


def search_from_goal(table: np.ndarray | None, start: int, goal: int) -> bool:
    """Whether to search from the goal to the start (flat cells): when the nearest landmark is
    nearer the start than the goal.

    A landmark ``L`` at the start makes the bound ``d(L, goal) - d(L, n) = C* - g(n)``, so every
    cell reached at its least cost has ``f = C*``: a plateau as wide as the whole ball around the
    start, ordered only by rounding, and A* expands most of it. At the goal the same landmark
    makes the bound nearly the exact cost left. The route's cost is the same both ways."""
    if table is None:
        return False
    return float(np.min(table[start])) < float(np.min(table[goal]))


def _or_minus_one(distances: np.ndarray) -> np.ndarray:
    """Distances with the unreachable cells (inf) at -1, so that ``argmax`` never picks them."""
    return np.where(np.isfinite(distances), distances, -1.0)


class LandmarkGrid:
    """A 2D or 3D occupancy map prepared for many least-cost routes: A* with landmarks.

    Builds ``landmarks`` landmarks' distance tables once (:func:`choose_landmarks`: one
    Dijkstra search of the whole map each and one more, then ``8 * landmarks`` bytes a cell); then
    :meth:`route` is :func:`~uavplan.search.kernel.grid.grid_astar`'s search with the larger of
    its heuristic (``"auto"``) and the landmarks' bound. The cost is ``grid_astar``'s; the cells
    expanded are far fewer where walls make routes detour, and are not the reference's. At 4 or
    6 neighbours the bound is a whole number and the search keeps plain A*'s O(1) bucket queue,
    as wide as the longest tabled distance (up to 16,384; on maps with longer routes, a heap).

    The map is copied: changing the array afterwards does not change this grid.

    Parameters
    ----------
    blocked : numpy.ndarray of bool, 2D or 3D
        True where a cell (voxel) is occupied.
    connectivity : int
        4 or 8 in 2D; 6, 18 or 26 in 3D.
    landmarks : int
        1 to :data:`MAX_LANDMARKS` (4 to 8 is typical).
    max_bytes : int
        The largest table allowed [bytes]; a larger one is refused before any search (the build
        needs about 45 bytes a cell more while it runs).

    Raises
    ------
    InvalidInputError
        A bad connectivity or landmark count, or a table larger than ``max_bytes``.

    Examples
    --------
    >>> import numpy as np
    >>> blocked = np.zeros((40, 40, 10), bool); blocked[20, :35, :] = True   # a wall with a gap
    >>> grid = LandmarkGrid(blocked, 26, landmarks=4)
    >>> r = grid.route((0, 0, 0), (39, 0, 0))
    >>> round(r.cost, 3), r.extra["landmarks"]
    (87.326, 4)
    """

    def __init__(self, blocked: np.ndarray, connectivity: int, landmarks: int = 4,
                 max_bytes: int = MAX_TABLE_BYTES) -> None:
        blocked = occupancy(blocked)
        _layout(blocked.shape, connectivity)  # a bad ndim or connectivity raises here
        _check_count(landmarks, 1)
        self.blocked = np.ascontiguousarray(blocked).copy()
        self.blocked.flags.writeable = False
        self.connectivity = connectivity
        #: the landmark cells (fewer than asked when every reachable cell is one)
        self.landmarks, self._table, self._tol = choose_landmarks(self.blocked, landmarks, connectivity, max_bytes)
        self._longest = float(np.max(self._table, where=np.isfinite(self._table), initial=0.0))

    def route(self, start: Sequence[int], goal: Sequence[int]) -> SearchResult:
        """A least-cost route from ``start`` to ``goal`` (cells); the result of
        :func:`~uavplan.search.kernel.grid.grid_astar` (``algorithm="grid_astar_landmarks"``,
        ``extra["landmarks"]`` their number), without a trace. The search runs from the goal
        when the nearest landmark is nearer the start (:func:`search_from_goal`;
        ``extra["from_goal"]``); the route is given from the start either way.

        Raises
        ------
        CellError
            ``start`` or ``goal`` is outside the map or blocked.
        """
        blocked = self.blocked
        start, goal = _cell(blocked, start, "start"), _cell(blocked, goal, "goal")
        flat = np.ravel_multi_index
        backwards = search_from_goal(self._table, int(flat(start, blocked.shape)), int(flat(goal, blocked.shape)))
        ends = (goal, start) if backwards else (start, goal)
        result = _run(blocked, *ends, self.connectivity, "auto", False, "grid_astar_landmarks", table=self._table,
                      tol=self._tol, longest=self._longest)
        result.extra.update(landmarks=len(self.landmarks), from_goal=backwards)
        if backwards:
            if result.found:
                return dataclasses.replace(result, path=result.path[::-1])
            return dataclasses.replace(result, message=(
                f"the goal {goal!r} cannot be reached from the start {start!r}: the search exhausted the "
                f"{result.n_expanded} cells reachable from the goal"))
        return result
