"""Jump point search on voxels (``VoxelJumpPointGrid``) against compiled A* (``grid_astar``), 26 neighbours.

Run from the repository root::

    .venv/bin/python benchmarks/bench_jps3d.py                      # five maps with A1, ~5 min
    .venv/bin/python benchmarks/bench_jps3d.py --scan               # the same, lines scanned
    .venv/bin/python benchmarks/bench_jps3d.py --maps building-128 --pairs 50

For every map (the synthetic building and random maps of ``bench_search3d.py`` and the Warframe
maps with their longest published problems), the map is prepared once (timed apart: ``prep``;
with its table of straight jumps, or with ``--scan`` without, scanning lines as ``voxel_jps`` does),
then both searches route the same problems, interleaved, one call each: the corner-to-corner
route of ``bench_search3d.py`` (or the published problems, whose optimum is checked) and
``--pairs`` random pairs of free voxels of the largest connected part (seeded). Both must give
the same cost on every problem. Printed per kind of problem: median and mean time per route,
A*'s expansions against jump search's jump points, and the *A*-equivalent rate*: A*'s expansions
over jump search's time [M/s], the figure that the 5 M/s aim for 26 neighbours in docs/planning.md asks of.

Not a test: speed is never asserted.
"""

from __future__ import annotations

import argparse

import bench_landmarks as bl  # benchmarks/bench_landmarks.py, beside this script
import numpy as np

from uavplan.search import VoxelJumpPointGrid, grid_astar
from uavplan.search.kernel.landmarks import largest_part

MAPS = ("building-128", "building-400x400x40", "random-400x400x40", "warframe-Complex", "warframe-A1")


def bench(name: str, args) -> None:
    case = bl.load(name, args.warframe)
    blocked = case.blocked
    VoxelJumpPointGrid(np.zeros((2, 2, 2), bool), 0, not args.scan)  # compiled code loaded before timing
    prep, grid = bl.timed(VoxelJumpPointGrid, blocked, 0, not args.scan)
    problems = [(s, t, opt, "listed") for s, t, opt in case.problems]
    rng = np.random.default_rng(args.seed)
    pairs = args.pairs if blocked.size < 50_000_000 else min(args.pairs, 5)  # A1: A* takes seconds a route
    for a, b in rng.choice(np.flatnonzero(largest_part(blocked)), size=(pairs, 2)):
        problems.append((tuple(map(int, np.unravel_index(a, blocked.shape))),
                         tuple(map(int, np.unravel_index(b, blocked.shape))), None, "random"))
    grid_astar(blocked, problems[0][0], problems[0][0], 26)  # compiled code loaded before timing
    grid.route(problems[0][0], problems[0][0])
    rows = bl.interleaved(name, problems, lambda s, t: (grid_astar, (blocked, s, t, 26), grid.route, (s, t)))
    for what, n, (ta, tj, ea, ej) in bl.by_kind(name, rows):
        print(f"| {name} | {what} | {n} | {prep:.2f} | {np.median(ta) * 1e3:.1f} | {np.median(tj) * 1e3:.1f} | "
              f"{np.median(ta) / np.median(tj):.2f} | {ta.mean() * 1e3:.1f} | {tj.mean() * 1e3:.1f} | "
              f"{ta.mean() / tj.mean():.2f} | {int(ea.mean()):,} | {int(ej.mean()):,} | "
              f"{ea.sum() / ta.sum() / 1e6:.2f} | {ea.sum() / tj.sum() / 1e6:.2f} |", flush=True)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--maps", nargs="*", choices=MAPS, default=list(MAPS))
    parser.add_argument("--pairs", type=int, default=20, help="random problems per map (5 on A1)")
    parser.add_argument("--warframe", type=int, default=10, help="longest published problems per Warframe map")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--scan", action="store_true", help="scan straight lines (jump_table=False, as voxel_jps)")
    args = parser.parse_args(argv)
    setting = "26-connected, straight jumps " + ("scanned" if args.scan else "tabled")
    columns = ["prep [s]", "A* median [ms]", "JPS median [ms]", "ratio", "A* mean [ms]", "JPS mean [ms]", "ratio",
               "A* expanded (mean)", "JPS jump points (mean)", "A* [M exp/s]", "JPS, A*-equivalent [M exp/s]"]
    bl.table(setting, columns, lambda name: bench(name, args), args.maps)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
