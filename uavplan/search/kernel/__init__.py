"""The compiled grid search (numba): A* and Dijkstra on 2D and 3D occupancy arrays.

Public names: :func:`grid_astar`, :func:`grid_dijkstra` (same routes, costs and expansion
order as the reference searches of :mod:`uavplan.search`; the trace is optional) and
:func:`grid_jps` / :class:`JumpPointGrid` (jump point search, 2D 8-connected: the same least
cost, found by expanding far fewer cells).
"""

from uavplan.search.kernel.grid import grid_astar, grid_dijkstra
from uavplan.search.kernel.jps import JumpPointGrid, grid_jps

__all__ = ["JumpPointGrid", "grid_astar", "grid_dijkstra", "grid_jps"]
