"""The compiled grid search (numba): A* and Dijkstra on 2D and 3D occupancy arrays.

Public names: :func:`grid_astar`, :func:`grid_dijkstra`. Same routes, costs and expansion
order as the reference searches of :mod:`uavplan.search`; the trace is optional.
"""

from uavplan.search.kernel.grid import grid_astar, grid_dijkstra

__all__ = ["grid_astar", "grid_dijkstra"]
