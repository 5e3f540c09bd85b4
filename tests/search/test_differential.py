"""The readable differential heuristic: admissible (checked exactly by ``inadmissible_nodes``
against a Dijkstra to the goal) on random grids, roadmaps and directed graphs; A* with it returns
networkx's least cost; landmarks chosen farthest first (brute force); fewer expansions in a maze."""

from __future__ import annotations

import math

import networkx as nx
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from tests.grid_oracle import grid_nx
from uavplan.errors import InvalidInputError
from uavplan.search import astar, differential_heuristic, farthest_first, inadmissible_nodes, run_search
from uavplan.world import GridGraph


@st.composite
def grids(draw):
    shape = (draw(st.integers(2, 14)), draw(st.integers(2, 14)))
    blocked = np.random.default_rng(draw(st.integers(0, 2**32 - 1))).random(shape) < draw(
        st.sampled_from([0.0, 0.2, 0.35]))
    free = [tuple(map(int, c)) for c in np.argwhere(~blocked)]
    if len(free) < 2:
        blocked[:] = False
        free = [tuple(map(int, c)) for c in np.argwhere(~blocked)]
    pick = st.integers(0, len(free) - 1)
    return blocked, draw(st.sampled_from([4, 8])), free[draw(pick)], free[draw(pick)], draw(st.integers(1, 4))


@given(grids())
def test_on_grids_the_bound_is_admissible_and_astar_keeps_the_least_cost(case):
    blocked, connectivity, start, goal, count = case
    graph = GridGraph(blocked, connectivity)
    h = differential_heuristic(graph, farthest_first(graph, count, start), base="octile")
    assert inadmissible_nodes(graph, goal, h) == {}
    result = astar(graph, start, goal, heuristic=h)
    try:
        want = nx.dijkstra_path_length(grid_nx(blocked, connectivity), start, goal)
    except nx.NetworkXNoPath:
        want = math.inf
    assert result.cost == pytest.approx(want, rel=1e-12) or result.cost == want == math.inf


@given(st.integers(0, 2**32 - 1))
def test_on_a_directed_graph_only_the_one_sided_bound_is_used(seed):
    """``d(n, L) - d(goal, L)`` holds on a directed graph; ``|...|`` would overestimate."""
    rng = np.random.default_rng(seed)
    g = nx.gnp_random_graph(25, 0.15, seed=int(seed % 2**31), directed=True)
    for u, v in g.edges:
        g[u][v]["weight"] = float(rng.integers(1, 10))
    h = differential_heuristic(g, [0, 1, 2])
    for goal in (3, 4):
        assert inadmissible_nodes(g, goal, h) == {}


def test_the_two_sided_bound_is_what_a_symmetric_graph_allows_and_a_directed_one_does_not():
    """A one-way ring: 0 -> 1 -> 2 -> 0. From 1 to 0 costs 2, from 0 to 1 costs 1."""
    ring = nx.DiGraph()
    ring.add_weighted_edges_from([(0, 1, 1.0), (1, 2, 1.0), (2, 0, 1.0)])
    h = differential_heuristic(ring, [0])
    assert h(1, 2) == 1.0 and h(2, 1) == 0.0  # d(1, L) - d(2, L) = 2 - 1; d(2, L) - d(1, L) < 0
    assert inadmissible_nodes(ring, 1, h) == {}


def test_landmarks_are_chosen_farthest_first():
    blocked = np.random.default_rng(4).random((12, 15)) < 0.25
    blocked[0, 0] = False
    graph = GridGraph(blocked, 8)
    cells = farthest_first(graph, 4, (0, 0))
    reference = grid_nx(blocked, 8)
    part = nx.node_connected_component(reference, (0, 0))
    far = nx.single_source_dijkstra_path_length(reference, (0, 0))
    assert far[cells[0]] == pytest.approx(max(far.values()))
    for k in range(1, 4):
        nearest = {n: min(nx.single_source_dijkstra_path_length(reference, c)[n] for c in cells[:k]) for n in part}
        assert nearest[cells[k]] == pytest.approx(max(nearest.values()))


def test_a_cup_that_traps_manhattan_costs_fewer_expansions_with_landmarks():
    """The start inside a cup that opens away from the goal: manhattan fills the cup first. The
    landmarks farthest from the start lie beyond the wall, behind the goals, where they tell most."""
    blocked = np.zeros((21, 21), bool)
    blocked[3:18, 12] = True
    blocked[3, 4:13] = blocked[17, 4:13] = True
    graph = GridGraph(blocked, 4)
    landmarks = farthest_first(graph, 2, (10, 8))
    assert landmarks[0][1] > 12  # beyond the wall
    h = differential_heuristic(graph, landmarks, base="manhattan")
    for goal, cost in (((12, 18), 34), ((8, 17), 33), ((15, 16), 29)):
        plain = run_search(graph, (10, 8), goal, "astar", heuristic="manhattan")
        marked = run_search(graph, (10, 8), goal, "astar", heuristic=h)
        assert marked.cost == plain.cost == cost  # counted by hand: out of the cup and round the wall
        assert marked.n_expanded * 2 < plain.n_expanded, (goal, marked.n_expanded, plain.n_expanded)


@pytest.mark.parametrize("count", [0, -1, 1.5, True])
def test_a_bad_landmark_count_is_one_line(count):
    with pytest.raises(InvalidInputError, match=r"landmarks .*whole number, 1 or more"):
        farthest_first(GridGraph(np.zeros((3, 3), bool), 4), count, (0, 0))


def test_no_landmark_is_refused():
    with pytest.raises(InvalidInputError, match="at least one landmark"):
        differential_heuristic(GridGraph(np.zeros((3, 3), bool), 4), [])


def test_a_neighbours_function_must_say_it_is_symmetric():
    """Costs to a landmark are found by searching the edges backwards, which only a symmetric
    function graph (or a networkx DiGraph's predecessors) allows: a one-way function graph
    would get a bound above the true cost (here 6 against 2)."""
    one_way = {"s": [("n", 1.0), ("m", 1.0)], "n": [("g", 1.0)], "m": [("g", 5.0)], "g": [("n", 10.0)],
               "L": [("g", 1.0)]}
    with pytest.raises(InvalidInputError, match="say symmetric=True"):
        differential_heuristic(lambda x: one_way[x], ["L"])
    directed = nx.DiGraph()
    directed.add_weighted_edges_from((u, v, w) for u, out in one_way.items() for v, w in out)
    h = differential_heuristic(directed, ["L"])
    assert inadmissible_nodes(directed, "g", h) == {}
    assert astar(directed, "s", "g", heuristic=h).cost == 2.0
    ring = {0: [(1, 1.0), (3, 2.0)], 1: [(0, 1.0), (2, 1.0)], 2: [(1, 1.0), (3, 1.0)], 3: [(2, 1.0), (0, 2.0)]}
    h = differential_heuristic(lambda x: ring[x], [0], symmetric=True)
    assert h(2, 0) == 2.0 and inadmissible_nodes(lambda x: ring[x], 0, h) == {}


def test_a_landmark_outside_the_graph_is_named_as_a_landmark():
    with pytest.raises(InvalidInputError, match="landmark node 5 is not in the graph"):
        differential_heuristic(nx.path_graph(3), [5])
    with pytest.raises(InvalidInputError, match="symmetric=False, but the graph is undirected"):
        differential_heuristic(nx.path_graph(3), [0], symmetric=False)


def test_a_neighbours_function_said_to_be_directed_is_refused():
    """Its costs to a landmark would come from searching the edges forwards from the landmark."""
    ring = {0: [(1, 1.0)], 1: [(0, 1.0)]}
    with pytest.raises(InvalidInputError, match="say symmetric=True"):
        differential_heuristic(lambda x: ring[x], [0], symmetric=False)
