"""CBS on small hard instances: 2-3 agents on random grids up to 5 x 5 (sum of arrival times).

Run from the repository root::

    .venv/bin/python benchmarks/bench_cbs_small.py                    # 300 instances (under a minute)
    .venv/bin/python benchmarks/bench_cbs_small.py --instances 1000 --plain

Seeded random instances (4-connected grids of 2-5 x 2-5 cells, 0-30 % of the cells
blocked, distinct random starts and goals); those without any conflict-free plan (the
joint search over all the agents finds none) are skipped. For each instance CBS (with
meta-agent merging, the default) is timed once and its sum of costs compared with the
joint optimum (:func:`uavplan.fleet.spacetime.joint.joint_astar` over all the agents, a
complete search). Printed: the median, 90th percentile and worst CBS time, how many
instances were not solved optimally, and the slowest instances. ``--plain`` also runs
CBS without merging (``merge_threshold=None``) with a short time limit, for comparison.

Not a test: speed is never asserted (tests/fleet/test_cbs_small_hard.py checks the answers
against an independent brute force).
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from uavplan.fleet.cbs import MERGE_THRESHOLD, cbs
from uavplan.fleet.spacetime.joint import joint_astar
from uavplan.fleet.spacetime.model import GridProblem


def instances(count: int, seed: int):
    """Seeded instances ``(blocked, starts, goals)``, solvable ones only."""
    rng = np.random.default_rng(seed)
    made = 0
    while made < count:
        w, h = (int(v) for v in rng.integers(2, 6, size=2))
        blocked = rng.random((w, h)) < rng.uniform(0.0, 0.3)
        free = [tuple(int(v) for v in c) for c in np.argwhere(~blocked)]
        n = int(rng.integers(2, 4))
        if len(free) < n:
            continue
        starts = [free[i] for i in rng.permutation(len(free))[:n]]
        goals = [free[i] for i in rng.permutation(len(free))[:n]]
        p = GridProblem(blocked, starts, goals)
        if any(p.single_agent_cost(a) >= 1 << 40 for a in range(n)):
            continue
        best = joint_astar(p, list(range(n)), max_expansions=10**7)
        if not best.found:
            continue
        made += 1
        yield blocked, starts, goals, best.cost


def run(args: argparse.Namespace) -> None:
    times, plain_times, wrong, plain_unsolved, rows = [], [], 0, 0, []
    for blocked, starts, goals, best in instances(args.instances, args.seed):
        t0 = time.perf_counter()
        s = cbs(GridProblem(blocked, starts, goals), time_limit_s=args.time_limit,
                merge_threshold=args.merge_threshold)
        dt = time.perf_counter() - t0
        times.append(dt)
        ok = s.optimal and s.complete and s.sum_of_costs == best
        wrong += not ok
        rows.append((dt, blocked.shape, starts, goals, best, s.sum_of_costs, s.stats.get("nodes"),
                     s.stats.get("merges"), ok))
        if args.plain:
            t0 = time.perf_counter()
            q = cbs(GridProblem(blocked, starts, goals), time_limit_s=args.plain_limit, merge_threshold=None)
            plain_times.append(time.perf_counter() - t0)
            plain_unsolved += not (q.optimal and q.sum_of_costs == best)
    n = len(times)
    q = statistics.quantiles(times, n=10)
    print(f"{n} solvable instances, 2-3 agents, grids up to 5 x 5 (seed {args.seed})")
    print(f"CBS with merging (B = {args.merge_threshold}): median {statistics.median(times) * 1e3:.1f} ms, "
          f"90th percentile {q[-1] * 1e3:.1f} ms, worst {max(times) * 1e3:.1f} ms, total {sum(times):.1f} s; "
          f"not optimal: {wrong}")
    if args.plain:
        print(f"CBS without merging (limit {args.plain_limit:g} s): median {statistics.median(plain_times) * 1e3:.1f} "
              f"ms, worst {max(plain_times) * 1e3:.1f} ms; not solved optimally: {plain_unsolved}")
    print("slowest instances (time, grid, starts, goals, optimum, CBS cost, nodes, merges, ok):")
    for row in sorted(rows, key=lambda r: -r[0])[:5]:
        dt, shape, starts, goals, best, cost, nodes, merges, ok = row
        print(f"  {dt * 1e3:7.1f} ms  {shape}  {starts} -> {goals}  {best} {cost} {nodes} {merges} {ok}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--instances", type=int, default=300)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--time-limit", type=float, default=20.0, help="CBS's limit [s]")
    ap.add_argument("--merge-threshold", type=int, default=MERGE_THRESHOLD, help="MA-CBS's B")
    ap.add_argument("--plain", action="store_true", help="also time CBS without merging")
    ap.add_argument("--plain-limit", type=float, default=2.0, help="the limit of CBS without merging [s]")
    run(ap.parse_args())


if __name__ == "__main__":
    main()
