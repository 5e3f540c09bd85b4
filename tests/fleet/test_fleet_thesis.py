"""The thesis's three rooms (Reibán 2021, section IX, Tables V, VII, IX; Fig. 45-46).

Under the ``thesis`` preset the planner gives the thesis's route lengths for all twelve
drones, and the very voxel paths of the original planner (shared ``thesis-original``).
"""

from __future__ import annotations

import json

import pytest

from uavplan.data import data_dir
from uavplan.fleet import plan_fleet
from uavplan.route.waypoints import merge_collinear
from uavplan.world.rooms import Room

TABLES = {1: [5.0, 5.0, 5.0, 5.0], 2: [5.5, 4.5, 7.0, 5.0], 3: [7.5, 5.5, 5.5, 7.5]}  # Tables V, VII, IX


def _room(n):
    return Room.load(data_dir() / "environments" / f"thesis-{n}.json")


def _original(shared, n):
    return json.loads((shared / "data" / "thesis-original" / f"environment{n}_planned_routes.json").read_text())


@pytest.mark.parametrize("engine", ["kernel", "reference"])
@pytest.mark.parametrize("n", [1, 2, 3])
def test_thesis_preset_gives_the_thesis_lengths_and_the_original_paths(n, engine, shared):
    room = _room(n)
    report = plan_fleet(room.voxel_map, room.drones, "thesis", engine=engine)
    assert [report[d.id].length_m for d in room.drones] == TABLES[n]
    assert [d.reference["thesis_route_length_m"] for d in room.drones] == TABLES[n]
    original = {d["drone"]: d for d in _original(shared, n)["drones"]}
    for d in room.drones:
        plan, theirs = report[d.id], original[d.id]
        assert plan.length_m == theirs["route_length_m"] == plan.node_count_length_m
        # the original's grid has a floor layer at k = 0: its k is our k + 1
        their_path = [(i, j, k - 1) for i, j, k in theirs["astar_voxel_path"]]
        assert list(plan.route[2:-1]) == their_path  # take-off layer 2 .. landing layer 1
        assert plan.moves == len(their_path) - 1 + 2 + 1
        merged = [tuple(p) for p in merge_collinear(theirs["planned_waypoints_m"]).tolist()]
        assert list(plan.waypoints_m) == merged
        assert plan.climb_m == 1.25 and plan.descent_m == 0.75


def test_tello_preset_in_the_thesis_rooms():
    # The Tello flies the same layers (take-off 0.8 m -> the 1.25 m layer, minimum 0.5 m -> the
    # 0.75 m layer) but without the support rule. Every drone of rooms 1 and 3 already flies the
    # obstacle-free minimum, climb + |di| + |dj| + one layer down + descent, so nothing changes.
    # In room 2, drone 3 (0,3) -> (5,3) meets drone 2's reserved goal column (3,3) and must step
    # aside one row and back (2 extra moves, 6.0 m). Both sidesteps pass right above an obstacle:
    # j = 4 at 1.25 m over (2,4,1), or j = 2 at 0.75 m over (2,2,0) (under drone 2's route, 0.5 m
    # below it). The thesis's support rule forbids both, so it climbed to 1.75 m (2 more, 7.0 m).
    expected = {1: [5.0] * 4, 2: [5.5, 4.5, 6.0, 5.0], 3: [7.5, 5.5, 5.5, 7.5]}
    for n in (1, 2, 3):
        room = _room(n)
        report = plan_fleet(room.voxel_map, room.drones, "tello")
        assert [report[d.id].length_m for d in room.drones] == expected[n]
        for d in room.drones:
            di, dj = (abs(a - b) for a, b in zip(d.start_cell, d.goal_cell))
            assert report[d.id].length_m >= 0.5 * (2 + di + dj + 1 + 1 + 1)
    room2 = _room(2)
    d3 = plan_fleet(room2.voxel_map, room2.drones, "tello")[3]
    assert max(k for _i, _j, k in d3.route) == 2
    assert any(room2.voxel_map.blocked[i, j, k - 1] for i, j, k in d3.route[2:-1])
