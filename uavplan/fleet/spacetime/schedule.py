"""Timed routes: where each drone is, and when (beyond the thesis: planning in space and time).

The thesis (Reibán 2021, section VI-C) plans routes without time: every earlier route is
a permanent obstacle. A *timed* route also says when each voxel is reached, so two drones
may use the same air at different moments. This module holds

* the **step-timing model** of the discretised space-time search, :func:`step_timing` (the
  missions' timing model, :mod:`uavplan.sdk.timing`, times the SDK commands themselves);
* :class:`TimedRoute`, the plain-data schedule of one drone (metre waypoints with times),
  which the independent checker :func:`uavplan.fleet.check.check_fleet` reads;
* :func:`timed_route_from_route`, the schedule of a route flown without waiting (how the
  thesis's drones flew their time-less routes: all at once from ``t = 0``).

The step-timing model
---------------------
Time advances in *ticks*; one tick is the time to fly one voxel at the cruise speed
(``voxel_size / cruise_speed``: 0.5 m at 0.5 m/s gives 1 s). A hover lasts one tick.

* a move to a neighbouring voxel lasts ``ceil(length / 1 voxel)`` ticks (axis steps 1,
  face and cube diagonals 2), flown at constant speed over those ticks;
* take-off: the SDK ``takeoff`` brings a Tello to about 0.8 m in about 5 s
  (:data:`TAKEOFF_S`; 3.9-6.3 s measured), then the route climbs at the cruise speed to
  the take-off layer's centre; all of it rounded up to whole ticks. TELLO limits, 0.5 m
  voxels: 5 s + 0.45 m / 0.5 m/s = 5.9 s, 6 ticks;
* landing: ``land`` from the landing layer takes about 3 s (:data:`LAND_S`; 1.7-3.7 s
  measured), plus the time to sink at the cruise speed from any height above the
  take-off height; rounded up to whole ticks (3 ticks for the TELLO limits);
* during take-off and landing the drone occupies its pad column (from the floor up to the
  layer it climbs to or lands from), wherever in it the drone actually is.

Examples
--------
>>> from uavplan.constraints import TELLO
>>> t = step_timing(TELLO, 0.5, 4)
>>> t.tick_s, t.takeoff_ticks, t.land_ticks, t.move_ticks(1.0), t.move_ticks(2 ** 0.5)
(1.0, 6, 3, 1, 2)
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from uavplan.constraints import FlightLimits, resolve_limits

#: Seconds of the SDK ``takeoff`` (to about 0.8 m) on a Tello EDU (3.9-6.3 s measured).
TAKEOFF_S = 5.0
#: Seconds of the SDK ``land`` from the usual flight heights (1.7-3.7 s measured).
LAND_S = 3.0
_EPS = 1e-9


@dataclass(frozen=True)
class StepTiming:
    """Durations of the steps of the discretised space-time model.

    Attributes
    ----------
    tick_s : float
        One tick [s]: one voxel at the cruise speed; a hover lasts one tick.
    takeoff_ticks : int
        From the pad on the floor to the take-off layer [ticks].
    land_ticks : int
        From the landing layer down onto the pad [ticks].
    takeoff_s, land_s : float
        The same before rounding up [s].
    """

    tick_s: float
    takeoff_ticks: int
    land_ticks: int
    takeoff_s: float
    land_s: float

    def move_ticks(self, length_voxels: float) -> int:
        """Ticks of a move of ``length_voxels`` (1, sqrt 2 or sqrt 3) at the cruise speed, rounded up."""
        return max(1, math.ceil(length_voxels - _EPS))


def step_timing(limits: FlightLimits | str, voxel_size: float, n_layers: int) -> StepTiming:
    """The timing model (see the module notes); replace this function to change it.

    Parameters
    ----------
    limits : FlightLimits or preset name
        Cruise speed, take-off height and the layers.
    voxel_size : float
        [m].
    n_layers : int
        Layers of the room (for the take-off and landing layers).
    """
    limits = resolve_limits(limits)
    band = limits.layers(voxel_size, n_layers)
    speed = limits.cruise_speed_m_s
    tick = voxel_size / speed
    climb_to = (band.takeoff_layer + 0.5) * voxel_size
    land_from = (band.landing_layer + 0.5) * voxel_size
    takeoff_s = TAKEOFF_S + max(0.0, climb_to - limits.takeoff_height_m) / speed
    land_s = LAND_S + max(0.0, land_from - limits.takeoff_height_m) / speed
    return StepTiming(tick_s=tick, takeoff_ticks=max(1, math.ceil(takeoff_s / tick - _EPS)),
                      land_ticks=max(1, math.ceil(land_s / tick - _EPS)), takeoff_s=takeoff_s, land_s=land_s)


def step_timing_from_mission(limits: FlightLimits | str, voxel_size: float, n_layers: int, model: Any = None,
                             speed_cm_s: float | None = None) -> StepTiming:
    """The step durations of a drone flown one SDK command per step, each awaited (a barrier per step).

    From the missions' timing model (:class:`uavplan.sdk.timing.TimingModel`, the
    emulator's own envelope: acceleration, reply latency): one tick is the expected time of
    ``forward <voxel>`` at the cruise speed; take-off is ``takeoff`` plus the ``up`` to the
    take-off layer (when that is at least the SDK's 20 cm); landing is ``land`` from the
    landing layer. Pass the result as ``timing=`` to the planners.

    >>> t = step_timing_from_mission("tello", 0.5, 4)
    >>> round(t.tick_s, 2), t.takeoff_ticks, t.land_ticks
    (1.48, 5, 3)
    """
    from uavplan.sdk.timing import DEFAULT_TIMING

    limits = resolve_limits(limits)
    model = model or DEFAULT_TIMING
    speed = speed_cm_s or 100.0 * limits.cruise_speed_m_s
    band = limits.layers(voxel_size, n_layers)
    voxel_cm = round(100 * voxel_size)
    top = (band.takeoff_layer + 0.5) * voxel_size
    low = (band.landing_layer + 0.5) * voxel_size
    tick = model.step_time(f"forward {voxel_cm}", speed, top)
    climb_cm = round(100 * (top - model.takeoff_height_m))
    takeoff_s = model.step_time("takeoff", speed, 0.0)
    if climb_cm >= 20:
        takeoff_s += model.step_time(f"up {climb_cm}", speed, model.takeoff_height_m)
    land_s = model.step_time("land", speed, low)
    return StepTiming(tick_s=tick, takeoff_ticks=max(1, math.ceil(takeoff_s / tick - _EPS)),
                      land_ticks=max(1, math.ceil(land_s / tick - _EPS)), takeoff_s=takeoff_s, land_s=land_s)


@dataclass(frozen=True)
class TimedWaypoint:
    """One point of a schedule.

    Attributes
    ----------
    t_s : float
        Time the drone is at the point [s from the common start].
    point_m : (x, y, z)
        [m]; on a pad the height is the floor's.
    voxel : (i, j, k)
        The voxel (``k = 0`` on a pad).
    kind : str
        How the drone got here from the previous waypoint: ``"start"`` (the first),
        ``"hold"`` (it stayed: waiting on the pad or hovering), ``"move"`` (straight line
        at constant speed), ``"takeoff"`` or ``"land"`` (somewhere in the pad column
        between the two heights, the whole time).
    """

    t_s: float
    point_m: tuple[float, float, float]
    voxel: tuple[int, int, int]
    kind: str


@dataclass(frozen=True)
class TimedRoute:
    """The schedule of one drone: on its start pad from ``t = 0``, on its goal pad from the arrival on.

    Attributes
    ----------
    drone_id : int or str
    waypoints : tuple of TimedWaypoint
        In time order; the first at ``t = 0`` on the start pad, the last on the goal pad.
    """

    drone_id: Any
    waypoints: tuple[TimedWaypoint, ...]

    @property
    def arrival_s(self) -> float:
        """When the drone stands on its goal pad [s] (its cost in the sum of arrival times)."""
        return self.waypoints[-1].t_s

    @property
    def takeoff_start_s(self) -> float | None:
        """When the take-off begins [s] (``None`` for a drone that never leaves its pad)."""
        for a, b in zip(self.waypoints, self.waypoints[1:]):
            if b.kind == "takeoff":
                return a.t_s
        return None

    @property
    def voxels(self) -> tuple[tuple[int, int, int], ...]:
        """The voxels visited, floor to floor, hovers dropped, pad columns filled in (a sequential route's form)."""
        out: list = []
        for w in self.waypoints:
            if out and w.kind in ("takeoff", "land"):
                (i, j, k0), k1 = out[-1], w.voxel[2]
                step = 1 if k1 > k0 else -1
                out.extend((i, j, k) for k in range(k0 + step, k1 + step, step))
            elif not out or w.voxel != out[-1]:
                out.append(w.voxel)
        return tuple(out)

    @property
    def hover_s(self) -> float:
        """Time spent hovering in the air, not counting waits on the pad [s]."""
        floor = self.waypoints[0].point_m[2]
        return sum(b.t_s - a.t_s for a, b in zip(self.waypoints, self.waypoints[1:])
                   if b.kind == "hold" and abs(a.point_m[2] - floor) > _EPS)

    @property
    def cruise_layers(self) -> tuple[int, ...]:
        """Layers of the voxels flown between the end of the take-off and the start of the landing."""
        layers = []
        flying = False
        for b in self.waypoints[1:]:
            if b.kind == "takeoff":
                flying = True
                layers.append(b.voxel[2])
            elif b.kind == "land":
                flying = False
            elif flying:
                layers.append(b.voxel[2])
        return tuple(layers)


def waypoint_point(voxel_map: Any, voxel: Sequence[int], on_pad: bool) -> tuple[float, float, float]:
    """Metre point of a voxel: its centre, or its floor cell's centre on the floor for a pad."""
    x, y, z = voxel_map.center(voxel)
    return (x, y, float(voxel_map.origin[2])) if on_pad else (x, y, z)


def timed_route_from_route(drone_id: Any, route: Sequence[Sequence[int]], voxel_map: Any,
                           limits: FlightLimits | str, timing: StepTiming | None = None) -> TimedRoute:
    """Schedule of a floor-to-floor voxel route flown at once from ``t = 0``, without waiting.

    The route climbs from its start pad to the take-off layer (one take-off), flies one
    move per voxel step, and lands from the landing layer (one landing), as the thesis's
    drones flew the routes of its sequential planner (Reibán 2021, section VI-C, IX).

    >>> from uavplan.world.voxel_map import VoxelMap
    >>> room = VoxelMap.from_voxels((3, 1, 4), [], 0.5)
    >>> r = timed_route_from_route(1, [(0, 0, 0), (0, 0, 1), (0, 0, 2), (1, 0, 2), (1, 0, 1), (1, 0, 0)],
    ...                            room, "tello")
    >>> [(w.t_s, w.voxel, w.kind) for w in r.waypoints]  # doctest: +NORMALIZE_WHITESPACE
    [(0.0, (0, 0, 0), 'start'), (6.0, (0, 0, 2), 'takeoff'), (7.0, (1, 0, 2), 'move'),
     (8.0, (1, 0, 1), 'move'), (11.0, (1, 0, 0), 'land')]
    """
    limits = resolve_limits(limits)
    route = [tuple(int(c) for c in v) for v in route]
    timing = timing or step_timing(limits, voxel_map.voxel_size, voxel_map.shape[2])
    band = limits.layers(voxel_map.voxel_size, voxel_map.shape[2])
    t = 0.0
    out = [TimedWaypoint(0.0, waypoint_point(voxel_map, route[0], True), route[0], "start")]
    if len(route) == 1:
        return TimedRoute(drone_id, tuple(out))
    top, bottom = band.takeoff_layer, len(route) - 1 - band.landing_layer
    t += timing.takeoff_ticks * timing.tick_s
    out.append(TimedWaypoint(t, waypoint_point(voxel_map, route[top], False), route[top], "takeoff"))
    for a, b in zip(route[top:bottom], route[top + 1:bottom + 1]):
        t += timing.move_ticks(math.dist(a, b)) * timing.tick_s
        out.append(TimedWaypoint(t, waypoint_point(voxel_map, b, False), b, "move"))
    t += timing.land_ticks * timing.tick_s
    out.append(TimedWaypoint(t, waypoint_point(voxel_map, route[-1], True), route[-1], "land"))
    return TimedRoute(drone_id, tuple(out))
