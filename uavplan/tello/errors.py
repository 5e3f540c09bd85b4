"""Errors of the Tello client and emulator.

Drone-level failures (an ``error`` reply, a timeout) are *outcomes*, returned as
:class:`~uavplan.tello.outcome.CommandOutcome`, never raised by ``send``. What is raised
is bad input caught before anything goes on the wire: a command outside its SDK range, an
address that is not allowed, a port already in use.
"""

from __future__ import annotations

from uavplan.errors import InvalidInputError, UavplanError
from uavplan.sdk.errors import CommandError

__all__ = ["AddressNotAllowedError", "ClientClosedError", "CommandError", "PortInUseError", "TelloCommandError"]


class AddressNotAllowedError(InvalidInputError):
    """An address outside 127.0.0.0/8 where only loopback is allowed.

    The emulator never binds or sends outside loopback; the client does so only for a
    real drone opened with ``allow_network=True``.
    """


class PortInUseError(InvalidInputError, OSError):
    """A UDP port is already bound (often by a client or emulator that was not closed).

    In a notebook, :func:`uavplan.tello.close_all` closes every client and emulator this
    kernel still holds open.
    """


class TelloCommandError(UavplanError):
    """Raised by :meth:`CommandOutcome.raise_for_error` for an error reply or a timeout."""

    def __init__(self, outcome) -> None:
        super().__init__(outcome.describe())
        self.outcome = outcome


class ClientClosedError(UavplanError, RuntimeError):
    """A command was sent through a client that has been closed."""
