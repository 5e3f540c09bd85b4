"""Property tests: the three searches against networkx on random grids (up to 40 x 40)."""

from __future__ import annotations

import math

import networkx as nx
import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from tests.grid_oracle import grid_nx, is_legal_step
from uavplan.search import astar, dijkstra, grassfire
from uavplan.world import GridGraph


@st.composite
def grid_problems(draw, max_side=40):
    rows = draw(st.integers(1, max_side))
    cols = draw(st.integers(1, max_side))
    density = draw(st.sampled_from([0.0, 0.1, 0.25, 0.4]))
    seed = draw(st.integers(0, 2**32 - 1))
    blocked = np.random.default_rng(seed).random((rows, cols)) < density
    free = np.argwhere(~blocked)
    assume(len(free) >= 1)
    i = draw(st.integers(0, len(free) - 1))
    j = draw(st.integers(0, len(free) - 1))
    return blocked, tuple(map(int, free[i])), tuple(map(int, free[j]))


def _check_path(path, blocked, start, goal, connectivity):
    assert path[0] == start and path[-1] == goal
    assert all(not blocked[c] for c in path)
    assert all(is_legal_step(blocked, a, b, connectivity) for a, b in zip(path, path[1:]))


def _nx_cost(g, start, goal, weighted=True):
    try:
        if weighted:
            return nx.dijkstra_path_length(g, start, goal)
        return nx.shortest_path_length(g, start, goal)
    except nx.NetworkXNoPath:
        return math.inf


ADMISSIBLE = {4: ["manhattan", "euclidean", "octile", "zero"], 8: ["octile", "euclidean", "zero"]}


@pytest.mark.parametrize("connectivity", [4, 8])
@given(problem=grid_problems())
def test_optimal_costs_agree_with_networkx(connectivity, problem):
    blocked, start, goal = problem
    graph = GridGraph(blocked, connectivity)
    oracle = grid_nx(blocked, connectivity)
    expected = _nx_cost(oracle, start, goal)
    results = [dijkstra(graph, start, goal)] + [astar(graph, start, goal, h) for h in ADMISSIBLE[connectivity]]
    for r in results:
        assert r.found == math.isfinite(expected)
        if r.found:
            assert r.cost == pytest.approx(expected, rel=1e-12)
            _check_path(r.path, blocked, start, goal, connectivity)
            assert graph.path_cost(r.path) == pytest.approx(r.cost, rel=1e-12)
        else:
            assert r.path == [] and r.cost == math.inf and r.reason
    # Grassfire counts steps: compare with the unweighted shortest path
    wave = grassfire(graph, start, goal)
    steps = _nx_cost(oracle, start, goal, weighted=False)
    assert wave.found == math.isfinite(steps)
    if wave.found:
        assert wave.cost == steps == len(wave.path) - 1
        _check_path(wave.path, blocked, start, goal, connectivity)
        if connectivity == 4:
            assert wave.cost == expected  # unit weights: fewest steps is shortest


@pytest.mark.parametrize("connectivity", [4, 8])
@given(problem=grid_problems())
def test_astar_never_expands_more_than_dijkstra(connectivity, problem):
    blocked, start, goal = problem
    graph = GridGraph(blocked, connectivity)
    d = dijkstra(graph, start, goal)
    for h in ADMISSIBLE[connectivity]:
        a = astar(graph, start, goal, h)
        assert a.n_expanded <= d.n_expanded
        assert set(a.expanded) <= set(d.expanded) or not d.found


@pytest.mark.parametrize("connectivity", [4, 8])
@given(problem=grid_problems())
def test_grassfire_wave_is_a_bfs_from_the_goal(connectivity, problem):
    blocked, start, goal = problem
    graph = GridGraph(blocked, connectivity)
    oracle = grid_nx(blocked, connectivity)
    bfs = nx.single_source_shortest_path_length(oracle, goal)
    wave = grassfire(graph, start, goal).distance
    expected = np.full(blocked.shape, np.inf)
    for cell, d in bfs.items():
        expected[cell] = d
    np.testing.assert_array_equal(wave, expected)
    # the thesis's early stop (Algorithm 3, line 14): a prefix of the same wave
    early = grassfire(graph, start, goal, stop_at_start=True)
    reached = np.isfinite(early.distance)
    np.testing.assert_array_equal(early.distance[reached], expected[reached])
    assert early.cost == (expected[start] if np.isfinite(expected[start]) else math.inf)


@given(problem=grid_problems(max_side=25))
def test_dijkstra_distances_are_exact_for_every_settled_cell(problem):
    blocked, start, goal = problem
    graph = GridGraph(blocked, 8)
    r = dijkstra(graph, start, goal)
    truth = nx.single_source_dijkstra_path_length(grid_nx(blocked, 8), start)
    for cell in r.expanded:
        assert r.distance[cell] == pytest.approx(truth[cell], rel=1e-12)
    # costs are settled in non-decreasing order
    settled = [r.distance[c] for c in r.expanded]
    assert all(a <= b + 1e-12 for a, b in zip(settled, settled[1:]))


def test_tie_breaking_is_deterministic():
    blocked = np.zeros((12, 12), bool)
    runs = [astar(GridGraph(blocked, 4), (0, 0), (11, 11), "manhattan") for _ in range(3)]
    assert all(r.path == runs[0].path and r.expanded == runs[0].expanded for r in runs)
    # equal f: the entry nearer the goal first, so on an open grid A* walks straight to it
    assert runs[0].n_expanded == 23


def test_graph_forms_give_the_same_answer():
    g = nx.Graph()
    g.add_weighted_edges_from([(1, 2, 1.5), (2, 3, 1.0), (1, 3, 3.0), (3, 4, 0.5)])
    fn = lambda n: ((m, d["weight"]) for m, d in g.adj[n].items())
    assert dijkstra(g, 1, 4).cost == dijkstra(fn, 1, 4).cost == nx.dijkstra_path_length(g, 1, 4) == 3.0
    assert dijkstra(g, 1, 4).path == nx.dijkstra_path(g, 1, 4)
