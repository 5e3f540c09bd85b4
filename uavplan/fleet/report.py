"""What the fleet planner returns: one plan or one failure per drone, keyed by drone id.

Reibán 2021, Fig. 47 and 50: the planner answers in finite time with routes, or with a
failure report that names the drone. Here a failure never shifts another drone's route
(the original dropped a failed route from its list, so later routes went to the wrong
drone): every result is stored under its own drone's id.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any

from uavplan.constraints import FlightLimits
from uavplan.world.rooms import DroneId


class Reason(StrEnum):
    """Why a drone got no route."""

    #: its start or goal pad is not on the room's floor
    OUTSIDE_ROOM = "outside_room"
    #: an obstacle sits on its pad or in its climb or descent column
    PAD_BLOCKED = "pad_blocked"
    #: its pad is another drone's pad, or too close to it for the separation
    PAD_CONFLICT = "pad_conflict"
    #: no route exists in the room under the limits, whatever the other drones do
    NO_ROUTE = "no_route"
    #: a route exists in the room, but the routes of the drones planned before it close it
    BLOCKED_BY_EARLIER_ROUTES = "blocked_by_earlier_routes"


@dataclass(frozen=True)
class DronePlan:
    """A planned route (Reibán 2021, Fig. 44-46).

    Attributes
    ----------
    drone_id : int or str
    start_cell, goal_cell : (i, j)
        Pads [voxels].
    route : tuple of (i, j, k)
        Every voxel from the start pad up, across and down to the goal pad.
    waypoints_m : tuple of (x, y, z)
        The flown points [m], collinear steps merged; first and last on the floor.
    length_m : float
        Flown length, floor to floor [m] (sum of the straight segments).
    climb_m, cruise_m, descent_m : float
        Its parts: the climb to the take-off layer, the cruise, the final descent [m].
    node_count_length_m : float
        The thesis's convention: number of route voxels times the voxel size [m]
        (equal to ``length_m`` for 6-connected routes).
    moves : int
        Voxel steps of the route (``len(route) - 1``).
    predicted_time_s : float
        The flight time of its SDK mission, from ``command`` to the reply of ``land``
        (:func:`uavplan.fleet.flight_time.predicted_time_s`: compact style, a Tello's 0.8 m
        take-off) [s], for every strategy; for the time-aware ones plus the time its schedule
        makes it wait.
    connectivity : int
        Moves used by the cruise search.
    n_expanded : int
        Voxels the cruise search expanded.
    """

    drone_id: DroneId
    start_cell: tuple[int, int]
    goal_cell: tuple[int, int]
    route: tuple[tuple[int, int, int], ...]
    waypoints_m: tuple[tuple[float, float, float], ...]
    length_m: float
    climb_m: float
    cruise_m: float
    descent_m: float
    node_count_length_m: float
    moves: int
    predicted_time_s: float
    connectivity: int = 6
    n_expanded: int = 0

    status = "planned"
    ok = True


@dataclass(frozen=True)
class DroneFailure:
    """A drone that got no route, and why.

    Attributes
    ----------
    drone_id : int or str
    reason : Reason
    message : str
        Names the drone and what blocks it.
    start_cell, goal_cell : (i, j)
    cell : tuple or None
        The pad or voxel at fault, when there is one.
    blocking : tuple
        Ids of the drones whose routes or pads are in the way.
    """

    drone_id: DroneId
    reason: Reason
    message: str
    start_cell: tuple[int, int]
    goal_cell: tuple[int, int]
    cell: tuple | None = None
    blocking: tuple = ()

    status = "failed"
    ok = False


@dataclass(frozen=True)
class ConnectivityComparison:
    """How much shorter and faster diagonal moves are than the thesis's 6-connected ones.

    Both plans use the same room, limits and order; the totals count only drones planned
    under both. ``per_drone`` maps id -> ``{"length_m", "baseline_length_m", "time_s",
    "baseline_time_s"}``.
    """

    connectivity: int
    baseline_connectivity: int
    per_drone: dict
    length_m: float
    baseline_length_m: float
    time_s: float
    baseline_time_s: float

    @property
    def shorter_percent(self) -> float:
        """Total length saved, in percent of the 6-connected total."""
        return 100.0 * (1.0 - self.length_m / self.baseline_length_m) if self.baseline_length_m else 0.0

    @property
    def faster_percent(self) -> float:
        """Total predicted flight time saved, in percent of the 6-connected total."""
        return 100.0 * (1.0 - self.time_s / self.baseline_time_s) if self.baseline_time_s else 0.0


@dataclass(frozen=True)
class PlanReport:
    """Plans and failures of a fleet, keyed by drone id (in the order the drones were given).

    Attributes
    ----------
    results : dict
        drone id -> :class:`DronePlan` or :class:`DroneFailure`.
    order : tuple
        The order the drones were planned in (earlier routes are obstacles for later ones).
    limits : FlightLimits
    voxel_size : float
    room_name : str
    orders_tried : int
        How many orders the planner tried (1 without the order search).
    comparison : ConnectivityComparison or None
        For 18/26-connected plans: against 6-connected moves.
    planning_time_s : float
        Wall-clock time of the planning [s] (measured, for information).
    voxel_map : VoxelMap or None
        The room the routes were planned in.
    strategy : str
        ``"sequential"`` (the thesis's method: routes without time, flown at once), or a
        time-aware one, ``"prioritized"`` or ``"cbs"``, whose separation depends on the drones
        keeping their schedules.
    schedules : dict
        drone id -> :class:`~uavplan.fleet.spacetime.TimedRoute` of every planned drone under the
        step-timing model: for the time-aware strategies the schedule the drones must keep; for
        ``"sequential"`` the times of a flight without waiting (for comparison only).
    optimal : bool
        The sum of arrival times is proved least on the discretised model (CBS only).
    message : str
        What the strategy did (for CBS: whether a limit stopped it, and what it returned).
    stats : dict
        Counters of the search (nodes, states expanded, orders tried, lower bound ...).
    tick_s : float or None
        Seconds per tick of the step-timing model of ``schedules``.
    """

    results: dict
    order: tuple
    limits: FlightLimits
    voxel_size: float
    room_name: str = ""
    orders_tried: int = 1
    comparison: ConnectivityComparison | None = None
    planning_time_s: float = 0.0
    voxel_map: Any = field(default=None, repr=False)
    strategy: str = "sequential"
    schedules: dict = field(default_factory=dict)
    optimal: bool = False
    message: str = ""
    stats: dict = field(default_factory=dict)
    tick_s: float | None = None

    @property
    def time_aware(self) -> bool:
        """True when the routes are separated only if the drones keep their schedules."""
        return self.strategy != "sequential"

    @property
    def sum_of_costs_s(self) -> float:
        """Sum of the planned drones' arrival times under the step-timing model [s]."""
        return round(sum(s.arrival_s for s in self.schedules.values()), 9)

    @property
    def makespan_s(self) -> float:
        """Latest arrival under the step-timing model [s]."""
        return max((s.arrival_s for s in self.schedules.values()), default=0.0)

    def __getitem__(self, drone_id: Any) -> DronePlan | DroneFailure:
        return self.results[drone_id]

    def __iter__(self):
        return iter(self.results.values())

    def __len__(self) -> int:
        return len(self.results)

    @property
    def plans(self) -> dict:
        """drone id -> DronePlan, for the drones that got a route."""
        return {k: r for k, r in self.results.items() if r.ok}

    @property
    def failures(self) -> dict:
        """drone id -> DroneFailure."""
        return {k: r for k, r in self.results.items() if not r.ok}

    @property
    def all_planned(self) -> bool:
        return not self.failures

    @property
    def total_length_m(self) -> float:
        return round(sum(p.length_m for p in self.plans.values()), 9)

    @property
    def total_time_s(self) -> float:
        return round(sum(p.predicted_time_s for p in self.plans.values()), 9)

    @property
    def routes(self) -> dict:
        """drone id -> voxel route of the planned drones."""
        return {k: p.route for k, p in self.plans.items()}


def format_report(report: PlanReport) -> str:
    """The report as a text table, one row per drone, then the failures with their reasons."""
    vm = report.voxel_map
    size = "" if vm is None else f" ({' x '.join(map(str, vm.shape))} voxels of {vm.voxel_size:g} m)"
    lines = [f"room {report.room_name or '(unnamed)'}{size}; limits {report.limits.name!r}; "
             f"{report.limits.connectivity}-connected moves"]
    header = f"{'drone':<10} {'status':<8} {'moves':>5} {'length [m]':>10} {'time [s]':>9}"
    lines += [header, "-" * len(header)]
    for k, r in report.results.items():
        if r.ok:
            lines.append(f"{k!s:<10} {'planned':<8} {r.moves:>5} {r.length_m:>10.2f} {r.predicted_time_s:>9.1f}")
        else:
            lines.append(f"{k!s:<10} {'FAILED':<8} {'-':>5} {'-':>10} {'-':>9}")
    if report.failures:
        lines.append("failures:")
        lines += [f"  drone {k!s}: {f.reason} - {f.message}" for k, f in report.failures.items()]
    lines.append(f"{len(report.plans)} of {len(report)} drones planned; total {report.total_length_m:.2f} m, "
                 f"{report.total_time_s:.1f} s of flight at {report.limits.cruise_speed_m_s:g} m/s cruise; order "
                 f"{', '.join(map(str, report.order))} ({report.orders_tried} tried); "
                 f"planned in {report.planning_time_s:.2f} s")
    c = report.comparison
    if c is not None:
        lines.append(f"{c.connectivity}-connected moves: {c.length_m:.2f} m and {c.time_s:.1f} s for the "
                     f"{len(c.per_drone)} drones planned both ways, against {c.baseline_length_m:.2f} m and "
                     f"{c.baseline_time_s:.1f} s with 6 moves ({c.shorter_percent:.1f} % shorter, "
                     f"{c.faster_percent:.1f} % faster)")
    return "\n".join(lines)
