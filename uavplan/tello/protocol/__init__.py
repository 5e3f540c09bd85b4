"""The Tello SDK 2.0 protocol, shared by the client and the emulator.

* :mod:`~uavplan.tello.protocol.commands`: the command grammar with argument ranges;
* :mod:`~uavplan.tello.protocol.replies`: reply parsing (``ok``, errors, read answers);
* :mod:`~uavplan.tello.protocol.state`: the EDU state string, parsed and formatted.
"""

from uavplan.tello.protocol.commands import (
    COMMANDS,
    MOVES,
    Command,
    CommandKind,
    CommandSpec,
    Param,
    build,
    format_command,
    parse_command,
)
from uavplan.tello.protocol.replies import Reply, ReplyKind, decode_text, parse_reply
from uavplan.tello.protocol.state import (
    PAD_FIELDS,
    STATE_FIELDS,
    StateParseError,
    TelloState,
    format_state,
    parse_state,
    sdk_velocity,
    world_velocity,
)

__all__ = [
    "COMMANDS", "MOVES", "PAD_FIELDS", "STATE_FIELDS", "Command", "CommandKind", "CommandSpec", "Param", "Reply",
    "ReplyKind", "StateParseError", "TelloState", "build", "decode_text", "format_command", "format_state",
    "parse_command", "parse_reply", "parse_state", "sdk_velocity", "world_velocity",
]
