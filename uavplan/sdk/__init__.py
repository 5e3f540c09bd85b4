"""The Tello SDK 2.0 as data: what the drone accepts, answers and reports, and how long it takes.

Nothing here opens a socket; the UDP client and the emulator (:mod:`uavplan.tello`) and the
route-to-commands translation (:mod:`uavplan.mission`) build on it.

* :mod:`~uavplan.sdk.commands`: the command grammar with argument ranges (:class:`Command`,
  :func:`parse_command`, :func:`format_command`, :func:`build`, :data:`COMMANDS`, :data:`MOVES`);
* :mod:`~uavplan.sdk.replies`: reply parsing (:class:`Reply`, :func:`parse_reply`);
* :mod:`~uavplan.sdk.state`: the EDU state string (:class:`TelloState`, :func:`parse_state`,
  :func:`format_state`);
* :mod:`~uavplan.sdk.envelope`: the drone's timings, speeds and accelerations (:class:`FlightEnvelope`);
* :mod:`~uavplan.sdk.kinematics`: trapezoidal motion profiles;
* :mod:`~uavplan.sdk.timing`: the missions' timing model (:class:`TimingModel`, :data:`DEFAULT_TIMING`);
* :mod:`~uavplan.sdk.replay`: a command list followed geometrically (:func:`replay`);
* :class:`CommandError`: a command outside its SDK range.

Also public: the grammar's parts :class:`CommandKind`, :class:`CommandSpec`, :class:`Param`;
:class:`ReplyKind`, :func:`decode_text`; the state's :data:`STATE_FIELDS`, :data:`PAD_FIELDS`,
:class:`StateParseError`, :func:`sdk_velocity`, :func:`world_velocity`; :class:`Replay` and
:class:`ReplayState` of :func:`replay`.
"""

from uavplan.sdk.commands import (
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
from uavplan.sdk.envelope import FlightEnvelope
from uavplan.sdk.errors import CommandError
from uavplan.sdk.replay import Replay, ReplayState, replay
from uavplan.sdk.replies import Reply, ReplyKind, decode_text, parse_reply
from uavplan.sdk.state import (
    PAD_FIELDS,
    STATE_FIELDS,
    StateParseError,
    TelloState,
    format_state,
    parse_state,
    sdk_velocity,
    world_velocity,
)
from uavplan.sdk.timing import DEFAULT_TIMING, TimingModel

__all__ = [
    "COMMANDS",
    "DEFAULT_TIMING",
    "MOVES",
    "PAD_FIELDS",
    "STATE_FIELDS",
    "Command",
    "CommandError",
    "CommandKind",
    "CommandSpec",
    "FlightEnvelope",
    "Param",
    "Replay",
    "ReplayState",
    "Reply",
    "ReplyKind",
    "StateParseError",
    "TelloState",
    "TimingModel",
    "build",
    "decode_text",
    "format_command",
    "format_state",
    "parse_command",
    "parse_reply",
    "parse_state",
    "replay",
    "sdk_velocity",
    "world_velocity",
]
