"""What became of a command: a typed reply, a typed timeout, or a send without reply.

:class:`CommandOutcome` is what :meth:`Tello.send <uavplan.tello.client.Tello.send>`
returns; it never raises for what the drone did. A timed-out motion is *not* re-sent:
the outcome says so, and the caller decides with the state stream in hand. A reply that
may be an earlier command's is credited with ``unconfirmed=True``.
:class:`DroppedReply` records a datagram that was received but credited to no command
(a late reply, a duplicate, one that does not fit the command in flight).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

from uavplan.sdk.replies import Reply
from uavplan.tello.errors import TelloCommandError


class Status(Enum):
    """The outcome of one command."""

    OK = "ok"  # ``ok`` or a read answer
    ERROR = "error"  # an error reply; ``reply.kind`` says which
    TIMEOUT = "timeout"  # no reply in time; nothing was re-sent
    SENT = "sent"  # a command that is never answered (``rc``, ``emergency``)


@dataclass(frozen=True)
class CommandOutcome:
    """The outcome of one command sent to one drone.

    Attributes
    ----------
    host : str
        The drone's address.
    command : str
        The command as sent.
    status : Status
    reply : Reply or None
        The reply credited to this command (``None`` on timeout or for unanswered commands).
    value : int, float, str or None
        For reads, the answer in the type of the read (``battery?`` -> int %).
    sent_at, replied_at : float
        :func:`time.monotonic` when sent and when the reply arrived (``None`` if none).
    timeout : float
        How long the client waited at most [wall s].
    time_scale : float
        Of the client, to turn wall times into emulated ones.
    attempt : int
        1, or the attempt number of a retried read.
    unconfirmed : bool
        The credited reply may be the late or held-back reply of an earlier command (one
        that timed out less than the client's ``late_window`` before, or whose reply may
        have been credited in its place): the SDK's replies carry no sequence number, so
        only the state stream can confirm what the drone did. Always ``False`` without a
        reply. See :meth:`Tello.send <uavplan.tello.client.Tello.send>` for what
        ``False`` guarantees.
    """

    host: str
    command: str
    status: Status
    reply: Reply | None
    value: int | float | str | None
    sent_at: float
    replied_at: float | None
    timeout: float
    time_scale: float = 1.0
    attempt: int = 1
    unconfirmed: bool = False

    @property
    def ok(self) -> bool:
        return self.status is Status.OK

    @property
    def timed_out(self) -> bool:
        return self.status is Status.TIMEOUT

    @property
    def elapsed(self) -> float | None:
        """Wall seconds from sending to the reply (``None`` without a reply)."""
        return None if self.replied_at is None else self.replied_at - self.sent_at

    @property
    def duration(self) -> float | None:
        """Emulated (drone) seconds from sending to the reply."""
        return None if self.replied_at is None else (self.replied_at - self.sent_at) * self.time_scale

    def describe(self) -> str:
        """One line for a person: what was sent and what came of it."""
        who = f"drone {self.host}: {self.command!r}"
        if self.status is Status.TIMEOUT:
            return (f"{who} got no reply within {self.timeout * self.time_scale:.1f} s; it was not re-sent "
                    "(check the state stream before deciding)")
        if self.status is Status.SENT:
            return f"{who} sent (the drone does not answer it)"
        note = " (unconfirmed: it may be an earlier command's late reply)" if self.unconfirmed else ""
        return f"{who} -> {self.reply.text!r} after {self.duration:.2f} s{note}"

    def raise_for_error(self) -> CommandOutcome:
        """Raise :class:`~uavplan.tello.errors.TelloCommandError` unless OK or SENT; else return self."""
        if self.status in (Status.ERROR, Status.TIMEOUT):
            raise TelloCommandError(self)
        return self


@dataclass(frozen=True)
class DroppedReply:
    """A reply datagram credited to no command.

    Attributes
    ----------
    host : str
    text : str
        The reply as received.
    received_at : float
        :func:`time.monotonic` of its arrival.
    reason : str
        ``"late"`` (the reply of a command that had timed out), ``"unexpected"`` (no
        command was waiting: a duplicate, or a reply to nothing), ``"does not fit"`` (not
        the kind of answer the command in flight gets) or ``"too early"`` (an ``ok``
        sooner than the action in flight can take).
    late_for : str or None
        For ``"late"``, the timed-out command it answers.
    in_flight : str or None
        The command that was waiting when it came, if any (it was *not* credited).
    """

    host: str
    text: str
    received_at: float
    reason: str
    late_for: str | None = None
    in_flight: str | None = None
