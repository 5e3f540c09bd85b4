"""A* search (Reibán 2021, Algorithm 5 and Fig. 37)."""

from __future__ import annotations

from collections.abc import Hashable
from typing import Any

from uavplan.search.best_first import best_first
from uavplan.search.heuristics import Heuristic, resolve
from uavplan.search.result import SearchResult


def astar(
    graph: Any, start: Hashable, goal: Hashable, heuristic: str | Heuristic = "euclidean"
) -> SearchResult:
    """Least-cost route guided by ``f = g + h``.

    Parameters
    ----------
    graph : Graph, callable or networkx.Graph
        See :mod:`uavplan.search.graphs`. Weights must be non-negative.
    start, goal : node
        Coordinate tuples when a named heuristic is used, e.g. ``(row, column)`` cells.
    heuristic : {"manhattan", "euclidean", "octile", "zero"} or callable
        ``h(node, goal)`` in the unit of the weights. An admissible heuristic gives an
        optimal route; ``"zero"`` gives Dijkstra's answer. See
        :mod:`uavplan.search.heuristics` for which is admissible where.

    Returns
    -------
    SearchResult

    Raises
    ------
    CellError, InvalidInputError
        Bad start or goal, negative weight, unknown heuristic name.

    Examples
    --------
    >>> import numpy as np
    >>> from uavplan.world.grid_graph import GridGraph
    >>> grid = GridGraph(np.zeros((3, 3), bool), connectivity=4)
    >>> astar(grid, (0, 0), (2, 2), "manhattan").cost
    4.0
    """
    h = resolve(heuristic)
    return best_first(graph, start, goal, h, "astar")
