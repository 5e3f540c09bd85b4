"""Any-angle search on 2D and 3D occupancy grids: Theta* and Lazy Theta*.

Both grow an A* tree over the grid moves of a :class:`~uavplan.world.GridGraph` (8 or 26
neighbours by default), but a node's parent need not be a neighbour: when a cell ``s'``
is reached from ``s``, it takes the parent of ``s`` as its own parent whenever the two
have line of sight (:func:`~uavplan.search.line_of_sight.line_of_sight`, exact), so the
tree's edges are straight segments at any angle and the route is a list of turning
points.

* Theta* (Nash, Daniel, Koenig, Felner 2007) checks the line of sight when it relaxes
  the edge ``s -> s'``; without it, ``s'`` is reached from ``s`` by the grid move.
* Lazy Theta* (Nash, Koenig, Tovey 2010) assumes the line of sight when relaxing and
  checks it only when ``s'`` is expanded; if it fails, ``s'`` takes the best expanded
  grid neighbour as its parent (its ``g`` then rises). Far fewer checks, about the same
  routes.

Costs are Euclidean lengths in cells; the heuristic is the Euclidean distance to the goal
(admissible for any-angle routes; the octile distance is not). Ties and the trace are as
in :mod:`uavplan.search.best_first`: smallest ``f``, then smaller ``h``, then first in;
an expanded node is never reopened. Neither is guaranteed to find the shortest
any-angle route (they bend only at cell centres), but every segment of the route has line
of sight. Theta*'s routes were never longer than 8- or 26-connected A*'s in the tests; Lazy
Theta*'s can be, in 3D, when a node falls back to a grid neighbour
(:func:`uavplan.route.plan_any_angle_route` then keeps the grid route).

>>> import numpy as np
>>> blocked = np.zeros((5, 5), bool); blocked[1:4, 2] = True
>>> r = theta_star(blocked, (2, 0), (2, 4))
>>> r.path, round(r.cost, 4)
([(2, 0), (0, 1), (0, 3), (2, 4)], 6.4721)
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from uavplan.errors import InvalidInputError
from uavplan.search.graphs import walk_back
from uavplan.search.line_of_sight import CORNER_RULES, as_3d, los_cells
from uavplan.search.result import SearchResult
from uavplan.search.traced_open_list import TracedOpenList
from uavplan.world.grid_graph import GridGraph, step_cost

Cell = tuple[int, ...]

#: name -> one-line description of the any-angle searches
ANY_ANGLE: dict[str, str] = {
    "theta": "Theta*: A* whose nodes may take their grandparent as parent when it is in sight; any-angle routes",
    "lazy_theta": "Lazy Theta*: Theta* that checks the line of sight only when a node is expanded; fewer checks",
}


def _grid(occupancy: Any, connectivity: int | None) -> GridGraph:
    if isinstance(occupancy, GridGraph):
        if connectivity is not None and connectivity != occupancy.connectivity:
            return GridGraph(occupancy.blocked, connectivity)
        return occupancy
    blocked = np.asarray(getattr(occupancy, "blocked", occupancy))
    if blocked.ndim not in (2, 3):
        raise InvalidInputError(f"any-angle search needs a 2D or 3D occupancy grid, got {blocked.ndim} dimensions")
    if connectivity is None:
        connectivity = 8 if blocked.ndim == 2 else 26
    return GridGraph(blocked.astype(bool, copy=False), connectivity)


def theta_star(occupancy: Any, start: Sequence[int], goal: Sequence[int], connectivity: int | None = None, *,
               lazy: bool = False, corners: str = "grid", max_expansions: int | None = None,
               record: bool = True) -> SearchResult:
    """Theta* (or, with ``lazy``, Lazy Theta*) between two cells of an occupancy grid.

    Parameters
    ----------
    occupancy : GridGraph, array_like of bool (2D or 3D), or a map with a ``blocked`` array
        True where a cell is occupied.
    start, goal : tuple of int
        Cells.
    connectivity : int, optional
        The grid moves the search expands along (4 or 8 in 2D; 6, 18 or 26 in 3D); default
        the graph's, else 8 (2D) or 26 (3D). The route's segments may be at any angle
        whatever the moves.
    lazy : bool
        Lazy Theta* instead of Theta*.
    corners : {"grid", "squeeze"}
        The corner rule of the line-of-sight test (see :mod:`uavplan.search.line_of_sight`);
        with ``"squeeze"`` the diagonal grid moves follow it too (a step may touch a blocked
        corner, not pass between two blocked cells).
    max_expansions : int, optional
        Stop after this many expansions (reason ``"stopped"``).
    record : bool
        Keep the event trace for :func:`uavplan.search.replay`.

    Returns
    -------
    SearchResult
        ``path``: the turning points, start to goal (consecutive cells need not be
        neighbours; every segment has line of sight); ``cost``: its Euclidean length
        [cells]; ``distance``: the ``g`` array; ``extra["los_checks"]``: line-of-sight
        tests made. In the trace a node's parent is its any-angle parent; for Lazy Theta*
        the ``expand`` event carries the checked parent and ``g``.

    Raises
    ------
    CellError, InvalidInputError
        A start or goal outside the grid or blocked, a bad connectivity or corner rule.
    """
    if corners not in CORNER_RULES:
        raise InvalidInputError(f"unknown corner rule {corners!r}; choose one of {', '.join(CORNER_RULES)}")
    graph = _grid(occupancy, connectivity)
    graph.check_node(tuple(start), "start")
    graph.check_node(tuple(goal), "goal")
    start, goal = tuple(int(c) for c in start), tuple(int(c) for c in goal)
    b3 = as_3d(graph.blocked)
    squeeze = corners == "squeeze"
    algorithm = "lazy_theta" if lazy else "theta"
    checks = 0

    def los(a: Cell, b: Cell) -> bool:
        nonlocal checks
        checks += 1
        return los_cells(b3, a, b, squeeze)

    neighbours = graph.neighbours
    if squeeze:  # the grid moves under the looser rule: a diagonal step may touch a blocked corner
        moves = [(o, step_cost(o)) for o in graph.offsets]

        def neighbours(cell: Cell):
            for offset, w in moves:
                other = tuple(c + o for c, o in zip(cell, offset))
                if graph.is_free(other) and (w == 1.0 or los_cells(b3, cell, other, True)):
                    yield other, w

    h_start = math.dist(start, goal)
    ol = TracedOpenList(start, h_start, record)
    g, parent, closed = ol.g, ol.parent, ol.closed

    while ol.heap and not ol.limit_reached(max_expansions):
        popped = ol.pop()
        if popped is None:
            continue  # stale
        node, _g_node, h_node = popped
        if lazy and parent[node] != node and not los(parent[node], node):
            # the assumed segment is blocked: the best expanded grid neighbour becomes the parent
            best, via = math.inf, None
            for other, w in neighbours(node):
                if other in closed and g[other] + w < best:
                    best, via = g[other] + w, other
            g[node], parent[node] = best, via
        ol.close(node, h_node)
        if node == goal:
            return ol.result(graph, algorithm, {"los_checks": checks}, path=walk_back(parent, goal), cost=g[goal],
                             found=True)
        up = parent[node]
        for other, w in neighbours(node):
            if other in closed:
                continue
            if up != node and (lazy or los(up, other)):
                new_g, new_parent = g[up] + math.dist(up, other), up
            else:
                new_g, new_parent = g[node] + w, node
            ol.offer(other, new_g, math.dist(other, goal), new_parent)
    return ol.stopped_or_exhausted(graph, algorithm, start, goal, "cells", {"los_checks": checks})


def lazy_theta_star(occupancy: Any, start: Sequence[int], goal: Sequence[int], connectivity: int | None = None,
                    **kwargs: Any) -> SearchResult:
    """Lazy Theta*: :func:`theta_star` with ``lazy=True`` (same parameters)."""
    return theta_star(occupancy, start, goal, connectivity, lazy=True, **kwargs)


def path_length(path: Sequence[Sequence[int]]) -> float:
    """Euclidean length of a list of turning points [cells]."""
    return float(sum(math.dist(a, b) for a, b in zip(path, path[1:])))
