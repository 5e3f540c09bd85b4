"""Jump point search, readable and traced: the search of :func:`uavplan.search.grid_jps`, one cell
at a time, for teaching and for :func:`uavplan.search.replay`.

A* on an 8-connected 2D grid without corner cutting (a diagonal step needs both cells beside it
free), whose open list holds only *jump points*: from a cell, each allowed direction is scanned
cell by cell until a cell where a least-cost route may have to turn (the goal; after a straight
step, a cell with a free side cell whose cell behind is blocked; after a diagonal step, a cell
from which one of the two straight scans finds a jump point). Directions from a cell reached by
direction ``d``: after a diagonal, ``d`` and its two straight parts; after a straight step,
``d``, and towards a forced side the sideways step and the diagonal forward. The start tries all
eight. The rules and why they keep every least cost are in :mod:`uavplan.search.kernel.jps`; the
compiled version reads 64 cells a word and returns the same cost.

Ties and the trace are as in :mod:`uavplan.search.best_first`: smallest ``f = g + h`` (octile
``h``), then smaller ``h``, then first in. The route (``path``) is the list of jump points from
start to goal: consecutive ones are joined by a straight or diagonal segment of free cells.

>>> import numpy as np
>>> blocked = np.zeros((10, 10), bool); blocked[2:8, 5] = True
>>> r = jump_point_search(blocked, (0, 0), (9, 9))
>>> r.path, round(r.cost, 4), r.n_expanded
([(0, 0), (1, 1), (4, 4), (8, 4), (9, 5), (9, 9)], 15.0711, 7)
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from uavplan.errors import InvalidInputError
from uavplan.search.graphs import walk_back
from uavplan.search.heuristics import octile
from uavplan.search.result import SearchResult
from uavplan.search.traced_open_list import TracedOpenList
from uavplan.world.grid_graph import GridGraph

Cell = tuple[int, int]

#: name -> one-line description of the jump point search (8-connected 2D grids only)
JUMP_POINT: dict[str, str] = {
    "jps": "Jump point search: A* over the cells where a least-cost route may turn; the same least cost, "
           "far fewer expansions (8 moves, no corner cutting)",
}
#: the directions ``(dr, dc)`` in the order they are tried (the compiled search's order)
DIRECTIONS = ((-1, 0), (0, 1), (1, 0), (0, -1), (-1, 1), (1, 1), (1, -1), (-1, -1))


def _grid(occupancy: Any) -> GridGraph:
    if isinstance(occupancy, GridGraph):
        graph = occupancy
    else:
        blocked = np.asarray(getattr(occupancy, "blocked", occupancy))
        if blocked.ndim != 2:
            raise InvalidInputError(f"jump point search needs a 2D occupancy grid, got {blocked.ndim} dimensions")
        graph = GridGraph(blocked.astype(bool, copy=False), 8)
    if graph.blocked.ndim != 2 or graph.connectivity != 8:
        raise InvalidInputError(f"jump point search needs an 8-connected 2D grid, got connectivity "
                                f"{graph.connectivity} in {graph.blocked.ndim}D")
    return graph


def jump_point_search(occupancy: Any, start: Sequence[int], goal: Sequence[int], *,
                      max_expansions: int | None = None, record: bool = True) -> SearchResult:
    """Jump point search between two cells of an 8-connected 2D occupancy grid.

    Parameters
    ----------
    occupancy : GridGraph (8-connected, 2D), array_like of bool (2D), or a map with a ``blocked`` array
        True where a cell is occupied.
    start, goal : tuple of int
        Cells ``(row, column)``.
    max_expansions : int, optional
        Stop after this many expansions (reason ``"stopped"``).
    record : bool
        Keep the event trace for :func:`uavplan.search.replay`.

    Returns
    -------
    SearchResult
        ``path``: the jump points from start to goal (joined by straight or diagonal segments);
        ``cost``: its length [cells], the least 8-connected cost; ``expanded``/``queued``: jump
        points; ``distance``: ``g`` of the jump points reached.

    Raises
    ------
    CellError, InvalidInputError
        A start or goal outside the grid or blocked; a grid that is not 2D and 8-connected.
    """
    graph = _grid(occupancy)
    graph.check_node(tuple(start), "start")
    graph.check_node(tuple(goal), "goal")
    start, goal = (int(start[0]), int(start[1])), (int(goal[0]), int(goal[1]))
    free = graph.is_free

    def can_step(cell: Cell, d: Cell) -> bool:
        (r, c), (dr, dc) = cell, d
        if dr and dc and not (free((r + dr, c)) and free((r, c + dc))):
            return False  # a diagonal may not cut a corner
        return free((r + dr, c + dc))

    def forced_side(cell: Cell, d: Cell, side: Cell) -> bool:
        """Arrived at ``cell`` by the straight step ``d``: is the cell beside it on ``side`` free
        while the one behind that is blocked (so only a route through ``cell`` reaches it)?"""
        (r, c), (sr, sc) = cell, side
        return free((r + sr, c + sc)) and not free((r + sr - d[0], c + sc - d[1]))

    def jump(cell: Cell, d: Cell) -> Cell | None:
        """Scan from ``cell`` in direction ``d``: the first jump point, or None at a wall."""
        straight = not (d[0] and d[1])
        sides = ((d[1], d[0]), (-d[1], -d[0])) if straight else ()
        while can_step(cell, d):
            cell = (cell[0] + d[0], cell[1] + d[1])
            if cell == goal:
                return cell
            if straight and any(forced_side(cell, d, s) for s in sides):
                return cell
            if not straight and (jump(cell, (d[0], 0)) is not None or jump(cell, (0, d[1])) is not None):
                return cell
        return None

    def directions(node: Cell, came_from: Cell) -> list[Cell]:
        if node == came_from:
            return list(DIRECTIONS)
        d = (int(np.sign(node[0] - came_from[0])), int(np.sign(node[1] - came_from[1])))
        if d[0] and d[1]:
            return [e for e in DIRECTIONS if e in (d, (d[0], 0), (0, d[1]))]
        out = []
        for e in DIRECTIONS:
            if e == d:
                out.append(e)
                continue
            side = (e[0] - d[0], e[1] - d[1]) if (e[0] and e[1]) else e  # sideways part of the direction
            if side in ((d[1], d[0]), (-d[1], -d[0])) and forced_side(node, d, side):
                out.append(e)
        return out

    ol = TracedOpenList(start, octile(start, goal), record)
    while ol.heap and not ol.limit_reached(max_expansions):
        popped = ol.pop()
        if popped is None:
            continue  # stale
        node, g_node, h_node = popped
        ol.close(node, h_node)
        if node == goal:
            return ol.result(graph, "jps", path=walk_back(ol.parent, goal), cost=g_node, found=True)
        for d in directions(node, ol.parent[node]):
            other = jump(node, d)
            if other is None or other in ol.closed:
                continue
            steps = max(abs(other[0] - node[0]), abs(other[1] - node[1]))
            new_g = g_node + steps * (math.sqrt(2.0) if d[0] and d[1] else 1.0)
            ol.offer(other, new_g, octile(other, goal), node)
    return ol.stopped_or_exhausted(graph, "jps", start, goal, "jump points")
