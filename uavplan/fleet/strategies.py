"""One entry point for the three fleet strategies, all answering with the same :class:`PlanReport`.

``"sequential"``
    The thesis's method (Reibán 2021, section VI-C): drone by drone, every earlier route a
    permanent obstacle (:func:`uavplan.fleet.planner.plan_fleet`); flown all at once from
    ``t = 0``.
``"prioritized"``
    Drone by drone in space and time, against a reservation table of the earlier timed
    paths, with bounded retries of other orders (:mod:`uavplan.fleet.prioritized`).
``"cbs"``
    Conflict-based search, least sum of arrival times on the discretised model, within a
    time and node limit (:mod:`uavplan.fleet.cbs`).

The report is a :class:`TimedPlanReport`: issue 4's :class:`PlanReport` (one
:class:`DronePlan` or :class:`DroneFailure` per drone) plus each planned drone's schedule
(:class:`~uavplan.fleet.timed.TimedRoute`), the strategy, whether the plan is proved
optimal and what happened. A :class:`DronePlan` of a timed strategy has the voxels it
visits as ``route`` and its arrival time under the timing model
(:func:`~uavplan.fleet.timed.step_timing`) as ``predicted_time_s``.

Bad input is an error naming the drones, for every strategy: repeated ids, more drones
than free floor cells, a pad outside the room or on an obstacle, two drones on one pad
(or on pads closer than the separation).

Examples
--------
The thesis's environment 3 (crossing routes) with every drone held in one cruise layer:

>>> from uavplan.constraints import FlightLimits
>>> from uavplan.world.voxel_map import VoxelMap
>>> room = VoxelMap.from_voxels((6, 6, 4), [], 0.5)
>>> crossing = [(1, (0, 0), (5, 5)), (2, (0, 2), (5, 3)), (3, (0, 3), (5, 2)), (4, (0, 5), (5, 0))]
>>> one_layer = FlightLimits(name="one-layer", takeoff_height_m=1.0, min_height_m=1.0, max_height_m=1.25)
>>> len(plan_fleet_timed(room, crossing, one_layer, strategy="sequential").plans)
1
>>> r = plan_fleet_timed(room, crossing, one_layer, strategy="cbs")
>>> r.all_planned, r.optimal, r.sum_of_costs_s, r.makespan_s
(True, True, 73.0, 20.0)
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field, fields
from typing import Any

from uavplan.constraints import FlightLimits, get_limits
from uavplan.errors import CellError, InvalidInputError
from uavplan.fleet.report import DroneFailure, DronePlan, PlanReport, Reason
from uavplan.fleet.spacetime import FleetSolution, VoxelProblem
from uavplan.fleet.spacetime_astar import MAX_EXPANSIONS
from uavplan.fleet.timed import StepTiming, TimedRoute, TimedWaypoint, timed_route_from_route, waypoint_point
from uavplan.fleet.waypoints import polyline_length, route_waypoints
from uavplan.world.rooms import DroneTask, check_unique_ids

STRATEGIES = ("sequential", "prioritized", "cbs")


@dataclass(frozen=True)
class TimedPlanReport(PlanReport):
    """A :class:`PlanReport` with the drones' schedules.

    Attributes
    ----------
    strategy : str
        ``"sequential"``, ``"prioritized"`` or ``"cbs"``.
    schedules : dict
        drone id -> :class:`~uavplan.fleet.timed.TimedRoute` of every planned drone.
    optimal : bool
        The sum of arrival times is proved least on the discretised model (CBS only).
    message : str
        What the strategy did (for CBS: whether a limit stopped it, and what it returned).
    stats : dict
        Counters of the search (nodes, states expanded, orders tried, lower bound ...).
    tick_s : float
        Seconds per tick of the timing model.
    """

    strategy: str = "sequential"
    schedules: dict = field(default_factory=dict)
    optimal: bool = False
    message: str = ""
    stats: dict = field(default_factory=dict)
    tick_s: float = 1.0

    @property
    def sum_of_costs_s(self) -> float:
        """Sum of the planned drones' arrival times [s]."""
        return round(sum(s.arrival_s for s in self.schedules.values()), 9)

    @property
    def makespan_s(self) -> float:
        """Latest arrival [s]."""
        return max((s.arrival_s for s in self.schedules.values()), default=0.0)


def plan_fleet_timed(voxel_map: Any, drones: Iterable[Any], limits: FlightLimits | str = "tello", *,
                     strategy: str = "cbs", connectivity: int | None = None, order: Sequence[Any] | None = None,
                     try_orders: int = 10, seed: int = 0, time_limit_s: float = 10.0, node_limit: int = 20_000,
                     max_expansions: int = MAX_EXPANSIONS, timing: StepTiming | None = None) -> TimedPlanReport:
    """Plan a fleet with one of :data:`STRATEGIES` (see the module notes).

    Parameters
    ----------
    voxel_map : VoxelMap
    drones : iterable of DroneTask, dicts or ``(id, start_cell, goal_cell)``
    limits : FlightLimits or {"tello", "thesis"}
    strategy : {"sequential", "prioritized", "cbs"}
    connectivity : int, optional
        6, 18 or 26 (default ``limits.connectivity``).
    order : sequence of ids, optional
        Planning order (sequential, prioritized; CBS's prioritized start).
    try_orders : int
        Other orders to try when some drones fail (sequential, prioritized).
    seed : int
        Seeds the random orders.
    time_limit_s, node_limit : float, int
        CBS's limits, the prioritized start included (checked between CBS nodes, so a search
        may overrun by one node); the prioritized strategy stops trying orders after
        ``time_limit_s``, CBS's prioritized start after half of it.
    max_expansions : int
        Bound on each space-time search.
    timing : StepTiming, optional
        The timing model (default :func:`~uavplan.fleet.timed.step_timing`).

    Returns
    -------
    TimedPlanReport

    Raises
    ------
    InvalidInputError, CellError
        Unknown strategy, bad drones (see the module notes), limits that do not fit the room.
    """
    t0 = time.perf_counter()
    if strategy not in STRATEGIES:
        raise InvalidInputError(f"unknown strategy {strategy!r}; choose one of {', '.join(STRATEGIES)}")
    limits = get_limits(limits)
    if connectivity is not None:
        limits = limits.with_connectivity(connectivity)
    tasks = [DroneTask.coerce(d) for d in drones]
    validate_drones(voxel_map, tasks, limits)
    ids = [t.id for t in tasks]
    if order is not None and (len(order) != len(ids) or set(map(repr, order)) != set(map(repr, ids))):
        raise InvalidInputError(f"order {list(order)} must list every drone id exactly once: {ids}")
    if strategy == "sequential":
        return _sequential(voxel_map, tasks, limits, order, try_orders, seed, timing, t0)
    problem = VoxelProblem(voxel_map, tasks, limits, timing=timing)
    index = [ids.index(k) for k in order] if order is not None else None
    if strategy == "prioritized":
        from uavplan.fleet.prioritized import prioritized

        solution = prioritized(problem, index, try_orders=try_orders, seed=seed, max_expansions=max_expansions,
                               time_limit_s=time_limit_s)
    else:
        from uavplan.fleet.cbs import cbs
        from uavplan.fleet.prioritized import prioritized

        # the conflict-free plan CBS falls back on: prioritized planning with half the budget for its orders
        start = prioritized(problem, index, try_orders=try_orders, seed=seed, max_expansions=max_expansions,
                            time_limit_s=time_limit_s / 2)
        solution = cbs(problem, time_limit_s=max(0.0, time_limit_s - (time.perf_counter() - t0)),
                       node_limit=node_limit, max_expansions=max_expansions, incumbent=start)
    return report_from_solution(problem, tasks, solution, strategy, time.perf_counter() - t0)


def validate_drones(voxel_map: Any, tasks: Sequence[DroneTask], limits: FlightLimits) -> None:
    """Raise naming the drones when the fleet cannot be planned at all (see the module notes)."""
    check_unique_ids(tasks)
    nx, ny, _nz = voxel_map.shape
    floor_free = int((~voxel_map.blocked[:, :, 0]).sum())
    if len(tasks) > floor_free:
        raise InvalidInputError(
            f"{len(tasks)} drones ({', '.join(repr(t.id) for t in tasks)}) but the room {voxel_map.describe()} "
            f"has only {floor_free} free floor cells for their pads")
    for t in tasks:
        for role, pad in (("start", t.start_cell), ("goal", t.goal_cell)):
            if len(pad) != 2:
                raise CellError(f"drone {t.id!r}: its {role} pad must be a floor cell (i, j), got {pad}", tuple(pad))
            i, j = pad
            if not (0 <= i < nx and 0 <= j < ny):
                raise CellError(f"drone {t.id!r}: its {role} pad {tuple(pad)} is outside the room's floor "
                                f"of {nx} x {ny} voxels", tuple(pad))
            if voxel_map.blocked[i, j, 0]:
                raise CellError(f"drone {t.id!r}: its {role} pad {tuple(pad)} is on an obstacle", tuple(pad))
    rh, _rv = limits.separation_voxels(voxel_map.voxel_size)
    for role in ("start_cell", "goal_cell"):
        for a, b in itertools.combinations(tasks, 2):
            pa, pb = getattr(a, role), getattr(b, role)
            gap = max(abs(pa[0] - pb[0]), abs(pa[1] - pb[1]))
            what = role.split("_")[0]
            if gap == 0:
                raise InvalidInputError(f"drones {a.id!r} and {b.id!r} have the same {what} pad {tuple(pa)}")
            if gap <= rh:
                raise InvalidInputError(
                    f"drones {a.id!r} and {b.id!r}: their {what} pads {tuple(pa)} and {tuple(pb)} are closer than "
                    f"the separation of {limits.separation_horizontal_m} m")


def _sequential(voxel_map: Any, tasks: list, limits: FlightLimits, order: Any, try_orders: int, seed: int,
                timing: StepTiming | None, t0: float) -> TimedPlanReport:
    from uavplan.fleet.planner import plan_fleet

    base = plan_fleet(voxel_map, tasks, limits, order=order, try_orders=try_orders, seed=seed, compare=False)
    schedules = {k: timed_route_from_route(k, p.route, voxel_map, limits, timing) for k, p in base.plans.items()}
    fields_ = {f.name: getattr(base, f.name) for f in fields(PlanReport)}
    fields_["planning_time_s"] = time.perf_counter() - t0
    n_failed = len(base.failures)
    message = ("the thesis's method: routes planned one after the other, each a permanent obstacle, "
               f"flown at once from t = 0; {len(base.plans)} of {len(tasks)} drones planned"
               + (f", {n_failed} failed" if n_failed else ""))
    return TimedPlanReport(**fields_, strategy="sequential", schedules=schedules, optimal=False, message=message,
                           stats={"orders_tried": base.orders_tried}, tick_s=_tick(voxel_map, limits, timing))


def _tick(voxel_map: Any, limits: FlightLimits, timing: StepTiming | None) -> float:
    from uavplan.fleet.timed import step_timing

    return (timing or step_timing(limits, voxel_map.voxel_size, voxel_map.shape[2])).tick_s


def schedule_from_path(problem: VoxelProblem, path: Any, drone_id: Any) -> TimedRoute:
    """The metre schedule of a space-time path (hovers and waits on the pad merged into holds)."""
    vm, tick = problem.voxel_map, problem.tick_s
    start = path.steps[0][1].src if path.steps else path.parked.src
    out = [TimedWaypoint(0.0, waypoint_point(vm, problem.voxel(start), True), problem.voxel(start), "start")]
    for t0, act in path.steps:
        t = (t0 + act.ticks) * tick
        voxel = problem.voxel(act.dst)
        if act.kind == "wait":
            if out[-1].kind == "hold" and len(out) > 1:
                out[-1] = TimedWaypoint(t, out[-1].point_m, out[-1].voxel, "hold")
            else:
                out.append(TimedWaypoint(t, out[-1].point_m, out[-1].voxel, "hold"))
            continue
        kind = act.kind
        out.append(TimedWaypoint(t, waypoint_point(vm, voxel, problem.is_pad(act.dst)), voxel, kind))
    return TimedRoute(drone_id, tuple(out))


def report_from_solution(problem: VoxelProblem, tasks: Sequence[DroneTask], solution: FleetSolution, strategy: str,
                         planning_time_s: float) -> TimedPlanReport:
    """The :class:`TimedPlanReport` of a space-time solution (plans and failures keyed by drone id).

    ``stats["plan_from"]`` says which search produced the paths (CBS may return the
    prioritized plan it started from).
    """
    vm, limits = problem.voxel_map, problem.limits
    results: dict = {}
    schedules: dict = {}
    for a, task in enumerate(tasks):
        if a in solution.paths:
            schedule = schedule_from_path(problem, solution.paths[a], task.id)
            schedules[task.id] = schedule
            results[task.id] = _plan(task, schedule, vm, problem)
        else:
            results[task.id] = _failure(problem, a, task, solution)
    order = tuple(tasks[a].id for a in solution.order) if solution.order else tuple(t.id for t in tasks)
    return TimedPlanReport(results=results, order=order, limits=limits, voxel_size=vm.voxel_size,
                           room_name=getattr(vm, "name", ""), orders_tried=solution.stats.get("orders_tried", 1),
                           planning_time_s=planning_time_s, voxel_map=vm, strategy=strategy,
                           schedules=schedules, optimal=solution.optimal, message=solution.message,
                           stats={**solution.stats, "plan_from": solution.strategy}, tick_s=problem.tick_s)


def _plan(task: DroneTask, schedule: TimedRoute, vm: Any, problem: VoxelProblem) -> DronePlan:
    route = schedule.voxels
    waypoints = route_waypoints(route, vm) if len(route) > 1 else (schedule.waypoints[0].point_m,)
    length = polyline_length(waypoints)
    flies = len(route) > 1
    climb = vm.layer_height(problem.band.takeoff_layer) if flies else 0.0
    descent = vm.layer_height(problem.band.landing_layer) if flies else 0.0
    return DronePlan(drone_id=task.id, start_cell=tuple(task.start_cell), goal_cell=tuple(task.goal_cell),
                     route=route, waypoints_m=waypoints, length_m=length, climb_m=climb,
                     cruise_m=round(length - climb - descent, 9), descent_m=descent,
                     node_count_length_m=round(len(route) * vm.voxel_size, 9), moves=len(route) - 1,
                     predicted_time_s=schedule.arrival_s, connectivity=problem.limits.connectivity)


def _failure(problem: VoxelProblem, a: int, task: DroneTask, solution: FleetSolution) -> DroneFailure:
    column = problem.column_problem(a)
    if column is not None:
        return DroneFailure(task.id, Reason.PAD_BLOCKED, f"drone {task.id!r}: {column}", tuple(task.start_cell),
                            tuple(task.goal_cell))
    r = solution.failures[a]
    if r.reason == "unreachable":
        return DroneFailure(task.id, Reason.NO_ROUTE, f"drone {task.id!r}: no route from pad {task.start_cell} to "
                            f"pad {task.goal_cell} in this room under the {problem.limits.name!r} limits, "
                            "even alone", tuple(task.start_cell), tuple(task.goal_cell))
    blockers = tuple(r.blockers)
    names = ", ".join(repr(b) for b in blockers) or "(none)"
    why = ("the space-time search hit its state limit" if r.reason == "limit"
           else "the timed paths of the drones planned before it close every way")
    note = f" ({solution.message})" if solution.message and "stopped" in solution.message else ""
    return DroneFailure(task.id, Reason.BLOCKED_BY_EARLIER_ROUTES,
                        f"drone {task.id!r}: {why}; in the way most often: drone(s) {names}{note}",
                        tuple(task.start_cell), tuple(task.goal_cell), blocking=blockers)
