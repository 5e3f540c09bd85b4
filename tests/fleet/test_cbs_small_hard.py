"""Small instances that are hard for plain CBS, solved optimally by its meta-agents.

Symmetric conflicts (Li et al. 2019): two agents swapping ends of a corridor or a dead
end, and an agent that must leave its goal for another to pass and then come back. Plain
CBS needs thousands of constraint-tree nodes on each (every split delays one agent by a
tick); with two agents merged into a meta-agent (one joint search) a few nodes suffice.
Every optimum comes from the independent brute force of tests/test_cbs_optimal.py.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from tests.fleet.test_cbs_optimal import SHORT, drone_optimum, mapf_optimum
from uavplan.constraints import TELLO
from uavplan.fleet.cbs import cbs
from uavplan.fleet.check import check_fleet, check_mapf
from uavplan.fleet.spacetime.joint import joint_astar
from uavplan.fleet.spacetime.model import FleetSolution, GridProblem, VoxelProblem
from uavplan.fleet.spacetime.search import Constraints
from uavplan.fleet.time_aware import report_from_solution
from uavplan.world.rooms import DroneTask
from uavplan.world.voxel_map import VoxelMap

#: plain CBS spends more than this on every instance below (a count, not a clock)
NODE_LIMIT = 300


def grid(*rows: str) -> np.ndarray:
    """A map drawn row by row (``#`` blocked), as ``blocked[x, y]`` with ``y`` the row."""
    return np.array([[c == "#" for c in row] for row in rows]).T


SWAPS = {
    # a dead end two cells deep: one agent backs out the way the other came
    "dead end": (grid("#...",
                      ".#..",
                      "...."), [(0, 1), (0, 2)], [(0, 2), (0, 1)]),
    # a corridor whose only passing place is a pocket three cells away
    "corridor": (grid(".....",
                      "#.###"), [(4, 0), (3, 0)], [(3, 0), (4, 0)]),
    # a one-cell corridor between two pockets
    "cross": (grid(".##",
                   "...",
                   ".#."), [(1, 1), (2, 1)], [(2, 1), (1, 1)]),
}

LEAVE_GOAL = {
    # agent 0 stands on its goal at the mouth of the dead end agent 1 must enter
    "mouth of a dead end": (grid("#...",
                                 "..#.",
                                 "#.##",
                                 "##.#"), [(3, 0), (1, 1)], [(3, 0), (3, 1)]),
    # agent 0 stands on its goal in the only way from agent 1's start to its goal
    "in the way": (grid("#..",
                        "..#",
                        ".#.",
                        "...",
                        "..."), [(0, 1), (0, 2)], [(0, 1), (2, 0)]),
}


def solve_and_check(blocked, starts, goals):
    best = mapf_optimum(blocked, starts, goals)
    assert best is not None
    p = GridProblem(blocked, starts, goals)
    s = cbs(p, time_limit_s=20, node_limit=NODE_LIMIT)
    assert s.optimal and s.complete, s.message
    assert s.sum_of_costs == best
    xy = [[p.xy(n) for n in s.paths[a].nodes()] for a in range(len(starts))]
    assert check_mapf(blocked, starts, goals, xy) == []
    return p, s, xy


@pytest.mark.parametrize("name", SWAPS)
def test_agents_swapping_through_a_corridor_or_a_dead_end(name):
    blocked, starts, goals = SWAPS[name]
    _p, s, xy = solve_and_check(blocked, starts, goals)
    assert s.stats["merges"] >= 1
    # one of the two steps aside: its route leaves the straight line between the two ends
    assert any(len(set(cells)) > 2 or len(cells) > 4 for cells in xy)


@pytest.mark.parametrize("name", LEAVE_GOAL)
def test_an_agent_leaves_its_goal_and_comes_back(name):
    blocked, starts, goals = LEAVE_GOAL[name]
    _p, s, xy = solve_and_check(blocked, starts, goals)
    assert starts[0] == goals[0]
    assert any(c != goals[0] for c in xy[0]) and xy[0][-1] == goals[0]
    assert s.paths[0].arrival > 0


def test_two_agents_that_cannot_pass_are_reported_at_once():
    # a 2 x 1 corridor: the joint search of the pair proves there is no plan
    swap = GridProblem(np.zeros((2, 1), bool), [(0, 0), (1, 0)], [(1, 0), (0, 0)])
    s = cbs(swap, time_limit_s=20, node_limit=100_000)
    assert not s.optimal and not s.complete
    assert "cannot all reach their goals" in s.message and s.stats["nodes"] < 50


def test_without_merging_the_dead_end_is_out_of_reach_of_the_node_limit():
    blocked, starts, goals = SWAPS["dead end"]
    s = cbs(GridProblem(blocked, starts, goals), time_limit_s=20, node_limit=NODE_LIMIT, merge_threshold=None)
    assert not s.optimal and "node limit" in s.message


@given(st.integers(0, 3))
def test_the_joint_search_keeps_each_agents_constraints(k):
    # forbid agent 0 its k-th action of the unconstrained optimum: the joint plan avoids it,
    # costs no less, and equals the brute force with that one action barred
    blocked, starts, goals = SWAPS["dead end"]
    p = GridProblem(blocked, starts, goals)
    free = joint_astar(p, [0, 1])
    steps = free.paths[0].steps
    t0, act = steps[k % len(steps)]
    cons = Constraints().adding(t0, act, p.agents[0].goal)
    r = joint_astar(p, [0, 1], constraints={0: cons})
    assert r.found and r.cost >= free.cost == mapf_optimum(blocked, starts, goals)
    assert (t0, act) not in r.paths[0].steps
    assert r.cost == sum(path.arrival for path in r.paths.values())


@pytest.mark.parametrize("drones", [
    [(1, (0, 0), (2, 0)), (2, (2, 0), (0, 0))],
    [(1, (0, 0), (2, 1)), (2, (2, 1), (0, 0)), (3, (1, 0), (1, 1))],
])
def test_the_joint_search_of_drones_equals_their_brute_force(drones):
    # take-off and landing last several ticks and the separation rule is not the classic one:
    # the joint search of every drone at once must agree with the drones' brute force and
    # keep the separation over continuous time
    vm = VoxelMap(np.zeros((3, 2, 3), bool), 0.5)
    best = drone_optimum(vm, drones, TELLO, SHORT)
    tasks = [DroneTask.coerce(d) for d in drones]
    p = VoxelProblem(vm, tasks, TELLO, timing=SHORT)
    r = joint_astar(p, range(len(drones)))
    assert r.found and r.cost == best == sum(path.arrival for path in r.paths.values())
    joint = FleetSolution("cbs", r.paths, {}, True)
    assert check_fleet(report_from_solution(p, tasks, joint, "cbs", 0.0)).ok
    assert cbs(p, time_limit_s=30, merge_threshold=0).sum_of_costs == best
