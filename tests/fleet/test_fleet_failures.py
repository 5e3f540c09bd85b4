"""Each failure reason, with a message that names the drone; the others are still planned (Fig. 50)."""

from __future__ import annotations

import numpy as np
import pytest

from uavplan.constraints import TELLO
from uavplan.data import data_dir
from uavplan.errors import InvalidInputError
from uavplan.fleet import DroneFailure, DronePlan, Reason, plan_fleet
from uavplan.world.rooms import DroneTask, Room
from uavplan.world.voxel_map import VoxelMap

EMPTY = VoxelMap(np.zeros((8, 8, 4), bool), 0.5)


def _one(room, drones, drone_id, **kwargs):
    report = plan_fleet(room, drones, TELLO, **kwargs)
    return report, report[drone_id]


@pytest.mark.parametrize(("start", "goal", "role"), [((-1, 0), (3, 3), "start"), ((0, 0), (8, 2), "goal")])
def test_outside_the_room(start, goal, role):
    report, f = _one(EMPTY, [("ok", (1, 1), (6, 6)), ("lost", start, goal)], "lost")
    assert f.reason == Reason.OUTSIDE_ROOM and f"drone 'lost': its {role} pad" in f.message
    assert report["ok"].ok


@pytest.mark.parametrize(("voxel", "words"), [
    ((2, 2, 0), "start pad at voxel (2, 2, 0)"), ((2, 2, 2), "start climb column at voxel (2, 2, 2)"),
    ((5, 5, 0), "goal pad at voxel (5, 5, 0)"), ((5, 5, 1), "goal descent column at voxel (5, 5, 1)"),
])
def test_pad_or_column_blocked(voxel, words):
    room = VoxelMap.from_voxels((8, 8, 4), [voxel], 0.5)
    report, f = _one(room, [(7, (2, 2), (5, 5)), (8, (0, 7), (7, 0))], 7)
    assert (f.reason, f.cell) == (Reason.PAD_BLOCKED, voxel)
    assert f.message == f"drone 7: an obstacle blocks its {words}"
    assert report[8].ok


def test_pad_conflict_same_pad_and_too_close_for_smaller_voxels():
    report, f = _one(EMPTY, [(1, (0, 0), (7, 7)), (2, (7, 7), (0, 5))], 2)
    assert f.reason == Reason.PAD_CONFLICT and f.blocking == (1,) and "drone 2" in f.message
    assert report[1].ok
    fine = VoxelMap(np.zeros((16, 16, 8), bool), 0.25)
    # pads 0.25 m apart: closer than the 0.5 m separation; 0.5 m apart is fine
    report = plan_fleet(fine, [(1, (0, 0), (15, 15)), (2, (1, 0), (15, 0)), (3, (0, 2), (15, 8))], TELLO)
    assert report[2].reason == Reason.PAD_CONFLICT and report[1].ok and report[3].ok


def test_no_route_when_the_goal_is_walled_in():
    blocked = np.zeros((8, 8, 4), bool)
    blocked[4:7, 4:7, :] = True
    blocked[5, 5, :] = False  # the goal column is free but walled in on every side
    report, f = _one(VoxelMap(blocked, 0.5), [(1, (0, 0), (5, 5)), (2, (0, 7), (7, 0))], 1)
    assert f.reason == Reason.NO_ROUTE and "drone 1: no route from pad (0, 0) to pad (5, 5)" in f.message
    assert report[2].ok


def test_no_route_because_the_other_pads_close_the_way():
    # a corridor one voxel wide (j = 1) between walls; drone 2's pad sits in it
    blocked = np.ones((8, 3, 4), bool)
    blocked[:, 1, :] = False
    report, f = _one(VoxelMap(blocked, 0.5), [(1, (0, 1), (7, 1)), (2, (4, 1), (5, 1))], 1)
    assert f.reason == Reason.NO_ROUTE and "reserved pad columns of drone(s) 2" in f.message
    assert f.blocking == (2,) and report[2].ok


def test_blocked_by_earlier_routes_and_the_order_search():
    room = Room.load(data_dir() / "environments" / "two-doors.json")
    report = plan_fleet(room.voxel_map, room.drones, TELLO)
    f = report[2]
    assert f.reason == Reason.BLOCKED_BY_EARLIER_ROUTES and f.blocking == (1,)
    assert "drone 2: no route left by the drones planned before it" in f.message
    assert report[1].ok and report.order == (1, 2)
    searched = plan_fleet(room.voxel_map, room.drones, TELLO, try_orders=5)
    assert searched.all_planned and searched.order == (2, 1) and searched.orders_tried == 2
    assert list(searched.results) == [1, 2]  # still keyed and listed as given
    assert plan_fleet(room.voxel_map, room.drones, TELLO, order=[2, 1]).all_planned


def test_a_failure_shifts_nothing():
    # the original dropped a failed route from its list, so later routes went to the wrong drone
    drones = [DroneTask(1, (0, 0), (7, 0)), DroneTask(2, (0, 3), (9, 9)), DroneTask(3, (0, 7), (7, 7))]
    report = plan_fleet(EMPTY, drones, TELLO)
    assert isinstance(report[2], DroneFailure) and isinstance(report[3], DronePlan)
    assert report[3].route[0][:2] == (0, 7) and report[3].route[-1][:2] == (7, 7)
    assert report[1].route[-1][:2] == (7, 0)
    assert set(report.plans) == {1, 3} and set(report.failures) == {2} and not report.all_planned
    assert report.routes == {1: report[1].route, 3: report[3].route}


def test_bad_fleet_input_is_an_error():
    with pytest.raises(InvalidInputError, match="used twice"):
        plan_fleet(EMPTY, [(1, (0, 0), (1, 1)), (1, (2, 2), (3, 3))], TELLO)
    with pytest.raises(InvalidInputError, match="every drone id exactly once"):
        plan_fleet(EMPTY, [(1, (0, 0), (1, 1)), (2, (2, 2), (3, 3))], TELLO, order=[1, 1])
    with pytest.raises(InvalidInputError, match="take-off height"):
        plan_fleet(VoxelMap(np.zeros((4, 4, 2), bool), 0.5), [(1, (0, 0), (3, 3))], TELLO)
    with pytest.raises(InvalidInputError, match="smallest move"):
        plan_fleet(VoxelMap(np.zeros((4, 4, 40), bool), 0.1), [(1, (0, 0), (3, 3))], TELLO)
    with pytest.raises(InvalidInputError, match="a drone must be"):
        plan_fleet(EMPTY, [42], TELLO)
    with pytest.raises(InvalidInputError, match="try_orders"):
        plan_fleet(EMPTY, [(1, (0, 0), (1, 1))], TELLO, try_orders=-1)
