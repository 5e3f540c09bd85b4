"""Checking a plan file on load: schema, routes, pads, the room's digest, the routes against the room,
unique drone ids, the strategy; each refusal is one line naming the file, the drone and the field."""

from __future__ import annotations

import copy
import hashlib
import json
import math

import pytest

from tests.cli_harness import assert_clean_rejection, run_cli
from uavplan.data import path
from uavplan.errors import InvalidInputError
from uavplan.fleet import plan_fleet
from uavplan.fleet.plan_file import plan_to_dict, read_plan
from uavplan.flight.plan_input import FlightPlan
from uavplan.route.waypoints import polyline_length, route_waypoints
from uavplan.world.rooms import Room

ROOM_FILE = path("environments", "thesis-1.json")


@pytest.fixture(scope="module")
def base():
    """The plan of thesis room 1 (Tello limits, sequential) as a plan-file dict."""
    room = Room.load(ROOM_FILE)
    return plan_to_dict(plan_fleet(room.voxel_map, room.drones, "tello"), room_file=ROOM_FILE)


def _write(tmp_path, data, name="plan.json"):
    f = tmp_path / name
    f.write_text(json.dumps(data))
    return f


def _refused(f, *needles):
    """``fly --dry-run`` refuses the file: exit 2, one line naming it; returns the line."""
    line = assert_clean_rejection(["fly", f, "--dry-run"], [str(f)])
    for n in needles:
        assert n in line, line
    return line


def test_the_plan_as_written_loads_and_flies_dry(base, tmp_path):
    f = _write(tmp_path, base)
    plan = FlightPlan.load(f)
    assert sorted(plan.plans) == [1, 2, 3, 4] and plan.strategy == "sequential"
    assert run_cli(["fly", f, "--dry-run"])[0] == 0


def test_a_negative_descent_is_refused(base, tmp_path):
    data = copy.deepcopy(base)
    data["drones"][0]["descent_m"] = -3.12
    line = _refused(_write(tmp_path, data), "drones[0] (drone 1).descent_m", "at least 0")
    assert "down" not in line


def test_a_descent_that_is_not_the_routes_is_refused(base, tmp_path):
    data = copy.deepcopy(base)
    data["drones"][1]["descent_m"] += 0.5  # positive, but not the landing layer's height
    _refused(_write(tmp_path, data), "drones[1] (drone 2).descent_m")


def test_a_route_that_jumps_is_refused(base, tmp_path):
    data = copy.deepcopy(base)
    route = data["drones"][2]["route_voxels"]
    route[3] = [route[3][0] + 2, route[3][1], route[3][2]]
    _refused(_write(tmp_path, data), "drones[2] (drone 3).route_voxels[3]", "not neighbours")


def test_a_diagonal_step_in_a_6_connected_plan_is_refused(base, tmp_path):
    data = copy.deepcopy(base)
    route = data["drones"][0]["route_voxels"]
    del route[len(route) // 2]  # two unit steps become one diagonal one
    _refused(_write(tmp_path, data), "drones[0] (drone 1).route_voxels", "6-connected")


def test_waypoints_that_are_not_the_routes_are_refused(base, tmp_path):
    data = copy.deepcopy(base)
    data["drones"][3]["waypoints_m"][1][0] += 0.5
    _refused(_write(tmp_path, data), "drones[3] (drone 4).waypoints_m")


@pytest.mark.parametrize("field", ["start_cell", "goal_cell"])
def test_pads_that_are_not_the_routes_are_refused(base, tmp_path, field):
    data = copy.deepcopy(base)
    i, j = data["drones"][0][field]
    data["drones"][0][field] = [i, j + 1]
    _refused(_write(tmp_path, data), f"drones[0] (drone 1).{field}")


def test_a_route_and_pads_moved_together_are_refused_by_the_room(base, tmp_path):
    """Consistent in itself (route, waypoints, pads all moved one cell), but not the room's pads."""
    data = copy.deepcopy(base)
    d = data["drones"][0]
    room = Room.load(ROOM_FILE)
    free = next((i, j) for i in range(room.voxel_map.shape[0]) for j in range(room.voxel_map.shape[1])
                if not room.voxel_map.blocked[i, j].any() and [i, j] != d["start_cell"])
    d["route_voxels"] = [[*free, 0], [*free, 1], [*free, 2], [free[0] + 1, free[1], 2], [free[0] + 1, free[1], 1],
                         [free[0] + 1, free[1], 0]]
    d["start_cell"], d["goal_cell"] = list(free), [free[0] + 1, free[1]]
    _rederive(d, room.voxel_map)
    _refused(_write(tmp_path, data), "drones[0] (drone 1).start_cell", "pad")


def _rederive(d, vm):
    """Make a drone entry's numbers those of its route (so only the route itself is wrong)."""
    wp = route_waypoints(d["route_voxels"], vm)
    d["waypoints_m"] = [list(p) for p in wp]
    d["length_m"] = polyline_length(wp)
    d["moves"] = len(d["route_voxels"]) - 1
    d["node_count_length_m"] = len(d["route_voxels"]) * vm.voxel_size
    d["cruise_m"] = round(d["length_m"] - d["climb_m"] - d["descent_m"], 9)


def test_a_voxel_outside_the_room_is_refused(base, tmp_path):
    data = copy.deepcopy(base)
    data["room"]["shape"] = [3, 3, 4]  # the routes of thesis room 1 leave a 3 x 3 room
    _refused(_write(tmp_path, data), "outside the room")


def test_a_route_through_an_obstacle_is_refused_by_check_route(tmp_path):
    """The plan of an empty room, pointed at (and with the digest of) a room with a wall in the
    way: the file is consistent, only the room's check can see the wall."""
    empty = {"format": "uavplan.room", "version": 1, "name": "box", "voxel_size_m": 0.5, "size_m": [3, 1, 2],
             "drones": [{"id": 1, "start_cell": [0, 0], "goal_cell": [5, 0]}]}
    walled = dict(empty, obstacles={"voxels": [[2, 0, k] for k in range(4)] + [[3, 0, k] for k in range(3)]})
    walled["obstacles"]["voxels"].remove([2, 0, 3])
    (tmp_path / "empty.json").write_text(json.dumps(empty))
    (tmp_path / "walled.json").write_text(json.dumps(walled))
    room = Room.load(tmp_path / "empty.json")
    data = plan_to_dict(plan_fleet(room.voxel_map, room.drones, "tello"), room_file=tmp_path / "empty.json")
    assert [2, 0, 2] in data["drones"][0]["route_voxels"]
    data["room"]["file"] = str(tmp_path / "walled.json")
    data["room"]["sha256"] = hashlib.sha256((tmp_path / "walled.json").read_bytes()).hexdigest()
    read_plan(_write(tmp_path, data))  # the file alone is fine
    _refused(_write(tmp_path, data), "drones[0] (drone 1).route_voxels", "occupied")


def test_routes_too_close_in_a_sequential_plan_are_refused(tmp_path):
    """Two routes each valid alone (planned separately) that cross: the sequential plan is refused."""
    room_dict = {"format": "uavplan.room", "version": 1, "name": "cross", "voxel_size_m": 0.5, "size_m": [3, 3, 2],
                 "drones": [{"id": 1, "start_cell": [0, 2], "goal_cell": [5, 2]},
                            {"id": 2, "start_cell": [2, 0], "goal_cell": [2, 5]}]}
    (tmp_path / "cross.json").write_text(json.dumps(room_dict))
    room = Room.load(tmp_path / "cross.json")
    alone = [plan_to_dict(plan_fleet(room.voxel_map, [t], "tello"), room_file=tmp_path / "cross.json")
             for t in room.drones]
    data = copy.deepcopy(alone[0])
    data["drones"] = alone[0]["drones"] + alone[1]["drones"]
    data["order"] = [1, 2]
    _refused(_write(tmp_path, data), "not separated", "drones 1 and 2")
    together = plan_to_dict(plan_fleet(room.voxel_map, room.drones, "tello"), room_file=tmp_path / "cross.json")
    assert run_cli(["fly", _write(tmp_path, together, "together.json"), "--dry-run"])[0] == 0


def test_the_rooms_digest_is_checked(base, tmp_path):
    room_copy = tmp_path / "room.json"
    room_copy.write_bytes(ROOM_FILE.read_bytes())
    data = copy.deepcopy(base)
    data["room"]["file"] = str(room_copy)
    f = _write(tmp_path, data)
    assert run_cli(["fly", f, "--dry-run"])[0] == 0
    room_copy.write_text(room_copy.read_text().replace('"thesis-environment-1"', '"renamed"'))
    _refused(f, "room.sha256", "changed")
    # --room names the room explicitly; its digest is checked too
    assert_clean_rejection(["fly", f, "--dry-run", "--room", room_copy], [str(f)])
    assert run_cli(["fly", f, "--dry-run", "--room", ROOM_FILE])[0] == 0


def test_a_plan_whose_room_cannot_be_found_is_refused(base, tmp_path):
    data = copy.deepcopy(base)
    data["room"]["file"] = "no/such/room.json"
    f = _write(tmp_path, data)
    _refused(f, "room.file", "--room")
    assert run_cli(["fly", f, "--dry-run", "--room", ROOM_FILE])[0] == 0
    data["room"]["file"] = None
    _refused(_write(tmp_path, data), "room.file")


def test_a_relative_room_file_is_found_next_to_the_plan(base, tmp_path):
    (tmp_path / "rooms").mkdir()
    (tmp_path / "rooms" / "r.json").write_bytes(ROOM_FILE.read_bytes())
    data = copy.deepcopy(base)
    data["room"]["file"] = "rooms/r.json"
    assert run_cli(["fly", _write(tmp_path, data), "--dry-run"])[0] == 0


@pytest.mark.parametrize("origin", [[math.nan, 0.0, 0.0], ["nan", 0.0, 0.0], [0.0, math.inf, 0.0], [1e300, 0, 0]])
def test_a_nan_or_huge_origin_is_exit_2_not_a_geofence_failure(base, tmp_path, origin):
    data = copy.deepcopy(base)
    data["room"]["origin_m"] = origin
    line = _refused(_write(tmp_path, data))  # json.dumps writes NaN and Infinity literals
    assert "geofence" not in line


def test_drone_ids_equal_as_text_are_one_drone(base, tmp_path):
    data = copy.deepcopy(base)
    twin = copy.deepcopy(data["drones"][0])
    twin["id"] = "1"
    data["drones"].append(twin)
    line = _refused(_write(tmp_path, data), "drones[4].id", "drones[0].id")
    assert "'1'" in line and " 1 " in line


def test_ids_in_the_order_must_be_the_plans(base, tmp_path):
    data = copy.deepcopy(base)
    data["order"] = [1, 2, 3, 9]
    _refused(_write(tmp_path, data), "order[3]")


@pytest.mark.parametrize("strategy", ["prioritized", "cbs"])
def test_a_timed_plan_file_carries_its_schedules_and_tick(tmp_path, strategy):
    """Version 2: the schedules read back equal the planner's, and `fly --dry-run` accepts the plan."""
    room_file = path("environments", "thesis-3.json")
    f = tmp_path / "timed.json"
    assert run_cli(["plan", room_file, "--strategy", strategy, "--time-limit", "5", "--out", f])[0] == 0
    data = json.loads(f.read_text())
    assert (data["version"], data["strategy"]) == (2, strategy)
    room = Room.load(room_file)
    report = plan_fleet(room.voxel_map, room.drones, "tello", strategy=strategy, time_limit_s=5)
    plan = FlightPlan.load(f)
    assert plan.time_aware and plan.tick_s == report.tick_s
    assert plan.schedules == report.schedules
    code, out, err = run_cli(["fly", f, "--dry-run"])
    assert code == 0, err
    assert "--style and --mode do not apply" in out


def test_a_sequential_plan_has_no_schedules(base, tmp_path):
    data = copy.deepcopy(base)
    assert data["version"] == 2 and "tick_s" not in data and all("schedule" not in d for d in data["drones"])
    data["drones"][0]["schedule"] = [{"t_s": 0.0, "point_m": [0.0, 0.0, 0.0], "voxel": [0, 0, 0], "kind": "start"},
                                     {"t_s": 1.0, "point_m": [0.0, 0.0, 0.0], "voxel": [0, 0, 0], "kind": "hold"}]
    _refused(_write(tmp_path, data), "drones[0] (drone 1).schedule", "sequential")
    data["version"] = 1
    _refused(_write(tmp_path, data), "drones[0] (drone 1).schedule", "version 2")


def test_a_version_1_file_without_strategy_reads_as_sequential(base, tmp_path):
    data = copy.deepcopy(base)
    del data["strategy"]
    f = _write(tmp_path, data)
    assert read_plan(f)["strategy"] == "sequential"
    assert run_cli(["fly", f, "--dry-run"])[0] == 0


def test_errors_are_invalid_input_naming_the_file(base, tmp_path):
    data = copy.deepcopy(base)
    data["drones"][0]["moves"] = "9"
    f = _write(tmp_path, data)
    with pytest.raises(InvalidInputError, match=r"plan\.json.*drones\[0\] \(drone 1\)\.moves.*expected integer"):
        FlightPlan.load(f)
