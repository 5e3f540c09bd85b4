"""The error of a command that the Tello SDK 2.0 does not accept (raised before anything is sent)."""

from __future__ import annotations

from uavplan.errors import InvalidInputError


class CommandError(InvalidInputError):
    """A command that is unknown or has an argument outside its SDK 2.0 range.

    The message names the command and the argument; ``argument`` holds the argument's
    name (``None`` when the command itself is unknown or the argument count is wrong) and
    ``reply`` what a real drone answers to it (``out of range``, ``unknown command: …``,
    ``error``), which is what the emulator sends back.
    """

    def __init__(self, message: str, command: str = "", argument: str | None = None,
                 reply: str = "error") -> None:
        super().__init__(message)
        self.command = command
        self.argument = argument
        self.reply = reply
