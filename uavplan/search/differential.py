"""Landmarks, written plainly: the differential heuristic for the readable searches (teaching).

Pick a few *landmarks* ``L`` and compute, once, the exact cost between every node and each of
them. The triangle inequality then bounds the cost left from any node ``n`` to the goal from
below: the cost from ``n`` to ``L`` is at most the cost from ``n`` to the goal plus the cost from
the goal to ``L``, so ``d(n, goal) >= d(n, L) - d(goal, L)``; on a graph whose edges cost the same
both ways, also ``d(n, goal) >= d(goal, L) - d(n, L)``. The largest of these bounds over the
landmarks is the differential heuristic (Goldberg and Harrelson 2005; Sturtevant et al. 2009):
admissible and consistent, so A* with it still returns a least-cost route, and far tighter than
a straight-line estimate where walls make routes detour.

:func:`farthest_first` picks landmarks as the compiled version does (each the node farthest from
those chosen); :func:`differential_heuristic` makes the estimate for
:func:`~uavplan.search.teaching.run_search` or :func:`~uavplan.search.astar`. The compiled
versions for large maps are :class:`~uavplan.search.kernel.landmarks.LandmarkGrid` and
``JumpPointGrid(..., landmarks=k)``.

Why hand-written: it is what a path-planning class is shown, three lines over the reference
Dijkstra (:func:`~uavplan.search.heuristics.exact_costs_to`).
"""

from __future__ import annotations

from collections.abc import Hashable, Sequence
from typing import Any

import numpy as np

from uavplan.errors import InvalidInputError
from uavplan.search.graphs import FunctionGraph, NetworkxGraph, as_graph
from uavplan.search.heuristics import Heuristic, exact_costs_to, resolve

__all__ = ["differential_heuristic", "farthest_first"]


def _symmetric(graph: Any, symmetric: bool | None) -> bool:
    """Whether the graph's edges cost the same both ways: grids and undirected networkx graphs do,
    directed networkx graphs do not; of a neighbours function only the caller knows."""
    g = as_graph(graph)
    if isinstance(g, NetworkxGraph):
        known = not g.graph.is_directed()
    elif isinstance(g, FunctionGraph):
        if not symmetric:  # None, or False: a directed function graph cannot be searched backwards
            raise InvalidInputError("a neighbours function: say symmetric=True if every edge costs the same both "
                                    "ways (the landmarks' costs are found by searching the edges backwards); a "
                                    "directed one needs a networkx.DiGraph")
        known = True
    else:
        known = True  # grids, voxel maps: moves cost the same both ways
    if symmetric is not None and bool(symmetric) != known:
        raise InvalidInputError(f"symmetric={symmetric!r}, but the graph is {'un' if known else ''}directed")
    return known


def farthest_first(graph: Any, count: int, first: Hashable) -> list[Hashable]:
    """``count`` landmarks: the node farthest from ``first``, then each time the node farthest from
    every landmark chosen (ties: the first one met). Only nodes that reach ``first`` count; fewer
    landmarks come back when every such node is one already.

    >>> import numpy as np
    >>> from uavplan.world import GridGraph
    >>> farthest_first(GridGraph(np.zeros((3, 4), bool), 4), 2, (1, 1))
    [(0, 3), (2, 0)]
    """
    if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or count < 1:
        raise InvalidInputError(f"landmarks {count!r}: must be a whole number, 1 or more")
    far = exact_costs_to(graph, first)
    chosen: list[Hashable] = []
    nearest = dict.fromkeys(far, float("inf"))
    while len(chosen) < count:
        pool = far if not chosen else nearest
        node = max(pool, key=pool.get)  # the first of equals in the order the nodes were met
        if chosen and nearest[node] <= 0.0:
            break
        chosen.append(node)
        for n, d in exact_costs_to(graph, node).items():
            if n in nearest and d < nearest[n]:
                nearest[n] = d
    return chosen


def differential_heuristic(graph: Any, landmarks: Sequence[Hashable], base: str | Heuristic | None = None,
                           symmetric: bool | None = None) -> Heuristic:
    """``h(node, goal)``: the largest lower bound the ``landmarks`` give of the cost from ``node``
    to ``goal`` (see the module docstring), or ``base``'s estimate where that is larger (a name of
    :data:`~uavplan.search.heuristics.HEURISTICS` on grid cells, or a function; None: 0).

    One exact Dijkstra per landmark, made here; the function then only looks costs up. On a
    directed graph (a :class:`networkx.DiGraph`) only the bound ``d(n, L) - d(goal, L)`` holds, and
    only it is used. The larger of two admissible estimates is admissible, and of two consistent
    ones consistent. A neighbours function must say ``symmetric=True`` (its edges are searched
    backwards to find the costs to each landmark); a directed one is refused, as a networkx
    DiGraph serves.

    >>> import numpy as np
    >>> from uavplan.world import GridGraph
    >>> h = differential_heuristic(GridGraph(np.zeros((3, 4), bool), 4), [(0, 0)])
    >>> h((2, 3), (0, 1)), h((0, 1), (2, 3))
    (4.0, 4.0)
    """
    landmarks = list(landmarks)
    if not landmarks:
        raise InvalidInputError("differential_heuristic needs at least one landmark")
    both_ways = _symmetric(graph, symmetric)
    floor = resolve(base)
    check = getattr(as_graph(graph), "check_node", None)
    for lm in landmarks:
        if check is not None:
            check(lm, "landmark")
    to_landmark = [exact_costs_to(graph, lm) for lm in landmarks]  # d(n, L) for every n that reaches L

    def differential(node: Hashable, goal: Hashable) -> float:
        best = floor(node, goal)
        for costs in to_landmark:
            dn, dg = costs.get(node), costs.get(goal)
            if dn is None or dg is None:
                continue  # L is not reached from both: this landmark proves nothing here
            bound = abs(dn - dg) if both_ways else dn - dg
            if bound > best:
                best = bound
        return best

    differential.landmarks = tuple(landmarks)  # type: ignore[attr-defined]
    return differential

