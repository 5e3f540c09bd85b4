"""A per-drone state machine that flies one mission, driven by replies, timeouts and the state stream.

Reibán 2021, section VIII, Fig. 53: every drone has its own translator and a state
machine driven by the drone's replies. Here the machine is a table,
:data:`TRANSITIONS`: the executor moves only along it (a move not in the table is a
bug and raises), and :func:`uavplan.viz.state_machine.plot_state_machine` draws the
figure from the same table, so the figure cannot drift from the code.

States (:class:`DroneState`): ``idle`` (not yet in SDK mode), ``sdk_mode`` (on the
ground, answering), ``executing`` (a step sent, waiting for its reply), ``airborne``
(hovering between steps), ``checking`` (a reply was an error or did not come: reading
the state stream), ``holding`` (still moving: waiting for it to stop before judging),
``landing``, and the ends ``landed`` (route flown), ``aborted`` (stopped on request:
Ctrl-C, an exception, or another drone's failure with ``abort_all``), ``failed`` (the
route could not be flown; landed by the policy where the drone still answered).

The policy after an error reply, a timeout or an unconfirmed ``ok`` (never a blind re-send of a motion)
-------------------------------------------------------------------------------------------------------
The executor reads the state lines received since the command was sent
(:func:`uavplan.flight.assess.assess`) and, by the verdict:

=============  ============================================================================
``done``       **continue**: the state shows the step flown (its reply was lost, or is late:
               the client credits a late reply to the command it answers, never to the next)
``moving``     **hold**: wait until the state shows it stopped (at most the step's expected
               time plus ``hold_margin_s``), then judge again; still moving: **land**
``not_flown``  **re-issue**, once (``max_reissue``): state lines with no gap longer than the
               bound cover the step's whole window (from sending until its longest possible
               duration, the reply timeout, has passed) and show no motion (it answered
               ``error Not joystick``, or the command was lost), so sending it again cannot
               fly it twice; a second failure: **land**
``unknown``    the lines do not cover the window, so "did not move" cannot be concluded:
               while the window is not over and no gap has been seen, **hold** (wait for
               it to end, then judge again); once a gap lies in the window, **land**.
               Never a re-send
``partial``    **land**: it moved part of the step; the rest is not known to the 20 cm a
               move needs, so the route is not finished
``silent``     **land**: no fresh state (the drone stops answering); ``land`` is sent (the
               one command safe to repeat), and if nothing confirms it the drone is
               ``failed`` (a Tello lands by itself 15 s after its last command)
=============  ============================================================================

The window rule: "did not move" is concluded only from state lines that cover the whole
time the motion could have taken, from sending it until its longest possible duration
(``expected_s × timeout_factor + timeout_margin_s``) has passed, with no gap between
consecutive lines longer than :meth:`Tolerances.gap_bound_s
<uavplan.flight.assess.Tolerances.gap_bound_s>` (3 × the 0.1 s state period, in emulated
seconds, so 0.3 / ``time_scale`` wall seconds, never under 50 ms of wall time). Velocities
are never integrated across a gap. An error reply does not shorten the window: a re-issue
waits until it is over.

A reply that may belong to an earlier command does not count as a motion's success: an
``ok`` the client marks ``unconfirmed`` (it came while an earlier reply could still be in
flight) is judged like a timeout, by the state: ``done`` continues, ``moving`` and a
pending ``unknown`` hold, anything else lands; it is never re-sent.

Stopped from outside (:meth:`DroneExecutor.stop_from_outside`, the fleet's ``stop`` event):
a motion in flight (a move, turn or ``go``; not a take-off or a landing) is ended at once
with the SDK's ``stop`` (the drone hovers where it is), then the drone lands through the
abort path and ends ``aborted``. The step it had reached is in the result
(:attr:`DroneResult.reached_step`, :attr:`DroneResult.reached_command`,
:attr:`DroneResult.stopped`). A motion ended by ``stop`` (its reply ``forced stop``, or any
reply once a ``stop`` went to its drone while it flew, also from the notebook's Hold button)
is never counted as done nor sent again: the drone lands, ``aborted``.

Refusals that say the command itself is wrong (``out of range``, ``unknown command``) are
never re-issued: land. ``error Motor stop`` means it is on the floor: failed, nothing to
land. ``error Auto land``: it is landing by itself: wait for the floor. Commands that move
nothing (``command``, ``speed``) are simply sent again (up to ``control_attempts``).
``land`` may be sent again while the state shows the drone in the air (landing twice is
safe). ``takeoff`` is re-issued only when the state covering its window shows the drone
still on the floor.

Examples
--------
>>> [t.trigger for t in TRANSITIONS if t.source is DroneState.CHECKING][:3]
['state: step done (reply lost or late)', 'state: still moving', 'state: not flown, re-issue']
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any

from uavplan.errors import UavplanError
from uavplan.flight.assess import Assessment, Tolerances, Verdict, assess, longest_s, on_floor
from uavplan.flight.events import DroneEventWriter
from uavplan.mission.mission import Mission, MissionStep
from uavplan.sdk.replies import ReplyKind
from uavplan.tello.outcome import CommandOutcome, DroppedReply


class DroneState(StrEnum):
    """The states of Fig. 53, made explicit."""

    IDLE = "idle"
    SDK_MODE = "sdk_mode"
    EXECUTING = "executing"
    AIRBORNE = "airborne"
    CHECKING = "checking"
    HOLDING = "holding"
    LANDING = "landing"
    LANDED = "landed"
    ABORTED = "aborted"
    FAILED = "failed"

    @property
    def final(self) -> bool:
        return self in (DroneState.LANDED, DroneState.ABORTED, DroneState.FAILED)


@dataclass(frozen=True)
class Transition:
    """One edge of the machine: in ``source``, on ``trigger``, go to ``target``."""

    source: DroneState
    trigger: str
    target: DroneState


S = DroneState
SEND = "send step"
OK_GROUND = "ok (on the ground)"
OK_FLYING = "ok (flying)"
FAILED_REPLY = "error or timeout"
UNCONFIRMED = "ok, maybe an earlier command's"
SEND_LAND = "send land (last step)"
ABORT = "abort"
DONE = "state: step done (reply lost or late)"
HOLD = "state: still moving"
WAIT = "state: window not over, wait"
WINDOW_OVER = "state: window over"
GAP = "state: gap in the window, unknown: land"
REISSUE = "state: not flown, re-issue"
RESEND = "re-send (moves nothing)"
LAND_POLICY = "partial, unknown or re-issued: land"
SILENT = "state: silent: land"
GROUNDED = "on the floor, cannot go on"
STOPPED = "state: stopped"
HOLD_TIMEOUT = "still moving after the hold: land"
AUTO_LAND = "error Auto land"
ON_FLOOR_DONE = "on the floor, route flown"
ON_FLOOR_ABORTED = "on the floor (aborted)"
ON_FLOOR_FAILED = "on the floor (after an anomaly)"
NO_ANSWER = "no answer while landing"

#: Every move the executor can make (Fig. 53). The figure is drawn from this table.
TRANSITIONS: tuple[Transition, ...] = (
    Transition(S.IDLE, SEND, S.EXECUTING),
    Transition(S.IDLE, ABORT, S.ABORTED),
    Transition(S.EXECUTING, OK_GROUND, S.SDK_MODE),
    Transition(S.EXECUTING, OK_FLYING, S.AIRBORNE),
    Transition(S.EXECUTING, FAILED_REPLY, S.CHECKING),
    Transition(S.EXECUTING, UNCONFIRMED, S.CHECKING),
    Transition(S.SDK_MODE, SEND, S.EXECUTING),
    Transition(S.SDK_MODE, ABORT, S.ABORTED),
    Transition(S.AIRBORNE, SEND, S.EXECUTING),
    Transition(S.AIRBORNE, SEND_LAND, S.LANDING),
    Transition(S.AIRBORNE, ABORT, S.LANDING),
    Transition(S.CHECKING, DONE, S.AIRBORNE),
    Transition(S.CHECKING, HOLD, S.HOLDING),
    Transition(S.CHECKING, REISSUE, S.EXECUTING),
    Transition(S.CHECKING, WAIT, S.HOLDING),
    Transition(S.CHECKING, GAP, S.LANDING),
    Transition(S.CHECKING, RESEND, S.EXECUTING),
    Transition(S.CHECKING, LAND_POLICY, S.LANDING),
    Transition(S.CHECKING, SILENT, S.LANDING),
    Transition(S.CHECKING, AUTO_LAND, S.LANDING),
    Transition(S.CHECKING, GROUNDED, S.FAILED),
    Transition(S.CHECKING, ABORT, S.LANDING),
    Transition(S.HOLDING, STOPPED, S.CHECKING),
    Transition(S.HOLDING, WINDOW_OVER, S.CHECKING),
    Transition(S.HOLDING, HOLD_TIMEOUT, S.LANDING),
    Transition(S.HOLDING, ABORT, S.LANDING),
    Transition(S.LANDING, ON_FLOOR_DONE, S.LANDED),
    Transition(S.LANDING, ON_FLOOR_ABORTED, S.ABORTED),
    Transition(S.LANDING, ON_FLOOR_FAILED, S.FAILED),
    Transition(S.LANDING, NO_ANSWER, S.FAILED),
)

_TABLE = {(t.source, t.trigger): t.target for t in TRANSITIONS}


class TransitionError(UavplanError, RuntimeError):
    """The executor tried a move that is not in :data:`TRANSITIONS` (a bug)."""


class Abort(Exception):
    """Raised inside the executor when the fleet asks every drone to stop."""


@dataclass(frozen=True)
class RecoveryPolicy:
    """Numbers of the policy above.

    Attributes
    ----------
    timeout_factor, timeout_margin_s : float
        A step's reply is awaited ``expected × factor + margin`` emulated seconds (plus the
        client's wall-clock slack). Kept tight on purpose: after a lost reply the drone
        hovers without a command, and a Tello lands by itself after 15 s of that. The same
        time is the step's longest possible duration: its window (:meth:`window_s`).
    max_reissue : int
        Re-issues of a step the state proved not flown over its whole window (per step).
    control_attempts : int
        Attempts of a command that moves nothing (``command``, ``speed``).
    hold_margin_s : float
        How much longer than its expected time a moving step may take before landing [emulated s].
    state_wait_s : float
        How long to wait for a fresh state line before calling the drone silent [emulated s].
    stale_s : float
        A state line older than this is not fresh [emulated s].
    tolerances : Tolerances
    """

    timeout_factor: float = 1.25
    timeout_margin_s: float = 2.0
    max_reissue: int = 1
    control_attempts: int = 3
    hold_margin_s: float = 10.0
    state_wait_s: float = 2.0
    stale_s: float = 1.0
    tolerances: Tolerances = field(default_factory=Tolerances)

    def window_s(self, step: MissionStep) -> float:
        """The longest time ``step`` can take from sending it, its reply timeout [emulated s]."""
        return longest_s(step, self.timeout_factor, self.timeout_margin_s)


@dataclass(frozen=True)
class DroneResult:
    """What one drone did.

    Attributes
    ----------
    drone_id : int or str
    host : str
    state : DroneState
        Its final state.
    steps_done : int
        Mission steps carried out (their reply came, or the state showed them done).
    steps_total : int
    time_taken_s : float or None
        From sending the first command to the last reply [emulated s].
    predicted_s : float
        The mission's predicted time [s].
    reason : str or None
        Why it stopped early.
    reissued : tuple of int
        Steps that were re-issued after the state showed them not flown.
    recovered : tuple of int
        Steps judged done from the state (their reply was missing, an error, or an ``ok`` that may
        be an earlier command's).
    on_floor : bool or None
        Whether the state confirmed it on the floor at the end (``None``: not known).
    transitions : tuple of (t, source, trigger, target)
    stopped : bool
        Stopped from outside (the fleet's ``stop`` event, or a ``stop`` that ended a motion)
        before its mission ended; the drone then lands and ends ``aborted``.
    reached_step : int or None
        When stopped: the index of the step it was carrying out, or waiting to start.
    reached_command : str or None
        … and that step's command.
    """

    drone_id: Any
    host: str
    state: DroneState
    steps_done: int
    steps_total: int
    time_taken_s: float | None
    predicted_s: float
    reason: str | None = None
    reissued: tuple[int, ...] = ()
    recovered: tuple[int, ...] = ()
    on_floor: bool | None = None
    transitions: tuple = ()
    stopped: bool = False
    reached_step: int | None = None
    reached_command: str | None = None

    @property
    def ok(self) -> bool:
        return self.state is DroneState.LANDED


class DroneExecutor:
    """Flies one :class:`Mission` on one client, along :data:`TRANSITIONS`.

    Parameters
    ----------
    mission : Mission
    tello : uavplan.tello.Tello
        The client of *this* drone (matched by drone id by the caller).
    log : DroneEventWriter
        Where its events go.
    abort : threading.Event
        Set by the fleet to stop every drone (they land).
    policy : RecoveryPolicy
    before_step : callable, optional
        ``before_step(k)`` is called before step ``k`` (the fleet's barrier); it returns
        ``False`` to stop.
    clock : callable, optional
        Emulated seconds since the fleet started, for the transitions.
    """

    def __init__(self, mission: Mission, tello: Any, log: DroneEventWriter, abort: threading.Event, *,
                 policy: RecoveryPolicy | None = None, before_step: Callable[[int], bool] | None = None,
                 clock: Callable[[], float] | None = None) -> None:
        self.mission = mission
        self.tello = tello
        self.log = log
        self.abort = abort
        self.policy = policy or RecoveryPolicy()
        self.before_step = before_step
        self.clock = clock or log._clock
        self.time_scale = float(getattr(tello, "time_scale", 1.0))
        self.state = DroneState.IDLE
        self.steps_done = 0
        self.reason: str | None = None
        self.anomaly = False
        self.reissued: list[int] = []
        self.recovered: list[int] = []
        self.transitions: list[tuple] = []
        self.first_sent: float | None = None
        self.last_reply: float | None = None
        self.on_floor: bool | None = None
        self.error: BaseException | None = None
        #: the step being carried out, or waiting to start
        self.step: MissionStep | None = None
        #: (index, command) of the step reached when stopped from outside
        self.stopped_at: tuple[int, str] | None = None
        self._stop_sent = False  # a `stop` went to the drone during the current send
        self._unsubscribe = tello.subscribe(self._on_client_event) if hasattr(tello, "subscribe") else None

    # ------------------------------------------------------------ the machine
    def _go(self, trigger: str, step: int | None = None, **data: Any) -> None:
        target = _TABLE.get((self.state, trigger))
        if target is None:
            raise TransitionError(f"drone {self.mission.drone_id!r}: no transition from {self.state} on {trigger!r}")
        source, self.state = self.state, target
        self.transitions.append((self.clock(), str(source), trigger, str(target)))
        self.log.emit("transition", step, source=str(source), trigger=trigger, target=str(target), **data)

    def _on_client_event(self, event: object) -> None:
        if isinstance(event, DroppedReply):  # from the client's thread: never let a listener raise there
            self.log.emit("dropped", None, notify=False, reply=event.text, reason=event.reason,
                          late_for=event.late_for, in_flight=event.in_flight)
        elif isinstance(event, CommandOutcome) and event.command == "stop":
            self._stop_sent = True  # whoever sent it: the motion in flight (if any) is ended by it

    def stop_from_outside(self) -> None:
        """Stop this drone from another thread: remember the step reached and end a motion in flight.

        A move, turn or ``go`` in flight is ended with ``stop`` (the drone hovers); the
        caller then sets the abort event, and the drone lands by the abort path. Nothing
        is done once the machine is in a final state.
        """
        if self.state.final or self.stopped_at is not None:
            return
        step = self.step if self.step is not None else (self.mission.steps[0] if self.mission.steps else None)
        if step is not None:
            self.stopped_at = (step.index, step.command)
        if (self.state is S.EXECUTING and step is not None and step.is_motion
                and step.name not in ("takeoff", "land") and hasattr(self.tello, "stop")):
            self._stop_sent = True
            try:
                self.tello.stop()
            except Exception as exc:  # a closed or broken client: the abort path still lands what it can
                self.log.emit("anomaly", step.index, notify=False, message=f"stop failed: {type(exc).__name__}: {exc}")

    def _check_abort(self) -> None:
        if self.abort.is_set():
            raise Abort()

    # ------------------------------------------------------------ sending
    def _send(self, step: MissionStep) -> CommandOutcome:
        self.log.emit("sent", step.index, command=step.command, expected_s=round(step.expected_s, 3))
        timeout = self.policy.window_s(step) if step.is_motion else None
        self._stop_sent = False
        outcome = self.tello.send(step.command, timeout=timeout)
        if self.first_sent is None:
            self.first_sent = outcome.sent_at
        if outcome.replied_at is not None:
            self.last_reply = outcome.replied_at
        if outcome.timed_out:
            self.log.emit("timeout", step.index, command=step.command, timeout_s=outcome.timeout * self.time_scale)
        else:
            self.log.emit("reply", step.index, command=step.command, reply=outcome.reply.text,
                          status=outcome.status.value, duration_s=round(outcome.duration or 0.0, 4),
                          unconfirmed=bool(getattr(outcome, "unconfirmed", False)))
        return outcome

    def _states_since(self, sent_at: float) -> tuple[Any, list]:
        history = self.tello.state_history()
        before = None
        since = []
        for r in history:
            if r.monotonic < sent_at:
                before = r
            else:
                since.append(r)
        return before, since

    def _fresh(self) -> bool:
        return not self.tello.state_is_stale(self.policy.stale_s)

    def _sleep(self, emulated_s: float) -> None:
        time.sleep(max(emulated_s / self.time_scale, 0.005))

    def _assess(self, step: MissionStep, sent_at: float) -> Assessment:
        """Judge ``step`` from the state stream, after waiting for a line newer than now (at most
        ``state_wait_s``): a verdict needs the drone's state after its reply, not before."""
        asked = time.monotonic()
        receiver = getattr(self.tello, "receiver", None)
        if receiver is not None:
            receiver.wait_for_state(self.tello.host, timeout=self.policy.state_wait_s, after=asked)
        before, since = self._states_since(sent_at)
        fresh = bool(since) and since[-1].monotonic > asked and self._fresh()
        return assess(step, before, since, heading_deg=self.mission.heading_deg, time_scale=self.time_scale,
                      fresh=fresh, tol=self.policy.tolerances, sent_at=sent_at, window_s=self.policy.window_s(step),
                      now=time.monotonic())

    # ------------------------------------------------------------ one step
    def _run_step(self, step: MissionStep) -> bool:
        """Carry out one step; ``False`` when the mission cannot go on (the machine has landed or failed)."""
        if step.name == "land":
            self._go(SEND_LAND, step.index)
            return self._land(step, ON_FLOOR_DONE)
        attempts = 0
        while True:
            attempts += 1
            if self.state is not S.EXECUTING:  # (a re-issue or re-send comes here in `executing` already)
                self._go(SEND, step.index, command=step.command)
            outcome = self._send(step)
            if step.is_motion and step.name not in ("takeoff", "land") and (
                    self._stop_sent or (outcome.reply is not None and outcome.reply.kind is ReplyKind.FORCED_STOP)):
                return self._ended_by_stop(step, outcome)
            unconfirmed = outcome.ok and step.is_motion and bool(getattr(outcome, "unconfirmed", False))
            if outcome.ok and not unconfirmed:
                self._go(OK_FLYING if (self.tello.airborne or step.is_motion) else OK_GROUND, step.index)
                self.steps_done += 1
                if step.name == "command":
                    self._wait_first_state(step)
                return True
            if unconfirmed:
                self._go(UNCONFIRMED, step.index, reply=outcome.reply.text)
            else:
                self._go(FAILED_REPLY, step.index, reply=None if outcome.reply is None else outcome.reply.text)
            if not step.is_motion:
                if attempts < self.policy.control_attempts:
                    self._policy(step, "re-send", "a command that moves nothing is safe to send again")
                    self._go(RESEND, step.index)
                    continue
                return self._give_up(step, f"no valid reply to {step.command!r} after {attempts} attempts")
            decision = self._decide(step, outcome, attempts, unconfirmed)
            if decision == "continue":
                self.steps_done += 1
                self.recovered.append(step.index)
                return True
            if decision == "reissue":
                self.reissued.append(step.index)
                continue
            return False

    def _ended_by_stop(self, step: MissionStep, outcome: CommandOutcome) -> bool:
        """A ``stop`` ended the motion ``step``: it is neither done nor sent again; land (``aborted``)."""
        self._go(FAILED_REPLY, step.index, reply=None if outcome.reply is None else outcome.reply.text)
        if self.stopped_at is None:
            self.stopped_at = (step.index, step.command)
        self._policy(step, "land", f"a `stop` ended {step.command!r} where the drone was: the step is not done "
                                   "and is never sent again")
        self._go(ABORT, step.index)
        self._land(step, ON_FLOOR_ABORTED, reason=self._stopped_reason())
        return False

    def _stopped_reason(self) -> str:
        k, command = self.stopped_at
        return f"stopped from outside at step {k} ({command!r})"

    def _wait_first_state(self, step: MissionStep) -> None:
        receiver = getattr(self.tello, "receiver", None)
        if receiver is not None and receiver.wait_for_state(self.tello.host, timeout=2.0) is None:
            self.log.emit("anomaly", step.index, message="no state line yet after `command`")

    def _decide(self, step: MissionStep, outcome: CommandOutcome, attempts: int, unconfirmed: bool = False) -> str:
        """After an error reply, a timeout or an unconfirmed ``ok`` of a motion (state ``checking``):
        continue, reissue, or stop."""
        self.anomaly = True
        reply = outcome.reply
        kind = None if reply is None or unconfirmed else reply.kind
        what = "no reply" if reply is None else f"reply {reply.text!r}"
        if unconfirmed:
            what += " that may be an earlier command's"
        self.log.emit("anomaly", step.index, message=f"{what} to {step.command!r}", command=step.command)
        if kind in (ReplyKind.OUT_OF_RANGE, ReplyKind.UNKNOWN_COMMAND):
            self._policy(step, "land", f"the drone refuses {step.command!r} as invalid; it is never re-issued")
            self._go(LAND_POLICY, step.index)
            self._land(step, ON_FLOOR_FAILED, reason=f"{step.command!r} refused: {reply.text}")
            return "stop"
        if kind is ReplyKind.MOTOR_STOP:
            self._policy(step, "fail", "the drone says its motors are off: it is on the floor")
            self._go(GROUNDED, step.index)
            self.on_floor = True
            self.reason = f"{step.command!r}: {reply.text} (on the floor)"
            return "stop"
        if kind is ReplyKind.AUTO_LAND:
            self._policy(step, "land", "the drone is landing by itself")
            self._go(AUTO_LAND, step.index)
            self._land(step, ON_FLOOR_FAILED, reason=f"{step.command!r}: the drone landed by itself",
                       send=False)
            return "stop"
        a = self._assess(step, outcome.sent_at)
        window_end = self.clock() + (outcome.sent_at - time.monotonic()) * self.time_scale + self.policy.window_s(step)
        hold_until = max(self.clock() + step.expected_s, window_end) + self.policy.hold_margin_s
        while a.verdict is Verdict.MOVING or a.pending:
            moving = a.verdict is Verdict.MOVING
            self._policy(step, "hold" if moving else "wait", a.detail, verdict=a.verdict.value)
            self._go(HOLD if moving else WAIT, step.index)
            while True:
                self._sleep(0.2)
                if self.abort.is_set():
                    self._go(ABORT, step.index)
                    self._land(step, ON_FLOOR_ABORTED, reason="aborted while holding")
                    return "stop"
                a = self._assess(step, outcome.sent_at)
                if a.verdict is not Verdict.MOVING and not a.pending:
                    break
                if self.clock() > hold_until:
                    self._policy(step, "land", f"still moving {self.policy.hold_margin_s:g} s after it should "
                                               "have stopped", verdict=a.verdict.value)
                    self._go(HOLD_TIMEOUT, step.index)
                    self._land(step, ON_FLOOR_FAILED, reason=f"{step.command!r}: still moving after the hold")
                    return "stop"
            self._go(STOPPED if moving else WINDOW_OVER, step.index)
        data = {"verdict": a.verdict.value, "quantity": a.quantity, "observed": round(a.observed, 1),
                "expected": round(a.expected, 1), "gap_s": round(a.gap_s, 3)}
        if a.verdict is Verdict.DONE:
            self._policy(step, "continue", f"{a.detail}: the step was flown", **data)
            self._go(DONE, step.index)
            return "continue"
        if a.verdict is Verdict.UNKNOWN:
            self._policy(step, "land", f"{a.detail}; it is never sent again", **data)
            self._go(GAP, step.index)
            self._land(step, ON_FLOOR_FAILED, reason=f"{step.command!r}: not known whether it was flown "
                                                     f"(a {a.gap_s:.1f} s gap in the state)")
            return "stop"
        if a.verdict is Verdict.NOT_FLOWN and unconfirmed:
            self._policy(step, "land", f"{a.detail}: the state shows no motion, yet an ok came; an ok that may "
                                       "be an earlier command's never leads to a re-send", **data)
            self._go(LAND_POLICY, step.index)
            self._land(step, ON_FLOOR_FAILED, reason=f"{step.command!r}: an unconfirmed ok and no motion")
            return "stop"
        if a.verdict is Verdict.NOT_FLOWN:
            if attempts <= self.policy.max_reissue:
                self._policy(step, "re-issue", f"{a.detail}: state lines with no gap cover its whole window and "
                                               "show no motion, so sending it again cannot fly it twice", **data)
                self._go(REISSUE, step.index)
                return "reissue"
            if step.name == "takeoff":
                self._policy(step, "fail", f"{a.detail}: take-off refused again", **data)
                self._go(GROUNDED, step.index)
                self.on_floor = True
                self.reason = f"take-off refused ({'no reply' if reply is None else reply.text})"
                return "stop"
            self._policy(step, "land", f"{a.detail}: still not flown after {attempts - 1} re-issue(s)", **data)
            self._go(LAND_POLICY, step.index)
            self._land(step, ON_FLOOR_FAILED, reason=f"{step.command!r} not flown after re-issue")
            return "stop"
        if a.verdict is Verdict.SILENT:
            self._policy(step, "land", "the drone sends no state and no reply", **data)
            self._go(SILENT, step.index)
            self._land(step, ON_FLOOR_FAILED, reason="the drone stopped answering")
            return "stop"
        self._policy(step, "land", f"{a.detail}: moved only part of the step", **data)
        self._go(LAND_POLICY, step.index)
        self._land(step, ON_FLOOR_FAILED, reason=f"{step.command!r} flown only in part ({a.detail})")
        return "stop"

    def _policy(self, step: MissionStep, action: str, message: str, **data: Any) -> None:
        self.log.emit("policy", step.index, action=action, message=message, command=step.command, **data)

    def _give_up(self, step: MissionStep, reason: str) -> bool:
        self.anomaly = True
        self._policy(step, "fail", reason)
        self._go(GROUNDED, step.index)
        self.reason = reason
        self.on_floor = True
        return False

    # ------------------------------------------------------------ landing
    def _land(self, step: MissionStep | None, trigger: str, reason: str | None = None, send: bool = True) -> bool:
        """In ``landing``: land and confirm it with the state stream; end in the final state of ``trigger``."""
        index = None if step is None else step.index
        if reason is not None and self.reason is None:
            self.reason = reason
        outcome = None
        if send:
            self.log.emit("sent", index, command="land")
            outcome = self.tello.land_safely()
            if outcome.replied_at is not None:
                self.last_reply = outcome.replied_at
            self.log.emit("reply" if not outcome.timed_out else "timeout", index, command="land",
                          reply=None if outcome.reply is None else outcome.reply.text,
                          timeout_s=outcome.timeout * self.time_scale)
        down = self._confirm_floor(outcome)
        self.on_floor = down
        if down is False or (down is None and not (outcome is not None and outcome.ok)):
            self._go(NO_ANSWER, index)
            self.reason = self.reason or "no answer while landing"
            if down is None:
                self.log.emit("anomaly", index, message="landing not confirmed: no reply and no state "
                                                         "(a Tello lands by itself 15 s after its last command)")
            return False
        if trigger == ON_FLOOR_DONE:
            self.steps_done += 1
        self._go(trigger, index)
        return trigger == ON_FLOOR_DONE

    def _confirm_floor(self, outcome: CommandOutcome | None) -> bool | None:
        """``True`` if the state shows it on the floor, ``False`` if it shows it flying, ``None`` if unknown."""
        deadline = self.clock() + self.policy.state_wait_s + (0.0 if outcome is not None else 15.0)
        while True:
            last = self.tello.latest_state()
            if last is not None and self._fresh():
                if on_floor(last.state, self.policy.tolerances):
                    return True
                if outcome is not None and outcome.ok:
                    self._sleep(0.1)  # the ok comes as the motors stop: the next line shows the floor
                    if self.clock() > deadline:
                        return False
                    continue
            if self.clock() > deadline:
                if last is not None and self._fresh():
                    return False
                return None
            self._sleep(0.1)

    # ------------------------------------------------------------ the mission
    def run(self) -> DroneResult:
        """Fly the mission to its end (or to where the policy, an abort or an error stops it)."""
        steps = self.mission.steps
        try:
            for k, step in enumerate(steps):
                self.step = step
                self._check_abort()
                if self.before_step is not None and not self.before_step(k):
                    self._check_abort()
                    raise Abort()
                if not self._run_step(step):
                    break
        except Abort:
            self._abort("aborted")
        except BaseException as exc:  # an exception (a listener, a bug) or Ctrl-C: land what flies, then re-raise
            self.error = exc
            self._abort(f"aborted by {type(exc).__name__}: {exc}")
        finally:
            if self._unsubscribe is not None:
                self._unsubscribe()
        result = self.result()
        self.log.emit("result", None, notify=self.error is None, state=str(result.state),
                      steps_done=result.steps_done, steps_total=result.steps_total,
                      time_taken_s=result.time_taken_s, predicted_s=result.predicted_s, reason=result.reason,
                      reissued=list(result.reissued), recovered=list(result.recovered), on_floor=result.on_floor)
        return result

    def _abort(self, reason: str) -> None:
        if self.state.final:
            return
        if self.stopped_at is not None and self.error is None:
            reason = self._stopped_reason()
        self.reason = self.reason or reason
        quiet = self.error is not None
        if quiet:  # the listeners may be what failed: log the landing without calling them
            self.log._listeners = []
        if self.state in (S.IDLE, S.SDK_MODE):
            self._go(ABORT)
            self.on_floor = True
            return
        if self.state is S.EXECUTING:  # interrupted inside a send: judge it as unanswered
            self._go(FAILED_REPLY)
        if self.state is not S.LANDING:
            self._go(ABORT)
        try:
            self._land(None, ON_FLOOR_ABORTED)
        except Exception as exc:  # the client is gone (closed) or broken: say so, end in `failed`
            self.log.emit("anomaly", None, notify=False, message=f"landing failed: {type(exc).__name__}: {exc}")
            self.reason = f"{self.reason}; landing failed: {exc}"
        if self.state is S.LANDING:  # landing could not be confirmed
            self._go(NO_ANSWER)

    def result(self) -> DroneResult:
        taken = None
        if self.first_sent is not None and self.last_reply is not None:
            taken = round((self.last_reply - self.first_sent) * self.time_scale, 4)
        stopped = self.stopped_at is not None and self.state is S.ABORTED
        reason = self._stopped_reason() if stopped else self.reason
        k, command = self.stopped_at if stopped else (None, None)
        return DroneResult(self.mission.drone_id, getattr(self.tello, "host", ""), self.state, self.steps_done,
                           len(self.mission.steps), taken, self.mission.predicted_time_s, reason,
                           tuple(self.reissued), tuple(self.recovered), self.on_floor, tuple(self.transitions),
                           stopped, k, command)


def fly_one(mission: Mission, tello: Any, log: DroneEventWriter, **options: Any) -> DroneResult:
    """Fly one mission on one client (no fleet, nothing to abort it but an exception)."""
    return DroneExecutor(mission, tello, log, threading.Event(), **options).run()

