"""Emulated time and wall-clock time.

Every duration of the SDK (a take-off's 5 s, the 15 s auto-land, the 10 Hz state rate,
the client's timeouts) is written in *emulated seconds*. ``time_scale`` says how many
emulated seconds pass per wall-clock second: at ``time_scale=10`` a 5 s take-off takes
0.5 s of wall time. The physics is the same at any scale; only the clock runs faster.
Both sides use the same :class:`Timebase`, so a client built with the emulator's
``time_scale`` sizes its timeouts to the emulator's clock.

>>> tb = Timebase(10.0)
>>> tb.wall(5.0), tb.emulated(0.5)
(0.5, 5.0)
>>> tb.wall(0.01, floor=0.02)  # a floor keeps tiny waits meaningful on a busy machine
0.02
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

from uavplan.errors import InvalidInputError


@dataclass(frozen=True)
class Timebase:
    """Conversion between emulated seconds and wall-clock seconds.

    Parameters
    ----------
    time_scale : float
        Emulated seconds per wall second (1 for real drones and real time).
    """

    time_scale: float = 1.0

    def __post_init__(self) -> None:
        if not (self.time_scale > 0 and self.time_scale < 1e4):
            raise InvalidInputError(f"time_scale must lie in (0, 10000), got {self.time_scale}")

    def wall(self, seconds: float, floor: float = 0.0) -> float:
        """Wall seconds for ``seconds`` emulated seconds, at least ``floor`` wall seconds."""
        return max(seconds / self.time_scale, floor)

    def emulated(self, wall_seconds: float) -> float:
        """Emulated seconds in ``wall_seconds`` of wall time."""
        return wall_seconds * self.time_scale


@dataclass(frozen=True)
class Clock(Timebase):
    """A :class:`Timebase` with a start: emulated time since the clock was made.

    ``start`` is a :func:`time.monotonic` reading, so emulated times can be matched with
    receive times taken by a client in any process of the same machine.
    """

    start: float = field(default_factory=time.monotonic)

    def now(self) -> float:
        """Emulated seconds since ``start``."""
        return (time.monotonic() - self.start) * self.time_scale

    def at(self, monotonic: float) -> float:
        """Emulated time of a :func:`time.monotonic` reading."""
        return (monotonic - self.start) * self.time_scale

    def monotonic(self, emulated: float) -> float:
        """The :func:`time.monotonic` reading at emulated time ``emulated``."""
        return self.start + emulated / self.time_scale
