"""The plan a flight starts from: a plan file (``uavplan plan --out``) or a :class:`PlanReport`.

:class:`FlightPlan` holds what flying needs: every drone's :class:`DronePlan` or
:class:`DroneFailure` *under its own id* (a failed drone never shifts another drone's
route, the original's defect), the flight limits the plan was made with, and the room's
geofence.

>>> from uavplan.world.voxel_map import VoxelMap
>>> from uavplan.fleet import plan_fleet
>>> report = plan_fleet(VoxelMap.from_voxels((6, 6, 4), [], 0.5, origin=(-0.25, -0.25, 0)),
...                     [(1, (0, 0), (5, 0)), (2, (9, 9), (5, 5))], "tello")
>>> fp = FlightPlan.from_report(report)
>>> sorted(fp.plans), sorted(fp.failures), fp.geofence.upper
([1], [2], (2.75, 2.75, 2.0))
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from uavplan.constraints import FlightLimits
from uavplan.errors import MapFormatError
from uavplan.fleet.plan_file import read_plan
from uavplan.fleet.report import DroneFailure, DronePlan, PlanReport, Reason
from uavplan.mission.geofence import Geofence


@dataclass(frozen=True)
class FlightPlan:
    """Routes to fly, keyed by drone id.

    Attributes
    ----------
    drones : dict
        drone id -> DronePlan or DroneFailure, in the plan's order.
    limits : FlightLimits
        The limits the routes were planned with.
    geofence : Geofence
        The room's box.
    source : str
        The plan file, or ``"plan report"``.
    room_name : str
    """

    drones: dict
    limits: FlightLimits
    geofence: Geofence
    source: str = "plan report"
    room_name: str = ""

    @property
    def plans(self) -> dict:
        """drone id -> DronePlan of the drones that have a route."""
        return {k: d for k, d in self.drones.items() if d.ok}

    @property
    def failures(self) -> dict:
        return {k: d for k, d in self.drones.items() if not d.ok}

    @classmethod
    def from_report(cls, report: PlanReport) -> FlightPlan:
        if report.voxel_map is None:
            raise MapFormatError("the plan report carries no room (voxel_map); cannot make the geofence")
        return cls(dict(report.results), report.limits, Geofence.from_voxel_map(report.voxel_map),
                   room_name=report.room_name)

    @classmethod
    def load(cls, path: str | Path) -> FlightPlan:
        """Read a plan file (format ``uavplan.plan``); errors name the file and the field."""
        source = str(path)
        data = read_plan(path)
        limits = FlightLimits.from_dict(dict(data["limits"]), f"{source}: field 'limits'")
        geofence = Geofence.from_room_dict(data["room"], source)
        drones: dict = {}
        for n, d in enumerate(data["drones"]):
            where = f"drones[{n}]"
            key = d["id"]
            if key in drones:
                raise MapFormatError(f"drone id {key!r} appears twice", source, f"{where}.id")
            drones[key] = drone_from_dict(d, source, where, int(data.get("connectivity") or 6))
        return cls(drones, limits, geofence, source, str(data["room"].get("name") or ""))


def _cell(value: Any, source: str, field: str) -> tuple[int, int]:
    try:
        i, j = (int(c) for c in value)
    except (TypeError, ValueError):
        raise MapFormatError("must be [i, j]", source, field) from None
    return (i, j)


def drone_from_dict(d: dict, source: str = "plan", where: str = "drone",
                    connectivity: int = 6) -> DronePlan | DroneFailure:
    """A DronePlan (status ``planned``) or DroneFailure (``failed``) from a plan-file entry."""
    start = _cell(d.get("start_cell"), source, f"{where}.start_cell")
    goal = _cell(d.get("goal_cell"), source, f"{where}.goal_cell")
    if d["status"] == "failed":
        try:
            reason = Reason(d["reason"])
        except ValueError:
            raise MapFormatError(f"unknown reason {d['reason']!r}", source, f"{where}.reason") from None
        cell = tuple(d["cell"]) if d.get("cell") is not None else None
        return DroneFailure(d["id"], reason, str(d["message"]), start, goal, cell, tuple(d.get("blocking", ())))
    try:
        route = tuple(tuple(int(c) for c in v) for v in d["route_voxels"])
        waypoints = tuple(tuple(float(c) for c in p) for p in d["waypoints_m"])
    except (TypeError, ValueError):
        raise MapFormatError("route_voxels and waypoints_m must be lists of 3 numbers", source, where) from None
    if any(len(p) != 3 for p in waypoints) or len(waypoints) < 2:
        raise MapFormatError("must hold at least 2 points of (x, y, z)", source, f"{where}.waypoints_m")
    number = lambda key: float(d[key])
    return DronePlan(
        drone_id=d["id"], start_cell=start, goal_cell=goal, route=route, waypoints_m=waypoints,
        length_m=number("length_m"), climb_m=number("climb_m"), cruise_m=number("cruise_m"),
        descent_m=number("descent_m"), node_count_length_m=number("node_count_length_m"), moves=int(d["moves"]),
        predicted_time_s=number("predicted_time_s"), connectivity=connectivity)
