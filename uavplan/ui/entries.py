"""Checking what a user typed for each drone: id, start pad, goal pad, host address.

The thesis's coordinate dialog (Reibán 2021, Fig. 49) validated every start and goal
before planning. Here the checks are plain functions over the typed text, so that the
widget (:class:`uavplan.ui.DroneSetup`) and the tests share them. Coordinates are read
with a regular expression, never evaluated as code.

Examples
--------
>>> parse_cell(" (2, 3) "), parse_cell("4 5"), parse_cell("[0,1]")
((2, 3), (4, 5), (0, 1))
>>> parse_cell("__import__('os')")
Traceback (most recent call last):
...
uavplan.errors.InvalidInputError: not a floor cell: "__import__('os')"; type two whole numbers i, j (e.g. 0, 2)
>>> from uavplan.world.voxel_map import VoxelMap
>>> room = VoxelMap.from_voxels((6, 6, 4), [(1, 1, 0)], 0.5)
>>> rows = [DroneEntry("1", "0, 0", "5, 0", "127.0.0.11"), DroneEntry("2", "1, 1", "5, 0", "127.0.0.300")]
>>> for (row, field), message in check_entries(rows, room).items():
...     print(row, field, message)
0 goal (5, 0) is also drone 2's goal pad
1 start (1, 1) is on a block
1 goal (5, 0) is also drone 1's goal pad
1 host '127.0.0.300' is not an IPv4 address (e.g. 192.168.100.11)
"""

from __future__ import annotations

import ipaddress
import re
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from uavplan.errors import InvalidInputError

FIELDS = ("id", "start", "goal", "host")
_CELL = re.compile(r"^\s*[\(\[]?\s*([+-]?\d{1,6})\s*(?:,|\s)\s*([+-]?\d{1,6})\s*[\)\]]?\s*$")
_INT_ID = re.compile(r"^\s*\d{1,9}\s*$")


@dataclass(frozen=True)
class DroneEntry:
    """The text typed in one row of the drone table (nothing parsed yet)."""

    id: str
    start: str
    goal: str
    host: str = ""


def parse_cell(text: str) -> tuple[int, int]:
    """A floor cell ``(i, j)`` [voxels] from ``"i, j"``, ``"(i, j)"``, ``"[i, j]"`` or ``"i j"``.

    Raises
    ------
    InvalidInputError
        For anything else (the message quotes the text).
    """
    m = _CELL.match(str(text))
    if not m:
        raise InvalidInputError(f"not a floor cell: {str(text)!r}; type two whole numbers i, j (e.g. 0, 2)")
    return int(m.group(1)), int(m.group(2))


def parse_id(text: str) -> int | str:
    """A drone id: an integer when the text is one (the thesis numbers its drones 1-4), else the text.

    >>> parse_id(" 3 "), parse_id("alpha")
    (3, 'alpha')
    """
    text = str(text).strip()
    if not text:
        raise InvalidInputError("give the drone a number or a name")
    return int(text) if _INT_ID.match(text) else text


def parse_host(text: str) -> str:
    """An IPv4 address in dotted form (``192.168.100.11``, ``127.0.0.11``)."""
    text = str(text).strip()
    try:
        return str(ipaddress.IPv4Address(text))
    except (ipaddress.AddressValueError, ValueError):
        raise InvalidInputError(f"{text!r} is not an IPv4 address (e.g. 192.168.100.11)") from None


def check_entries(entries: Sequence[DroneEntry], voxel_map: Any, *, hosts: bool = True) -> dict[tuple[int, str], str]:
    """Every problem of the typed rows, keyed by ``(row, field)``; empty when all are valid.

    Parameters
    ----------
    entries : sequence of DroneEntry
    voxel_map : VoxelMap
        The room: a pad must be on its floor (layer 0) and not on a block.
    hosts : bool
        Check the host addresses too (well-formed, one per drone).

    Returns
    -------
    dict
        ``{(row, "start"): "(7, 1) is outside the floor: i in 0..5, j in 0..5", ...}``;
        one message per field (the first problem found), in row order.
    """
    errors: dict[tuple[int, str], str] = {}
    ids: dict[Any, int] = {}
    pads: dict[tuple[int, int], tuple[int, str]] = {}
    addresses: dict[str, int] = {}
    nx, ny = voxel_map.shape[:2]
    parsed_ids: list[Any] = []
    for row, entry in enumerate(entries):
        try:
            drone_id = parse_id(entry.id)
        except InvalidInputError as exc:
            errors[(row, "id")] = str(exc)
            drone_id = None
        else:
            key = (type(drone_id).__name__, drone_id)
            if key in ids:
                errors[(row, "id")] = f"drone id {drone_id!r} is also the id of row {ids[key] + 1}"
                errors.setdefault((ids[key], "id"), f"drone id {drone_id!r} is also the id of row {row + 1}")
            else:
                ids[key] = row
        parsed_ids.append(drone_id)
    for row, entry in enumerate(entries):
        start_cell = None
        for field in ("start", "goal"):
            try:
                cell = parse_cell(getattr(entry, field))
            except InvalidInputError as exc:
                errors[(row, field)] = str(exc)
                continue
            if not (0 <= cell[0] < nx and 0 <= cell[1] < ny):
                errors[(row, field)] = f"{cell} is outside the floor: i in 0..{nx - 1}, j in 0..{ny - 1}"
            elif voxel_map.blocked[cell[0], cell[1], 0]:
                errors[(row, field)] = f"{cell} is on a block"
            elif field == "goal" and cell == start_cell:
                errors[(row, field)] = f"{cell} is the drone's own start pad"
            elif cell in pads and pads[cell][0] != row:
                other_row, other_field = pads[cell]
                errors[(row, field)] = f"{cell} is also {_name(parsed_ids, other_row)}'s {other_field} pad"
                errors.setdefault((other_row, other_field),
                                  f"{cell} is also {_name(parsed_ids, row)}'s {field} pad")
            else:
                pads.setdefault(cell, (row, field))
            if field == "start":
                start_cell = cell
        if hosts:
            try:
                host = parse_host(entry.host)
            except InvalidInputError as exc:
                errors[(row, "host")] = str(exc)
            else:
                if host in addresses:
                    first = addresses[host]
                    errors[(row, "host")] = f"{host} is also {_name(parsed_ids, first)}'s address"
                    errors.setdefault((first, "host"), f"{host} is also {_name(parsed_ids, row)}'s address")
                else:
                    addresses[host] = row
    return dict(sorted(errors.items(), key=lambda kv: (kv[0][0], FIELDS.index(kv[0][1]))))


def _name(ids: list, row: int) -> str:
    return f"drone {ids[row]}" if ids[row] is not None else f"row {row + 1}"


def describe_errors(errors: dict[tuple[int, str], str], entries: Sequence[DroneEntry]) -> list[str]:
    """One line per problem: ``"row 2 (drone 2), start: (1, 1) is on a block"``."""
    out = []
    for (row, field), message in errors.items():
        label = entries[row].id.strip() if row < len(entries) else ""
        who = f"row {row + 1} (drone {label})" if label else f"row {row + 1}"
        out.append(f"{who}, {field}: {message}")
    return out
