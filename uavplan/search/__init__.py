"""Discrete searches of the thesis: Grassfire, Dijkstra and A*.

All three take a graph (a grid, a roadmap, any neighbours function) and return a
:class:`SearchResult` with the route and the exploration trace.

>>> import numpy as np
>>> from uavplan.search import GridGraph, astar
>>> blocked = np.zeros((10, 10), bool); blocked[2:8, 5] = True
>>> astar(GridGraph(blocked, 4), (0, 0), (9, 9), "manhattan").cost
18.0
"""

from uavplan.search.astar import astar
from uavplan.search.dijkstra import dijkstra
from uavplan.search.grassfire import grassfire
from uavplan.search.grid import GridGraph, neighbour_offsets
from uavplan.search.heuristics import HEURISTICS, euclidean, manhattan, octile, zero
from uavplan.search.result import SearchResult

__all__ = [
    "HEURISTICS", "GridGraph", "SearchResult", "astar", "dijkstra", "euclidean", "grassfire",
    "manhattan", "neighbour_offsets", "octile", "zero",
]
