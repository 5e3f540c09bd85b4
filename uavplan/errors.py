"""Exceptions raised for bad input.

Every error names what is wrong and where: the file, the field, the drone or the cell.
A search that simply finds no route is *not* an error: it returns a result with
``found=False`` and a reason.
"""

from __future__ import annotations

__all__ = ["CellError", "InvalidInputError", "MapFormatError", "UavplanError"]


class UavplanError(Exception):
    """Base class of every error raised by uavplan."""


class InvalidInputError(UavplanError, ValueError):
    """An argument or a value read from a file is not acceptable."""


class CellError(InvalidInputError):
    """A cell or voxel is outside the map or blocked (the message names the cell)."""

    def __init__(self, message: str, cell: tuple | None = None) -> None:
        super().__init__(message)
        self.cell = cell


class MapFormatError(InvalidInputError):
    """A map or scenario file is malformed; the message names the file and the field."""

    def __init__(self, message: str, path: str | None = None, field: str | None = None) -> None:
        where = ", ".join(p for p in (path and f"file {path}", field and f"field {field!r}") if p)
        super().__init__(f"{where}: {message}" if where else message)
        self.path = path
        self.field = field
