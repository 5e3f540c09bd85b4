"""The plan file: a :class:`PlanReport` as versioned JSON, written by ``uavplan plan --out``.

``uavplan fly`` reads it. Format ``"uavplan.plan"``, version 2 (version 1, the same without
``tick_s`` and the schedules, is still read)::

    {
      "format": "uavplan.plan", "version": 2,
      "created_by": "uavplan 0.1.0",
      "room": {"name": "thesis-environment-1", "file": "data/environments/thesis-1.json",
               "sha256": "<of the room file, or null>", "voxel_size_m": 0.5,
               "shape": [6, 6, 4], "origin_m": [-0.25, -0.25, 0.0]},
      "limits": {"name": "thesis", "takeoff_height_m": 1.0, ...every FlightLimits field...},
      "connectivity": 6,
      "strategy": "sequential",
      "order": [1, 2, 3, 4],
      "drones": [
        {"id": 1, "status": "planned", "start_cell": [0, 0], "goal_cell": [5, 0],
         "route_voxels": [[0, 0, 0], [0, 0, 1], ...], "waypoints_m": [[0.0, 0.0, 0.0], ...],
         "length_m": 5.0, "climb_m": 1.25, "cruise_m": 3.0, "descent_m": 0.75,
         "node_count_length_m": 5.0, "moves": 9, "predicted_time_s": 10.0},
        {"id": 5, "status": "failed", "start_cell": [...], "goal_cell": [...],
         "reason": "no_route", "message": "drone 5: ...", "cell": null, "blocking": []}
      ],
      "summary": {"drones": 4, "planned": 4, "failed": 0, "total_length_m": 20.0,
                  "total_predicted_time_s": 40.0, "orders_tried": 1},
      "comparison": null
    }

``strategy`` is the planner's (``"sequential"``, ``"prioritized"`` or ``"cbs"``); a file
without it (written before the field existed) reads as ``"sequential"``. Only a sequential
plan keeps its separation in space alone: the routes of the timed strategies are apart
only when flown on their schedules, so a version-2 file of a time-aware plan stores them:
``"tick_s"`` (seconds per tick of the step-timing model) and, in every planned drone,
``"schedule"``, its :class:`~uavplan.fleet.spacetime.schedule.TimedRoute` as a list of
``{"t_s": 0.0, "point_m": [x, y, z], "voxel": [i, j, k], "kind": "start"}`` (kinds
``start``, ``hold``, ``move``, ``takeoff``, ``land``): times from 0 and never decreasing,
each point its voxel's centre (on the floor for ``k = 0``), the voxels visited the drone's
``route_voxels``. A sequential plan has no schedules. A version-1 file of a time-aware plan
has no schedules either: it can be read, but not flown.

Units: metres, seconds; voxels ``(i, j, k)`` with ``k = 0`` touching the floor;
waypoints in the room's frame (``origin_m`` is the room's lower corner on the floor),
the first and last on the floor. ``drones`` follows the room file's order and carries
every drone, planned or not, under its own id. ``comparison`` (18/26-connected plans
only): ``{"connectivity", "baseline_connectivity", "length_m", "baseline_length_m",
"time_s", "baseline_time_s", "shorter_percent", "faster_percent"}``.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

from uavplan import __version__
from uavplan.errors import MapFormatError
from uavplan.fleet.plan_schema import TIMED_STRATEGIES
from uavplan.fleet.report import PlanReport
from uavplan.world.rooms import compact_json

FORMAT = "uavplan.plan"
VERSION = 2
#: the versions :func:`read_plan` reads
READ_VERSIONS = (1, 2)
PLANNED_FIELDS = ("route_voxels", "waypoints_m", "length_m", "climb_m", "cruise_m", "descent_m",
                  "node_count_length_m", "moves", "predicted_time_s")


def plan_to_dict(report: PlanReport, room_file: str | Path | None = None) -> dict:
    """The plan-file dict of a report (see the module docstring)."""
    voxel_map = report.voxel_map
    strategy = str(getattr(report, "strategy", "sequential") or "sequential")
    timed = strategy in TIMED_STRATEGIES
    schedules = dict(getattr(report, "schedules", None) or {})
    sha = None
    if room_file is not None and Path(room_file).is_file():
        sha = hashlib.sha256(Path(room_file).read_bytes()).hexdigest()
    drones = []
    for k, r in report.results.items():
        d: dict = {"id": k, "status": r.status, "start_cell": list(r.start_cell), "goal_cell": list(r.goal_cell)}
        if r.ok:
            d.update({"route_voxels": [list(v) for v in r.route], "waypoints_m": [list(p) for p in r.waypoints_m],
                      "length_m": r.length_m, "climb_m": r.climb_m, "cruise_m": r.cruise_m,
                      "descent_m": r.descent_m, "node_count_length_m": r.node_count_length_m, "moves": r.moves,
                      "predicted_time_s": r.predicted_time_s})
            if timed and k in schedules:
                d["schedule"] = schedule_to_list(schedules[k])
        else:
            d.update({"reason": str(r.reason), "message": r.message,
                      "cell": list(r.cell) if r.cell is not None else None, "blocking": list(r.blocking)})
        drones.append(d)
    comparison = None
    if report.comparison is not None:
        c = report.comparison
        comparison = {"connectivity": c.connectivity, "baseline_connectivity": c.baseline_connectivity,
                      "length_m": c.length_m, "baseline_length_m": c.baseline_length_m, "time_s": c.time_s,
                      "baseline_time_s": c.baseline_time_s, "shorter_percent": round(c.shorter_percent, 3),
                      "faster_percent": round(c.faster_percent, 3)}
    out = {
        "format": FORMAT, "version": VERSION, "created_by": f"uavplan {__version__}",
        "room": {"name": report.room_name, "file": str(room_file) if room_file is not None else None, "sha256": sha,
                 "voxel_size_m": voxel_map.voxel_size, "shape": list(voxel_map.shape),
                 "origin_m": list(voxel_map.origin)},
        "limits": report.limits.to_dict(),
        "connectivity": report.limits.connectivity,
        "strategy": strategy,
    }
    if timed:
        out["tick_s"] = report.tick_s
    return out | {
        "order": list(report.order),
        "drones": drones,
        "summary": {"drones": len(report), "planned": len(report.plans), "failed": len(report.failures),
                    "total_length_m": report.total_length_m, "total_predicted_time_s": report.total_time_s,
                    "orders_tried": report.orders_tried},
        "comparison": comparison,
    }


def schedule_to_list(schedule) -> list[dict]:
    """A :class:`~uavplan.fleet.spacetime.schedule.TimedRoute`'s waypoints as plan-file entries."""
    return [{"t_s": w.t_s, "point_m": list(w.point_m), "voxel": list(w.voxel), "kind": w.kind}
            for w in schedule.waypoints]


def schedule_from_list(drone_id, entries: list):
    """The :class:`~uavplan.fleet.spacetime.schedule.TimedRoute` of a checked plan-file ``schedule``."""
    from uavplan.fleet.spacetime.schedule import TimedRoute, TimedWaypoint

    return TimedRoute(drone_id, tuple(TimedWaypoint(float(w["t_s"]), tuple(float(c) for c in w["point_m"]),
                                                    tuple(int(c) for c in w["voxel"]), str(w["kind"]))
                                      for w in entries))


def plan_schedules(data: dict) -> dict:
    """drone id -> TimedRoute of every planned drone of a :func:`read_plan` dict that has a schedule."""
    return {d["id"]: schedule_from_list(d["id"], d["schedule"]) for d in data["drones"]
            if d["status"] == "planned" and "schedule" in d}


def write_plan(report: PlanReport, path: str | Path, room_file: str | Path | None = None) -> None:
    """Write the plan file atomically (a temporary file in the same folder, then renamed)."""
    from uavplan.validation import atomic_write_text

    atomic_write_text(path, compact_json(plan_to_dict(report, room_file)) + "\n")


#: how far a number of the file may lie from the value recomputed from its route [m]
TOLERANCE_M = 1e-6


def plan_strategy(data: dict) -> str:
    """The strategy a plan-file dict was made with (a version-1 file without the field: ``"sequential"``)."""
    return str(data.get("strategy") or "sequential")


def read_plan(path: str | Path) -> dict:
    """Read and fully check a plan file; every problem is a :class:`MapFormatError` naming the file,
    the drone and the field.

    Checked: the JSON Schema :data:`uavplan.fleet.plan_schema.PLAN_SCHEMA` (types, required
    fields, finite numbers in range), the flight limits, drone ids unique as text
    (``1`` and ``"1"`` are one drone), the planning order, for every planned drone its
    route against the room's box and the plan's connectivity (see :func:`check_drone_entry`),
    and the schedules of a version-2 time-aware plan (see :func:`check_schedule_entry`).
    Returns the dict as written (lists, not tuples), with ``"strategy"`` filled in.
    """
    from uavplan.fleet.plan_schema import PLAN_SCHEMA
    from uavplan.validation import check_schema, read_json_file

    source = str(path)
    data = read_json_file(path, "plan file")
    if isinstance(data, dict) and data.get("format") == FORMAT and data.get("version") not in (*READ_VERSIONS, None):
        raise MapFormatError(f"version {data.get('version')!r} is not supported (this uavplan reads versions "
                             f"{', '.join(map(str, READ_VERSIONS))})", source, "version")
    try:
        check_schema(data, PLAN_SCHEMA, None)
    except MapFormatError as exc:
        raise MapFormatError(str(exc).split(": ", 1)[-1], source, _with_drone(data, exc.field)) from None
    data.setdefault("strategy", "sequential")
    limits = _limits(data, source)
    if "connectivity" in data and data["connectivity"] != limits.connectivity:
        raise MapFormatError(f"{data['connectivity']} differs from the limits' connectivity {limits.connectivity}",
                             source, "connectivity")
    seen: dict = {}
    for n, d in enumerate(data["drones"]):
        key = str(d["id"])
        if key in seen:
            m = seen[key]
            raise MapFormatError(f"drone id {d['id']!r} is the same drone as drones[{m}].id "
                                 f"{data['drones'][m]['id']!r} (ids are compared as text)", source, f"drones[{n}].id")
        seen[key] = n
    ordered: set = set()
    for n, k in enumerate(data["order"]):
        if str(k) not in seen:
            raise MapFormatError(f"drone {k!r} is not among the plan's drones", source, f"order[{n}]")
        if str(k) in ordered:
            raise MapFormatError(f"drone {k!r} appears twice", source, f"order[{n}]")
        ordered.add(str(k))
    room = data["room"]
    for n, d in enumerate(data["drones"]):
        if d["status"] == "planned":
            check_drone_entry(d, room, limits, source, f"drones[{n}]")
    _check_schedules(data, source)
    return data


def _check_schedules(data: dict, source: str) -> None:
    """Which files carry schedules (version 2, time-aware), and each schedule against its drone's route."""
    timed = data["strategy"] in TIMED_STRATEGIES
    for n, d in enumerate(data["drones"]):
        label = f"drones[{n}] (drone {d['id']!r})"
        if "schedule" not in d:
            if timed and data["version"] >= 2 and d["status"] == "planned":
                raise MapFormatError(f"a {data['strategy']} plan needs every planned drone's schedule; this one has "
                                     "none", source, f"{label}.schedule")
            continue
        if data["version"] < 2:
            raise MapFormatError("schedules are stored from version 2 of the plan file on", source,
                                 f"{label}.schedule")
        if not timed:
            raise MapFormatError(f"a {data['strategy']} plan has no schedules (its routes are flown at once)",
                                 source, f"{label}.schedule")
        if d["status"] != "planned":
            raise MapFormatError("a drone without a route has no schedule", source, f"{label}.schedule")
        check_schedule_entry(d, data["room"], source, label)
    if "tick_s" in data:
        if data["version"] < 2:
            raise MapFormatError("tick_s is stored from version 2 of the plan file on", source, "tick_s")
        if not timed:
            raise MapFormatError(f"a {data['strategy']} plan has no schedules, so no tick", source, "tick_s")
    elif timed and data["version"] >= 2:
        raise MapFormatError(f"a {data['strategy']} plan needs the tick of its schedules", source, "tick_s")


def check_schedule_entry(d: dict, room: dict, source: str, label: str) -> None:
    """Check one planned drone's ``schedule`` (schema-valid, its route already checked).

    The first waypoint at 0 s of kind ``start``, no other of that kind; times never
    decreasing; each point its voxel's centre (on the floor for ``k = 0``); a ``hold``
    stays in its voxel, any other step leaves it; ``takeoff`` and ``land`` go straight up
    or down a pad column; the voxels visited (:attr:`TimedRoute.voxels`) are the route's.
    """
    frame = _Frame(room)
    floor = frame.origin[2]
    entries = d["schedule"]
    field = f"{label}.schedule"
    for n, w in enumerate(entries):
        where = f"{field}[{n}]"
        if (w["kind"] == "start") != (n == 0):
            raise MapFormatError("only the first waypoint is of kind 'start'" if n else
                                 f"the first waypoint is of kind 'start', not {w['kind']!r}", source, f"{where}.kind")
        if n == 0 and w["t_s"] != 0:
            raise MapFormatError(f"the schedule starts at 0 s, not at {w['t_s']!r} s", source, f"{where}.t_s")
        if n and w["t_s"] < entries[n - 1]["t_s"]:
            raise MapFormatError(f"{w['t_s']!r} s is earlier than the waypoint before ({entries[n - 1]['t_s']!r} s): "
                                 "the times must never decrease", source, f"{where}.t_s")
        voxel = w["voxel"]
        if not all(0 <= c < s for c, s in zip(voxel, frame.shape)):
            raise MapFormatError(f"voxel {voxel} is outside the room of shape {list(frame.shape)}", source,
                                 f"{where}.voxel")
        expected = [float(c) for c in frame.centers([voxel])[0]]
        if voxel[2] == 0:
            expected[2] = floor
        if any(abs(a - b) > TOLERANCE_M for a, b in zip(w["point_m"], expected)):
            raise MapFormatError(f"{w['point_m']} is not the point of voxel {voxel} ({expected})", source,
                                 f"{where}.point_m")
        if n:
            before = entries[n - 1]["voxel"]
            if (w["kind"] == "hold") != (voxel == before):
                raise MapFormatError("a hold stays in its voxel and every other step leaves it "
                                     f"({before} -> {voxel} is of kind {w['kind']!r})", source, f"{where}.kind")
            if w["kind"] in ("takeoff", "land") and (voxel[:2] != before[:2] or (w["kind"] == "takeoff")
                                                     != (voxel[2] > before[2])):
                raise MapFormatError(f"a {w['kind']} goes straight {'up' if w['kind'] == 'takeoff' else 'down'} its "
                                     f"pad column, not {before} -> {voxel}", source, f"{where}.kind")
    visited = [list(v) for v in schedule_from_list(d["id"], entries).voxels]
    if visited != [list(v) for v in d["route_voxels"]]:
        at = next((n for n, (a, b) in enumerate(zip(visited, d["route_voxels"])) if a != list(b)),
                  min(len(visited), len(d["route_voxels"])))
        raise MapFormatError(f"the voxels the schedule visits are not the drone's route_voxels (they differ from "
                             f"voxel {at} on: {len(visited)} voxels against {len(d['route_voxels'])})", source, field)


def _with_drone(data: object, field: str | None) -> str | None:
    """``drones[2].x`` -> ``drones[2] (drone 7).x`` when drone 2's id can be read."""
    if not field or not field.startswith("drones[") or not isinstance(data, dict):
        return field
    head, _, rest = field.partition("]")
    try:
        d = data["drones"][int(head[len("drones["):])]
        key = d["id"]
    except (KeyError, IndexError, TypeError, ValueError):
        return field
    if isinstance(key, bool) or not isinstance(key, int | str) or len(str(key)) > 64:
        return field
    return f"{head}] (drone {key!r}){rest}"


def _limits(data: dict, source: str):
    from uavplan.constraints import FlightLimits
    from uavplan.errors import InvalidInputError

    try:
        limits = FlightLimits.from_dict(dict(data["limits"]), "limits")
        room = data["room"]
        limits.layers(float(room["voxel_size_m"]), int(room["shape"][2]))
    except InvalidInputError as exc:
        raise MapFormatError(str(exc), source, "limits") from None
    return limits


class _Frame:
    """The room's frame without its occupancy: enough for voxel centres."""

    def __init__(self, room: dict) -> None:
        self.voxel_size = float(room["voxel_size_m"])
        self.origin = tuple(float(c) for c in room["origin_m"])
        self.shape = tuple(int(n) for n in room["shape"])

    def centers(self, indices):
        import numpy as np

        return np.asarray(self.origin) + (np.asarray(indices, dtype=float) + 0.5) * self.voxel_size

    def layer_height(self, k: int) -> float:
        return (k + 0.5) * self.voxel_size


def check_drone_entry(d: dict, room: dict, limits, source: str, where: str) -> None:
    """Check one planned drone of a schema-valid plan file against the room's box and the limits.

    Every voxel inside the room's ``shape``; each step a move of ``limits.connectivity``
    (one voxel along up to 1, 2 or 3 axes); the route starts on the floor of
    ``start_cell`` and ends on the floor of ``goal_cell``; ``waypoints_m`` are the route's
    merged voxel centres (the pads on the floor); ``moves``, ``length_m``,
    ``node_count_length_m``, ``climb_m``, ``descent_m`` and ``cruise_m`` are the route's.
    """
    from uavplan.route.waypoints import polyline_length, route_waypoints

    label = f"{where} (drone {d['id']!r})"
    frame = _Frame(room)
    route = [tuple(v) for v in d["route_voxels"]]
    if len(route) < 2:
        raise MapFormatError(f"a route needs at least two voxels, got {len(route)}", source, f"{label}.route_voxels")
    for n, p in enumerate(route):
        if not all(0 <= c < s for c, s in zip(p, frame.shape)):
            raise MapFormatError(f"voxel {list(p)} is outside the room of shape {list(frame.shape)}", source,
                                 f"{label}.route_voxels[{n}]")
    max_axes = {6: 1, 18: 2, 26: 3}[limits.connectivity]
    for n, (a, b) in enumerate(zip(route, route[1:])):
        step = [y - x for x, y in zip(a, b)]
        moved = sum(1 for c in step if c)
        if not all(c in (-1, 0, 1) for c in step) or moved == 0 or moved > max_axes:
            raise MapFormatError(f"voxels {list(a)} and {list(b)} are not neighbours under "
                                 f"{limits.connectivity}-connected moves (the route is not continuous)", source,
                                 f"{label}.route_voxels[{n + 1}]")
    start, goal = tuple(d["start_cell"]), tuple(d["goal_cell"])
    if route[0] != (*start, 0):
        raise MapFormatError(f"the route starts at {list(route[0])}, not on the start pad {list(start)} "
                             "(layer 0)", source, f"{label}.start_cell")
    if route[-1] != (*goal, 0):
        raise MapFormatError(f"the route ends at {list(route[-1])}, not on the goal pad {list(goal)} "
                             "(layer 0)", source, f"{label}.goal_cell")
    expected = route_waypoints(route, frame)
    got = d["waypoints_m"]
    if len(got) != len(expected) or any(abs(a - b) > TOLERANCE_M for p, q in zip(got, expected)
                                        for a, b in zip(p, q)):
        raise MapFormatError(f"the waypoints are not the route's voxel centres (expected {len(expected)} points "
                             f"from {list(expected[0])} to {list(expected[-1])})", source, f"{label}.waypoints_m")
    band = limits.layers(frame.voxel_size, frame.shape[2])
    length = polyline_length(expected)
    climb = frame.layer_height(band.takeoff_layer)
    descent = frame.layer_height(band.landing_layer)
    if d["moves"] != len(route) - 1:
        raise MapFormatError(f"{d['moves']} is not the route's {len(route) - 1} voxel steps", source, f"{label}.moves")
    for key, value in (("length_m", length), ("node_count_length_m", len(route) * frame.voxel_size),
                       ("climb_m", climb), ("descent_m", descent), ("cruise_m", length - climb - descent)):
        if abs(d[key] - value) > TOLERANCE_M:
            raise MapFormatError(f"{d[key]!r} is not the route's {round(value, 9):g} m", source, f"{label}.{key}")
