"""uavplan: indoor drone path planning and Tello EDU flight, after Reibán (2021).

The package imports only numpy and networkx at top level; plotting (``uavplan.viz``),
widgets (``uavplan.ui``) and meshes are imported lazily by the modules that need them.

Subpackages
-----------
world       maps: OccupancyGrid (2D), PolygonMap, VoxelMap (3D), file loaders
search      Grassfire, Dijkstra and A* (readable reference and compiled kernel)
decompose   vertical cell decomposition and roadmap
fleet       several drones planned without collisions
mission     routes turned into Tello SDK commands, and their execution
tello       the SDK 2.0 protocol, client, swarm and UDP emulator
telemetry   flight logs, odometry and analysis
viz, ui     figures and notebook widgets (optional extras)
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("uavplan")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0.0.0+unknown"

__all__ = ["__version__"]
