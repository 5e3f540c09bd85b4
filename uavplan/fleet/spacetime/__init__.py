"""Planning in space and time: the discretised model, its search, its conflict rules and schedules.

Public names: :class:`VoxelProblem`, :class:`GridProblem`, :class:`FleetSolution` (the model),
:func:`spacetime_astar`, :class:`Constraints` (the low-level search), :class:`SeparationRule`,
:class:`VertexSwapRule`, :func:`conflicts_between` (conflicts), :class:`StepTiming`,
:func:`step_timing`, :class:`TimedRoute`, :class:`TimedWaypoint`, :func:`timed_route_from_route`
(schedules in metres and seconds).
"""

from uavplan.fleet.spacetime.conflicts import SeparationRule, VertexSwapRule, conflicts_between
from uavplan.fleet.spacetime.model import FleetSolution, GridProblem, VoxelProblem
from uavplan.fleet.spacetime.schedule import StepTiming, TimedRoute, TimedWaypoint, step_timing, timed_route_from_route
from uavplan.fleet.spacetime.search import Constraints, spacetime_astar

__all__ = [
    "Constraints", "FleetSolution", "GridProblem", "SeparationRule", "StepTiming", "TimedRoute", "TimedWaypoint",
    "VertexSwapRule", "VoxelProblem", "conflicts_between", "spacetime_astar", "step_timing", "timed_route_from_route",
]
