"""Independent checks of planned routes: one drone's route, and the separation of two.

Written apart from the planner (:mod:`uavplan.route.plan`, :mod:`uavplan.fleet`): it
shares no code with it except the map and limits objects, and recomputes every layer
from the heights, so a planner bug is not mirrored here. Each check returns a list of
problems in words (empty when the route is valid); the tests apply it to every route the
planners return.

Examples
--------
>>> from uavplan.world.voxel_map import VoxelMap
>>> from uavplan.constraints import TELLO
>>> room = VoxelMap.from_voxels((4, 1, 4), [], 0.5)
>>> good = [(0, 0, 0), (0, 0, 1), (0, 0, 2), (1, 0, 2), (2, 0, 2), (2, 0, 1), (2, 0, 0)]
>>> check_route(good, room, TELLO)
[]
>>> slide = [(0, 0, 0), (1, 0, 0), (1, 0, 1), (1, 0, 2), (2, 0, 2), (2, 0, 1), (2, 0, 0)]
>>> check_route(slide, room, TELLO)[0]
'the route must climb straight up from its start pad to layer 2, but voxel 1 is (1, 0, 0)'
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from typing import Any

import numpy as np

from uavplan.constraints import resolve_limits

_TOL = 1e-9


def _first_layer_at_or_above(height: float, voxel: float) -> int:
    """The lowest layer above the pads' layer 0 whose centre is at or above ``height`` [m]."""
    k = 1
    while (k + 0.5) * voxel < height - _TOL:
        k += 1
    return k


def _takeoff_layer(takeoff: float, min_move: float, voxel: float) -> int:
    """The lowest layer from 1 up reached from ``takeoff`` [m] with no climb or one of at least ``min_move`` [m]."""
    k = 1
    while True:
        up = (k + 0.5) * voxel - takeoff
        if abs(up) <= _TOL or up >= min_move - _TOL:
            return k
        k += 1


def _check_inputs(route: Sequence[Sequence[int]], voxel_map: Any, limits: Any,
                  blocked: np.ndarray | None) -> tuple[Any, np.ndarray, list[tuple[int, ...]]]:
    """The limits, the occupancy (the room's, plus ``blocked``) and the route as integer tuples."""
    occ = np.asarray(voxel_map.blocked, dtype=bool)
    if blocked is not None:
        occ = occ | np.asarray(blocked, dtype=bool)
    return resolve_limits(limits), occ, [tuple(int(c) for c in p) for p in route]


def _end_layers(limits: Any, voxel_size: float) -> tuple[int, int]:
    """The take-off layer and the landing layer (the lowest at or above the minimum height) of
    ``limits`` in voxels of ``voxel_size`` [m], recomputed from the heights."""
    return (_takeoff_layer(limits.takeoff_height_m, limits.min_move_m, voxel_size),
            _first_layer_at_or_above(limits.min_height_m, voxel_size))


def _pad_problems(route: Sequence[tuple], start_cell: Sequence[int] | None,
                  goal_cell: Sequence[int] | None) -> list[str]:
    """A route's first and last points against the start and goal pads (when given)."""
    s, g = route[0], route[-1]
    problems = []
    if start_cell is not None and tuple(start_cell) != s[:2]:
        problems.append(f"the route starts over {s[:2]}, not over the start pad {tuple(start_cell)}")
    if goal_cell is not None and tuple(goal_cell) != g[:2]:
        problems.append(f"the route ends over {g[:2]}, not over the goal pad {tuple(goal_cell)}")
    return problems


def check_route(route: Sequence[Sequence[int]], voxel_map: Any, limits: Any,
                start_cell: Sequence[int] | None = None, goal_cell: Sequence[int] | None = None,
                blocked: np.ndarray | None = None) -> list[str]:
    """Problems of one drone's voxel route (empty list: the route is valid).

    Checks: at least two voxels, each inside the room and free (in ``voxel_map`` and in
    ``blocked`` when given); every step a move of ``limits.connectivity`` (6: one axis,
    18: up to two, 26: up to three, each by one voxel) whose bounding box is free; the
    climb straight up from the start pad (layer 0) to the take-off layer (the lowest
    layer from 1 up whose centre is at the take-off height or at least
    ``limits.min_move_m`` above it: the climb after ``takeoff`` is 0 or a move the SDK can
    fly); the descent straight down from the lowest layer from 1 up at or above the
    minimum height onto the goal pad; every voxel in between at or above the minimum and
    at or below the maximum height, and above layer 0; with ``limits.support_below``, a
    free voxel under every cruise voxel; and the pads, when given.
    """
    limits, occ, route = _check_inputs(route, voxel_map, limits, blocked)
    v = voxel_map.voxel_size
    shape = occ.shape
    if len(route) < 2:
        return [f"a route needs at least two voxels, got {len(route)}"]
    problems: list[str] = []

    def free(p: tuple) -> bool:
        return all(0 <= c < n for c, n in zip(p, shape)) and not occ[p]

    for n, p in enumerate(route):
        if len(p) != 3 or not all(0 <= c < s for c, s in zip(p, shape)):
            return [f"voxel {n} {p} is outside the room {shape}"]
        if occ[p]:
            problems.append(f"voxel {n} {p} is occupied")
    max_axes = {6: 1, 18: 2, 26: 3}[limits.connectivity]
    for n, (a, b) in enumerate(zip(route, route[1:])):
        d = tuple(y - x for x, y in zip(a, b))
        moved = sum(1 for c in d if c)
        if not all(c in (-1, 0, 1) for c in d) or moved == 0 or moved > max_axes:
            problems.append(f"step {n} {a} -> {b} is not a {limits.connectivity}-connected move")
            continue
        if moved > 1:
            for corner in itertools.product(*[(x, y) if x != y else (x,) for x, y in zip(a, b)]):
                if not free(corner):
                    problems.append(f"step {n} {a} -> {b} cuts the occupied voxel {corner}")

    takeoff, landing = _end_layers(limits, v)
    problems += _pad_problems(route, start_cell, goal_cell)
    s, g = route[0], route[-1]
    if len(route) < takeoff + landing + 2:
        return [*problems, f"the route has {len(route)} voxels, too few to climb to layer {takeoff} and land "
                f"from layer {landing}"]
    for k in range(takeoff + 1):
        if route[k] != (s[0], s[1], k):
            problems.append(f"the route must climb straight up from its start pad to layer {takeoff}, "
                            f"but voxel {k} is {route[k]}")
            break
    for k in range(landing + 1):
        if route[-1 - k] != (g[0], g[1], k):
            problems.append(f"the route must descend straight down from layer {landing} onto its goal pad, "
                            f"but voxel {len(route) - 1 - k} is {route[-1 - k]}")
            break
    cruise = route[takeoff: len(route) - landing]
    for p in cruise:
        height = (p[2] + 0.5) * v
        if p[2] == 0:
            problems.append(f"cruise voxel {p} is in layer 0, the pads' layer")
        if height < limits.min_height_m - _TOL:
            problems.append(f"cruise voxel {p} is {height:g} m high, below the minimum {limits.min_height_m} m")
        if height > limits.max_height_m + _TOL:
            problems.append(f"cruise voxel {p} is {height:g} m high, above the maximum {limits.max_height_m} m")
        if limits.support_below and not (p[2] >= 1 and free((p[0], p[1], p[2] - 1))):
            problems.append(f"cruise voxel {p} has no free voxel below it")
    return problems


def separation_problems(routes: dict, voxel_size: float, limits: Any) -> list[str]:
    """Every pair of voxels of two different routes that are too close (Table I).

    Two voxel centres are apart when they differ by at least
    ``limits.separation_horizontal_m`` along x or along y, or by at least
    ``limits.separation_vertical_m`` along z. ``routes`` maps drone id -> voxel route;
    ``limits`` is a :class:`~uavplan.constraints.FlightLimits` or a preset's name.
    """
    limits = resolve_limits(limits)
    problems = []
    arrays = {k: np.asarray(r, dtype=float).reshape(-1, 3) * voxel_size for k, r in routes.items()}
    for (ka, a), (kb, b) in itertools.combinations(arrays.items(), 2):
        d = np.abs(a[:, None, :] - b[None, :, :])
        close = ((d[..., 0] < limits.separation_horizontal_m - _TOL)
                 & (d[..., 1] < limits.separation_horizontal_m - _TOL)
                 & (d[..., 2] < limits.separation_vertical_m - _TOL))
        for n, m in zip(*np.nonzero(close)):
            pa = tuple(round(c / voxel_size) for c in a[n])
            pb = tuple(round(c / voxel_size) for c in b[m])
            gap = ", ".join(f"{c:.3g}" for c in d[n, m])
            problems.append(f"drones {ka!r} and {kb!r} are too close at voxels {pa} and {pb} (dx, dy, dz = {gap} m)")
    return problems

