"""plan_fleet: the three strategies on the thesis's rooms and random rooms, one report, clear errors."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from uavplan.constraints import TELLO, THESIS, FlightLimits
from uavplan.data import REPO_ROOT
from uavplan.errors import InvalidInputError
from uavplan.fleet import STRATEGIES, plan_fleet
from uavplan.fleet.check import check_fleet
from uavplan.fleet.flight_time import predicted_time_s
from uavplan.fleet.report import DroneFailure, DronePlan, PlanReport, Reason
from uavplan.fleet.scenarios import random_scenario
from uavplan.fleet.spacetime import timed_route_from_route
from uavplan.world.rooms import Room
from uavplan.world.voxel_map import VoxelMap

ONE_LAYER = FlightLimits(name="one-layer", takeoff_height_m=1.0, min_height_m=1.0, max_height_m=1.25)


def thesis_room(n):
    return Room.load(REPO_ROOT / "data" / "environments" / f"thesis-{n}.json")


@pytest.mark.parametrize("n", [1, 2, 3])
@pytest.mark.parametrize("limits", [TELLO, THESIS])
def test_every_strategy_plans_the_thesis_rooms_without_conflict(n, limits):
    room = thesis_room(n)
    reports = {s: plan_fleet(room.voxel_map, room.drones, limits, strategy=s) for s in STRATEGIES}
    for strategy, r in reports.items():
        assert isinstance(r, PlanReport) and isinstance(r, PlanReport) and r.strategy == strategy
        assert r.all_planned and list(r.results) == [d.id for d in room.drones]
        verdict = check_fleet(r)
        assert verdict.ok, verdict.describe()
        for k, plan in r.plans.items():
            assert plan.route[0] == (*plan.start_cell, 0) and plan.route[-1] == (*plan.goal_cell, 0)
            if strategy == "sequential":  # flown without waiting: take-off 6 s, 1 s a voxel, landing 3 s
                cruise_moves = plan.moves - 2 - 1  # the climb to layer 2 and the descent from layer 1 excluded
                assert r.schedules[k].arrival_s == 6 + cruise_moves + 3
            else:  # one meaning for every strategy: the mission's time, plus the schedule's waits
                alone = timed_route_from_route(k, plan.route, room.voxel_map, r.limits)
                waits = r.schedules[k].arrival_s - alone.arrival_s
                mission = predicted_time_s(plan.waypoints_m, r.limits, landing_height_m=plan.descent_m)
                assert plan.predicted_time_s == pytest.approx(mission + waits) and waits >= 0
    assert reports["cbs"].optimal
    for other in ("sequential", "prioritized"):
        assert reports["cbs"].sum_of_costs_s <= reports[other].sum_of_costs_s
    if limits is THESIS:  # the thesis's own numbers survive the dispatcher (Tables V, VII, IX)
        for d in room.drones:
            assert reports["sequential"][d.id].length_m == d.reference["thesis_route_length_m"]


def test_environment_3_crosses_in_one_layer_only_with_time():
    room = thesis_room(3)
    seq = plan_fleet(room.voxel_map, room.drones, ONE_LAYER, strategy="sequential")
    assert len(seq.plans) < 4  # a corner-to-corner route in one plane cuts the room in two
    assert all(f.reason == Reason.BLOCKED_BY_EARLIER_ROUTES for f in seq.failures.values())
    for strategy in ("prioritized", "cbs"):
        r = plan_fleet(room.voxel_map, room.drones, ONE_LAYER, strategy=strategy)
        assert r.all_planned and check_fleet(r).ok
        assert all(set(s.cruise_layers) == {2} for s in r.schedules.values())


@st.composite
def small_rooms(draw):
    shape = (draw(st.integers(3, 6)), draw(st.integers(2, 6)), 4)
    density = draw(st.sampled_from([0.0, 0.1, 0.2, 0.3]))
    n = draw(st.integers(2, 5))
    seed = draw(st.integers(0, 10_000))
    try:
        return random_scenario(shape, density, n, np.random.default_rng(seed), seed=seed)
    except InvalidInputError:  # not enough free pads
        return random_scenario(shape, 0.0, 2, np.random.default_rng(seed), seed=seed)


@settings(max_examples=25)
@given(small_rooms())
def test_every_strategy_passes_the_checker_and_cbs_is_least(scenario):
    reports = {s: plan_fleet(scenario.voxel_map, scenario.drones, TELLO, strategy=s, time_limit_s=5)
               for s in STRATEGIES}
    for s, r in reports.items():
        # the thesis's planner may land a drone on the pad of one that failed (and still stands
        # there): it is checked with the failed drones taken away; the time-aware ones with them standing
        verdict = check_fleet(r, standing_failures=s != "sequential")
        assert verdict.ok, verdict.describe()
        assert set(r.results) == {d.id for d in scenario.drones}
    cbs, pri = reports["cbs"], reports["prioritized"]
    if cbs.all_planned and pri.all_planned:
        assert cbs.sum_of_costs_s <= pri.sum_of_costs_s
    if cbs.optimal and reports["sequential"].all_planned:
        assert cbs.sum_of_costs_s <= reports["sequential"].sum_of_costs_s
    # a drone that cannot fly even alone fails in every strategy
    alone = {d.id for d in scenario.drones
             if not plan_fleet(scenario.voxel_map, [d], TELLO, strategy="prioritized").all_planned}
    for r in reports.values():
        assert alone <= set(r.failures)


def test_failures_name_the_drone_and_the_reason():
    vm = VoxelMap.from_voxels((4, 3, 4), [(3, 2, 1)] + [(2, j, k) for j in range(3) for k in range(1, 4)], 0.5)
    drones = [(1, (0, 0), (1, 2)), (2, (0, 1), (3, 0)), (3, (1, 1), (3, 2))]
    for strategy in ("prioritized", "cbs"):
        r = plan_fleet(vm, drones, TELLO, strategy=strategy)
        assert isinstance(r[1], DronePlan)
        assert isinstance(r[2], DroneFailure) and r[2].reason == Reason.NO_ROUTE and "drone 2" in r[2].message
        assert r[3].reason == Reason.PAD_BLOCKED and "descent column" in r[3].message


def test_bad_input_is_an_error_naming_the_drones():
    """The time-aware strategies need every pad valid; the sequential method reports pad problems
    as failures of the drones concerned (tests/test_fleet_failures.py), the others still planned."""
    vm = VoxelMap.from_voxels((3, 3, 4), [(1, 1, 0)], 0.5)
    seq = plan_fleet(vm, [("a", (0, 0), (2, 2)), ("b", (0, 0), (2, 0))])
    assert seq["b"].reason == Reason.PAD_CONFLICT and seq["a"].ok
    seq = plan_fleet(vm, [("a", (0, 0), (2, 2)), ("b", (0, 2), (1, 1))])
    assert seq["b"].reason == Reason.PAD_BLOCKED and seq["a"].ok
    for strategy in ("prioritized", "cbs"):
        with pytest.raises(InvalidInputError, match="drones 'a' and 'b' have the same start pad"):
            plan_fleet(vm, [("a", (0, 0), (2, 2)), ("b", (0, 0), (2, 0))], strategy=strategy)
        with pytest.raises(InvalidInputError, match="drones 'a' and 'b' have the same goal pad"):
            plan_fleet(vm, [("a", (0, 0), (2, 2)), ("b", (0, 2), (2, 2))], strategy=strategy)
        with pytest.raises(InvalidInputError, match=r"drone 'b': its goal pad \(1, 1\) is on an obstacle"):
            plan_fleet(vm, [("a", (0, 0), (2, 2)), ("b", (0, 2), (1, 1))], strategy=strategy)
        with pytest.raises(InvalidInputError, match=r"drone 'a': its start pad \(1, 1\) is on an obstacle"):
            plan_fleet(vm, [("a", (1, 1), (2, 2))], strategy=strategy)
        with pytest.raises(InvalidInputError, match=r"drone 'a': its start pad \(5, 0\) is outside"):
            plan_fleet(vm, [("a", (5, 0), (2, 2))], strategy=strategy)
        many = [(f"d{n}", (n // 3, n % 3), (n // 3, n % 3)) for n in range(9)]
        with pytest.raises(InvalidInputError, match=r"9 drones \('d0', 'd1', .*'d8'\) but the room .* has only 8 free "
                                                   "floor cells"):
            plan_fleet(vm, many, strategy=strategy)
    fine = VoxelMap(np.zeros((8, 8, 8), bool), 0.25)
    with pytest.raises(InvalidInputError, match=r"drones 1 and 2: their goal pads .* closer than the separation"):
        plan_fleet(fine, [(1, (0, 0), (5, 5)), (2, (0, 3), (5, 6))], strategy="cbs")
    with pytest.raises(InvalidInputError, match="unknown strategy 'fastest'"):
        plan_fleet(vm, [("a", (0, 0), (2, 2))], strategy="fastest")
    with pytest.raises(InvalidInputError, match="order"):
        plan_fleet(vm, [("a", (0, 0), (2, 2))], order=["z"])


def test_cbs_says_when_it_stopped_early():
    scenario = random_scenario((6, 6, 4), 0.1, 12, np.random.default_rng(3))
    r = plan_fleet(scenario.voxel_map, scenario.drones, TELLO, strategy="cbs", node_limit=1, time_limit_s=5)
    assert not r.optimal and "CBS stopped: node limit of 1 reached" in r.message
    assert r.stats["lower_bound"] <= r.sum_of_costs_s / r.tick_s
    assert check_fleet(r).ok


def test_smaller_voxels_keep_the_separation():
    vm = VoxelMap.from_voxels((10, 10, 8), [(4, j, k) for j in range(2, 10) for k in range(8)], 0.25)
    drones = [(1, (0, 0), (9, 9)), (2, (0, 9), (9, 0)), (3, (9, 4), (0, 5))]
    for strategy in STRATEGIES:
        r = plan_fleet(vm, drones, TELLO, strategy=strategy)
        assert check_fleet(r).ok
        if strategy != "sequential":
            assert r.all_planned


@pytest.mark.slow
@pytest.mark.parametrize("shape, density, n", [((40, 40, 12), 0.2, 16), ((40, 40, 12), 0.3, 32),
                                               ((6, 6, 4), 0.0, 32), ((6, 6, 4), 0.2, 16)])
def test_large_rooms_every_strategy_passes_the_checker(shape, density, n):
    for seed in range(3):
        scenario = random_scenario(shape, density, n, np.random.default_rng(seed), seed=seed)
        reports = {s: plan_fleet(scenario.voxel_map, scenario.drones, TELLO, strategy=s) for s in STRATEGIES}
        for s, r in reports.items():
            verdict = check_fleet(r, standing_failures=s != "sequential")
            assert verdict.ok, verdict.describe()
        if reports["cbs"].all_planned and reports["prioritized"].all_planned:
            assert reports["cbs"].sum_of_costs_s <= reports["prioritized"].sum_of_costs_s
