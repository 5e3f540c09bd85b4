"""Dijkstra's algorithm (Reibán 2021, Algorithm 4, Fig. 11-12 and 35)."""

from __future__ import annotations

from collections.abc import Hashable
from typing import Any

from uavplan.search.best_first import best_first
from uavplan.search.heuristics import zero
from uavplan.search.result import SearchResult


def dijkstra(graph: Any, start: Hashable, goal: Hashable) -> SearchResult:
    """Least-cost route from ``start`` to ``goal``, expanding nodes in order of cost.

    Parameters
    ----------
    graph : Graph, callable or networkx.Graph
        See :mod:`uavplan.search.graphs`. Weights must be non-negative.
    start, goal : node
        For grids, ``(row, column)`` cells (0-based).

    Returns
    -------
    SearchResult
        ``found=False`` with a reason when the goal cannot be reached.

    Raises
    ------
    CellError, InvalidInputError
        A start or goal outside the graph or blocked, or a negative edge weight.

    Notes
    -----
    A binary heap orders the open list, so the run time is O((n + m) log n) (the
    thesis's list version, eq. 4, is O(n^2)). Ties go first-in first-out; see
    :mod:`uavplan.search.best_first`.

    Examples
    --------
    >>> import networkx as nx
    >>> g = nx.Graph()
    >>> g.add_weighted_edges_from([("a", "b", 1), ("b", "c", 2), ("a", "c", 5)])
    >>> r = dijkstra(g, "a", "c")
    >>> r.path, r.cost
    (['a', 'b', 'c'], 3.0)
    """
    return best_first(graph, start, goal, zero, "dijkstra")
