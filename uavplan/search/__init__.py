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
from uavplan.search.check import check_route, separation_problems
from uavplan.search.dijkstra import dijkstra
from uavplan.search.grassfire import grassfire
from uavplan.search.grid import GridGraph, neighbour_offsets
from uavplan.search.heuristics import HEURISTICS, euclidean, manhattan, octile, zero
from uavplan.search.kernel import grid_astar, grid_dijkstra
from uavplan.search.result import SearchResult
from uavplan.search.voxel import VoxelRoute, plain_astar, plan_route

__all__ = [
    "HEURISTICS", "GridGraph", "SearchResult", "VoxelRoute", "astar", "check_route", "dijkstra", "euclidean",
    "grassfire", "grid_astar", "grid_dijkstra", "manhattan", "neighbour_offsets", "octile", "plain_astar", "plan_route",
    "separation_problems", "zero",
]
