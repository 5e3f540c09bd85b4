"""From a planned route to SDK commands: the thesis's translation and a compact one.

Reibán 2021, section VIII, Table III: each drone's route becomes ``command``, ``speed``,
``takeoff``, a climb to the cruise layer, moves and turns, and ``land``. Two styles:

``thesis``
    What the thesis did: after ``command``, ``speed`` (the cruise speed) and ``takeoff``,
    ``up`` from the take-off height to the cruise layer; then for each horizontal
    segment a turn to face it (``cw``/``ccw``, the smaller way round) and ``forward``;
    ``up``/``down`` for each vertical segment; at the goal ``down`` to the landing layer
    and ``land``. On the thesis's routes this gives exactly the original controller's
    command lists (``up 45``, ``forward 250``, ``ccw 90`` …).
``compact``
    No turns: the drone keeps its heading and flies ``forward/back/left/right/up/down``
    in its own frame, or ``go x y z speed`` for a segment that is not along one of its
    axes (a diagonal of an 18/26-connected route: one straight command instead of a
    staircase). Heading errors no longer pile up from turns, and the flight is shorter
    (no turn takes time). ``go`` never joins two segments into one diagonal: that would
    cut a corner the planner kept clear of obstacles.

Both styles fly the route's corners (collinear steps merged; an up is never merged with
a down, a defect of the original) and split a segment longer than the SDK's 500 cm into
equal parts. Positions are rounded to whole centimetres *at the waypoints* (each command
goes from where the previous ones left the drone to the next rounded waypoint), so
rounding never accumulates.

What cannot be flown is an error (:class:`~uavplan.mission.mission.MissionError`) naming
the drone and the segment, never a silently changed command: a move below the SDK's
20 cm (or the limits' smallest move), a route whose cruise starts below the take-off
height, a waypoint outside the room's geofence or outside the height limits, a route that
does not climb straight up from its start pad or come straight down onto its goal pad,
and (thesis style) a sloped segment.

Examples
--------
>>> from uavplan.fleet.report import DronePlan
>>> plan = DronePlan(1, (0, 0), (5, 0), (), ((0, 0, 0), (0, 0, 1.25), (2.5, 0, 1.25), (2.5, 0, 0)),
...                  5.0, 1.25, 3.0, 0.75, 5.0, 9, 10.0)
>>> to_mission(plan, "tello", "thesis").commands
('command', 'speed 50', 'takeoff', 'up 45', 'forward 250', 'down 50', 'land')
>>> plan2 = DronePlan(2, (0, 0), (0, 5), (), ((0, 0, 0), (0, 0, 1.25), (0, 2.5, 1.25), (0, 2.5, 0)),
...                   5.0, 1.25, 3.0, 0.75, 5.0, 9, 10.0)
>>> to_mission(plan2, "tello", "thesis").commands[3:6], to_mission(plan2, "tello", "compact").commands[3:5]
(('up 45', 'ccw 90', 'forward 250'), ('up 45', 'left 250'))
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

from uavplan.constraints import FlightLimits, resolve_limits
from uavplan.errors import InvalidInputError
from uavplan.geometry import corners, segment_text
from uavplan.mission.geofence import Geofence
from uavplan.mission.mission import Mission, MissionError, MissionStep
from uavplan.sdk.commands import COMMANDS, build
from uavplan.sdk.errors import CommandError
from uavplan.sdk.timing import DEFAULT_TIMING, TimingModel

STYLES = ("thesis", "compact")
#: the SDK's longest and shortest straight move [cm] (its grammar, SDK 2.0 guide)
MAX_MOVE_CM = COMMANDS["forward"].params[0].high
MIN_MOVE_CM = COMMANDS["forward"].params[0].low
_GO_DEAD_ZONE_CM = 20  # `go` needs one of x, y, z outside -20..20 cm

# (forward, left, up) unit of each straight move in the body frame
_BODY = {"forward": (1, 0, 0), "back": (-1, 0, 0), "left": (0, 1, 0), "right": (0, -1, 0),
         "up": (0, 0, 1), "down": (0, 0, -1)}


def split_cm(total: int, parts: int) -> list[int]:
    """``total`` [cm] in ``parts`` whole-centimetre pieces that differ by at most 1.

    >>> split_cm(1001, 3), split_cm(-550, 2), split_cm(0, 2)
    ([334, 333, 334], [-275, -275], [0, 0])
    """
    edges = [round(total * k / parts) for k in range(parts + 1)]
    return [b - a for a, b in zip(edges, edges[1:])]


@dataclass
class _Raw:
    command: str
    purpose: str
    segment: int | None
    end: tuple[float, float, float]  # cm from the start pad, z above the floor
    yaw: float


@dataclass
class _Translator:
    drone: Any
    style: str
    points: list[tuple[float, float, float]]  # the route's corners [m, room frame]
    limits: FlightLimits
    takeoff_cm: int
    heading: float
    landing_cm: int | None
    min_cm: int
    pos: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    yaw: float = 0.0
    raw: list[_Raw] = field(default_factory=list)

    # ---------------------------------------------------------------- helpers
    def fail(self, segment: int | None, message: str) -> MissionError:
        where = f"drone {self.drone!r}"
        if segment is not None:
            where += f", segment {segment} ({segment_text(self.points[segment], self.points[segment + 1])})"
        return MissionError(f"{where}: {message}", self.drone, segment)

    def target(self, k: int) -> tuple[int, int, int]:
        """Waypoint ``k`` in whole cm from the start pad (z above the floor)."""
        return tuple(round(100.0 * (c - o)) for c, o in zip(self.points[k], self.points[0]))

    def emit(self, name: str, args: Sequence[int], purpose: str, segment: int | None) -> None:
        try:
            text = build(name, tuple(args)).text
        except CommandError as exc:
            raise self.fail(segment, f"{exc} (SDK 2.0 range)") from None
        self.raw.append(_Raw(text, purpose, segment, tuple(self.pos), self.yaw))

    def unit(self, yaw: float) -> tuple[tuple[float, float], tuple[float, float]]:
        """Forward and left unit vectors (room x, y) at heading ``yaw`` (clockwise degrees)."""
        a = math.radians(yaw)
        return (math.cos(a), -math.sin(a)), (math.sin(a), math.cos(a))

    def move(self, name: str, cm: int, purpose: str, segment: int) -> None:
        if cm < self.min_cm:
            raise self.fail(segment, f"{name} {cm} cm is below the smallest move of {self.min_cm} cm "
                                     f"(SDK: {MIN_MOVE_CM} cm, limits {self.limits.name!r}: "
                                     f"{self.limits.min_move_m:g} m)")
        fwd, left = self.unit(self.yaw)
        f, lt, u = _BODY[name]
        for part in split_cm(cm, math.ceil(cm / MAX_MOVE_CM)):
            self.pos[0] += part * (f * fwd[0] + lt * left[0])
            self.pos[1] += part * (f * fwd[1] + lt * left[1])
            self.pos[2] += part * u
            self.emit(name, (part,), purpose, segment)

    def go(self, f: int, lt: int, u: int, segment: int) -> None:
        speed = self.speed_cm_s
        fwd, left = self.unit(self.yaw)
        n = math.ceil(max(abs(f), abs(lt), abs(u)) / MAX_MOVE_CM)
        for pf, pl, pu in zip(split_cm(f, n), split_cm(lt, n), split_cm(u, n)):
            if max(abs(pf), abs(pl), abs(pu)) <= _GO_DEAD_ZONE_CM:
                raise self.fail(segment, f"go {pf} {pl} {pu} is too short: the SDK needs one of x, y, z "
                                         f"farther than {_GO_DEAD_ZONE_CM} cm")
            self.pos[0] += pf * fwd[0] + pl * left[0]
            self.pos[1] += pf * fwd[1] + pl * left[1]
            self.pos[2] += pu
            self.emit("go", (pf, pl, pu, speed), "move", segment)

    def vertical(self, dz: int, purpose: str, segment: int) -> None:
        if dz:
            self.move("up" if dz > 0 else "down", abs(dz), purpose, segment)

    @property
    def speed_cm_s(self) -> int:
        return round(100.0 * self.limits.cruise_speed_m_s)

    # ------------------------------------------------------------------ route
    def run(self) -> None:
        n = len(self.points) - 1
        self.yaw = self.heading
        self.emit("command", (), "sdk", None)
        self.emit("speed", (self.speed_cm_s,), "speed", None)
        self.pos[2] = self.takeoff_cm
        self.emit("takeoff", (), "takeoff", None)
        first = self.target(1)
        if first[:2] != (0, 0) or first[2] <= 0:
            raise self.fail(0, "a route must start by climbing straight up from its start pad")
        if first[2] < self.takeoff_cm:
            raise self.fail(0, f"the cruise starts at {first[2] / 100:g} m, below the take-off height of "
                               f"{self.takeoff_cm / 100:g} m: the climb would start below where take-off "
                               "leaves the drone")
        self.vertical(first[2] - self.takeoff_cm, "climb", 0)
        for k in range(1, n - 1):
            self.segment(k)
        top, goal = self.target(n - 1), self.target(n)
        if top[:2] != goal[:2] or goal[2] != 0:
            raise self.fail(n - 1, "a route must end by coming straight down onto its goal pad")
        here = round(self.pos[2])
        if self.landing_cm is not None and here > self.landing_cm:
            self.vertical(self.landing_cm - here, "descend", n - 1)
        self.pos[2] = 0.0
        self.emit("land", (), "land", n - 1)

    def segment(self, k: int) -> None:
        a, b = self.target(k), self.target(k + 1)
        d = [bc - pc for bc, pc in zip(b, self.pos)]
        horizontal, vertical = a[2] == b[2], a[:2] == b[:2]
        if self.style == "thesis":
            if vertical:
                self.vertical(round(d[2]), "move", k)
            elif horizontal:
                self.face(math.degrees(math.atan2(-d[1], d[0])), k)
                self.move("forward", round(math.hypot(d[0], d[1])), "move", k)
            else:
                raise self.fail(k, "the thesis style flies only horizontal and vertical segments "
                                   "(a sloped segment needs the compact style's `go`)")
            return
        fwd, left = self.unit(self.yaw)
        body = (round(d[0] * fwd[0] + d[1] * fwd[1]), round(d[0] * left[0] + d[1] * left[1]), round(d[2]))
        nonzero = [i for i, c in enumerate(body) if c]
        if len(nonzero) == 1:
            i = nonzero[0]
            name = (("forward", "back"), ("left", "right"), ("up", "down"))[i][body[i] < 0]
            self.move(name, abs(body[i]), "move", k)
        elif nonzero:
            self.go(*body, segment=k)

    def face(self, heading: float, segment: int) -> None:
        turn = round((heading - self.yaw + 180.0) % 360.0 - 180.0)
        if turn == -180:
            turn = 180
        if turn:
            self.emit("cw" if turn > 0 else "ccw", (abs(turn),), "turn", segment)
            self.yaw += turn
            self.raw[-1].yaw = self.yaw


def _check(points: list, plan_points: Sequence, drone: Any, limits: FlightLimits, fence: Geofence | None) -> None:
    """Geofence and height limits of every waypoint (before any command is made)."""
    floor = fence.floor_m if fence is not None else plan_points[0][2]
    for k, p in enumerate(plan_points):
        seg = max(k - 1, 0)
        where = f"drone {drone!r}, segment {seg}: waypoint {k} {segment_text(p, p).split(' ->')[0]} m"
        if fence is not None and not fence.contains(p):
            raise MissionError(f"{where} is outside the geofence of the {fence.describe()}", drone, seg)
        if k in (0, len(plan_points) - 1):
            if abs(p[2] - floor) > 1e-6:
                raise MissionError(f"{where} must be on the floor ({floor:g} m)", drone, seg)
            continue
        h = p[2] - floor
        if h < limits.min_height_m - 1e-9 or h > limits.max_height_m + 1e-9:
            raise MissionError(f"{where} is {h:g} m high, outside the flight limits {limits.name!r} "
                               f"({limits.min_height_m:g}-{limits.max_height_m:g} m)", drone, seg)


def to_mission(plan: Any, limits: FlightLimits | str = "tello", style: str = "thesis", *,
               geofence: Geofence | None = None, takeoff_height_m: float | None = None,
               heading_deg: float = 0.0, timing: TimingModel | None = None) -> Mission:
    """Translate one drone's route into a :class:`Mission`.

    Parameters
    ----------
    plan : DronePlan
        The route (``drone_id``, ``waypoints_m`` from the start pad on the floor to the
        goal pad, and ``descent_m``, the height of the landing layer above the floor).
    limits : FlightLimits or {"tello", "thesis"}
        Cruise speed, smallest move and height limits.
    style : {"thesis", "compact"}
    geofence : Geofence, optional
        The room's box; every waypoint must lie in it.
    takeoff_height_m : float, optional
        Where ``takeoff`` leaves the drone above the floor [m]; default
        ``limits.takeoff_height_m``. Pass the drone's own (0.8 m for a Tello) when the
        plan's limits assumed another (the thesis planner assumed 1 m, its controller 0.8 m).
    heading_deg : float
        The drone's heading on its pad [degrees, clockwise; 0 = facing +x].
    timing : TimingModel, optional
        For the expected duration of every step (default: the emulator's envelope).

    Raises
    ------
    MissionError
        The route cannot be flown as SDK commands; the message names the drone and the
        segment (see the module notes).
    """
    limits = resolve_limits(limits)
    if style not in STYLES:
        raise InvalidInputError(f"unknown mission style {style!r}; choose one of {', '.join(STYLES)}")
    timing = timing or DEFAULT_TIMING
    drone = plan.drone_id
    plan_points = [tuple(float(c) for c in p) for p in plan.waypoints_m]
    if len(plan_points) < 3:
        raise MissionError(f"drone {drone!r}: a route needs at least 3 waypoints (pad, top of the climb, goal pad), "
                           f"got {len(plan_points)}", drone, None)
    _check(plan_points, plan_points, drone, limits, geofence)
    points = corners(plan_points)
    if len(points) < 3:
        raise MissionError(f"drone {drone!r}: the route has no climb (its waypoints are {plan_points})", drone, 0)
    takeoff = limits.takeoff_height_m if takeoff_height_m is None else float(takeoff_height_m)
    landing = getattr(plan, "descent_m", None)
    tr = _Translator(drone, style, points, limits, round(100.0 * takeoff), float(heading_deg),
                     None if landing is None else round(100.0 * landing),
                     max(MIN_MOVE_CM, round(100.0 * limits.min_move_m)))
    tr.run()
    commands = [r.command for r in tr.raw]
    times = timing.durations(commands, takeoff_height_m=takeoff)
    origin = points[0]
    room = lambda cm: (round(origin[0] + cm[0] / 100.0, 9) + 0.0, round(origin[1] + cm[1] / 100.0, 9) + 0.0,
                       round(origin[2] + cm[2] / 100.0, 9) + 0.0)
    steps, before, yaw_before = [], origin, float(heading_deg)
    for k, (r, t) in enumerate(zip(tr.raw, times)):
        end = room(r.end)
        steps.append(MissionStep(k, r.command, r.purpose, r.segment, t, before, end, yaw_before, r.yaw))
        before, yaw_before = end, r.yaw
    notes = ()
    if abs(takeoff - limits.takeoff_height_m) > 1e-9:
        notes = (f"the plan's limits {limits.name!r} assume take-off to {limits.takeoff_height_m:g} m; the drone "
                 f"takes off to {takeoff:g} m, and the climb starts there",)
    return Mission(drone, style, tuple(steps), origin, float(heading_deg), points[-1], tuple(points), takeoff,
                   tr.speed_cm_s, notes)


def route_time_s(waypoints_m: Sequence[Sequence[float]], limits: FlightLimits | str = "tello", *,
                 landing_height_m: float | None = None, style: str = "compact",
                 takeoff_height_m: float | None = None, timing: TimingModel | None = None) -> float:
    """Predicted flight time of a route [s]: its mission's, from ``command`` to the reply of ``land``.

    For the planner's report (a drop-in for ``uavplan.fleet.flight_time.predicted_time_s``).

    >>> round(route_time_s([(0, 0, 0), (0, 0, 1.25), (2.5, 0, 1.25), (2.5, 0, 0)], "tello",
    ...                    landing_height_m=0.75), 1)
    17.0
    """

    @dataclass(frozen=True)
    class _Route:
        waypoints_m: Sequence
        descent_m: float | None
        drone_id: str = "route"

    mission = to_mission(_Route(waypoints_m, landing_height_m), limits, style, takeoff_height_m=takeoff_height_m,
                         timing=timing)
    return mission.predicted_time_s
