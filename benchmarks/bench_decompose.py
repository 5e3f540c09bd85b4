"""Time the vertical decomposition and the roadmap for rooms of 10 to 10 000 obstacle vertices.

Run from the repository root::

    .venv/bin/python benchmarks/bench_decompose.py            # sizes 10 100 1000 10000
    .venv/bin/python benchmarks/bench_decompose.py --sizes 10 100 --repeat 5

Each room is ``PolygonMap.random``: n / 10 non-convex star-shaped obstacles of 10 vertices,
one per unit square slot, in general position (so the sweep makes n + h + 1 cells). The
table shows the best of ``--repeat`` runs of ``vertical_decomposition`` and ``roadmap``,
the growth factor between consecutive sizes (n log n predicts 10 * log(10 n) / log(n)
for a tenfold n, e.g. 20 from 10 to 100 and 13.3 from 1000 to 10000; linear would be 10),
and t / (n log2 n), which stays flat when the growth is n log n.

For scale, the same free space is also triangulated by GEOS's constrained Delaunay
triangulation (``shapely.constrained_delaunay_triangles``, C++), a different
decomposition of the same input into convex pieces: it is not the thesis's algorithm, but
says what a compiled library spends on the same polygons. Garbage collection is paused
while a run is timed (as :mod:`timeit` does); with it on, the largest size is about 20 %
slower. Not a test: speed is never asserted.
"""

from __future__ import annotations

import argparse
import math

import numpy as np
import shapely
from timing import best_of  # benchmarks/timing.py, beside this script

from uavplan.decompose import roadmap, vertical_decomposition
from uavplan.world.polygon_map import PolygonMap

VERTICES_PER_OBSTACLE = 10




def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[10, 100, 1000, 10000],
                    help="numbers of obstacle vertices (multiples of 10)")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--seed", type=int, default=2021)
    args = ap.parse_args(argv)

    print(f"{'n':>6} {'h':>5} {'cells':>6} {'check ms':>9} {'decomp ms':>10} {'roadmap ms':>11} "
          f"{'total ms':>9} {'x prev':>7} {'nlogn x':>8} {'t/(n log2 n) us':>16} {'GEOS CDT ms':>12} {'ours/GEOS':>10}")
    previous = None
    for n in args.sizes:
        rng = np.random.default_rng(args.seed)
        h = max(1, n // VERTICES_PER_OBSTACLE)
        t_check, room = best_of(1, PolygonMap.random, rng, h, VERTICES_PER_OBSTACLE)
        repeat = args.repeat if n <= 1000 else max(1, args.repeat // 2)
        t_dec, cells = best_of(repeat, vertical_decomposition, room)
        t_road, graph = best_of(repeat, roadmap, cells)
        free = room.free_space()
        t_geos, _ = best_of(repeat, shapely.constrained_delaunay_triangles, free)
        total = t_dec + t_road
        nv = room.n_vertices
        growth = f"{total / previous[1]:7.1f}" if previous else f"{'':>7}"
        predicted = f"{nv * math.log(nv) / (previous[0] * math.log(previous[0])):8.1f}" if previous else f"{'':>8}"
        print(f"{nv:>6} {h:>5} {len(cells.cells):>6} {t_check * 1e3:>9.1f} {t_dec * 1e3:>10.2f} "
              f"{t_road * 1e3:>11.2f} {total * 1e3:>9.2f} {growth} {predicted} "
              f"{total / (nv * math.log2(nv)) * 1e6:>16.3f} {t_geos * 1e3:>12.2f} {total / t_geos:>10.1f}")
        assert len(cells.cells) == nv + h + 1 and graph.number_of_nodes() == len(cells.cells) + len(cells.boundaries)
        previous = (nv, total)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
