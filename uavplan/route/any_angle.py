"""One drone's any-angle route in a voxel room under its flight limits (Theta*, Lazy Theta*).

The same three parts as :func:`uavplan.route.plan_route`, with straight segments at any
angle in the middle:

1. a vertical take-off: one segment straight up from the start pad ``(i, j, 0)`` to the
   take-off layer (:meth:`FlightLimits.layers`);
2. the cruise: Theta* or Lazy Theta* (:mod:`uavplan.search.theta`) from the take-off voxel
   to the voxel above the goal pad in the lowest cruise layer, on the voxels a cruise may
   use (:func:`uavplan.route.plan.cruise_blocked`: free, between the minimum and maximum
   height, with the thesis preset a free voxel below); every segment has exact line of
   sight (:func:`uavplan.search.line_of_sight`) through such voxels only, so it never
   leaves the cruise band nor touches an obstacle;
3. a vertical landing: one segment straight down onto the goal pad.

The route is never longer than the grid route of :func:`~uavplan.route.plan_route` with the
same limits: both are computed, and when the any-angle search returns a longer cruise
(Lazy Theta* can, in 3D, when a node falls back to a grid neighbour; the bends of either
search are at voxel centres only) the grid route's turning points are kept instead
(``fallback=True``). It is never shorter than :func:`route_lower_bound`.
:func:`check_any_angle_route` checks a route independently of the planner.

Examples
--------
>>> from uavplan.world.voxel_map import VoxelMap
>>> from uavplan.constraints import THESIS
>>> room = VoxelMap.from_voxels((6, 6, 4), [(2, 0, 1), (2, 0, 2), (2, 1, 1), (2, 1, 2)], 0.5)
>>> r = plan_any_angle_route(room, (0, 0), (5, 0), THESIS)
>>> r.found, r.path, round(r.cost, 3), r.grid_cost
(True, ((0, 0, 0), (0, 0, 2), (1, 2, 1), (3, 2, 1), (5, 0, 1), (5, 0, 0)), 10.278, 13.0)
>>> check_any_angle_route(r.path, room, THESIS)
[]
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from uavplan.constraints import TELLO, FlightLimits, LayerBand, resolve_limits
from uavplan.errors import InvalidInputError
from uavplan.route.check import _check_inputs, _end_layers, _pad_problems
from uavplan.route.plan import (
    COLUMN_BLOCKED,
    NO_ROUTE,
    OUTSIDE_ROOM,
    VoxelRoute,
    _pad,
    cruise_blocked,
    pad_columns,
    plan_route,
)
from uavplan.search.line_of_sight import CORNER_RULES, line_of_sight
from uavplan.search.theta import theta_star

#: the any-angle searches :func:`plan_any_angle_route` runs
ANY_ANGLE_METHODS = ("theta", "lazy_theta")
_TOL = 1e-9

Voxel = tuple[int, int, int]


@dataclass(frozen=True)
class AnyAngleRoute(VoxelRoute):
    """An any-angle route for one drone, or why there is none.

    Attributes
    ----------
    found : bool
    path : tuple of (i, j, k)
        The turning points: the start pad (layer 0), the take-off voxel above it, the cruise's
        turning points, the landing voxel above the goal pad, the goal pad (layer 0); consecutive
        points are joined by straight segments. Empty when not found.
    cost : float
        Length of the polyline from the first to the last voxel centre [voxels]; ``inf`` when
        not found (the flown length from floor to floor is ``(cost + 1) * voxel_size`` [m]).
    grid_cost : float
        The cost of the grid route (:func:`~uavplan.route.plan_route`, same limits and moves).
    method : str
        ``"theta"`` or ``"lazy_theta"``.
    fallback : bool
        True when the grid route was kept because the any-angle cruise was longer.
    band : LayerBand or None
    cruise : SearchResult or None
        The any-angle search from the take-off voxel to the landing voxel.
    reason, message, where, cell
        As in :class:`~uavplan.route.VoxelRoute`: ``"outside_room"``, ``"column_blocked"``
        or ``"no_route"``, the explanation, ``"start"``/``"goal"``, the voxel at fault.
    """

    grid_cost: float = math.inf
    method: str = "theta"
    fallback: bool = False


def route_lower_bound(band: LayerBand, start_cell: Sequence[int], goal_cell: Sequence[int]) -> float:
    """The least length of any route between the pads under the limits [voxels].

    The climb to the take-off layer, the straight line from the take-off voxel to the landing
    voxel, the descent: ``takeoff_layer + |takeoff voxel - landing voxel| + landing_layer``.
    """
    (si, sj), (gi, gj) = start_cell, goal_cell
    a, b = (si, sj, band.takeoff_layer), (gi, gj, band.landing_layer)
    return float(band.takeoff_layer + math.dist(a, b) + band.landing_layer)


def _turning_points(path: Sequence[Sequence[int]]) -> list[Voxel]:
    """A route of unit grid steps without its intermediate points on straight runs."""
    pts = [tuple(int(c) for c in p) for p in path]
    out = pts[:1]
    for p, q, r in zip(pts, pts[1:], pts[2:]):
        if tuple(b - a for a, b in zip(p, q)) != tuple(b - a for a, b in zip(q, r)):
            out.append(q)
    if len(pts) > 1:
        out.append(pts[-1])
    return out


def plan_any_angle_route(voxel_map: Any, start_cell: Sequence[int], goal_cell: Sequence[int],
                         limits: FlightLimits | str = TELLO, *, method: str = "theta", corners: str = "grid",
                         extra_blocked: np.ndarray | None = None, connectivity: int | None = None) -> AnyAngleRoute:
    """Any-angle route for one drone from a floor pad to a floor pad, under its flight limits.

    Parameters
    ----------
    voxel_map : VoxelMap
        The room.
    start_cell, goal_cell : (i, j)
        Take-off and landing pads on the floor [voxels].
    limits : FlightLimits or preset name
        Take-off, minimum and maximum height, the support rule, the move set.
    method : {"theta", "lazy_theta"}
        Theta* or Lazy Theta*.
    corners : {"grid", "squeeze"}
        The corner rule of the line-of-sight tests (:mod:`uavplan.search.line_of_sight`).
    extra_blocked : numpy.ndarray of bool, optional
        More occupied voxels, same shape.
    connectivity : int, optional
        6, 18 or 26: the grid moves both searches expand along (default ``limits.connectivity``);
        the any-angle segments are at any angle whatever the moves.

    Returns
    -------
    AnyAngleRoute
        ``found=False`` with the reason codes of :func:`~uavplan.route.plan_route` when a pad is
        outside the room, a column is blocked or no route exists.

    Raises
    ------
    InvalidInputError
        An unknown method or corner rule, limits that do not fit the room, ``extra_blocked``
        of another shape.
    """
    if method not in ANY_ANGLE_METHODS:
        raise InvalidInputError(f"unknown any-angle method {method!r}; choose one of {', '.join(ANY_ANGLE_METHODS)}")
    if corners not in CORNER_RULES:
        raise InvalidInputError(f"unknown corner rule {corners!r}; choose one of {', '.join(CORNER_RULES)}")
    limits = resolve_limits(limits)
    conn = limits.connectivity if connectivity is None else connectivity
    grid = plan_route(voxel_map, start_cell, goal_cell, limits, extra_blocked=extra_blocked, connectivity=conn)
    common = {"grid_cost": grid.cost, "method": method, "band": grid.band}
    if grid.reason in (OUTSIDE_ROOM, COLUMN_BLOCKED):
        return AnyAngleRoute(False, reason=grid.reason, message=grid.message, where=grid.where, cell=grid.cell,
                             **common)
    blocked = np.asarray(voxel_map.blocked, dtype=bool)
    if extra_blocked is not None:
        blocked = blocked | np.asarray(extra_blocked, dtype=bool)
    band = grid.band
    start_cell, goal_cell = _pad(start_cell, "start"), _pad(goal_cell, "goal")
    climb, descent = pad_columns(start_cell, goal_cell, band)
    allowed = cruise_blocked(blocked, band, limits.support_below)
    cruise = theta_star(allowed, climb[-1], descent[0], conn, lazy=method == "lazy_theta", corners=corners,
                        record=False)
    if not cruise.found:
        return AnyAngleRoute(False, cruise=cruise, reason=NO_ROUTE, message=(
            f"no route from the take-off voxel {climb[-1]} to the landing voxel {descent[0]} within layers "
            f"{band.min_layer}-{band.max_layer} ({cruise.n_expanded} voxels searched)"), **common)
    middle = [tuple(int(c) for c in v) for v in cruise.path]
    cost = band.takeoff_layer + cruise.cost + band.landing_layer
    fallback = grid.found and cost > grid.cost + _TOL
    if fallback:
        middle = _turning_points(grid.path[band.takeoff_layer: len(grid.path) - band.landing_layer])
        cost = grid.cost
    path = [climb[0], *middle, descent[-1]]
    return AnyAngleRoute(True, path=tuple(path), cost=float(cost), fallback=fallback, cruise=cruise, **common)


def check_any_angle_route(route: Sequence[Sequence[int]], voxel_map: Any, limits: Any,
                          start_cell: Sequence[int] | None = None, goal_cell: Sequence[int] | None = None,
                          blocked: np.ndarray | None = None, corners: str = "grid") -> list[str]:
    """Problems of one drone's any-angle route, a list of turning points (empty list: valid).

    Written apart from the planner: the layers are recomputed from the heights, as in
    :func:`uavplan.route.check_route`. Checks: at least three points, each inside the room and
    free; no two consecutive points equal; the first segment straight up from the start pad
    (layer 0) to the take-off layer, through free voxels; the last straight down from the
    lowest layer at or above the minimum height onto the goal pad, through free voxels; every
    segment in between in line of sight (``corners`` rule) through voxels at or above the
    minimum height, at or below the maximum, above layer 0 and, with ``limits.support_below``,
    over a free voxel; and the pads, when given.
    """
    limits, occ, route = _check_inputs(route, voxel_map, limits, blocked)
    v = voxel_map.voxel_size
    shape = occ.shape
    if len(route) < 3:
        return [f"an any-angle route needs at least three points (pad, take-off voxel, pad), got {len(route)}"]
    for n, p in enumerate(route):
        if len(p) != 3 or not all(0 <= c < s for c, s in zip(p, shape)):
            return [f"point {n} {p} is outside the room {shape}"]
    problems = [f"point {n} {p} is occupied" for n, p in enumerate(route) if occ[p]]
    problems += [f"points {n} and {n + 1} are both {p}" for n, (p, q) in enumerate(zip(route, route[1:])) if p == q]
    takeoff, landing = _end_layers(limits, v)
    problems += _pad_problems(route, start_cell, goal_cell)
    s, g = route[0], route[-1]
    if s[2] != 0 or route[1] != (s[0], s[1], takeoff):
        problems.append(f"the route must climb straight up from its start pad (layer 0) to layer {takeoff}, "
                        f"but goes {s} -> {route[1]}")
    if g[2] != 0 or route[-2] != (g[0], g[1], landing):
        problems.append(f"the route must descend straight down from layer {landing} onto its goal pad (layer 0), "
                        f"but goes {route[-2]} -> {g}")
    for col, top in ((s, takeoff), (g, landing)):
        for k in range(min(top, shape[2] - 1) + 1):
            if occ[col[0], col[1], k]:
                problems.append(f"the column over {col[:2]} is occupied at layer {k}")
    heights = (np.arange(shape[2]) + 0.5) * v
    layer_ok = (heights >= limits.min_height_m - _TOL) & (heights <= limits.max_height_m + _TOL)
    layer_ok[0] = False
    no_fly = occ | ~layer_ok[None, None, :]
    if limits.support_below:
        below = np.ones_like(occ)
        below[:, :, 1:] = occ[:, :, :-1]
        no_fly |= below
    problems += [f"point {n} {route[n]} is outside the free voxels of the cruise band"
                 for n in range(1, len(route) - 1) if no_fly[route[n]]]
    for n in range(1, len(route) - 2):
        a, b = route[n], route[n + 1]
        if a != b and not line_of_sight(no_fly, a, b, corners):
            problems.append(f"segment {n} {a} -> {b} leaves the free voxels of the cruise band "
                            f"({limits.min_height_m}-{limits.max_height_m} m)")
    return problems
