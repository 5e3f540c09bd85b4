"""The drone's flight limits and the voxel layers they allow (Reibán 2021, section V, Table I).

:class:`FlightLimits` holds the physical limits of a Tello EDU and the rules of the route;
:meth:`FlightLimits.layers` turns them into voxel layers for one room (:class:`LayerBand`).
Two presets:

``tello``
    The drone as the SDK and the user manual describe it: take-off to 0.8 m, never below
    0.5 m, at most 6 m (or the ceiling), smallest move 0.2 m, cruise at 0.5 m/s,
    separation 0.5 m vertical and 0.5 m horizontal between the centres of two drones.
``thesis``
    The thesis's own planner: it assumed a 1 m take-off (so it climbed to the 1.25 m layer),
    never cruised below 0.75 m and kept one free voxel below every route voxel (a later
    route never sits directly above an earlier one). With it the three experiment rooms
    give exactly the route lengths of Tables V, VII and IX.

Heights are measured from the floor (the bottom of layer ``k = 0``). A layer is *at or
above* a height when the centre of its voxels is; the drone's centre flies through voxel
centres. Layer 0 holds the pads (a route's first and last voxels, on the floor), so no
route cruises, climbs to or lands from it.

Every layer choice is one the SDK can fly (see :meth:`FlightLimits.layers`): after
``takeoff`` the drone climbs with one ``up`` from the take-off height to the take-off
layer, so that climb is either nothing or at least the smallest move (20 cm); a 0.25 m
voxel therefore climbs to the 1.125 m layer (``up 32``), not to the 0.875 m one (8 cm, which
the SDK refuses).

Separation (Table I) is read as: two drones are apart when their centres differ by at
least ``separation_horizontal_m`` along x, or along y, or by at least
``separation_vertical_m`` along z; that is, their safety boxes (0.5 m × 0.5 m × 0.5 m
centred on the drones) do not overlap. This is stricter than a Euclidean horizontal
distance (a box apart along x or y is also apart in the plane).

Examples
--------
>>> from uavplan.constraints import TELLO, THESIS
>>> band = TELLO.layers(voxel_size=0.5, n_layers=4)
>>> band.takeoff_layer, band.min_layer, band.max_layer
(2, 1, 3)
>>> THESIS.layers(0.5, 4).takeoff_layer, THESIS.support_below
(2, True)
>>> TELLO.separation_voxels(0.25)
(1, 1)
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from uavplan.errors import InvalidInputError

__all__ = [
    "CONNECTIVITIES", "PRESETS", "TELLO", "TELLO_TAKEOFF_HEIGHT_M", "THESIS", "FlightLimits", "LayerBand",
    "resolve_limits",
]

_EPS = 1e-9
_GO_ROUNDING_M = 0.01  # waypoints are rounded to whole cm, so a `go` coordinate may come out 1 cm short
CONNECTIVITIES = (6, 18, 26)
#: where a Tello EDU's ``takeoff`` leaves it above the floor [m] (the SDK guide; 80 cm): the one place
#: this number is written (the thesis's planner assumed 1 m, see :data:`THESIS`)
TELLO_TAKEOFF_HEIGHT_M = 0.8


@dataclass(frozen=True)
class LayerBand:
    """The voxel layers a drone uses in one room.

    Attributes
    ----------
    takeoff_layer : int
        The layer the route climbs to straight above the start pad (the lowest layer
        from 1 up whose centre is at the take-off height or at least the smallest move
        above it).
    min_layer : int
        The lowest layer the drone may cruise in (the lowest layer from 1 up whose
        centre is at or above the minimum height); the route descends straight down onto
        the goal pad from this layer.
    max_layer : int
        The highest layer it may cruise in (at or below the maximum height and inside the room).
    n_layers : int
        Layers of the room.
    """

    takeoff_layer: int
    min_layer: int
    max_layer: int
    n_layers: int

    @property
    def landing_layer(self) -> int:
        """The layer of the last cruise voxel, above the goal pad (the minimum layer)."""
        return self.min_layer


@dataclass(frozen=True)
class FlightLimits:
    """Physical limits of the drone and the rules the planner keeps.

    Attributes
    ----------
    name : str
        Preset name (``"tello"``, ``"thesis"`` or your own).
    takeoff_height_m : float
        Height the drone reaches by itself after ``takeoff`` [m] (Tello: about 0.8 m).
    min_height_m, max_height_m : float
        Lowest and highest cruise height of the drone's centre [m] (Tello: 0.5 m and 6 m).
    min_move_m : float
        Smallest distance of one SDK move command [m] (Tello: 0.2 m); a voxel must not be
        smaller, or a one-voxel step could not be flown.
    cruise_speed_m_s : float
        Speed used for the predicted flight time [m/s] (the thesis flew at 0.5 m/s).
    separation_horizontal_m, separation_vertical_m : float
        Least distance between the centres of two drones [m]: apart when far enough
        along x, or y (horizontal), or z (vertical); see the module notes.
    support_below : bool
        Keep one free voxel directly below every cruise voxel (the thesis planner's rule;
        the floor counts as not free).
    reserve_pad_columns : bool
        Keep every drone's start and goal columns (floor to ceiling) free of the other
        drones' routes.
    connectivity : int
        Moves of the cruise search: 6 (axis steps, the thesis), 18 or 26 (diagonals,
        flown with ``go x y z speed``).
    """

    name: str = "tello"
    takeoff_height_m: float = TELLO_TAKEOFF_HEIGHT_M
    min_height_m: float = 0.5
    max_height_m: float = 6.0
    min_move_m: float = 0.2
    cruise_speed_m_s: float = 0.5
    separation_horizontal_m: float = 0.5
    separation_vertical_m: float = 0.5
    support_below: bool = False
    reserve_pad_columns: bool = True
    connectivity: int = 6

    def __post_init__(self) -> None:
        for f in ("takeoff_height_m", "min_height_m", "max_height_m", "min_move_m", "cruise_speed_m_s",
                  "separation_horizontal_m", "separation_vertical_m"):
            value = getattr(self, f)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise InvalidInputError(f"flight limits {self.name!r}: {f} must be a number, got {value!r}")
        for f in ("takeoff_height_m", "max_height_m", "min_move_m", "cruise_speed_m_s"):
            if not getattr(self, f) > 0:
                raise InvalidInputError(f"flight limits {self.name!r}: {f} must be positive, got {getattr(self, f)}")
        for f in ("min_height_m", "separation_horizontal_m", "separation_vertical_m"):
            if getattr(self, f) < 0:
                raise InvalidInputError(f"flight limits {self.name!r}: {f} must not be negative")
        if self.min_height_m > self.max_height_m:
            raise InvalidInputError(
                f"flight limits {self.name!r}: min_height_m {self.min_height_m} is above "
                f"max_height_m {self.max_height_m}")
        if self.takeoff_height_m < self.min_height_m:
            raise InvalidInputError(
                f"flight limits {self.name!r}: takeoff_height_m {self.takeoff_height_m} is below "
                f"min_height_m {self.min_height_m}")
        if self.takeoff_height_m > self.max_height_m:
            raise InvalidInputError(
                f"flight limits {self.name!r}: takeoff_height_m {self.takeoff_height_m} is above "
                f"max_height_m {self.max_height_m}")
        if self.connectivity not in CONNECTIVITIES:
            raise InvalidInputError(
                f"flight limits {self.name!r}: connectivity must be one of {CONNECTIVITIES}, got {self.connectivity!r}")

    # -- layers of one room -----------------------------------------------------------------
    def check_voxel_size(self, voxel_size: float, connectivity: int | None = None) -> None:
        """Raise when one voxel step could not be flown as an SDK command.

        A step along an axis is one move of ``voxel_size`` [m], so the voxel must not be
        smaller than ``min_move_m``. A diagonal step (``connectivity`` 18 or 26; default
        ``self.connectivity``) is one ``go``, which the SDK refuses unless one of its
        coordinates is longer than 20 cm (the smallest move); the waypoints are rounded
        to whole centimetres, so with diagonals the voxel must be longer than
        ``min_move_m + 0.01`` m.
        """
        if voxel_size < self.min_move_m - _EPS:
            raise InvalidInputError(
                f"voxel size {voxel_size} m is smaller than the smallest move of {self.min_move_m} m "
                f"(flight limits {self.name!r}): a one-voxel step could not be flown")
        conn = self.connectivity if connectivity is None else connectivity
        if conn != 6 and voxel_size <= self.min_move_m + _GO_ROUNDING_M + _EPS:
            raise InvalidInputError(
                f"voxel size {voxel_size} m is too small for diagonal moves (connectivity {conn}, flight limits "
                f"{self.name!r}): a diagonal step is one `go`, which needs a coordinate longer than the smallest "
                f"move of {self.min_move_m} m; use voxels longer than {self.min_move_m + _GO_ROUNDING_M:g} m "
                "or connectivity 6")

    def takeoff_climb_ok(self, climb_m: float) -> bool:
        """Whether a climb of ``climb_m`` [m] right after take-off can be flown: 0 or at least ``min_move_m``.

        A negative climb (a take-off layer below the take-off height) never can.
        """
        return abs(climb_m) <= _EPS or climb_m >= self.min_move_m - _EPS

    def layers(self, voxel_size: float, n_layers: int) -> LayerBand:
        """The take-off, minimum and maximum layers for voxels of ``voxel_size`` [m].

        Layer ``k`` has its centre ``c(k) = (k + 0.5) * voxel_size`` [m] above the floor;
        layer 0 holds the pads and is never a cruise layer.

        * take-off layer: the lowest ``k >= 1`` with ``c(k) = takeoff_height_m`` or
          ``c(k) >= takeoff_height_m + min_move_m``, so that the first climb, ``up`` from
          the take-off height to ``c(k)``, is 0 or at least the smallest move [m] (Tello:
          0.8 m and 0.2 m; a 0.25 m voxel climbs to 1.125 m, a 0.5 m voxel to 1.25 m, a
          0.4 m voxel to 1.0 m);
        * minimum layer: the lowest ``k >= 1`` with ``c(k) >= min_height_m``; it is not
          above the take-off layer (the minimum height is not above the take-off height);
        * maximum layer: the highest ``k`` with ``c(k) <= max_height_m`` inside the room.

        The thesis preset plans with a 1 m take-off (0.25 m below the 1.25 m layer of 0.5 m
        voxels); a Tello takes off to 0.8 m and climbs ``up 45`` from there. Every layer at
        or above 1 m is at least 0.2 m above 0.8 m, so the thesis preset's plans are also
        flyable from the real take-off height.

        Raises
        ------
        InvalidInputError
            A voxel step could not be flown (:meth:`check_voxel_size`), or the take-off
            layer is above the highest usable layer (room or ``max_height_m`` too low).
        """
        self.check_voxel_size(voxel_size)
        centre = lambda k: (k + 0.5) * voxel_size  # height of a layer's centre [m]
        takeoff = 1
        while not self.takeoff_climb_ok(centre(takeoff) - self.takeoff_height_m):
            takeoff += 1
        low = max(1, math.ceil(self.min_height_m / voxel_size - 0.5 - _EPS))
        high = min(n_layers - 1, math.floor(self.max_height_m / voxel_size - 0.5 + _EPS))
        room = f"the room is {n_layers} layers of {voxel_size} m high ({n_layers * voxel_size:g} m)"
        if takeoff > high:
            raise InvalidInputError(
                f"flight limits {self.name!r}: the take-off height {self.takeoff_height_m} m needs layer {takeoff} "
                f"(centre {centre(takeoff):g} m, a climb of 0 or at least {self.min_move_m:g} m) but {room} and "
                f"the highest usable layer is {high}")
        return LayerBand(takeoff_layer=takeoff, min_layer=low, max_layer=high, n_layers=n_layers)

    def separation_voxels(self, voxel_size: float) -> tuple[int, int]:
        """Inflation ``(horizontal, vertical)`` [voxels] that keeps the separation between routes.

        Two voxel centres ``d`` voxels apart along an axis are ``d * voxel_size`` apart, so
        they are separated along it when ``d >= ceil(separation / voxel_size)``. Blocking
        the box of half-width ``ceil(separation / voxel_size) - 1`` around every voxel of a
        planned route leaves exactly the voxels that are separated from it.

        >>> FlightLimits().separation_voxels(0.5), FlightLimits().separation_voxels(0.2)
        ((0, 0), (2, 2))
        """
        def radius(sep: float) -> int:
            return max(0, math.ceil(sep / voxel_size - _EPS) - 1)

        return radius(self.separation_horizontal_m), radius(self.separation_vertical_m)

    # -- variants and files ---------------------------------------------------------------------
    def with_connectivity(self, connectivity: int) -> FlightLimits:
        """The same limits with another move set (6, 18 or 26)."""
        return dataclasses.replace(self, connectivity=connectivity)

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, data: dict, source: str | None = None) -> FlightLimits:
        """Limits from :meth:`to_dict`; unknown fields are an error naming ``source``."""
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(data) - names)
        if unknown:
            raise InvalidInputError(f"{source or 'flight limits'}: unknown field(s) {unknown}; known: {sorted(names)}")
        return cls(**data)


#: The Tello EDU as the SDK guide and manual describe it (thesis section V, Table I).
TELLO = FlightLimits()

#: The thesis's own planner: 1 m take-off (1.25 m layer), cruise at 0.75 m or higher,
#: one free voxel below every route voxel.
THESIS = FlightLimits(name="thesis", takeoff_height_m=1.0, min_height_m=0.75, support_below=True)

PRESETS: dict[str, FlightLimits] = {"tello": TELLO, "thesis": THESIS}


def resolve_limits(limits: str | FlightLimits, connectivity: int | None = None) -> FlightLimits:
    """The :class:`FlightLimits` of a preset's name (``"tello"`` or ``"thesis"``), or the limits
    given; with ``connectivity`` (6, 18 or 26), those limits with that many moves.

    Every public function that takes limits calls this once, at its entry; internal functions
    take :class:`FlightLimits` only.
    """
    if isinstance(limits, FlightLimits):
        resolved = limits
    else:
        try:
            resolved = PRESETS[limits]
        except (KeyError, TypeError):
            raise InvalidInputError(f"unknown flight limits {limits!r}; choose one of {', '.join(PRESETS)}") from None
    return resolved if connectivity is None else resolved.with_connectivity(connectivity)
