"""Seeded random fleet scenarios: a room with random obstacles and drones on random pads.

For comparing the fleet strategies (``benchmarks/bench_fleet.py``, notebook 10) beyond
the thesis's three rooms: rooms of any size, a fraction ``density`` of the voxels above
the floor occupied at random, and ``n_drones`` drones whose start pads and goal pads are
distinct free floor cells with free columns up to the take-off layer (so every drone can at
least take off and land). Randomness comes from the ``rng`` passed in.

Examples
--------
>>> import numpy as np
>>> s = random_scenario((6, 6, 4), 0.1, 4, np.random.default_rng(1))
>>> s.voxel_map.shape, len(s.drones), len({d.start_cell for d in s.drones})
((6, 6, 4), 4, 4)
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from uavplan.constraints import FlightLimits, resolve_limits
from uavplan.errors import InvalidInputError
from uavplan.world.rooms import DroneTask
from uavplan.world.voxel_map import VoxelMap


@dataclass(frozen=True)
class Scenario:
    """A generated room and its drones."""

    name: str
    voxel_map: VoxelMap
    drones: tuple[DroneTask, ...]
    density: float
    seed: int | None = None


def random_scenario(shape: Sequence[int], density: float, n_drones: int, rng: np.random.Generator,
                    limits: FlightLimits | str = "tello", voxel_size: float = 0.5, name: str = "",
                    seed: int | None = None) -> Scenario:
    """A room of ``shape`` voxels with a fraction ``density`` of its air voxels occupied, and drones on pads.

    Parameters
    ----------
    shape : (nx, ny, nz)
        [voxels]
    density : float
        Fraction (0 to 1) of the voxels above the floor layer that are occupied; the floor
        layer stays free.
    n_drones : int
    rng : numpy.random.Generator
    limits : FlightLimits or preset name
        For the take-off layer: every pad's column up to it is kept free.
    voxel_size : float
        [m]
    seed : int, optional
        Only recorded in the result.

    Raises
    ------
    InvalidInputError
        Not enough free pads for the drones, or a density outside 0..1.
    """
    if not 0.0 <= density <= 1.0:
        raise InvalidInputError(f"density must be between 0 and 1, got {density}")
    shape = tuple(int(n) for n in shape)
    band = resolve_limits(limits).layers(voxel_size, shape[2])
    blocked = rng.random(shape) < density
    blocked[:, :, 0] = False
    pad_ok = ~blocked[:, :, : band.takeoff_layer + 1].any(axis=2)
    cells = np.argwhere(pad_ok)
    if len(cells) < n_drones:
        raise InvalidInputError(f"the room has {len(cells)} free pads for {n_drones} drones (density {density})")
    starts = cells[rng.choice(len(cells), n_drones, replace=False)]
    goals = cells[rng.choice(len(cells), n_drones, replace=False)]
    label = name or f"random-{'x'.join(map(str, shape))}-{density:g}-{n_drones}"
    vm = VoxelMap(blocked, voxel_size, (0.0, 0.0, 0.0), label)
    drones = tuple(DroneTask(n + 1, (int(s[0]), int(s[1])), (int(g[0]), int(g[1])))
                   for n, (s, g) in enumerate(zip(starts, goals)))
    return Scenario(label, vm, drones, float(density), seed)
