"""The bookkeeping of a traced best-first search on grid cells whose parent need not be a neighbour
(Theta*, Lazy Theta*, jump point search): costs, parents, the open list, the closed set, the
event trace and the result, in the order and format of :mod:`uavplan.search.best_first`.

The open list takes the smallest ``f = g + h`` first, then the smaller ``h``, then the first in;
a node reached more cheaply gets a new entry and its old one is skipped when taken off (stale);
an expanded node is never reopened.
"""

from __future__ import annotations

import heapq
import math
from itertools import count
from typing import Any

from uavplan.search.best_first import EPS
from uavplan.search.result import EXPAND, PUSH, STOPPED, UNREACHABLE, UPDATE, SearchResult, TraceEvent


class TracedOpenList:
    """Open list, ``g``, ``parent``, closed set and trace of one search from ``start``."""

    def __init__(self, start: Any, h_start: float, record: bool) -> None:
        self.g: dict = {start: 0.0}
        self.parent: dict = {start: start}
        self.closed: set = set()
        self.expanded: list = []
        self.queued: list = [start]
        self.trace: list = []
        self.record = record
        self._seq = count()
        self.heap: list = [(h_start, h_start, next(self._seq), 0.0, start)]
        if record:
            self.trace.append(TraceEvent(PUSH, start, 0.0, h_start, start))

    def _live(self) -> bool:
        return any(g_n == self.g[n] and n not in self.closed for _f, _h, _s, g_n, n in self.heap)

    def limit_reached(self, max_expansions: int | None) -> bool:
        """Whether ``max_expansions`` nodes were expanded (then the search stops)."""
        return max_expansions is not None and len(self.expanded) >= max_expansions

    def pop(self) -> tuple[Any, float, float] | None:
        """Take the first entry off: ``(node, g, h)``, or None for a stale entry."""
        _f, h_node, _s, g_node, node = heapq.heappop(self.heap)
        if node in self.closed or g_node > self.g[node]:
            return None
        return node, g_node, h_node

    def close(self, node: Any, h_node: float) -> None:
        """Mark ``node`` expanded (its ``g`` and parent as they are now)."""
        self.closed.add(node)
        self.expanded.append(node)
        if self.record:
            self.trace.append(TraceEvent(EXPAND, node, self.g[node], h_node, self.parent[node]))

    def offer(self, node: Any, new_g: float, h: float, parent: Any) -> None:
        """Reach ``node`` from ``parent`` at cost ``new_g``: kept if cheaper than the known cost by
        more than the reference's relative margin."""
        if new_g < self.g.get(node, math.inf) - EPS * new_g:
            known = node in self.g
            if not known:
                self.queued.append(node)
            self.g[node], self.parent[node] = new_g, parent
            heapq.heappush(self.heap, (new_g + h, h, next(self._seq), new_g, node))
            if self.record:
                self.trace.append(TraceEvent(UPDATE if known else PUSH, node, new_g, h, parent))

    def result(self, graph: Any, algorithm: str, extra: dict | None = None, **fields: Any) -> SearchResult:
        """The :class:`SearchResult` with this search's exploration."""
        open_set = frozenset(n for _f, _h, _s, g_n, n in self.heap if g_n == self.g[n] and n not in self.closed)
        return SearchResult(expanded=self.expanded, queued=self.queued, distance=graph.distance_view(self.g),
                            algorithm=algorithm, trace=tuple(self.trace), open=open_set,
                            closed=frozenset(self.closed), extra=extra or {}, **fields)

    def stopped_or_exhausted(self, graph: Any, algorithm: str, start: Any, goal: Any, what: str,
                             extra: dict | None = None) -> SearchResult:
        """The result of a search that did not reach the goal: stopped by its limit with live entries
        left, or else exhausted (``what`` names what it expanded, e.g. ``"cells"``)."""
        if self.heap and self._live():
            return self.result(graph, algorithm, extra, path=[], cost=math.inf, found=False, reason=STOPPED,
                               message=f"the search stopped after {len(self.expanded)} expansions (max_expansions) "
                               f"before reaching the goal {goal!r}")
        return self.result(graph, algorithm, extra, path=[], cost=math.inf, found=False, reason=UNREACHABLE,
                           message=f"the goal {goal!r} cannot be reached from the start {start!r}: "
                           f"the search exhausted the {len(self.expanded)} {what} reachable from the start")
