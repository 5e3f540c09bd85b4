"""Grassfire, the breadth-first wave from the goal (Reibán 2021, Algorithm 3, Fig. 8-10, 33-34)."""

from __future__ import annotations

from collections import deque
from collections.abc import Hashable
from typing import Any

from uavplan.search.graphs import as_graph, check_endpoints, view
from uavplan.search.result import UNREACHABLE, SearchResult


def grassfire(graph: Any, start: Hashable, goal: Hashable, stop_at_start: bool = False) -> SearchResult:
    """Value every cell with its step count to the goal, then walk down from the start.

    Parameters
    ----------
    graph : Graph, callable or networkx.Graph
        An undirected graph (the wave runs from the goal); edge weights are ignored:
        every step counts 1, which on a 4-connected grid is the Manhattan step distance.
    start, goal : node
    stop_at_start : bool
        Stop the wave as soon as it values the start (Algorithm 3, line 14). By default
        the wave covers every reachable cell, as in the thesis's Fig. 33.

    Returns
    -------
    SearchResult
        ``distance`` holds the wave (``inf`` where it never reached); ``cost`` is the
        number of steps of ``path``. ``expanded`` lists nodes in the order they leave the
        queue, ``queued`` in the order they were valued.

    Notes
    -----
    O(n + m). On a graph with unequal weights (an 8-connected grid) Grassfire finds the
    route with the fewest steps, not the shortest one: use Dijkstra or A* there.
    From each cell the path takes the first neighbour (in the graph's order) whose
    value is one lower.
    """
    g = as_graph(graph)
    check_endpoints(g, start, goal)

    wave: dict = {goal: 0}
    expanded: list = []
    queued: list = [goal]
    queue: deque = deque([goal])
    while queue and not (stop_at_start and start in wave):
        node = queue.popleft()
        expanded.append(node)
        for other, _weight in g.neighbours(node):
            if other not in wave:
                wave[other] = wave[node] + 1
                queued.append(other)
                queue.append(other)
                if stop_at_start and other == start:
                    break

    if start not in wave:
        return SearchResult(
            path=[], cost=float("inf"), found=False, expanded=expanded, queued=queued,
            distance=view(g, wave), algorithm="grassfire",
            reason=UNREACHABLE, message=f"the wave from the goal {goal!r} never reached the start {start!r}",
        )

    path = [start]
    node = start
    while node != goal:
        node = next(other for other, _w in g.neighbours(node) if wave.get(other) == wave[node] - 1)
        path.append(node)
    return SearchResult(
        path=path, cost=float(wave[start]), found=True, expanded=expanded, queued=queued,
        distance=view(g, wave), algorithm="grassfire",
    )
