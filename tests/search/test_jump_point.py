"""The readable jump point search: least costs against networkx and the compiled JPS, legal segments
between jump points, far fewer expansions than A* in an open room, a replay equal to halted runs, and
bad input."""

from __future__ import annotations

import math

import networkx as nx
import numpy as np
import pytest
from hypothesis import example, given
from hypothesis import strategies as st

from tests.grid_oracle import grid_nx, is_legal_step
from uavplan.errors import CellError, InvalidInputError
from uavplan.search import JUMP_POINT, astar, grid_jps, jump_point_search, replay, run_search
from uavplan.world import GridGraph


@st.composite
def problems(draw, max_side=14):
    rows, cols = draw(st.integers(1, max_side)), draw(st.integers(1, max_side))
    density = draw(st.sampled_from([0.0, 0.1, 0.25, 0.4]))
    blocked = np.random.default_rng(draw(st.integers(0, 2**32 - 1))).random((rows, cols)) < density
    free = [tuple(map(int, c)) for c in np.argwhere(~blocked)]
    if not free:
        blocked[0, 0] = False
        free = [(0, 0)]
    return blocked, draw(st.sampled_from(free)), draw(st.sampled_from(free))


def segment_cells(a, b):
    """The cells from jump point ``a`` to ``b``, which must lie on one straight or diagonal line."""
    dr, dc = b[0] - a[0], b[1] - a[1]
    steps = max(abs(dr), abs(dc))
    assert dr in (0, steps, -steps) and dc in (0, steps, -steps), (a, b)
    return [(a[0] + k * np.sign(dr), a[1] + k * np.sign(dc)) for k in range(steps + 1)]


@given(problems())
@example((np.array([[False, True], [True, False]]), (0, 0), (1, 1)))  # joined only by a corner cut
def test_least_cost_and_legal_segments(problem):
    blocked, start, goal = problem
    r = jump_point_search(blocked, start, goal)
    try:
        want = nx.dijkstra_path_length(grid_nx(blocked, 8), start, goal)
    except nx.NetworkXNoPath:
        want = math.inf
    assert r.found == (want < math.inf)
    assert r.cost == want or math.isclose(r.cost, want, rel_tol=1e-12)
    compiled = grid_jps(blocked, start, goal)
    assert compiled.found == r.found and (not r.found or math.isclose(compiled.cost, r.cost, rel_tol=1e-12))
    if r.found:
        assert r.path[0] == start and r.path[-1] == goal
        total = 0.0
        for a, b in zip(r.path, r.path[1:]):
            cells = segment_cells(a, b)
            for p, q in zip(cells, cells[1:]):
                assert not blocked[q] and is_legal_step(blocked, p, q, 8), (p, q)
            total += (len(cells) - 1) * (math.sqrt(2.0) if a[0] != b[0] and a[1] != b[1] else 1.0)
        assert math.isclose(total, r.cost, rel_tol=1e-12, abs_tol=1e-12)


@given(problems(max_side=8))
def test_replay_equals_halted_runs(problem):
    blocked, start, goal = problem
    graph = GridGraph(blocked, 8)
    result = run_search(graph, start, goal, "jps")
    assert (result.path, result.cost, result.expanded) == (lambda d: (d.path, d.cost, d.expanded))(
        jump_point_search(blocked, start, goal))
    rp = replay(result, checkpoint_every=3)
    assert len(rp) == result.n_expanded
    for k in range(len(rp) + 1):
        snap = rp.at(k)
        halted = run_search(graph, start, goal, "jps", max_expansions=k)
        assert (snap.open, snap.closed) == (halted.open, halted.closed), k
        assert halted.expanded == result.expanded[:k]
    if result.found:
        final = rp.at(len(rp))
        assert final.route == result.path and math.isclose(final.route_cost, result.cost, rel_tol=1e-12)


def test_far_fewer_expansions_in_an_open_room():
    blocked = np.zeros((40, 40), bool)
    blocked[10:30, 20] = True
    r = jump_point_search(blocked, (0, 0), (39, 39))
    a = astar(GridGraph(blocked, 8), (0, 0), (39, 39), "octile")
    assert math.isclose(r.cost, a.cost, rel_tol=1e-12)
    assert r.n_expanded * 5 < a.n_expanded
    assert "jps" in JUMP_POINT


def test_bad_input():
    blocked = np.zeros((3, 3), bool)
    blocked[1, 1] = True
    with pytest.raises(CellError, match=r"goal cell \(1, 1\) is blocked"):
        jump_point_search(blocked, (0, 0), (1, 1))
    with pytest.raises(InvalidInputError, match="8-connected 2D grid"):
        run_search(GridGraph(blocked, 4), (0, 0), (2, 2), "jps")
    with pytest.raises(InvalidInputError, match="2D occupancy grid"):
        jump_point_search(np.zeros((2, 2, 2), bool), (0, 0, 0), (1, 1, 1))
    with pytest.raises(InvalidInputError, match="occupancy grid"):
        run_search(nx.path_graph(3), 0, 2, "jps")
