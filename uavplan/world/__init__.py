"""Maps of the world: 2D occupancy grids, polygon rooms, 3D voxel rooms, and file loaders."""

from uavplan.world.movingai import Scenario, load_map, load_scen
from uavplan.world.occupancy_grid import OccupancyGrid

__all__ = ["OccupancyGrid", "Scenario", "load_map", "load_scen"]
