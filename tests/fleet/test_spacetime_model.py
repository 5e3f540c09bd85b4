"""The space-time model: distance fields, single-drone arrival times, timing, and the separation test."""

from __future__ import annotations

import itertools
import math

import networkx as nx
import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from uavplan.constraints import TELLO, THESIS, FlightLimits
from uavplan.fleet import plan_fleet
from uavplan.fleet.check import check_fleet
from uavplan.fleet.spacetime.conflicts import SeparationRule, VertexSwapRule, boxes_come_close
from uavplan.fleet.spacetime.model import UNREACHABLE, GridProblem, Segment, VoxelProblem, tick_distances
from uavplan.fleet.spacetime.schedule import step_timing, step_timing_from_mission
from uavplan.world.rooms import DroneTask
from uavplan.world.voxel_map import VoxelMap


def nx_grid(free, connectivity, ticks):
    """networkx graph of a 3D grid: axis moves, and with 26 moves every diagonal whose box is free."""
    g = nx.Graph()
    cells = [tuple(c) for c in np.argwhere(free)]
    g.add_nodes_from(cells)
    for c in cells:
        for d in itertools.product((-1, 0, 1), repeat=3):
            n_axes = sum(map(abs, d))
            if n_axes == 0 or (connectivity == 6 and n_axes > 1):
                continue
            o = tuple(a + b for a, b in zip(c, d))
            if o not in g:
                continue
            box = itertools.product(*[(a, a + b) if b else (a,) for a, b in zip(c, d)])
            if all(b in g for b in box):
                g.add_edge(c, o, weight=ticks[n_axes])
    return g


@given(arrays(bool, st.tuples(st.integers(1, 6), st.integers(1, 6), st.integers(1, 3)), elements=st.booleans()),
       st.sampled_from([6, 26]), st.data())
def test_tick_distances_match_networkx(free, connectivity, data):
    assume(free.any())
    source = tuple(data.draw(st.sampled_from([tuple(c) for c in np.argwhere(free)])))
    ticks = {1: 1, 2: 2, 3: 2}
    offsets = [d for d in itertools.product((-1, 0, 1), repeat=3)
               if 0 < sum(map(abs, d)) <= (1 if connectivity == 6 else 3)]
    got = tick_distances(free, [source], [(d, ticks[sum(map(abs, d))]) for d in offsets])
    want = nx.single_source_dijkstra_path_length(nx_grid(free, connectivity, ticks), source)
    for c in itertools.product(*map(range, free.shape)):
        assert got[c] == want.get(c, UNREACHABLE)


def test_step_timing_follows_the_tello_facts():
    t = step_timing(TELLO, 0.5, 4)  # take-off 5 s to 0.8 m, climb 0.45 m at 0.5 m/s; land 3 s from 0.75 m
    assert (t.tick_s, t.takeoff_s, t.takeoff_ticks, t.land_s, t.land_ticks) == (1.0, 5.9, 6, 3.0, 3)
    t = step_timing(THESIS, 0.5, 4)  # the thesis planner's 1 m take-off: 0.25 m more to 1.25 m
    assert (t.takeoff_s, t.takeoff_ticks, t.land_ticks) == (5.5, 6, 3)
    # layer 4 (1.125 m) after take-off (0.875 m would be a climb under 20 cm), land from layer 2 (0.625 m)
    t = step_timing(TELLO, 0.25, 8)
    assert (t.tick_s, t.takeoff_ticks, t.land_ticks) == (0.5, 12, 6)
    assert math.isclose(t.takeoff_s, 5.65)
    slow = FlightLimits(name="slow", cruise_speed_m_s=0.25)
    assert step_timing(slow, 0.5, 4).tick_s == 2.0


def cruise_voxels(vm, limits):
    """Free voxels between the minimum and maximum height, computed from the heights alone."""
    v = vm.voxel_size
    out = np.zeros(vm.shape, bool)
    for i, j, k in itertools.product(*map(range, vm.shape)):
        h = (k + 0.5) * v
        out[i, j, k] = (not vm.blocked[i, j, k]) and limits.min_height_m - 1e-9 <= h <= limits.max_height_m + 1e-9
    return out


@given(arrays(bool, (4, 3, 4), elements=st.floats(0, 1).map(lambda x: x < 0.25)), st.data())
def test_a_drone_alone_arrives_as_fast_as_an_independent_count(blocked, data):
    blocked[:, :, 0] = False
    vm = VoxelMap(blocked, 0.5)
    floor = [(i, j) for i in range(4) for j in range(3)]
    start = data.draw(st.sampled_from(floor))
    goal = data.draw(st.sampled_from(floor))
    p = VoxelProblem(vm, [DroneTask("d", start, goal)], TELLO)
    t = step_timing(TELLO, 0.5, 4)
    top, low = (*start, 2), (*goal, 1)  # take-off layer 2 (1.25 m), landing layer 1 (0.75 m)
    cruise = cruise_voxels(vm, TELLO)
    g = nx_grid(cruise, 6, {1: 1})
    columns_free = not blocked[start[0], start[1], :3].any() and not blocked[goal[0], goal[1], :2].any()
    if start == goal:
        want = 0
    elif columns_free and top in g and low in g and nx.has_path(g, top, low):
        want = t.takeoff_ticks + nx.shortest_path_length(g, top, low) + t.land_ticks
    else:
        want = UNREACHABLE
    assert p.single_agent_cost(0) == want


def test_voxel_problem_nodes_and_actions():
    vm = VoxelMap.from_voxels((3, 2, 4), [(1, 1, 2)], 0.5)
    p = VoxelProblem(vm, [DroneTask(7, (0, 0), (2, 1))], TELLO)
    start = p.agents[0].start
    assert p.is_pad(start) and p.voxel(start) == (0, 0, 0) and p.point(start) == (0.5, 0.5, 0.0)
    kinds = sorted(a.kind for a in p.actions(0, start))
    assert kinds == ["takeoff", "wait"]
    takeoff = next(a for a in p.actions(0, start) if a.kind == "takeoff")
    assert takeoff.ticks == 6 and p.voxel(takeoff.dst) == (0, 0, 2)
    assert takeoff.segments[0].lo0 == (0.5, 0.5, 0.0) and takeoff.segments[0].hi0 == (0.5, 0.5, 2.5)
    # over the goal pad in the landing layer: wait, moves to free cruise voxels, the landing
    low = p.voxel_node((2, 1, 1))
    acts = {(a.kind, p.voxel(a.dst)) for a in p.actions(0, low)}
    assert ("land", (2, 1, 0)) in acts and ("move", (2, 1, 2)) in acts and ("move", (2, 1, 0)) not in acts
    # the obstacle (1, 1, 2) is never a move target; layer 0 is not a cruise layer
    assert all(p.voxel(a.dst) != (1, 1, 2) for a in p.actions(0, p.voxel_node((1, 0, 2))))
    assert all(a.kind != "move" or p.voxel(a.dst)[2] >= 1 for a in p.actions(0, p.voxel_node((0, 0, 1))))


def test_diagonal_moves_take_two_ticks_at_constant_speed():
    vm = VoxelMap(np.zeros((3, 3, 4), bool), 0.5)
    p = VoxelProblem(vm, [DroneTask(1, (0, 0), (2, 2))], TELLO.with_connectivity(26))
    a = next(a for a in p.actions(0, p.voxel_node((0, 0, 2))) if p.voxel(a.dst) == (1, 1, 3))
    assert a.ticks == 2
    assert a.segments[0].lo1 == pytest.approx((1.0, 1.0, 3.0)) and a.segments[1].lo1 == (1.5, 1.5, 3.5)


@st.composite
def moving_boxes(draw):
    coord = st.floats(-2, 2, allow_nan=False).map(lambda x: round(x, 2))
    def corner():
        return tuple(draw(coord) for _ in range(3))
    out = []
    for _ in range(2):
        lo0, lo1 = corner(), corner()
        size = tuple(draw(st.sampled_from([0.0, 0.0, 0.5, 1.0])) for _ in range(3))
        out.append(Segment(len(out), lo0, tuple(a + s for a, s in zip(lo0, size)), lo1,
                           tuple(a + s for a, s in zip(lo1, size)), (), 0, 0))
    return out


@given(moving_boxes(), st.tuples(*[st.sampled_from([0.5, 1.0, 2.5])] * 3))
def test_the_exact_separation_test_agrees_with_dense_sampling(segs, sep):
    a, b = segs
    tau = np.linspace(0, 1, 4001)[:, None]
    def at(s, which):
        lo0, lo1 = np.array(s.lo0 if which == "lo" else s.hi0), np.array(s.lo1 if which == "lo" else s.hi1)
        return lo0 + (lo1 - lo0) * tau
    gap = np.maximum(np.maximum(at(b, "lo") - at(a, "hi"), at(a, "lo") - at(b, "hi")), 0)
    margin = (gap - np.array(sep)).max(axis=1)  # < 0 when too close on every axis
    assume(abs(margin.min()) > 1e-3)  # not grazing the separation, where sampling cannot decide
    assert boxes_come_close(a, b, sep) == bool(margin.min() < 0)


def test_separation_rule_of_the_limits():
    r = SeparationRule.from_limits(TELLO, 0.5)
    assert r.separation == (1.0, 1.0, 1.0) and r.radius == (1, 1, 1)
    r = SeparationRule.from_limits(FlightLimits(name="x", separation_vertical_m=0.6), 0.2)
    assert r.separation == pytest.approx((2.5, 2.5, 3.0)) and r.radius == (3, 3, 3)
    with pytest.raises(ValueError, match="three positive numbers"):
        SeparationRule((1.0, 0.0, 1.0))


def test_grid_problem_rules_and_errors():
    blocked = np.zeros((3, 3), bool)
    blocked[1, 1] = True
    p = GridProblem(blocked, [(0, 0)], [(2, 2)], names=["a"])
    assert isinstance(p.rule, VertexSwapRule) and p.single_agent_cost(0) == 4
    with pytest.raises(ValueError, match="agent 'b': its goal \\(1, 1\\) is on an obstacle"):
        GridProblem(blocked, [(0, 0), (0, 1)], [(2, 2), (1, 1)], names=["a", "b"])
    with pytest.raises(ValueError, match="agent 'a': its start \\(3, 0\\) is outside"):
        GridProblem(blocked, [(3, 0)], [(2, 2)], names=["a"])
    with pytest.raises(ValueError, match="agents 'a' and 'b' have the same goal"):
        GridProblem(blocked, [(0, 0), (0, 1)], [(2, 2), (2, 2)], names=["a", "b"])


def test_timing_from_the_missions_model_rounds_every_step_up_to_whole_ticks():
    from uavplan.sdk.timing import TimingModel

    model = TimingModel()
    t = step_timing_from_mission(TELLO, 0.5, 4, model)
    one_voxel = model.step_time("forward 50", 50, 1.25)
    takeoff = model.step_time("takeoff", 50, 0.0) + model.step_time("up 45", 50, 0.8)
    land = model.step_time("land", 50, 0.75)
    assert t.tick_s == one_voxel > 0.5 / TELLO.cruise_speed_m_s  # acceleration and reply latency
    for ticks, seconds in ((t.takeoff_ticks, takeoff), (t.land_ticks, land)):
        assert (ticks - 1) * t.tick_s < seconds <= ticks * t.tick_s
    vm = VoxelMap(np.zeros((6, 6, 4), bool), 0.5)
    crossing = [(1, (0, 0), (5, 5)), (2, (0, 5), (5, 0))]
    r = plan_fleet(vm, crossing, TELLO, strategy="cbs", timing=t)
    assert r.tick_s == t.tick_s and check_fleet(r).ok
    assert r.schedules[1].waypoints[1].t_s == pytest.approx(t.takeoff_ticks * t.tick_s)
