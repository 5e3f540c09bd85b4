"""The package's own Tello SDK 2.0 client for one drone.

:class:`Tello` owns one UDP socket connected to the drone's port 8889 and keeps one
command in flight at a time. What it does differently from djitellopy, on purpose:

* **No blind re-send.** A motion that times out is reported as a typed
  :class:`~uavplan.tello.outcome.CommandOutcome` with ``Status.TIMEOUT`` and is never
  sent again by the client; the caller decides with the state stream in hand. Reads (and
  ``command``) may be retried: they move nothing.
* **A late reply is credited to nothing.** The SDK's replies carry no sequence number,
  so the client matches a reply to the command in flight only if it fits (a read expects
  a value of its type, any other command ``ok`` or an error), arrives before the
  timeout, and, for ``ok`` to a motion, no sooner than the action can take
  (:meth:`FlightEnvelope.min_duration <uavplan.sdk.envelope.FlightEnvelope.min_duration>`).
  After a timeout, the next command waits up to ``late_window`` (emulated s) for the late
  reply to come in and be dropped, so that it is not taken for the next command's reply;
  a reply later than timeout + ``late_window`` that looks exactly like the next
  command's reply cannot be told apart by any client. Dropped datagrams are kept in
  :attr:`Tello.dropped` with the reason; binary ones are counted in
  :attr:`Tello.binary_dropped`.
* **Timeouts sized to the action** (:class:`TimeoutPolicy`): a ``forward 500`` at 10 cm/s
  waits about 78 s, a read 1 s; all in emulated seconds, scaled by ``time_scale``.
* **Keep-alive**: while the drone is in the air and the caller sends nothing, a
  ``battery?`` read is sent every ``keepalive_interval`` s (the drone lands by itself
  after 15 s without a command).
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
from collections import deque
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
        *Wall* seconds added to every timeout and to the late window, so that a busy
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
    __slots__ = ("attempt", "command", "deadline", "earliest", "keepalive", "late_reply", "replied_at", "reply",
                 "sent_at", "state", "timeout")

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

    def verdict(self, reply: Reply, t: float) -> str | None:
        """``None`` if ``reply`` at ``t`` can be this command's reply, else why not."""
        if not reply.fits(self.command.spec):
            return "does not fit"
        if reply.ok and t < self.earliest:
            return "too early"
        return None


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
        Send a read every ``keepalive_interval`` emulated s while airborne and idle.
    timeouts : TimeoutPolicy
    envelope : FlightEnvelope
        Timings used to size timeouts (the emulator's, for an emulated drone).
    late_window : float
        After a timeout, how long the next command waits for the late reply [emulated s].
    command_gap : float
        Quiet time after a reply before the next command [emulated s] (duplicates land in it).
    read_retries : int
        Extra attempts of a read that timed out.
    land_on_exit : bool
        Land an airborne drone on :meth:`close` and when leaving the ``with`` block.
    """

    _close_order = 0

    def __init__(self, host: str | tuple[str, int], *, port: int = COMMAND_PORT, time_scale: float = 1.0,
                 state_receiver: StateReceiver | None = None, state_port: int | None = STATE_PORT,
                 local_ip: str | None = None, allow_network: bool = False, keepalive: bool = True,
                 keepalive_interval: float = 5.0, timeouts: TimeoutPolicy | None = None,
                 envelope: FlightEnvelope | None = None, late_window: float = 3.0, command_gap: float = 0.1,
                 read_retries: int = 2, land_on_exit: bool = True) -> None:
        ip, port = _host_port(host, port)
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
        self.command_gap = float(command_gap)
        self.read_retries = int(read_retries)
        self.land_on_exit = land_on_exit
        #: every outcome of a command sent by the caller, in order (keep-alives not included)
        self.outcomes: list[CommandOutcome] = []
        #: every reply datagram credited to no command
        self.dropped: list[DroppedReply] = []
        #: commands that timed out and whose reply never came within the late window
        self.never_answered: list[str] = []
        #: binary (non-text) datagrams received and dropped
        self.binary_dropped = 0
        self.keepalives_sent = 0
        self.last_battery: int | None = None
        self.speed = self.envelope.default_speed
        self.airborne = False
        self._interrupted = False
        self._listeners: tuple[Callable[[object], object], ...] = ()
        self._outstanding: deque[_Pending] = deque()
        self._pending: _Pending | None = None
        self._keepalive_pending: _Pending | None = None
        self._slot = threading.Lock()  # one command in flight
        self._cv = threading.Condition(threading.Lock())
        self._last_datagram = 0.0
        self._last_send = time.monotonic()
        self._closed = False
        self._owns_receiver = False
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

    # ---------------------------------------------------------------- service
    def _service(self) -> None:
        def handle(data: bytes, addr) -> None:
            self._on_datagram(data, time.monotonic())

        while not self._loop.stopping:
            if self._loop.wait(self._service_timeout()):
                drain(self._sock, handle)
            self._service_keepalive(time.monotonic())

    def _service_timeout(self) -> float:
        ka = self._keepalive_pending
        if ka is not None:
            return max(0.0, min(0.1, ka.deadline - time.monotonic()))
        return min(0.1, self.timebase.wall(self.keepalive_interval, floor=0.01))

    def _on_datagram(self, data: bytes, t: float) -> None:
        reply = parse_reply(data)
        if reply is None:
            self.binary_dropped += 1
            return
        event: object = None
        with self._cv:
            self._last_datagram = t
            p = self._pending
            in_flight = None
            why = "unexpected"
            if p is not None and p.state == _WAITING:
                in_flight = p.command.text
                if t <= p.deadline:
                    why = p.verdict(reply, t)
                    if why is None:
                        p.reply, p.replied_at, p.state = reply, t, _DONE
                        self._cv.notify_all()
                        return
                else:  # the caller has not noticed the timeout yet
                    p.state = _TIMEOUT
                    self._outstanding.append(p)
            late = next((q for q in self._outstanding if reply.fits(q.command.spec)), None)
            if late is not None:
                self._outstanding.remove(late)
                event = late.late_reply = DroppedReply(self.host, reply.text, t, "late", late.command.text, in_flight)
            else:
                event = DroppedReply(self.host, reply.text, t, why, None, in_flight)
            self.dropped.append(event)
            self._cv.notify_all()
        self._emit(event)

    def _service_keepalive(self, now: float) -> None:
        ka = self._keepalive_pending
        if ka is not None:
            with self._cv:
                if ka.state == _WAITING and now > ka.deadline:
                    ka.state = _TIMEOUT
                    self._outstanding.append(ka)
                if ka.state == _WAITING:
                    return
                if ka.reply is not None:
                    self.last_battery = ka.reply.typed_value(ka.command.spec)
                if self._pending is ka:
                    self._pending = None
            self._keepalive_pending = None
            self._slot.release()
            return
        if not (self.keepalive and self.airborne and not self._interrupted and not self._closed):
            return
        if now - self._last_send < self.timebase.wall(self.keepalive_interval, floor=0.02):
            return
        if not self._slot.acquire(blocking=False):
            return
        command = build("battery?")
        timeout = self.timebase.wall(self.timeouts.quick) + self.timeouts.wall_slack
        ka = _Pending(command, now, timeout, 0.0, keepalive=True)
        with self._cv:
            self._pending = ka
        self._keepalive_pending = ka
        self._last_send = now
        self.keepalives_sent += 1
        try:
            self._sock.send(command.text.encode("ascii"))
        except OSError:
            pass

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

    def _settle(self, command: Command) -> None:
        """Wait for a quiet gap after the last datagram, and for late replies after a timeout."""
        gap = self.timebase.wall(self.command_gap, floor=0.02)
        window = self.timebase.wall(self.late_window) + self.timeouts.wall_slack
        with self._cv:
            while True:
                left = self._last_datagram + gap - time.monotonic()
                if left > 0:
                    self._cv.wait(left)
                    continue
                retry = _retryable(command) and all(q.command.name == command.name for q in self._outstanding)
                if not self._outstanding or retry:
                    return
                deadline = time.monotonic() + window
                while self._outstanding and (left := deadline - time.monotonic()) > 0:
                    self._cv.wait(left)
                self.never_answered.extend(q.command.text for q in self._outstanding)
                self._outstanding.clear()

    def _timeout_for(self, command: Command) -> float:
        height = None
        if command.name == "land" and self.receiver is not None:
            last = self.receiver.latest(self.host)
            if last is not None and not self.receiver.is_stale(self.host):
                height = float(last.state.h) + 20.0
        return self.timeouts.for_command(command, self.envelope, self.speed, height)

    def send(self, command: str | Command, timeout: float | None = None, *, attempt: int = 1) -> CommandOutcome:
        """Send one command and wait for its reply; never re-sent, never raises for the drone's answer.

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
            which), ``TIMEOUT`` (nothing in time; not re-sent) or ``SENT`` (``rc``).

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
            self._settle(cmd)
            if not cmd.expects_reply:
                return self._send_unanswered(cmd)
            wait = self._timeout_for(cmd) if timeout is None else float(timeout)
            wall = self.timebase.wall(wait) + self.timeouts.wall_slack
            earliest = self.timebase.wall(0.5 * self.envelope.min_duration(cmd))
            was_airborne = self.airborne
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
                            p.state = _TIMEOUT
                            self._outstanding.append(p)
                            break
                        self._cv.wait(left)
                    self._pending = None
            except BaseException:  # KeyboardInterrupt while waiting: the reply may still come
                with self._cv:
                    if p.state == _WAITING:
                        p.state = _TIMEOUT
                        self._outstanding.append(p)
                    self._pending = None
                self._interrupted = True  # no keep-alive until the caller acts again
                raise
        outcome = self._outcome(p)
        self._after(cmd, outcome, was_airborne)
        self.outcomes.append(outcome)
        self._emit(outcome)
        return outcome

    def _outcome(self, p: _Pending) -> CommandOutcome:
        if p.state == _DONE:
            status = Status.OK if p.reply.ok else Status.ERROR
            value = p.reply.typed_value(p.command.spec) if p.command.is_read else None
        else:
            status, value = Status.TIMEOUT, None
        return CommandOutcome(self.host, p.command.text, status, p.reply if p.state == _DONE else None, value,
                              p.sent_at, p.replied_at if p.state == _DONE else None, p.timeout, self.time_scale,
                              p.attempt)

    def _after(self, cmd: Command, outcome: CommandOutcome, was_airborne: bool) -> None:
        reply = outcome.reply
        if reply is not None and reply.kind is ReplyKind.MOTOR_STOP:
            self.airborne = False
        elif cmd.name == "takeoff" and outcome.status is Status.ERROR:
            self.airborne = was_airborne
        elif cmd.name == "land" and outcome.ok:
            self.airborne = False
        elif cmd.name == "speed" and outcome.ok:
            self.speed = float(cmd.args[0])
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
            if not self._outstanding:
                return None
            target = self._outstanding[-1]
            while target.late_reply is None and (left := deadline - time.monotonic()) > 0:
                self._cv.wait(left)
            return target.late_reply

    @property
    def outstanding(self) -> list[str]:
        """Commands that timed out and may still be answered late."""
        with self._cv:
            return [q.command.text for q in self._outstanding]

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

    def land_safely(self, attempts: int = 4) -> CommandOutcome:
        """Land, and make sure of it with the state stream.

        ``land`` is sent again only when the drone is known to be still in the air: after
        an ``error`` reply (it was finishing an action), or a timeout while its fresh state
        still shows height. ``error Motor stop`` means it is on the ground already; a
        timeout with stale state means it cannot be reached, and nothing more is sent.
        """
        outcome = self.land()
        for attempt in range(attempts):
            kind = outcome.reply.kind if outcome.reply is not None else None
            if outcome.ok or kind is ReplyKind.MOTOR_STOP or (outcome.timed_out and self._on_ground()):
                self.airborne = False
                return outcome
            if attempt == attempts - 1 or (outcome.timed_out and self.state_is_stale()):
                return outcome
            if not outcome.timed_out:
                time.sleep(self.timebase.wall(0.5))
            outcome = self.land()
        return outcome

    def _on_ground(self) -> bool:
        if self.receiver is None:
            return False
        last = self.receiver.latest(self.host)
        return last is not None and not self.receiver.is_stale(self.host) and last.state.h == 0 and last.state.tof <= 10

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
        self._loop.stop(self._thread, [self._sock])
        if self._owns_receiver and self.receiver is not None:
            self.receiver.close()
        registry.unregister(self)

    def __enter__(self) -> Tello:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
