"""Property tests: random rooms and routes, translated in both styles, replayed geometrically.

The replay (:func:`uavplan.sdk.replay`) follows the SDK's meaning of each command
and knows nothing of the translator; the expected end is the goal pad's voxel centre on
the floor, computed here from the room. SDK ranges are checked against the SDK 2.0
guide's numbers written out in this file, not against the package's grammar.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, event, given, settings
from hypothesis import strategies as st

from tests.sdk_oracle import sdk_in_range
from tests.voxel_oracle import takeoff_layer
from uavplan.constraints import TELLO, THESIS
from uavplan.fleet import plan_fleet
from uavplan.geometry import corners
from uavplan.mission import Geofence, MissionError, to_mission
from uavplan.sdk import replay
from uavplan.world.voxel_map import VoxelMap


@st.composite
def fleet_plans(draw):
    voxel = draw(st.sampled_from([0.5, 0.4, 0.3]))
    limits = draw(st.sampled_from([TELLO, THESIS]))
    nx, ny = draw(st.integers(3, 8)), draw(st.integers(3, 8))
    low = max(4, takeoff_layer(limits, voxel) + 1)  # room for the take-off layer (0.3 m, thesis: layer 4)
    nz = draw(st.integers(low, max(low, 6)))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    blocked = rng.random((nx, ny, nz)) < draw(st.floats(0.0, 0.25))
    vm = VoxelMap(blocked, voxel, origin=(-voxel / 2, -voxel / 2, 0.0), name="random")
    cells = [(i, j) for i in range(nx) for j in range(ny)]
    n = draw(st.integers(1, 3))
    picks = draw(st.lists(st.sampled_from(cells), min_size=2 * n, max_size=2 * n, unique=True))
    drones = [(f"d{k}", picks[2 * k], picks[2 * k + 1]) for k in range(n)]
    connectivity = draw(st.sampled_from([6, 18, 26]))
    report = plan_fleet(vm, drones, limits, connectivity=connectivity, compare=False)
    assume(report.plans)
    return vm, report


def _goal_pad(vm, plan):
    x, y, _ = vm.center((*plan.goal_cell, 0))
    return (x, y, vm.origin[2])


def _sloped(points) -> int | None:
    """Index of the first segment that is neither horizontal nor vertical (independent of the translator)."""
    for k, (a, b) in enumerate(zip(points, points[1:])):
        horizontal = abs(a[2] - b[2]) < 1e-9
        vertical = math.isclose(a[0], b[0], abs_tol=1e-9) and math.isclose(a[1], b[1], abs_tol=1e-9)
        if not horizontal and not vertical:
            return k
    return None


def _climb_too_short(plan, takeoff_m: float) -> bool:
    """The take-off layer lies less than the SDK's 20 cm above the take-off height (but not at it)."""
    up = round(100 * (plan.waypoints_m[1][2] - plan.waypoints_m[0][2])) - round(100 * takeoff_m)
    return 0 < up < 20


def _exact(points) -> bool:
    """All segments along an axis: the replay must meet the waypoints exactly."""
    return all(sum(abs(u - v) > 1e-9 for u, v in zip(a, b)) == 1 for a, b in zip(points, points[1:]))


@settings(max_examples=60)
@given(fleet_plans(), st.sampled_from([0.0, 90.0, -90.0, 180.0]))
def test_replayed_missions_end_on_the_goal_pad_through_the_planned_waypoints(case, heading):
    vm, report = case
    fence = Geofence.from_voxel_map(vm)
    takeoff = report.limits.takeoff_height_m
    for plan in report.plans.values():
        goal = _goal_pad(vm, plan)
        for style in ("thesis", "compact"):
            sloped = _sloped(plan.waypoints_m)
            assert not _climb_too_short(plan, takeoff)  # the planner picks a take-off layer the SDK can reach
            if style == "thesis" and sloped is not None:
                with pytest.raises(MissionError) as info:
                    to_mission(plan, report.limits, style, geofence=fence, heading_deg=heading)
                assert info.value.drone_id == plan.drone_id and info.value.segment == sloped
                assert f"drone {plan.drone_id!r}, segment {sloped}" in str(info.value)
                continue
            mission = to_mission(plan, report.limits, style, geofence=fence, heading_deg=heading)
            event(f"{style}, {'axis-aligned' if _exact(plan.waypoints_m) else 'diagonal'} route")
            assert mission.drone_id == plan.drone_id
            assert all(sdk_in_range(c) for c in mission.commands), mission.commands
            if style == "compact":
                assert not any(c.split()[0] in ("cw", "ccw") for c in mission.commands)
            r = replay(mission.commands, mission.start_m, heading, takeoff_height_m=takeoff)
            assert not r.end.airborne
            tol = 1e-6 if (style == "compact" or _exact(plan.waypoints_m)) else 0.01
            assert r.end.position == pytest.approx(goal, abs=tol)
            flown = r.corners(tol=max(tol, 1e-6))
            planned = corners(plan.waypoints_m)
            assert len(flown) == len(planned), (flown, planned, mission.commands)
            assert np.allclose(flown, planned, atol=tol)
            # a drone never goes below the floor or above the room on the way
            assert all(fence.contains(p) for p in r.positions)


@settings(max_examples=25)
@given(fleet_plans(), st.builds(lambda a, k: a + 90 * k - 180, st.floats(1.0, 89.0), st.integers(0, 3)))
def test_compact_missions_at_any_heading_stay_within_a_centimetre(case, heading):
    """At a heading off the room's axes every segment is a `go`; rounding to cm stays below 1 cm."""
    vm, report = case
    for plan in report.plans.values():
        assert not _climb_too_short(plan, report.limits.takeoff_height_m)
        mission = to_mission(plan, report.limits, "compact", heading_deg=heading)
        assert all(sdk_in_range(c) for c in mission.commands)
        r = replay(mission.commands, mission.start_m, heading, takeoff_height_m=report.limits.takeoff_height_m)
        assert r.end.position == pytest.approx(_goal_pad(vm, plan), abs=0.01)
        planned = corners(plan.waypoints_m)
        flown = r.corners(tol=0.01)
        assert len(flown) == len(planned)
        assert np.allclose(flown, planned, atol=0.01)


@settings(max_examples=40)
@given(fleet_plans())
def test_predicted_time_is_the_sum_of_its_steps_and_turns_only_add(case):
    _, report = case
    for plan in report.plans.values():
        assert not _climb_too_short(plan, report.limits.takeoff_height_m)
        if _sloped(plan.waypoints_m) is not None:
            continue
        thesis = to_mission(plan, report.limits, "thesis")
        compact = to_mission(plan, report.limits, "compact")
        for m in (thesis, compact):
            assert m.predicted_time_s == pytest.approx(sum(s.expected_s for s in m.steps))
            assert all(s.expected_s > 0 for s in m.steps)
        if not _exact(plan.waypoints_m):
            continue  # a diagonal is `forward 71` in one style and `go 50 50 0` in the other
        # the same moves, plus the thesis style's turns (each takes time)
        assert thesis.predicted_time_s - compact.predicted_time_s == pytest.approx(
            sum(s.expected_s for s in thesis.steps if s.purpose == "turn"), abs=1e-6)
