"""The plan file: a :class:`PlanReport` as versioned JSON, written by ``uavplan plan --out``.

``uavplan fly`` reads it. Format ``"uavplan.plan"``, version 1::

    {
      "format": "uavplan.plan", "version": 1,
      "created_by": "uavplan 0.1.0",
      "room": {"name": "thesis-environment-1", "file": "data/environments/thesis-1.json",
               "sha256": "<of the room file, or null>", "voxel_size_m": 0.5,
               "shape": [6, 6, 4], "origin_m": [-0.25, -0.25, 0.0]},
      "limits": {"name": "thesis", "takeoff_height_m": 1.0, ...every FlightLimits field...},
      "connectivity": 6,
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
from uavplan.fleet.report import PlanReport
from uavplan.world.rooms import compact_json
from uavplan.world.voxel_map import check_format, read_json

FORMAT = "uavplan.plan"
VERSION = 1
PLANNED_FIELDS = ("route_voxels", "waypoints_m", "length_m", "climb_m", "cruise_m", "descent_m",
                  "node_count_length_m", "moves", "predicted_time_s")


def plan_to_dict(report: PlanReport, room_file: str | Path | None = None) -> dict:
    """The plan-file dict of a report (see the module docstring)."""
    voxel_map = report.voxel_map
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
    return {
        "format": FORMAT, "version": VERSION, "created_by": f"uavplan {__version__}",
        "room": {"name": report.room_name, "file": str(room_file) if room_file is not None else None, "sha256": sha,
                 "voxel_size_m": voxel_map.voxel_size, "shape": list(voxel_map.shape),
                 "origin_m": list(voxel_map.origin)},
        "limits": report.limits.to_dict(),
        "connectivity": report.limits.connectivity,
        "order": list(report.order),
        "drones": drones,
        "summary": {"drones": len(report), "planned": len(report.plans), "failed": len(report.failures),
                    "total_length_m": report.total_length_m, "total_predicted_time_s": report.total_time_s,
                    "orders_tried": report.orders_tried},
        "comparison": comparison,
    }


def write_plan(report: PlanReport, path: str | Path, room_file: str | Path | None = None) -> None:
    """Write the plan file."""
    Path(path).write_text(compact_json(plan_to_dict(report, room_file)) + "\n")


def read_plan(path: str | Path) -> dict:
    """Read and check a plan file; errors name the file and the field.

    Returns the dict as written (lists, not tuples).
    """
    source = str(path)
    data = read_json(path)
    check_format(data, FORMAT, VERSION, source)
    for key in ("room", "limits", "drones", "order"):
        if key not in data:
            raise MapFormatError("missing", source, key)
    if not isinstance(data["drones"], list):
        raise MapFormatError("must be a list", source, "drones")
    for n, d in enumerate(data["drones"]):
        where = f"drones[{n}]"
        if not isinstance(d, dict) or "id" not in d or d.get("status") not in ("planned", "failed"):
            raise MapFormatError('must be an object with an id and a status "planned" or "failed"', source, where)
        needed = PLANNED_FIELDS if d["status"] == "planned" else ("reason", "message")
        for key in needed:
            if key not in d:
                raise MapFormatError("missing", source, f"{where}.{key}")
    return data
