"""uavplan: indoor drone path planning and Tello EDU flight, after Reibán (2021).

The package imports only numpy, networkx, shapely, numba and jsonschema at top level; plotting
(``uavplan.viz``), widgets (``uavplan.ui``), logs (``uavplan.telemetry``) and meshes are imported
lazily by the modules that need them.

Subpackages, bottom to top (each imports only from those above it in this list)
-----------------------------------------------------------------------------
sdk         the Tello SDK 2.0 as data: commands, replies, state, envelope, timing model
world       maps: OccupancyGrid (2D), GridGraph, PolygonMap, VoxelMap (3D), rooms, file loaders
search      Grassfire, Dijkstra and A* (readable reference and compiled kernel)
decompose   vertical cell decomposition and roadmap
route       one drone's route under its flight limits, and its checks
mission     routes turned into Tello SDK commands (pure)
fleet       several drones planned without collisions (sequential, prioritized, CBS)
tello       the UDP client, swarm, state receiver and emulator
flight      missions flown: per-drone state machine, fleet runs, the schedule gate
telemetry   flight logs, odometry and analysis
viz, ui     figures and notebook widgets (optional extras)
cli         the ``uavplan`` command line
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("uavplan")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0.0.0+unknown"

__all__ = ["__version__"]
