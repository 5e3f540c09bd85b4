"""check_route and separation_problems catch every kind of bad route (and accept good ones)."""

from __future__ import annotations

import numpy as np
import pytest

from tests.voxel_oracle import too_close
from uavplan.constraints import TELLO, THESIS
from uavplan.route.check import check_route, separation_problems
from uavplan.world.voxel_map import VoxelMap

EMPTY = VoxelMap(np.zeros((6, 3, 4), bool), 0.5)
GOOD = [(0, 0, 0), (0, 0, 1), (0, 0, 2), (1, 0, 2), (2, 0, 2), (2, 1, 2), (2, 1, 1), (2, 1, 0)]


def test_a_good_route_passes_with_its_pads():
    assert check_route(GOOD, EMPTY, TELLO, (0, 0), (2, 1)) == []
    assert check_route(GOOD, EMPTY, THESIS, (0, 0), (2, 1)) == []


@pytest.mark.parametrize(("route", "limits", "words"), [
    ([(0, 0, 0)], TELLO, "at least two"),
    ([*GOOD[:3], (2, 0, 2), *GOOD[4:]], TELLO, "not a 6-connected move"),  # a jump of two voxels
    ([*GOOD[:4], (2, 1, 2), *GOOD[6:]], TELLO, "not a 6-connected move"),  # a diagonal
    ([(0, 0, 0), (1, 0, 0), (1, 0, 1), (1, 0, 2), (2, 0, 2), (2, 0, 1), (2, 0, 0)], TELLO, "climb straight up"),
    ([(0, 0, 0), (0, 0, 1), (0, 0, 2), (1, 0, 2), (1, 0, 1), (1, 0, 0), (2, 0, 0)], TELLO, "descend straight down"),
    ([(0, 0, 0), (0, 0, 1), (0, 0, 2), (1, 0, 2), (1, 0, 1), (2, 0, 1), (2, 0, 0)], TELLO, []),  # lands from 0.75 m
    ([(0, 0, 0), (0, 0, 1), (0, 0, 2), (0, 0, 3), (1, 0, 3), (1, 0, 2), (1, 0, 1), (1, 0, 0)],
     TELLO.__class__(max_height_m=1.5), "above the maximum"),
    ([(0, 0, 0), (0, 0, 1), (0, 0, 2), (0, 0, 3), (1, 0, 3), (1, 0, 2), (1, 0, 1), (1, 0, 0)], TELLO, []),
    ([(0, 0, 0), (0, 0, 1), (0, 0, 2), (9, 0, 2)], TELLO, "outside the room"),
    ([(0, 0, 0), (0, 0, 1), (0, 0, 2), (0, 0, 1), (0, 0, 0)], TELLO, []),  # hover over the pad and land
    ([(0, 0, 0), (0, 0, 1), (0, 0, 0)], TELLO, "too few"),
])
def test_bad_routes_are_named(route, limits, words):
    problems = check_route(route, EMPTY, limits)
    if words == []:
        assert problems == []
    else:
        assert any(words in p for p in problems), problems


def test_occupied_voxels_below_minimum_and_support():
    vm = VoxelMap.from_voxels((6, 3, 4), [(1, 0, 2), (2, 0, 0)], 0.5)
    problems = check_route(GOOD, vm, TELLO)
    assert any("(1, 0, 2) is occupied" in p for p in problems)
    # a cruise voxel in layer 0 (0.25 m) is below the 0.5 m minimum
    low = [(0, 0, 0), (0, 0, 1), (0, 0, 2), (1, 0, 2), (1, 0, 1), (1, 0, 0), (2, 0, 0), (2, 0, 1), (2, 1, 1),
           (2, 1, 0)]
    assert any("below the minimum" in p for p in check_route(low, EMPTY, TELLO))
    # thesis preset: (2, 0, 1) stands on the occupied (2, 0, 0)
    route = [(0, 0, 0), (0, 0, 1), (0, 0, 2), (1, 0, 2), (1, 0, 1), (2, 0, 1), (3, 0, 1), (3, 0, 0)]
    vm2 = VoxelMap.from_voxels((6, 3, 4), [(2, 0, 0)], 0.5)
    assert check_route(route, vm2, TELLO) == []
    assert any("(2, 0, 1) has no free voxel below" in p for p in check_route(route, vm2, THESIS))


def test_wrong_pads_and_extra_obstacles():
    assert any("start pad" in p for p in check_route(GOOD, EMPTY, TELLO, start_cell=(1, 0)))
    assert any("goal pad" in p for p in check_route(GOOD, EMPTY, TELLO, goal_cell=(2, 2)))
    extra = np.zeros(EMPTY.shape, bool)
    extra[2, 0, 2] = True
    assert any("(2, 0, 2) is occupied" in p for p in check_route(GOOD, EMPTY, TELLO, blocked=extra))


def test_diagonal_moves_need_a_free_bounding_box():
    lim = TELLO.with_connectivity(26)
    route = [(0, 0, 0), (0, 0, 1), (0, 0, 2), (1, 1, 2), (2, 1, 1), (2, 1, 0)]
    assert check_route(route, EMPTY, lim) == []
    assert any("not a 18-connected" in p for p in
               check_route([(0, 0, 0), (0, 0, 1), (0, 0, 2), (1, 1, 3), (1, 1, 2), (1, 1, 1), (1, 1, 0)], EMPTY,
                           TELLO.with_connectivity(18)))
    corner = VoxelMap.from_voxels((6, 3, 4), [(1, 0, 2)], 0.5)
    assert any("cuts the occupied voxel (1, 0, 2)" in p for p in check_route(route, corner, lim))


def test_the_climb_after_take_off_must_be_one_the_sdk_can_fly():
    # 0.25 m voxels: layer 3 (0.875 m) is 7.5 cm above the 0.8 m take-off, layer 4 (1.125 m) 32.5 cm
    room = VoxelMap(np.zeros((6, 1, 8), bool), 0.25)
    short = [(0, 0, k) for k in range(4)] + [(1, 0, 3), (2, 0, 3)] + [(2, 0, k) for k in (2, 1, 0)]
    assert any("climb straight up from its start pad to layer 4" in p for p in check_route(short, room, TELLO))
    flyable = [(0, 0, k) for k in range(5)] + [(1, 0, 4), (2, 0, 4), (2, 0, 3)] + [(2, 0, k) for k in (2, 1, 0)]
    assert check_route(flyable, room, TELLO) == []


def test_no_route_cruises_or_lands_in_the_pads_layer():
    # 1 m voxels: layer 0's centre is at the 0.5 m minimum height, but layer 0 holds the pads
    room = VoxelMap(np.zeros((4, 1, 3), bool), 1.0)
    low = [(0, 0, 0), (0, 0, 1), (0, 0, 0), (1, 0, 0), (2, 0, 0)]
    problems = check_route(low, room, TELLO)
    assert any("descend straight down from layer 1" in p for p in problems), problems
    assert any("(1, 0, 0) is in layer 0" in p for p in problems), problems
    assert check_route([(0, 0, 0), (0, 0, 1), (1, 0, 1), (2, 0, 1), (2, 0, 0)], room, TELLO) == []


@pytest.mark.parametrize("voxel", [0.2, 0.25, 0.5, 1.0])
def test_separation_problems_match_a_brute_force_check(voxel):
    rng = np.random.default_rng(int(voxel * 100))
    routes = {k: [tuple(int(c) for c in rng.integers(0, 6, 3)) for _ in range(12)] for k in "abc"}
    expected = sum(len(too_close(routes[a], routes[b], voxel, 0.5, 0.5)) for a, b in (("a", "b"), ("a", "c"),
                                                                                        ("b", "c")))
    problems = separation_problems(routes, voxel, TELLO)
    assert len(problems) == expected
    if voxel == 0.5:  # two different voxels are always 0.5 m apart along some axis
        assert all("(dx, dy, dz" in p for p in problems)
        shared = sum(len(set(routes[a]) & set(routes[b])) for a, b in (("a", "b"), ("a", "c"), ("b", "c")))
        assert len(problems) >= shared


def test_separation_names_the_drones():
    problems = separation_problems({1: [(0, 0, 2)], 2: [(1, 0, 2)], 3: [(3, 0, 2)]}, 0.25, TELLO)
    assert problems == ["drones 1 and 2 are too close at voxels (0, 0, 2) and (1, 0, 2) (dx, dy, dz = 0.25, 0, 0 m)"]
