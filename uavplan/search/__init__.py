"""Generic graph searches: the thesis's Grassfire, Dijkstra and A*, and the compiled grid search.

All take a graph (a :class:`~uavplan.world.GridGraph`, a networkx graph, a roadmap, any
neighbours function) and return a :class:`SearchResult` with the route and the exploration
trace (``path``, ``cost``, ``found``, ``reason`` code, ``message``, ``expanded``, ``queued``,
``distance``, ``n_expanded``). Nothing here knows about drones: one drone's route under its
flight limits is :mod:`uavplan.route`.

Public names: :func:`grassfire`, :func:`dijkstra`, :func:`astar` (reference, any graph);
:func:`grid_astar`, :func:`grid_dijkstra` (compiled, occupancy arrays); :func:`grid_jps`,
:class:`JumpPointGrid` (compiled jump point search, 2D 8-connected, the same least cost);
:func:`voxel_jps`, :class:`VoxelJumpPointGrid` (the same on 3D 26-connected voxel maps);
:class:`LandmarkGrid` (compiled A* with landmarks on a map prepared once, 2D and 3D, the same
least cost); :func:`grid_distances` (least costs from one cell to every cell);
:data:`HEURISTICS`, :func:`zero`, :func:`manhattan`, :func:`euclidean`, :func:`octile`,
:func:`chebyshev`, :func:`scaled`; :func:`admissible_on`, :data:`ADMISSIBLE_ON`,
:func:`inadmissible_nodes`, :func:`exact_costs_to` (is a heuristic admissible?);
:func:`differential_heuristic`, :func:`farthest_first` (landmarks, readable);
:class:`SearchResult`, :class:`TraceEvent`; :func:`line_of_sight` (exact, between cell centres
of a 2D or 3D occupancy array, :data:`CORNER_RULES`); :func:`theta_star`, :func:`lazy_theta_star`
(any-angle routes on occupancy grids, :data:`ANY_ANGLE`); :func:`jump_point_search` (readable,
traced jump point search, :data:`JUMP_POINT`).

For teaching, :func:`run_search` runs any of :data:`ALGORITHMS` (grassfire, bfs, dfs, greedy,
dijkstra, astar, weighted_astar, bidirectional; on occupancy grids also :data:`ANY_ANGLE`'s theta
and lazy_theta, and on 8-connected 2D grids :data:`JUMP_POINT`'s jps) with one event trace, and
:func:`replay` turns its result into a :class:`Replay` whose ``at(k)`` is the :class:`Snapshot` after
``k`` expansions.

>>> import numpy as np
>>> from uavplan.search import astar
>>> from uavplan.world import GridGraph
>>> blocked = np.zeros((10, 10), bool); blocked[2:8, 5] = True
>>> astar(GridGraph(blocked, 4), (0, 0), (9, 9), "manhattan").cost
18.0
"""

from uavplan.search.astar import astar
from uavplan.search.differential import differential_heuristic, farthest_first
from uavplan.search.dijkstra import dijkstra
from uavplan.search.grassfire import grassfire
from uavplan.search.heuristics import (
    ADMISSIBLE_ON,
    HEURISTICS,
    admissible_on,
    chebyshev,
    euclidean,
    exact_costs_to,
    inadmissible_nodes,
    manhattan,
    octile,
    scaled,
    zero,
)
from uavplan.search.jump_point import JUMP_POINT, jump_point_search
from uavplan.search.kernel.grid import grid_astar, grid_dijkstra, grid_distances
from uavplan.search.kernel.jps import JumpPointGrid, grid_jps
from uavplan.search.kernel.jps3d import VoxelJumpPointGrid, voxel_jps
from uavplan.search.kernel.landmarks import LandmarkGrid
from uavplan.search.line_of_sight import CORNER_RULES, line_of_sight
from uavplan.search.replay import Replay, Snapshot, replay
from uavplan.search.result import SearchResult, TraceEvent
from uavplan.search.teaching import ALGORITHMS, run_search
from uavplan.search.theta import ANY_ANGLE, lazy_theta_star, theta_star

__all__ = [
    "ADMISSIBLE_ON", "ALGORITHMS", "ANY_ANGLE", "CORNER_RULES", "HEURISTICS", "JUMP_POINT", "JumpPointGrid",
    "LandmarkGrid", "Replay", "SearchResult", "Snapshot", "TraceEvent", "VoxelJumpPointGrid",
    "admissible_on", "astar", "chebyshev",
    "differential_heuristic", "dijkstra", "euclidean", "exact_costs_to", "farthest_first", "grassfire", "grid_astar",
    "grid_dijkstra", "grid_distances", "grid_jps",
    "inadmissible_nodes", "jump_point_search",
    "lazy_theta_star", "line_of_sight", "manhattan", "octile", "replay", "run_search", "scaled", "theta_star",
    "voxel_jps", "zero",
]
