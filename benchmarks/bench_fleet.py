"""Time the fleet planner and one constrained route on the 60 m x 40 m x 6 m warehouse.

Run from the repository root::

    .venv/bin/python benchmarks/bench_fleet.py              # 0.5 m and 0.25 m voxels
    .venv/bin/python benchmarks/bench_fleet.py --voxels 0.5 --repeat 3 --part route

About three minutes on two idle cores, most of it the reference A* with 26 neighbours.

Two tables, each the best of ``--repeat`` runs (the kernel compiled beforehand):

1. **Fleet**: ``plan_fleet`` for the warehouse's 40 drones (``data/environments/warehouse.json``;
   at 0.25 m every voxel is split in eight and the pads move to the corner sub-voxel), with
   the compiled kernel and with the readable reference A*, 6 and 26 neighbours (26 includes
   the second, 6-neighbour plan of the comparison; the reference is skipped for 26
   neighbours at 0.25 m, where it takes several minutes).
2. **One route** (drone 1, 6 neighbours, the same allowed voxels): the kernel and the
   reference against two peers that answer the same shortest-path question, networkx's
   ``astar_path`` (Manhattan heuristic) on the graph of allowed moves and scipy's
   ``csgraph.dijkstra`` on the same graph as a sparse matrix. Graph construction is timed
   apart ("build"): the peers need it, our searches read the array in place. The peers run
   at 0.5 m only (at 0.25 m the networkx graph alone needs gigabytes).

Not a test: speed is never asserted.
"""

from __future__ import annotations

import argparse

import numpy as np
from timing import best_of  # benchmarks/timing.py, beside this script

from uavplan.constraints import TELLO
from uavplan.data import path as data_path
from uavplan.fleet import plan_fleet
from uavplan.route.plan import cruise_blocked, pad_columns, plan_route
from uavplan.world.rooms import DroneTask, Room


def rounded(values: list) -> list:
    """Lengths rounded to the micrometre (diagonal costs may differ in the last bits)."""
    return [round(v, 6) for v in values]


def warehouse(voxel: float):
    room = Room.load(data_path("environments", "warehouse.json"))
    factor = round(0.5 / voxel)
    vm = room.voxel_map.refine(factor) if factor > 1 else room.voxel_map
    drones = [DroneTask(d.id, tuple(factor * c for c in d.start_cell), tuple(factor * c for c in d.goal_cell))
              for d in room.drones]
    return vm, drones


def allowed_moves(allowed_free: np.ndarray):
    """Edges (a, b) between 6-neighbour allowed voxels, as flat indices (both directions)."""
    idx = np.arange(allowed_free.size).reshape(allowed_free.shape)
    src, dst = [], []
    for axis in range(3):
        lo = [slice(None)] * 3
        hi = [slice(None)] * 3
        lo[axis], hi[axis] = slice(0, -1), slice(1, None)
        both = allowed_free[tuple(lo)] & allowed_free[tuple(hi)]
        src.append(idx[tuple(lo)][both])
        dst.append(idx[tuple(hi)][both])
    a, b = np.concatenate(src), np.concatenate(dst)
    return np.concatenate([a, b]), np.concatenate([b, a])


def peers(vm, drone, repeat: int) -> list[tuple[str, float, float, float]]:
    """(name, build seconds, search seconds, cost) for scipy and networkx on drone's cruise search."""
    import networkx as nx
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra

    band = TELLO.layers(vm.voxel_size, vm.shape[2])
    free = ~cruise_blocked(vm.blocked, band, TELLO.support_below)
    climb, descent = pad_columns(drone.start_cell, drone.goal_cell, band)
    s, t = (int(np.ravel_multi_index(v, vm.shape)) for v in (climb[-1], descent[0]))
    rows = []
    build, (src, dst) = best_of(1, allowed_moves, free)
    build_csr, graph = best_of(1, lambda: coo_matrix((np.ones(len(src)), (src, dst)), shape=(free.size,) * 2).tocsr())
    sec, dist = best_of(repeat, dijkstra, graph, directed=True, indices=s)
    rows.append(("scipy csgraph.dijkstra", build + build_csr, sec, float(dist[t])))
    build_nx, g = best_of(1, lambda: nx.Graph(zip(src.tolist(), dst.tolist())))
    coords = np.stack(np.unravel_index(np.arange(free.size), vm.shape), axis=1)
    h = lambda a, b: float(np.abs(coords[a] - coords[b]).sum())
    sec, path = best_of(repeat, nx.astar_path, g, s, t, heuristic=h)
    rows.append(("networkx astar_path", build + build_nx, sec, float(len(path) - 1)))
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--voxels", type=float, nargs="+", default=[0.5, 0.25])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--part", choices=("fleet", "route", "both"), default="both")
    args = parser.parse_args()
    vm, drones = warehouse(0.5)
    plan_route(vm, drones[0].start_cell, drones[0].goal_cell, TELLO)  # compile the kernel once

    if args.part in ("fleet", "both"):
        fleet_table(args)
    if args.part in ("route", "both"):
        route_table(args)


def fleet_table(args: argparse.Namespace) -> None:
    print("Fleet: 40 drones in the warehouse (plan_fleet, tello limits)")
    print(f"{'voxel [m]':>9} {'voxels':>9} {'moves':>5} {'kernel [s]':>10} {'reference [s]':>13} {'ratio':>6} "
          f"{'same':>4} {'planned':>7} {'total [m]':>9}")
    for voxel in args.voxels:
        vm, drones = warehouse(voxel)
        for connectivity in (6, 26):
            tk, rk = best_of(args.repeat, plan_fleet, vm, drones, TELLO, connectivity=connectivity)
            if connectivity == 6 or voxel >= 0.5:  # the reference with 26 moves at 0.25 m takes minutes
                tr, rr = best_of(1, plan_fleet, vm, drones, TELLO, connectivity=connectivity, engine="reference")
                same = rounded([p.length_m for p in rk.plans.values()]) == rounded(
                    [p.length_m for p in rr.plans.values()])
                ref = f"{tr:>13.3f} {tr / tk:>6.1f} {'yes' if same else 'no':>4}"
            else:
                ref = f"{'(skipped)':>13} {'':>6} {'':>4}"
            print(f"{voxel:>9g} {vm.blocked.size:>9} {connectivity:>5} {tk:>10.3f} {ref} "
                  f"{len(rk.plans):>4}/40 {rk.total_length_m:>9.1f}")



def route_table(args: argparse.Namespace) -> None:
    print("\nOne route: drone 1's cruise search, 6 neighbours (search time; graph building apart)")
    print(f"{'voxel [m]':>9} {'method':<26} {'build [s]':>9} {'search [s]':>10} {'vs kernel':>9} {'cost':>6}")
    for voxel in args.voxels:
        vm, drones = warehouse(voxel)
        d = drones[0]
        tk, rk = best_of(args.repeat, plan_route, vm, d.start_cell, d.goal_cell, TELLO)
        tr, rr = best_of(args.repeat, plan_route, vm, d.start_cell, d.goal_cell, TELLO, engine="reference")
        rows = [("uavplan kernel (numba)", 0.0, tk, rk.cruise.cost), ("uavplan reference", 0.0, tr, rr.cruise.cost)]
        if voxel >= 0.5:
            rows += peers(vm, d, args.repeat)
        for name, build, sec, cost in rows:
            print(f"{voxel:>9g} {name:<26} {build:>9.3f} {sec:>10.4f} {sec / tk:>9.1f} {cost:>6g}")


if __name__ == "__main__":
    main()
