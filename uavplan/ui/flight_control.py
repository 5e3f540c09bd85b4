"""What the flight panel does, without widgets: connect, check, take off, land, fly, record.

Reibán 2021, section VIII, Fig. 55: command and supervision of the fleet. A
:class:`FlightControl` holds one connection to a fleet (the UDP emulator on loopback, or
real drones at their addresses), a :class:`~uavplan.telemetry.recorder.FlightRecorder`
on its state receiver (every state line on disk as it arrives), and a small state
machine (:class:`PanelState`) that says which actions make sense now
(:data:`ALLOWED`); an action asked for in the wrong state is refused with a message, so
the buttons of :class:`~uavplan.ui.FlightPanel` and a script calling these methods obey
the same rules.

The methods block until the drones have answered; the panel runs them in a worker
thread so that the kernel stays free (the emergency button must work while a command is
under way). :meth:`FlightControl.emergency` never waits: it sends ``emergency`` to every
drone at once, even in the middle of another command. :meth:`FlightControl.hold` does not
wait for another command either: it sends the SDK's ``stop`` (hover where you are) to every
connected drone; during a flight of the plan it also stops the flight (the hovering drones
then land, as after Land).

Examples
--------
>>> control = FlightControl()
>>> control.state, sorted(control.allowed_actions())
(<PanelState.DISCONNECTED: 'disconnected'>, ['connect', 'emergency'])
>>> control.takeoff()
Traceback (most recent call last):
...
uavplan.errors.InvalidInputError: take-off is not possible now (disconnected): connect first
"""

from __future__ import annotations

import contextlib
import tempfile
import threading
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path
from typing import Any

from uavplan.errors import InvalidInputError
from uavplan.tello.addresses import STATE_PORT


class PanelState(StrEnum):
    """The fleet as the panel sees it."""

    DISCONNECTED = "disconnected"
    CONNECTING = "connecting"
    ON_GROUND = "on_ground"  # connected, every drone on the floor
    TAKING_OFF = "taking_off"
    AIRBORNE = "airborne"  # hovering under manual control
    FLYING = "flying"  # flying the plan
    LANDING = "landing"
    STOPPED = "stopped"  # after an emergency: motors off


S = PanelState
#: the actions that make sense in each state; ``emergency`` always does, ``save`` whenever
#: something was recorded, ``takeoff`` and ``fly`` only after a passed preflight, and ``fly``
#: only once per connection (then the drones are on their goal pads)
ALLOWED: dict[PanelState, frozenset[str]] = {
    S.DISCONNECTED: frozenset({"connect"}),
    S.CONNECTING: frozenset(),
    S.ON_GROUND: frozenset({"disconnect", "preflight", "takeoff", "fly"}),
    S.TAKING_OFF: frozenset(),
    S.AIRBORNE: frozenset({"land", "rc"}),
    S.FLYING: frozenset({"land"}),
    S.LANDING: frozenset(),
    S.STOPPED: frozenset({"disconnect", "preflight"}),
}
HINTS = {
    "connect": "disconnect first",
    "disconnect": "land first",
    "preflight": "only on the ground",
    "takeoff": "connect first",
    "land": "nothing is flying",
    "fly": "only on the ground, after a passed preflight",
    "rc": "take off first",
    "save": "nothing recorded yet",
}
LABELS = {"takeoff": "take-off", "rc": "manual control", "fly": "flying the plan"}


class StopFlight(Exception):
    """The panel stopped a flight of the plan (Land or Hold during it); kept as the reason of the stop."""


@dataclass(frozen=True)
class PreflightCheck:
    """One drone's checks before flight.

    Attributes
    ----------
    drone_id : int or str
    host : str
    battery_percent : int or None
        The answer to ``battery?`` [%] (None: no answer).
    sdk_version : int or None
        The answer to ``sdk?`` (20 for SDK 2.0; None: no answer).
    state_lines : int
        State lines received from it so far.
    state_fresh : bool
        Its state is arriving now (the last line is recent).
    problems : tuple of str
        What is wrong (empty: ready to fly).
    """

    drone_id: Any
    host: str
    battery_percent: int | None
    sdk_version: int | None
    state_lines: int
    state_fresh: bool
    problems: tuple[str, ...] = ()

    @property
    def ok(self) -> bool:
        return not self.problems


@dataclass(frozen=True)
class Reading:
    """The latest state of one drone, for the panel's labels.

    Attributes
    ----------
    height_cm : int or None
        Height above the floor (``tof`` when valid, else ``h``) [cm]; None before any state.
    battery_percent : int or None
    age_s : float
        Time since its last state line [drone s] (inf before any).
    """

    drone_id: Any
    host: str
    height_cm: int | None
    battery_percent: int | None
    age_s: float


class FlightControl:
    """Connect to a fleet, check it, fly it and record it (see the module notes).

    Parameters
    ----------
    log_dir : path, optional
        Where each connection's flight folder goes (default: a new temporary folder).
    min_battery : int
        Preflight: the least battery to take off with [%].
    min_sdk : int
        Preflight: the least SDK version (20 = SDK 2.0).
    """

    def __init__(self, log_dir: str | Path | None = None, *, min_battery: int = 20, min_sdk: int = 20) -> None:
        self.log_dir = Path(log_dir) if log_dir is not None else None
        self.min_battery, self.min_sdk = int(min_battery), int(min_sdk)
        self.state = PanelState.DISCONNECTED
        self.mode: str | None = None
        self.hosts: dict = {}
        self.starts: dict = {}
        self.clients: dict = {}
        self.swarm: Any = None
        self.emulator: Any = None
        self.recorder: Any = None
        self.flight_folder: Path | None = None
        self.time_scale = 1.0
        self.preflight_results: dict = {}
        self.fleet_result: Any = None
        self.flown = False
        self.message = ""
        self.events: list = []
        self._stack = contextlib.ExitStack()
        self._lock = threading.RLock()
        self._stop_flight = threading.Event()
        self._listeners: list[Callable[[FlightControl], None]] = []
        self._connections = 0

    # -- state ------------------------------------------------------------------------------------
    def on_change(self, listener: Callable[[FlightControl], None]) -> None:
        """Call ``listener(control)`` after every change of state or message (from any thread)."""
        self._listeners.append(listener)

    def _set(self, state: PanelState | None = None, message: str | None = None) -> None:
        with self._lock:
            if state is not None:
                self.state = state
            if message is not None:
                self.message = message
        for listener in list(self._listeners):
            listener(self)

    def allowed_actions(self) -> set[str]:
        """The actions that make sense now (``emergency`` is always one)."""
        allowed = set(ALLOWED[self.state]) | {"emergency"}
        if self.flight_folder is not None:
            allowed.add("save")
        if "fly" in allowed and (self.flown or not self.preflight_passed):
            allowed.discard("fly")
        if "takeoff" in allowed and not self.preflight_passed:
            allowed.discard("takeoff")
        return allowed

    def why_not(self, action: str) -> str:
        """Why ``action`` is refused now (empty when it is allowed)."""
        if action in self.allowed_actions():
            return ""
        if action in ("fly", "takeoff") and self.state is S.ON_GROUND:
            if action == "fly" and self.flown:
                return "the plan was flown: the drones are on their goal pads; reconnect to fly it again"
            return "the preflight check has not passed"
        return HINTS.get(action, "")

    def _require(self, action: str) -> None:
        reason = self.why_not(action)
        if reason:
            raise InvalidInputError(f"{LABELS.get(action, action)} is not possible now ({self.state}): {reason}")

    @property
    def preflight_passed(self) -> bool:
        return bool(self.preflight_results) and all(c.ok for c in self.preflight_results.values())

    @property
    def connected(self) -> bool:
        return self.swarm is not None

    # -- connecting ---------------------------------------------------------------------------------
    def connect_emulator(self, hosts: Mapping[Any, str], starts: Mapping[Any, Sequence[float]] | None = None, *,
                         time_scale: float = 10.0, seed: int | None = 0, drift: Any = None,
                         faults: Any = None, battery: float | Sequence[float] = 100.0) -> dict:
        """Start emulated drones on loopback (one per id, on its pad) and connect to them.

        Parameters
        ----------
        hosts : mapping drone id -> loopback address (``127.0.0.11`` ...)
        starts : mapping drone id -> (x, y, z[, yaw]), optional
            Where each drone sits [m, degrees]; default the room's origin.
        time_scale : float
            Emulated seconds per wall second.

        Returns
        -------
        dict
            drone id -> :class:`PreflightCheck` (the preflight runs right after connecting).
        """
        from uavplan.tello.session import emulated_swarm

        self._require("connect")
        ids = list(hosts)
        starts = {k: _start(starts.get(k) if starts else None) for k in ids}
        self._set(S.CONNECTING, f"starting {len(ids)} emulated drones ...")
        try:
            emu, swarm = self._stack.enter_context(emulated_swarm(
                len(ids), hosts=[hosts[k] for k in ids], starts=[starts[k] for k in ids], time_scale=time_scale,
                seed=seed, drift=drift, faults=faults, battery=battery))
            self.emulator = emu
            return self._connected("emulator", swarm, dict(hosts), starts, time_scale, emu.clock.start)
        except BaseException as exc:
            self._reset(f"could not connect: {exc}")
            raise

    def connect_hosts(self, hosts: Mapping[Any, str | tuple[str, int]],
                      starts: Mapping[Any, Sequence[float]] | None = None, *, allow_network: bool = True,
                      state_port: int = STATE_PORT, time_scale: float = 1.0) -> dict:
        """Connect to drones at their addresses (real Tello EDUs on a router, or ``uavplan emulate``).

        Parameters
        ----------
        hosts : mapping drone id -> IP, or (IP, command port)
            Real drones listen on port 8889.
        allow_network : bool
            Real drones are outside 127.0.0.0/8 (``UAVPLAN_LOOPBACK_ONLY=1`` still forbids them).
        state_port : int
            Where the drones send their state (8890).
        time_scale : float
            1 for real drones; the time scale of a ``uavplan emulate`` running elsewhere.
        """
        from uavplan.tello.swarm import Swarm

        self._require("connect")
        ids = list(hosts)
        starts = {k: _start(starts.get(k) if starts else None) for k in ids}
        self._set(S.CONNECTING, f"connecting to {', '.join(_ip(hosts[k]) for k in ids)} ...")
        try:
            swarm = self._stack.enter_context(Swarm([hosts[k] for k in ids], allow_network=allow_network,
                                                    state_port=state_port, time_scale=time_scale))
            return self._connected("hosts", swarm, {k: _ip(h) for k, h in hosts.items()}, starts, time_scale, None)
        except BaseException as exc:
            self._reset(f"could not connect: {exc}")
            raise

    def _connected(self, mode: str, swarm: Any, hosts: dict, starts: dict, time_scale: float,
                   start_monotonic: float | None) -> dict:
        from uavplan.telemetry.recorder import FlightRecorder

        self.mode, self.swarm, self.hosts, self.starts = mode, swarm, hosts, starts
        self.time_scale = float(time_scale)
        self.clients = {k: swarm[h] for k, h in hosts.items()}
        self._connections += 1
        base = self.log_dir or Path(tempfile.mkdtemp(prefix="uavplan-flights-"))
        self.log_dir = base
        folder = base / f"flight-{time.strftime('%Y%m%d-%H%M%S')}-{self._connections}"
        self.recorder = FlightRecorder(folder, {h: k for k, h in hosts.items()}, time_scale=self.time_scale,
                                       starts=starts, start_monotonic=start_monotonic,
                                       metadata={"panel": {"mode": mode}})
        self.flight_folder = folder
        self.recorder.attach(swarm.receiver)
        outcomes = swarm.connect()
        failed = [h for h, o in outcomes.items() if not getattr(o, "ok", False)]
        self.flown = False
        if failed:
            self._set(S.ON_GROUND, f"connected, but no answer to 'command' from {', '.join(failed)}")
        else:
            self._set(S.ON_GROUND, f"connected to {len(hosts)} drones ({mode})")
        return self.preflight()

    def disconnect(self) -> None:
        """Land what flies, stop recording, close every socket (and the emulator)."""
        self._require("disconnect")
        self._reset(f"disconnected; the log is in {self.flight_folder}")

    def _reset(self, message: str) -> None:
        try:
            if self.recorder is not None:
                self.recorder.close()
        finally:
            try:
                self._stack.close()
            finally:
                self._stack = contextlib.ExitStack()
                self.swarm, self.emulator, self.clients, self.recorder = None, None, {}, None
                self.preflight_results = {}
                self._set(S.DISCONNECTED, message)

    # -- checks -------------------------------------------------------------------------------------
    def preflight(self) -> dict:
        """Ask every drone for its battery and SDK version and check that its state arrives."""
        self._require("preflight")
        results = {}
        receiver = self.swarm.receiver
        for k, t in self.clients.items():
            problems = []
            battery = _ask(t.battery)
            sdk = _ask(t.sdk_version)
            if battery is None:
                problems.append("no answer to battery?")
            elif battery < self.min_battery:
                problems.append(f"battery {battery} % is below {self.min_battery} %")
            if sdk is None:
                problems.append("no answer to sdk?")
            elif sdk < self.min_sdk:
                problems.append(f"SDK {sdk} is older than {self.min_sdk}")
            if receiver.wait_for_state(t.host, timeout=1.0) is None:
                problems.append("no state arriving on port 8890")
            lines = receiver.count(t.host)
            fresh = not receiver.is_stale(t.host)
            if lines and not fresh:
                problems.append("its state has stopped arriving")
            results[k] = PreflightCheck(k, t.host, battery, sdk, lines, fresh, tuple(problems))
        self.preflight_results = results
        bad = [k for k, c in results.items() if not c.ok]
        if self.state is S.STOPPED and not bad:
            self.state = S.ON_GROUND
        self._set(message="preflight passed for every drone" if not bad else
                  f"preflight failed for drone(s) {', '.join(map(str, bad))}")
        return results

    # -- flying by hand ---------------------------------------------------------------------------------
    def takeoff(self) -> dict:
        """Every drone takes off (to about 0.8 m) and hovers."""
        self._require("takeoff")
        self._set(S.TAKING_OFF, "taking off ...")
        try:
            outcomes = self.swarm.takeoff()
        finally:
            airborne = any(t.airborne for t in self.clients.values())
            if self.state is S.TAKING_OFF:
                self._set(S.AIRBORNE if airborne else S.ON_GROUND)
        bad = [h for h, o in outcomes.items() if not o.ok]
        self._set(message="airborne" if not bad else f"take-off failed on {', '.join(bad)}")
        return outcomes

    def land(self) -> dict:
        """Land every drone (during a flight of the plan: stop it and land them all)."""
        self._require("land")
        if self.state is S.FLYING:
            self._stop_flight.set()
            self._set(message="stopping the flight: every drone lands ...")
            return {}
        self._set(S.LANDING, "landing ...")
        try:
            outcomes = self.swarm.land()
        finally:
            if self.state is S.LANDING:
                airborne = any(t.airborne for t in self.clients.values())
                self._set(S.AIRBORNE if airborne else S.ON_GROUND, "landed" if not airborne else "still airborne")
        return outcomes

    def rc(self, drone_id: Any, a: int, b: int, c: int, d: int) -> None:
        """Joystick for one drone: left/right, forward/back, up/down, yaw, each -100..100 (not answered)."""
        self._require("rc")
        if drone_id not in self.clients:
            raise InvalidInputError(f"no drone {drone_id!r} in the fleet ({', '.join(map(str, self.clients))})")
        self.clients[drone_id].rc(int(a), int(b), int(c), int(d))

    def hold(self) -> dict:
        """Every connected drone hovers where it is at once (the SDK's ``stop``); drone id -> outcome.

        Never waits for a command in flight: a motion under way is ended where the drone is
        (answered ``forced stop``). During a flight of the plan the flight is stopped too: a
        route cut short cannot go on, so the drones land (as with Land). Manual flight goes on
        from the hover; a take-off or a landing under way is not cut short.
        """
        if self.swarm is None:
            self._set(message="hold: nothing is connected")
            return {}
        flying = self.state is S.FLYING
        if flying:
            self._stop_flight.set()
        outcomes = {}
        for k, t in self.clients.items():
            try:
                outcomes[k] = t.stop()
            except Exception as exc:  # a closed or broken client: the others still hold
                outcomes[k] = exc
        bad = [str(k) for k, o in outcomes.items()
               if isinstance(o, Exception) or not (o.ok or o.status.value == "sent")]
        text = "hold: every drone hovers" if not bad else f"hold: no answer to stop from drone(s) {', '.join(bad)}"
        if flying:
            text += "; stopping the flight: every drone lands ..."
        self._set(message=text)
        return outcomes

    def emergency(self) -> None:
        """Stop every motor at once (never waits; the drones fall)."""
        if self.swarm is None:
            self._set(message="emergency: nothing is connected")
            return
        self._stop_flight.set()
        self.swarm.emergency()
        self._set(S.STOPPED, "EMERGENCY: motors stopped on every drone")

    # -- flying the plan ------------------------------------------------------------------------------
    def missions(self, report: Any, style: str = "thesis") -> dict:
        """drone id -> Mission for every planned drone of ``report`` that is connected."""
        from uavplan.mission import missions_for

        return missions_for(report, style, time_scale=self.time_scale if self.mode == "emulator" else 1.0,
                            drones=list(self.clients))

    def fly(self, report: Any, style: str = "thesis", mode: str = "parallel",
            on_event: Callable[[Any], None] | None = None) -> Any:
        """Fly every planned drone's route (blocks until they have landed); the FleetResult."""
        from uavplan.flight.fleet import fly_fleet

        self._require("fly")
        missions = self.missions(report, style)
        if not missions:
            raise InvalidInputError("no connected drone has a route in this plan")
        self._stop_flight.clear()
        self.events = []
        self._set(S.FLYING, f"flying {len(missions)} drone(s), {style} style ...")

        def listen(event: Any) -> None:
            self.events.append(event)
            if on_event is not None:
                on_event(event)

        try:
            result = fly_fleet(missions, {k: self.clients[k] for k in missions}, mode=mode, on_event=listen,
                               reraise=False, log_dir=self.flight_folder / "events", stop=self._stop_flight)
        except BaseException:
            self._set(S.STOPPED if self.state is S.STOPPED else S.ON_GROUND, "the flight ended with an error")
            raise
        self.fleet_result = result
        self.flown = True
        landed = [k for k, r in result.results.items() if r.ok]
        if self.state is S.STOPPED:
            text = "flight stopped by the emergency button"
        elif self._stop_flight.is_set():
            reached = ", ".join(f"drone {k} at step {r.reached_step} ({r.reached_command})"
                                for k, r in result.results.items() if r.stopped)
            text = "flight stopped from the panel: every drone landed" + (f" ({reached})" if reached else "")
        else:
            text = f"{len(landed)} of {len(missions)} drones flew their route and landed"
        airborne = any(t.airborne for t in self.clients.values())
        next_state = S.STOPPED if self.state is S.STOPPED else (S.AIRBORNE if airborne else S.ON_GROUND)
        self._set(next_state, text)
        return result

    # -- what the drones say ------------------------------------------------------------------------
    def readings(self) -> dict:
        """drone id -> :class:`Reading` from the latest state line."""
        from uavplan.telemetry.odometry import height_cm

        out = {}
        if self.swarm is None:
            return out
        receiver = self.swarm.receiver
        for k, host in self.hosts.items():
            last = receiver.latest(host)
            if last is None or last.state is None:
                out[k] = Reading(k, host, None, None, float("inf"))
            else:
                s = last.state
                out[k] = Reading(k, host, height_cm(s.tof, s.h), int(s.bat), receiver.age(host))
        return out

    def save_log(self, path: str | Path, fmt: str | None = None) -> Path:
        """Write the recorded state lines as CSV or XLSX (by ``fmt``, or the file's suffix).

        While recording, the recorder first writes out every line received so far.
        """
        import shutil

        self._require("save")
        path = Path(path)
        fmt = (fmt or path.suffix.lstrip(".") or "csv").lower()
        if fmt not in ("csv", "xlsx"):
            raise InvalidInputError(f"save the log as csv or xlsx, not {fmt!r}")
        path.parent.mkdir(parents=True, exist_ok=True)
        if self.recorder is not None:  # recording: the recorder flushes and writes beside its CSV
            written = self.recorder.export(xlsx=fmt == "xlsx", parquet=False)
            shutil.copyfile(written[fmt], path)
        elif fmt == "csv":
            shutil.copyfile(self.flight_folder / "state.csv", path)
        else:
            from uavplan.telemetry.export import read_flight, write_xlsx

            write_xlsx(read_flight(self.flight_folder), path)
        self._set(message=f"saved the log as {path}")
        return path

    def close(self) -> None:
        """Land and disconnect, whatever the state (for the end of a notebook)."""
        if self.swarm is not None:
            self._reset(f"closed; the log is in {self.flight_folder}")


def _ip(host: str | tuple[str, int]) -> str:
    return host if isinstance(host, str) else host[0]


def _ask(read: Callable[[], Any]) -> int | None:
    try:
        value = read()
        return int(value)
    except Exception:  # no answer or a garbled one: the preflight says so
        return None


def _start(start: Sequence[float] | None) -> tuple[float, float, float, float]:
    if start is None:
        return (0.0, 0.0, 0.0, 0.0)
    values = [float(v) for v in start]
    return tuple(values + [0.0] * (4 - len(values)))[:4]
