"""Seeded fault injection for the emulator.

Faults of the link and of the drone, each either drawn at a rate from the drone's own
seeded generator (:class:`FaultConfig`, the ``--faults`` option) or forced for the next
occurrences (:meth:`FaultInjector.force`, for tests that inject one kind at a time):

==============  ==========================================================================
``reply_loss``  a reply is never sent
``duplicate``   a reply is sent twice, ``duplicate_delay`` apart (back to back by default)
``late``        a reply is sent ``late_delay`` after it is due
``reorder``     a reply is held back and sent just after the next one (or after
                ``reorder_hold`` if no other reply comes)
``state_loss``  a state line is not sent
``garble``      a state line is sent corrupted (it never parses)
``binary``      a stray binary datagram (starting with ``0xCC``) is sent, alternately to
                the command peer and to the state port
``pause``       the state stream stops for ``pause_duration``
``not_joystick`` a move is refused with ``error Not joystick``
``no_imu``      a take-off is refused with ``error No valid imu``
==============  ==========================================================================

Rates are probabilities per reply, per state line (``state_loss``, ``garble``,
``binary``, ``pause``), per move or per take-off; delays are emulated seconds.

>>> FaultConfig.parse("loss=0.1,late=0.05").reply_loss
0.1
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, fields

import numpy as np

from uavplan.errors import InvalidInputError
from uavplan.tello.emulator.spec import parse_options

#: every fault kind, in the order of the table above
FAULT_KINDS = ("reply_loss", "duplicate", "late", "reorder", "state_loss", "garble", "binary", "pause",
               "not_joystick", "no_imu")
_ALIASES = {"loss": "reply_loss", "dup": "duplicate", "lost_state": "state_loss", "imu": "no_imu"}


@dataclass(frozen=True)
class FaultConfig:
    """Fault rates (probabilities) and their delays (emulated seconds); all zero by default."""

    reply_loss: float = 0.0
    duplicate: float = 0.0
    late: float = 0.0
    reorder: float = 0.0
    state_loss: float = 0.0
    garble: float = 0.0
    binary: float = 0.0
    pause: float = 0.0
    not_joystick: float = 0.0
    no_imu: float = 0.0
    late_delay: float = 6.0
    duplicate_delay: float = 0.0
    reorder_hold: float = 30.0
    pause_duration: float = 2.0

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name in FAULT_KINDS and not 0.0 <= value <= 1.0:
                raise InvalidInputError(f"fault rate {f.name} must lie in [0, 1], got {value}")
            if f.name not in FAULT_KINDS and value < 0:
                raise InvalidInputError(f"fault delay {f.name} must be >= 0, got {value}")

    @classmethod
    def parse(cls, text: str) -> FaultConfig:
        """From ``"reply_loss=0.05,late=0.01,late_delay=8"`` (the ``--faults`` option)."""
        return parse_options(text, cls, "--faults", _ALIASES)


class FaultInjector:
    """Decides, for one drone, which faults happen; counts what it injected.

    Parameters
    ----------
    config : FaultConfig
    rng : numpy.random.Generator
        The drone's fault generator; nothing is drawn for a kind whose rate is zero.
    """

    def __init__(self, config: FaultConfig, rng: np.random.Generator) -> None:
        self.config = config
        self.rng = rng
        self.forced: Counter = Counter()
        self.injected: Counter = Counter()

    def force(self, kind: str, count: int = 1) -> None:
        """Make the next ``count`` chances of ``kind`` happen, whatever the rate."""
        if kind not in FAULT_KINDS:
            raise InvalidInputError(f"unknown fault kind {kind!r}; known: {', '.join(FAULT_KINDS)}")
        self.forced[kind] += int(count)

    def hit(self, kind: str) -> bool:
        """Whether ``kind`` happens now (a forced one first, else at its rate)."""
        if self.forced[kind] > 0:
            self.forced[kind] -= 1
        else:
            rate = getattr(self.config, kind)
            if rate <= 0.0 or self.rng.random() >= rate:
                return False
        self.injected[kind] += 1
        return True

    def garble(self, line: str) -> str:
        """A corrupted copy of a state line that :func:`~uavplan.sdk.parse_state` rejects.

        One of: cut short inside the line; a digit of a value replaced by a letter; a
        ``:`` replaced by ``=``.
        """
        body = line.rstrip("\r\n")
        how = int(self.rng.integers(3))
        if how == 0:
            return body[: int(self.rng.integers(1, len(body) - 1))]
        if how == 1:
            digits = [i for i, ch in enumerate(body) if ch.isdigit()]
            i = digits[int(self.rng.integers(len(digits)))]
            return body[:i] + "X" + body[i + 1:] + "\r\n"
        colons = [i for i, ch in enumerate(body) if ch == ":"]
        i = colons[int(self.rng.integers(len(colons)))]
        return body[:i] + "=" + body[i + 1:] + "\r\n"

    def binary_datagram(self) -> bytes:
        """A stray datagram of the drone's binary app protocol (``0xCC`` …)."""
        n = int(self.rng.integers(8, 32))
        return bytes([0xCC]) + self.rng.integers(0, 256, n, dtype=np.uint8).tobytes()
