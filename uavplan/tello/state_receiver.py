"""One state receiver for the whole fleet: port 8890, dispatched by sender IP.

Every drone sends its state string to port 8890 of the computer (Reibán 2021, section
VIII: one receiver sorts the packets by sender IP for a supervisor per drone). The
receiver keeps *every* line of every drone with its receive time, not only the latest,
counts and skips garbled lines and binary datagrams, ignores senders that are not in the
fleet, and tells when a drone's state has gone stale.

Hooks for what is built on top
------------------------------
* :meth:`StateReceiver.subscribe` calls a function for every state line, in the
  receiver's thread, with a :class:`StateRecord` (sender IP, receive monotonic time,
  wall time, raw line, parsed fields); a recorder writes its log from there. Pass
  ``garbled=True`` to get the lines that did not parse too (``state is None``).
* :meth:`~StateReceiver.latest`, :meth:`~StateReceiver.history` and
  :meth:`~StateReceiver.wait_for_state` give a supervisor or a state machine the state
  of one drone; :meth:`~StateReceiver.is_stale` and :meth:`~StateReceiver.age` its
  freshness.

>>> with StateReceiver(["127.0.0.11"], port=0) as rx:
...     rx.port > 0, rx.latest("127.0.0.11") is None, rx.is_stale("127.0.0.11")
(True, True, True)
"""

from __future__ import annotations

import threading
import time
from collections import Counter
from collections.abc import Callable, Iterable
from dataclasses import dataclass

from uavplan.errors import InvalidInputError
from uavplan.sdk.replies import decode_text
from uavplan.sdk.state import StateParseError, TelloState, parse_state
from uavplan.tello import registry
from uavplan.tello.addresses import LOOPBACK_CLIENT, STATE_PORT, check_destination
from uavplan.tello.timebase import Timebase
from uavplan.tello.udp import SelectLoop, bind_udp, drain

_RCVBUF = 4 * 1024 * 1024  # room for bursts from a large fleet (the kernel may cap it)
_HINT = "a Swarm or Tello not closed? leave its `with` block, or call uavplan.tello.close_all()"


@dataclass(frozen=True, slots=True)
class StateRecord:
    """One state line as received.

    Attributes
    ----------
    host : str
        Sender IP (the drone).
    monotonic : float
        :func:`time.monotonic` at reception (comparable with the emulator's true pose log).
    wall : float
        :func:`time.time` at reception (for logs people read).
    raw : str
        The line as received, without the trailing ``\\r\\n``.
    state : TelloState or None
        The parsed fields; ``None`` for a garbled line (only given to ``garbled=True``
        subscribers, never kept in the history).
    error : str or None
        Why a garbled line did not parse.
    """

    host: str
    monotonic: float
    wall: float
    raw: str
    state: TelloState | None
    error: str | None = None


class Subscription:
    """A registered callback; :meth:`cancel` (or leaving its ``with`` block) removes it."""

    def __init__(self, receiver: StateReceiver, callback: Callable[[StateRecord], object], garbled: bool) -> None:
        self.receiver, self.callback, self.garbled = receiver, callback, garbled

    def cancel(self) -> None:
        self.receiver._unsubscribe(self)

    def __enter__(self) -> Subscription:
        return self

    def __exit__(self, *exc) -> None:
        self.cancel()


class StateReceiver:
    """Receives the state of every drone of the fleet on one UDP port.

    The socket is bound and the thread started when the receiver is made, so
    :attr:`port` is known at once (pass ``port=0`` for a free port, as tests do).

    Parameters
    ----------
    hosts : iterable of str
        IPs of the fleet; datagrams from anyone else are counted in :attr:`ignored`.
    bind_ip : str
        Address to listen on: loopback by default; a LAN address or ``""`` only with
        ``allow_network=True`` (real drones).
    port : int
        UDP port (8890).
    time_scale : float
        Emulated seconds per wall second, for the stale threshold.
    stale_after : float
        A drone whose last line is older than this (emulated s) is stale (1 s: ten
        missed lines).
    keep_history : bool
        Keep every line (default) or only the latest.
    """

    _close_order = 5

    def __init__(self, hosts: Iterable[str] = (), *, bind_ip: str = LOOPBACK_CLIENT, port: int = STATE_PORT,
                 time_scale: float = 1.0, stale_after: float = 1.0, allow_network: bool = False,
                 keep_history: bool = True) -> None:
        check_destination(bind_ip, "state receiver", allow_network)
        self.timebase = Timebase(time_scale)
        self.stale_after = float(stale_after)
        self.keep_history = keep_history
        self._lock = threading.Lock()
        self._cv = threading.Condition(self._lock)
        self._waiters = 0
        self._hosts: set[str] = set()
        self._history: dict[str, list[StateRecord]] = {}
        self._latest: dict[str, StateRecord] = {}
        self.counts: dict[str, Counter] = {}
        #: datagrams from senders not in the fleet, by sender IP
        self.ignored: Counter = Counter()
        #: exceptions raised by subscribers (they never stop the receiver)
        self.callback_errors: list[BaseException] = []
        self._subs: tuple[Subscription, ...] = ()
        for h in hosts:
            self.add(h)
        self._sock = bind_udp(bind_ip, port, "state receiver", _HINT, rcvbuf=_RCVBUF)
        self.address = self._sock.getsockname()
        self._loop = SelectLoop()
        self._loop.add(self._sock, True)
        self._closed = False
        self._thread = threading.Thread(target=self._run, name="uavplan-state-receiver", daemon=True)
        self._thread.start()
        registry.register(self)

    # ------------------------------------------------------------ lifecycle
    @property
    def port(self) -> int:
        return self.address[1]

    def close(self) -> None:
        """Stop the thread and close the socket (idempotent)."""
        if self._closed:
            return
        self._closed = True
        self._loop.stop(self._thread, [self._sock])
        registry.unregister(self)

    def __enter__(self) -> StateReceiver:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # --------------------------------------------------------------- fleet
    def add(self, host: str) -> None:
        """Accept state from ``host`` from now on."""
        with self._lock:
            self._hosts.add(host)
            self._history.setdefault(host, [])
            self.counts.setdefault(host, Counter())

    def remove(self, host: str) -> None:
        """Ignore ``host`` from now on (its history is kept)."""
        with self._lock:
            self._hosts.discard(host)

    @property
    def hosts(self) -> list[str]:
        return sorted(self._hosts)

    def _known(self, host: str) -> None:
        if host not in self.counts:
            raise InvalidInputError(f"state receiver: {host} is not in the fleet ({', '.join(self.hosts)})")

    # ------------------------------------------------------------- the loop
    def _run(self) -> None:
        def handle(data: bytes, addr: tuple[str, int]) -> None:
            self._on_datagram(data, addr[0], time.monotonic(), time.time())

        while not self._loop.stopping:
            if self._loop.wait(0.5):
                drain(self._sock, handle)

    def _on_datagram(self, data: bytes, host: str, mono: float, wall: float) -> None:
        if host not in self._hosts:
            self.ignored[host] += 1
            return
        counts = self.counts[host]
        text = decode_text(data)
        if text is None:
            counts["binary"] += 1
            return
        raw = text.rstrip("\r\n")
        try:
            record = StateRecord(host, mono, wall, raw, parse_state(text))
        except StateParseError as exc:
            counts["garbled"] += 1
            bad = StateRecord(host, mono, wall, raw, None, str(exc))
            for sub in self._subs:
                if sub.garbled:
                    self._notify(sub, bad)
            return
        counts["received"] += 1
        with self._lock:
            if self.keep_history:
                self._history[host].append(record)
            self._latest[host] = record
            if self._waiters:
                self._cv.notify_all()
        for sub in self._subs:
            self._notify(sub, record)

    def _notify(self, sub: Subscription, record: StateRecord) -> None:
        try:
            sub.callback(record)
        except Exception as exc:  # a broken subscriber must not stop the state of the fleet
            self.callback_errors.append(exc)

    # ---------------------------------------------------------------- hooks
    def subscribe(self, callback: Callable[[StateRecord], object], *, garbled: bool = False) -> Subscription:
        """Call ``callback(record)`` for every state line from now on, in the receiver thread.

        Keep the callback quick (append to a list or a queue): the receiver waits for it.
        With ``garbled=True`` it also gets lines that did not parse (``record.state is None``).
        """
        sub = Subscription(self, callback, garbled)
        with self._lock:
            self._subs = (*self._subs, sub)
        return sub

    def _unsubscribe(self, sub: Subscription) -> None:
        with self._lock:
            self._subs = tuple(s for s in self._subs if s is not sub)

    # ---------------------------------------------------------------- views
    def latest(self, host: str) -> StateRecord | None:
        """The last state line of ``host`` (``None`` before the first)."""
        self._known(host)
        return self._latest.get(host)

    def history(self, host: str, since: int = 0) -> list[StateRecord]:
        """Every state line of ``host`` kept so far, oldest first (from index ``since``)."""
        self._known(host)
        with self._lock:
            return self._history[host][since:]

    def count(self, host: str) -> int:
        """Number of lines received from ``host`` (garbled ones not included)."""
        self._known(host)
        return self.counts[host]["received"]

    def stats(self, host: str) -> dict[str, int]:
        """``received``, ``garbled`` and ``binary`` datagrams from ``host``."""
        self._known(host)
        c = self.counts[host]
        return {"received": c["received"], "garbled": c["garbled"], "binary": c["binary"]}

    def age(self, host: str) -> float:
        """Emulated seconds since the last line of ``host`` (``inf`` before the first)."""
        last = self.latest(host)
        if last is None:
            return float("inf")
        return self.timebase.emulated(time.monotonic() - last.monotonic)

    def is_stale(self, host: str, max_age: float | None = None) -> bool:
        """Whether the last line of ``host`` is older than ``max_age`` (default :attr:`stale_after`) emulated s."""
        return self.age(host) > (self.stale_after if max_age is None else max_age)

    def stale_hosts(self, max_age: float | None = None) -> list[str]:
        """The drones of the fleet whose state is stale."""
        return [h for h in self.hosts if self.is_stale(h, max_age)]

    def wait_for_state(self, host: str, timeout: float, after: float | None = None) -> StateRecord | None:
        """Wait for a line of ``host`` received after monotonic time ``after`` (default: any).

        ``timeout`` is in emulated seconds. Returns the line, or ``None`` on timeout.
        """
        self._known(host)
        deadline = time.monotonic() + self.timebase.wall(timeout, floor=0.05)
        with self._cv:
            self._waiters += 1
            try:
                while True:
                    last = self._latest.get(host)
                    if last is not None and (after is None or last.monotonic > after):
                        return last
                    left = deadline - time.monotonic()
                    if left <= 0 or self._closed:
                        return None
                    self._cv.wait(min(left, 0.5))
            finally:
                self._waiters -= 1
