"""plan_fleet on random rooms: valid routes, separation voxel by voxel, optimal for what was left.

Every check here is independent of the planner: routes by check_route, separation and
reasons by brute force, costs by the scipy shortest path of tests/voxel_oracle.py on a
room where the earlier routes and the other pads are blocked by hand.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from tests.voxel_oracle import constrained_cost, landing_layer, takeoff_layer, too_close
from uavplan.constraints import TELLO, THESIS
from uavplan.fleet import Reason, plan_fleet
from uavplan.fleet.order import candidate_orders
from uavplan.mission import to_mission
from uavplan.route.check import check_route
from uavplan.world.rooms import DroneTask
from uavplan.world.voxel_map import VoxelMap

PRESETS = {"tello": TELLO, "thesis": THESIS}
PRE_CHECKS = (Reason.OUTSIDE_ROOM, Reason.PAD_BLOCKED, Reason.PAD_CONFLICT)


@st.composite
def fleets(draw):
    voxel = draw(st.sampled_from([0.25, 0.5]))
    limits = PRESETS[draw(st.sampled_from(sorted(PRESETS)))].with_connectivity(draw(st.sampled_from([6, 6, 18, 26])))
    takeoff = takeoff_layer(limits, voxel)
    nx, ny = draw(st.integers(3, 16)), draw(st.integers(2, 16))
    nz = draw(st.integers(takeoff + 1, max(takeoff + 1, 8)))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    blocked = rng.random((nx, ny, nz)) < draw(st.sampled_from([0.0, 0.05, 0.15, 0.3]))
    n = draw(st.integers(2, 6))
    cell = st.tuples(st.integers(-1, nx), st.integers(0, ny - 1)) if draw(st.integers(0, 3)) == 0 else \
        st.tuples(st.integers(0, nx - 1), st.integers(0, ny - 1))
    drones = [DroneTask(f"d{k}", draw(cell), draw(cell)) for k in range(n)]
    for d in drones:  # keep most pad columns free so that routes get searched
        for i, j in (d.start_cell, d.goal_cell):
            if 0 <= i < nx and draw(st.integers(0, 3)):
                blocked[i, j, :] = False
    return VoxelMap(blocked, voxel), limits, drones


def _box_block(shape, voxels, rh, rv):
    """Voxels within (rh, rh, rv) of any of ``voxels``, by slicing one voxel at a time."""
    out = np.zeros(shape, bool)
    for i, j, k in voxels:
        out[max(0, i - rh): i + rh + 1, max(0, j - rh): j + rh + 1, max(0, k - rv): k + rv + 1] = True
    return out


@given(fleets())
def test_fleet_routes_are_valid_separated_and_optimal_for_what_was_left(case):
    vm, limits, drones = case
    report = plan_fleet(vm, drones, limits)
    assert list(report.results) == [d.id for d in drones]
    v = vm.voxel_size
    rh = max(0, math.ceil(limits.separation_horizontal_m / v - 1e-9) - 1)
    rv = max(0, math.ceil(limits.separation_vertical_m / v - 1e-9) - 1)
    by_id = {d.id: d for d in drones}
    reserved = [d for d in drones if report[d.id].ok or report[d.id].reason not in PRE_CHECKS]
    earlier_routes: list = []
    for k in report.order:
        d, r = by_id[k], report[k]
        assert r.drone_id == k and (r.start_cell, r.goal_cell) == (d.start_cell, d.goal_cell)
        others = [p for o in reserved if o.id != k for p in (o.start_cell, o.goal_cell)]
        columns = _box_block(vm.shape, [(i, j, kk) for i, j in others for kk in range(vm.shape[2])], rh, 0)
        routes = _box_block(vm.shape, [p for route in earlier_routes for p in route], rh, rv)
        if r.ok:
            assert check_route(r.route, vm, limits, d.start_cell, d.goal_cell) == []
            cost = constrained_cost(vm.blocked | columns | routes, v, limits, d.start_cell, d.goal_cell,
                                    limits.connectivity)
            assert (cost + 1) * v == pytest.approx(r.length_m)
            pts = [list(vm.center(p)) for p in r.route]
            pts[0][2] = pts[-1][2] = 0.0
            assert sum(math.dist(a, b) for a, b in zip(pts, pts[1:])) == pytest.approx(r.length_m)
            # the time of the route's own SDK mission, which is longer than cruising the length
            # (take-off, accelerations, landing, the gaps between commands)
            # (every planned route is one the SDK can fly)
            mission_time = to_mission(r, limits, "compact", takeoff_height_m=0.8).predicted_time_s
            assert r.predicted_time_s > r.length_m / limits.cruise_speed_m_s
            assert r.predicted_time_s == pytest.approx(mission_time)
            earlier_routes.append(r.route)
            continue
        assert str(k) in r.message
        inside = all(0 <= i < vm.shape[0] and 0 <= j < vm.shape[1] for i, j in (d.start_cell, d.goal_cell))
        assert (r.reason == Reason.OUTSIDE_ROOM) == (not inside)
        if r.reason == Reason.PAD_BLOCKED:
            t = takeoff_layer(limits, v)
            low = landing_layer(limits, v)
            si, sj = d.start_cell
            gi, gj = d.goal_cell
            assert vm.blocked[si, sj, : t + 1].any() or vm.blocked[gi, gj, : low + 1].any()
        elif r.reason == Reason.PAD_CONFLICT:
            near = [o for o in drones if o.id != k and any(
                max(abs(a[0] - b[0]), abs(a[1] - b[1])) <= rh
                for a in (d.start_cell, d.goal_cell) for b in (o.start_cell, o.goal_cell))]
            assert set(r.blocking) <= {o.id for o in near} and r.blocking
        elif r.reason == Reason.NO_ROUTE:
            assert math.isinf(constrained_cost(vm.blocked | columns, v, limits, d.start_cell, d.goal_cell,
                                               limits.connectivity))
        elif r.reason == Reason.BLOCKED_BY_EARLIER_ROUTES:
            assert math.isfinite(constrained_cost(vm.blocked | columns, v, limits, d.start_cell, d.goal_cell,
                                                  limits.connectivity))
            assert math.isinf(constrained_cost(vm.blocked | columns | routes, v, limits, d.start_cell,
                                               d.goal_cell, limits.connectivity))
            assert r.blocking and set(r.blocking) <= {o for o in report.order if report[o].ok}
    # Table I, voxel by voxel, between every pair of planned routes ...
    plans = list(report.plans.values())
    for a, b in itertools.combinations(plans, 2):
        assert too_close(a.route, b.route, v, limits.separation_horizontal_m, limits.separation_vertical_m) == []
    # ... and between every route and every other reserved pad column, floor to ceiling
    for a in plans:
        for o in reserved:
            if o.id != a.drone_id:
                column = [(i, j, kk) for i, j in (o.start_cell, o.goal_cell) for kk in range(vm.shape[2])]
                assert too_close(a.route, column, v, limits.separation_horizontal_m, math.inf) == []


@given(fleets())
def test_the_order_search_never_plans_fewer_drones(case):
    vm, limits, drones = case
    base = plan_fleet(vm, drones, limits)
    searched = plan_fleet(vm, drones, limits, try_orders=4, seed=3)
    assert len(searched.plans) >= len(base.plans)
    assert sorted(map(str, searched.order)) == sorted(str(d.id) for d in drones)
    assert 1 <= searched.orders_tried <= 5
    again = plan_fleet(vm, drones, limits, order=searched.order)
    assert {k: getattr(r, "route", None) for k, r in again.results.items()} == \
        {k: getattr(r, "route", None) for k, r in searched.results.items()}


def test_candidate_orders_are_bounded_and_distinct():
    rng = np.random.default_rng(0)
    orders = list(candidate_orders(tuple(range(6)), [4, 5], 10, rng))
    assert len(orders) == 10 and len(set(orders)) == 10 and tuple(range(6)) not in orders
    assert orders[:3] == [(4, 0, 1, 2, 3, 5), (5, 0, 1, 2, 3, 4), (4, 5, 0, 1, 2, 3)]
    assert all(sorted(o) == list(range(6)) for o in orders)
    assert len(list(candidate_orders((1, 2), [2], 10, rng))) == 1  # only one other order exists


def test_smaller_voxels_keep_the_separation_by_inflation():
    # the thesis's crossing room 3 at 0.25 m: pads 0.5 m apart, routes must keep 0.5 m
    vm = VoxelMap(np.zeros((12, 12, 8), bool), 0.25)
    drones = [(1, (0, 0), (10, 10)), (2, (0, 4), (10, 6)), (3, (0, 6), (10, 4)), (4, (0, 10), (10, 0))]
    report = plan_fleet(vm, drones, TELLO)
    assert report.all_planned
    for a, b in itertools.combinations(report.plans.values(), 2):
        assert too_close(a.route, b.route, 0.25, 0.5, 0.5) == []
    # without the inflation (no separation asked) the same drones come closer than 0.5 m
    loose = plan_fleet(vm, drones, TELLO.__class__(separation_horizontal_m=0.25, separation_vertical_m=0.25))
    assert any(too_close(a.route, b.route, 0.25, 0.5, 0.5)
               for a, b in itertools.combinations(loose.plans.values(), 2))


def test_diagonal_moves_report_their_gain_against_six():
    vm = VoxelMap(np.zeros((6, 6, 4), bool), 0.5)
    report = plan_fleet(vm, [(1, (0, 0), (5, 5))], TELLO, connectivity=26)
    # climb to 1.25 m, fly (5, 5, -1) voxels with 4 face diagonals and one cube diagonal, land from 0.75 m
    diagonal = 1.25 + 0.5 * (4 * math.sqrt(2) + math.sqrt(3)) + 0.75
    straight = 1.25 + 0.5 * 11 + 0.75
    assert report[1].length_m == pytest.approx(diagonal)
    c = report.comparison
    assert (c.connectivity, c.baseline_connectivity) == (26, 6)
    assert c.baseline_length_m == pytest.approx(straight) and c.length_m == pytest.approx(diagonal)
    assert c.shorter_percent == pytest.approx(100 * (1 - diagonal / straight))
    assert c.faster_percent == pytest.approx(100 * (1 - c.time_s / c.baseline_time_s))
    assert plan_fleet(vm, [(1, (0, 0), (5, 5))], TELLO).comparison is None
