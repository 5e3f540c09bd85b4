"""The referee of every fleet test: check_fleet over continuous time, on hand-made schedules.

Every case has an answer worked out by hand from the geometry (0.5 m voxels, 0.5 m
separation along x, y and z between centres; a drone taking off or landing fills its
pad column).
"""

from __future__ import annotations

import numpy as np
import pytest

from uavplan.constraints import TELLO, FlightLimits
from uavplan.fleet.check import check_fleet, check_mapf, check_schedules
from uavplan.fleet.spacetime.schedule import TimedRoute, TimedWaypoint
from uavplan.world.voxel_map import VoxelMap

ROOM = VoxelMap(np.zeros((6, 6, 4), bool), 0.5)


def sched(drone, steps, vm=ROOM):
    """steps: (t_s, voxel, kind); pads (k = 0 at the first and last step) stand on the floor."""
    out = []
    for n, (t, voxel, kind) in enumerate(steps):
        x, y, z = vm.center(voxel)
        on_floor = voxel[2] == 0 and (n in (0, len(steps) - 1) or kind == "hold")
        out.append(TimedWaypoint(float(t), (x, y, vm.origin[2] if on_floor else z), tuple(voxel), kind))
    return TimedRoute(drone, tuple(out))


def flight(drone, pad, cruise, goal, t_takeoff=0, vm=ROOM, takeoff_ticks=6, land_ticks=3):
    """Take off from pad at t_takeoff to the first cruise voxel, one voxel per second, land on goal."""
    steps = [(0, (*pad, 0), "start")]
    if t_takeoff:
        steps.append((t_takeoff, (*pad, 0), "hold"))
    t = t_takeoff + takeoff_ticks
    steps.append((t, cruise[0], "takeoff"))
    for v in cruise[1:]:
        t += 1
        steps.append((t, v, "hold" if v == steps[-1][1] else "move"))
    t += land_ticks
    steps.append((t, (*goal, 0), "land"))
    return sched(drone, steps, vm)


def verdict(*schedules, limits=TELLO, vm=ROOM):
    return check_schedules({s.drone_id: s for s in schedules}, limits, vm)


def test_a_single_drone_alone_is_fine():
    a = flight("a", (0, 0), [(0, 0, 2), (1, 0, 2), (2, 0, 2), (2, 0, 1)], (2, 0))
    assert verdict(a).ok


def test_head_on_swap_in_the_air_is_a_conflict():
    a = flight("a", (0, 0), [(0, 0, 2), (1, 0, 2), (2, 0, 2)], (2, 0))
    b = flight("b", (3, 0), [(3, 0, 2), (2, 0, 2), (1, 0, 2)], (1, 0))
    # a: (0,0,2) at 6 s, (1,0,2) at 7 s; b: (3,0,2) at 6 s, (2,0,2) at 7 s, then they swap 7 -> 8 s
    c = verdict(a, b)
    assert not c.ok and len(c.conflicts) == 1
    conflict = c.conflicts[0]
    assert {conflict.drone_a, conflict.drone_b} == {"a", "b"}
    assert 7.0 < conflict.first_s < 8.0


def test_passing_through_one_voxel_one_second_apart_is_fine():
    a = flight("a", (0, 2), [(0, 2, 2), (1, 2, 2), (2, 2, 2), (3, 2, 2)], (3, 2))      # at (2,2,2) at 8 s
    b = flight("b", (2, 0), [(2, 0, 2), (2, 1, 2), (2, 1, 2), (2, 1, 2), (2, 2, 2), (2, 3, 2)], (2, 3))
    # b reaches (2,2,2) at 10 s, when a left it at 9 s and is one voxel further
    assert verdict(a, b).ok
    b_early = flight("b", (2, 0), [(2, 0, 2), (2, 1, 2), (2, 2, 2), (2, 3, 2)], (2, 3))  # also at 8 s
    assert not verdict(a, b_early).ok


def test_following_round_a_corner_is_a_conflict_but_straight_following_is_not():
    # b leaves (1,0,2) sideways to (1,1,2) while a flies into it from (0,0,2): centres 0.25 m apart mid-way
    a = flight("a", (0, 0), [(0, 0, 2), (1, 0, 2)], (1, 0))   # 6 -> 7 s
    b = flight("b", (1, 0), [(1, 0, 2), (1, 1, 2)], (1, 1))   # 6 -> 7 s
    c = verdict(a, b)
    assert not c.ok
    assert c.conflicts[0].gap_m[0] < 0.5 and c.conflicts[0].gap_m[1] < 0.5
    # b leaves straight ahead along +x: always 0.5 m apart along x
    b_straight = flight("b", (1, 0), [(1, 0, 2), (2, 0, 2)], (2, 0))
    assert verdict(a, b_straight).ok
    # b leaves sideways one second earlier: a enters an empty voxel
    b_before = flight("b", (1, 0), [(1, 0, 2), (1, 1, 2)], (1, 1), takeoff_ticks=5)
    assert verdict(a, b_before).ok


def test_taking_off_under_a_hovering_drone():
    # b hovers at (0,0,1) (0.75 m) for 12 s while a takes off from pad (0,0) to layer 2
    a = flight("a", (0, 0), [(0, 0, 2), (1, 0, 2)], (1, 0), t_takeoff=2)
    b_low = sched("b", [(0, (0, 1, 0), "start"), (6, (0, 1, 2), "takeoff"), (7, (0, 0, 2), "move"),
                        (8, (0, 0, 1), "move"), (14, (0, 0, 1), "hold"), (15, (0, 1, 1), "move"),
                        (18, (0, 1, 0), "land")])
    assert not verdict(a, b_low).ok  # the column (0,0) from the floor to 1.25 m holds b at 0.75 m
    # hovering one layer above the column's top (1.75 m against 1.25 m) keeps 0.5 m
    b_high = sched("b", [(0, (0, 1, 0), "start"), (6, (0, 1, 2), "takeoff"), (7, (0, 1, 3), "move"),
                         (8, (0, 0, 3), "move"), (14, (0, 0, 3), "hold"), (15, (0, 1, 3), "move"),
                         (16, (0, 1, 2), "move"), (17, (0, 1, 1), "move"), (20, (0, 1, 0), "land")])
    c = verdict(a, b_high)
    assert c.ok, c.describe()


def test_a_drone_on_the_floor_and_one_flying_over_it():
    parked = sched("p", [(0, (1, 0, 0), "start"), (20, (1, 0, 0), "hold")])
    over = flight("o", (0, 0), [(0, 0, 2), (0, 0, 1), (1, 0, 1), (2, 0, 1)], (2, 0))   # 0.75 m above the floor
    assert verdict(parked, over).ok
    # landing onto the pad where another drone stands is a conflict
    onto = flight("o", (0, 0), [(0, 0, 2), (1, 0, 2), (1, 0, 1)], (1, 0))
    assert not verdict(parked, onto).ok


def test_smaller_voxels_need_more_room():
    vm = VoxelMap(np.zeros((8, 8, 8), bool), 0.25)
    fine = FlightLimits(name="fine")  # separation 0.5 m = 2 voxels of 0.25 m
    # neighbours 0.25 m apart, hovering side by side
    a = sched("a", [(0, (0, 0, 0), "start"), (6, (0, 0, 4), "takeoff"), (20, (0, 0, 4), "hold"),
                    (23, (0, 0, 0), "land")], vm)
    b = sched("b", [(0, (1, 0, 0), "start"), (6, (1, 0, 4), "takeoff"), (20, (1, 0, 4), "hold"),
                    (23, (1, 0, 0), "land")], vm)
    assert not verdict(a, b, limits=fine, vm=vm).ok
    c = sched("c", [(0, (2, 0, 0), "start"), (6, (2, 0, 4), "takeoff"), (20, (2, 0, 4), "hold"),
                    (23, (2, 0, 0), "land")], vm)
    assert verdict(a, c, limits=fine, vm=vm).ok


@pytest.mark.parametrize("bad, words", [
    ([(0, (0, 0, 0), "start"), (6, (0, 0, 2), "takeoff"), (6.5, (1, 0, 2), "move"), (9.5, (1, 0, 0), "land")],
     "faster than"),
    ([(0, (0, 0, 0), "start"), (6, (0, 0, 2), "takeoff"), (8, (2, 0, 2), "move"), (11, (2, 0, 0), "land")],
     "skips voxels"),
    ([(0, (0, 0, 0), "start"), (6, (0, 0, 2), "takeoff"), (7, (1, 0, 2), "move"), (8, (1, 1, 2), "move"),
      (11, (1, 1, 0), "land")], "occupied"),
    ([(0, (0, 0, 0), "start"), (6, (0, 0, 3), "takeoff"), (9, (1, 0, 0), "land")], "not straight up or down"),
    ([(1, (0, 0, 0), "start"), (7, (0, 0, 2), "takeoff"), (10, (0, 0, 0), "land")], "starts at 1.0 s"),
])
def test_single_schedule_faults_are_named(bad, words):
    vm = VoxelMap.from_voxels((6, 6, 4), [(1, 1, 2)], 0.5)
    c = check_schedules({"x": sched("x", bad, vm)}, TELLO, vm)
    assert not c.ok and any(words in p and "'x'" in p for p in c.problems), c.problems


def test_the_end_pad_is_checked():
    a = flight("a", (0, 0), [(0, 0, 2), (1, 0, 2)], (1, 0))
    c = check_schedules({"a": a}, TELLO, ROOM, pads={"a": ((0, 0), (4, 4))})
    assert any("goal pad (4, 4)" in p for p in c.problems)


def test_mapf_rules():
    free = np.zeros((3, 3), bool)
    # a rotation of four agents round a 2 x 2 square is allowed, a swap is not
    rot = [[(0, 0), (1, 0)], [(1, 0), (1, 1)], [(1, 1), (0, 1)], [(0, 1), (0, 0)]]
    assert check_mapf(free, [p[0] for p in rot], [p[-1] for p in rot], rot) == []
    assert check_mapf(free, [(0, 0), (0, 2)], [(0, 2), (0, 0)], [[(0, 0), (0, 1), (0, 2)], [(0, 2), (0, 1), (0, 0)]]
                      ) == ["agents 0 and 1 are both on (0, 1) at tick 1"]
    # an agent that arrived stays: another one passing over its goal later collides with it
    faults = check_mapf(free, [(0, 0), (2, 0)], [(1, 0), (0, 0)], [[(0, 0), (1, 0)], [(2, 0), (2, 0), (1, 0), (0, 0)]])
    assert faults == ["agents 0 and 1 are both on (1, 0) at tick 2"]
    assert check_mapf(free, [(0, 0)], [(2, 2)], [[(0, 0), (1, 1), (2, 2)]])[0].startswith("agent 0 jumps")


def test_a_failed_drone_stands_on_its_pad():
    from uavplan.fleet.report import DroneFailure, DronePlan, PlanReport, Reason

    a = flight("a", (0, 0), [(0, 0, 2), (1, 0, 2), (1, 0, 1)], (1, 0))  # lands on pad (1, 0)
    plan = DronePlan("a", (0, 0), (1, 0), a.voxels, (), 0.0, 0.0, 0.0, 0.0, 0.0, 0, 0.0)
    failed = DroneFailure("b", Reason.NO_ROUTE, "drone 'b': no route", (1, 0), (5, 5))
    report = PlanReport({"a": plan, "b": failed}, ("a", "b"), TELLO, 0.5, voxel_map=ROOM, schedules={"a": a})
    c = check_fleet(report)
    assert not c.ok and {c.conflicts[0].drone_a, c.conflicts[0].drone_b} == {"a", "b"}
    assert check_fleet(report, standing_failures=False).ok
    far = DroneFailure("b", Reason.NO_ROUTE, "drone 'b': no route", (4, 4), (5, 5))
    assert check_fleet(PlanReport({"a": plan, "b": far}, ("a", "b"), TELLO, 0.5, voxel_map=ROOM)).ok
