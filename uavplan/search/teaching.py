"""Search algorithms for teaching, on one trace format: :func:`run_search` and :data:`ALGORITHMS`.

Every algorithm here runs on any graph the reference searches take (a
:class:`~uavplan.world.GridGraph` in 2D or 3D, a networkx graph whose nodes are coordinate
tuples or carry a ``"pos"`` attribute, such as the roadmap of :mod:`uavplan.decompose`, a
neighbours function) and returns a :class:`~uavplan.search.result.SearchResult` whose
``trace`` lists every push, update and expansion as
:class:`~uavplan.search.result.TraceEvent` records, for :func:`uavplan.search.replay.replay`.

Rules common to all (deterministic):

* the goal is tested when it is taken off the open list (expanded), never when it is pushed;
* neighbours are examined in the order the graph yields them (on a grid: up, right, down,
  left, then the diagonals; see :func:`uavplan.world.grid_graph.neighbour_offsets`);
* ``g`` is the sum of the edge weights along the tree path from the root, for every algorithm.

Orders of the open list and ties:

=================  ===========================================================================
grassfire          FIFO queue from the goal (the wave); each node queued once, when first valued
bfs                FIFO queue from the start; each node queued once, when first reached
dfs                LIFO stack; each node pushed once, when first reached; the neighbours of an
                   expanded node are pushed in reverse, so the first neighbour is expanded first
greedy             smallest ``h``; ties first in, first out; each node pushed once
dijkstra, astar    smallest ``f = g + h``, then smaller ``h``, then first in (see
                   :mod:`uavplan.search.best_first`: the same loop as :func:`~uavplan.search.astar`)
weighted_astar     smallest ``f = g + w h``, then smaller ``h``, then first in; reopens nodes
bidirectional      two Dijkstra searches, from the start (``"forward"``) and from the goal
                   (``"backward"``); the side whose smallest ``g`` is lower expands (ties:
                   forward); stops when the two smallest ``g`` add up to at least the best route
                   seen, so the cost is optimal
=================  ===========================================================================

On a :class:`~uavplan.world.GridGraph` it also runs the any-angle searches of
:data:`~uavplan.search.theta.ANY_ANGLE` (``theta``, ``lazy_theta``: :mod:`uavplan.search.theta`),
whose routes are turning points joined by segments in line of sight, and on an 8-connected 2D one
the jump point search of :data:`~uavplan.search.jump_point.JUMP_POINT` (``jps``:
:mod:`uavplan.search.jump_point`), whose open list holds only the cells where a route may turn.
"""

from __future__ import annotations

import heapq
import math
import numbers
from collections import deque
from collections.abc import Hashable
from itertools import count
from typing import Any

from uavplan.errors import InvalidInputError
from uavplan.search.best_first import EPS, best_first
from uavplan.search.graphs import as_graph, check_endpoints, check_weight, view, walk_back
from uavplan.search.heuristics import Heuristic, node_position, resolve, reverse_neighbours, zero
from uavplan.search.jump_point import JUMP_POINT, jump_point_search
from uavplan.search.result import EXPAND, MEET, PUSH, STOPPED, UNREACHABLE, UPDATE, SearchResult, TraceEvent
from uavplan.search.theta import ANY_ANGLE, theta_star

Node = Hashable

#: name -> one-line description of every algorithm :func:`run_search` runs
ALGORITHMS: dict[str, str] = {
    "grassfire": "breadth-first wave from the goal, counting steps; the route walks down the wave (thesis Alg. 3)",
    "bfs": "breadth-first search from the start: fewest edges, weights ignored while searching",
    "dfs": "depth-first search: follows one branch as deep as it goes; any route, rarely a short one",
    "greedy": "greedy best-first: always expands the node whose h looks nearest the goal; fast, not optimal",
    "dijkstra": "expands in order of cost g from the start; optimal (thesis Alg. 4)",
    "astar": "expands in order of f = g + h; optimal when h never overestimates (thesis Alg. 5)",
    "weighted_astar": "A* with f = g + w h, w >= 1: fewer expansions, cost at most w times the optimum",
    "bidirectional": "Dijkstra from both ends at once, stopping when the two fronts prove the best route",
}

_INFORMED = {"greedy", "astar", "weighted_astar"}


def default_heuristic(graph: Any) -> str:
    """The admissible named heuristic :func:`run_search` uses when none is given.

    ``"manhattan"`` on 4- and 6-connected grids, ``"octile"`` on the other grids,
    ``"euclidean"`` on any other graph.
    """
    connectivity = getattr(graph, "connectivity", None)
    if connectivity in (4, 6):
        return "manhattan"
    if connectivity in (8, 18, 26):
        return "octile"
    return "euclidean"


def run_search(graph: Any, start: Node, goal: Node, algorithm: str, heuristic: str | Heuristic | None = None,
               weight: float = 1.0, max_expansions: int | None = None) -> SearchResult:
    """Run one of :data:`ALGORITHMS` and return its result with the event trace.

    Parameters
    ----------
    graph : GridGraph, networkx.Graph, Graph or callable
        Non-negative edge weights [cells or map unit]. ``bidirectional`` searches the
        predecessors of a directed networkx graph backwards and takes any other graph as
        symmetric.
    start, goal : node
    algorithm : str
        A key of :data:`ALGORITHMS`, or on a :class:`~uavplan.world.GridGraph` one of
        :data:`~uavplan.search.theta.ANY_ANGLE` (``"theta"``, ``"lazy_theta"``; the
        Euclidean heuristic, ``heuristic`` and ``weight`` unused); on an 8-connected 2D one
        ``"jps"`` (:data:`~uavplan.search.jump_point.JUMP_POINT`; the octile heuristic).
    heuristic : str or callable, optional
        For ``greedy``, ``astar`` and ``weighted_astar`` (the others ignore it and record
        ``h = 0``): a name of :data:`~uavplan.search.heuristics.HEURISTICS`, possibly scaled
        (``"manhattan*2"``), applied to the node coordinates (the ``"pos"`` attribute of a
        networkx graph's nodes when they have one), or a function ``h(node, goal)``.
        Default: :func:`default_heuristic`.
    weight : float
        ``w >= 1`` of ``weighted_astar`` (checked for every algorithm, used only by it).
    max_expansions : int, optional
        Stop after this many expansions. The result is then the one of a search halted at
        that moment: ``reason="stopped"`` unless the search had already ended, with the
        ``open`` and ``closed`` sets of that moment.

    Returns
    -------
    SearchResult
        With ``trace``, ``open`` and ``closed`` (for ``bidirectional``, of the forward
        tree; the backward ones in ``extra["open_backward"]`` and ``extra["closed_backward"]``;
        its ``expanded`` interleaves both trees and ``queued`` lists each node once, when
        either tree first reaches it). ``distance`` holds ``g`` (the wave for Grassfire, the
        forward tree for ``bidirectional``). The order of the open list and the ties of each
        algorithm are in the table of :mod:`uavplan.search.teaching`.

    Raises
    ------
    CellError, InvalidInputError
        Unknown algorithm or heuristic, ``weight`` below 1 or not finite, a negative
        ``max_expansions``, a bad start or goal, a negative edge weight.

    Examples
    --------
    >>> import numpy as np
    >>> from uavplan.world import GridGraph
    >>> grid = GridGraph(np.zeros((3, 4), bool), 4)
    >>> r = run_search(grid, (0, 0), (2, 3), "bfs")
    >>> r.cost, r.n_expanded, r.trace[0]
    (5.0, 12, TraceEvent(kind='push', node=(0, 0), g=0.0, h=0.0, parent=(0, 0), side='forward'))
    >>> r = run_search(grid, (0, 0), (2, 3), "astar", max_expansions=2)
    >>> r.reason, sorted(r.closed), sorted(r.open)
    ('stopped', [(0, 0), (0, 1)], [(0, 2), (1, 0), (1, 1)])
    """
    if algorithm not in ALGORITHMS and algorithm not in ANY_ANGLE and algorithm not in JUMP_POINT:
        names = ", ".join([*ALGORITHMS, *ANY_ANGLE, *JUMP_POINT])
        raise InvalidInputError(f"unknown algorithm {algorithm!r}; choose one of {names}")
    w = _check_weight_factor(weight)
    limit = _check_limit(max_expansions)
    check_endpoints(as_graph(graph), start, goal)
    if algorithm in ANY_ANGLE:
        if not hasattr(graph, "blocked") or not hasattr(graph, "connectivity"):
            raise InvalidInputError(f"{algorithm} needs an occupancy grid (a GridGraph) for its line-of-sight tests, "
                                    f"got {type(graph).__name__}")
        return theta_star(graph, start, goal, lazy=algorithm == "lazy_theta", max_expansions=limit)
    if algorithm in JUMP_POINT:
        if not hasattr(graph, "blocked") or not hasattr(graph, "connectivity"):
            raise InvalidInputError(f"{algorithm} needs an occupancy grid (an 8-connected GridGraph), "
                                    f"got {type(graph).__name__}")
        return jump_point_search(graph, start, goal, max_expansions=limit)
    h = _heuristic(graph, heuristic, start, goal) if algorithm in _INFORMED else zero
    if algorithm in ("dijkstra", "astar", "weighted_astar"):
        return best_first(graph, start, goal, h, algorithm, weight=w if algorithm == "weighted_astar" else 1.0,
                          max_expansions=limit, record=True)
    if algorithm == "grassfire":
        return _grassfire(graph, start, goal, limit)
    if algorithm == "bidirectional":
        return _bidirectional(graph, start, goal, limit)
    return _frontier_search(graph, start, goal, algorithm, h, limit)


def _check_weight_factor(weight: Any) -> float:
    if isinstance(weight, bool) or not isinstance(weight, numbers.Real):
        raise InvalidInputError(f"weight must be a number >= 1, got {weight!r}")
    w = float(weight)
    if not (math.isfinite(w) and w >= 1.0):
        raise InvalidInputError(f"weight must be a finite number >= 1 (f = g + w h), got {weight!r}")
    return w


def _check_limit(max_expansions: Any) -> int | None:
    if max_expansions is None:
        return None
    if isinstance(max_expansions, bool) or not isinstance(max_expansions, int) or max_expansions < 0:
        raise InvalidInputError(f"max_expansions must be a whole number >= 0 or None, got {max_expansions!r}")
    return max_expansions


def _heuristic(graph: Any, heuristic: str | Heuristic | None, start: Node, goal: Node) -> Heuristic:
    """The heuristic as ``h(node, goal)``: names are applied to the node coordinates."""
    if heuristic is None:
        heuristic = default_heuristic(graph)
    h = resolve(heuristic)
    if callable(heuristic) and not isinstance(heuristic, str):
        return h
    pos = node_position(as_graph(graph))
    named = h if pos is None else (lambda a, b: h(pos(a), pos(b)))
    for node in (start, goal):
        try:
            named(node, goal)
        except (TypeError, ValueError, KeyError, IndexError):
            raise InvalidInputError(
                f"heuristic {heuristic!r} needs nodes that are coordinate tuples or have a 'pos' attribute; "
                f"node {node!r} is neither (pass a function h(node, goal) instead)") from None
    return named


def _stopped_message(n: int, goal: Node) -> str:
    return f"the search stopped after {n} expansions (max_expansions) before reaching the goal {goal!r}"


def _frontier_search(graph: Any, start: Node, goal: Node, algorithm: str, h: Heuristic,
                     limit: int | None) -> SearchResult:
    """bfs (FIFO), dfs (LIFO) and greedy (smallest h): each node on the open list once."""
    g_graph = as_graph(graph)
    check_endpoints(g_graph, start, goal)
    h0 = h(start, goal)
    g: dict = {start: 0.0}
    parent: dict = {start: start}
    hv: dict = {start: h0}
    expanded: list = []
    queued: list = [start]
    trace: list = [TraceEvent(PUSH, start, 0.0, h0, start)]
    on_open: set = {start}
    seq = count()
    if algorithm == "bfs":
        frontier: Any = deque([start])
        pop = frontier.popleft
    elif algorithm == "dfs":
        frontier = [start]
        pop = frontier.pop
    else:
        frontier = [(h0, next(seq), start)]

        def pop() -> Node:
            return heapq.heappop(frontier)[2]

    def finish(**fields: Any) -> SearchResult:
        return SearchResult(expanded=expanded, queued=queued, distance=view(g_graph, g), algorithm=algorithm,
                            trace=tuple(trace), open=frozenset(on_open), closed=frozenset(expanded), **fields)

    while frontier:
        if limit is not None and len(expanded) >= limit:
            return finish(path=[], cost=math.inf, found=False, reason=STOPPED,
                          message=_stopped_message(len(expanded), goal))
        node = pop()
        on_open.discard(node)
        expanded.append(node)
        trace.append(TraceEvent(EXPAND, node, g[node], hv[node], parent[node]))
        if node == goal:
            return finish(path=walk_back(parent, goal), cost=g[goal], found=True)
        new = []
        for other, w in g_graph.neighbours(node):
            step = check_weight(node, other, w)
            if other in g:
                continue
            g[other] = g[node] + step
            parent[other] = node
            hv[other] = h(other, goal) if algorithm == "greedy" else 0.0
            queued.append(other)
            on_open.add(other)
            trace.append(TraceEvent(PUSH, other, g[other], hv[other], node))
            new.append(other)
        if algorithm == "bfs":
            frontier.extend(new)
        elif algorithm == "dfs":
            frontier.extend(reversed(new))
        else:
            for other in new:
                heapq.heappush(frontier, (hv[other], next(seq), other))

    return finish(path=[], cost=math.inf, found=False, reason=UNREACHABLE,
                  message=f"the goal {goal!r} cannot be reached from the start {start!r}: "
                  f"the search exhausted the {len(expanded)} nodes reachable from the start")


def _grassfire(graph: Any, start: Node, goal: Node, limit: int | None) -> SearchResult:
    """:func:`uavplan.search.grassfire` (the full wave) with a trace; its tree grows from the goal."""
    g_graph = as_graph(graph)
    check_endpoints(g_graph, start, goal)
    wave: dict = {goal: 0}
    parent: dict = {goal: goal}
    expanded: list = []
    queued: list = [goal]
    trace: list = [TraceEvent(PUSH, goal, 0.0, 0.0, goal)]
    queue: deque = deque([goal])

    def finish(**fields: Any) -> SearchResult:
        return SearchResult(expanded=expanded, queued=queued, distance=view(g_graph, wave), algorithm="grassfire",
                            trace=tuple(trace), open=frozenset(queue), closed=frozenset(expanded), **fields)

    while queue:
        if limit is not None and len(expanded) >= limit:
            return finish(path=[], cost=math.inf, found=False, reason=STOPPED,
                          message=f"the wave stopped after {len(expanded)} expansions (max_expansions) "
                          f"before covering the graph")
        node = queue.popleft()
        expanded.append(node)
        trace.append(TraceEvent(EXPAND, node, float(wave[node]), 0.0, parent[node]))
        for other, _w in g_graph.neighbours(node):
            if other not in wave:
                wave[other] = wave[node] + 1
                parent[other] = node
                queued.append(other)
                queue.append(other)
                trace.append(TraceEvent(PUSH, other, float(wave[other]), 0.0, node))

    if start not in wave:
        return finish(path=[], cost=math.inf, found=False, reason=UNREACHABLE,
                      message=f"the wave from the goal {goal!r} never reached the start {start!r}")
    path = [start]
    node = start
    while node != goal:
        node = next(other for other, _w in g_graph.neighbours(node) if wave.get(other) == wave[node] - 1)
        path.append(node)
    return finish(path=path, cost=float(wave[start]), found=True)


def _bidirectional(graph: Any, start: Node, goal: Node, limit: int | None) -> SearchResult:
    """Bidirectional Dijkstra; ``mu`` is the cheapest start-goal route seen so far.

    Every edge ``(u, v)`` scanned from an expanded ``u`` whose end ``v`` has a cost in the
    other tree offers the route ``g(u) + w + g_other(v)``. Once the smallest keys of the two
    open lists add up to at least ``mu`` no route can be cheaper (Goldberg's rule).
    """
    g_graph = as_graph(graph)
    check_endpoints(g_graph, start, goal)
    sides = ("forward", "backward")
    nbrs = {"forward": g_graph.neighbours, "backward": reverse_neighbours(g_graph)}
    g = {"forward": {start: 0.0}, "backward": {goal: 0.0}}
    parent = {"forward": {start: start}, "backward": {goal: goal}}
    closed: dict = {"forward": set(), "backward": set()}
    seq = count()
    heaps: dict = {"forward": [(0.0, next(seq), start)], "backward": [(0.0, next(seq), goal)]}
    expanded: list = []
    queued: list = [start, goal] if start != goal else [start]
    trace: list = [TraceEvent(PUSH, start, 0.0, 0.0, start, "forward"),
                   TraceEvent(PUSH, goal, 0.0, 0.0, goal, "backward")]
    mu, meet = math.inf, None
    if start == goal:
        mu, meet = 0.0, (start, goal)
        trace.append(TraceEvent(MEET, goal, 0.0, 0.0, start, "forward"))

    def top(side: str) -> float:
        heap = heaps[side]
        while heap and (heap[0][2] in closed[side] or heap[0][0] > g[side][heap[0][2]]):
            heapq.heappop(heap)  # stale entries
        return heap[0][0] if heap else math.inf

    def open_of(side: str) -> frozenset:
        return frozenset(n for d, _s, n in heaps[side] if n not in closed[side] and d == g[side][n])

    def finish(**fields: Any) -> SearchResult:
        return SearchResult(
            expanded=expanded, queued=queued, distance=view(g_graph, g["forward"]), algorithm="bidirectional",
            trace=tuple(trace), open=open_of("forward"), closed=frozenset(closed["forward"]),
            extra={"open_backward": open_of("backward"), "closed_backward": frozenset(closed["backward"])},
            **fields)

    while True:
        top_f, top_b = top("forward"), top("backward")
        if top_f + top_b >= mu or not (heaps["forward"] and heaps["backward"]):
            break
        if limit is not None and len(expanded) >= limit:
            return finish(path=[], cost=math.inf, found=False, reason=STOPPED,
                          message=_stopped_message(len(expanded), goal))
        side = "forward" if top_f <= top_b else "backward"
        other_side = sides[1 - sides.index(side)]
        g_s, g_o = g[side], g[other_side]
        d, _s, node = heapq.heappop(heaps[side])
        closed[side].add(node)
        expanded.append(node)
        trace.append(TraceEvent(EXPAND, node, d, 0.0, parent[side][node], side))
        for other, w in nbrs[side](node):
            new_g = d + check_weight(node, other, w) if side == "forward" else d + check_weight(other, node, w)
            if other not in closed[side] and new_g < g_s.get(other, math.inf) - EPS * new_g:
                kind = UPDATE if other in g_s else PUSH
                if kind == PUSH and other not in g_o:
                    queued.append(other)
                g_s[other] = new_g
                parent[side][other] = node
                heapq.heappush(heaps[side], (new_g, next(seq), other))
                trace.append(TraceEvent(kind, other, new_g, 0.0, node, side))
            if other in g_o and new_g + g_o[other] < mu:
                mu = new_g + g_o[other]
                meet = (node, other) if side == "forward" else (other, node)
                trace.append(TraceEvent(MEET, other, mu, 0.0, node, side))

    if meet is None:
        return finish(path=[], cost=math.inf, found=False, reason=UNREACHABLE,
                      message=f"the goal {goal!r} cannot be reached from the start {start!r}: "
                      f"one of the two searches exhausted its nodes")
    x, y = meet
    back = walk_back(parent["backward"], y)[::-1]
    path = walk_back(parent["forward"], x) + (back[1:] if x == y else back)
    return finish(path=path, cost=mu, found=True)
