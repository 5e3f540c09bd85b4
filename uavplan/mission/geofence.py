"""The room's geofence: the box a drone's centre must stay in [m].

Design rule "a geofence from the map": a waypoint outside the room is a translation
error naming the drone and the waypoint, never a command that is sent. The box is the
room's extent (from the floor to the ceiling, and no higher than the drone's maximum
height), shrunk by an optional margin.

>>> from uavplan.world.voxel_map import VoxelMap
>>> fence = Geofence.from_voxel_map(VoxelMap.from_voxels((6, 6, 4), [], 0.5, origin=(-0.25, -0.25, 0.0)))
>>> fence.lower, fence.upper
((-0.25, -0.25, 0.0), (2.75, 2.75, 2.0))
>>> fence.contains((2.5, 0.0, 1.25)), fence.contains((3.0, 0.0, 1.25))
(True, False)
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from uavplan.errors import InvalidInputError

_EPS = 1e-6


@dataclass(frozen=True)
class Geofence:
    """An axis-aligned box [m, room frame].

    Attributes
    ----------
    lower, upper : (x, y, z)
        Corners of the box; ``lower[2]`` is the floor.
    name : str
        The room it comes from (for messages).
    """

    lower: tuple[float, float, float]
    upper: tuple[float, float, float]
    name: str = ""

    def __post_init__(self) -> None:
        if len(self.lower) != 3 or len(self.upper) != 3 or any(b <= a for a, b in zip(self.lower, self.upper)):
            raise InvalidInputError(f"geofence {self.name!r}: need lower < upper on x, y and z, "
                                    f"got {self.lower} and {self.upper}")
        object.__setattr__(self, "lower", tuple(float(c) for c in self.lower))
        object.__setattr__(self, "upper", tuple(float(c) for c in self.upper))

    @property
    def floor_m(self) -> float:
        return self.lower[2]

    def contains(self, point: Sequence[float]) -> bool:
        """Whether ``point`` lies in the box (its faces included, to a micrometre)."""
        return all(lo - _EPS <= p <= hi + _EPS for p, lo, hi in zip(point, self.lower, self.upper))

    def shrunk(self, margin_m: float) -> Geofence:
        """The box moved in by ``margin_m`` on every side but the floor."""
        lo = (self.lower[0] + margin_m, self.lower[1] + margin_m, self.lower[2])
        hi = tuple(c - margin_m for c in self.upper)
        return Geofence(lo, hi, self.name)

    def capped(self, max_height_m: float) -> Geofence:
        """The box no higher than ``max_height_m`` above the floor."""
        top = min(self.upper[2], self.lower[2] + max_height_m)
        return Geofence(self.lower, (self.upper[0], self.upper[1], top), self.name)

    def describe(self) -> str:
        fmt = lambda p: "(" + ", ".join(f"{c:g}" for c in p) + ")"
        label = f"{self.name!r} " if self.name else ""
        return f"room {label}{fmt(self.lower)}-{fmt(self.upper)} m"

    @classmethod
    def from_voxel_map(cls, voxel_map: Any) -> Geofence:
        """The extent of a :class:`~uavplan.world.voxel_map.VoxelMap`."""
        lo = tuple(voxel_map.origin)
        hi = tuple(o + s for o, s in zip(lo, voxel_map.size_m))
        return cls(lo, hi, getattr(voxel_map, "name", ""))

    @classmethod
    def from_room_dict(cls, room: dict, source: str = "plan") -> Geofence:
        """From the ``room`` object of a plan file (``origin_m``, ``shape``, ``voxel_size_m``)."""
        try:
            origin = tuple(float(c) for c in room.get("origin_m") or (0.0, 0.0, 0.0))
            size = [int(n) * float(room["voxel_size_m"]) for n in room["shape"]]
        except (KeyError, TypeError, ValueError):
            raise InvalidInputError(f"{source}: field 'room' needs shape and voxel_size_m for the geofence") from None
        return cls(origin, tuple(o + s for o, s in zip(origin, size)), str(room.get("name") or ""))
