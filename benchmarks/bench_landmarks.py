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
    rows = interleaved(name, problems, lambda s, t: (grid_astar, (blocked, s, t, c), grid.route, (s, t)),
                       check_optimum=c == 26)
    for what, n, (tp, tl, ep, el) in by_kind(name, rows):
        print(f"| {name} | {what} | {n} | {build:.1f} | {np.median(tp) * 1e3:.1f} | "
              f"{np.median(tl) * 1e3:.1f} | {np.median(tp) / np.median(tl):.1f} | {tp.mean() * 1e3:.1f} | "
              f"{tl.mean() * 1e3:.1f} | {tp.mean() / tl.mean():.1f} | {int(ep.mean()):,} | {int(el.mean()):,} |",
              flush=True)


def interleaved(name: str, problems: list, calls, check_optimum: bool = True) -> list:
    """Each problem ``(start, goal, optimum or None, kind)`` solved by both searches of
    ``calls(start, goal) -> (fn_a, args_a, fn_b, args_b)``, one call each, who goes first
    alternating, the garbage collector paused. Both must give the same cost, and the published
    optimum where one is given (``check_optimum``); else the run stops. Rows ``(kind, seconds a,
    seconds b, expanded a, expanded b)``."""
    rows = []
    gc.collect()
    gc.disable()
    try:
        for k, (s, t, opt, kind) in enumerate(problems):
            fa, aa, fb, ab = calls(s, t)
            if k % 2:
                (tb, rb), (ta, ra) = timed(fb, *ab), timed(fa, *aa)
            else:
                (ta, ra), (tb, rb) = timed(fa, *aa), timed(fb, *ab)
            if ra.found != rb.found or (ra.found and abs(ra.cost - rb.cost) > 1e-9 * max(1.0, ra.cost)):
                raise SystemExit(f"{name}: costs differ on {s} -> {t}: {ra.cost} and {rb.cost}")
            if opt is not None and check_optimum and abs(rb.cost - opt) > 1e-4 * max(1.0, opt):
                raise SystemExit(f"{name}: {s} -> {t} cost {rb.cost}, published optimum {opt}")
            rows.append((kind, ta, tb, ra.n_expanded, rb.n_expanded))
    finally:
        gc.enable()
    return rows


def by_kind(name: str, rows: list):
    """Per kind of problem: ``(what, count, (seconds a, seconds b, expanded a, expanded b))`` as arrays."""
    for kind in ("listed", "random"):
        sel = [r for r in rows if r[0] == kind]
        if sel:
            what = "published problems" if name.startswith("warframe") else "corner to corner"
            yield (what if kind == "listed" else "random pairs"), len(sel), tuple(
                np.array([r[i] for r in sel]) for i in range(1, 5))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--maps", nargs="*", choices=MAPS, default=list(MAPS))
    parser.add_argument("--landmarks", type=int, default=4)
    parser.add_argument("--pairs", type=int, default=30, help="random problems per map")
    parser.add_argument("--warframe", type=int, default=20, help="published problems of Complex")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--connectivity", type=int, default=26, choices=[6, 18, 26])
    args = parser.parse_args(argv)
    table(f"{args.connectivity}-connected, {args.landmarks} landmarks",
          ["build [s]", "plain median [ms]", "landmarks median [ms]", "ratio", "plain mean [ms]",
           "landmarks mean [ms]", "ratio", "plain expanded (mean)", "landmarks expanded (mean)"],
          lambda name: bench(name, args), args.maps)
    return 0


def table(setting: str, columns: list[str], row, maps) -> None:
    """Print the machine and time, then a markdown table of ``map | problems | n | columns``, one
    ``row(name)`` call per map (it prints its rows), then the load at the end."""
    model = next((line.split(":", 1)[1].strip() for line in open("/proc/cpuinfo") if line.startswith("model name")),
                 platform.processor())
    print(f"{time.strftime('%Y-%m-%d %H:%M', time.gmtime())} UTC; machine: {model}, {os.cpu_count()} cores; "
          f"load average at start {os.getloadavg()[0]:.2f}; {setting}\n")
    heads = ["map", "problems", "n", *columns]
    print("| " + " | ".join(heads) + " |")
    print("|" + "---|" * len(heads))
    for name in maps:
        row(name)
    print(f"\nload average at the end {os.getloadavg()[0]:.2f} (2 cores shared with other work: one run, noisy)")


if __name__ == "__main__":
    raise SystemExit(main())
