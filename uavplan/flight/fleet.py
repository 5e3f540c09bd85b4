"""Flying a fleet: every drone's mission at once (as the thesis did) or step by step with a barrier.

Reibán 2021, section VIII: the four drones started together, each with its own state
machine. :func:`fly_fleet` runs one :class:`~uavplan.flight.executor.DroneExecutor`
per drone in its own thread:

* missions and clients are both keyed by **drone id**, never matched by position, so a
  drone without a route (a planning failure) never shifts another drone's mission;
* ``mode="parallel"``: each drone flies at its own pace; ``mode="barrier"``: before step
  ``k`` every drone waits until all drones still flying have finished step ``k - 1``;
* a drone that fails lands (by its policy) and is reported; the others go on, unless
  ``abort_all=True``, which lands them all;
* ``stop`` (a :class:`threading.Event`, set from any thread: a notebook's Land button)
  stops the run from outside: a motion in flight is ended at once with the SDK's ``stop``
  (the drone hovers where it is), then every airborne drone lands through the abort path;
  each result says ``stopped``, with the step reached (``reached_step``, ``reached_command``)
  and the state ``aborted`` (never ``failed``);
* ``KeyboardInterrupt`` (Ctrl-C) or an exception (from an event listener, or any bug)
  lands every airborne drone (each first finishes the command it has in flight); a second
  Ctrl-C while they land sends ``emergency`` to the drones still in the air. The first
  exception is raised again once every drone is down (with ``reraise=True``), carrying the
  fleet's result as ``exc.fleet_result``.

Every event goes to the :class:`~uavplan.flight.events.EventLog` (one JSON-lines file
per drone when ``log_dir`` is given), written as it happens.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from uavplan.errors import InvalidInputError
from uavplan.flight.events import Event, EventLog
from uavplan.flight.executor import DroneExecutor, DroneResult, DroneState, RecoveryPolicy
from uavplan.mission.mission import Mission

MODES = ("parallel", "barrier")


class StepBarrier:
    """Lock-step: step ``k`` starts when every drone still flying has reached it.

    A drone that ends its mission (done, failed or aborted) leaves the barrier, so the
    others never wait for it.
    """

    def __init__(self, drones: list, abort: threading.Event) -> None:
        self._cv = threading.Condition()
        self._at = {d: -1 for d in drones}
        self._active = set(drones)
        self._abort = abort

    def wait(self, drone: Any, k: int) -> bool:
        """Block until all active drones reached step ``k``; ``False`` if the fleet aborts."""
        with self._cv:
            self._at[drone] = k
            self._cv.notify_all()
            while not self._abort.is_set():
                if all(self._at[d] >= k for d in self._active):
                    return True
                self._cv.wait(0.05)
            return False

    def leave(self, drone: Any) -> None:
        with self._cv:
            self._active.discard(drone)
            self._cv.notify_all()


@dataclass(frozen=True)
class FleetResult:
    """What every drone of a fleet run did, keyed by drone id.

    Attributes
    ----------
    results : dict
        drone id -> DroneResult.
    mode : str
    interrupted : bool
        A Ctrl-C stopped the run.
    error : BaseException or None
        The first exception of the run (a listener's, or Ctrl-C).
    log : EventLog
    """

    results: dict
    mode: str
    interrupted: bool = False
    error: BaseException | None = None
    log: EventLog | None = None

    def __getitem__(self, drone_id: Any) -> DroneResult:
        return self.results[drone_id]

    @property
    def all_landed(self) -> bool:
        """Every drone flew its whole route and landed."""
        return all(r.ok for r in self.results.values())

    def table(self) -> str:
        """The summary: state, commands done, time taken and predicted time per drone."""
        head = f"{'drone':<8} {'host':<16} {'state':<9} {'commands':>9} {'time [s]':>9} {'predicted [s]':>14}  note"
        lines = [head, "-" * len(head)]
        for k, r in self.results.items():
            taken = "-" if r.time_taken_s is None else f"{r.time_taken_s:.1f}"
            note = r.reason or ""
            if r.recovered:
                note += f" recovered steps {list(r.recovered)} from the state stream"
            if r.reissued:
                note += f" re-issued steps {list(r.reissued)}"
            lines.append(f"{k!s:<8} {r.host:<16} {r.state!s:<9} {f'{r.steps_done}/{r.steps_total}':>9} "
                         f"{taken:>9} {r.predicted_s:>14.1f}  {note.strip()}")
        return "\n".join(lines)


def match_by_id(missions: Mapping[Any, Mission], clients: Mapping[Any, Any]) -> None:
    """Check that missions and clients have the same drone ids (and that each mission is its key's)."""
    for k, m in missions.items():
        if m.drone_id != k:
            raise InvalidInputError(f"mission under id {k!r} is drone {m.drone_id!r}'s")
    missing = [k for k in missions if k not in clients]
    extra = [k for k in clients if k not in missions]
    if missing or extra:
        parts = []
        if missing:
            parts.append(f"no drone (host) for the mission(s) of {', '.join(map(repr, missing))}")
        if extra:
            parts.append(f"no mission for drone(s) {', '.join(map(repr, extra))}")
        raise InvalidInputError("; ".join(parts) + " (drones are matched to hosts by id)")


def fly_fleet(missions: Mapping[Any, Mission], clients: Mapping[Any, Any], *, mode: str = "parallel",
              abort_all: bool = False, policy: RecoveryPolicy | None = None, log_dir: str | Path | None = None,
              on_event: Callable[[Event], object] | None = None, reraise: bool = True,
              sync: Callable[[list, threading.Event], Any] | None = None,
              stop: threading.Event | None = None) -> FleetResult:
    """Fly every mission on its own drone's client, in parallel.

    Parameters
    ----------
    missions : mapping drone id -> Mission
    clients : mapping drone id -> uavplan.tello.Tello
        The client of each drone, under the same ids (never matched by position).
    mode : {"parallel", "barrier"}
    abort_all : bool
        Land every drone as soon as one fails.
    policy : RecoveryPolicy
        What to do after an error reply or a timeout (see :mod:`uavplan.flight.executor`).
    log_dir : str or Path, optional
        Folder of the per-drone event files (``drone-<id>.jsonl``).
    on_event : callable, optional
        Called with every :class:`Event` as it happens, in the drone's thread. If it
        raises, the whole fleet lands and the exception is raised again at the end.
    reraise : bool
        Raise the first exception (or ``KeyboardInterrupt``) again once every drone is
        down; otherwise it is only in the result's ``error``.
    sync : callable, optional
        ``sync(drone_ids, abort)`` returns an object with ``wait(drone_id, k) -> bool``
        (called before step ``k``; ``False`` stops the drone) and ``leave(drone_id)``
        (called when its mission ends), used instead of the mode's barrier (the
        synchronised run of timed plans, :mod:`uavplan.flight.schedule_gate`).
    stop : threading.Event, optional
        Set it (from another thread) to stop the flight: motions in flight are ended with
        ``stop``, every drone lands and ends ``aborted`` with ``DroneResult.stopped`` and the
        step it had reached. Already set at the start: no drone takes off.

    Returns
    -------
    FleetResult
    """
    if mode not in MODES:
        raise InvalidInputError(f"unknown fleet mode {mode!r}; choose one of {', '.join(MODES)}")
    match_by_id(missions, clients)
    scales = {float(getattr(c, "time_scale", 1.0)) for c in clients.values()}
    if len(scales) > 1:
        raise InvalidInputError(f"the clients have different time scales {sorted(scales)}")
    scale = scales.pop() if scales else 1.0
    t0 = time.monotonic()
    log = EventLog(log_dir, clock=lambda: (time.monotonic() - t0) * scale)
    if on_event is not None:
        log.listeners.append(on_event)
    abort = threading.Event()
    start = threading.Event()
    ids = list(missions)
    if sync is not None:
        barrier = sync(ids, abort)
    else:
        barrier = StepBarrier(ids, abort) if mode == "barrier" else None
    results: dict = {}
    errors: list[BaseException] = []
    executors = {}
    for k in ids:
        before = (lambda step, _k=k: barrier.wait(_k, step)) if barrier is not None else None
        executors[k] = DroneExecutor(missions[k], clients[k], log.writer(k), abort, policy=policy,
                                     before_step=before, clock=log.clock)

    finished = {k: threading.Event() for k in ids}

    def fly(k: Any) -> None:
        try:
            start.wait()
            ex = executors[k]
            try:
                results[k] = ex.run()
            finally:
                if barrier is not None:
                    barrier.leave(k)
            if ex.error is not None:
                errors.append(ex.error)
                abort.set()
            elif abort_all and results[k].state is DroneState.FAILED:
                abort.set()
        finally:
            finished[k].set()

    threads = [threading.Thread(target=fly, args=(k,), name=f"uavplan-mission-{k}", daemon=True) for k in ids]
    watcher = None
    if stop is not None:
        watcher = threading.Thread(target=_watch_stop, args=(stop, executors, abort, finished),
                                   name="uavplan-fleet-stop", daemon=True)
        threads.append(watcher)
    for t in threads:
        t.start()
    if stop is not None and stop.is_set():  # stopped before the start: nothing takes off
        for ex in executors.values():
            ex.stop_from_outside()
        abort.set()
    interrupted = False
    try:
        start.set()
        try:
            _wait_all(finished.values())
        except KeyboardInterrupt as exc:
            interrupted = True
            errors.insert(0, exc)
            abort.set()
            try:
                _wait_all(finished.values())
            except KeyboardInterrupt:  # a second Ctrl-C: stop the motors of whatever still flies
                for c in clients.values():
                    if getattr(c, "airborne", False) and not getattr(c, "closed", False):
                        c.emergency()
                _wait_all(finished.values(), limit=5.0)
    finally:
        if watcher is not None:
            watcher.join(1.0)
        if all(f.is_set() for f in finished.values()):
            log.close()
    for k in ids:  # a thread that did not come back (second Ctrl-C): report where its machine stood
        if k not in results:
            results[k] = executors[k].result()
    result = FleetResult({k: results[k] for k in ids}, mode, interrupted, errors[0] if errors else None, log)
    if reraise and errors:
        exc = errors[0]
        exc.fleet_result = result
        raise exc
    return result


def _watch_stop(stop: threading.Event, executors: dict, abort: threading.Event, finished: dict) -> None:
    """Until every drone is done: once ``stop`` is set, stop each drone's executor, then abort the fleet."""
    while not all(f.is_set() for f in finished.values()):
        if stop.wait(0.02):
            for ex in executors.values():
                ex.stop_from_outside()
            abort.set()
            return


def _wait_all(events, limit: float | None = None) -> None:
    """Wait for every drone's thread to say it is done, in short slices so that Ctrl-C is seen at once.

    (Not ``Thread.join``: a ``KeyboardInterrupt`` inside ``join`` can leave ``is_alive()`` false
    for a thread that still runs, and the fleet would be reported before its drones are down.)
    """
    end = None if limit is None else time.monotonic() + limit
    for event in events:
        while not event.wait(0.05):
            if end is not None and time.monotonic() > end:
                return


# ----------------------------------------------------------------- the emulator
def emulator_hosts(ids: list, base_last_octet: int = 10) -> dict:
    """Loopback addresses for drone ids: integer id ``n`` -> ``127.0.0.(10 + n)`` (the thesis's
    ``192.168.100.1n``, Table II), other ids the next free addresses after them.

    >>> emulator_hosts([1, 2, 4]), emulator_hosts(["a", 1])
    ({1: '127.0.0.11', 2: '127.0.0.12', 4: '127.0.0.14'}, {'a': '127.0.0.12', 1: '127.0.0.11'})
    """
    out: dict = {}
    used = set()
    for k in ids:
        if isinstance(k, int) and not isinstance(k, bool) and 1 <= k <= 254 - base_last_octet:
            out[k] = base_last_octet + k
            used.add(out[k])
    nxt = base_last_octet + 1
    for k in ids:
        if k not in out:
            while nxt in used:
                nxt += 1
            out[k] = nxt
            used.add(nxt)
    return {k: f"127.0.0.{out[k]}" for k in ids}


@contextmanager
def emulated_fleet(missions: Mapping[Any, Mission], *, time_scale: float = 20.0, seed: int | None = 0,
                   drift: Any = None, faults: Any = None, **options: Any) -> Iterator[tuple[Any, dict]]:
    """An emulator with one drone per mission, each on its start pad, and a client per drone id.

    Yields ``(emulator, clients)`` with ``clients[drone_id]`` the drone's
    :class:`~uavplan.tello.Tello`; the drone of id ``n`` is at ``127.0.0.(10 + n)``
    (:func:`emulator_hosts`). Free ports throughout, loopback only. ``options`` go to
    :func:`uavplan.tello.emulated_swarm`.
    """
    from uavplan.tello.session import emulated_swarm

    ids = list(missions)
    hosts = emulator_hosts(ids)
    starts = [(*missions[k].start_m[:2], missions[k].start_m[2], missions[k].heading_deg) for k in ids]
    with emulated_swarm(len(ids), hosts=[hosts[k] for k in ids], starts=starts, time_scale=time_scale, seed=seed,
                        drift=drift, faults=faults, **options) as (emu, swarm):
        yield emu, {k: swarm[hosts[k]] for k in ids}
