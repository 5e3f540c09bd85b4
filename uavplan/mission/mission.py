"""A mission: one drone's list of Tello SDK commands, each range-checked, with its expected duration.

Reibán 2021, section VIII, Table III: each drone has its own translator from route to
command list. A :class:`Mission` is the translator's output (:func:`uavplan.mission.to_mission`)
and the executor's input (:mod:`uavplan.flight.executor`). Every step carries what the
translator expected of it (where the drone starts and ends, its heading, how long it
takes), so that the executor can judge a missing reply against the state stream.

Positions are in the room frame [m] (the plan's frame: x, y on the floor, z up from the
floor), headings in degrees, clockwise positive as the SDK's ``yaw`` (0 = facing +x).

Examples
--------
>>> step = MissionStep(0, "takeoff", "takeoff", 0, 5.05, (0.0, 0.0, 0.0), (0.0, 0.0, 0.8))
>>> step.is_motion, step.name, step.climb_m
(True, 'takeoff', 0.8)
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

from uavplan.errors import InvalidInputError
from uavplan.sdk.commands import Command, CommandKind, parse_command

Point = tuple[float, float, float]

#: what a step is for: entering SDK mode, setting the speed, taking off, the climb to the
#: cruise layer, a turn, a straight move (``forward`` … or ``go``), the final descent, landing
PURPOSES = ("sdk", "speed", "takeoff", "climb", "turn", "move", "descend", "land")


class MissionError(InvalidInputError):
    """A route that cannot be flown as SDK commands; names the drone and the segment.

    Attributes
    ----------
    drone_id : int or str
    segment : int or None
        Index of the route segment at fault (segment ``k`` joins waypoints ``k`` and
        ``k + 1``; segment 0 is the climb from the start pad), or ``None``.
    """

    def __init__(self, message: str, drone_id: Any = None, segment: int | None = None) -> None:
        super().__init__(message)
        self.drone_id = drone_id
        self.segment = segment


@dataclass(frozen=True)
class MissionStep:
    """One SDK command of a mission and what the translator expects of it.

    Attributes
    ----------
    index : int
        Position in the mission (0 = ``command``).
    command : str
        The command as sent on the wire; checked against the SDK grammar.
    purpose : str
        One of :data:`PURPOSES`.
    segment : int or None
        The route segment it flies (0 = the climb from the pad), ``None`` for set-up steps.
    expected_s : float
        Expected time from sending it to its reply [s] (:mod:`uavplan.sdk.timing`).
    start_m, end_m : (x, y, z)
        Nominal position before and after [m, room frame].
    yaw_start_deg, yaw_end_deg : float
        Nominal heading before and after [degrees, clockwise].
    """

    index: int
    command: str
    purpose: str
    segment: int | None
    expected_s: float
    start_m: Point
    end_m: Point
    yaw_start_deg: float = 0.0
    yaw_end_deg: float = 0.0

    def __post_init__(self) -> None:
        if self.purpose not in PURPOSES:
            raise InvalidInputError(f"mission step {self.index}: purpose {self.purpose!r} is not one of {PURPOSES}")
        parse_command(self.command)  # raises CommandError naming the argument

    @cached_property
    def parsed(self) -> Command:
        """The checked :class:`~uavplan.sdk.Command`."""
        return parse_command(self.command)

    @property
    def name(self) -> str:
        """The command word (``"forward"``)."""
        return self.parsed.name

    @property
    def is_motion(self) -> bool:
        """Answered when the action ends (take-off, land, moves, turns, ``go``)."""
        return self.parsed.kind is CommandKind.MOTION

    @property
    def climb_m(self) -> float:
        """Height change of the step [m] (positive up)."""
        return round(self.end_m[2] - self.start_m[2], 9)

    @property
    def turn_deg(self) -> float:
        """Heading change of the step [degrees, clockwise]."""
        return round(self.yaw_end_deg - self.yaw_start_deg, 9)

    def to_dict(self) -> dict:
        return {"index": self.index, "command": self.command, "purpose": self.purpose, "segment": self.segment,
                "expected_s": round(self.expected_s, 3), "start_m": list(self.start_m), "end_m": list(self.end_m),
                "yaw_start_deg": self.yaw_start_deg, "yaw_end_deg": self.yaw_end_deg}


@dataclass(frozen=True)
class Mission:
    """One drone's SDK commands for one route (Reibán 2021, Table III, Fig. 53).

    Attributes
    ----------
    drone_id : int or str
        The drone it is for; the executor sends it to the host matched by this id.
    style : str
        ``"thesis"`` (turn to face every horizontal segment, then ``forward``) or
        ``"compact"`` (keep the heading; ``forward/back/left/right/up/down`` or ``go``).
    steps : tuple of MissionStep
    start_m : (x, y, z)
        The start pad [m, room frame] (where the drone stands at power-on).
    heading_deg : float
        Heading of the drone at power-on [degrees, clockwise; 0 = facing +x].
    goal_m : (x, y, z)
        The goal pad [m].
    waypoints_m : tuple of (x, y, z)
        The planned waypoints the commands fly through [m].
    takeoff_height_m : float
        Height ``takeoff`` brings the drone to [m]; the climb starts there.
    speed_cm_s : int
        Cruise speed set by the ``speed`` step [cm/s].
    notes : tuple of str
        What the translator wants a reader to know (a take-off height that differs from
        the plan's assumption, for example).
    """

    drone_id: Any
    style: str
    steps: tuple[MissionStep, ...]
    start_m: Point
    heading_deg: float
    goal_m: Point
    waypoints_m: tuple[Point, ...]
    takeoff_height_m: float
    speed_cm_s: int
    notes: tuple[str, ...] = field(default=())

    @property
    def commands(self) -> tuple[str, ...]:
        """The SDK commands, in order."""
        return tuple(s.command for s in self.steps)

    @property
    def predicted_time_s(self) -> float:
        """Expected time from the first command to the reply of ``land`` [s]."""
        return round(sum(s.expected_s for s in self.steps), 6)

    @property
    def flight_time_s(self) -> float:
        """Expected time from ``takeoff`` to the reply of ``land`` [s]."""
        first = next((i for i, s in enumerate(self.steps) if s.purpose == "takeoff"), len(self.steps))
        return round(sum(s.expected_s for s in self.steps[first:]), 6)

    @property
    def motion_steps(self) -> tuple[MissionStep, ...]:
        return tuple(s for s in self.steps if s.is_motion)

    @property
    def turns(self) -> int:
        """Number of ``cw``/``ccw`` commands."""
        return sum(1 for s in self.steps if s.name in ("cw", "ccw"))

    def __len__(self) -> int:
        return len(self.steps)

    def describe(self) -> str:
        """The mission as lines of text: one command per line with its expected time."""
        lines = [f"drone {self.drone_id!s} ({self.style} style): {len(self.steps)} commands, "
                 f"{self.predicted_time_s:.1f} s predicted"]
        for s in self.steps:
            seg = "" if s.segment is None else f"segment {s.segment}"
            lines.append(f"  {s.index:>2}  {s.command:<22} {s.expected_s:>6.2f} s  {s.purpose:<8} {seg}")
        lines += [f"  note: {n}" for n in self.notes]
        return "\n".join(lines)

    def to_dict(self) -> dict:
        """Plain JSON-ready data (``uavplan fly --dry-run --json``)."""
        return {"drone_id": self.drone_id, "style": self.style, "commands": list(self.commands),
                "predicted_time_s": self.predicted_time_s, "flight_time_s": self.flight_time_s,
                "start_m": list(self.start_m), "heading_deg": self.heading_deg, "goal_m": list(self.goal_m),
                "takeoff_height_m": self.takeoff_height_m, "speed_cm_s": self.speed_cm_s,
                "notes": list(self.notes), "steps": [s.to_dict() for s in self.steps]}
