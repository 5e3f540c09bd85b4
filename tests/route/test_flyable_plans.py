"""Every route the voxel planner returns translates into SDK commands a Tello can fly.

Random small rooms at voxel sizes from 0.2 m to 1 m under both presets: every planned
drone's route becomes a mission in both styles (``thesis`` and ``compact``) for a drone
that takes off to its real 0.8 m, without a :class:`MissionError`. The SDK ranges are the
SDK 2.0 guide's numbers, written out here.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import event, example, given, settings
from hypothesis import strategies as st

from tests.sdk_oracle import sdk_in_range
from tests.voxel_oracle import takeoff_layer
from uavplan.constraints import TELLO, THESIS
from uavplan.data import path
from uavplan.errors import InvalidInputError
from uavplan.fleet import plan_fleet
from uavplan.mission import Geofence, MissionError, to_mission
from uavplan.world import Room
from uavplan.world.rooms import DroneTask
from uavplan.world.voxel_map import VoxelMap

REAL_TAKEOFF_M = 0.8  # where a Tello EDU's `takeoff` leaves it
PRESETS = {"tello": TELLO, "thesis": THESIS}


def random_room(voxel: float, limits, seed: int, n_drones: int, extra_layers: int):
    """About 1.4-2 m square, the take-off layer plus a few layers high, 0-3 boxes, pads drawn at random."""
    rng = np.random.default_rng(seed)
    n = max(3, min(8, round(rng.uniform(1.4, 2.0) / voxel)))
    nx, ny = n, max(3, n - int(rng.integers(0, 2)))
    nz = takeoff_layer(limits, voxel) + 1 + extra_layers
    blocked = np.zeros((nx, ny, nz), bool)
    for _ in range(int(rng.integers(0, 4))):
        lo = rng.integers(0, (nx, ny, nz))
        size = rng.integers(1, (max(2, nx // 2), max(2, ny // 2), nz + 1))
        blocked[lo[0]: lo[0] + size[0], lo[1]: lo[1] + size[1], lo[2]: lo[2] + size[2]] = True
    cells = [(int(i), int(j)) for i, j in rng.permutation([(i, j) for i in range(nx) for j in range(ny)])]
    drones = [(f"d{k}", cells[2 * k], cells[2 * k + 1]) for k in range(n_drones)]
    return VoxelMap(blocked, voxel, origin=(-voxel / 2, -voxel / 2, 0.0), name="random"), drones


def check_flyable(vm: VoxelMap, report, styles=("thesis", "compact")) -> None:
    fence = Geofence.from_voxel_map(vm)
    for plan in report.plans.values():
        for style in styles:
            mission = to_mission(plan, report.limits, style, geofence=fence, takeoff_height_m=REAL_TAKEOFF_M)
            assert all(sdk_in_range(c) for c in mission.commands), (style, mission.commands)
            # the first climb goes from 0.8 m to the take-off layer's centre
            climb = round(100 * plan.waypoints_m[1][2]) - round(100 * REAL_TAKEOFF_M)
            after = mission.commands[3]
            assert (after == f"up {climb}") if climb else not after.startswith(("up", "down")), (climb, after)


VOXELS = st.one_of(st.sampled_from([0.2, 0.25, 0.3, 0.4, 0.5, 0.6, 0.75, 1.0]),
                   st.floats(0.2, 1.0).map(lambda v: round(v, 3)))


@settings(max_examples=150, deadline=None)
@given(VOXELS, st.sampled_from(sorted(PRESETS)), st.integers(0, 2**32 - 1), st.integers(1, 4), st.integers(0, 2))
@example(0.2, "tello", 1, 2, 1)
@example(0.25, "tello", 2, 4, 1)
@example(0.3, "tello", 3, 3, 0)
@example(0.5, "tello", 4, 4, 2)
@example(0.75, "tello", 5, 2, 1)
@example(1.0, "tello", 6, 3, 1)  # the old layer 0 landing: a sloped last segment onto the pad
@example(0.2, "thesis", 7, 2, 1)
@example(0.25, "thesis", 8, 4, 1)
@example(0.3, "thesis", 9, 3, 0)
@example(0.5, "thesis", 10, 4, 2)
@example(0.75, "thesis", 11, 2, 1)
@example(1.0, "thesis", 12, 2, 1)
def test_every_planned_drone_translates_in_both_styles(voxel, preset, seed, n_drones, extra_layers):
    limits = PRESETS[preset]
    vm, drones = random_room(voxel, limits, seed, n_drones, extra_layers)
    report = plan_fleet(vm, drones, limits)
    event(f"{len(report.plans)} of {n_drones} planned")
    check_flyable(vm, report)


@settings(max_examples=60, deadline=None)
@given(VOXELS, st.sampled_from([18, 26]), st.integers(0, 2**32 - 1), st.integers(1, 3))
@example(0.2, 26, 1, 2)
@example(0.21, 18, 2, 2)
@example(0.25, 26, 3, 3)
@example(1.0, 26, 4, 2)
def test_diagonal_routes_fly_in_the_compact_style_or_are_refused_before_planning(voxel, connectivity, seed,
                                                                                n_drones):
    vm, drones = random_room(voxel, TELLO, seed, n_drones, 1)
    if voxel <= 0.21:  # a one-voxel diagonal would be `go 20 20 0` or shorter: the SDK refuses it
        with pytest.raises(InvalidInputError, match="too small for diagonal moves"):
            plan_fleet(vm, drones, TELLO, connectivity=connectivity, compare=False)
        return
    report = plan_fleet(vm, drones, TELLO, connectivity=connectivity, compare=False)
    check_flyable(vm, report, styles=("compact",))
    for plan in report.plans.values():  # the thesis style refuses only a sloped segment
        try:
            to_mission(plan, report.limits, "thesis", takeoff_height_m=REAL_TAKEOFF_M)
        except MissionError as exc:
            assert "sloped segment" in str(exc)


@pytest.mark.parametrize("preset", ["tello", "thesis"])
def test_the_thesis_rooms_at_quarter_metre_voxels_are_planned_and_flyable(preset):
    """Rooms 1-3 refined to 0.25 m (pads at the corner sub-voxel): all 12 drones planned and flyable."""
    for env in (1, 2, 3):
        room = Room.load(path("environments", f"thesis-{env}.json"))
        fine = room.voxel_map.refine(2)
        drones = [DroneTask(d.id, (2 * d.start_cell[0], 2 * d.start_cell[1]), (2 * d.goal_cell[0], 2 * d.goal_cell[1]))
                  for d in room.drones]
        report = plan_fleet(fine, drones, preset)
        assert len(report.plans) == 4, {k: getattr(r, "message", "") for k, r in report.results.items()}
        for plan in report.plans.values():
            top = plan.waypoints_m[1][2] - fine.origin[2]
            assert top - REAL_TAKEOFF_M >= 0.2 - 1e-9  # 1.125 m (tello) or 1.375 m (thesis), not 0.875 m
        check_flyable(fine, report)
