"""What the state stream says about a step whose reply did not come, came as an error, or may be late.

After a timeout, an error reply, or an ``ok`` that may belong to an earlier command, the
executor never re-sends a motion blindly: it reads the drone's state lines received since
the command was sent and judges the step by the one quantity the step changes:

* ``up``/``down``: the height (``tof``, the time-of-flight distance to the floor, or ``h``);
* ``cw``/``ccw``: the heading (``yaw``);
* ``forward/back/left/right`` and ``go``: the displacement, the velocities
  (``vgx, vgy, vgz``, dm/s, in the take-off frame) integrated over the receive times;
* ``takeoff``: airborne at about the take-off height; ``land``: on the floor.

The verdict (:class:`Verdict`): ``done`` (it was flown: the reply was lost or is late),
``not_flown`` (the drone never moved: it refused the command or never got it),
``moving`` (still under way: look again when it stops), ``partial`` (moved, but not as
far as the step said: the rest is not known well enough to finish it), ``unknown`` (the
state lines do not cover the time the step could have taken: whether it was flown is not
known), or ``silent`` (no fresh state: the drone does not answer).

The window rule (what may be concluded from what)
-------------------------------------------------
The step's *window* runs from sending it until its longest possible duration has passed
(:func:`longest_s`: the expected time × 1.25 + 2 s, the executor's reply timeout). The
lines *cover* the window when the last line before sending and the lines after it leave no
gap longer than :meth:`Tolerances.gap_bound_s` anywhere in the window (3 × the 0.1 s state
period = 0.3 emulated s, i.e. 0.3 / ``time_scale`` wall seconds, but never less than 50 ms
of wall time) and reach past its end.

* ``not_flown`` ("the drone did not move") is concluded **only** from lines that cover the
  whole window. Otherwise the verdict is ``unknown``: *pending* while no gap has been seen
  and the window is not over yet (wait and judge again), a *gap* once a gap longer than the
  bound lies in the window (it stays unknown for good: land).
* Velocities are never integrated across a gap: the displacement is the integral over the
  covered stretches only, so a gap can make a move look shorter, never flown; a move is
  ``done`` only if the covered stretches alone show it, and with a gap any shorter
  displacement is ``unknown``, not ``not_flown`` or ``partial``.
* Height and heading are read directly, not integrated: they may show ``done`` (or
  ``partial``) across a gap; ``not_flown`` still needs the whole window covered.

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
    UNKNOWN = "unknown"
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
    max_gap_s : float
        The longest gap between two state lines that still counts as covered [emulated s]:
        3 × the nominal 0.1 s state period.
    gap_wall_floor_s : float
        ... but never less than this many *wall* seconds, so that a busy machine running a
        fast emulator (a high ``time_scale``) does not turn its own stalls into gaps [wall s].
    """

    done_cm: float = 15.0
    done_fraction: float = 0.2
    still_cm: float = 8.0
    done_deg: float = 10.0
    still_deg: float = 4.0
    takeoff_fraction: float = 0.6
    floor_cm: int = 10
    settle_s: float = 0.5
    max_gap_s: float = 0.3
    gap_wall_floor_s: float = 0.05

    def gap_bound_s(self, time_scale: float) -> float:
        """The longest gap between state lines that counts as covered at ``time_scale`` [emulated s].

        >>> Tolerances().gap_bound_s(1.0), Tolerances().gap_bound_s(10.0)
        (0.3, 0.5)
        """
        return max(self.max_gap_s, self.gap_wall_floor_s * float(time_scale))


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
    gap_s : float
        The longest gap between state lines within the step's window [emulated s] (the
        time from the last line to now counts once it is longer than the bound).
    window_left_s : float
        How much of the window the lines do not reach yet [emulated s] (0: they reach past its end).
    pending : bool
        ``unknown`` only because the window is not over yet (no gap so far): judge again later.
    """

    verdict: Verdict
    quantity: str
    observed: float
    expected: float
    detail: str
    lines: int = 0
    gap_s: float = 0.0
    window_left_s: float = 0.0
    pending: bool = False


@dataclass(frozen=True)
class Coverage:
    """How well state lines cover a step's window.

    Attributes
    ----------
    gap_s : float
        Longest gap in the window [emulated s]; without a line before sending, the time from
        sending to the first line counts as a gap.
    left_s : float
        Part of the window past the last line [emulated s].
    bound_s : float
        The gap bound used [emulated s].
    """

    gap_s: float
    left_s: float
    bound_s: float

    @property
    def gap(self) -> bool:
        """A gap longer than the bound lies in the window."""
        return self.gap_s > self.bound_s

    @property
    def complete(self) -> bool:
        """The lines cover the whole window: no gap, and they reach past its end."""
        return not self.gap and self.left_s <= 0.0


def height_cm(state: TelloState) -> int:
    """Height above the floor [cm]: ``tof`` where it is valid (10 < tof < 6553), else ``h``."""
    return state.tof if 10 < state.tof < 6553 else state.h


def on_floor(state: TelloState, tol: Tolerances = Tolerances()) -> bool:
    return state.h == 0 and state.tof <= tol.floor_cm


def _wrap(deg: float) -> float:
    return (deg + 180.0) % 360.0 - 180.0


def longest_s(step: MissionStep, factor: float = 1.25, margin_s: float = 2.0) -> float:
    """The longest time ``step`` can take, from sending it to its end: its window [emulated s].

    The executor waits as long for the reply (``RecoveryPolicy.timeout_factor`` and
    ``timeout_margin_s`` are these numbers).
    """
    return step.expected_s * factor + margin_s


def coverage(records: Sequence[StateRecord], sent_at: float, window_s: float, time_scale: float,
             now: float | None = None, tol: Tolerances = Tolerances()) -> Coverage:
    """How ``records`` (the last line before sending, if any, then the lines since) cover a window.

    Parameters
    ----------
    records : sequence of StateRecord
        Oldest first.
    sent_at : float
        :func:`time.monotonic` when the command was sent (the window's start).
    window_s : float
        Length of the window [emulated s] (:func:`longest_s`).
    time_scale : float
        Emulated seconds per wall second.
    now : float, optional
        :func:`time.monotonic` of the judgement: the time since the last line counts as a
        gap once it is longer than the bound (default: the last line's time).
    """
    bound = tol.gap_bound_s(time_scale)
    end = sent_at + window_s / time_scale
    times = [r.monotonic for r in records]
    if not times or times[0] > sent_at:
        times = [sent_at, *times]  # no line before sending: the time to the first line is a gap like any other
    gap = 0.0
    for a, b in zip(times, times[1:]):
        if b > sent_at and a < end:
            gap = max(gap, (b - a) * time_scale)
    last = times[-1]
    if now is not None and last < end and (now - last) * time_scale > bound:
        gap = max(gap, (now - last) * time_scale)
    return Coverage(gap, max(0.0, (end - last) * time_scale), bound)


def displacement_cm(records: Sequence[StateRecord], time_scale: float,
                    max_gap_s: float | None = None) -> tuple[float, float, float]:
    """The velocities of ``records`` integrated over their receive times (trapezoids) [cm, take-off frame].

    With ``max_gap_s`` [emulated s], a stretch between two lines further apart than that is
    left out (never integrated across a gap: what the drone did there is not known).
    """
    out = [0.0, 0.0, 0.0]
    for a, b in zip(records, records[1:]):
        dt = (b.monotonic - a.monotonic) * time_scale
        if max_gap_s is not None and dt > max_gap_s:
            continue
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
           time_scale: float, fresh: bool, tol: Tolerances = Tolerances(), sent_at: float | None = None,
           window_s: float | None = None, now: float | None = None) -> Assessment:
    """Judge ``step`` from the state lines ``since`` it was sent, by the window rule above.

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
    sent_at : float, optional
        :func:`time.monotonic` when the command was sent (default: the first line since).
    window_s : float, optional
        The longest time the step can take [emulated s] (default :func:`longest_s`).
    now : float, optional
        :func:`time.monotonic` of the judgement (see :func:`coverage`).
    """
    records = ([before] if before is not None else []) + list(since)
    if not fresh or not since:
        return Assessment(Verdict.SILENT, "state", 0.0, 0.0, "no fresh state line from the drone", len(records))
    sent = since[0].monotonic if sent_at is None else sent_at
    window = longest_s(step) if window_s is None else window_s
    cover = coverage(records, sent, window, time_scale, now, tol)
    n = len(records)
    if is_moving(records, time_scale, tol):
        return Assessment(Verdict.MOVING, "motion", 0.0, 0.0, "the state shows it still moving", n, cover.gap_s,
                          cover.left_s)
    a = _quantity(step, records, heading_deg, time_scale, tol, cover)
    if a.verdict is Verdict.NOT_FLOWN and not cover.complete:
        if cover.gap:
            why = (f"{a.detail}, but a gap of {cover.gap_s:.1f} s in the state lines within the step's "
                   f"{window:.1f} s window: whether it was flown is not known")
        else:
            why = f"{a.detail}, but the step's {window:.1f} s window is not over ({cover.left_s:.1f} s left)"
        return Assessment(Verdict.UNKNOWN, a.quantity, a.observed, a.expected, why, n, cover.gap_s, cover.left_s,
                          pending=not cover.gap)
    return Assessment(a.verdict, a.quantity, a.observed, a.expected, a.detail, n, cover.gap_s, cover.left_s,
                      pending=a.pending)


def _quantity(step: MissionStep, records: Sequence[StateRecord], heading_deg: float, time_scale: float,
              tol: Tolerances, cover: Coverage) -> Assessment:
    """The verdict of the one quantity ``step`` changes, before the window rule."""
    first, now = records[0].state, records[-1].state
    name = step.name
    n = len(records)
    if name == "takeoff":
        h, want = height_cm(now), 100.0 * step.climb_m
        if on_floor(now, tol):
            return Assessment(Verdict.NOT_FLOWN, "airborne", 0.0, want, "still on the floor", n)
        verdict = Verdict.DONE if h >= tol.takeoff_fraction * want else Verdict.PARTIAL
        return Assessment(verdict, "airborne", h, want, f"hovering at {h} cm", n)
    if name == "land":
        if on_floor(now, tol):
            return Assessment(Verdict.DONE, "on the floor", 0.0, 0.0, "on the floor", n)
        dh = height_cm(now) - height_cm(first)
        verdict = Verdict.NOT_FLOWN if abs(dh) < tol.still_cm else Verdict.PARTIAL
        return Assessment(verdict, "on the floor", dh, -height_cm(first), f"still {height_cm(now)} cm up", n)
    if name in ("cw", "ccw"):
        want = step.turn_deg
        seen = _wrap(now.yaw - first.yaw)
        if abs(abs(want) - 180.0) < 1e-9:
            seen = abs(seen) * (1 if want > 0 else -1)
        return _judge(seen, want, tol.done_deg, tol.still_deg, tol.done_fraction, "heading", "°", n)
    if name in ("up", "down"):
        seen = height_cm(now) - height_cm(first)
        return _judge(seen, 100.0 * step.climb_m, tol.done_cm, tol.still_cm, tol.done_fraction, "height", " cm", n)
    want = expected_body_cm(step, heading_deg)
    moved = list(displacement_cm(records, time_scale, cover.bound_s))  # never across a gap
    moved[2] = height_cm(now) - height_cm(first)
    length = math.sqrt(sum(c * c for c in want))
    along = sum(m * w for m, w in zip(moved, want)) / length if length else 0.0
    off = math.sqrt(max(sum(m * m for m in moved) - along * along, 0.0))
    a = _judge(along, length, tol.done_cm, tol.still_cm, tol.done_fraction, "displacement", " cm", n)
    if a.verdict is Verdict.DONE and off > max(tol.done_cm, tol.done_fraction * length):
        return Assessment(Verdict.PARTIAL, a.quantity, along, length, a.detail + f", {off:.0f} cm off its line", n)
    if a.verdict is Verdict.PARTIAL and cover.gap:  # the gap may hide the rest of it
        return Assessment(Verdict.UNKNOWN, a.quantity, along, length,
                          f"{a.detail} outside a gap of {cover.gap_s:.1f} s in the state lines: how far it flew "
                          "is not known", n)
    return a


def _judge(seen: float, want: float, done_abs: float, still_abs: float, fraction: float, quantity: str, unit: str,
           lines: int) -> Assessment:
    text = f"{quantity} changed {seen:+.0f}{unit} of {want:+.0f}{unit}"
    if abs(seen - want) <= max(done_abs, fraction * abs(want)):
        return Assessment(Verdict.DONE, quantity, seen, want, text, lines)
    if abs(seen) < still_abs:
        return Assessment(Verdict.NOT_FLOWN, quantity, seen, want, text, lines)
    return Assessment(Verdict.PARTIAL, quantity, seen, want, text, lines)
