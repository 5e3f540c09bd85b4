"""The event log of a flight: every command sent, reply, transition and anomaly, per drone, as it happens.

Design rule "a flight log is flushed as it is recorded, so a crash keeps what was flown":
each drone's events go to their own JSON-lines file (``drone-<id>.jsonl`` in the log
folder), one line per event, written and flushed at once. Every line has::

    {"t": 12.345, "wall": 1765700000.123, "drone": 1, "kind": "sent", "step": 4, ...}

``t`` is emulated seconds since the fleet started (wall seconds for real drones),
``wall`` the computer's clock (:func:`time.time`), ``kind`` one of :data:`KINDS`; the
other keys depend on the kind (``command``, ``reply``, ``source``/``target``/``trigger``
of a transition, ``verdict`` and ``action`` of a policy decision …).

>>> log = EventLog(clock=lambda: 1.5)
>>> w = log.writer(3)
>>> w.emit("sent", 0, command="command").to_dict()["t"], [e.kind for e in log.events(3)]
(1.5, ['sent'])
"""

from __future__ import annotations

import json
import re
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

#: the kinds of events
KINDS = ("sent", "reply", "timeout", "dropped", "transition", "anomaly", "policy", "state", "result")


@dataclass(frozen=True)
class Event:
    """One thing that happened to one drone.

    Attributes
    ----------
    t : float
        Emulated seconds since the fleet started.
    wall : float
        :func:`time.time` when it was logged.
    drone : int or str
    kind : str
        One of :data:`KINDS`.
    step : int or None
        The mission step it concerns.
    data : dict
        The rest (JSON-ready values).
    """

    t: float
    wall: float
    drone: Any
    kind: str
    step: int | None = None
    data: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        return {"t": round(self.t, 4), "wall": round(self.wall, 4), "drone": self.drone, "kind": self.kind,
                "step": self.step, **self.data}

    def describe(self) -> str:
        """One short line for a person."""
        d = self.data
        text = {
            "sent": lambda: f"-> {d.get('command')}",
            "reply": lambda: f"<- {d.get('reply')!r} ({d.get('command')}, {d.get('duration_s', 0):.2f} s)",
            "timeout": lambda: f"no reply to {d.get('command')} in {d.get('timeout_s', 0):.1f} s",
            "dropped": lambda: f"dropped reply {d.get('reply')!r} ({d.get('reason')})",
            "transition": lambda: f"{d.get('source')} -> {d.get('target')} ({d.get('trigger')})",
            "anomaly": lambda: f"anomaly: {d.get('message')}",
            "policy": lambda: f"policy: {d.get('action')} ({d.get('message')})",
            "state": lambda: f"state: {d.get('message')}",
            "result": lambda: f"result: {d.get('state')} ({d.get('reason') or 'route flown'})",
        }.get(self.kind, lambda: self.kind)()
        step = "" if self.step is None else f" step {self.step}"
        return f"[{self.t:7.2f} s] drone {self.drone!s}{step}: {text}"


def _file_name(drone: Any) -> str:
    return "drone-" + re.sub(r"[^A-Za-z0-9_.-]", "_", str(drone)) + ".jsonl"


class DroneEventWriter:
    """The events of one drone: kept in memory and appended to its file, flushed per line."""

    def __init__(self, drone: Any, clock: Callable[[], float], path: Path | None,
                 listeners: list[Callable[[Event], object]]) -> None:
        self.drone = drone
        self.path = path
        self._clock = clock
        self._lock = threading.Lock()
        self._listeners = listeners
        self.events: list[Event] = []
        self._file = open(path, "a", encoding="utf-8") if path is not None else None

    def emit(self, kind: str, step: int | None = None, *, notify: bool = True, **data: Any) -> Event:
        """Log an event now; listeners are called after it is written (their errors propagate)."""
        if kind not in KINDS:
            raise ValueError(f"unknown event kind {kind!r}")
        event = Event(self._clock(), time.time(), self.drone, kind, step, data)
        with self._lock:
            self.events.append(event)
            if self._file is not None and not self._file.closed:
                self._file.write(json.dumps(event.to_dict(), default=str) + "\n")
                self._file.flush()
        if notify:
            for listener in self._listeners:
                listener(event)
        return event

    def close(self) -> None:
        with self._lock:
            if self._file is not None:
                self._file.close()


class EventLog:
    """Per-drone event logs of one fleet run.

    Parameters
    ----------
    folder : str or Path, optional
        Where the ``drone-<id>.jsonl`` files go (created if needed); memory only if ``None``.
    clock : callable
        Returns the time of an event [s since the start of the run].
    """

    def __init__(self, folder: str | Path | None = None, clock: Callable[[], float] | None = None) -> None:
        self.folder = Path(folder) if folder is not None else None
        if self.folder is not None:
            self.folder.mkdir(parents=True, exist_ok=True)
        start = time.monotonic()
        self.clock = clock or (lambda: time.monotonic() - start)
        self.listeners: list[Callable[[Event], object]] = []
        self._writers: dict = {}

    def writer(self, drone: Any) -> DroneEventWriter:
        if drone not in self._writers:
            path = None if self.folder is None else self.folder / _file_name(drone)
            self._writers[drone] = DroneEventWriter(drone, self.clock, path, self.listeners)
        return self._writers[drone]

    def events(self, drone: Any) -> list[Event]:
        return list(self.writer(drone).events)

    def path(self, drone: Any) -> Path | None:
        return self.writer(drone).path

    def close(self) -> None:
        for w in self._writers.values():
            w.close()


def read_events(path: str | Path) -> list[dict]:
    """The events of a ``drone-<id>.jsonl`` file, as dicts (a line cut short by a crash is skipped)."""
    out = []
    for line in Path(path).read_text(encoding="utf-8").splitlines():
        try:
            out.append(json.loads(line))
        except json.JSONDecodeError:
            continue
    return out
