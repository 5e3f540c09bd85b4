"""The flight recorder: every state line of every drone, on disk as it arrives.

Reibán 2021, section VIII-C, Fig. 54–55: one state receiver sorts the state packets by
sender IP and hands them to a supervisor per drone, which saves the odometry as CSV and
XLSX. Here a :class:`FlightRecorder` subscribes to the
:class:`~uavplan.tello.state_receiver.StateReceiver` and writes a *flight folder*::

    FLIGHT/
      state.csv     one row per state line, the columns of uavplan.telemetry.schema,
                    written as the lines arrive and flushed at least every
                    ``flush_interval`` (0.25 s), so a crash or a killed kernel keeps
                    everything up to the last flush
      meta.json     the flight's metadata (format "uavplan.flight", version 1), written at
                    the start, refreshed about once a second and at the end
      garbled.csv   the lines that did not parse (counted in meta.json, never a crash)
      truth.csv     emulated flights only: the emulator's true pose per tick

Each row carries the receive time (monotonic and wall clock), the raw line, the parsed
fields and the position estimated on the fly (:class:`~uavplan.telemetry.odometry.Odometer`).
A drone that goes silent simply has no rows for that time; the other drones' rows are
never touched by it. The receiver's thread only puts the record on a queue; a writer
thread of the recorder does the rest.

``meta.json``::

    {"format": "uavplan.flight", "version": 1, "created_by": "uavplan 0.1.0",
     "started": {"wall": 1718000000.0, "monotonic": 1234.5, "iso": "2024-06-10T06:13:20+00:00"},
     "ended": {...} or null, "complete": false,
     "time_scale": 1.0, "sdk": "2.0", "velocity_frame": "takeoff",
     "drones": [{"id": 1, "host": "127.0.0.11", "start": [0.0, 0.0, 0.0, 0.0]}, ...],
     "counts": {"1": {"lines": 812, "garbled": 0, "unknown_host": 0}, ...},
     "plan": {...the plan file...} or null, "mission": {...} or null,
     "emulator": {"seed": 7, "drift": {...}, "time_scale": 50.0} or null}

>>> import tempfile
>>> from uavplan.telemetry.simulate import simulate_flight
>>> flight = simulate_flight(["takeoff", "forward 100", "land"])
>>> with tempfile.TemporaryDirectory() as d:
...     with FlightRecorder(d, {"127.0.0.11": 1}, start_monotonic=0.0) as rec:
...         for r in flight.records:
...             rec.feed(r)
...     frame = rec.frame()
>>> len(frame) == len(flight.records), frame["drone"].iloc[0], round(float(frame["x"].iloc[-1]), 2)
(True, '1', 1.0)
"""

from __future__ import annotations

import csv
import json
import os
import queue
import threading
import time
from collections.abc import Mapping, Sequence
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from uavplan.errors import InvalidInputError
from uavplan.telemetry.odometry import Odometer, check_start, height_cm
from uavplan.telemetry.schema import COLUMNS, DECIMALS, GARBLED_COLUMNS, state_fields

FORMAT = "uavplan.flight"
VERSION = 1
STATE_FILE, META_FILE, GARBLED_FILE, TRUTH_FILE = "state.csv", "meta.json", "garbled.csv", "truth.csv"
_STOP = object()


def _stamp(wall: float, mono: float) -> dict:
    return {"wall": wall, "monotonic": mono, "iso": datetime.fromtimestamp(wall, UTC).isoformat(timespec="seconds")}


def _cell(value: Any) -> Any:
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(value)
    return value


def write_json(path: Path, data: dict) -> None:
    """Write JSON atomically (a reader never sees half a file)."""
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(data, indent=1, default=str) + "\n")
    os.replace(tmp, path)


class FlightRecorder:
    """Record one flight of a fleet into a flight folder (see the module notes).

    Parameters
    ----------
    folder : path
        The flight folder (made if missing; an existing ``state.csv`` is an error).
    drones : mapping host -> drone id, or sequence of (drone id, host)
        The fleet.
    time_scale : float
        Emulated seconds per wall second (1 for real drones): ``t`` is in drone seconds.
    starts : mapping drone id -> (x, y, z[, yaw]), optional
        Take-off pads in the room [m, degrees clockwise], for the odometry.
    start_monotonic : float, optional
        The :func:`time.monotonic` reading of ``t = 0`` (default: now). Pass the
        emulator's ``clock.start`` to have ``t`` in the emulator's time.
    metadata : dict, optional
        Extra metadata (``plan``, ``mission``, ``emulator``, anything JSON).
    flush_interval : float
        Longest time a received line stays unflushed [wall s].
    velocity_frame : {"takeoff", "body"}
        See :mod:`uavplan.telemetry.odometry`.
    """

    def __init__(self, folder: str | Path, drones: Mapping[str, Any] | Sequence[tuple[Any, str]], *,
                 time_scale: float = 1.0, starts: Mapping[Any, Sequence[float]] | None = None,
                 start_monotonic: float | None = None, metadata: dict | None = None, flush_interval: float = 0.25,
                 velocity_frame: str = "takeoff") -> None:
        self.folder = Path(folder)
        pairs = list(drones.items()) if isinstance(drones, Mapping) else [(h, d) for d, h in drones]
        self.ids: dict[str, Any] = {}
        for host, drone in pairs:
            if host in self.ids:
                raise InvalidInputError(f"recorder: host {host} is given twice")
            self.ids[host] = drone
        if len({str(d) for d in self.ids.values()}) != len(self.ids):
            raise InvalidInputError(f"recorder: drone ids must differ: {list(self.ids.values())}")
        if not time_scale > 0:
            raise InvalidInputError(f"recorder: time_scale must be > 0, got {time_scale}")
        if not 0 < flush_interval <= 1.0:
            raise InvalidInputError(f"recorder: flush_interval must lie in (0, 1] s, got {flush_interval}")
        self.time_scale = float(time_scale)
        self.flush_interval = float(flush_interval)
        starts = {str(k): check_start(v, f"start of drone {k}") for k, v in (starts or {}).items()}
        self.starts = {str(d): starts.get(str(d), (0.0, 0.0, 0.0, 0.0)) for d in self.ids.values()}
        self._odometers = {str(d): Odometer(self.starts[str(d)], velocity_frame) for d in self.ids.values()}
        self.start_monotonic = time.monotonic() if start_monotonic is None else float(start_monotonic)
        self.start_wall = time.time() - (time.monotonic() - self.start_monotonic)
        self.folder.mkdir(parents=True, exist_ok=True)
        if (self.folder / STATE_FILE).exists():
            raise InvalidInputError(f"recorder: {self.folder / STATE_FILE} exists already; record into a new folder")
        self.meta: dict = {
            "format": FORMAT, "version": VERSION, "created_by": _version(),
            "started": _stamp(self.start_wall, self.start_monotonic), "ended": None, "complete": False,
            "time_scale": self.time_scale, "sdk": "2.0", "velocity_frame": velocity_frame,
            "drones": [{"id": d, "host": h, "start": list(self.starts[str(d)])} for h, d in self.ids.items()],
            "counts": {str(d): {"lines": 0, "garbled": 0} for d in self.ids.values()},
            "unknown_hosts": {}, "plan": None, "mission": None, "emulator": None,
        }
        for key, value in (metadata or {}).items():
            self.meta[key] = value
        self._lock = threading.Lock()
        self._series: dict[str, dict[str, list]] = {str(d): {k: [] for k in ("t", "x", "y", "z", "height_cm")}
                                                     for d in self.ids.values()}
        self._last_monotonic: dict[str, float] = {}
        self._seq = {str(d): 0 for d in self.ids.values()}
        self._state_fh = open(self.folder / STATE_FILE, "w", newline="")
        self._garbled_fh = open(self.folder / GARBLED_FILE, "w", newline="")
        self._state = csv.writer(self._state_fh, lineterminator="\n")
        self._garbled = csv.writer(self._garbled_fh, lineterminator="\n")
        self._state.writerow(COLUMNS)
        self._garbled.writerow(GARBLED_COLUMNS)
        self._flush()
        write_json(self.folder / META_FILE, self.meta)
        self._queue: queue.Queue = queue.Queue()
        self._subscriptions: list = []
        self._closed = False
        self.errors: list[BaseException] = []
        self._thread = threading.Thread(target=self._run, name="uavplan-flight-recorder", daemon=True)
        self._thread.start()

    # --------------------------------------------------------------- input
    def attach(self, receiver: Any) -> Any:
        """Subscribe to a :class:`~uavplan.tello.state_receiver.StateReceiver` (garbled lines too)."""
        sub = receiver.subscribe(self.feed, garbled=True)
        self._subscriptions.append(sub)
        return sub

    def feed(self, record: Any) -> None:
        """Take one :class:`~uavplan.tello.state_receiver.StateRecord` (any thread; quick)."""
        if not self._closed:
            self._queue.put(record)

    def note(self, **items: Any) -> None:
        """Add or replace metadata (``plan=…``, ``mission=…``); written at once."""
        with self._lock:
            self.meta.update(items)
            write_json(self.folder / META_FILE, self.meta)

    # -------------------------------------------------------------- writer
    def _run(self) -> None:
        last_flush = last_meta = time.monotonic()
        dirty = False
        while True:
            try:
                item = self._queue.get(timeout=self.flush_interval)
            except queue.Empty:
                item = None
            if item is _STOP:
                break
            if isinstance(item, threading.Event):  # a barrier: everything before it is on disk
                self._flush()
                item.set()
                continue
            if item is not None:
                try:
                    self._write(item)
                except Exception as exc:  # a bad record must not stop the recording
                    self.errors.append(exc)
                dirty = True
            now = time.monotonic()
            if dirty and (self._queue.empty() or now - last_flush >= self.flush_interval):
                self._flush()
                last_flush, dirty = now, False
            if now - last_meta >= 1.0:
                with self._lock:
                    write_json(self.folder / META_FILE, self.meta)
                last_meta = now
        self._flush()

    def _flush(self) -> None:
        self._state_fh.flush()
        self._garbled_fh.flush()

    def _write(self, record: Any) -> None:
        drone = self.ids.get(record.host)
        if drone is None:
            with self._lock:
                unknown = self.meta["unknown_hosts"]
                unknown[record.host] = unknown.get(record.host, 0) + 1
            return
        key = str(drone)
        t = (record.monotonic - self.start_monotonic) * self.time_scale
        state = record.state
        if state is None:
            self._garbled.writerow([key, record.host, repr(t), repr(record.monotonic), repr(record.wall),
                                    record.error or "", record.raw])
            with self._lock:
                self.meta["counts"][key]["garbled"] += 1
            return
        x, y, z = self._odometers[key].update(t, vgx=state.vgx, vgy=state.vgy, yaw=state.yaw, tof=state.tof,
                                              h=state.h)
        fields = state_fields(state)
        row = {"drone": key, "host": record.host, "seq": self._seq[key], "t": t, "monotonic": record.monotonic,
               "wall": record.wall, **fields, "x": x, "y": y, "z": z, "x_true": None, "y_true": None,
               "z_true": None, "raw": record.raw}
        self._state.writerow([_cell(round(row[c], DECIMALS[c]) if c in DECIMALS and row[c] is not None else row[c])
                              for c in COLUMNS])
        self._seq[key] += 1
        with self._lock:
            self.meta["counts"][key]["lines"] += 1
            s = self._series[key]
            s["t"].append(t)
            s["x"].append(x)
            s["y"].append(y)
            s["z"].append(z)
            s["height_cm"].append(height_cm(state.tof, state.h))
            self._last_monotonic[key] = record.monotonic

    # ---------------------------------------------------------- live views
    @property
    def drones(self) -> list[str]:
        """Drone ids (as text) in the fleet's order."""
        return [str(d) for d in self.ids.values()]

    def snapshot(self, drone: Any, since: int = 0) -> dict[str, list]:
        """Copies of the recorded ``t, x, y, z, height_cm`` of ``drone`` from row ``since`` on."""
        key = str(drone)
        if key not in self._series:
            raise InvalidInputError(f"recorder: no drone {drone!r} (fleet: {', '.join(self.drones)})")
        with self._lock:
            return {k: list(v[since:]) for k, v in self._series[key].items()}

    def age(self, drone: Any) -> float:
        """Drone seconds since the last line of ``drone`` was written (``inf`` before the first)."""
        last = self._last_monotonic.get(str(drone))
        return float("inf") if last is None else (time.monotonic() - last) * self.time_scale

    def counts(self) -> dict[str, dict[str, int]]:
        """Lines and garbled lines per drone so far."""
        with self._lock:
            return {k: dict(v) for k, v in self.meta["counts"].items()}

    # ------------------------------------------------------------ the end
    def add_truth(self, truth: Mapping[Any, Mapping[str, Sequence[float]]]) -> Path:
        """Write the emulator's true pose logs (drone id -> :meth:`Emulator.truth` columns) to truth.csv."""
        from uavplan.tello.emulator import TRUTH_COLUMNS

        columns = ("drone", "monotonic", *TRUTH_COLUMNS)
        path = self.folder / TRUTH_FILE
        with open(path, "w", newline="") as fh:
            out = csv.writer(fh, lineterminator="\n")
            out.writerow(columns)
            for drone, cols in truth.items():
                n = len(cols["t"])
                for i in range(n):
                    out.writerow([str(drone)] + [_cell(float(cols[c][i])) for c in columns[1:]])
        return path

    def close(self) -> None:
        """Stop recording: unsubscribe, write what is queued, close the files, finish meta.json."""
        if self._closed:
            return
        for sub in self._subscriptions:
            sub.cancel()
        self._closed = True
        self._queue.put(_STOP)
        self._thread.join(timeout=30.0)
        self._state_fh.close()
        self._garbled_fh.close()
        with self._lock:
            self.meta["ended"] = _stamp(time.time(), time.monotonic())
            self.meta["complete"] = True
            if self.errors:
                self.meta["recorder_errors"] = [repr(e) for e in self.errors[:20]]
            write_json(self.folder / META_FILE, self.meta)

    def __enter__(self) -> FlightRecorder:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def frame(self) -> Any:
        """The recorded flight as a telemetry frame (reads the folder; see :func:`read_flight`)."""
        from uavplan.telemetry.export import read_flight

        return read_flight(self.folder).frame

    def export(self, xlsx: bool = True, parquet: bool = True) -> dict[str, Path]:
        """Write ``flight.xlsx`` and/or ``flight.parquet`` beside the CSV (the Fig. 55 save button)."""
        from uavplan.telemetry.export import read_flight, write_parquet, write_xlsx

        self._flush_now()
        log = read_flight(self.folder)
        out: dict[str, Path] = {"csv": self.folder / STATE_FILE}
        if xlsx:
            out["xlsx"] = write_xlsx(log, self.folder / "flight.xlsx")
        if parquet:
            out["parquet"] = write_parquet(log, self.folder / "flight.parquet")
        return out

    def _flush_now(self) -> None:
        """Wait until every line queued so far is on disk (while recording)."""
        if self._closed:
            return
        barrier = threading.Event()
        self._queue.put(barrier)
        barrier.wait(timeout=10.0)
        with self._lock:
            write_json(self.folder / META_FILE, self.meta)


def fleet_recorder(folder: str | Path, missions: Mapping, clients: Mapping, *, emulator: Any = None,
                   time_scale: float = 1.0, metadata: dict | None = None) -> FlightRecorder:
    """A :class:`FlightRecorder` of a fleet flight, attached to the clients' shared state receiver.

    ``missions`` and ``clients`` are keyed by drone id: each client's host is mapped to its drone,
    each mission's start pose starts that drone's odometry. On the emulator (``emulator`` given) the
    recording keeps the emulator's clock and ``time_scale``; real drones are recorded at time scale 1.
    """
    starts = {k: (*m.start_m, m.heading_deg) for k, m in missions.items()}
    emulated = emulator is not None
    rec = FlightRecorder(folder, {c.host: k for k, c in clients.items()}, time_scale=time_scale if emulated else 1.0,
                         starts=starts, start_monotonic=emulator.clock.start if emulated else None, metadata=metadata)
    receiver = getattr(next(iter(clients.values())), "receiver", None)
    if receiver is not None:
        rec.attach(receiver)
    return rec


def _version() -> str:
    from uavplan import __version__

    return f"uavplan {__version__}"
