"""Generic graph searches: the thesis's Grassfire, Dijkstra and A*, and the compiled grid search.

All take a graph (a :class:`~uavplan.world.GridGraph`, a networkx graph, a roadmap, any
neighbours function) and return a :class:`SearchResult` with the route and the exploration
trace (``path``, ``cost``, ``found``, ``reason`` code, ``message``, ``expanded``, ``queued``,
``distance``, ``n_expanded``). Nothing here knows about drones: one drone's route under its
flight limits is :mod:`uavplan.route`.

Public names: :func:`grassfire`, :func:`dijkstra`, :func:`astar` (reference, any graph);
:func:`grid_astar`, :func:`grid_dijkstra` (compiled, occupancy arrays);
:data:`HEURISTICS`, :func:`zero`, :func:`manhattan`, :func:`euclidean`, :func:`octile`;
:class:`SearchResult`.

>>> import numpy as np
>>> from uavplan.search import astar
>>> from uavplan.world import GridGraph
>>> blocked = np.zeros((10, 10), bool); blocked[2:8, 5] = True
>>> astar(GridGraph(blocked, 4), (0, 0), (9, 9), "manhattan").cost
18.0
"""

from uavplan.search.astar import astar
from uavplan.search.dijkstra import dijkstra
from uavplan.search.grassfire import grassfire
from uavplan.search.heuristics import HEURISTICS, euclidean, manhattan, octile, zero
from uavplan.search.kernel.grid import grid_astar, grid_dijkstra
from uavplan.search.result import SearchResult

__all__ = [
    "HEURISTICS", "SearchResult", "astar", "dijkstra", "euclidean", "grassfire", "grid_astar", "grid_dijkstra",
    "manhattan", "octile", "zero",
]
