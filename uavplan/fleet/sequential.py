"""Routes for several drones, drone by drone (Reibán 2021, section VI-C, Fig. 45-46, Table I).

The thesis's order: the drones are planned one after the other, and every route already
planned becomes an obstacle for the later ones. Here, in addition:

* an earlier route is inflated by :meth:`FlightLimits.separation_voxels` before it
  blocks the later drones, so the separation (0.5 m horizontal, 0.5 m vertical between
  centres) holds for any voxel size, not only for 0.5 m voxels (where no inflation is
  needed: two different voxels are always 0.5 m apart along some axis);
* every drone's pad columns (floor to ceiling, inflated the same way) are reserved: no
  other drone's route comes near them, so a drone never lands into a route crossing its pad;
* a drone that fails gets a :class:`DroneFailure` with a reason and a message that names
  it, the others are still planned, and every result stays under its own drone's id;
* optionally other orders are tried (a bounded number) when the given one fails some drones.

Examples
--------
>>> from uavplan.constraints import THESIS
>>> from uavplan.world.voxel_map import VoxelMap
>>> room = VoxelMap.from_voxels((6, 6, 4), [], 0.5)
>>> report = plan_sequential(room, [(1, (0, 0), (5, 5)), (2, (0, 5), (5, 0))], THESIS)
>>> report[1].length_m, report[2].length_m, report.all_planned
(7.5, 7.5, True)
"""

from __future__ import annotations

import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from uavplan.constraints import FlightLimits, LayerBand
from uavplan.errors import InvalidInputError
from uavplan.fleet.flight_time import predicted_time_s
from uavplan.fleet.order import candidate_orders, score
from uavplan.fleet.report import ConnectivityComparison, DroneFailure, DronePlan, PlanReport, Reason
from uavplan.route import plan as vs
from uavplan.route.waypoints import polyline_length, route_waypoints
from uavplan.world.rooms import DroneTask, check_unique_ids
from uavplan.world.voxel_map import box_dilate


def plan_sequential(voxel_map: Any, drones: Iterable[Any], limits: FlightLimits, *, order: Sequence[Any] | None = None,
                    try_orders: int = 0, seed: int = 0, engine: str = "kernel", compare: bool = True) -> PlanReport:
    """Plan every drone of a room, each route an obstacle for the drones after it (the thesis's method).

    The public entry is :func:`uavplan.fleet.plan_fleet` (``strategy="sequential"``), which
    resolves ``limits`` and the connectivity and documents the parameters.
    """
    t0 = time.perf_counter()
    tasks = [DroneTask.coerce(d) for d in drones]
    check_unique_ids(tasks)
    by_id = {t.id: t for t in tasks}
    base = tuple(by_id) if order is None else _check_order(order, by_id)
    band = limits.layers(voxel_map.voxel_size, voxel_map.shape[2])

    best = _plan_in_order(voxel_map, by_id, base, limits, band, engine)
    tried = 1
    if try_orders and best.order_dependent_failures():
        rng = np.random.default_rng(seed)
        for candidate in candidate_orders(base, best.order_dependent_failures(), try_orders, rng):
            attempt = _plan_in_order(voxel_map, by_id, candidate, limits, band, engine)
            tried += 1
            if score(attempt.results) > score(best.results):
                best = attempt
            if best.all_planned:
                break
    comparison = None
    if compare and limits.connectivity != 6:
        baseline = _plan_in_order(voxel_map, by_id, best.order, limits.with_connectivity(6), band, engine)
        comparison = _compare(best.results, baseline.results, limits.connectivity)
    results = {k: best.results[k] for k in by_id}
    return PlanReport(results=results, order=best.order, limits=limits, voxel_size=voxel_map.voxel_size,
                      room_name=getattr(voxel_map, "name", ""), orders_tried=tried, comparison=comparison,
                      planning_time_s=time.perf_counter() - t0, voxel_map=voxel_map)


def _check_order(order: Sequence[Any], by_id: dict) -> tuple:
    order = tuple(order)
    if sorted(map(repr, order)) != sorted(map(repr, by_id)) or len(set(order)) != len(order):
        raise InvalidInputError(f"order {list(order)} must list every drone id exactly once: {list(by_id)}")
    return order


@dataclass
class _Attempt:
    order: tuple
    results: dict = field(default_factory=dict)

    @property
    def all_planned(self) -> bool:
        return all(r.ok for r in self.results.values())

    def order_dependent_failures(self) -> list:
        """Failures that another order might cure (routes or pads taken by earlier drones)."""
        return [k for k in self.order if not self.results[k].ok
                and self.results[k].reason in (Reason.BLOCKED_BY_EARLIER_ROUTES, Reason.PAD_CONFLICT)]


class _Fleet:
    """The masks of one planning run: reserved pad columns and inflated earlier routes."""

    def __init__(self, voxel_map: Any, limits: FlightLimits, band: LayerBand) -> None:
        self.vm = voxel_map
        self.limits = limits
        self.band = band
        self.rh, self.rv = limits.separation_voxels(voxel_map.voxel_size)
        nx, ny, _ = voxel_map.shape
        self.columns = np.zeros((nx, ny), np.int32)  # how many reserved pads cover each floor cell
        self.pads: dict = {}  # drone id -> its distinct pads
        self.routes_mask = np.zeros(voxel_map.shape, bool)
        self.routes: dict = {}  # drone id -> route array (n, 3)

    # -- pads -------------------------------------------------------------------------------------
    def pad_box(self, pad: tuple) -> tuple[slice, slice]:
        (i, j), r = pad, self.rh
        return slice(max(0, i - r), i + r + 1), slice(max(0, j - r), j + r + 1)

    def reserve(self, drone_id: Any, pads: Iterable[tuple]) -> None:
        pads = tuple(dict.fromkeys(pads))
        self.pads[drone_id] = pads
        for p in pads:
            self.columns[self.pad_box(p)] += 1

    def pad_owners(self, pad: tuple, other_than: Any) -> list:
        """Drones (other than one) whose reserved pad is within the separation of ``pad``."""
        return [k for k, pads in self.pads.items() if k != other_than
                and any(max(abs(a - b) for a, b in zip(p, pad)) <= self.rh for p in pads)]

    def others_columns(self, drone_id: Any) -> np.ndarray:
        """Floor cells reserved by the other drones' pads (2D)."""
        own = np.zeros_like(self.columns)
        for p in self.pads.get(drone_id, ()):
            own[self.pad_box(p)] += 1
        return (self.columns - own) > 0

    # -- routes -----------------------------------------------------------------------------------
    def add_route(self, drone_id: Any, route: Sequence[tuple]) -> None:
        arr = np.asarray(route, dtype=int)
        self.routes[drone_id] = arr
        pad = np.array([self.rh, self.rh, self.rv])
        lo = np.maximum(arr.min(axis=0) - pad, 0)
        hi = np.minimum(arr.max(axis=0) + pad + 1, self.vm.shape)
        window = tuple(slice(a, b) for a, b in zip(lo, hi))
        local = np.zeros(tuple(hi - lo), bool)
        local[tuple((arr - lo).T)] = True
        self.routes_mask[window] |= box_dilate(local, (self.rh, self.rh, self.rv))

    def route_owners(self, voxels: np.ndarray) -> list:
        """Earlier drones whose inflated route blocks one of ``voxels`` (or, with the
        support rule, the voxel below one of them)."""
        voxels = np.asarray(voxels, dtype=int).reshape(-1, 3)
        probes = [voxels] + ([voxels - [0, 0, 1]] if self.limits.support_below else [])
        radius = np.array([self.rh, self.rh, self.rv])
        owners = []
        for k, arr in self.routes.items():
            for p in probes:
                if np.any(np.all(np.abs(p[:, None, :] - arr[None, :, :]) <= radius, axis=2)):
                    owners.append(k)
                    break
        return owners


def _plan_in_order(voxel_map: Any, by_id: dict, order: tuple, limits: FlightLimits, band: LayerBand,
                   engine: str) -> _Attempt:
    attempt = _Attempt(order)
    fleet = _Fleet(voxel_map, limits, band)
    ready = []
    for k in order:
        task = by_id[k]
        failure = _pad_failure(voxel_map, task, band)
        if failure is None:
            failure = _pad_conflict(fleet, task)
        if failure is None:
            fleet.reserve(k, (task.start_cell, task.goal_cell))
            ready.append(k)
        else:
            attempt.results[k] = failure
    for k in ready:
        attempt.results[k] = _plan_one(fleet, by_id[k], engine)
    return attempt


def _pad_failure(voxel_map: Any, task: DroneTask, band: LayerBand) -> DroneFailure | None:
    """Pads outside the room, or obstacles on a pad or in its column (order-independent)."""
    nx, ny, _ = voxel_map.shape
    for role, pad in (("start", task.start_cell), ("goal", task.goal_cell)):
        if not (0 <= pad[0] < nx and 0 <= pad[1] < ny):
            return DroneFailure(task.id, Reason.OUTSIDE_ROOM, f"drone {task.id!r}: its {role} pad {pad} is outside "
                                f"the room's floor of {nx} x {ny} voxels", task.start_cell, task.goal_cell, pad)
    problem = vs.blocked_column_voxel(voxel_map.blocked, task.start_cell, task.goal_cell, band)
    if problem is not None:
        role, voxel, part = problem
        return DroneFailure(task.id, Reason.PAD_BLOCKED, f"drone {task.id!r}: an obstacle blocks its {role} "
                            f"{part} at voxel {voxel}", task.start_cell, task.goal_cell, voxel)
    return None


def _pad_conflict(fleet: _Fleet, task: DroneTask) -> DroneFailure | None:
    """A pad that is, or is within the separation of, a pad of a drone earlier in the order."""
    for role, pad in (("start", task.start_cell), ("goal", task.goal_cell)):
        owners = fleet.pad_owners(pad, task.id)
        if owners:
            return DroneFailure(
                task.id, Reason.PAD_CONFLICT, f"drone {task.id!r}: its {role} pad {pad} is a pad of drone(s) "
                f"{_names(owners)}, earlier in the planning order, or closer to one than the separation of "
                f"{fleet.limits.separation_horizontal_m:g} m", task.start_cell, task.goal_cell, pad, tuple(owners))
    return None


def _plan_one(fleet: _Fleet, task: DroneTask, engine: str) -> DronePlan | DroneFailure:
    vm, limits = fleet.vm, fleet.limits
    columns = fleet.others_columns(task.id)[:, :, None] if limits.reserve_pad_columns else np.zeros((1, 1, 1), bool)
    extra = fleet.routes_mask | columns
    r = vs.plan_route(vm, task.start_cell, task.goal_cell, limits, extra_blocked=extra, engine=engine)
    if r.found:
        fleet.add_route(task.id, r.path)
        return make_plan(task, r, vm, limits)
    k = task.id
    if r.reason == vs.COLUMN_BLOCKED:  # only earlier routes can be there: pads were checked before
        owners = fleet.route_owners(np.array([r.cell]))
        return DroneFailure(k, Reason.BLOCKED_BY_EARLIER_ROUTES, f"drone {k!r}: {r.message}, by the route(s) of "
                            f"drone(s) {_names(owners)}", task.start_cell, task.goal_cell, r.cell, tuple(owners))
    free_of_routes = vs.plan_route(vm, task.start_cell, task.goal_cell, limits,
                                   extra_blocked=np.broadcast_to(columns, vm.shape), engine=engine)
    if free_of_routes.found:
        owners = fleet.route_owners(np.array(free_of_routes.path))
        return DroneFailure(k, Reason.BLOCKED_BY_EARLIER_ROUTES, f"drone {k!r}: no route left by the drones planned "
                            f"before it; the route of drone(s) {_names(owners)} close(s) the way it would take",
                            task.start_cell, task.goal_cell, blocking=tuple(owners))
    band = r.band
    where = (f"from pad {task.start_cell} to pad {task.goal_cell} between layers {band.min_layer} and {band.max_layer} "
             f"({vm.layer_height(band.min_layer):g}-{vm.layer_height(band.max_layer):g} m)")
    if limits.reserve_pad_columns:
        bare = vs.plan_route(vm, task.start_cell, task.goal_cell, limits, engine=engine)
        if bare.found:
            pads = {(int(i), int(j)) for i, j, _ in bare.path}
            owners = [o for p in pads for o in fleet.pad_owners(p, k)]
            owners = list(dict.fromkeys(owners))
            return DroneFailure(k, Reason.NO_ROUTE, f"drone {k!r}: no route {where}: the reserved pad columns of "
                                f"drone(s) {_names(owners)} close the way", task.start_cell, task.goal_cell,
                                blocking=tuple(owners))
    return DroneFailure(k, Reason.NO_ROUTE, f"drone {k!r}: no route {where} in this room under the "
                        f"{limits.name!r} limits", task.start_cell, task.goal_cell)


def make_plan(task: DroneTask, r: vs.VoxelRoute, voxel_map: Any, limits: FlightLimits) -> DronePlan:
    """A :class:`DronePlan` from a found constrained route."""
    v = voxel_map.voxel_size
    waypoints = route_waypoints(r.path, voxel_map)
    length = polyline_length(waypoints)
    climb = voxel_map.layer_height(r.band.takeoff_layer)
    descent = voxel_map.layer_height(r.band.landing_layer)
    return DronePlan(
        drone_id=task.id, start_cell=tuple(task.start_cell), goal_cell=tuple(task.goal_cell), route=r.path,
        waypoints_m=waypoints, length_m=length, climb_m=climb, cruise_m=round(length - climb - descent, 9),
        descent_m=descent, node_count_length_m=round(len(r.path) * v, 9), moves=len(r.path) - 1,
        predicted_time_s=predicted_time_s(waypoints, limits, landing_height_m=descent),
        connectivity=limits.connectivity,
        n_expanded=r.cruise.n_expanded if r.cruise is not None else 0)


def _compare(results: dict, baseline: dict, connectivity: int) -> ConnectivityComparison:
    per = {}
    for k, p in results.items():
        b = baseline.get(k)
        if p.ok and b is not None and b.ok:
            per[k] = {"length_m": p.length_m, "baseline_length_m": b.length_m,
                      "time_s": p.predicted_time_s, "baseline_time_s": b.predicted_time_s}
    total = lambda key: round(sum(d[key] for d in per.values()), 9)
    return ConnectivityComparison(connectivity, 6, per, total("length_m"), total("baseline_length_m"),
                                  total("time_s"), total("baseline_time_s"))


def _names(ids: Iterable[Any]) -> str:
    ids = list(dict.fromkeys(ids))
    return ", ".join(repr(i) for i in ids) if ids else "(none)"
