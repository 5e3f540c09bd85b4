"""Run the fleet strategies side by side on the same scenarios and summarise (beyond the thesis).

Used by ``benchmarks/bench_fleet_strategies.py`` and notebook 10. Every plan is also
checked by :func:`~uavplan.fleet.check.check_fleet`, so a row says whether the plan is
conflict-free, not only what the planner claims. Plain data out (lists of dicts); the
caller prints or plots.

Examples
--------
>>> import numpy as np
>>> from uavplan.fleet.scenarios import random_scenario
>>> rows = compare([random_scenario((6, 6, 4), 0.1, 4, np.random.default_rng(0))], ("sequential", "cbs"))
>>> [(r["strategy"], r["planned"], r["checked"]) for r in rows]
[('sequential', 3, True), ('cbs', 4, True)]
>>> s = summarise(rows)
>>> s[0]["group"], s[0]["sequential"]["success"], s[0]["cbs"]["success"]
(('6x6x4', 0.1, 4), 0.0, 1.0)
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable, Iterable, Sequence
from typing import Any

from uavplan.fleet.check import check_fleet
from uavplan.fleet.plan_schema import STRATEGIES
from uavplan.fleet.planner import plan_fleet


def compare(scenarios: Iterable[Any], strategies: Sequence[str] = STRATEGIES, limits: Any = "tello", *,
            time_limit_s: float = 10.0, try_orders: int = 10, budget_s: float | None = None,
            progress: Callable[[dict], None] | None = None) -> list[dict]:
    """One row per scenario and strategy.

    Parameters
    ----------
    scenarios : iterable of Scenario (or anything with ``name``, ``voxel_map``, ``drones``)
        ``density`` and ``seed`` are copied into the rows when present.
    strategies : sequence of str
    limits : FlightLimits or preset name
    time_limit_s : float
        CBS's limit (and the prioritized strategy's order search) per scenario [s].
    try_orders : int
        Other planning orders each strategy may try when some drones fail (default 10).
    budget_s : float, optional
        Stop starting new scenarios after this much wall time [s].
    progress : callable, optional
        Called with each row as it is made.

    Returns
    -------
    list of dict
        ``scenario, room, density, seed, drones, strategy, planned, all_planned,
        sum_of_costs_s, makespan_s, time_s, optimal, checked, checked_planned, message``:
        ``checked_planned`` is the checker's verdict on the planned drones alone,
        ``checked`` with the failed drones standing on their start pads too.
    """
    t_start = time.perf_counter()
    rows = []
    for sc in scenarios:
        if budget_s is not None and time.perf_counter() - t_start > budget_s:
            break
        shape = "x".join(map(str, sc.voxel_map.shape))
        for strategy in strategies:
            r = plan_fleet(sc.voxel_map, sc.drones, limits, strategy=strategy, time_limit_s=time_limit_s,
                           try_orders=try_orders)
            checked = check_fleet(r).ok
            row = {"scenario": sc.name, "room": shape, "density": getattr(sc, "density", None),
                   "seed": getattr(sc, "seed", None), "drones": len(sc.drones), "strategy": strategy,
                   "planned": len(r.plans), "all_planned": r.all_planned, "sum_of_costs_s": r.sum_of_costs_s,
                   "makespan_s": r.makespan_s, "time_s": r.planning_time_s, "optimal": r.optimal,
                   "checked": checked,
                   "checked_planned": checked if r.all_planned else check_fleet(r, standing_failures=False).ok,
                   "message": r.message}
            rows.append(row)
            if progress is not None:
                progress(row)
    return rows


def summarise(rows: Sequence[dict], key: Callable[[dict], Any] | None = None) -> list[dict]:
    """Per group (default ``(room, density, drones)``) and strategy: success, drones planned, costs, times.

    ``sum_of_costs_s`` and ``makespan_s`` are means over the scenarios of the group in
    which *every* strategy planned every drone (so the strategies are compared on the same
    scenarios); ``common`` says how many those are. ``timed_sum_of_costs_s`` is the same
    over the scenarios in which the time-aware strategies (all but ``"sequential"``) planned
    every drone (``timed_common`` of them).
    """
    key = key or (lambda r: (r["room"], r["density"], r["drones"]))
    groups: dict = {}
    for r in rows:
        groups.setdefault(key(r), []).append(r)
    out = []
    for group, items in groups.items():
        strategies = list(dict.fromkeys(r["strategy"] for r in items))
        by_scenario: dict = {}
        for r in items:
            by_scenario.setdefault((r["scenario"], r["seed"]), {})[r["strategy"]] = r
        common = [s for s in by_scenario.values() if all(s.get(k, {}).get("all_planned") for k in strategies)]
        timed = [k for k in strategies if k != "sequential"]
        timed_common = [s for s in by_scenario.values() if all(s.get(k, {}).get("all_planned") for k in timed)]
        entry = {"group": group, "scenarios": len(by_scenario), "common": len(common),
                 "timed_common": len(timed_common)}
        for k in strategies:
            mine = [r for r in items if r["strategy"] == k]
            both = [s[k] for s in common]
            both_timed = [s[k] for s in timed_common] if k in timed else []
            entry[k] = {
                "success": sum(r["all_planned"] for r in mine) / len(mine),
                "planned": sum(r["planned"] for r in mine),
                "drones": sum(r["drones"] for r in mine),
                "sum_of_costs_s": statistics.fmean(r["sum_of_costs_s"] for r in both) if both else None,
                "makespan_s": statistics.fmean(r["makespan_s"] for r in both) if both else None,
                "timed_sum_of_costs_s": statistics.fmean(r["sum_of_costs_s"] for r in both_timed) if both_timed
                else None,
                "time_s": statistics.fmean(r["time_s"] for r in mine),
                "max_time_s": max(r["time_s"] for r in mine),
                "optimal": sum(r["optimal"] for r in mine) / len(mine),
                "checked": all(r["checked"] for r in mine),
                "checked_planned": all(r["checked_planned"] for r in mine),
            }
        out.append(entry)
    return out


def markdown_table(summary: Sequence[dict], strategies: Sequence[str] = STRATEGIES) -> str:
    """The summary as a Markdown table: one row per group, the strategies side by side."""
    abbrev = {"sequential": "seq", "prioritized": "pri", "cbs": "cbs"}
    names = [abbrev.get(s, s) for s in strategies]
    head = ["room", "density", "drones", "n"]
    timed = [s for s in strategies if s != "sequential"]
    for what in ("success %", "planned", "sum of costs s", "makespan s", "time s (max)"):
        head.append(f"{what} " + "/".join(names))
    head.append("sum of costs s " + "/".join(abbrev.get(s, s) for s in timed) + " (n)")
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]

    def cell(entry: dict, field: str, fmt: str) -> str:
        vals = []
        for s in strategies:
            v = entry.get(s, {}).get(field)
            vals.append("–" if v is None else format(v, fmt))
        return " / ".join(vals)

    for e in summary:
        room, density, drones = e["group"]
        times = " / ".join(f"{e[s]['time_s']:.2f} ({e[s]['max_time_s']:.1f})" for s in strategies if s in e)
        success = " / ".join(f"{100 * e[s]['success']:.0f}" for s in strategies if s in e)
        planned = " / ".join(f"{e[s]['planned']}" for s in strategies if s in e)
        lines.append("| " + " | ".join([
            str(room), "–" if density is None else f"{density:g}", str(drones), f"{e['scenarios']} ({e['common']})",
            success, f"{planned} of {e[strategies[0]]['drones']}", cell(e, "sum_of_costs_s", ".1f"),
            cell(e, "makespan_s", ".1f"), times,
            " / ".join("–" if e[s]["timed_sum_of_costs_s"] is None else f"{e[s]['timed_sum_of_costs_s']:.1f}"
                       for s in timed) + f" ({e['timed_common']})"]) + " |")
    return "\n".join(lines)
