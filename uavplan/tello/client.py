"""The package's own Tello SDK 2.0 client for one drone.

:class:`Tello` owns one UDP socket connected to the drone's port 8889 and keeps one
command of the caller in flight at a time. What it does differently from djitellopy, on
purpose:

* **No blind re-send.** A motion that times out is reported as a typed
  :class:`~uavplan.tello.outcome.CommandOutcome` with ``Status.TIMEOUT`` and is never
  sent again by the client; the caller decides with the state stream in hand. Reads (and
  ``command``) may be retried: they move nothing.
* **A reply that may not be this command's says so.** The SDK's replies carry no
  sequence number, so the client matches a reply to the command in flight only if it
  fits (a read expects a value of its type, any other command ``ok`` or an error),
  arrives before the timeout and, for ``ok`` to a motion, no sooner than the action can
  take (:meth:`FlightEnvelope.min_duration <uavplan.sdk.envelope.FlightEnvelope.min_duration>`).
  A command that timed out stays *outstanding* for ``late_window`` emulated seconds
  after its timeout (32 s by default: more than the emulator's late delay of 6 s and
  reorder hold of 30 s); a reply credited while an outstanding command could have sent
  it is marked ``unconfirmed`` (:meth:`Tello.send` says exactly what is guaranteed). The
  next command first waits up to ``settle_window`` for the late reply, so that it is
  usually dropped before anything else is sent. Dropped datagrams are kept in
  :attr:`Tello.dropped` with the reason; binary ones are counted in
  :attr:`Tello.binary_dropped`.
* **Timeouts sized to the action** (:class:`TimeoutPolicy`): a ``forward 500`` at 10 cm/s
  waits about 78 s, a read 1 s; all in emulated seconds, scaled by ``time_scale``.
* **Keep-alive in emulated time**: while the drone may be in the air, a ``battery?`` read
  goes out whenever the client has sent nothing for ``keepalive_interval`` emulated
  seconds (at most a third of the drone's 15 s auto-land time, less the scheduling jitter
  a high ``time_scale`` multiplies), also while the caller waits for a motion's reply
  and while it waits for a late reply. A Tello answers reads during an action, and a
  read's answer (a number) is never taken for a motion's ``ok``.
* **Airborne from the state too**: :attr:`Tello.airborne` follows the commands (a
  take-off sent, a landing answered) and is corrected by the state stream: fresh state
  on the floor (``h == 0`` and ``tof`` <= ``floor_tof``) or in the air for
  ``state_confirm`` emulated seconds wins over a lost or misattributed reply.
* **Loopback unless told otherwise**: a non-loopback drone needs ``allow_network=True``.
* **Safe exits**: leaving the ``with`` block lands an airborne drone; a
  ``KeyboardInterrupt`` during that landing sends ``emergency``.

Threads: a service thread per client receives replies (timestamping them as they arrive)
and sends the keep-alive; the caller's thread sends and waits.

Hooks for what is built on top (a per-drone state machine): :meth:`Tello.send` returns a
typed outcome without raising; :attr:`Tello.outcomes` and :attr:`Tello.dropped` are the
full logs; :meth:`Tello.subscribe` calls a function with every outcome and dropped reply;
:meth:`Tello.wait_late_reply` waits for the late reply of a timed-out command;
:meth:`Tello.latest_state` / :meth:`Tello.state_history` read the state stream.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from dataclasses import dataclass

from uavplan.errors import InvalidInputError
from uavplan.sdk.commands import Command, build, parse_command
from uavplan.sdk.envelope import FlightEnvelope
from uavplan.sdk.replies import Reply, ReplyKind, parse_reply
from uavplan.tello import registry
from uavplan.tello.addresses import COMMAND_PORT, LOOPBACK_CLIENT, STATE_PORT, check_destination, is_loopback
from uavplan.tello.errors import ClientClosedError, TelloCommandError
from uavplan.tello.outcome import CommandOutcome, DroppedReply, Status
from uavplan.tello.state_receiver import StateReceiver, StateRecord
from uavplan.tello.timebase import Timebase
from uavplan.tello.udp import SelectLoop, bind_udp, drain

_WAITING, _DONE, _TIMEOUT = "waiting", "done", "timeout"

#: how long after its timeout a command's reply may still arrive [emulated s]: more than the
#: emulator's largest default fault delay (a reply held back by ``reorder`` for 30 s after it was
#: due; ``late`` sends it 6 s after) and than a real Tello's late replies (a few seconds)
DEFAULT_LATE_WINDOW = 32.0
#: wall seconds added to the late window (the emulator's thread may run late on a busy machine)
LATE_WALL_SLACK = 0.5
#: wall seconds of scheduling delay the keep-alive allows for (multiplied by ``time_scale``)
KEEPALIVE_JITTER = 0.2


@dataclass(frozen=True)
class TimeoutPolicy:
    """How long to wait for each kind of reply, in emulated seconds.

    Attributes
    ----------
    quick : float
        Reads and controls (``battery?``, ``speed x``…): the drone answers in 30–60 ms.
    connect : float
        ``command``, which a drone may be slow to answer the first time.
    takeoff : float
        Take-off (3.9–6.3 s on real drones).
    motion_factor, motion_margin : float
        Other motions wait ``expected duration × factor + margin``.
    wall_slack : float
        *Wall* seconds added to every timeout and to the settle window, so that a busy
        machine does not turn a fast emulator (a high ``time_scale``) into timeouts.
    """

    quick: float = 1.0
    connect: float = 1.5
    takeoff: float = 20.0
    motion_factor: float = 1.5
    motion_margin: float = 3.0
    wall_slack: float = 0.25

    def for_command(self, command: Command, envelope: FlightEnvelope, speed: float,
                    height: float | None = None) -> float:
        """The timeout of ``command`` [emulated s]."""
        if command.name == "command":
            return self.connect
        if command.name == "takeoff":
            return self.takeoff
        if command.is_motion:
            return envelope.expected_duration(command, speed, height) * self.motion_factor + self.motion_margin
        return self.quick


class _Pending:
    """A command sent and waiting for its reply; after a timeout, a suspect whose reply may still come."""

    __slots__ = ("attempt", "command", "deadline", "earliest", "expires", "keepalive", "late_reply", "replied_at",
                 "reply", "sent_at", "specs", "state", "timeout", "unconfirmed", "waited")

    def __init__(self, command: Command, sent_at: float, timeout: float, earliest: float, keepalive: bool = False,
                 attempt: int = 1) -> None:
        self.command = command
        self.sent_at = sent_at
        self.timeout = timeout
        self.deadline = sent_at + timeout
        self.earliest = sent_at + earliest
        self.keepalive = keepalive
        self.attempt = attempt
        self.state = _WAITING
        self.reply: Reply | None = None
        self.replied_at: float | None = None
        self.late_reply: DroppedReply | None = None
        self.unconfirmed = False
        # as a suspect: until when its reply (or the one credited in its place) may arrive, what it may look like,
        # and whether a command already waited the settle window for it
        self.expires = self.deadline
        self.specs = [command.spec]
        self.waited = False

    def verdict(self, reply: Reply, t: float) -> str | None:
        """``None`` if ``reply`` at ``t`` can be this command's reply, else why not."""
        if not reply.fits(self.command.spec):
            return "does not fit"
        if reply.ok and t < self.earliest:
            return "too early"
        return None

    def could_send(self, reply: Reply) -> bool:
        """Whether ``reply`` may be the missing reply this suspect stands for."""
        return any(reply.fits(spec) for spec in self.specs)


def _retryable(command: Command) -> bool:
    """Reads and ``command`` move nothing: they may be sent again after a timeout."""
    return command.is_read or command.name == "command"


def _host_port(host: str | tuple[str, int], port: int) -> tuple[str, int]:
    if isinstance(host, tuple):
        return str(host[0]), int(host[1])
    return str(host), int(port)


class Tello:
    """A client for one Tello EDU (or one emulated drone).

    Parameters
    ----------
    host : str or (str, int)
        The drone's IP, or ``(ip, port)`` (an emulator with free ports).
    port : int
        The drone's command port when ``host`` is an IP (8889).
    time_scale : float
        Emulated seconds per wall second (the emulator's; 1 for real drones).
    state_receiver : StateReceiver, optional
        A shared receiver (a :class:`~uavplan.tello.swarm.Swarm` passes its own). Without
        one the client opens its own on ``state_port``, unless ``state_port`` is ``None``.
    state_port : int or None
        Port of the client's own state receiver (8890; 0 for a free one).
    local_ip : str, optional
        Address to bind the client's sockets to (default 127.0.0.1 for a loopback drone,
        all interfaces for a real one).
    allow_network : bool
        Allow a drone (or a bind address) outside 127.0.0.0/8: real drones only.
    keepalive : bool
        Send a read while the drone may be airborne and the client has sent nothing for
        ``keepalive_interval``.
    keepalive_interval : float
        [emulated s]; capped at a third of ``envelope.idle_land_time`` (a lost keep-alive
        still leaves time for the next) and at ``idle_land_time`` less 0.2 wall s.
    timeouts : TimeoutPolicy
    envelope : FlightEnvelope
        Timings used to size timeouts (the emulator's, for an emulated drone).
    late_window : float
        How long after its timeout a command's reply may still arrive [emulated s]; while
        it may, a reply credited to another command is ``unconfirmed``. Make it at least
        the largest delay the link can add to a reply (an emulator's
        ``FaultConfig.late_delay`` and ``reorder_hold``).
    settle_window : float
        After a timeout, how long the next command waits for the late reply [emulated s].
    command_gap : float
        Quiet time after a reply before the next command [emulated s] (duplicates land in it).
    read_retries : int
        Extra attempts of a read that timed out.
    land_on_exit : bool
        Land an airborne drone on :meth:`close` and when leaving the ``with`` block.
    floor_tof : float
        The largest ``tof`` [cm] of a drone on the floor (a Tello on the floor reads 10).
    state_confirm : float
        How long [emulated s] the state must show the drone on the floor, or in the air,
        before :attr:`airborne` follows it against the commands.
    """

    _close_order = 0

    def __init__(self, host: str | tuple[str, int], *, port: int = COMMAND_PORT, time_scale: float = 1.0,
                 state_receiver: StateReceiver | None = None, state_port: int | None = STATE_PORT,
                 local_ip: str | None = None, allow_network: bool = False, keepalive: bool = True,
                 keepalive_interval: float = 5.0, timeouts: TimeoutPolicy | None = None,
                 envelope: FlightEnvelope | None = None, late_window: float = DEFAULT_LATE_WINDOW,
                 settle_window: float = 3.0, command_gap: float = 0.1, read_retries: int = 2,
                 land_on_exit: bool = True, floor_tof: float = 20.0, state_confirm: float = 1.0) -> None:
        ip, port = _host_port(host, port)
        for name, value in (("keepalive_interval", keepalive_interval), ("late_window", late_window),
                            ("settle_window", settle_window), ("command_gap", command_gap),
                            ("state_confirm", state_confirm)):
            if not float(value) >= 0.0:
                raise InvalidInputError(f"drone {ip}: {name} must be >= 0 emulated s, got {value}")
        check_destination(ip, f"drone {ip}", allow_network)
        local = local_ip if local_ip is not None else (LOOPBACK_CLIENT if is_loopback(ip) else "")
        check_destination(local, f"drone {ip}: client address", allow_network)
        self.host, self.port = ip, port
        self.timebase = Timebase(time_scale)
        self.time_scale = float(time_scale)
        self.timeouts = timeouts or TimeoutPolicy()
        self.envelope = envelope or FlightEnvelope()
        self.keepalive = keepalive
        self.keepalive_interval = float(keepalive_interval)
        self.late_window = float(late_window)
        self.settle_window = float(settle_window)
        self.command_gap = float(command_gap)
        self.read_retries = int(read_retries)
        self.land_on_exit = land_on_exit
        self.floor_tof = float(floor_tof)
        self.state_confirm = float(state_confirm)
        #: every outcome of a command sent by the caller, in order (keep-alives not included)
        self.outcomes: list[CommandOutcome] = []
        #: every reply datagram credited to no command
        self.dropped: list[DroppedReply] = []
        #: commands that timed out and whose reply had not come when the next command was sent
        #: (after the settle window) or when their late window ended
        self.never_answered: list[str] = []
        #: binary (non-text) datagrams received and dropped
        self.binary_dropped = 0
        self.keepalives_sent = 0
        self.last_battery: int | None = None
        self.speed = self.envelope.default_speed
        self._airborne = False
        self._rose_at = -float("inf")  # when a command last made it airborne (take-off sent)
        self._fell_at = -float("inf")  # when a command last put it on the floor (landing answered, emergency)
        self._state_run: tuple[str, float, float] | None = None  # ("floor" | "flying", first, last) monotonic
        self._interrupted = False
        self._listeners: tuple[Callable[[object], object], ...] = ()
        self._suspects: list[_Pending] = []
        self._pending: _Pending | None = None
        self._keepalive_pending: _Pending | None = None
        self._busy = False  # the caller has a command on its way or in flight
        self._slot = threading.Lock()  # one command of the caller in flight
        self._cv = threading.Condition(threading.Lock())
        self._last_datagram = 0.0
        self._last_text = ""
        self._last_send = time.monotonic()
        self._closed = False
        self._owns_receiver = False
        self._state_sub = None
        sock = bind_udp(local, 0, f"drone {ip}: client socket", "no free port?")
        try:
            sock.connect((ip, port))
        except OSError:
            sock.close()
            raise
        self._sock = sock
        self.receiver: StateReceiver | None = state_receiver
        try:
            if state_receiver is None and state_port is not None:
                self.receiver = StateReceiver([ip], bind_ip=local, port=state_port, time_scale=time_scale,
                                              allow_network=allow_network)
                self._owns_receiver = True
            elif state_receiver is not None:
                state_receiver.add(ip)
            if self.receiver is not None:
                self._state_sub = self.receiver.subscribe(self._on_state)
        except BaseException:
            sock.close()
            raise
        self._loop = SelectLoop()
        self._loop.add(sock, True)
        self._thread = threading.Thread(target=self._service, name=f"uavplan-tello-{ip}", daemon=True)
        self._thread.start()
        registry.register(self)

    def __repr__(self) -> str:
        return f"Tello({self.host!r}, port={self.port}, time_scale={self.time_scale})"

    # ---------------------------------------------------------------- airborne
    @property
    def airborne(self) -> bool:
        """Whether the drone may be in the air.

        Set by the commands (``takeoff`` sent: True; ``land`` answered ``ok``, ``error
        Motor stop``, ``emergency``: False) and corrected by fresh state: ``h == 0`` and
        ``tof <= floor_tof`` for ``state_confirm`` emulated s means on the floor (counted
        only from the take-off's nominal duration after a ``takeoff``), ``h > 0`` and
        ``tof > floor_tof`` as long means in the air (counted from the last command that
        put it on the floor). Stale or mixed state leaves the commands' word.
        """
        seen = self._state_verdict(time.monotonic())
        if seen is not None:
            self._airborne = seen
        return self._airborne

    @airborne.setter
    def airborne(self, value: bool) -> None:
        now = time.monotonic()
        if value:
            self._rose_at = now
        else:
            self._fell_at = now
        self._airborne = bool(value)

    def _on_state(self, record: StateRecord) -> None:
        if record.host != self.host or record.state is None:
            return
        s = record.state
        if s.h == 0 and s.tof <= self.floor_tof:
            kind = "floor"
        elif s.h > 0 and s.tof > self.floor_tof:
            kind = "flying"
        else:
            self._state_run = None
            return
        run = self._state_run
        first = run[1] if run is not None and run[0] == kind else record.monotonic
        self._state_run = (kind, first, record.monotonic)

    def _state_verdict(self, now: float) -> bool | None:
        """True (in the air) or False (on the floor) if fresh state says so for long enough, else ``None``."""
        run, receiver = self._state_run, self.receiver
        if run is None or receiver is None:
            return None
        kind, first, last = run
        if self.timebase.emulated(now - last) > receiver.stale_after:
            return None
        if kind == "floor":
            first = max(first, self._rose_at + self.timebase.wall(self.envelope.takeoff_time))
        else:
            first = max(first, self._fell_at)
        if last - first < self.timebase.wall(self.state_confirm):
            return None
        return kind == "flying"

    # ---------------------------------------------------------------- service
    def _service(self) -> None:
        def handle(data: bytes, addr) -> None:
            self._on_datagram(data, time.monotonic())

        wait = 0.05
        while not self._loop.stopping:
            if self._loop.wait(wait):
                drain(self._sock, handle)
            wait = self._service_keepalive(time.monotonic())

    def _keepalive_wall(self) -> float:
        """The keep-alive interval [wall s], enforced so that the drone never goes ``idle_land_time`` unattended."""
        limit = self.timebase.wall(self.envelope.idle_land_time)
        return max(0.005, min(self.timebase.wall(self.keepalive_interval), limit / 3.0, limit - KEEPALIVE_JITTER))

    def _suspect(self, p: _Pending) -> None:
        """``p`` timed out: its reply may still come until its late window ends. Caller holds ``_cv``."""
        p.state = _TIMEOUT
        p.expires = max(p.expires, p.deadline + self._late_wall())
        self._suspects.append(p)
        self._cv.notify_all()

    def _late_wall(self) -> float:
        return self.timebase.wall(self.late_window) + LATE_WALL_SLACK

    def _expire(self, now: float) -> None:
        """Forget suspects whose late window is over. Caller holds ``_cv``."""
        if not any(q.expires < now for q in self._suspects):
            return
        for q in self._suspects:
            if q.expires < now and q.state == _TIMEOUT and q.late_reply is None and not q.waited:
                self.never_answered.append(q.command.text)
        self._suspects = [q for q in self._suspects if q.expires >= now]

    def _on_datagram(self, data: bytes, t: float) -> None:
        reply = parse_reply(data)
        if reply is None:
            self.binary_dropped += 1
            return
        with self._cv:
            # a copy of the datagram just before it may be a duplicate: it accounts for no missing reply
            maybe_duplicate = reply.text == self._last_text and t - self._last_datagram <= self._gap_wall()
            self._last_datagram, self._last_text = t, reply.text
            self._expire(t)
            p, ka = self._pending, self._keepalive_pending
            for q in (p, ka):
                if q is not None and q.state == _WAITING and t > q.deadline:  # not noticed by its waiter yet
                    self._suspect(q)
            waiting = p is not None and p.state == _WAITING
            in_flight = p.command.text if waiting else None
            why = p.verdict(reply, t) if waiting else "unexpected"
            for_caller = waiting and why is None
            for_keepalive = ka is not None and ka.state == _WAITING and reply.fits(ka.command.spec)
            # a keep-alive goes out only beside a motion, which never gets a value: only an error fits both
            target = p if for_caller else ka if for_keepalive else None
            if target is not None:
                rivals = [q for q in self._suspects if q.could_send(reply)]
                if rivals:  # one of them may have sent it: the reply still missing is its or the target's
                    target.unconfirmed = True
                    q = rivals[0]
                    q.expires = max(q.expires, target.deadline + self._late_wall())
                    q.specs.append(target.command.spec)
                if for_caller and for_keepalive:  # the error may be the keep-alive's: the caller's may still come
                    target.unconfirmed = True
                    target.expires = target.deadline + self._late_wall()
                    self._suspects.append(target)
                target.reply, target.replied_at, target.state = reply, t, _DONE
                self._cv.notify_all()
                return
            late = next((q for q in self._suspects if q.could_send(reply)), None)
            if late is not None and not maybe_duplicate:
                self._suspects.remove(late)
                event = late.late_reply = DroppedReply(self.host, reply.text, t, "late", late.command.text, in_flight)
            else:
                event = DroppedReply(self.host, reply.text, t, why if waiting else "unexpected", None, in_flight)
            self.dropped.append(event)
            self._cv.notify_all()
        self._emit(event)

    def _service_keepalive(self, now: float) -> float:
        """Finish or send the keep-alive; the wall seconds until it needs looking at again."""
        if self._closed:
            return 0.1
        with self._cv:
            ka = self._keepalive_pending
            if ka is not None:
                if ka.state == _WAITING and now > ka.deadline:
                    self._suspect(ka)
                if ka.state == _WAITING:
                    return max(0.0, min(0.1, ka.deadline - now))
                if ka.reply is not None and ka.reply.kind is ReplyKind.VALUE:
                    self.last_battery = ka.reply.typed_value(ka.command.spec)
                self._keepalive_pending = None
                self._cv.notify_all()
        if not self.keepalive or self._interrupted:
            return 0.1
        due = self._last_send + self._keepalive_wall() - now
        if due > 0:
            return min(0.1, due)
        if not self.airborne:
            return 0.1
        with self._cv:
            p = self._pending
            if self._busy:  # beside the caller's command only when it is a motion that may have ended
                if p is None or p.state != _WAITING or not p.command.is_motion:
                    return 0.005
                if now < p.earliest:
                    return min(0.1, p.earliest - now)
            command = build("battery?")
            timeout = self.timebase.wall(self.timeouts.quick) + self.timeouts.wall_slack
            ka = _Pending(command, now, timeout, 0.0, keepalive=True)
            self._keepalive_pending = ka
            self._last_send = now
            self.keepalives_sent += 1
            try:
                self._sock.send(command.text.encode("ascii"))
            except OSError:
                pass
        return min(0.1, timeout)

    # ------------------------------------------------------------------ hooks
    def subscribe(self, callback: Callable[[object], object]) -> Callable[[], None]:
        """Call ``callback(event)`` with every :class:`CommandOutcome` and :class:`DroppedReply`.

        Called in the thread that produced the event (the caller's, or the client's
        service thread); returns a function that unsubscribes.
        """
        self._listeners = (*self._listeners, callback)

        def cancel() -> None:
            self._listeners = tuple(c for c in self._listeners if c is not callback)
        return cancel

    def _emit(self, event: object) -> None:
        for callback in self._listeners:
            try:
                callback(event)
            except Exception:  # a broken listener must not break flying
                pass

    # ---------------------------------------------------------------- sending
    def _check_open(self) -> None:
        if self._closed:
            raise ClientClosedError(f"drone {self.host}: the client is closed")

    def _gap_wall(self) -> float:
        return self.timebase.wall(self.command_gap, floor=0.02)

    def _settle(self, command: Command) -> None:
        """Wait for a quiet gap after the last datagram, for late replies after a timeout, and for the keep-alive.

        Returns with :attr:`_busy` set (no keep-alive starts until the command is in flight).
        """
        gap = self._gap_wall()
        window = self.timebase.wall(self.settle_window) + self.timeouts.wall_slack
        with self._cv:
            while True:
                now = time.monotonic()
                left = self._last_datagram + gap - now
                if left > 0:
                    self._cv.wait(left)
                    continue
                self._expire(now)
                late = [q for q in self._suspects if q.state == _TIMEOUT and not q.waited]
                retry = _retryable(command) and all(q.command.name == command.name for q in late)
                if late and not retry:
                    deadline = now + window
                    while any(q in self._suspects for q in late) and (left := deadline - time.monotonic()) > 0:
                        self._cv.wait(left)
                    for q in late:
                        q.waited = True
                        if q in self._suspects:
                            self.never_answered.append(q.command.text)
                    continue  # a late reply may just have come: wait for the quiet gap again
                ka = self._keepalive_pending
                if ka is not None:  # let the keep-alive finish, so that two reads are never in flight
                    self._cv.wait(max(0.002, min(0.1, ka.deadline - now + 0.002)))
                    continue
                self._busy = True
                return

    def _timeout_for(self, command: Command) -> float:
        height = None
        if command.name == "land" and self.receiver is not None:
            last = self.receiver.latest(self.host)
            if last is not None and not self.receiver.is_stale(self.host):
                height = float(last.state.h) + 20.0
        return self.timeouts.for_command(command, self.envelope, self.speed, height)

    def send(self, command: str | Command, timeout: float | None = None, *, attempt: int = 1) -> CommandOutcome:
        """Send one command and wait for its reply; never re-sent, never raises for the drone's answer.

        What is guaranteed. The Tello's replies carry no sequence number, so a reply can be
        told from an earlier command's only by its kind (a value for a read, ``ok`` or an
        error otherwise) and its time. A command that timed out stays *outstanding* for
        :attr:`late_window` emulated seconds after its timeout (plus 0.5 wall s); a reply
        that arrives while an outstanding command could have sent it is credited to the
        command in flight (if it fits) with ``unconfirmed=True``, and one outstanding
        reply is then counted as still missing: either that command's or this one's. An
        outcome with ``unconfirmed=False`` and a reply is this command's own reply,
        provided that every reply arrives within :attr:`late_window` after its command's
        timeout and that a duplicated reply follows its original within
        :attr:`command_gap` (the emulator's faults with their default delays, and a real
        Tello, do both). A reply is never taken for a command sent after it arrived, nor
        an ``ok`` for a motion sooner than the motion can take. A ``TIMEOUT`` says
        nothing about whether the drone acted: read the state stream.

        Parameters
        ----------
        command : str or Command
            The command (``"forward 100"``); checked against the SDK ranges first.
        timeout : float, optional
            Emulated seconds to wait; default from :attr:`timeouts`.

        Returns
        -------
        CommandOutcome
            ``OK`` (``ok`` or a read answer, typed in ``value``), ``ERROR`` (the reply says
            which), ``TIMEOUT`` (nothing in time; not re-sent) or ``SENT`` (``rc``);
            ``unconfirmed`` as above.

        Raises
        ------
        CommandError
            If the command is unknown or an argument is out of range: nothing is sent.
        ClientClosedError
            If the client is closed.
        """
        cmd = command if isinstance(command, Command) else parse_command(command)
        if cmd.name == "emergency":
            return self.emergency()
        self._check_open()
        with self._slot:
            self._check_open()
            self._interrupted = False
            try:
                self._settle(cmd)
                if not cmd.expects_reply:
                    return self._send_unanswered(cmd)
                p, was_airborne = self._send_and_wait(cmd, timeout, attempt)
            finally:
                with self._cv:
                    self._busy = False
        outcome = self._outcome(p)
        self._after(cmd, outcome, was_airborne)
        self.outcomes.append(outcome)
        self._emit(outcome)
        return outcome

    def _send_and_wait(self, cmd: Command, timeout: float | None, attempt: int) -> tuple[_Pending, bool]:
        wait = self._timeout_for(cmd) if timeout is None else float(timeout)
        wall = self.timebase.wall(wait) + self.timeouts.wall_slack
        earliest = self.timebase.wall(0.5 * self.envelope.min_duration(cmd))
        was_airborne = self._airborne
        if cmd.name == "takeoff":
            self.airborne = True  # from now on it may be in the air, whatever the reply
        sent_at = time.monotonic()
        p = _Pending(cmd, sent_at, wall, earliest, attempt=attempt)
        with self._cv:
            self._pending = p
        try:
            self._last_send = sent_at
            self._sock.send(cmd.text.encode("ascii"))
            with self._cv:
                while p.state == _WAITING:
                    left = p.deadline - time.monotonic()
                    if left <= 0:
                        self._suspect(p)
                        break
                    self._cv.wait(left)
                self._pending = None
        except BaseException:  # KeyboardInterrupt while waiting: the reply may still come
            with self._cv:
                if p.state == _WAITING:
                    self._suspect(p)
                self._pending = None
            self._interrupted = True  # no keep-alive until the caller acts again
            raise
        return p, was_airborne

    def _outcome(self, p: _Pending) -> CommandOutcome:
        if p.state == _DONE:
            status = Status.OK if p.reply.ok else Status.ERROR
            value = p.reply.typed_value(p.command.spec) if p.command.is_read else None
        else:
            status, value = Status.TIMEOUT, None
        done = p.state == _DONE
        return CommandOutcome(self.host, p.command.text, status, p.reply if done else None, value,
                              p.sent_at, p.replied_at if done else None, p.timeout, self.time_scale,
                              p.attempt, unconfirmed=done and p.unconfirmed)

    def _after(self, cmd: Command, outcome: CommandOutcome, was_airborne: bool) -> None:
        """What the reply says of the drone; a reply that may be another command's changes nothing risky."""
        reply, sure = outcome.reply, not outcome.unconfirmed
        if reply is not None and reply.kind is ReplyKind.MOTOR_STOP:
            if sure:
                self.airborne = False
        elif cmd.name == "takeoff" and outcome.status is Status.ERROR:
            if sure and not was_airborne:
                self._airborne = False
        elif cmd.name == "land" and outcome.ok:
            if sure:
                self.airborne = False
        elif cmd.name == "speed" and outcome.ok:
            new = float(cmd.args[0])
            self.speed = new if sure else min(self.speed, new)  # timeouts sized for the slower one
        elif cmd.name == "battery?" and outcome.ok:
            self.last_battery = outcome.value

    def _send_unanswered(self, cmd: Command) -> CommandOutcome:
        now = time.monotonic()
        self._last_send = now
        self._sock.send(cmd.text.encode("ascii"))
        outcome = CommandOutcome(self.host, cmd.text, Status.SENT, None, None, now, None, 0.0, self.time_scale)
        self.outcomes.append(outcome)
        self._emit(outcome)
        return outcome

    def read(self, command: str, retries: int | None = None) -> CommandOutcome:
        """Send a read (``"battery?"``), retrying it on timeout up to ``retries`` times."""
        cmd = parse_command(command)
        if not _retryable(cmd):
            raise InvalidInputError(f"drone {self.host}: {command!r} is not a read; only reads are retried")
        retries = self.read_retries if retries is None else retries
        outcome = self.send(cmd)
        for attempt in range(2, retries + 2):
            if not outcome.timed_out:
                break
            outcome = self.send(cmd, attempt=attempt)
        return outcome

    def wait_late_reply(self, timeout: float) -> DroppedReply | None:
        """Wait up to ``timeout`` emulated s for the late reply of the last timed-out command.

        Returns the late reply (now credited to that command, not to any other), or
        ``None`` if none came (or no command is waiting for one).
        """
        deadline = time.monotonic() + self.timebase.wall(timeout)
        with self._cv:
            timed_out = [q for q in self._suspects if q.state == _TIMEOUT]
            if not timed_out:
                return None
            target = next((q for q in reversed(timed_out) if not q.keepalive), timed_out[-1])
            while target.late_reply is None and (left := deadline - time.monotonic()) > 0:
                self._cv.wait(left)
            return target.late_reply

    @property
    def outstanding(self) -> list[str]:
        """Commands whose reply may still come (within their late window), oldest first."""
        with self._cv:
            self._expire(time.monotonic())
            return [q.command.text for q in self._suspects]

    # ------------------------------------------------------------ typed helpers
    def connect(self, wait_for_state: bool = True, attempts: int = 3) -> CommandOutcome:
        """Enter SDK mode (``command``, retried: it moves nothing) and wait for the first state line."""
        outcome = self.read("command", retries=attempts - 1)
        if outcome.ok and wait_for_state and self.receiver is not None:
            self.receiver.wait_for_state(self.host, timeout=2.0, after=outcome.sent_at)
        return outcome

    def takeoff(self) -> CommandOutcome:
        return self.send("takeoff")

    def land(self) -> CommandOutcome:
        return self.send("land")

    def move(self, direction: str, cm: int) -> CommandOutcome:
        """``up/down/left/right/forward/back`` by ``cm`` (20–500)."""
        return self.send(build(direction, (cm,)))

    def up(self, cm: int) -> CommandOutcome:
        return self.move("up", cm)

    def down(self, cm: int) -> CommandOutcome:
        return self.move("down", cm)

    def left(self, cm: int) -> CommandOutcome:
        return self.move("left", cm)

    def right(self, cm: int) -> CommandOutcome:
        return self.move("right", cm)

    def forward(self, cm: int) -> CommandOutcome:
        return self.move("forward", cm)

    def back(self, cm: int) -> CommandOutcome:
        return self.move("back", cm)

    def cw(self, degrees: int) -> CommandOutcome:
        return self.send(build("cw", (degrees,)))

    def ccw(self, degrees: int) -> CommandOutcome:
        return self.send(build("ccw", (degrees,)))

    def go(self, x: int, y: int, z: int, speed: int) -> CommandOutcome:
        """Fly to (x, y, z) cm in the body frame (x forward, y left, z up) at ``speed`` cm/s."""
        return self.send(build("go", (x, y, z, speed)))

    def set_speed(self, cm_s: int) -> CommandOutcome:
        return self.send(build("speed", (cm_s,)))

    def rc(self, a: int, b: int, c: int, d: int) -> CommandOutcome:
        """Joystick (never answered): left/right, forward/back, up/down, yaw, each −100..100."""
        return self.send(build("rc", (a, b, c, d)))

    def mission_pads(self, on: bool = True, direction: int | None = None) -> CommandOutcome:
        """``mon``/``moff``, then ``mdirection`` if given."""
        outcome = self.send("mon" if on else "moff")
        if on and direction is not None and outcome.ok:
            outcome = self.send(build("mdirection", (direction,)))
        return outcome

    def set_station_mode(self, ssid: str, password: str) -> CommandOutcome:
        """``ap SSID PASSWORD``: the drone reboots and joins the router (station mode)."""
        return self.send(build("ap", (ssid, password)))

    def _value(self, command: str):
        outcome = self.read(command)
        if not outcome.ok:
            raise TelloCommandError(outcome)
        return outcome.value

    def battery(self) -> int:
        """Battery charge [%] (raises TelloCommandError if the drone does not answer)."""
        return self._value("battery?")

    def current_speed(self) -> float:
        """Speed of moves [cm/s]."""
        return self._value("speed?")

    def flight_time(self) -> int:
        """Motor-on time [s]."""
        return self._value("time?")

    def wifi_snr(self) -> int:
        return self._value("wifi?")

    def sdk_version(self) -> int:
        return self._value("sdk?")

    def serial_number(self) -> str:
        return self._value("sn?")

    def emergency(self) -> CommandOutcome:
        """Stop the motors at once. Sent even while another command is in flight; not answered."""
        self._check_open()
        now = time.monotonic()
        self._sock.send(b"emergency")
        self.airborne = False
        outcome = CommandOutcome(self.host, "emergency", Status.SENT, None, None, now, None, 0.0, self.time_scale)
        self.outcomes.append(outcome)
        self._emit(outcome)
        return outcome

    def stop(self) -> CommandOutcome:
        """Hover where it is at once (``stop``); accepted at any time, also during a motion.

        With no command of the caller in flight it is sent like any command and its ``ok``
        awaited (``OK``). While one is in flight (a motion), ``stop`` goes out at once beside
        it, as :meth:`emergency` does, and the outcome is ``SENT``: the drone ends the motion,
        answers it ``forced stop`` and answers ``stop`` with ``ok``, which the motion's wait
        drops (or, if it comes first, takes: a motion ``ok`` after a ``stop`` says nothing
        about the motion). Either way a listener (:meth:`subscribe`) sees the ``stop`` outcome.
        """
        self._check_open()
        cmd = build("stop")
        if not self._slot.acquire(blocking=False):
            return self._send_unanswered(cmd)
        try:
            self._check_open()
            try:
                self._settle(cmd)
                p, was_airborne = self._send_and_wait(cmd, None, 1)
            finally:
                with self._cv:
                    self._busy = False
        finally:
            self._slot.release()
        outcome = self._outcome(p)
        self._after(cmd, outcome, was_airborne)
        self.outcomes.append(outcome)
        self._emit(outcome)
        return outcome

    def land_safely(self, attempts: int = 4) -> CommandOutcome:
        """Land, and make sure of it with the state stream.

        ``land`` is sent again only when the drone is known to be still in the air: after
        an ``error`` reply (it was finishing an action), a timeout while its fresh state
        still shows height, or an ``unconfirmed`` ``ok`` (it may be an earlier command's)
        after which the state does not show the floor within the landing's nominal time.
        ``error Motor stop`` means it is on the ground already; a timeout with stale state
        means it cannot be reached, and nothing more is sent.
        """
        outcome = self.land()
        for attempt in range(attempts):
            kind = outcome.reply.kind if outcome.reply is not None else None
            if outcome.ok and outcome.unconfirmed and self._wait_floor():
                self.airborne = False
                return outcome
            sure = not outcome.unconfirmed
            if (outcome.ok and sure) or (kind is ReplyKind.MOTOR_STOP and sure) or (
                    outcome.timed_out and self._on_ground()):
                self.airborne = False
                return outcome
            if attempt == attempts - 1 or ((outcome.timed_out or outcome.ok) and self.state_is_stale()):
                return outcome
            if not outcome.timed_out:
                time.sleep(self.timebase.wall(0.5))
            outcome = self.land()
        return outcome

    def _wait_floor(self) -> bool:
        """Wait up to a landing's nominal time (plus 2 s) for fresh state on the floor."""
        if self.receiver is None:
            return False
        last = self.receiver.latest(self.host)
        height = float(last.state.h) if last is not None else 300.0
        deadline = time.monotonic() + self.timebase.wall(self.envelope.land_duration(height) + 2.0)
        while not self._on_ground():
            if time.monotonic() > deadline or self.state_is_stale():
                return False
            self.receiver.wait_for_state(self.host, timeout=0.5, after=time.monotonic())
        return True

    def _on_ground(self) -> bool:
        """Fresh state on the floor (the last line, or :attr:`state_confirm` of them)."""
        if self.receiver is None:
            return False
        if self._state_verdict(time.monotonic()) is False:
            return True
        last = self.receiver.latest(self.host)
        return (last is not None and not self.receiver.is_stale(self.host) and last.state.h == 0
                and last.state.tof <= self.floor_tof)

    # ----------------------------------------------------------------- state
    def latest_state(self) -> StateRecord | None:
        """The last state line of this drone (``None`` without a receiver or before the first)."""
        return None if self.receiver is None else self.receiver.latest(self.host)

    def state_history(self) -> list[StateRecord]:
        """Every state line of this drone, oldest first, with receive times."""
        return [] if self.receiver is None else self.receiver.history(self.host)

    def state_is_stale(self, max_age: float | None = None) -> bool:
        return True if self.receiver is None else self.receiver.is_stale(self.host, max_age)

    # ------------------------------------------------------------- lifecycle
    @property
    def closed(self) -> bool:
        return self._closed

    def close(self, land: bool | None = None) -> None:
        """Land if airborne (``land_on_exit``), then close the sockets and stop the thread (idempotent)."""
        if self._closed:
            return
        if (self.land_on_exit if land is None else land) and self.airborne:
            try:
                self.land_safely()
            except KeyboardInterrupt:
                self.emergency()
                self._shutdown()
                raise
        self._shutdown()

    def _shutdown(self) -> None:
        if self._closed:
            return
        self._closed = True
        if self._state_sub is not None:
            self._state_sub.cancel()
        self._loop.stop(self._thread, [self._sock])
        if self._owns_receiver and self.receiver is not None:
            self.receiver.close()
        registry.unregister(self)

    def __enter__(self) -> Tello:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
