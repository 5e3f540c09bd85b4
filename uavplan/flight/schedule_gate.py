"""Flying timed plans: a fleet kept in step with its schedule, whatever each drone's real pace.

Beyond the thesis (Reibán 2021, section VIII flies all routes at once from ``t = 0``). A
time-aware plan (:func:`uavplan.fleet.plan_fleet`) is safe only if every drone is
where the schedule says *relative to the others*; real steps take longer or shorter than
their ticks (reply latency, the take-off's 5 s, a re-issued command). The run here keeps
the order of the schedule instead of its clock, with a gate before every schedule step
(the executor's ``before_step`` hook, through :func:`~uavplan.flight.fleet.fly_fleet`'s
``sync``):

1. **Logical time (a barrier per schedule time).** A step planned to start at ``s`` may
   start only when every other drone still flying has finished all its steps planned to
   end at or before ``s``. A drone that falls behind holds every drone whose next step
   comes later in the schedule: they wait (hover, kept alive by the client's keep-alive)
   instead of flying into the slot the late drone has not left yet.
2. **Claims (no two swept boxes too close).** Each drone holds a *claim*: the point where
   it rests, or, while it flies a step, the box that step sweeps (the pad column for
   take-off and landing). A step starts only when its box keeps the separation (Reibán
   2021, Table I: 0.5 m along x, or y, or z) from every other drone's claim; it is then
   claimed, and shrinks to the end point when the step is done. Claims are taken one at a
   time under a lock, so at every moment the claims are pairwise separated and so are the
   drones inside them. This also covers what a clock cannot: two drones the schedule flies
   in exact step one voxel apart (a drone following another) are started one after the
   other.

A drone that ends its mission early (failed, aborted) leaves the gate; its claim shrinks to
its footprint on the floor once its client reports it landed. If every drone still flying
waits and none may go (a cycle the schedule's order cannot break), the run stops: every
drone lands, and :attr:`TimedFleetResult.deadlock` says who waited for whom.

Examples
--------
>>> separated(((0, 0, 1), (0.5, 0, 1)), ((1.0, 0, 1), (1.0, 0, 1)), (0.5, 0.5, 0.5))
True
>>> separated(((0, 0, 1), (0.5, 0, 1)), ((0.5, 0, 1), (1.0, 0, 1)), (0.5, 0.5, 0.5))
False
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from uavplan.flight.events import Event
from uavplan.flight.executor import RecoveryPolicy
from uavplan.flight.fleet import FleetResult, fly_fleet
from uavplan.mission.scheduled import TimedMission, TimedStep

Box = tuple[tuple[float, float, float], tuple[float, float, float]]
_TOL = 1e-6  # metres and seconds


def separated(a: Box, b: Box, separation: tuple[float, float, float]) -> bool:
    """Whether boxes ``a`` and ``b`` (``(lo, hi)`` corners [m]) are at least ``separation`` apart along some axis."""
    return any(max(b[0][i] - a[1][i], a[0][i] - b[1][i]) >= separation[i] - _TOL for i in range(3))


@dataclass
class _Drone:
    mission: TimedMission
    claim: Box
    done: int = 0  # schedule steps finished
    flying: TimedStep | None = None  # the step in progress
    pending: TimedStep | None = None  # the step it waits to start
    active: bool = True
    waited_s: float = 0.0


class ScheduleGate:
    """The gate before every schedule step (see the module notes); ``wait``/``leave`` as fly_fleet's ``sync``.

    Parameters
    ----------
    missions : mapping drone id -> TimedMission
    separation : (sx, sy, sz)
        [m]
    abort : threading.Event
        The fleet's; set on a deadlock.
    clients : mapping drone id -> client, optional
        For ``airborne`` when a drone leaves early.
    """

    def __init__(self, missions: Mapping[Any, TimedMission], separation: tuple[float, float, float],
                 abort: threading.Event, clients: Mapping[Any, Any] | None = None) -> None:
        self._cv = threading.Condition()
        self.separation = tuple(float(s) for s in separation)
        self.abort = abort
        self.clients = clients or {}
        self.drones = {k: _Drone(m, (m.mission.start_m, m.mission.start_m)) for k, m in missions.items()}
        self.deadlock: str | None = None
        #: (drone, schedule step, waited [wall s]) of every step that had to wait for the others
        self.waits: list[tuple[Any, int, float]] = []

    # ------------------------------------------------------------ the two rules
    def _behind(self, k: Any, step: TimedStep) -> Any:
        """Another drone still flying with an unfinished step planned to end by ``step``'s start, or None."""
        for j, d in self.drones.items():
            if j == k or not d.active or d.done >= len(d.mission.steps):
                continue
            if d.mission.steps[d.done].end_s <= step.start_s + _TOL:
                return j
        return None

    def _blocking(self, k: Any, step: TimedStep) -> Any:
        """Another drone whose claim is too close to ``step``'s box, or None."""
        box = (step.lo_m, step.hi_m)
        for j, d in self.drones.items():
            if j != k and not separated(box, d.claim, self.separation):
                return j
        return None

    def _may_start(self, k: Any, step: TimedStep) -> bool:
        return self._behind(k, step) is None and self._blocking(k, step) is None

    def _finish(self, d: _Drone) -> None:
        if d.flying is not None:
            d.done = d.flying.index + 1
            d.claim = (d.flying.end_m, d.flying.end_m)
            d.flying = None
            self._cv.notify_all()

    def _stuck(self) -> bool:
        """Every drone still flying waits at the gate and none of them may go."""
        live = [(k, d) for k, d in self.drones.items() if d.active]
        return bool(live) and all(d.pending is not None and not self._may_start(k, d.pending) for k, d in live)

    def _describe_deadlock(self) -> str:
        parts = []
        for k, d in self.drones.items():
            if d.active and d.pending is not None:
                j = self._behind(k, d.pending)
                why = (f"drone {j!r} is behind" if j is not None
                       else f"drone {self._blocking(k, d.pending)!r} is too close")
                parts.append(f"drone {k!r} before schedule step {d.pending.index} ({why})")
        return "deadlock: " + "; ".join(parts)

    # ------------------------------------------------------------ the hooks
    def wait(self, k: Any, mission_step: int) -> bool:
        """Called before mission step ``mission_step`` of drone ``k``; ``False`` stops the drone."""
        with self._cv:
            d = self.drones[k]
            if d.flying is not None and mission_step > d.flying.last:
                self._finish(d)
            step = d.mission.step_at(mission_step)
            if step is None:
                return True
            d.pending = step
            t0 = time.monotonic()
            try:
                while not self.abort.is_set():
                    if self._may_start(k, step):
                        d.flying, d.claim = step, (step.lo_m, step.hi_m)
                        waited = time.monotonic() - t0
                        if waited > 0.01:
                            self.waits.append((k, step.index, round(waited, 3)))
                            d.waited_s += waited
                        self._cv.notify_all()
                        return True
                    if self._stuck():
                        self.deadlock = self._describe_deadlock()
                        self.abort.set()
                        self._cv.notify_all()
                        break
                    self._cv.wait(0.05)
                return False
            finally:
                d.pending = None

    def leave(self, k: Any) -> None:
        """Drone ``k``'s mission ended: it no longer holds the others back; its claim goes down to the floor."""
        with self._cv:
            d = self.drones[k]
            airborne = bool(getattr(self.clients.get(k), "airborne", False))
            if d.flying is not None and d.flying.kind == "land" and not airborne:
                self._finish(d)  # landed on its goal pad
            floor = d.mission.mission.start_m[2]
            lo, hi = d.claim
            d.claim = ((lo[0], lo[1], floor), (hi[0], hi[1], hi[2] if airborne else floor))
            d.active = False
            self._cv.notify_all()


@dataclass(frozen=True)
class TimedFleetResult:
    """A synchronised fleet run.

    Attributes
    ----------
    fleet : FleetResult
        Every drone's result (``fleet.all_landed``).
    deadlock : str or None
        Why the run stopped, if the gate found no drone that may go.
    waits : tuple of (drone id, schedule step, wall seconds)
        Steps that waited for the others (beyond the planned holds).
    """

    fleet: FleetResult
    deadlock: str | None = None
    waits: tuple = field(default=())

    @property
    def ok(self) -> bool:
        return self.deadlock is None and self.fleet.all_landed


def fly_timed(missions: Mapping[Any, TimedMission], clients: Mapping[Any, Any], *,
              separation: tuple[float, float, float] = (0.5, 0.5, 0.5), policy: RecoveryPolicy | None = None,
              abort_all: bool = False, log_dir: Any = None, on_event: Callable[[Event], object] | None = None,
              reraise: bool = True, stop: threading.Event | None = None) -> TimedFleetResult:
    """Fly timed missions (:func:`uavplan.mission.scheduled.timed_missions`), kept in step by a :class:`ScheduleGate`.

    Parameters
    ----------
    missions : mapping drone id -> TimedMission
    clients : mapping drone id -> uavplan.tello.Tello
        Matched by drone id (:func:`~uavplan.flight.fleet.emulated_fleet` gives them).
    separation : (sx, sy, sz)
        Least distance between two drones' claims along x, y and z [m]; the plan's limits'
        ``(separation_horizontal_m, separation_horizontal_m, separation_vertical_m)``.
    policy, abort_all, log_dir, on_event, reraise, stop
        As :func:`~uavplan.flight.fleet.fly_fleet` (``stop``: set it to land every drone at once;
        a drone waiting at the gate stops there, each result names the step it had reached).

    Returns
    -------
    TimedFleetResult
    """
    gates: list[ScheduleGate] = []

    def sync(_ids: list, abort: threading.Event) -> ScheduleGate:
        gates.append(ScheduleGate(missions, separation, abort, clients))
        return gates[-1]

    fleet = fly_fleet({k: m.mission for k, m in missions.items()}, clients, mode="barrier", abort_all=abort_all,
                      policy=policy, log_dir=log_dir, on_event=on_event, reraise=reraise, sync=sync,
                      stop=stop)
    gate = gates[0]
    return TimedFleetResult(fleet, gate.deadlock, tuple(gate.waits))


def separation_of(limits: Any) -> tuple[float, float, float]:
    """``(sx, sy, sz)`` [m] of :class:`~uavplan.constraints.FlightLimits`."""
    h = float(limits.separation_horizontal_m)
    return (h, h, float(limits.separation_vertical_m))


def true_tracks(emulator: Any, hosts: Mapping[Any, str], dt_s: float = 0.05) -> tuple[np.ndarray, dict]:
    """Every drone's true position on one time grid: ``(t, {drone id: (n, 3) array})`` [emulated s, m].

    Each drone's truth log (:meth:`uavplan.tello.Emulator.truth`) is interpolated linearly
    on a common grid every ``dt_s`` emulated seconds over the whole run (before its first
    row the drone stands where the log starts, after its last where it ends).
    """
    logs = {k: emulator.truth(h) for k, h in hosts.items()}
    start = min(float(tr["t"][0]) for tr in logs.values())
    end = max(float(tr["t"][-1]) for tr in logs.values())
    t = np.arange(start, end + dt_s, dt_s)
    return t, {k: np.column_stack([np.interp(t, tr["t"], tr[c]) for c in ("x", "y", "z")]) for k, tr in logs.items()}


def closest_approach(tracks: Mapping[Any, np.ndarray], separation: tuple[float, float, float]) -> tuple:
    """The worst pair of :func:`true_tracks`: ``(margin [m], drone a, drone b, sample)``.

    At each sample a pair's margin is the largest, over x, y and z, of the centre distance
    minus that axis's separation; a negative margin is a loss of separation.
    """
    ids = list(tracks)
    sep = np.asarray(separation, float)
    worst = (np.inf, None, None, None)
    for n, a in enumerate(ids):
        for b in ids[n + 1:]:
            margin = (np.abs(tracks[a] - tracks[b]) - sep).max(axis=1)
            i = int(np.argmin(margin))
            if margin[i] < worst[0]:
                worst = (float(margin[i]), a, b, i)
    return worst
