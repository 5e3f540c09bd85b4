"""The reference trajectory: where the plan says a drone should be, and when.

Reibán 2021, section IX, eq. (11) compares the executed trajectory with the one the
planner stipulated. The plan gives the path (the waypoints, metres); the mission and
its timing model give the time: a :class:`Reference` is the nominal motion of the
mission's SDK commands (take-off, climb, turns, moves with their speed profiles,
descent, landing) as the drone model of :mod:`uavplan.tello` flies them with drift off
(:func:`~uavplan.telemetry.simulate.simulate_flight`), which is the same model as
:class:`uavplan.mission.TimingModel` (same :class:`~uavplan.sdk.envelope.FlightEnvelope`,
a fixed reply latency and command gap). Two ways to place it in time:

* ``send_times`` known (the executor's log of when each command left): every command
  starts when it was really sent, so on an emulated flight without drift the reference
  is the flown motion exactly;
* otherwise the timing model's schedule, each command sent when the reply to the one
  before is expected; :meth:`Reference.aligned_to_takeoff` then shifts it so that it
  leaves the floor when the recorded drone did.

>>> from uavplan.telemetry.simulate import simulate_flight
>>> ref = Reference.from_commands(["speed 50", "takeoff", "up 45", "forward 100", "land"], start=(0.5, 0.5, 0.0))
>>> ref.path.tolist()
[[0.5, 0.5, 0.0], [0.5, 0.5, 1.25], [1.5, 0.5, 1.25], [1.5, 0.5, 0.0]]
>>> [round(float(v), 3) for v in ref.at(ref.end_time)[0]]
[1.5, 0.5, 0.0]
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from uavplan.errors import InvalidInputError
from uavplan.geometry import corners
from uavplan.telemetry.simulate import SimulatedFlight, simulate_flight

#: height above the pad that marks the take-off [m]: high enough for tof (1 cm steps; h has 10 cm steps)
LIFT_OFF_M = 0.2
#: height from which the state string's ``h`` reads above 0 [m] (it is rounded to 10 cm)
AIRBORNE_M = 0.05


@dataclass(frozen=True)
class Reference:
    """A planned trajectory in time (see the module notes).

    Attributes
    ----------
    drone : str
        Drone id (text).
    path : numpy.ndarray
        ``(n, 3)`` the planned polyline [m, room frame], floor to floor.
    flight : SimulatedFlight
        The nominal flight of the commands (drift off).
    offset : float
        Seconds added to the flight's own times (a shift in time).
    commands : tuple of str
    timed : bool
        Whether the commands were placed at their recorded send times.
    """

    drone: str
    path: np.ndarray
    flight: SimulatedFlight
    offset: float = 0.0
    commands: tuple[str, ...] = ()
    timed: bool = False

    # ------------------------------------------------------------ makers
    @classmethod
    def from_commands(cls, commands: Sequence[str], start: Sequence[float] = (0.0, 0.0, 0.0), heading_deg: float = 0.0,
                      *, drone: Any = "1", path: Sequence[Sequence[float]] | None = None,
                      send_times: Sequence[float] | None = None, timing: Any = None) -> Reference:
        """The reference of an SDK command list flown from ``start`` [m] facing ``heading_deg``.

        ``commands`` may start with ``command`` (it is not sent twice). ``path`` defaults
        to the corners of the nominal motion. ``timing`` is a
        :class:`~uavplan.mission.TimingModel` (its envelope, reply latency and the client's
        gap between a reply and the next command); default the Tello EDU's at real time.
        """
        commands = list(commands)
        if commands and commands[0] == "command":
            commands = commands[1:]
        if timing is None:
            from uavplan.sdk.timing import DEFAULT_TIMING as timing
        envelope, latency, gap = timing.envelope, timing.latency_s, timing.command_gap_s
        if send_times is not None:  # the recorded times say when the drone was free: no modelled latency
            latency, gap = 0.0, 0.0
        envelope = dataclasses.replace(envelope, latency=(latency, latency))
        if len(start) != 3:
            raise InvalidInputError(f"reference of drone {drone}: start must be (x, y, z) [m], got {start!r}")
        flight = simulate_flight(commands, start=(*map(float, start), float(heading_deg)), envelope=envelope,
                                 pause=gap, send_times=send_times, rate=20.0, tail=0.0, seed=0)
        if path is None:
            stops = [flight.nominal([t])[0] for _, t, _ in flight.replies]
            path_arr = np.array(corners([flight.nominal([0.0])[0], *stops]))
        else:
            path_arr = np.asarray(path, dtype=float).reshape(-1, 3)
        return cls(str(drone), path_arr, flight, 0.0, tuple(commands), send_times is not None)

    @classmethod
    def from_mission(cls, mission: Any, send_times: Sequence[float] | None = None, timing: Any = None) -> Reference:
        """The reference of a :class:`uavplan.mission.Mission` (its commands, pad, heading and waypoints)."""
        return cls.from_commands(mission.commands, mission.start_m, mission.heading_deg, drone=mission.drone_id,
                                 path=mission.waypoints_m, send_times=send_times, timing=timing)

    # ------------------------------------------------------------- views
    def at(self, times: Sequence[float] | float) -> np.ndarray:
        """``(n, 3)`` reference positions [m] at ``times`` [s] (on the pad before, at the goal after)."""
        return self.flight.nominal(np.atleast_1d(np.asarray(times, dtype=float)) - self.offset)

    def shifted(self, seconds: float) -> Reference:
        """The same reference, ``seconds`` later."""
        return dataclasses.replace(self, offset=self.offset + float(seconds))

    @property
    def start_time(self) -> float:
        """When the first command after ``command`` is sent [s]."""
        return self.flight.sent[1][1] + self.offset if len(self.flight.sent) > 1 else self.offset

    @property
    def end_time(self) -> float:
        """When the reply to the last command is due [s]."""
        return self.flight.end_time + self.offset

    @property
    def length_m(self) -> float:
        """Length of the planned path [m]."""
        return float(np.linalg.norm(np.diff(self.path, axis=0), axis=1).sum())

    def _above(self, height_m: float, step: float) -> tuple[np.ndarray, np.ndarray]:
        times = np.arange(self.start_time, self.end_time + step, step)
        z = self.at(times)[:, 2] - self.path[0, 2]
        return times, np.flatnonzero(z >= height_m - 1e-9)

    def lift_off_time(self, height_m: float = LIFT_OFF_M, step: float = 0.01) -> float:
        """First time the reference is ``height_m`` above its pad [s] (NaN if never)."""
        times, above = self._above(height_m, step)
        return float(times[above[0]]) if len(above) else float("nan")

    def airborne_time(self, height_m: float = AIRBORNE_M, step: float = 0.01) -> float:
        """How long the reference is off the floor (``height_m`` up) [s]: the predicted flight time.

        The same measure as :func:`uavplan.telemetry.analysis.flight_window` takes of a
        recorded flight (the state's ``h`` reads above 0 from about 5 cm up).
        """
        times, above = self._above(height_m, step)
        return float(times[above[-1]] - times[above[0]]) if len(above) else 0.0

    def aligned_to_takeoff(self, lift_off_t: float, height_m: float = LIFT_OFF_M) -> Reference:
        """Shifted in time so that it leaves the pad (``height_m`` up) at ``lift_off_t`` [s]."""
        return self.shifted(lift_off_t - self.lift_off_time(height_m))
