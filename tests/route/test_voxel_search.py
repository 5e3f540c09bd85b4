"""Constrained voxel A* (Reibán 2021, Fig. 42-44) against an independent shortest path."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from tests.voxel_oracle import constrained_cost, plain_cost, takeoff_layer
from uavplan.constraints import TELLO, THESIS, FlightLimits
from uavplan.errors import InvalidInputError
from uavplan.route.check import check_route
from uavplan.route.plan import COLUMN_BLOCKED, NO_ROUTE, OUTSIDE_ROOM, grid_search, plan_route
from uavplan.world.voxel_map import VoxelMap

PRESETS = {"tello": TELLO, "thesis": THESIS}


@st.composite
def rooms(draw, max_xy=24, max_z=8):
    voxel = draw(st.sampled_from([0.25, 0.5]))
    limits = PRESETS[draw(st.sampled_from(sorted(PRESETS)))]
    limits = limits.with_connectivity(draw(st.sampled_from([6, 6, 18, 26])))
    takeoff = takeoff_layer(limits, voxel)
    nx = draw(st.integers(2, max_xy))
    ny = draw(st.integers(1, max_xy))
    nz = draw(st.integers(takeoff + 1, max(takeoff + 1, max_z)))
    density = draw(st.sampled_from([0.0, 0.1, 0.25, 0.4]))
    seed = draw(st.integers(0, 2**32 - 1))
    blocked = np.random.default_rng(seed).random((nx, ny, nz)) < density
    start = (draw(st.integers(0, nx - 1)), draw(st.integers(0, ny - 1)))
    goal = (draw(st.integers(0, nx - 1)), draw(st.integers(0, ny - 1)))
    if draw(st.booleans()):  # mostly keep the pads' columns free, so that routes are searched
        blocked[start[0], start[1], :] = False
        blocked[goal[0], goal[1], :] = False
    return VoxelMap(blocked, voxel), limits, start, goal


@given(rooms())
def test_constrained_cost_equals_independent_shortest_path(case):
    vm, limits, start, goal = case
    expected = constrained_cost(vm.blocked, vm.voxel_size, limits, start, goal, limits.connectivity)
    for engine in ("kernel", "reference"):
        r = plan_route(vm, start, goal, limits, engine=engine)
        assert r.found == math.isfinite(expected), (engine, r.message)
        if r.found:
            assert r.cost == pytest.approx(expected, abs=1e-9)
            assert check_route(r.path, vm, limits, start, goal) == []
            steps = sum(math.dist(a, b) for a, b in zip(r.path, r.path[1:]))
            assert steps == pytest.approx(r.cost)


@given(rooms(max_xy=12, max_z=6))
def test_kernel_and_reference_agree(case):
    vm, limits, start, goal = case
    a = plan_route(vm, start, goal, limits, engine="kernel")
    b = plan_route(vm, start, goal, limits, engine="reference")
    assert (a.found, a.reason) == (b.found, b.reason)
    if a.found:
        assert a.cost == pytest.approx(b.cost, abs=1e-9)
        if limits.connectivity == 6:  # same heuristic and tie-breaking: the same route
            assert a.path == b.path


@given(st.integers(0, 2**32 - 1), st.sampled_from([6, 18, 26]), st.sampled_from([0.1, 0.3]))
def test_grid_search_equals_independent_shortest_path(seed, connectivity, density):
    rng = np.random.default_rng(seed)
    blocked = rng.random((8, 7, 5)) < density
    start, goal = (0, 0, 0), (7, 6, 4)
    blocked[start] = blocked[goal] = False
    expected = plain_cost(blocked, start, goal, connectivity)
    for engine in ("kernel", "reference"):
        r = grid_search(blocked, start, goal, connectivity, engine=engine, trace=True)
        assert r.found == math.isfinite(expected)
        if r.found:
            assert r.cost == pytest.approx(expected)


def test_plain_route_slides_along_the_floor_but_constrained_one_climbs_first():
    # Fig. 42 against Fig. 44: an empty thesis-sized room, start (1, 0, 0), goal (4, 1, 3)
    vm = VoxelMap(np.zeros((6, 6, 4), bool), 0.5)
    plain = grid_search(vm, (1, 0, 0), (4, 1, 3), engine="reference")
    assert plain.cost == 7.0  # 3 + 1 + 3 steps, Manhattan
    assert plain.path[1][2] == 0  # its first move stays on the floor layer
    assert check_route(plain.path, vm, TELLO) != []
    r = plan_route(vm, (1, 0), (4, 1), TELLO)
    assert r.path[:3] == ((1, 0, 0), (1, 0, 1), (1, 0, 2))
    assert r.path[-2:] == ((4, 1, 1), (4, 1, 0))
    # climb 2, across 3 + 1, down 1 to the landing layer, descend 1
    assert r.cost == 2 + 4 + 1 + 1


def test_support_rule_keeps_a_free_voxel_under_the_route():
    # a low block under the straight line: the thesis preset must not fly right above it
    vm = VoxelMap.from_voxels((6, 1, 4), [(2, 0, 1)], 0.5)
    tello = plan_route(vm, (0, 0), (5, 0), TELLO)
    thesis = plan_route(vm, (0, 0), (5, 0), THESIS)
    assert (2, 0, 2) in tello.path
    assert (2, 0, 2) not in thesis.path and (2, 0, 3) in thesis.path
    assert thesis.cost == tello.cost + 2


def test_outside_pads_are_reported_by_role():
    vm = VoxelMap(np.zeros((4, 4, 4), bool), 0.5)
    r = plan_route(vm, (0, 0), (4, 1), TELLO)
    assert (r.found, r.reason, r.where, r.cell) == (False, OUTSIDE_ROOM, "goal", (4, 1))
    r = plan_route(vm, (-1, 0), (2, 2), TELLO)
    assert (r.reason, r.where) == (OUTSIDE_ROOM, "start")


@pytest.mark.parametrize(("voxel", "role", "what"), [
    ((0, 0, 0), "start", "pad"), ((0, 0, 2), "start", "climb column"),
    ((3, 3, 0), "goal", "pad"), ((3, 3, 1), "goal", "descent column"),
])
def test_blocked_columns_say_which(voxel, role, what):
    vm = VoxelMap.from_voxels((4, 4, 4), [voxel], 0.5)
    r = plan_route(vm, (0, 0), (3, 3), TELLO)
    assert (r.found, r.reason, r.where, r.cell) == (False, COLUMN_BLOCKED, role, voxel)
    assert what in r.message and str(voxel) in r.message


def test_a_voxel_above_the_descent_column_is_not_part_of_it():
    vm = VoxelMap.from_voxels((4, 4, 4), [(3, 3, 2), (3, 3, 3)], 0.5)
    r = plan_route(vm, (0, 0), (3, 3), TELLO)
    assert r.found and r.path[-2:] == ((3, 3, 1), (3, 3, 0))


def test_no_route_when_a_wall_closes_the_band():
    blocked = np.zeros((6, 4, 4), bool)
    blocked[3, :, 1:] = True  # a wall from 0.5 m up: only the floor layer stays open
    r = plan_route(VoxelMap(blocked, 0.5), (0, 0), (5, 0), TELLO)
    assert (r.found, r.reason) == (False, NO_ROUTE)
    assert grid_search(blocked, (0, 0, 0), (5, 0, 0)).found  # plain A* crawls under it


def test_bad_limits_for_the_room_are_errors():
    vm = VoxelMap(np.zeros((4, 4, 2), bool), 0.5)  # 1 m high: layer centres 0.25 and 0.75 m, none at 0.8 m
    with pytest.raises(InvalidInputError, match="take-off height"):
        plan_route(vm, (0, 0), (3, 3), TELLO)
    with pytest.raises(InvalidInputError, match="smallest move"):
        plan_route(VoxelMap(np.zeros((20, 20, 20), bool), 0.1), (0, 0), (3, 3), TELLO)
    with pytest.raises(InvalidInputError, match="engine"):
        plan_route(VoxelMap(np.zeros((4, 4, 4), bool), 0.5), (0, 0), (3, 3), TELLO, engine="fast")
    with pytest.raises(InvalidInputError, match="shape"):
        plan_route(VoxelMap(np.zeros((4, 4, 4), bool), 0.5), (0, 0), (3, 3), TELLO,
                   extra_blocked=np.zeros((4, 4, 3), bool))


def test_custom_limits_change_the_layers():
    high = FlightLimits(name="high", takeoff_height_m=1.5, min_height_m=1.2, max_height_m=1.8)
    r = plan_route(VoxelMap(np.zeros((4, 1, 6), bool), 0.5), (0, 0), (3, 0), high)
    assert {v[2] for v in r.path[3:-3]} <= {2, 3}  # take-off layer 3 (1.75 m), landing layer 2 (1.25 m)
    assert r.path[:4] == tuple((0, 0, k) for k in range(4))
    assert r.path[-3:] == ((3, 0, 2), (3, 0, 1), (3, 0, 0))
