"""What the state stream says about a step whose reply did not come, or came as an error.

After a timeout or an error reply, the executor never re-sends a motion blindly: it
reads the drone's state lines received since the command was sent and judges the step
by the one quantity the step changes:

* ``up``/``down``: the height (``tof``, the time-of-flight distance to the floor, or ``h``);
* ``cw``/``ccw``: the heading (``yaw``);
* ``forward/back/left/right`` and ``go``: the displacement, the velocities
  (``vgx, vgy, vgz``, dm/s, in the take-off frame) integrated over the receive times;
* ``takeoff``: airborne at about the take-off height; ``land``: on the floor.

The verdict (:class:`Verdict`): ``done`` (it was flown: the reply was lost or is late),
``not_flown`` (the drone never moved: it refused the command or never got it),
``moving`` (still under way: look again when it stops), ``partial`` (moved, but not as
far as the step said: the rest is not known well enough to finish it), or ``silent``
(no fresh state: the drone does not answer).

>>> from uavplan.sdk import parse_state
>>> line = "pitch:0;roll:0;yaw:0;vgx:0;vgy:0;vgz:0;templ:60;temph:63;tof:125;h:130;bat:87;baro:1.00;time:9;" \\
...        "agx:0.00;agy:0.00;agz:-1000.00;"
>>> height_cm(parse_state(line))
125
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from enum import StrEnum

from uavplan.mission.mission import MissionStep
from uavplan.sdk.state import TelloState, world_velocity
from uavplan.tello.state_receiver import StateRecord


class Verdict(StrEnum):
    DONE = "done"
    NOT_FLOWN = "not_flown"
    MOVING = "moving"
    PARTIAL = "partial"
    SILENT = "silent"


@dataclass(frozen=True)
class Tolerances:
    """How close is "done" and how small is "did not move".

    Attributes
    ----------
    done_cm, done_fraction : float
        A move is done when it is within ``max(done_cm, done_fraction × length)`` of its
        length (the velocities are dm/s, so their integral is good to a few cm).
    still_cm : float
        A move below this did not happen [cm].
    done_deg, still_deg : float
        The same for turns [degrees].
    takeoff_fraction : float
        Airborne at least this fraction of the take-off height counts as taken off.
    floor_cm : int
        At or below this ``tof`` (10 on the ground) with ``h == 0`` the drone is on the floor.
    settle_s : float
        Still for this long (emulated s, no velocity, no change of height or heading) is "stopped".
    """

    done_cm: float = 15.0
    done_fraction: float = 0.2
    still_cm: float = 8.0
    done_deg: float = 10.0
    still_deg: float = 4.0
    takeoff_fraction: float = 0.6
    floor_cm: int = 10
    settle_s: float = 0.5


@dataclass(frozen=True)
class Assessment:
    """A verdict on one step, with what was seen.

    Attributes
    ----------
    verdict : Verdict
    quantity : str
        What was measured (``"height"``, ``"heading"``, ``"displacement"``, ``"airborne"``, ``"on the floor"``).
    observed, expected : float
        Change seen since the command was sent, and change the step should make (cm or degrees).
    detail : str
        One line for a person.
    lines : int
        State lines used.
    """

    verdict: Verdict
    quantity: str
    observed: float
    expected: float
    detail: str
    lines: int = 0


def height_cm(state: TelloState) -> int:
    """Height above the floor [cm]: ``tof`` where it is valid (10 < tof < 6553), else ``h``."""
    return state.tof if 10 < state.tof < 6553 else state.h


def on_floor(state: TelloState, tol: Tolerances = Tolerances()) -> bool:
    return state.h == 0 and state.tof <= tol.floor_cm


def _wrap(deg: float) -> float:
    return (deg + 180.0) % 360.0 - 180.0


def displacement_cm(records: Sequence[StateRecord], time_scale: float) -> tuple[float, float, float]:
    """The velocities of ``records`` integrated over their receive times (trapezoids) [cm, take-off frame]."""
    out = [0.0, 0.0, 0.0]
    for a, b in zip(records, records[1:]):
        dt = (b.monotonic - a.monotonic) * time_scale
        va, vb = world_velocity(a.state), world_velocity(b.state)
        for i in range(3):
            out[i] += 0.5 * (va[i] + vb[i]) * dt
    return tuple(out)


def is_moving(records: Sequence[StateRecord], time_scale: float, tol: Tolerances = Tolerances()) -> bool:
    """Whether the drone moved in the last ``tol.settle_s`` emulated seconds of ``records``."""
    if not records:
        return False
    last = records[-1].monotonic
    recent = [r for r in records if (last - r.monotonic) * time_scale <= tol.settle_s]
    if len(recent) < 2:
        recent = list(records[-2:])
    speeds = any(r.state.vgx or r.state.vgy or r.state.vgz for r in recent)
    heights = max(height_cm(r.state) for r in recent) - min(height_cm(r.state) for r in recent)
    yaws = {r.state.yaw for r in recent}
    return speeds or heights > 2 or len(yaws) > 1


def expected_body_cm(step: MissionStep, heading_deg: float) -> tuple[float, float, float]:
    """The step's displacement in the take-off frame (x forward, y left, z up) [cm]."""
    dx, dy, dz = (100.0 * (b - a) for a, b in zip(step.start_m, step.end_m))
    a = math.radians(heading_deg)
    return (dx * math.cos(a) - dy * math.sin(a), dx * math.sin(a) + dy * math.cos(a), dz)


def assess(step: MissionStep, before: StateRecord | None, since: Sequence[StateRecord], *, heading_deg: float,
           time_scale: float, fresh: bool, tol: Tolerances = Tolerances()) -> Assessment:
    """Judge ``step`` from the state lines ``since`` it was sent.

    Parameters
    ----------
    step : MissionStep
    before : StateRecord or None
        The last line received before the command was sent (the starting point).
    since : sequence of StateRecord
        Lines received after it was sent, oldest first.
    heading_deg : float
        The drone's heading at take-off (the frame of the velocities) [degrees, clockwise].
    time_scale : float
        Emulated seconds per wall second.
    fresh : bool
        Whether the latest line is recent (not stale).
    """
    records = ([before] if before is not None else []) + list(since)
    if not fresh or not since:
        return Assessment(Verdict.SILENT, "state", 0.0, 0.0, "no fresh state line from the drone", len(records))
    first, now = records[0].state, records[-1].state
    name = step.name
    if is_moving(records, time_scale, tol):
        return Assessment(Verdict.MOVING, "motion", 0.0, 0.0, "the state shows it still moving", len(records))
    if name == "takeoff":
        h, want = height_cm(now), 100.0 * step.climb_m
        if on_floor(now, tol):
            return Assessment(Verdict.NOT_FLOWN, "airborne", 0.0, want, "still on the floor", len(records))
        verdict = Verdict.DONE if h >= tol.takeoff_fraction * want else Verdict.PARTIAL
        return Assessment(verdict, "airborne", h, want, f"hovering at {h} cm", len(records))
    if name == "land":
        if on_floor(now, tol):
            return Assessment(Verdict.DONE, "on the floor", 0.0, 0.0, "on the floor", len(records))
        dh = height_cm(now) - height_cm(first)
        verdict = Verdict.NOT_FLOWN if abs(dh) < tol.still_cm else Verdict.PARTIAL
        return Assessment(verdict, "on the floor", dh, -height_cm(first), f"still {height_cm(now)} cm up",
                          len(records))
    if name in ("cw", "ccw"):
        want = step.turn_deg
        seen = _wrap(now.yaw - first.yaw)
        if abs(abs(want) - 180.0) < 1e-9:
            seen = abs(seen) * (1 if want > 0 else -1)
        return _judge(seen, want, tol.done_deg, tol.still_deg, tol.done_fraction, "heading", "°", len(records))
    if name in ("up", "down"):
        seen = height_cm(now) - height_cm(first)
        return _judge(seen, 100.0 * step.climb_m, tol.done_cm, tol.still_cm, tol.done_fraction, "height", " cm",
                      len(records))
    want = expected_body_cm(step, heading_deg)
    moved = list(displacement_cm(records, time_scale))
    moved[2] = height_cm(now) - height_cm(first)
    length = math.sqrt(sum(c * c for c in want))
    along = sum(m * w for m, w in zip(moved, want)) / length if length else 0.0
    off = math.sqrt(max(sum(m * m for m in moved) - along * along, 0.0))
    a = _judge(along, length, tol.done_cm, tol.still_cm, tol.done_fraction, "displacement", " cm", len(records))
    if a.verdict is Verdict.DONE and off > max(tol.done_cm, tol.done_fraction * length):
        return Assessment(Verdict.PARTIAL, a.quantity, along, length, a.detail + f", {off:.0f} cm off its line",
                          len(records))
    return a


def _judge(seen: float, want: float, done_abs: float, still_abs: float, fraction: float, quantity: str, unit: str,
           lines: int) -> Assessment:
    text = f"{quantity} changed {seen:+.0f}{unit} of {want:+.0f}{unit}"
    if abs(seen - want) <= max(done_abs, fraction * abs(want)):
        return Assessment(Verdict.DONE, quantity, seen, want, text, lines)
    if abs(seen) < still_abs:
        return Assessment(Verdict.NOT_FLOWN, quantity, seen, want, text, lines)
    return Assessment(Verdict.PARTIAL, quantity, seen, want, text, lines)
