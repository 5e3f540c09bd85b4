"""The best-first loop that Dijkstra (Algorithm 4) and A* (Algorithm 5) share.

Dijkstra is A* whose heuristic is zero; keeping one loop means the two can never drift
apart. Read it beside the thesis pseudocode: ``open_heap`` is the list L, ``g`` the cost
from the start, ``parent`` the back-pointers, and the goal is tested when it is taken off
the list (Function 1), which makes the cost optimal for a consistent heuristic.

Tie-breaking (deterministic): among entries with equal ``f = g + h`` the one with the
smaller ``h`` (nearer the goal) comes first, then the one pushed earlier (first in,
first out). Neighbours are relaxed in the order the graph yields them. A cost lower by
less than a relative ``EPS`` (float rounding) does not replace the known one.
"""

from __future__ import annotations

import heapq
from collections.abc import Hashable
from itertools import count
from typing import Any

from uavplan.search.graphs import as_graph, check_endpoints, check_weight, view, walk_back
from uavplan.search.heuristics import Heuristic
from uavplan.search.result import UNREACHABLE, SearchResult

Node = Hashable

#: Relative margin below which a cheaper cost counts as a tie: sums of 1 and sqrt 2 in a
#: different order differ in the last bit, which must not reopen an expanded node.
EPS = 1e-12


def best_first(graph: Any, start: Node, goal: Node, h: Heuristic, algorithm: str) -> SearchResult:
    """Search ``graph`` from ``start`` to ``goal`` ordering the open list by ``g + h``.

    A node whose cost improves after it was expanded is put back on the open list
    (this only happens with an inconsistent heuristic), so the answer stays optimal for
    any admissible heuristic.
    """
    g_graph = as_graph(graph)
    check_endpoints(g_graph, start, goal)

    g: dict = {start: 0.0}
    parent: dict = {start: start}
    expanded: list = []
    queued: list = [start]
    seq = count()
    h_start = h(start, goal)
    open_heap: list = [(h_start, h_start, next(seq), 0.0, start)]

    while open_heap:
        _f, _h, _seq, g_node, node = heapq.heappop(open_heap)
        if g_node > g[node]:
            continue  # a stale entry: the node was reached more cheaply since
        expanded.append(node)
        if node == goal:
            return SearchResult(
                path=walk_back(parent, goal),
                cost=g[goal],
                found=True,
                expanded=expanded,
                queued=queued,
                distance=view(g_graph, g),
                algorithm=algorithm,
            )
        for other, weight in g_graph.neighbours(node):
            new_g = g_node + check_weight(node, other, weight)
            if new_g < g.get(other, float("inf")) - EPS * new_g:
                if other not in g:
                    queued.append(other)
                g[other] = new_g
                parent[other] = node
                h_other = h(other, goal)
                heapq.heappush(open_heap, (new_g + h_other, h_other, next(seq), new_g, other))

    return SearchResult(
        path=[],
        cost=float("inf"),
        found=False,
        expanded=expanded,
        queued=queued,
        distance=view(g_graph, g),
        reason=UNREACHABLE,
        message=f"the goal {goal!r} cannot be reached from the start {start!r}: "
        f"the search exhausted the {len(expanded)} nodes reachable from the start",
        algorithm=algorithm,
    )
