"""Timed missions: a drone's time-aware schedule as SDK commands, one schedule step at a time.

Beyond the thesis (Reibán 2021, section VIII flies time-less routes all at once). A
:class:`~uavplan.fleet.spacetime.schedule.TimedRoute` says where each drone is and when; to keep it,
the mission must be cut where the schedule is: every *step* of the schedule (take-off,
each voxel move, landing) is its own command(s), and the schedule's holds (waiting on the
pad, hovering) are not commands at all but **waits before the next step**. A hovering
Tello lands by itself after 15 s without a command; the client
(:class:`uavplan.tello.Tello`, ``keepalive=True``) sends a ``battery?`` read every 5 s
while the drone is airborne and idle, so a wait of any length is safe.

Translation (compact style: the heading is kept, 0 = facing +x, so ``forward`` is +x,
``left`` +y):

* ``command``, ``speed <cruise>``;
* a take-off step: ``takeoff`` (to ``takeoff_height_m``, 0.8 m for a Tello), then ``up``
  to the take-off layer's centre (at least the SDK's 20 cm, or nothing);
* a move: ``forward/back/left/right/up/down 50`` for an axis step of a 0.5 m voxel,
  ``go x y z speed`` for a diagonal (one straight command, as the schedule flies it);
* the landing step: ``land`` from the landing layer.

Each :class:`TimedStep` records the mission steps that fly it, its planned times and the
box the drone sweeps while flying it (the pad column for take-off and landing), which the
synchronised run (:mod:`uavplan.flight.schedule_gate`) uses.

Examples
--------
>>> from uavplan.fleet.spacetime.schedule import TimedRoute, TimedWaypoint
>>> route = TimedRoute(1, (TimedWaypoint(0.0, (0.25, 0.25, 0.0), (0, 0, 0), "start"),
...                        TimedWaypoint(5.0, (0.25, 0.25, 1.25), (0, 0, 2), "takeoff"),
...                        TimedWaypoint(6.0, (0.75, 0.25, 1.25), (1, 0, 2), "move"),
...                        TimedWaypoint(8.0, (0.75, 0.25, 1.25), (1, 0, 2), "hold"),
...                        TimedWaypoint(9.0, (0.75, 0.75, 1.25), (1, 1, 2), "move"),
...                        TimedWaypoint(12.0, (0.75, 0.75, 0.0), (1, 1, 0), "land")))
>>> tm = to_timed_mission(route, "tello")
>>> tm.mission.commands
('command', 'speed 50', 'takeoff', 'up 45', 'forward 50', 'left 50', 'land')
>>> [(s.kind, s.first, s.last, s.start_s, s.end_s) for s in tm.steps]  # doctest: +NORMALIZE_WHITESPACE
[('takeoff', 2, 3, 0.0, 5.0), ('move', 4, 4, 5.0, 6.0), ('move', 5, 5, 8.0, 9.0), ('land', 6, 6, 9.0, 12.0)]
>>> tm.hover_waits_s
((5, 2.0),)
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from uavplan.constraints import TELLO_TAKEOFF_HEIGHT_M, FlightLimits, resolve_limits
from uavplan.mission.geofence import Geofence
from uavplan.mission.mission import Mission, MissionError, MissionStep
from uavplan.mission.translate import MIN_MOVE_CM
from uavplan.sdk.commands import build
from uavplan.sdk.errors import CommandError
from uavplan.sdk.timing import DEFAULT_TIMING, TimingModel

Point = tuple[float, float, float]
_AXES = (("forward", "back"), ("left", "right"), ("up", "down"))


@dataclass(frozen=True)
class TimedStep:
    """One step of a schedule as flown.

    Attributes
    ----------
    index : int
        Position among the schedule's steps (holds are not steps).
    kind : str
        ``"takeoff"``, ``"move"`` or ``"land"``.
    first, last : int
        The mission steps (indices into ``Mission.steps``) that fly it.
    start_s, end_s : float
        Planned start and end [s from the common start]; a hold before it ends at ``start_s``.
    lo_m, hi_m : (x, y, z)
        Corners of the box the drone sweeps while flying it [m, room frame].
    end_m : (x, y, z)
        Where it ends [m].
    """

    index: int
    kind: str
    first: int
    last: int
    start_s: float
    end_s: float
    lo_m: Point
    hi_m: Point
    end_m: Point


@dataclass(frozen=True)
class TimedMission:
    """A :class:`Mission` cut at the steps of its drone's schedule.

    Attributes
    ----------
    mission : Mission
    steps : tuple of TimedStep
    schedule : TimedRoute
    """

    mission: Mission
    steps: tuple[TimedStep, ...]
    schedule: Any

    @property
    def drone_id(self) -> Any:
        return self.mission.drone_id

    def step_at(self, k: int) -> TimedStep | None:
        """The schedule step whose first command is mission step ``k`` (``None`` if none starts there)."""
        for s in self.steps:
            if s.first == k:
                return s
        return None

    @property
    def hover_waits_s(self) -> tuple[tuple[int, float], ...]:
        """``(mission step, seconds)`` of every planned wait in the air before a step [s]."""
        out = []
        for a, b in zip(self.steps, self.steps[1:]):
            if b.start_s > a.end_s + 1e-9:
                out.append((b.first, round(b.start_s - a.end_s, 9)))
        return tuple(out)


def _box(a: Point, b: Point) -> tuple[Point, Point]:
    return tuple(min(p, q) for p, q in zip(a, b)), tuple(max(p, q) for p, q in zip(a, b))


def _command(drone: Any, index: int, name: str, args: tuple) -> str:
    try:
        return build(name, args).text
    except CommandError as exc:
        raise MissionError(f"drone {drone!r}, schedule step {index}: {exc} (SDK 2.0 range)", drone, index) from None


def _move(drone: Any, index: int, a: Point, b: Point, speed: int) -> str:
    """The one command that flies ``a -> b`` (heading 0: forward +x, left +y)."""
    d = [round(100.0 * (q - p)) for p, q in zip(a, b)]
    nonzero = [i for i, c in enumerate(d) if c]
    if not nonzero:
        raise MissionError(f"drone {drone!r}, schedule step {index}: a move that goes nowhere", drone, index)
    if len(nonzero) == 1:
        i = nonzero[0]
        if abs(d[i]) < MIN_MOVE_CM:
            raise MissionError(f"drone {drone!r}, schedule step {index}: a move of {abs(d[i])} cm is below the "
                               f"SDK's {MIN_MOVE_CM} cm", drone, index)
        return _command(drone, index, _AXES[i][d[i] < 0], (abs(d[i]),))
    return _command(drone, index, "go", (*d, speed))


def to_timed_mission(schedule: Any, limits: FlightLimits | str = "tello", *, geofence: Geofence | None = None,
                     takeoff_height_m: float = TELLO_TAKEOFF_HEIGHT_M,
                     timing: TimingModel | None = None) -> TimedMission:
    """Translate one drone's schedule into a :class:`TimedMission` (see the module notes).

    Parameters
    ----------
    schedule : TimedRoute
        From :func:`uavplan.fleet.plan_fleet` (``report.schedules[drone_id]``).
    limits : FlightLimits or preset name
        The cruise speed (the ``speed`` command).
    geofence : Geofence, optional
        Every waypoint must lie in it.
    takeoff_height_m : float
        Where ``takeoff`` leaves the drone above the floor [m] (0.8 m for a Tello).
    timing : TimingModel, optional
        Expected durations of the commands (default: the emulator's envelope).

    Raises
    ------
    MissionError
        A step that cannot be flown as one SDK command (too short, out of range), a climb
        from the take-off height below 20 cm or downwards, a waypoint outside the geofence;
        the message names the drone and the schedule step.
    """
    limits = resolve_limits(limits)
    timing = timing or DEFAULT_TIMING
    drone = schedule.drone_id
    wps = schedule.waypoints
    speed = round(100.0 * limits.cruise_speed_m_s)
    floor = wps[0].point_m[2]
    if len(wps) < 2 or not any(w.kind == "takeoff" for w in wps):
        raise MissionError(f"drone {drone!r}: its schedule never leaves the pad; there is nothing to fly", drone, None)
    raw: list[tuple[str, str, int | None, Point]] = [("command", "sdk", None, wps[0].point_m),
                                                    (f"speed {speed}", "speed", None, wps[0].point_m)]
    spans: list[tuple] = []
    here, t_free = wps[0].point_m, 0.0  # where the drone is, and since when it waits there
    for w in wps[1:]:
        if geofence is not None and not geofence.contains(w.point_m):
            raise MissionError(f"drone {drone!r}: waypoint {w.point_m} at {w.t_s:g} s is outside the geofence of the "
                               f"{geofence.describe()}", drone, len(spans))
        if w.kind == "hold":
            t_free = w.t_s
            continue
        index, first = len(spans), len(raw)
        if w.kind == "takeoff":
            top = (here[0], here[1], floor + takeoff_height_m)
            raw.append(("takeoff", "takeoff", index, top))
            climb = round(100.0 * (w.point_m[2] - top[2]))
            if climb < 0 or 0 < climb < MIN_MOVE_CM:
                raise MissionError(f"drone {drone!r}, schedule step {index}: the climb from the take-off height "
                                   f"{takeoff_height_m:g} m to {w.point_m[2] - floor:g} m is {climb} cm (the SDK's "
                                   f"`up` needs at least {MIN_MOVE_CM} cm)", drone, index)
            if climb:
                raw.append((_command(drone, index, "up", (climb,)), "climb", index, w.point_m))
            lo, hi = _box(here, (w.point_m[0], w.point_m[1], max(w.point_m[2], top[2])))
        elif w.kind == "land":
            raw.append(("land", "land", index, w.point_m))
            lo, hi = _box(here, w.point_m)
        else:
            raw.append((_move(drone, index, here, w.point_m, speed), "move", index, w.point_m))
            lo, hi = _box(here, w.point_m)
        spans.append((index, w.kind, first, len(raw) - 1, t_free, w.t_s, lo, hi, w.point_m))
        here, t_free = w.point_m, w.t_s
    commands = [r[0] for r in raw]
    times = timing.durations(commands, takeoff_height_m=takeoff_height_m)
    steps, before = [], wps[0].point_m
    for k, ((command, purpose, segment, end), t) in enumerate(zip(raw, times)):
        steps.append(MissionStep(k, command, purpose, segment, t, before, end))
        before = end
    points = tuple(dict.fromkeys(w.point_m for w in wps))
    mission = Mission(drone, "compact", tuple(steps), wps[0].point_m, 0.0, wps[-1].point_m, points,
                      float(takeoff_height_m), speed,
                      ("timed: one command per schedule step (two for the take-off); holds are waits",))
    return TimedMission(mission, tuple(TimedStep(*s) for s in spans), schedule)


def timed_missions(report: Any, *, geofence: Geofence | None = None, takeoff_height_m: float = TELLO_TAKEOFF_HEIGHT_M,
                   timing: TimingModel | None = None) -> dict:
    """Timed missions of every planned drone of a :class:`~uavplan.fleet.time_aware.PlanReport`.

    Returns ``{drone_id: TimedMission}`` keyed by drone id; a drone whose schedule never
    leaves its pad has none (it stays where it is). Options as :func:`to_timed_mission`.
    """
    schedules: Mapping = report.schedules
    return {k: to_timed_mission(s, report.limits, geofence=geofence, takeoff_height_m=takeoff_height_m,
                                timing=timing)
            for k, s in schedules.items() if any(w.kind == "takeoff" for w in s.waypoints)}
