"""A* with landmarks (``LandmarkGrid``) against plain compiled A* (``grid_astar``) on 3D maps.

Run from the repository root::

    .venv/bin/python benchmarks/bench_landmarks.py                    # four maps, ~3 min
    .venv/bin/python benchmarks/bench_landmarks.py --maps building-128 --pairs 50 --landmarks 8
    .venv/bin/python benchmarks/bench_landmarks.py --connectivity 6      # the thesis's six neighbours

For every map (the synthetic building and random maps of ``bench_search3d.py``, and the Warframe
``Complex`` map with its published problems), the landmark table is built once (timed apart:
``build``), then both searches route the same problems, interleaved, one call each (26
neighbours unless ``--connectivity`` says otherwise): the
corner-to-corner route of ``bench_search3d.py`` (the best case for landmarks: farthest-point
selection puts landmarks in corners), ``--pairs`` random pairs of free voxels of the landmarks'
connected part (seeded), and for Warframe the longest problems of its ``.3dscen`` file (as in
``bench_search3d.py``; their published 26-connected optimum is checked at 26 neighbours). Both must
give the same cost on every problem. Printed: median and mean time per route, cells expanded, and the
ratio plain / landmarks.

Warframe ``A1`` (89 M voxels) is left out: four landmarks' table would take 2.7 GiB, over
``LandmarkGrid``'s default limit. Not a test: speed is never asserted.
"""

from __future__ import annotations

import argparse
import gc
import os
import platform
import time

import bench_search3d as b3  # benchmarks/bench_search3d.py, beside this script
import numpy as np

from uavplan.search import LandmarkGrid, grid_astar

MAPS = ("building-128", "building-400x400x40", "random-400x400x40", "warframe-Complex")


def load(name: str, warframe_problems: int) -> b3.Case:
    if name.startswith("warframe-"):
        return b3.warframe_case(name.split("-", 1)[1], warframe_problems)
    kind, size = name.split("-", 1)
    shape = tuple(int(v) for v in size.split("x")) if "x" in size else (int(size),) * 3
    return b3.synthetic_case(kind, shape)


def timed(fn, *args):
    t0 = time.perf_counter()
    out = fn(*args)
    return time.perf_counter() - t0, out


def bench(name: str, args) -> None:
    case = load(name, args.warframe)
    blocked = case.blocked
    c = args.connectivity
    build, grid = timed(LandmarkGrid, blocked, c, args.landmarks)
    problems = [(s, t, opt, "listed") for s, t, opt in case.problems]
    reach = np.flatnonzero(np.isfinite(grid._table[:, 0]))  # the landmarks' connected part
    rng = np.random.default_rng(args.seed)
    for a, b in rng.choice(reach, size=(args.pairs, 2)):
        problems.append((tuple(map(int, np.unravel_index(a, blocked.shape))),
                         tuple(map(int, np.unravel_index(b, blocked.shape))), None, "random"))
    grid_astar(blocked, problems[0][0], problems[0][1], c)  # compiled code loaded before timing
    grid.route(problems[0][0], problems[0][1])
    rows = []
    gc.collect()
    gc.disable()
    try:
        for k, (s, t, opt, kind) in enumerate(problems):
            order = [("plain", grid_astar, (blocked, s, t, c)), ("landmarks", grid.route, (s, t))]
            got = {}
            for label, fn, fargs in order[k % 2:] + order[:k % 2]:  # alternate who goes first
                got[label] = timed(fn, *fargs)
            (tp, rp), (tl, rl) = got["plain"], got["landmarks"]
            if rp.found != rl.found or (rp.found and abs(rp.cost - rl.cost) > 1e-9 * max(1.0, rp.cost)):
                raise SystemExit(f"{name}: costs differ on {s} -> {t}: {rp.cost} and {rl.cost}")
            if opt is not None and c == 26 and abs(rl.cost - opt) > 1e-4 * max(1.0, opt):
                raise SystemExit(f"{name}: {s} -> {t} cost {rl.cost}, published optimum {opt}")
            rows.append((kind, tp, tl, rp.n_expanded, rl.n_expanded))
    finally:
        gc.enable()
    for kind in ("listed", "random"):
        sel = [r for r in rows if r[0] == kind]
        if not sel:
            continue
        tp, tl = np.array([r[1] for r in sel]), np.array([r[2] for r in sel])
        ep, el = np.array([r[3] for r in sel]), np.array([r[4] for r in sel])
        what = "published problems" if name.startswith("warframe") else "corner to corner"
        what = what if kind == "listed" else "random pairs"
        print(f"| {name} | {what} | {len(sel)} | {build:.1f} | {np.median(tp) * 1e3:.1f} | "
              f"{np.median(tl) * 1e3:.1f} | {np.median(tp) / np.median(tl):.1f} | {tp.mean() * 1e3:.1f} | "
              f"{tl.mean() * 1e3:.1f} | {tp.mean() / tl.mean():.1f} | {int(ep.mean()):,} | {int(el.mean()):,} |",
              flush=True)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--maps", nargs="*", choices=MAPS, default=list(MAPS))
    parser.add_argument("--landmarks", type=int, default=4)
    parser.add_argument("--pairs", type=int, default=30, help="random problems per map")
    parser.add_argument("--warframe", type=int, default=20, help="published problems of Complex")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--connectivity", type=int, default=26, choices=[6, 18, 26])
    args = parser.parse_args(argv)
    model = next((line.split(":", 1)[1].strip() for line in open("/proc/cpuinfo") if line.startswith("model name")),
                 platform.processor())
    print(f"{time.strftime('%Y-%m-%d %H:%M', time.gmtime())} UTC; machine: {model}, {os.cpu_count()} cores; "
          f"load average at start {os.getloadavg()[0]:.2f}; {args.connectivity}-connected, {args.landmarks} "
          "landmarks\n")
    print("| map | problems | n | build [s] | plain median [ms] | landmarks median [ms] | ratio | "
          "plain mean [ms] | landmarks mean [ms] | ratio | plain expanded (mean) | landmarks expanded (mean) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for name in args.maps:
        bench(name, args)
    print(f"\nload average at the end {os.getloadavg()[0]:.2f} (2 cores shared with other work: one run, noisy)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
