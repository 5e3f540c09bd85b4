"""How long a mission takes: take-off, landing, acceleration, speed and reply latency.

The model is the emulator's own: it uses the same :class:`~uavplan.sdk.envelope.FlightEnvelope`
(take-off 5 s to 0.8 m, landing at 40 cm/s then 1 s for the motors to stop, moves and
turns with a trapezoidal speed profile at 150 cm/s² and 360 °/s², the reply latency of
30-60 ms), so a prediction and an exact emulated flight agree to the reply latency and
the executor's own overhead. For a real Tello the same numbers are the SDK guide's and
real-drone reports' (take-off 3.9-6.3 s, landing 1.7-3.7 s).

A step's expected time runs from the previous reply to its own reply: the client's
quiet gap before sending it (``command_gap_s``; none before the first command), the
action's duration and one reply latency. The client (:class:`uavplan.tello.Tello`) waits
``command_gap`` = 0.1 emulated s after a reply before the next command, but never less
than 20 ms of wall time: an emulator run faster than real time stretches that floor
(at ``time_scale=20`` it is 0.4 emulated s), which :meth:`TimingModel.at_time_scale` adds.

Examples
--------
>>> model = TimingModel()
>>> [round(t, 2) for t in model.durations(["command", "speed 50", "takeoff", "up 45", "forward 250", "land"])]
[0.04, 0.14, 5.14, 1.38, 5.48, 4.55]
>>> round(model.total(["command", "speed 50", "takeoff", "up 45", "forward 250", "land"]), 2)
16.74
>>> model.at_time_scale(20).command_gap_s, model.at_time_scale(2).command_gap_s
(0.4, 0.1)
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace

from uavplan.sdk.commands import parse_command
from uavplan.sdk.envelope import FlightEnvelope
from uavplan.sdk.replay import replay

#: the client's quiet time after a reply before the next command [emulated s] (``Tello(command_gap=0.1)``)
CLIENT_COMMAND_GAP_S = 0.1
#: ... and its floor in wall seconds (``uavplan.tello.client``: ``timebase.wall(command_gap, floor=0.02)``)
CLIENT_GAP_FLOOR_WALL_S = 0.02


@dataclass(frozen=True)
class TimingModel:
    """Expected durations of SDK commands for one drone.

    Attributes
    ----------
    envelope : FlightEnvelope
        The drone's timings, speeds and accelerations (the emulator flies with the same).
    reply_latency_s : float or None
        Time from the end of an action to its reply arriving [s]; default the middle of
        ``envelope.latency``.
    command_gap_s : float
        Time between receiving a reply and sending the next command [s] (the client's
        quiet gap).
    """

    envelope: FlightEnvelope = field(default_factory=FlightEnvelope)
    reply_latency_s: float | None = None
    command_gap_s: float = CLIENT_COMMAND_GAP_S

    def at_time_scale(self, time_scale: float) -> TimingModel:
        """The model for a client running at ``time_scale`` (its wall-clock gap floor, scaled)."""
        return replace(self, command_gap_s=max(self.command_gap_s, CLIENT_GAP_FLOOR_WALL_S * float(time_scale)))

    @property
    def latency_s(self) -> float:
        if self.reply_latency_s is not None:
            return float(self.reply_latency_s)
        lo, hi = self.envelope.latency
        return 0.5 * (lo + hi)

    @property
    def takeoff_height_m(self) -> float:
        """Height the drone reaches on ``takeoff`` [m]."""
        return self.envelope.takeoff_height / 100.0

    def step_time(self, command: str, speed_cm_s: float, height_m: float, first: bool = False) -> float:
        """Expected seconds from the previous reply (or, if ``first``, from sending) to the reply of ``command``.

        Parameters
        ----------
        command : str
            The SDK command.
        speed_cm_s : float
            The speed of moves in effect (set by the last ``speed``) [cm/s].
        height_m : float
            Height above the floor when it starts [m] (for ``land``).
        """
        cmd = parse_command(command)
        action = self.envelope.expected_duration(cmd, speed=speed_cm_s, height=100.0 * height_m)
        return action + self.latency_s + (0.0 if first else self.command_gap_s)

    def durations(self, commands: Sequence[str], takeoff_height_m: float | None = None) -> list[float]:
        """Expected seconds of every command of a list, in order.

        The speed in effect and the height before each command come from a geometric
        replay of the list (:func:`uavplan.sdk.replay.replay`).
        """
        th = self.takeoff_height_m if takeoff_height_m is None else takeoff_height_m
        r = replay(commands, takeoff_height_m=th, min_height_m=self.envelope.min_height / 100.0,
                   speed_cm_s=self.envelope.default_speed)
        return [self.step_time(c, r.before(k).speed_cm_s, r.before(k).height_m, first=k == 0)
                for k, c in enumerate(commands)]

    def total(self, commands: Sequence[str], takeoff_height_m: float | None = None) -> float:
        """Expected seconds from the first command to the last reply."""
        return sum(self.durations(commands, takeoff_height_m))


#: the model of a Tello EDU as the emulator flies it
DEFAULT_TIMING = TimingModel()
