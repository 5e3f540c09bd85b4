"""A fleet plan as HTML: the per-drone table and the failure notice (Reibán 2021, Fig. 50).

Plain functions from a :class:`~uavplan.fleet.PlanReport` to HTML strings, so the plan
view and the tests read the same text.

Examples
--------
>>> from uavplan.fleet import plan_fleet
>>> from uavplan.world.voxel_map import VoxelMap
>>> room = VoxelMap.from_voxels((6, 6, 4), [(5, 5, 0)], 0.5)
>>> report = plan_fleet(room, [(1, (0, 0), (5, 0)), (2, (0, 5), (5, 5))], "thesis")
>>> print(failure_text(report[2]))
Route not built for drone 2 — an obstacle is on its pad or above it:
drone 2: an obstacle blocks its goal pad at voxel (5, 5, 0)
>>> "5.0" in plan_table_html(report)
True
"""

from __future__ import annotations

import html
from typing import Any

REASON_LABELS = {
    "outside_room": "its start or goal is outside the room",
    "pad_blocked": "an obstacle is on its pad or above it",
    "pad_conflict": "its pad is another drone's pad",
    "no_route": "there is no route in this room",
    "blocked_by_earlier_routes": "the routes planned before it close the way",
}


def failure_text(failure: Any) -> str:
    """One line naming the drone, the reason and the planner's message."""
    label = REASON_LABELS.get(str(failure.reason), str(failure.reason))
    return f"Route not built for drone {failure.drone_id} — {label}: {failure.message}"


def failure_html(failure: Any) -> str:
    """The failure notice: a boxed message naming the drone (the thesis's Fig. 50 dialog)."""
    label = REASON_LABELS.get(str(failure.reason), str(failure.reason))
    return (
        '<div class="uavplan-failure-dialog" style="border:2px solid #b00020;border-radius:6px;'
        'background:#fdecea;padding:6px 10px;margin:4px 0;max-width:820px">'
        f'<div style="font-weight:bold;color:#b00020">&#9888; Route not built for drone '
        f'{html.escape(str(failure.drone_id))}</div>'
        f'<div>{html.escape(label)} <span style="color:#666">({html.escape(str(failure.reason))})</span></div>'
        f'<div style="color:#333">{html.escape(failure.message)}</div></div>'
    )


def plan_table_html(report: Any) -> str:
    """A table with one row per drone: status, pads, length, the thesis's node-count length,
    moves, predicted flight time."""
    head = ("drone", "status", "start → goal", "length [m]", "nodes × voxel [m]", "moves", "time [s]", "")
    rows = []
    for r in report:
        pads = f"{tuple(r.start_cell)} → {tuple(r.goal_cell)}"
        if r.ok:
            cells = (r.drone_id, "planned", pads, f"{r.length_m:.2f}", f"{r.node_count_length_m:.2f}", r.moves,
                     f"{r.predicted_time_s:.1f}", "")
            style = ""
        else:
            cells = (r.drone_id, "failed", pads, "—", "—", "—", "—", REASON_LABELS.get(str(r.reason), r.reason))
            style = ' style="color:#b00020"'
        rows.append(f"<tr{style}>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in cells) + "</tr>")
    total = (f"<tr><td colspan=3><b>total ({len(report.plans)} of {len(report)} planned)</b></td>"
             f"<td><b>{report.total_length_m:.2f}</b></td><td></td><td></td><td><b>{report.total_time_s:.1f}</b></td>"
             "<td></td></tr>")
    header = "".join(f"<th style='padding:2px 8px'>{html.escape(h)}</th>" for h in head)
    return (f'<table class="uavplan-plan-table" style="border-collapse:collapse">'
            f"<thead><tr>{header}</tr></thead><tbody>{''.join(rows)}{total}</tbody></table>")
