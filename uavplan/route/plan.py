"""A* in a voxel room under the drone's flight limits (Reibán 2021, section VI-B, Fig. 42-44).

Plain 3D A* (:func:`grid_search`, Fig. 42) treats every free voxel alike, so a route may
start by sliding along the floor. The thesis's fix (Fig. 43-44), as :func:`plan_route`
does it:

1. the route climbs straight up from the start pad ``(i, j)`` (layer 0) to the take-off
   layer (:meth:`FlightLimits.layers`: the lowest layer whose centre is at the take-off
   height or at least the smallest move above it, so that the SDK can fly the climb);
2. from there an A* search (6-connected, unit cost, Manhattan heuristic; or 18/26 moves
   with diagonals) flies to the voxel above the goal pad in the lowest cruise layer, and
   never enters a voxel below the minimum height or above the maximum height (nor, with
   the thesis preset, a voxel whose voxel below is not free);
3. the route descends straight down onto the goal pad.

The climb and descent columns must be free; when one is not, the result says which.
Every step of a route is one voxel (at least the smallest move, and with diagonals
longer than a ``go`` needs: :meth:`FlightLimits.check_voxel_size`), so every route found
translates into SDK commands (:func:`uavplan.mission.to_mission`; the thesis style flies
no sloped segment, so a diagonal route with one needs the compact style).
The search itself runs on a plain occupancy array: either the compiled kernel
(:func:`uavplan.search.kernel.grid.grid_astar`, ``engine="kernel"``, the default) or the
readable reference (:func:`uavplan.search.astar` over a :class:`GridGraph`,
``engine="reference"``); both give the same costs.

Examples
--------
>>> from uavplan.world.voxel_map import VoxelMap
>>> from uavplan.constraints import THESIS
>>> room = VoxelMap.from_voxels((6, 6, 4), [(2, 0, 1), (2, 0, 2)], 0.5)
>>> r = plan_route(room, (0, 0), (5, 0), THESIS)
>>> r.found, r.cost, r.path[:4]
(True, 11.0, ((0, 0, 0), (0, 0, 1), (0, 0, 2), (1, 0, 2)))
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from uavplan.constraints import TELLO, FlightLimits, LayerBand, resolve_limits
from uavplan.errors import InvalidInputError
from uavplan.search.astar import astar
from uavplan.search.result import SearchResult
from uavplan.world.grid_graph import GridGraph

ENGINES = ("kernel", "reference")

#: reason codes of a failed :func:`plan_route`
OUTSIDE_ROOM = "outside_room"
COLUMN_BLOCKED = "column_blocked"
NO_ROUTE = "no_route"

Voxel = tuple[int, int, int]


def grid_search(occupancy: Any, start: Sequence[int], goal: Sequence[int], connectivity: int = 6,
                engine: str = "kernel", trace: bool = False) -> SearchResult:
    """A* between two cells of an occupancy array or map, compiled (``engine="kernel"``) or reference.

    No take-off, no minimum height: the thesis's plain 3D A* (Reibán 2021, Fig. 42), where a route
    may run along the floor. ``occupancy`` is a boolean array (2D or 3D) or a map with a ``blocked``
    array (:class:`~uavplan.world.VoxelMap`); costs are in cells. The heuristic is the tightest
    admissible one: Manhattan for 4/6 moves, the octile (or, in the kernel, face-diagonal) distance
    for diagonal moves. Both engines give the same route, cost and expansion order; the reference
    always keeps its trace, the kernel only when ``trace`` is True.

    >>> import numpy as np
    >>> grid_search(np.zeros((6, 6, 4), bool), (1, 0, 0), (4, 1, 3)).cost
    7.0
    """
    blocked = np.asarray(getattr(occupancy, "blocked", occupancy), dtype=bool)
    if engine == "kernel":
        from uavplan.search.kernel import grid_astar

        return grid_astar(blocked, start, goal, connectivity, "auto", trace)
    if engine == "reference":
        h = "manhattan" if connectivity in (4, 6) else "octile"
        return astar(GridGraph(blocked, connectivity), tuple(start), tuple(goal), h)
    raise InvalidInputError(f"unknown engine {engine!r}; choose one of {', '.join(ENGINES)}")


def cruise_blocked(blocked: np.ndarray, band: LayerBand, support_below: bool) -> np.ndarray:
    """Voxels the cruise part of a route may not enter.

    Occupied voxels, every layer below ``band.min_layer`` or above ``band.max_layer`` and,
    with ``support_below``, every voxel whose voxel directly below is occupied (the
    floor counts as occupied, so layer 0 is never allowed then).
    """
    out = np.array(blocked, dtype=bool, copy=True)
    out[:, :, : band.min_layer] = True
    out[:, :, band.max_layer + 1:] = True
    if support_below:
        out[:, :, 0] = True
        out[:, :, 1:] |= blocked[:, :, :-1]
    return out


@dataclass(frozen=True)
class VoxelRoute:
    """A constrained route for one drone, or why there is none.

    Attributes
    ----------
    found : bool
    path : tuple of (i, j, k)
        Every voxel from the start pad (layer 0) up the climb column, through the cruise,
        down the descent column to the goal pad (layer 0); empty when not found.
    cost : float
        Length of ``path`` from the first to the last voxel centre [voxels] (axis steps
        1, diagonals sqrt 2 and sqrt 3); ``inf`` when not found. The flown length from
        floor to floor is ``(cost + 1) * voxel_size`` [m].
    band : LayerBand or None
        The take-off, minimum and maximum layers used.
    cruise : SearchResult or None
        The search from the take-off voxel to the landing voxel.
    reason : str or None
        ``"outside_room"``, ``"column_blocked"`` or ``"no_route"``.
    message : str or None
        Human explanation.
    where : str or None
        ``"start"`` or ``"goal"`` for a pad problem.
    cell : tuple or None
        The voxel (or pad) at fault.
    """

    found: bool
    path: tuple[Voxel, ...] = ()
    cost: float = float("inf")
    band: LayerBand | None = None
    cruise: SearchResult | None = None
    reason: str | None = None
    message: str | None = None
    where: str | None = None
    cell: tuple | None = None

    @property
    def n_expanded(self) -> int:
        """Voxels the cruise search took off its open list (0 when it did not run)."""
        return 0 if self.cruise is None else self.cruise.n_expanded


def pad_columns(start_cell: Sequence[int], goal_cell: Sequence[int], band: LayerBand) -> tuple[list, list]:
    """The climb column (start pad, layers 0..take-off) and the descent column (landing layer..0)."""
    (si, sj), (gi, gj) = start_cell, goal_cell
    climb = [(si, sj, k) for k in range(band.takeoff_layer + 1)]
    descent = [(gi, gj, k) for k in range(band.landing_layer, -1, -1)]
    return climb, descent


def blocked_column_voxel(blocked: np.ndarray, start_cell: Sequence[int], goal_cell: Sequence[int],
                         band: LayerBand) -> tuple[str, Voxel, str] | None:
    """The first occupied voxel of the climb column, else of the descent column (from the floor up).

    Returns ``(role, voxel, part)``, e.g. ``("start", (0, 0, 2), "climb column")`` or
    ``("goal", (5, 5, 0), "pad")``; None when both columns are free.
    """
    climb, descent = pad_columns(start_cell, goal_cell, band)
    for role, column, kind in (("start", climb, "climb column"), ("goal", descent[::-1], "descent column")):
        for voxel in column:
            if blocked[voxel]:
                return role, voxel, "pad" if voxel[2] == 0 else kind
    return None


def plan_route(voxel_map: Any, start_cell: Sequence[int], goal_cell: Sequence[int],
               limits: FlightLimits | str = TELLO, *, extra_blocked: np.ndarray | None = None,
               connectivity: int | None = None, engine: str = "kernel", trace: bool = False) -> VoxelRoute:
    """Constrained A* for one drone from a floor pad to a floor pad (Reibán 2021, Fig. 43-44).

    Parameters
    ----------
    voxel_map : VoxelMap
        The room.
    start_cell, goal_cell : (i, j)
        Take-off and landing pads on the floor [voxels].
    limits : FlightLimits or preset name
        Take-off, minimum and maximum height, the support rule, the move set.
    extra_blocked : numpy.ndarray of bool, optional
        More occupied voxels (routes of other drones, reserved columns), same shape.
    connectivity : int, optional
        6, 18 or 26; default ``limits.connectivity``.
    engine : {"kernel", "reference"}
        The compiled kernel or the readable reference A*.
    trace : bool
        Keep the cruise search's exploration (for figures).

    Returns
    -------
    VoxelRoute
        ``found=False`` with a reason code and a message when a pad is outside the
        room, a climb or descent column is blocked, or no route exists.

    Raises
    ------
    InvalidInputError
        The limits do not fit the room (voxel below the smallest move or, with diagonal
        moves, too short for a ``go``; room too low for the take-off layer), or
        ``extra_blocked`` has another shape.
    """
    limits = resolve_limits(limits)
    conn = limits.connectivity if connectivity is None else connectivity
    limits.check_voxel_size(voxel_map.voxel_size, conn)
    blocked = np.asarray(voxel_map.blocked, dtype=bool)
    if extra_blocked is not None:
        extra = np.asarray(extra_blocked, dtype=bool)
        if extra.shape != blocked.shape:
            raise InvalidInputError(f"extra_blocked has shape {extra.shape}, the room {blocked.shape}")
        blocked = blocked | extra
    band = limits.layers(voxel_map.voxel_size, blocked.shape[2])
    start_cell, goal_cell = _pad(start_cell, "start"), _pad(goal_cell, "goal")
    nx, ny, _nz = blocked.shape
    for role, (i, j) in (("start", start_cell), ("goal", goal_cell)):
        if not (0 <= i < nx and 0 <= j < ny):
            return VoxelRoute(False, band=band, reason=OUTSIDE_ROOM, where=role, cell=(i, j),
                              message=f"the {role} pad {(i, j)} is outside the room's {nx} x {ny} floor")
    problem = blocked_column_voxel(blocked, start_cell, goal_cell, band)
    if problem is not None:
        role, voxel, part = problem
        return VoxelRoute(False, band=band, reason=COLUMN_BLOCKED, where=role, cell=voxel,
                          message=f"the {role} {part} is blocked at voxel {voxel}")
    climb, descent = pad_columns(start_cell, goal_cell, band)
    allowed = cruise_blocked(blocked, band, limits.support_below)
    for role, voxel in (("start", climb[-1]), ("goal", descent[0])):
        if allowed[voxel]:  # only the support rule can refuse a free column voxel here
            return VoxelRoute(False, band=band, reason=COLUMN_BLOCKED, where=role, cell=voxel,
                              message=f"the {role} voxel {voxel} has no free voxel below it (support rule)")
    cruise = grid_search(allowed, climb[-1], descent[0], conn, engine, trace)
    if not cruise.found:
        return VoxelRoute(False, band=band, cruise=cruise, reason=NO_ROUTE,
                          message=f"no route from the take-off voxel {climb[-1]} to the landing voxel {descent[0]} "
                          f"within layers {band.min_layer}-{band.max_layer} ({cruise.n_expanded} voxels searched)")
    route = tuple(climb[:-1]) + tuple(tuple(int(c) for c in v) for v in cruise.path) + tuple(descent[1:])
    cost = band.takeoff_layer + cruise.cost + band.landing_layer
    return VoxelRoute(True, path=route, cost=float(cost), band=band, cruise=cruise)


def _pad(cell: Sequence[int], role: str) -> tuple[int, int]:
    try:
        i, j = (int(c) for c in cell)
    except (TypeError, ValueError):
        raise InvalidInputError(f"the {role} pad must be a floor cell (i, j), got {cell!r}") from None
    return i, j
