"""2D grid search on the MovingAI maps: uavplan's compiled ``grid_astar`` against peer libraries.

Run from the repository root::

    .venv/bin/python benchmarks/bench_search2d.py            # 4 maps, 300 problems each; a few minutes
    .venv/bin/python benchmarks/bench_search2d.py --quick    # 2 maps, 100 problems each; ~30 s of CPU
    .venv/bin/python benchmarks/bench_search2d.py --maps maze512-1-0 --problems 1000 --slow-problems 50

For every map, problems are picked evenly through its ``.scen`` file (which is sorted by
length, so short and long routes alike), and every peer routes the same problems, one call
each, 8- and 4-connected, interleaved (for each problem every peer in turn, so that the
changing load of a shared machine falls on all alike). The MovingAI optimum (``.scen``, last column) is for 8 moves,
diagonals sqrt 2, **no corner cutting** (a diagonal needs both cells beside it free); each
answer's length is compared with it (1e-4 relative). There is no published 4-connected
optimum for these maps: there, each length is compared with ours, and networkx and
pathfinding (exact searches) check ours.

The peers and their rules, as their own documentation and source state them (installed
versions printed by the run):

============  ===============================================  ====================================
name          what is called (built once per map, not timed)   diagonal moves (8-connected)
============  ===============================================  ====================================
ours          ``uavplan.search.kernel.grid.grid_astar``         sqrt 2, no corner cutting
ours JPS      ``uavplan.search.JumpPointGrid(map).route``       sqrt 2, no corner cutting
              (jump point search, 8-connected only)             (another route, the same length)
ours JPS+LM   ``JumpPointGrid(map, landmarks=8).route``         the same; 8 landmarks' distance
              (differential heuristic)                          tables built once per map
ours A*+LM    ``LandmarkGrid(map, conn, landmarks=8).route``    the same (A* with the landmarks)
C++ heap      ``benchmarks/cpp/grid_astar.cpp``, binary heap    ours, written in C++ (same expansions)
C++ bucket    the same with the bucket queue (4-connected)      (4-connected only)
pyastar2d     ``astar_path(weights, allow_diagonal=True)``      **cost 1**, cuts corners
tcod          ``tcod.path.AStar(cost, diagonal=sqrt 2)``        sqrt 2, cuts corners, stops early
pathfinding   ``AStarFinder(diagonal_movement=``                sqrt 2, no corner cutting
              ``only_when_no_obstacle)``
skimage       ``MCP_Geometric(costs, fully_connected=True)``    sqrt 2, cuts corners (Dijkstra)
networkx      ``astar_path_length`` on the graph of allowed     sqrt 2, no corner cutting
              moves (octile / manhattan heuristic)
============  ===============================================  ====================================

* pyastar2d (``src/cpp/astar.cpp``): a move costs the weight of the cell entered, diagonal
  or not, and a diagonal is taken whenever its end cell is inside the grid with a finite
  weight (blocked cells get ``inf``); the heuristic is the Chebyshev distance (8) or
  manhattan (4). So with diagonals it minimises the number of steps, not the octile length:
  the length of its route (counted here with sqrt 2 diagonals) may be longer or shorter
  than the MovingAI optimum. Its 4-connected search is exact. Each call copies the weight
  array (``weights.flatten()``) and checks its minimum: part of its time.
* tcod's older A* (libtcod ``path_c.c``, the array form ``NodeCostArray``): a move costs the
  entered cell's value times ``diagonal`` for a diagonal (0 = blocked), with no test of the
  cells beside a diagonal (corner cutting), a Euclidean heuristic, float32 costs; and the
  search stops as soon as the goal is first *reached* (queued), not when it is taken off
  the open list, so a route may be longer than the shortest one under its own rules. (The
  newer ``tcod.path.Pathfinder`` takes integer costs only, so sqrt 2 cannot be given.)
* python-pathfinding: ``DiagonalMovement.only_when_no_obstacle`` allows a diagonal only
  when both side cells are walkable (the MovingAI rule), costs 1 and sqrt 2 times the
  entered cell's weight, octile heuristic (manhattan with ``never``); pure Python on a
  grid of node objects, which ``find_path`` resets (every node) before each search.
* scikit-image ``MCP_Geometric``: Dijkstra on the array (stops when the goal's cost is
  final), a move costs its length times the mean of the two cells' costs (1 per free cell;
  ``inf`` cells are ignored), with no test of the cells beside a diagonal.
* networkx: its ``astar_path_length`` on a ``Graph`` of the moves ours allows (built apart,
  not timed, which flatters it), so it answers the MovingAI question exactly.

A 2 x 2 map whose two free cells touch only diagonally, between two blocked ones, confirms the
corner rules: pyastar2d, tcod and skimage step across (length sqrt 2), the others find no route.
Peers that cut corners or count diagonals differently answer a different question: their
lengths are printed as "= / < / >" counts against the optimum and they are marked ``*``;
their ratio is still a time ratio on the same problems. For tcod and pyastar2d the check
column also compares their lengths with skimage's, the exact optimum when corners may be cut
(so a tcod route longer than skimage's is its early stop). ``ratio`` = the peer's median
time over ours (8- or 4-connected, on the same problems; above 1: we are faster). The slow
peers (skimage, whose every call resets full-size arrays, and the pure-Python pathfinding
and networkx) run on ``--slow-problems`` of the picked problems (evenly spread), and their
ratio is to ours on exactly those. Warm-up (numba loading the
kernel) is done before timing. Garbage collection is paused while the peers run. The C++ time
is measured inside the program around the search alone (no process start, no file reading).

Not a test: speed is never asserted.
"""

from __future__ import annotations

import argparse
import gc
import importlib.metadata
import math
import os
import platform
import sys
import time
from dataclasses import dataclass, field

import bench_cpp_reference as cpp  # benchmarks/bench_cpp_reference.py, beside this script
import numpy as np

from uavplan.data import shared_path
from uavplan.search.kernel.grid import grid_astar
from uavplan.search.kernel.jps import JumpPointGrid
from uavplan.search.kernel.landmarks import LandmarkGrid
from uavplan.world import load_map, load_scen

MAPS = {  # name: folder under hog2/maps and hog2/scenarios
    "random512-10-0": "random",
    "maze512-1-0": "mazes",
    "8room_000": "rooms",
    "arena": "dao",
}
SQRT2 = math.sqrt(2.0)
TOL = 1e-4  # relative: the .scen optimum is printed to 5-6 significant digits


@dataclass
class Case:
    name: str
    blocked: np.ndarray
    problems: list  # (start, goal, published 8-connected optimum), cells as (row, column)
    built: dict = field(default_factory=dict)  # (peer, connectivity or None) -> (its structure, seconds)


def load_case(name: str, n: int) -> Case:
    folder = MAPS[name]
    grid = load_map(shared_path("benchmarks", "hog2", "maps", folder, f"{name}.map"))
    scens = load_scen(shared_path("benchmarks", "hog2", "scenarios", folder, f"{name}.map.scen"))
    picked = [scens[i] for i in np.linspace(0, len(scens) - 1, min(n, len(scens))).round().astype(int)]
    return Case(name, np.ascontiguousarray(grid.blocked), [(p.start, p.goal, p.optimal_length) for p in picked])


def octile_length(path) -> float:
    """Length of a route of cells [cells], axis steps 1 and diagonal steps sqrt 2."""
    p = np.asarray(path, dtype=np.int64).reshape(-1, 2)
    if len(p) < 2:
        return 0.0
    diagonal = int(np.count_nonzero(np.all(np.diff(p, axis=0) != 0, axis=1)))
    return (len(p) - 1 - diagonal) + SQRT2 * diagonal


# ---------------------------------------------------------------- peers: build (not timed) and route

def run_ours(blocked, aux, s, t, c):
    return grid_astar(blocked, s, t, c).cost


def build_jps(blocked, c):
    return JumpPointGrid(blocked)


def run_jps(blocked, grid, s, t, c):
    return grid.route(s, t).cost


LANDMARKS = 8  # "ours JPS+LM": the differential heuristic of 8 landmarks (16 MB on a 512 x 512 map)


def build_jps_landmarks(blocked, c):
    return JumpPointGrid(blocked, landmarks=LANDMARKS)


def build_astar_landmarks(blocked, c):
    return LandmarkGrid(blocked, c, landmarks=LANDMARKS)


def run_astar_landmarks(blocked, grid, s, t, c):
    return grid.route(s, t).cost


def build_pyastar2d(blocked, c):
    return np.where(blocked, np.inf, 1.0).astype(np.float32)


def run_pyastar2d(blocked, weights, s, t, c):
    import pyastar2d

    path = pyastar2d.astar_path(weights, s, t, allow_diagonal=(c == 8))
    return math.inf if path is None else octile_length(path)


def build_tcod(blocked, c):
    import tcod.path

    return tcod.path.AStar(np.where(blocked, 0.0, 1.0).astype(np.float32), diagonal=SQRT2 if c == 8 else 0.0)


def run_tcod(blocked, astar, s, t, c):
    steps = astar.get_path(s[0], s[1], t[0], t[1])  # x = first array index; the start is left out
    if not steps:
        return 0.0 if s == t else math.inf
    return octile_length([s, *steps])


def build_pathfinding(blocked, c):
    from pathfinding.core.grid import Grid

    return Grid(matrix=(~blocked).astype(np.int8))  # > 0 walkable (weight 1), 0 an obstacle


def run_pathfinding(blocked, grid, s, t, c):
    from pathfinding.core.diagonal_movement import DiagonalMovement
    from pathfinding.finder.a_star import AStarFinder

    rule = DiagonalMovement.only_when_no_obstacle if c == 8 else DiagonalMovement.never
    path, _runs = AStarFinder(diagonal_movement=rule).find_path(grid.node(s[1], s[0]), grid.node(t[1], t[0]), grid)
    return octile_length([(n.y, n.x) for n in path]) if path else math.inf


def build_skimage(blocked, c):
    from skimage.graph import MCP_Geometric

    return MCP_Geometric(np.where(blocked, np.inf, 1.0), fully_connected=(c == 8))


def run_skimage(blocked, mcp, s, t, c):
    cumulative, _traceback = mcp.find_costs([s], [t])
    return float(cumulative[t])


def build_networkx(blocked, c):
    """The graph of every move ours allows (no corner cutting), nodes as flat indices."""
    import networkx as nx

    free = ~blocked
    rows, cols = blocked.shape
    index = np.arange(blocked.size).reshape(blocked.shape)
    g = nx.Graph()
    g.add_nodes_from(index[free].tolist())
    moves = [(0, 1), (1, 0)] + ([(1, 1), (1, -1)] if c == 8 else [])
    for dr, dc in moves:  # each undirected edge once
        a = (slice(0, rows - dr), slice(max(0, -dc), cols - max(0, dc)))
        b = (slice(dr, rows), slice(max(0, dc), cols - max(0, -dc)))
        ok = free[a] & free[b]
        if dr and dc:  # both cells beside the diagonal free
            ok &= free[slice(0, rows - dr), b[1]] & free[slice(dr, rows), a[1]]
        w = SQRT2 if dr and dc else 1.0
        g.add_weighted_edges_from(zip(index[a][ok].tolist(), index[b][ok].tolist(), [w] * int(ok.sum())))
    return g


def run_networkx(blocked, graph, s, t, c):
    import networkx as nx

    cols = blocked.shape[1]

    def h(a, b):
        dr, dc = abs(a // cols - b // cols), abs(a % cols - b % cols)
        return float(dr + dc) if c == 4 else max(dr, dc) + (SQRT2 - 1) * min(dr, dc)

    try:
        return nx.astar_path_length(graph, s[0] * cols + s[1], t[0] * cols + t[1], heuristic=h, weight="weight")
    except nx.NetworkXNoPath:
        return math.inf


@dataclass
class Peer:
    name: str
    run: object
    build: object = None
    cuts_corners: bool = False  # 8-connected: answers a different question than MovingAI's
    slow: bool = False  # only --slow-problems of the problems
    same_for_both: bool = False  # its structure does not depend on the connectivity
    version: str = ""
    connectivity: tuple = (4, 8)  # the connectivities it can search


PEERS = [
    Peer("ours", run_ours, version="uavplan"),
    Peer("ours JPS", run_jps, build_jps, version="uavplan", connectivity=(8,)),
    Peer("ours JPS+LM", run_jps, build_jps_landmarks, version="uavplan", connectivity=(8,)),
    Peer("ours A*+LM", run_astar_landmarks, build_astar_landmarks, version="uavplan"),
    Peer("pyastar2d", run_pyastar2d, build_pyastar2d, cuts_corners=True, same_for_both=True, version="pyastar2d"),
    Peer("tcod", run_tcod, build_tcod, cuts_corners=True, version="tcod"),
    Peer("skimage", run_skimage, build_skimage, cuts_corners=True, slow=True, version="scikit-image"),
    Peer("pathfinding", run_pathfinding, build_pathfinding, slow=True, same_for_both=True, version="pathfinding"),
    Peer("networkx", run_networkx, build_networkx, slow=True, version="networkx"),
]


@dataclass
class Timing:
    seconds: list = field(default_factory=list)
    lengths: list = field(default_factory=list)
    build: float = 0.0


def time_peers(case: Case, c: int, chosen: dict) -> dict:
    """Route the problems with every peer, interleaved: for each problem all peers in turn
    (in an order rotated per problem), so that the changing load of a shared machine falls on
    all of them alike. ``chosen`` maps a peer's name to the problem indices it routes."""
    out, aux = {}, {}
    peers = [p for p in PEERS if c in p.connectivity]
    for peer in peers:
        key = (peer.name, None if peer.same_for_both else c)
        if key not in case.built:
            case.built.pop((peer.name, 4 if c == 8 else 8), None)  # the other connectivity's
            t0 = time.perf_counter()
            built = peer.build(case.blocked, c) if peer.build else None
            case.built[key] = (built, time.perf_counter() - t0)
        aux[peer.name], seconds = case.built[key]
        out[peer.name] = Timing(build=seconds)
    s0, t0_ = case.problems[0][:2]
    for peer in peers:  # our compiled kernels loaded (numba cache, or compiled) before timing
        if peer.version == "uavplan":
            peer.run(case.blocked, aux[peer.name], s0, t0_, c)
    gc.collect()
    gc.disable()
    try:
        for i, (s, t, _published) in enumerate(case.problems):
            k = i % len(peers)
            for peer in peers[k:] + peers[:k]:
                if i not in chosen[peer.name]:
                    continue
                t0 = time.perf_counter()
                length = peer.run(case.blocked, aux[peer.name], s, t, c)
                out[peer.name].seconds.append(time.perf_counter() - t0)
                out[peer.name].lengths.append(length)
    finally:
        gc.enable()
    aux.clear()
    return out


def compare(lengths, reference) -> tuple[int, int, int]:
    """How many lengths equal, undercut and exceed the reference ones (1e-4 relative)."""
    eq = lt = gt = 0
    for a, b in zip(lengths, reference):
        if (math.isinf(a) and math.isinf(b)) or math.isclose(a, b, rel_tol=TOL):
            eq += 1
        elif a < b:
            lt += 1
        else:
            gt += 1
    return eq, lt, gt


def bench_map(case: Case, c: int, n_slow: int, rows: list) -> None:
    """Print one row per peer for one map and connectivity, and append summary rows."""
    problems = case.problems
    slow_idx = np.linspace(0, len(problems) - 1, min(n_slow, len(problems))).round().astype(int).tolist()
    slow_idx = sorted(set(slow_idx))
    everything = list(range(len(problems)))
    peers = [p for p in PEERS if c in p.connectivity]
    chosen = {p.name: (slow_idx if p.slow else everything) for p in peers}
    timings = time_peers(case, c, {name: set(idx) for name, idx in chosen.items()})
    results = {p.name: (timings[p.name], chosen[p.name]) for p in peers}
    # the C++ reference: heap (8 and 4), bucket (4, the kernel's queue there)
    for queue in ("heap",) + (("bucket",) if c == 4 else ()):
        out = cpp.run(case.blocked, [(s, t) for s, t, _ in problems], c, queue)
        if out is not None:
            results[f"C++ {queue}"] = (Timing([x[2] for x in out], [x[0] for x in out]), list(range(len(problems))))
            results[f"C++ {queue}"] += (out,)
    ours, _ = results["ours"][:2]
    published = [p for _s, _t, p in problems]
    reference = published if c == 8 else ours.lengths
    what = "published optimum" if c == 8 else "ours"
    for name, entry in results.items():
        timing, idx = entry[0], entry[1]
        ref = [reference[i] for i in idx]
        eq, lt, gt = compare(timing.lengths, ref)
        peer = next((p for p in PEERS if p.name == name), None)
        cuts = c == 8 and peer is not None and peer.cuts_corners
        ours_t = np.array([ours.seconds[i] for i in idx])
        med, mean = np.median(timing.seconds), np.mean(timing.seconds)
        ratio_med, ratio_mean = med / np.median(ours_t), mean / np.mean(ours_t)
        note = ""
        if len(entry) == 3:  # C++: the expansions against ours (same open list only)
            same_queue = (name == "C++ heap") == (c == 8)
            if same_queue:
                exp_ours = [grid_astar(case.blocked, s, t, c).n_expanded for s, t, _ in problems]
                note = "same expansions" if exp_ours == [x[1] for x in entry[2]] else "expansions DIFFER"
        if cuts and name != "skimage" and "skimage" in results:  # against the corner-cutting optimum
            sk_timing, sk_idx = results["skimage"][:2]
            mine = dict(zip(idx, timing.lengths))
            e2, l2, g2 = compare([mine[i] for i in sk_idx], sk_timing.lengths)
            note = f"vs skimage (cutting optimum): {e2} =, {l2} <, {g2} >"
        lengths = f"{eq}/{len(ref)} = {what}" + (f", {lt} <, {gt} >" if lt or gt else "")
        mark = "*" if cuts else ""
        print(f"| {case.name} | {c} | {name}{mark} | {len(idx)} | {med * 1e3:.3f} | {mean * 1e3:.3f} | "
              f"{ratio_med:.2f} | {ratio_mean:.2f} | {lengths} | {timing.build:.2f} | {note} |", flush=True)
        rows.append((case.name, c, name, len(idx), med, ratio_med, eq == len(ref), mark))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--maps", nargs="*", choices=list(MAPS), help="default: all four (quick: random, rooms)")
    parser.add_argument("--problems", type=int, help="problems per map (default 300; quick 120)")
    parser.add_argument("--slow-problems", type=int, help="of those, for skimage, pathfinding and networkx "
                        "(default 40; quick 5)")
    parser.add_argument("--connectivity", nargs="*", type=int, default=[8, 4], choices=[4, 8])
    parser.add_argument("--quick", action="store_true", help="random512-10-0 and 8room_000, fewer problems")
    args = parser.parse_args(argv)
    maps = args.maps or (["random512-10-0", "8room_000"] if args.quick else list(MAPS))
    n = args.problems or (100 if args.quick else 300)
    n_slow = args.slow_problems if args.slow_problems is not None else (5 if args.quick else 40)

    model = next((line.split(":", 1)[1].strip() for line in open("/proc/cpuinfo") if line.startswith("model name")),
                 platform.processor())
    print(f"{time.strftime('%Y-%m-%d %H:%M', time.gmtime())} UTC; machine: {model}, {os.cpu_count()} cores; "
          f"load average at start {os.getloadavg()[0]:.2f}")
    versions = []
    for p in PEERS[1:]:
        try:
            versions.append(f"{p.name} {importlib.metadata.version(p.version)}")
        except importlib.metadata.PackageNotFoundError:
            versions.append(f"{p.name} missing")
    print(f"python {platform.python_version()}, numpy {np.__version__}; " + ", ".join(versions))
    binary = cpp.build()
    if binary is not None:
        print(f"C++ reference: {cpp.compiler()} {cpp.FLAGS} ({binary})")
    print(f"{n} problems per map, {n_slow} of them for skimage, pathfinding and networkx\n")
    print("| map | conn | peer | problems | median [ms] | mean [ms] | ratio (median) | ratio (mean) | lengths "
          "| build [s] | check |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    rows: list = []
    for name in maps:
        case = load_case(name, n)
        for c in args.connectivity:
            bench_map(case, c, n_slow, rows)

    names = list(dict.fromkeys(r[2] for r in rows if r[2] != "ours"))
    print("\nSummary: ours median per problem [ms], and each peer's median time as a multiple of ours "
          "(* cuts corners or counts diagonals as 1, so another length; ! a length differs from the reference)\n")
    print("| map | conn | ours [ms] | " + " | ".join(names) + " |")
    print("|---" * (3 + len(names)) + "|")
    for name in maps:
        for c in args.connectivity:
            mine = {r[2]: r for r in rows if r[0] == name and r[1] == c}
            cells = []
            for peer in names:
                r = mine.get(peer)
                cells.append("–" if r is None else f"{r[5]:.2f}{r[7]}" + ("" if r[6] or r[7] else " !"))
            print(f"| {name} | {c} | {mine['ours'][4] * 1e3:.2f} | " + " | ".join(cells) + " |")
    print(f"\nload average at the end {os.getloadavg()[0]:.2f} (2 cores, shared with other work: one run, noisy)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
