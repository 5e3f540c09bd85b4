"""Maps of the world: 2D occupancy grids, polygon rooms, 3D voxel rooms, and file loaders.

Public names: :class:`OccupancyGrid` (2D grid maps) and :class:`GridGraph`, the cell graph of a
grid or voxel array (4/8 or 6/18/26 neighbours, no corner cutting; :func:`neighbour_offsets`);
:class:`PolygonMap` (polygon rooms; :class:`PolygonError`); :class:`VoxelMap` (voxel rooms);
:class:`Room` (a voxel room with its drones, each a :class:`DroneTask`); the MovingAI benchmark
readers :func:`load_map`, :func:`load_scen` (:class:`Scenario`), :func:`load_3dmap`, :func:`load_3dscen`
(:class:`VoxelScenario`).
"""

from uavplan.world.grid_graph import GridGraph, neighbour_offsets
from uavplan.world.movingai import Scenario, load_map, load_scen
from uavplan.world.movingai3d import VoxelScenario, load_3dmap, load_3dscen
from uavplan.world.occupancy_grid import OccupancyGrid
from uavplan.world.polygon_map import PolygonError, PolygonMap
from uavplan.world.rooms import DroneTask, Room
from uavplan.world.voxel_map import VoxelMap

__all__ = [
    "DroneTask", "GridGraph", "OccupancyGrid", "PolygonError", "PolygonMap", "Room", "Scenario", "VoxelMap",
    "VoxelScenario", "load_3dmap", "load_3dscen", "load_map", "load_scen", "neighbour_offsets",
]
