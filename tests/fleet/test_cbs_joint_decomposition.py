"""The joint search with operator decomposition, the reused meta-agent plans and the avoidance views stay exact.

Every optimum comes from the independent brute force of tests/fleet/test_cbs_optimal.py
(a joint-state Dijkstra written from the rules alone). The joint search chooses one member
at a time and skips the conflict test when the boxes are apart: a search that forgot to
test a member against those chosen before it, or whose heuristic over the partial choices
overestimated, would return a plan that conflicts or costs more than the brute force.
"""

from __future__ import annotations

import numpy as np
from hypothesis import example, given
from hypothesis import strategies as st

from tests.fleet.test_cbs_optimal import SHORT, blocked_at, drone_optimum, drone_rooms, grid_instances, mapf_optimum
from uavplan.constraints import TELLO
from uavplan.fleet.cbs import cbs
from uavplan.fleet.check import check_fleet, check_mapf
from uavplan.fleet.prioritized import prioritized
from uavplan.fleet.spacetime.conflicts import AvoidanceTable, conflicts_between
from uavplan.fleet.spacetime.joint import joint_astar
from uavplan.fleet.spacetime.model import FleetSolution, GridProblem, VoxelProblem
from uavplan.fleet.spacetime.search import Constraints
from uavplan.fleet.time_aware import report_from_solution
from uavplan.world.rooms import DroneTask
from uavplan.world.voxel_map import VoxelMap


@given(grid_instances(3, max_w=4, max_h=3, max_blocked=3), st.integers(0, 5))
# three agents in a 2 x 2 square: a rotation, every member's choice depends on the others'
@example((np.zeros((2, 2), bool), [(0, 0), (1, 0), (1, 1)], [(1, 0), (1, 1), (0, 0)]), 0)
def test_the_joint_search_of_three_agents_equals_the_brute_force(inst, k):
    blocked, starts, goals = inst
    best = mapf_optimum(blocked, starts, goals)
    p = GridProblem(blocked, starts, goals)
    r = joint_astar(p, range(len(starts)), max_expansions=10**6)
    if best is None:
        assert not r.found
        return
    assert r.found and r.cost == best == sum(path.arrival for path in r.paths.values())
    assert conflicts_between(p, r.paths) == []
    xy = [[p.xy(n) for n in r.paths[a].nodes()] for a in range(len(starts))]
    assert check_mapf(blocked, starts, goals, xy) == []
    # one member barred from its k-th action: still least, and the action is avoided
    steps = [(a, s) for a in sorted(r.paths) for s in r.paths[a].steps]
    if steps:
        a, (t0, act) = steps[k % len(steps)]
        cons = Constraints().adding(t0, act, p.agents[a].goal)
        barred = joint_astar(p, range(len(starts)), constraints={a: cons}, max_expansions=10**6)
        if barred.found:
            assert barred.cost >= best and (t0, act) not in barred.paths[a].steps
            assert conflicts_between(p, barred.paths) == []


@given(drone_rooms(3))
def test_the_joint_search_of_three_drones_equals_their_brute_force(inst):
    # the separation rule over continuous time, take-off and landing columns: the broad phase may
    # skip a conflict test only when no option of the member can come near
    vm, drones = inst
    best = drone_optimum(vm, drones, TELLO, SHORT)
    tasks = [DroneTask.coerce(d) for d in drones]
    p = VoxelProblem(vm, tasks, TELLO, timing=SHORT)
    r = joint_astar(p, range(len(drones)), max_expansions=10**6)
    if best is None:
        assert not r.found
        return
    assert r.found and r.cost == best
    joint = FleetSolution("cbs", r.paths, {}, True)
    assert check_fleet(report_from_solution(p, tasks, joint, "cbs", 0.0)).ok


@given(grid_instances(3, max_w=5, max_h=4, max_blocked=5))
@example((blocked_at(4, 3, [(0, 0), (1, 1)]), [(0, 1), (0, 2), (3, 0)], [(0, 2), (0, 1), (2, 2)]))
def test_cbs_with_early_meta_agents_equals_the_brute_force(inst):
    # merging after one split makes every node replan meta-agents: the joint plans reused for
    # equal constraints and the avoidance views are on every path of this search
    blocked, starts, goals = inst
    best = mapf_optimum(blocked, starts, goals)
    if best is None:
        return
    p = GridProblem(blocked, starts, goals)
    s = cbs(p, time_limit_s=30, node_limit=500, merge_threshold=1, max_group=2)
    assert s.optimal and not s.failures
    assert s.sum_of_costs == best
    assert conflicts_between(p, s.paths) == []


def test_a_reused_meta_agent_plan_keeps_the_answer_least():
    # a corridor with a dead end: the two agents are merged, and later nodes ask the meta-agent
    # for its plan under constraints it was already planned with
    blocked = blocked_at(4, 3, [(0, 0), (1, 1)])
    starts, goals = [(0, 1), (0, 2), (3, 0)], [(0, 2), (0, 1), (2, 2)]
    best = mapf_optimum(blocked, starts, goals)
    s = cbs(GridProblem(blocked, starts, goals), time_limit_s=30, node_limit=500, merge_threshold=1, max_group=2)
    assert s.stats["merges"] >= 1 and s.stats["joint_reused"] >= 1
    assert s.optimal and s.sum_of_costs == best


@given(st.integers(0, 10_000), st.integers(1, 3))
def test_an_avoidance_view_counts_what_a_table_of_the_others_counts(seed, n_out):
    # the paths of a small fleet, some taken out of the whole table: every count, at every tick
    # (past every arrival too), and the horizon equal those of a table built from the rest
    rng = np.random.default_rng(seed)
    vm = VoxelMap(np.zeros((6, 5, 4), bool), 0.5)
    pads = [(int(i), int(j)) for i, j in np.argwhere(np.ones((6, 5), bool)) if (i + j) % 2 == 0 and i % 2 == 0]
    order = rng.permutation(len(pads))
    drones = [DroneTask.coerce((k, pads[order[k]], pads[order[-1 - k]])) for k in range(3)]
    p = VoxelProblem(vm, drones, TELLO)
    paths = prioritized(p).paths
    assert len(paths) == 3
    out = [paths[a] for a in sorted(paths)[:n_out]]
    rest = [paths[a] for a in sorted(paths)[n_out:]]
    view = AvoidanceTable(p, list(paths.values())).excluding(out)
    table = AvoidanceTable(p, rest)
    assert view.horizon == table.horizon
    segs = {seg.uid: seg for path in paths.values() for _t0, _a, seg in path.per_tick()}
    segs.update({path.parked.segments[0].uid: path.parked.segments[0] for path in paths.values()})
    horizon = max(path.arrival for path in paths.values())
    assert any(table.count(seg, t) for seg in segs.values() for t in range(horizon)) or not rest
    for seg in segs.values():
        for t in range(horizon + 3):
            assert view.count(seg, t) == table.count(seg, t), (seg, t)


@given(grid_instances(3, max_w=7, max_h=6, max_blocked=10))
def test_the_joint_search_equals_plain_cbs_on_larger_grids(inst):
    # plain CBS (no meta-agents: single-agent searches only) is exact where it finishes; the joint
    # search must match it on grids too large for the brute force
    blocked, starts, goals = inst
    p = GridProblem(blocked, starts, goals)
    plain = cbs(p, time_limit_s=30, node_limit=3000, merge_threshold=None)
    r = joint_astar(p, range(len(starts)), max_expansions=10**6)
    if plain.optimal and plain.complete:
        assert r.found and r.cost == plain.sum_of_costs
        assert conflicts_between(p, r.paths) == []


@given(st.integers(0, 10_000))
def test_three_drones_crossing_in_a_room_keep_the_separation_at_the_least_cost(seed):
    # drones crossing in a room of 0.25 m voxels (the separation is 2 voxels): near misses a
    # broad phase with too small a margin would wave through; the plan is checked in metres and
    # seconds, its cost against plain CBS
    rng = np.random.default_rng(seed)
    vm = VoxelMap(np.zeros((7, 4, 5), bool), 0.25)
    pads = [(0, 0), (3, 0), (6, 0), (0, 3), (3, 3), (6, 3)]
    order = rng.permutation(len(pads))
    drones = [(k + 1, pads[order[k]], pads[order[3 + k]]) for k in range(3)]
    tasks = [DroneTask.coerce(d) for d in drones]
    p = VoxelProblem(vm, tasks, TELLO, timing=SHORT)
    r = joint_astar(p, range(3), max_expansions=10**6)
    assert r.found
    joint = FleetSolution("cbs", r.paths, {}, True)
    assert check_fleet(report_from_solution(p, tasks, joint, "cbs", 0.0)).ok
    plain = cbs(p, time_limit_s=30, node_limit=3000, merge_threshold=None)
    if plain.optimal:
        assert r.cost == plain.sum_of_costs
