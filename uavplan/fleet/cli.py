"""``uavplan plan ROOM.json``: routes for every drone of a room file, as a table or JSON.

Exit codes: 0 every drone planned, 3 some drones failed (each failure is listed with its
reason), 2 invalid input (the message names the file and the field).
"""

from __future__ import annotations

import argparse
import sys

from uavplan.constraints import PRESETS, get_limits
from uavplan.errors import InvalidInputError
from uavplan.fleet.plan_file import plan_to_dict, write_plan
from uavplan.fleet.planner import plan_fleet
from uavplan.fleet.report import PlanReport
from uavplan.search.voxel import ENGINES
from uavplan.world.rooms import Room, compact_json

EXIT_OK, EXIT_INVALID, EXIT_SOME_FAILED = 0, 2, 3


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("room", metavar="ROOM.json", help="room file (format uavplan.room)")
    parser.add_argument("--limits", choices=sorted(PRESETS), default="tello",
                        help="flight limits: the Tello EDU's (default) or the thesis planner's")
    parser.add_argument("--connectivity", type=int, choices=(6, 18, 26), default=None,
                        help="moves of the search: 6 (axis steps, default of the limits), 18 or 26 (diagonals)")
    parser.add_argument("--try-orders", type=int, default=0, metavar="N",
                        help="when some drones fail, try up to N other planning orders")
    parser.add_argument("--seed", type=int, default=0, help="seed of the random orders (with --try-orders)")
    parser.add_argument("--engine", choices=ENGINES, default="kernel", help="compiled kernel or reference A*")
    parser.add_argument("--out", metavar="plan.json", help="write the plan file (format uavplan.plan, version 1)")
    parser.add_argument("--json", action="store_true", help="print the plan as JSON instead of the table")


def run(args: argparse.Namespace) -> int:
    try:
        room = Room.load(args.room)
        try:
            report = plan_fleet(room.voxel_map, room.drones, get_limits(args.limits), connectivity=args.connectivity,
                                try_orders=args.try_orders, seed=args.seed, engine=args.engine)
        except InvalidInputError as exc:
            raise InvalidInputError(f"file {args.room}: {exc}") from None
    except InvalidInputError as exc:
        print(f"uavplan plan: error: {exc}", file=sys.stderr)
        return EXIT_INVALID
    if args.out:
        write_plan(report, args.out, room_file=args.room)
    if args.json:
        print(compact_json(plan_to_dict(report, room_file=args.room)))
    else:
        print(format_report(report))
        if args.out:
            print(f"plan written to {args.out}")
    return EXIT_OK if report.all_planned else EXIT_SOME_FAILED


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
                 f"{report.total_time_s:.1f} s at {report.limits.cruise_speed_m_s:g} m/s; order "
                 f"{', '.join(map(str, report.order))} ({report.orders_tried} tried); "
                 f"planned in {report.planning_time_s:.2f} s")
    c = report.comparison
    if c is not None:
        lines.append(f"{c.connectivity}-connected moves: {c.length_m:.2f} m and {c.time_s:.1f} s for the "
                     f"{len(c.per_drone)} drones planned both ways, against {c.baseline_length_m:.2f} m and "
                     f"{c.baseline_time_s:.1f} s with 6 moves ({c.shorter_percent:.1f} % shorter, "
                     f"{c.faster_percent:.1f} % faster)")
    return "\n".join(lines)
