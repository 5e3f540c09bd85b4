"""The compiled grid search (numba): A* and Dijkstra on 2D and 3D occupancy arrays.

Public names: :func:`grid_astar`, :func:`grid_dijkstra` (same routes, costs and expansion
order as the reference searches of :mod:`uavplan.search`; the trace is optional),
:func:`grid_distances` (the least cost from one cell to every cell), :func:`grid_jps` /
:class:`JumpPointGrid` (jump point search, 2D 8-connected: the same least cost, found by
expanding far fewer cells), :func:`voxel_jps` / :class:`VoxelJumpPointGrid` (jump point search
on 3D 26-connected voxel maps: the same least cost) and :class:`LandmarkGrid` (A* with landmarks on a map prepared
once, 2D and 3D: the same least cost, far fewer cells expanded).
"""

from uavplan.search.kernel.grid import grid_astar, grid_dijkstra, grid_distances
from uavplan.search.kernel.jps import JumpPointGrid, grid_jps
from uavplan.search.kernel.jps3d import VoxelJumpPointGrid, voxel_jps
from uavplan.search.kernel.landmarks import LandmarkGrid

__all__ = ["JumpPointGrid", "LandmarkGrid", "VoxelJumpPointGrid", "grid_astar", "grid_dijkstra", "grid_distances",
           "grid_jps", "voxel_jps"]
