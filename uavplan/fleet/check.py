"""Independent checks of fleet plans over continuous time (the referee of every test).

Written apart from the planners: it reads only the metre schedules
(:class:`~uavplan.fleet.spacetime.schedule.TimedRoute`), the drones' pads, the room and the flight
limits, and shares no code with :mod:`uavplan.fleet.spacetime.conflicts` or the searches.

:func:`check_fleet`
    Samples every drone's position finely over the whole flight (a fixed step, plus every
    waypoint time of any drone and every midpoint between two consecutive ones) along the
    straight lines between timed waypoints, and reports every pair of drones whose centres
    come closer than the separation along x, y and z at once (Reibán 2021, Table I). A drone
    taking off or landing counts as anywhere in its pad column between the two heights, for
    the whole duration. Drones stand on their start pads from ``t = 0`` and on their goal
    pads after arriving, and are checked there too. Each schedule is also checked alone:
    it starts on its start pad at 0 s, ends on its goal pad, never moves faster than the
    cruise speed nor more than one voxel per step, and only visits free voxels at cruise
    heights within the limits.
:func:`check_mapf`
    The classic discrete rules for 2D multi-agent paths (one cell per tick): 4-connected
    moves or waits on free cells, no two agents in one cell at one time (agents stay on
    their goals), no two agents swapping cells.

Examples
--------
>>> import numpy as np
>>> check_mapf(np.zeros((2, 1), bool), [(0, 0), (1, 0)], [(1, 0), (0, 0)], [[(0, 0), (1, 0)], [(1, 0), (0, 0)]])
['agents 0 and 1 swap cells (0, 0) and (1, 0) between ticks 0 and 1']
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from uavplan.constraints import resolve_limits

_TOL = 1e-6  # metres and seconds


@dataclass(frozen=True)
class PairConflict:
    """Two drones too close.

    Attributes
    ----------
    drone_a, drone_b : id
    first_s : float
        First sampled moment they are too close [s].
    last_s : float
        Last sampled moment [s].
    gap_m : (float, float, float)
        Gap between them along x, y, z at the first moment [m] (0 where they overlap).
    """

    drone_a: Any
    drone_b: Any
    first_s: float
    last_s: float
    gap_m: tuple[float, float, float]


@dataclass(frozen=True)
class FleetCheck:
    """The verdict of :func:`check_fleet` (true when there is nothing wrong).

    Attributes
    ----------
    conflicts : tuple of PairConflict
    problems : tuple of str
        Faults of single schedules, in words.
    n_samples : int
        Moments sampled.
    horizon_s : float
        The last arrival [s].
    """

    conflicts: tuple
    problems: tuple
    n_samples: int
    horizon_s: float

    @property
    def ok(self) -> bool:
        return not self.conflicts and not self.problems

    def __bool__(self) -> bool:
        return self.ok

    def describe(self) -> str:
        if self.ok:
            return f"no conflict in {self.n_samples} moments over {self.horizon_s:g} s"
        lines = [f"drones {c.drone_a!r} and {c.drone_b!r} too close from {c.first_s:.3f} s to {c.last_s:.3f} s "
                 f"(gap x, y, z = {', '.join(f'{g:.3f}' for g in c.gap_m)} m)" for c in self.conflicts]
        return "; ".join(lines + list(self.problems))


def check_fleet(report: Any, limits: Any = None, *, dt_s: float = 0.02, voxel_map: Any = None,
                standing_failures: bool = True) -> FleetCheck:
    """Check a fleet plan over continuous time (see the module notes).

    Parameters
    ----------
    report : PlanReport
        A timed report (with ``schedules``), or a time-less one: its routes are then flown
        at once from ``t = 0`` without waiting
        (:func:`~uavplan.fleet.spacetime.schedule.timed_route_from_route`), as the thesis flew them.
        A drone that got no route stands on its start pad the whole time, and is checked
        there too (unless ``standing_failures`` is False: failed drones are taken away).
    limits : FlightLimits, optional
        Separation, speed and heights, or a preset's name (default ``report.limits``).
    dt_s : float
        Sampling step [s] (waypoint times and midpoints are sampled as well).
    voxel_map : VoxelMap, optional
        The room (default ``report.voxel_map``); without it, obstacles are not checked.
    standing_failures : bool
        Check the planned drones against the failed ones standing on their pads.
    """
    from uavplan.fleet.spacetime.schedule import timed_route_from_route

    limits = resolve_limits(limits if limits is not None else report.limits)
    vm = voxel_map if voxel_map is not None else getattr(report, "voxel_map", None)
    schedules = dict(getattr(report, "schedules", None) or {})
    pads = {}
    for k, plan in report.plans.items():
        pads[k] = (tuple(plan.start_cell), tuple(plan.goal_cell))
        if k not in schedules:
            if vm is None:
                raise ValueError(f"drone {k!r}: a time-less plan needs the voxel map to be scheduled")
            schedules[k] = timed_route_from_route(k, plan.route, vm, limits)
    for k, failure in report.failures.items() if standing_failures else ():
        if vm is not None and vm.inside((*failure.start_cell, 0)):
            schedules[k] = standing(k, failure.start_cell, vm)
    return check_schedules(schedules, limits, vm, pads, dt_s)


def standing(drone_id: Any, pad: Sequence[int], voxel_map: Any) -> Any:
    """The schedule of a drone that stays on its pad (on the floor) the whole time."""
    from uavplan.fleet.spacetime.schedule import TimedRoute, TimedWaypoint

    x, y, _z = voxel_map.center((*pad, 0))
    voxel = (int(pad[0]), int(pad[1]), 0)
    return TimedRoute(drone_id, (TimedWaypoint(0.0, (x, y, float(voxel_map.origin[2])), voxel, "start"),))


def check_schedules(schedules: dict, limits: Any, voxel_map: Any = None, pads: dict | None = None,
                    dt_s: float = 0.02) -> FleetCheck:
    """:func:`check_fleet` on drone id -> :class:`~uavplan.fleet.spacetime.schedule.TimedRoute` directly."""
    if not dt_s > 0:
        raise ValueError(f"dt_s must be positive, got {dt_s!r}")
    problems = []
    for k, s in schedules.items():
        problems.extend(schedule_problems(s, limits, voxel_map, (pads or {}).get(k)))
    ids = list(schedules)
    horizon = max((s.waypoints[-1].t_s for s in schedules.values()), default=0.0)
    times = _sample_times(schedules.values(), horizon, dt_s)
    lo = np.empty((len(ids), len(times), 3))
    hi = np.empty((len(ids), len(times), 3))
    for n, k in enumerate(ids):
        lo[n], hi[n] = extent_at(schedules[k], times)
    sep = np.array([limits.separation_horizontal_m, limits.separation_horizontal_m, limits.separation_vertical_m])
    conflicts = []
    for a in range(len(ids)):
        for b in range(a + 1, len(ids)):
            gap = np.maximum(np.maximum(lo[b] - hi[a], lo[a] - hi[b]), 0.0)  # as pair_gaps, on the shared arrays
            close = np.all(gap < sep - _TOL, axis=1)
            if close.any():
                idx = np.flatnonzero(close)
                conflicts.append(PairConflict(ids[a], ids[b], float(times[idx[0]]), float(times[idx[-1]]),
                                              tuple(float(g) for g in gap[idx[0]])))
    return FleetCheck(tuple(conflicts), tuple(problems), len(times), float(horizon))


def pair_gaps(a: Any, b: Any, times: Any) -> np.ndarray:
    """Gap between two drones along x, y and z at each time [m] (0 where their extents overlap), ``(n, 3)``.

    Two drones keep the separation at a moment when the gap along some axis is at least
    the separation along it.
    """
    lo_a, hi_a = extent_at(a, times)
    lo_b, hi_b = extent_at(b, times)
    return np.maximum(np.maximum(lo_b - hi_a, lo_a - hi_b), 0.0)


def _sample_times(schedules: Any, horizon: float, dt: float) -> np.ndarray:
    parts = [np.arange(0.0, horizon + dt, dt), [horizon]]
    for s in schedules:
        t = np.array([w.t_s for w in s.waypoints])
        parts.extend([t, (t[1:] + t[:-1]) / 2])
    times = np.unique(np.concatenate([np.asarray(p, dtype=float) for p in parts]))
    return times[(times >= 0) & (times <= horizon + _TOL)]


def extent_at(schedule: Any, times: Any) -> tuple[np.ndarray, np.ndarray]:
    """Lowest and highest corner of where the drone may be at each time [m], two ``(n, 3)`` arrays.

    The same point twice while it moves or holds; the pad column's height range during a
    take-off or landing. Before 0 s the drone is on its start pad, after its arrival on its goal pad.
    """
    times = np.asarray(times, dtype=float)
    wp = schedule.waypoints
    t = np.array([w.t_s for w in wp])
    p = np.array([w.point_m for w in wp], dtype=float)
    i = np.clip(np.searchsorted(t, times, side="right") - 1, 0, len(wp) - 1)
    nxt = np.minimum(i + 1, len(wp) - 1)
    span = t[nxt] - t[i]
    frac = np.where(span > 0, (times - t[i]) / np.where(span > 0, span, 1.0), 0.0)
    frac = np.clip(frac, 0.0, 1.0)
    pos = p[i] + (p[nxt] - p[i]) * frac[:, None]
    lo, hi = pos.copy(), pos.copy()
    column = np.array([w.kind in ("takeoff", "land") for w in wp])[nxt] & (nxt > i)
    zlo = np.minimum(p[i, 2], p[nxt, 2])
    zhi = np.maximum(p[i, 2], p[nxt, 2])
    lo[column, 2] = zlo[column]
    hi[column, 2] = zhi[column]
    return lo, hi


def schedule_problems(schedule: Any, limits: Any, voxel_map: Any = None, pads: tuple | None = None) -> list[str]:
    """Faults of one schedule alone, in words (empty list: none)."""
    k = schedule.drone_id
    wp = schedule.waypoints
    out = []
    if not wp:
        return [f"drone {k!r}: the schedule is empty"]
    if abs(wp[0].t_s) > _TOL:
        out.append(f"drone {k!r}: the schedule starts at {wp[0].t_s} s, not at 0 s")
    if pads is not None:
        (si, sj), (gi, gj) = pads
        if tuple(wp[0].voxel) != (si, sj, 0):
            out.append(f"drone {k!r}: it starts at voxel {wp[0].voxel}, not on its start pad {(si, sj)}")
        if tuple(wp[-1].voxel) != (gi, gj, 0):
            out.append(f"drone {k!r}: it ends at voxel {wp[-1].voxel}, not on its goal pad {(gi, gj)}")
    if voxel_map is not None:
        floor = voxel_map.origin[2]
        for w in (wp[0], wp[-1]):
            if abs(w.point_m[2] - floor) > _TOL:
                out.append(f"drone {k!r}: at {w.t_s} s it should stand on the floor, not at {w.point_m[2]} m")
    for n, (a, b) in enumerate(zip(wp, wp[1:])):
        dt = b.t_s - a.t_s
        if dt < -_TOL:
            out.append(f"drone {k!r}: waypoint {n + 1} at {b.t_s} s is earlier than waypoint {n}")
            continue
        d = math.dist(a.point_m, b.point_m)
        if b.kind == "move":
            if d > limits.cruise_speed_m_s * dt + _TOL:
                out.append(f"drone {k!r}: {d:.3f} m in {dt:.3f} s from {a.t_s} s, faster than "
                           f"{limits.cruise_speed_m_s} m/s")
            step = [abs(x - y) for x, y in zip(a.voxel, b.voxel)]
            if max(step) > 1:
                out.append(f"drone {k!r}: the move {a.voxel} -> {b.voxel} at {a.t_s} s skips voxels")
        elif b.kind == "hold" and d > _TOL:
            out.append(f"drone {k!r}: it holds at {a.t_s} s but moves {d:.3f} m")
        elif b.kind in ("takeoff", "land") and (a.voxel[:2] != b.voxel[:2] or dt <= 0):
            out.append(f"drone {k!r}: the {b.kind} at {a.t_s} s is not straight up or down its pad column, "
                       "or takes no time")
        elif b.kind not in ("move", "hold", "takeoff", "land"):
            out.append(f"drone {k!r}: unknown waypoint kind {b.kind!r}")
    if voxel_map is not None:
        out.extend(_room_problems(schedule, limits, voxel_map, pads))
    return out


def _room_problems(schedule: Any, limits: Any, voxel_map: Any, pads: tuple | None) -> list[str]:
    """Voxels inside the room and free, air waypoints at voxel centres within the heights, floor only on pads."""
    k = schedule.drone_id
    out = []
    shape = voxel_map.shape
    floor = voxel_map.origin[2]
    wp = schedule.waypoints
    for n, w in enumerate(wp):
        i, j, kk = w.voxel
        if not (0 <= i < shape[0] and 0 <= j < shape[1] and 0 <= kk < shape[2]):
            out.append(f"drone {k!r}: voxel {w.voxel} at {w.t_s} s is outside the room")
            continue
        if voxel_map.blocked[i, j, kk]:
            out.append(f"drone {k!r}: voxel {w.voxel} at {w.t_s} s is occupied")
        centre = voxel_map.center(w.voxel)
        if abs(w.point_m[2] - floor) < _TOL:
            if kk != 0 or math.dist(w.point_m[:2], centre[:2]) > _TOL:
                out.append(f"drone {k!r}: on the floor at {w.t_s} s away from the pad of voxel {w.voxel}")
            elif pads is not None and (i, j) not in pads:
                out.append(f"drone {k!r}: on the floor at {w.t_s} s on ({i}, {j}), which is not one of its pads")
        else:
            if math.dist(w.point_m, centre) > _TOL:
                out.append(f"drone {k!r}: the point {w.point_m} at {w.t_s} s is not the centre of voxel {w.voxel}")
            height = centre[2] - floor
            if height < limits.min_height_m - _TOL or height > limits.max_height_m + _TOL:
                out.append(f"drone {k!r}: voxel {w.voxel} at {w.t_s} s is {height:g} m high, outside "
                           f"{limits.min_height_m}-{limits.max_height_m} m")
        if w.kind in ("takeoff", "land") and n > 0:
            lo, hi = sorted((wp[n - 1].voxel[2], kk))
            if voxel_map.blocked[i, j, lo: hi + 1].any():
                out.append(f"drone {k!r}: its pad column ({i}, {j}) is occupied during the {w.kind} at {w.t_s} s")
    return out


def check_mapf(blocked: Any, starts: Sequence, goals: Sequence, paths: Sequence[Sequence]) -> list[str]:
    """Faults of 2D multi-agent paths under the classic rules (empty list: valid).

    Parameters
    ----------
    blocked : array_like of bool, shape (width, height)
        Indexed ``[x, y]``.
    starts, goals : sequence of (x, y)
    paths : sequence of sequences of (x, y)
        One cell per tick from tick 0; after its last cell an agent stays there.
    """
    blocked = np.asarray(blocked, dtype=bool)
    out = []
    paths = [[tuple(int(c) for c in p) for p in path] for path in paths]
    for a, (path, s, g) in enumerate(zip(paths, starts, goals)):
        if not path or path[0] != tuple(s) or path[-1] != tuple(g):
            out.append(f"agent {a} does not go from {tuple(s)} to {tuple(g)}")
            continue
        for t, (p, q) in enumerate(zip(path, path[1:])):
            if abs(p[0] - q[0]) + abs(p[1] - q[1]) > 1:
                out.append(f"agent {a} jumps from {p} to {q} at tick {t}")
        for t, p in enumerate(path):
            if not (0 <= p[0] < blocked.shape[0] and 0 <= p[1] < blocked.shape[1]) or blocked[p]:
                out.append(f"agent {a} is on a blocked or outside cell {p} at tick {t}")
    horizon = max((len(p) for p in paths), default=0)
    at = lambda path, t: path[min(t, len(path) - 1)]
    for t in range(horizon):
        seen: dict = {}
        for a, path in enumerate(paths):
            if not path:
                continue
            cell = at(path, t)
            if cell in seen:
                out.append(f"agents {seen[cell]} and {a} are both on {cell} at tick {t}")
            seen[cell] = a
    for t in range(horizon - 1):
        for a in range(len(paths)):
            for b in range(a + 1, len(paths)):
                if not paths[a] or not paths[b]:
                    continue
                pa, qa, pb, qb = at(paths[a], t), at(paths[a], t + 1), at(paths[b], t), at(paths[b], t + 1)
                if pa == qb and qa == pb and pa != qa:
                    out.append(f"agents {a} and {b} swap cells {pa} and {qa} between ticks {t} and {t + 1}")
    return out
