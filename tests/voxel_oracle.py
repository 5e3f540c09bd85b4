"""An independent description of the drone's allowed moves in a voxel room, for the tests.

Written apart from uavplan.route.plan and uavplan.search.kernel.grid: it builds the directed
graph of every allowed move as a scipy sparse matrix and lets scipy's Dijkstra find the
shortest route. The rules, from the issue text (Reibán 2021, Fig. 43-44):

* a drone starts on its start pad (layer 0) and climbs straight up, one layer per move,
  to the take-off layer: the lowest layer above layer 0 that the SDK can reach from the
  take-off height with one ``up`` (its centre at the take-off height, or at least the
  smallest move above it); every voxel of that column must be free;
* it then cruises between free voxels above layer 0 whose centres are at or above the
  minimum and at or below the maximum height (and, with the support rule, whose voxel
  below is free; the floor is not free); a move changes each coordinate by -1, 0 or +1,
  changes at most 1 (6 moves), 2 (18) or 3 (26) coordinates, costs its Euclidean length,
  and is allowed only when every voxel of its bounding box is a cruise voxel;
* it ends in the voxel above the goal pad in the lowest layer above layer 0 at or above
  the minimum height and descends straight down onto the pad; that column must be free.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

TOL = 1e-9


def first_layer_at_or_above(height: float, voxel: float) -> int:
    k = 0
    while (k + 0.5) * voxel < height - TOL:
        k += 1
    return k


def takeoff_layer(limits, voxel: float) -> int:
    """The take-off layer: climbing to it from the take-off height is 0 or at least the smallest move."""
    for k in itertools.count(1):
        climb = (k + 0.5) * voxel - limits.takeoff_height_m
        if abs(climb) <= TOL or climb >= limits.min_move_m - TOL:
            return k
    raise AssertionError("unreachable")


def landing_layer(limits, voxel: float) -> int:
    """The layer the route descends onto the goal pad from (the lowest cruise layer)."""
    return max(1, first_layer_at_or_above(limits.min_height_m, voxel))


def cruise_voxels(blocked: np.ndarray, voxel: float, limits) -> np.ndarray:
    nz = blocked.shape[2]
    centres = (np.arange(nz) + 0.5) * voxel
    layer_ok = (centres >= limits.min_height_m - TOL) & (centres <= limits.max_height_m + TOL)
    layer_ok[0] = False  # the pads' layer
    ok = ~blocked & layer_ok[None, None, :]
    if limits.support_below:
        below_free = np.zeros_like(ok)
        below_free[:, :, 1:] = ~blocked[:, :, :-1]
        ok &= below_free
    return ok


def moves(connectivity: int) -> list[tuple[int, int, int]]:
    most = {6: 1, 18: 2, 26: 3}[connectivity]
    return [d for d in itertools.product((-1, 0, 1), repeat=3) if 1 <= sum(map(abs, d)) <= most]


def _shifted(mask: np.ndarray, d) -> np.ndarray:
    """out[p] = mask[p + d], False where p + d is outside."""
    out = np.zeros_like(mask)
    src = tuple(slice(max(0, c), n + min(0, c)) for c, n in zip(d, mask.shape))
    dst = tuple(slice(max(0, -c), n + min(0, -c)) for c, n in zip(d, mask.shape))
    out[dst] = mask[src]
    return out


def move_edges(ok: np.ndarray, connectivity: int):
    """(sources, targets, weights) of every allowed move between ``ok`` voxels (flat indices)."""
    src, dst, w = [], [], []
    for d in moves(connectivity):
        good = ok.copy()
        for corner in itertools.product(*[(0, c) if c else (0,) for c in d]):
            good &= _shifted(ok, corner)
        p = np.argwhere(good)
        q = p + np.asarray(d)
        src.append(np.ravel_multi_index(p.T, ok.shape))
        dst.append(np.ravel_multi_index(q.T, ok.shape))
        w.append(np.full(len(p), math.sqrt(sum(c * c for c in d))))
    return np.concatenate(src), np.concatenate(dst), np.concatenate(w)


def shortest(n: int, src, dst, w, source: int, target: int) -> float:
    graph = coo_matrix((w, (src, dst)), shape=(n, n)).tocsr()
    return float(dijkstra(graph, directed=True, indices=source)[target])


def constrained_cost(blocked: np.ndarray, voxel: float, limits, start_cell, goal_cell, connectivity: int) -> float:
    """Least cost [voxels, centre to centre] of a floor-to-floor route, inf when there is none."""
    blocked = np.asarray(blocked, bool)
    nx_, ny_, _nz = blocked.shape
    takeoff = takeoff_layer(limits, voxel)
    landing = landing_layer(limits, voxel)
    (si, sj), (gi, gj) = start_cell, goal_cell
    if not (0 <= si < nx_ and 0 <= sj < ny_ and 0 <= gi < nx_ and 0 <= gj < ny_):
        return math.inf
    ok = cruise_voxels(blocked, voxel, limits)
    src, dst, w = move_edges(ok, connectivity)
    n = blocked.size
    flat = lambda i, j, k: int(np.ravel_multi_index((i, j, k), blocked.shape))
    # climb nodes n + k stand for (si, sj, k) on the way up, k < takeoff; descent nodes n + takeoff + k
    extra_src, extra_dst = [], []
    if any(blocked[si, sj, k] for k in range(takeoff + 1)) or any(blocked[gi, gj, k] for k in range(landing + 1)):
        return math.inf
    climb = [n + k for k in range(takeoff)] + [flat(si, sj, takeoff)]
    descent = [flat(gi, gj, landing)] + [n + takeoff + k for k in range(landing - 1, -1, -1)]
    for a, b in itertools.chain(zip(climb, climb[1:]), zip(descent, descent[1:])):
        extra_src.append(a)
        extra_dst.append(b)
    size = n + takeoff + landing
    src = np.concatenate([src, extra_src]).astype(int)
    dst = np.concatenate([dst, extra_dst]).astype(int)
    w = np.concatenate([w, np.ones(len(extra_src))])
    if not ok[si, sj, takeoff] or not ok[gi, gj, landing]:
        return math.inf
    return shortest(size, src, dst, w, climb[0], descent[-1])


def plain_cost(blocked: np.ndarray, start, goal, connectivity: int) -> float:
    """Least cost between two free voxels with every free voxel allowed (plain 3D A*)."""
    ok = ~np.asarray(blocked, bool)
    src, dst, w = move_edges(ok, connectivity)
    return shortest(ok.size, src, dst, w, int(np.ravel_multi_index(start, ok.shape)),
                    int(np.ravel_multi_index(goal, ok.shape)))


def too_close(a, b, voxel: float, horizontal: float, vertical: float) -> list:
    """Voxel pairs of two routes whose centres are closer than the separation on every axis (loops)."""
    bad = []
    for p in a:
        for q in b:
            dx, dy, dz = (abs(x - y) * voxel for x, y in zip(p, q))
            if dx < horizontal - TOL and dy < horizontal - TOL and dz < vertical - TOL:
                bad.append((tuple(p), tuple(q)))
    return bad
