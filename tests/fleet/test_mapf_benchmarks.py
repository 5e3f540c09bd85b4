"""Prioritized planning and CBS on the published 2D multi-agent instances.

* libMultiRobotPlanning's YAML instances with the costs its own tests assert (4-connected
  moves plus waiting, vertex and swap conflicts, cost = sum of arrival times).
* The MovingAI MAPF maps: the first k lines of each scenario file; every plan passes the
  independent checker and no agent arrives earlier than its single-agent optimum (the
  scenario file's octile length, and the shared 4-connected lengths computed with scipy
  and networkx by the benchmark's curators).
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

from uavplan.fleet.cbs import cbs
from uavplan.fleet.check import check_mapf
from uavplan.fleet.mapf import MapfInstance
from uavplan.fleet.prioritized import prioritized
from uavplan.fleet.spacetime.model import GridProblem

MAPS = ["empty-8-8", "empty-16-16", "empty-32-32", "maze-32-32-2", "random-32-32-10", "random-32-32-20",
        "room-32-32-4", "warehouse-10-20-10-2-1"]


def yaml_instance(shared, name):
    return MapfInstance.from_yaml(Path(shared, "benchmarks", "libMultiRobotPlanning", "test", f"mapf_{name}.yaml"))


def xy_paths(problem, solution):
    """Every agent's cells per tick; an agent without a path stays on its start."""
    return [[problem.xy(n) for n in solution.paths[a].nodes()] if a in solution.paths
            else [problem.xy(problem.agents[a].start)] for a in range(problem.n_agents)]


def assert_valid(inst, problem, solution):
    goals = [g if a in solution.paths else s for a, (s, g) in enumerate(zip(inst.starts, inst.goals))]
    assert check_mapf(inst.blocked, inst.starts, goals, xy_paths(problem, solution)) == []


@pytest.mark.parametrize("name, cost", [("simple1", 8), ("circle", 4), ("atGoal", 0), ("swap2", 12)])
def test_cbs_finds_the_published_costs(shared, name, cost):
    inst = yaml_instance(shared, name)
    p = inst.problem()
    s = cbs(p)
    assert s.optimal and s.complete and s.sum_of_costs == cost
    assert_valid(inst, p, s)


def test_simple1b_is_the_same_instance_as_simple1_with_the_agents_listed_the_other_way(shared):
    # libMultiRobotPlanning's 2 for simple1b is prioritized SIPP in file order: the first agent
    # parks on its goal in the second one's only way, so the second gets no path (cost 2 + nothing)
    inst = yaml_instance(shared, "simple1b")
    p = inst.problem()
    first = prioritized(p, try_orders=0)
    assert first.sum_of_costs == 2 and [p.agents[a].name for a in first.failures] == ["agent0"]
    assert "no timed path" in first.failures[1].message
    # CBS (and prioritized planning allowed to try another order) plan both, optimally 8
    s = cbs(p)
    assert s.optimal and s.complete and s.sum_of_costs == 8
    assert_valid(inst, p, s)
    retried = prioritized(p)
    assert retried.complete and retried.sum_of_costs == 8


def test_circle_rotates_all_four_agents_at_once_but_two_may_not_swap(shared):
    inst = yaml_instance(shared, "circle")
    p = inst.problem()
    s = cbs(p)
    assert [s.paths[a].arrival for a in range(4)] == [1, 1, 1, 1]
    swap = GridProblem(np.zeros((2, 1), bool), [(0, 0), (1, 0)], [(1, 0), (0, 0)])
    stuck = cbs(swap, time_limit_s=2, node_limit=500)
    assert not stuck.complete and not stuck.optimal


def test_swap4_stays_within_the_published_upper_bound(shared):
    inst = yaml_instance(shared, "swap4")
    p = inst.problem()
    s = cbs(p)
    assert s.complete and s.sum_of_costs <= 28
    assert_valid(inst, p, s)


def four_connected_lengths(shared):
    """(scen file name, line) -> 4-connected shortest length (the benchmark folder's derived table)."""
    out = {}
    with open(Path(shared, "benchmarks", "derived", "4conn_lengths.tsv")) as f:
        rows = csv.reader((line for line in f if not line.startswith("#")), delimiter="\t")
        header = next(rows)
        for row in rows:
            r = dict(zip(header, row))
            out[(Path(r["scen"]).name, int(r["line"]))] = int(r["len4"])
    return out


@pytest.fixture(scope="module")
def len4(shared):
    return four_connected_lengths(shared)


def run_movingai(shared, len4, name, kind, k, time_limit_s):
    root = Path(shared, "benchmarks", "hog2")
    scen = root / "scenarios" / "mapf" / f"scen-{kind}" / f"{name}-{kind}-1.scen"
    lines = len(scen.read_text().splitlines()) - 1
    k = min(k, lines)  # empty-8-8's files have 32 lines
    inst = MapfInstance.from_movingai(root / "maps" / "mapf" / f"{name}.map", scen, k)
    p = inst.problem()
    for solution in (prioritized(p, try_orders=3), cbs(p, time_limit_s=time_limit_s)):
        assert_valid(inst, p, solution)
        for a, path in solution.paths.items():
            assert path.arrival >= inst.optimal_single[a] - 1e-6
            if kind == "random":  # the derived table covers the -random-1 files (line 2 is agent 0)
                assert path.arrival >= len4[(scen.name, a + 2)]
                assert p.single_agent_cost(a) == len4[(scen.name, a + 2)]
        if solution.complete and solution.optimal:
            assert solution.sum_of_costs >= sum(p.single_agent_cost(a) for a in range(k))
    return solution


@pytest.mark.parametrize("k", [5, 10])
@pytest.mark.parametrize("kind", ["random", "even"])
@pytest.mark.parametrize("name", MAPS)
def test_movingai_instances(shared, len4, name, kind, k):
    s = run_movingai(shared, len4, name, kind, k, time_limit_s=5)
    assert s.complete


@pytest.mark.parametrize("name", MAPS)
def test_movingai_twenty_agents(shared, len4, name):
    s = run_movingai(shared, len4, name, "random", 20, time_limit_s=1)
    assert s.complete  # CBS's own plan, or the prioritized plan it started from
    assert s.optimal == ("optimal" in s.message) and s.stats["lower_bound"] <= s.sum_of_costs


@pytest.mark.slow
@pytest.mark.parametrize("k", [20, 30, 40])
@pytest.mark.parametrize("kind", ["random", "even"])
@pytest.mark.parametrize("name", MAPS)
def test_movingai_many_agents(shared, len4, name, kind, k):
    run_movingai(shared, len4, name, kind, k, time_limit_s=10)
