"""Replies of the drone: ``ok``, the SDK's error replies and the answers to reads.

:func:`parse_reply` turns a datagram into a typed :class:`Reply`, leniently (case,
surrounding white space, ``\\r\\n`` and NUL padding are ignored). A datagram that is not
text, such as the stray binary ones the drone sends (they start with byte ``0xCC``, its
app protocol), gives ``None``: the caller counts and drops it, it is never a reply.

>>> parse_reply(b"ok\\r\\n").kind
<ReplyKind.OK: 'ok'>
>>> r = parse_reply(b"error Not joystick")
>>> r.kind.name, r.is_error
('NOT_JOYSTICK', True)
>>> parse_reply(b"100.0").value, parse_reply(b"0dm").unit
(100.0, 'dm')
>>> parse_reply(bytes([0xCC, 0x58, 0x00])) is None
True
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from enum import Enum

from uavplan.sdk.commands import CommandSpec


class ReplyKind(Enum):
    """What a reply says."""

    OK = "ok"
    VALUE = "value"  # the answer to a read
    ERROR = "error"  # plain ``error`` or an ``error …`` not listed below
    OUT_OF_RANGE = "out of range"
    UNKNOWN_COMMAND = "unknown command"
    MOTOR_STOP = "error motor stop"
    NOT_JOYSTICK = "error not joystick"
    AUTO_LAND = "error auto land"
    NO_VALID_IMU = "error no valid imu"
    RUN_TIMEOUT = "error run timeout"
    FORCED_STOP = "forced stop"


_ERROR_KINDS = {k.value: k for k in (ReplyKind.MOTOR_STOP, ReplyKind.NOT_JOYSTICK, ReplyKind.AUTO_LAND,
                                     ReplyKind.NO_VALID_IMU, ReplyKind.RUN_TIMEOUT)}
_NUMBER = re.compile(r"(-?[0-9]+(?:\.[0-9]+)?)\s*([A-Za-z%/]*)")
_SERIAL = re.compile(r"[0-9A-Za-z]{6,32}")


@dataclass(frozen=True)
class Reply:
    """A parsed reply.

    Attributes
    ----------
    kind : ReplyKind
    text : str
        The reply as received, stripped of white space, ``\\r\\n`` and NUL bytes.
    value : int, float, str or None
        For a read answer: the number (int when written without a point) or the text.
    unit : str or None
        The unit written after a number (``"dm"`` in ``"0dm"``), else ``None``.
    """

    kind: ReplyKind
    text: str
    value: int | float | str | None = None
    unit: str | None = None

    @property
    def ok(self) -> bool:
        """``ok`` or a read answer."""
        return self.kind in (ReplyKind.OK, ReplyKind.VALUE)

    @property
    def is_error(self) -> bool:
        return not self.ok

    def fits(self, spec: CommandSpec) -> bool:
        """Whether this could be the reply to a command of ``spec``.

        A read expects a value of its type (a number for ``battery?``, a serial number
        for ``sn?``) or an error; any other command expects ``ok`` or an error. Used by
        the client to drop a reply that cannot be the one it waits for.
        """
        if self.is_error:
            return True
        if spec.value is None:
            return self.kind is ReplyKind.OK
        if self.kind is not ReplyKind.VALUE:
            return False
        if spec.value == "str":
            return isinstance(self.value, str) and bool(_SERIAL.fullmatch(self.value))
        return isinstance(self.value, int | float) and (self.unit or "") in ("", spec.unit)

    def typed_value(self, spec: CommandSpec) -> int | float | str | None:
        """The answer to a read converted to the type of ``spec`` (``None`` if it does not fit)."""
        if self.kind is not ReplyKind.VALUE or not self.fits(spec):
            return None
        if spec.value == "int":
            return round(float(self.value))
        if spec.value == "float":
            return float(self.value)
        return str(self.value)


def decode_text(data: bytes | str) -> str | None:
    """The text of a datagram, or ``None`` if it is not printable ASCII text.

    ``\\r``, ``\\n``, tabs and trailing NUL padding are allowed; a datagram starting with
    the drone's binary marker ``0xCC``, or holding other control bytes or non-ASCII bytes,
    is binary.
    """
    if isinstance(data, str):
        text = data
    else:
        if not data or data[0] == 0xCC:
            return None
        try:
            text = data.decode("ascii")
        except UnicodeDecodeError:
            return None
    text = text.rstrip("\x00")
    if any((ord(ch) < 32 and ch not in "\r\n\t") or ord(ch) > 126 for ch in text):
        return None
    return text


def parse_reply(data: bytes | str) -> Reply | None:
    """Parse a reply datagram; ``None`` for a binary datagram or an empty one."""
    text = decode_text(data)
    if text is None:
        return None
    text = text.strip()
    if not text:
        return None
    low = " ".join(text.lower().split())
    if low == "ok" or low.startswith("ok,"):  # "OK,drone will reboot in 3s" after `ap`
        return Reply(ReplyKind.OK, text)
    if low.startswith("unknown command"):
        return Reply(ReplyKind.UNKNOWN_COMMAND, text)
    if low == "out of range":
        return Reply(ReplyKind.OUT_OF_RANGE, text)
    if low == "forced stop":
        return Reply(ReplyKind.FORCED_STOP, text)
    if low == "error" or low.startswith("error"):
        return Reply(_ERROR_KINDS.get(low, ReplyKind.ERROR), text)
    number = _NUMBER.fullmatch(text)
    if number:
        digits, unit = number.groups()
        value: int | float = float(digits) if "." in digits else int(digits)
        return Reply(ReplyKind.VALUE, text, value, unit or None)
    return Reply(ReplyKind.VALUE, text, text)
