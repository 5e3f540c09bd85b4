"""A scripted Tello for tests: a real UDP peer on 127.0.0.x speaking the SDK's text protocol.

Unlike the emulator's random or forced faults, every command can be given its own
:class:`Act`: drop its reply, answer something else, not fly it at all, or stop the state
stream for a while from the moment it arrives (the stream then resumes with the pose the
drone has by then, after the motion if it was flown). It answers ``command``, ``speed x``,
``takeoff``, ``land``, the moves, ``cw``/``ccw``, ``go`` and ``battery?``, and sends a state
line every 0.1 emulated s to the state port of whoever sent ``command``, from its own
address (the client's receiver sorts state by sender IP).

The motion is the SDK's as the package models it (:mod:`uavplan.sdk.kinematics`, the
timings of :class:`~uavplan.sdk.envelope.FlightEnvelope`), so a mission's expected times
fit it. The take-off frame is the peer's frame at power-on (heading 0, x forward, y left,
z up, in cm); velocities are sent in the SDK's signs (``vgx`` negative flying forward).

>>> with ScriptedPeer("127.0.0.41", time_scale=20.0) as peer:
...     peer.port > 0, peer.received
(True, [])
"""

from __future__ import annotations

import heapq
import itertools
import math
import socket
import threading
import time
from contextlib import contextmanager
from dataclasses import dataclass

from uavplan.sdk.commands import MOVES, parse_command
from uavplan.sdk.envelope import FlightEnvelope
from uavplan.sdk.kinematics import Pose, Profile, Segment, body_to_frame, hold, line, turn
from uavplan.sdk.state import TelloState, format_state, sdk_velocity

_BODY = {"forward": (1, 0, 0), "back": (-1, 0, 0), "left": (0, 1, 0), "right": (0, -1, 0), "up": (0, 0, 1),
         "down": (0, 0, -1)}


@dataclass(frozen=True)
class Act:
    """What the peer does with one command.

    Attributes
    ----------
    reply : bool or str
        ``True``: the normal reply (``ok`` when the action ends); ``False``: none (lost);
        a string: that reply ``delay_s`` after the command arrives (``"error Not joystick"``),
        the command not flown.
    delay_s : float
        When a string reply is sent [emulated s after the command arrives].
    fly : bool
        Carry the command out (``False``: as if it never arrived, though it is counted).
    state_gap_s : float
        Send no state line for this long from the command's arrival [emulated s].
    """

    reply: bool | str = True
    delay_s: float = 0.0
    fly: bool = True
    state_gap_s: float = 0.0


class ScriptedPeer:
    """One scripted drone on ``ip`` (a free command port, :attr:`port`).

    Parameters
    ----------
    ip : str
        A loopback address (127.0.0.x).
    time_scale : float
        Emulated seconds per wall second (the client's).
    state_period : float
        Between state lines [emulated s].
    latency : float
        From an action's end (or a command's arrival) to its reply [emulated s].
    """

    def __init__(self, ip: str, *, time_scale: float = 1.0, state_period: float = 0.1, latency: float = 0.04,
                 envelope: FlightEnvelope | None = None) -> None:
        if not ip.startswith("127."):
            raise ValueError(f"scripted peer: {ip} is not a loopback address")
        self.ip = ip
        self.time_scale = float(time_scale)
        self.state_period = float(state_period)
        self.latency = float(latency)
        self.env = envelope or FlightEnvelope()
        self.state_port: int | None = None  # the client's state receiver (set before `command`)
        #: (emulated time, command) of every datagram received, in order
        self.received: list[tuple[float, str]] = []
        #: commands carried out
        self.flown: list[str] = []
        #: (emulated time, reply) of every reply sent
        self.replies: list[tuple[float, str]] = []
        self.errors: list[str] = []
        self._script: dict[tuple[str, int], Act] = {}
        self._count: dict[str, int] = {}
        self._segment: Segment = hold(0.0, Pose())
        self._airborne = False
        self._sdk = False
        self._speed = self.env.default_speed
        self._gap_until = -math.inf
        self._peer: tuple[str, int] | None = None
        self._heap: list = []
        self._seq = itertools.count()
        self._lock = threading.Lock()
        self._start = time.monotonic()
        self._cmd = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self._cmd.bind((ip, 0))
        self._cmd.settimeout(0.005)
        self._state = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self._state.bind((ip, 0))
        self.port = self._cmd.getsockname()[1]
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name=f"uavplan-test-peer-{ip}", daemon=True)
        self._thread.start()

    # ------------------------------------------------------------ scripting
    def script(self, command: str, act: Act, nth: int = 1) -> None:
        """Do ``act`` with the ``nth`` arrival of ``command`` (the exact text)."""
        with self._lock:
            self._script[(command, nth)] = act

    def now(self) -> float:
        """Emulated seconds since the peer started."""
        return (time.monotonic() - self._start) * self.time_scale

    def pose(self) -> Pose:
        """The nominal pose now [cm, degrees]."""
        with self._lock:
            return self._segment.at(self.now()).pose

    def count(self, command: str) -> int:
        """How many times ``command`` arrived."""
        return sum(1 for _, c in self.received if c == command)

    @property
    def airborne(self) -> bool:
        return self._airborne

    # ------------------------------------------------------------ the loop
    def _run(self) -> None:
        next_state = self.now()
        while not self._stop.is_set():
            try:
                data, peer = self._cmd.recvfrom(2048)
            except (TimeoutError, BlockingIOError):
                data = None
            except OSError:
                return
            try:
                if data is not None:
                    self._on_command(data.decode("ascii", "replace").strip(), peer)
                now = self.now()
                while self._heap and self._heap[0][0] <= now:
                    _, _, text = heapq.heappop(self._heap)
                    self._reply(text)
                if now >= next_state:
                    self._send_state(now)
                    next_state = max(next_state + self.state_period, now - 1.0)
            except Exception as exc:  # a bug of the peer: tests assert errors == []
                self.errors.append(f"{type(exc).__name__}: {exc}")

    def _reply(self, text: str) -> None:
        if self._peer is not None:
            self._cmd.sendto(text.encode("ascii"), self._peer)
            self.replies.append((self.now(), text))

    def _answer(self, text: str, at: float) -> None:
        heapq.heappush(self._heap, (at, next(self._seq), text))

    def _on_command(self, text: str, peer: tuple[str, int]) -> None:
        now = self.now()
        self._peer = peer
        self.received.append((now, text))
        with self._lock:
            n = self._count[text] = self._count.get(text, 0) + 1
            act = self._script.get((text, n), Act())
        if act.state_gap_s > 0:
            self._gap_until = max(self._gap_until, now + act.state_gap_s)
        if isinstance(act.reply, str):
            self._answer(act.reply, now + act.delay_s + self.latency)
            return
        if not act.fly:
            return
        done = self._carry_out(text, now)
        if done is not None and act.reply:
            self._answer(done[0], done[1] + self.latency)

    def _carry_out(self, text: str, now: float) -> tuple[str, float] | None:
        """Start ``text``; the reply and when it is due (``None``: not answered)."""
        cmd = parse_command(text)
        name, args = cmd.name, cmd.args
        if name == "command":
            self._sdk = True
            return "ok", now
        if name == "battery?":
            return "87", now
        if name == "speed":
            self._speed = float(args[0])
            return "ok", now
        if not self._sdk:
            return None
        with self._lock:
            here = self._segment.at(now).pose
            if name == "takeoff":
                if self._airborne:
                    return "error", now
                climb = Profile.fit(self.env.takeoff_height, self.env.takeoff_time - self.env.spinup_time)
                seg = line(now, here, (here.x, here.y, self.env.takeoff_height), 0.0, 0.0,
                           delay=self.env.spinup_time, profile=climb)
                self._airborne = True
            elif not self._airborne:
                return "error Motor stop", now
            elif name == "land":
                seg = line(now, here, (here.x, here.y, 0.0), self.env.land_speed, self.env.accel,
                           tail=self.env.land_tail)
                self._airborne = False
            elif name in ("cw", "ccw"):
                seg = turn(now, here, args[0] if name == "cw" else -args[0], self.env.yaw_rate, self.env.yaw_accel)
            elif name in MOVES or name == "go":
                f, left, up = (c * args[0] for c in _BODY[name]) if name in MOVES else args[:3]
                dx, dy = body_to_frame(here.yaw, f, left)
                z = max(here.z + up, min(here.z, self.env.min_height)) if up < 0 else here.z + up
                speed = args[3] if name == "go" else self._speed
                seg = line(now, here, (here.x + dx, here.y + dy, z), speed, self.env.accel)
            else:
                return "error", now
            self._segment = seg
            self.flown.append(text)
            return "ok", seg.end_time

    def _send_state(self, now: float) -> None:
        if self.state_port is None or self._peer is None or not self._sdk or now < self._gap_until:
            return
        with self._lock:
            seg = self._segment
            m = seg.at(now)
            if now >= seg.end_time:
                self._segment = hold(seg.end_time, seg.end)
        p = m.pose
        vx, vy, vz = sdk_velocity(*m.velocity)
        yaw = (round(p.yaw) + 180) % 360 - 180
        tof = max(10, round(p.z))
        h = round(p.z / 10.0) * 10 if p.z > 1.0 else 0
        s = TelloState(pitch=0, roll=0, yaw=yaw, vgx=vx, vgy=vy, vgz=vz, templ=60, temph=63, tof=tof, h=h, bat=87,
                       baro=100.0 + p.z / 100.0, time=0, agx=0.0, agy=0.0, agz=-1000.0)
        self._state.sendto(format_state(s).encode("ascii"), (self._peer[0], self.state_port))

    # ------------------------------------------------------------ lifecycle
    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=2.0)
        self._cmd.close()
        self._state.close()

    def __enter__(self) -> ScriptedPeer:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


@contextmanager
def scripted_drone(ip: str, time_scale: float, **client_options):
    """A :class:`ScriptedPeer` on ``ip`` and a :class:`~uavplan.tello.Tello` talking to it (its own state
    receiver on a free port); both closed on exit (the client first, landing what flies)."""
    from uavplan.tello import Tello

    with ScriptedPeer(ip, time_scale=time_scale) as peer:
        tello = Tello((ip, peer.port), time_scale=time_scale, state_port=0, **client_options)
        try:
            peer.state_port = tello.receiver.port
            yield peer, tello
        finally:
            tello.close()
