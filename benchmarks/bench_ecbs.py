"""ECBS(w) against CBS on the 40 x 40 x 12 room, and ECBS on fleets of 64 and 128 drones.

Run from the repository root::

    .venv/bin/python benchmarks/bench_ecbs.py                        # 32 scenarios a density (long)
    .venv/bin/python benchmarks/bench_ecbs.py --scenarios 6 --ecbs-scenarios 3
    .venv/bin/python benchmarks/bench_ecbs.py --old /tmp/old         # also CBS of an earlier tree, same run

Part 1: CBS on seeded scenarios of 32 drones in rooms of 40 x 40 x 12 voxels of 0.5 m
(``uavplan.fleet.scenarios.random_scenario``, TELLO limits) at each density, ``--time-limit``
each: how many are proved optimal, mean time; ECBS(w) on the same scenarios: plans with their
bound proved, mean time, mean sum of costs over CBS's. With ``--old PATH`` the CBS part also
runs on the package found in ``PATH`` (an earlier version, e.g. ``git archive COMMIT uavplan |
tar -x -C PATH``) in a child process started at the same time, so both see the same load.
Part 2: ECBS(w) with 64 and 128 drones: success (every drone planned, bound proved), mean and
max time, and whether every plan passes ``check_fleet``.

Not a test: speed is never asserted; on a shared machine read the ratios, not the seconds.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

import numpy as np

SHAPE = (40, 40, 12)


def scenario(density: float, n: int, seed: int):
    from uavplan.fleet.scenarios import random_scenario

    return random_scenario(SHAPE, density, n, np.random.default_rng(seed))


def run_cbs(densities, scenarios: int, time_limit: float) -> list[dict]:
    from uavplan.fleet import plan_fleet

    rows = []
    for d in densities:
        for seed in range(scenarios):
            s = scenario(d, 32, seed)
            t = time.perf_counter()
            r = plan_fleet(s.voxel_map, s.drones, "tello", strategy="cbs", time_limit_s=time_limit)
            rows.append({"density": d, "seed": seed, "time_s": time.perf_counter() - t, "optimal": bool(r.optimal),
                         "cost_s": r.sum_of_costs_s})
    return rows


def run_fixed(densities, scenarios: int) -> list[dict]:
    """CBS with a node limit of 200 and no practical time limit: the same work before and after a change."""
    from uavplan.fleet import plan_fleet

    rows = []
    for d in densities:
        for seed in range(scenarios):
            s = scenario(d, 32, seed)
            t = time.perf_counter()
            r = plan_fleet(s.voxel_map, s.drones, "tello", strategy="cbs", time_limit_s=3600, node_limit=200)
            rows.append({"density": d, "seed": seed, "time_s": time.perf_counter() - t, "optimal": bool(r.optimal),
                         "cost_s": r.sum_of_costs_s, "nodes": r.stats.get("nodes"),
                         "expanded": r.stats.get("expanded"),
                         "routes": {str(k): [list(v) for v in p.route] for k, p in r.plans.items()}})
    return rows


def run_ecbs(densities, n: int, scenarios: int, time_limit: float, w: float) -> list[dict]:
    from uavplan.fleet import plan_fleet
    from uavplan.fleet.check import check_fleet

    rows = []
    for d in densities:
        for seed in range(scenarios):
            s = scenario(d, n, seed)
            t = time.perf_counter()
            r = plan_fleet(s.voxel_map, s.drones, "tello", strategy="ecbs", suboptimality=w, time_limit_s=time_limit)
            dt = time.perf_counter() - t
            rows.append({"density": d, "seed": seed, "drones": n, "time_s": dt, "cost_s": r.sum_of_costs_s,
                         "ok": bool(r.all_planned and r.stats.get("bound_proved")),
                         "checked": bool(check_fleet(r).ok), "lower_bound_s": r.stats.get("lower_bound_s")})
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenarios", type=int, default=32, help="CBS scenarios of 32 drones a density (32)")
    ap.add_argument("--ecbs-scenarios", type=int, default=8, help="ECBS scenarios a density and fleet size (8)")
    ap.add_argument("--densities", default="0,0.1,0.2,0.3")
    ap.add_argument("--drones", default="64,128", help="fleet sizes of part 2")
    ap.add_argument("--time-limit", type=float, default=10.0)
    ap.add_argument("--w", type=float, default=1.2)
    ap.add_argument("--old", help="a folder holding an earlier uavplan package: its CBS is timed too")
    ap.add_argument("--fixed", type=int, default=0, metavar="N",
                    help="with --old: first CBS with a node limit of 200 on N scenarios a density, both trees")
    ap.add_argument("--child", choices=("cbs", "fixed"), help=argparse.SUPPRESS)  # the child process's mode
    args = ap.parse_args()
    densities = [float(x) for x in args.densities.split(",")]
    if args.child == "cbs":
        print(json.dumps(run_cbs(densities, args.scenarios, args.time_limit)))
        return
    if args.child == "fixed":
        print(json.dumps(run_fixed(densities, args.fixed)))
        return

    def start_old(mode: str) -> subprocess.Popen | None:
        if not args.old:
            return None
        env = {**os.environ, "PYTHONPATH": os.path.abspath(args.old)}
        return subprocess.Popen([sys.executable, os.path.abspath(__file__), "--child", mode, "--scenarios",
                                 str(args.scenarios), "--fixed", str(args.fixed), "--densities", args.densities,
                                 "--time-limit", str(args.time_limit)], env=env, cwd=args.old,
                                stdout=subprocess.PIPE, text=True)

    if args.old and args.fixed:
        child = start_old("fixed")
        new = run_fixed(densities, args.fixed)
        old = json.loads(child.communicate()[0])
        same = all(a["routes"] == b["routes"] and a["cost_s"] == b["cost_s"] and a["nodes"] == b["nodes"]
                   for a, b in zip(new, old))
        print(f"## CBS, 32 drones, node limit 200, {args.fixed} scenarios a density: the same work before and "
              f"after\n\n| density | before [s] | after [s] | before / after |\n|---|---|---|---|")
        for d in densities:
            tb = sum(r["time_s"] for r in old if r["density"] == d)
            ta = sum(r["time_s"] for r in new if r["density"] == d)
            print(f"| {d:g} | {tb:.1f} | {ta:.1f} | {tb / ta:.2f} |")
        tb, ta = sum(r["time_s"] for r in old), sum(r["time_s"] for r in new)
        print(f"\nall: {tb:.1f} s before, {ta:.1f} s after ({tb / ta:.2f} x); same routes, costs and nodes: {same}\n",
              flush=True)
    child = start_old("cbs")
    cbs_rows = run_cbs(densities, args.scenarios, args.time_limit)
    ecbs32 = run_ecbs(densities, 32, args.scenarios, args.time_limit, args.w)
    old_rows = json.loads(child.communicate()[0]) if child is not None else None
    print(f"## 32 drones, {SHAPE[0]} x {SHAPE[1]} x {SHAPE[2]} voxels, {args.scenarios} scenarios a density, "
          f"limit {args.time_limit:g} s\n")
    head = "| density | CBS optimal | CBS mean [s] |"
    if old_rows is not None:
        head += " CBS before: optimal | CBS before: mean [s] |"
    head += f" ECBS({args.w:g}) bound proved | ECBS mean [s] | ECBS cost / CBS cost |"
    print(head)
    print("|" + "---|" * (head.count("|") - 1))
    for d in densities:
        c = [r for r in cbs_rows if r["density"] == d]
        e = [r for r in ecbs32 if r["density"] == d]
        line = f"| {d:g} | {sum(r['optimal'] for r in c)}/{len(c)} | {statistics.mean(r['time_s'] for r in c):.2f} |"
        if old_rows is not None:
            o = [r for r in old_rows if r["density"] == d]
            line += f" {sum(r['optimal'] for r in o)}/{len(o)} | {statistics.mean(r['time_s'] for r in o):.2f} |"
        ratio = statistics.mean(x["cost_s"] / y["cost_s"] for x, y in zip(e, c))
        line += f" {sum(r['ok'] for r in e)}/{len(e)} | {statistics.mean(r['time_s'] for r in e):.2f} | {ratio:.3f} |"
        print(line)
    if old_rows is not None:
        speed = statistics.mean(o["time_s"] for o in old_rows) / statistics.mean(r["time_s"] for r in cbs_rows)
        print(f"\nCBS mean time before / after: {speed:.2f}")
    print(f"\n## ECBS({args.w:g}) on larger fleets, {args.ecbs_scenarios} scenarios a density\n")
    print("| drones | density | success | mean [s] | max [s] | all pass check_fleet |")
    print("|---|---|---|---|---|---|")
    for n in (int(x) for x in args.drones.split(",") if x):
        rows = run_ecbs(densities, n, args.ecbs_scenarios, args.time_limit, args.w)
        for d in densities:
            e = [r for r in rows if r["density"] == d]
            print(f"| {n} | {d:g} | {sum(r['ok'] for r in e)}/{len(e)} | {statistics.mean(r['time_s'] for r in e):.2f}"
                  f" | {max(r['time_s'] for r in e):.2f} | {all(r['checked'] for r in e)} |", flush=True)


if __name__ == "__main__":
    main()
