"""Jump point search: least costs against an independent networkx Dijkstra and the compiled A*,
valid routes cell by cell, the MovingAI optimum on samples of three 512 x 512 maps and arena,
rows and columns that cross 64-bit word boundaries, and bad input."""

from __future__ import annotations

import math

import networkx as nx
import numpy as np
import pytest
from hypothesis import example, given
from hypothesis import strategies as st

from tests.grid_oracle import grid_nx, is_legal_step
from uavplan.errors import CellError, InvalidInputError
from uavplan.search import JumpPointGrid, grid_astar, grid_jps
from uavplan.search.kernel.jps import line_bits
from uavplan.world import load_map, load_scen


def assert_route(blocked, result, start, goal):
    """Every step a legal 8-connected move (no corner cut), ends right, cost = the steps' sum."""
    path = result.path
    assert path[0] == tuple(start) and path[-1] == tuple(goal)
    total = 0.0
    for a, b in zip(path, path[1:]):
        assert not blocked[b] and is_legal_step(blocked, a, b, 8), (a, b)
        total += math.sqrt(2.0) if a[0] != b[0] and a[1] != b[1] else 1.0
    assert math.isclose(total, result.cost, rel_tol=1e-12, abs_tol=1e-12)
    assert result.extra["straight"] + math.sqrt(2.0) * result.extra["diagonal"] == result.cost


@st.composite
def maps(draw):
    # widths and heights near 64 and 128 cross the bit rows' word boundaries
    side = st.one_of(st.integers(1, 12), st.integers(60, 68), st.integers(124, 131))
    rows, cols = draw(side), draw(st.integers(1, 12))
    if draw(st.booleans()):
        rows, cols = cols, rows
    density = draw(st.sampled_from([0.0, 0.1, 0.25, 0.4]))
    blocked = np.random.default_rng(draw(st.integers(0, 2**32 - 1))).random((rows, cols)) < density
    free = np.argwhere(~blocked)
    if len(free) == 0:
        blocked[0, 0] = False
        free = np.argwhere(~blocked)
    pick = st.integers(0, len(free) - 1)
    start, goal = tuple(map(int, free[draw(pick)])), tuple(map(int, free[draw(pick)]))
    return blocked, start, goal


@given(maps())
@example((np.array([[False, True], [True, False]]), (0, 0), (1, 1)))  # only a corner-cutting diagonal joins them
@example((np.zeros((1, 130), bool), (0, 129), (0, 0)))  # a scan west over three words
# a forced cell at the first bit of a word (east) and at the last bit of a word (west)
@example((np.vstack([np.r_[np.ones(63, bool), np.zeros(37, bool)], np.zeros(100, bool), np.ones(100, bool)]),
          (1, 0), (0, 70)))
@example((np.vstack([np.r_[np.zeros(63, bool), np.ones(37, bool)], np.zeros(100, bool), np.ones(100, bool)]),
          (1, 99), (0, 30)))
def test_cost_is_the_least_and_the_route_is_valid(problem):
    blocked, start, goal = problem
    result = grid_jps(blocked, start, goal)
    graph = grid_nx(blocked, 8)
    try:
        want = nx.dijkstra_path_length(graph, start, goal)
    except nx.NetworkXNoPath:
        want = math.inf
    assert math.isclose(result.cost, want, rel_tol=1e-12) or result.cost == want == math.inf
    assert result.found == (want < math.inf)
    if result.found:
        assert_route(blocked, result, start, goal)
    else:
        assert result.path == [] and "cannot be reached" in result.message


@given(maps())
def test_same_cost_as_the_compiled_astar_on_larger_maps(problem):
    blocked, start, goal = problem
    big = np.tile(blocked, (2, 3))  # a larger map of the same kind (more words a row)
    a = grid_astar(big, start, goal, 8)
    j = JumpPointGrid(big).route(start, goal)
    assert a.found == j.found
    if a.found:
        assert math.isclose(a.cost, j.cost, rel_tol=1e-12)
        assert_route(big, j, start, goal)


@pytest.mark.parametrize("folder,name", [("random", "random512-10-0"), ("rooms", "8room_000"),
                                         ("mazes", "maze512-1-0"), ("dao", "arena")])
def test_movingai_optimum(shared, folder, name):
    h = shared / "benchmarks/hog2"
    grid = JumpPointGrid(load_map(h / f"maps/{folder}/{name}.map").blocked)
    problems = load_scen(h / f"scenarios/{folder}/{name}.map.scen")
    sample = problems[:: max(1, len(problems) // 60)] + problems[-2:]
    bad = [(p.start, p.goal, p.optimal_length, r.cost) for p in sample
           if not math.isclose((r := grid.route(p.start, p.goal)).cost, p.optimal_length, rel_tol=1e-4)]
    assert bad == []


def test_line_bits_are_the_free_cells_with_blocked_padding():
    blocked = np.random.default_rng(3).random((5, 70)) < 0.3
    bits = line_bits(blocked)
    assert bits.shape == (7, 2) and bits.dtype == np.uint64
    unpacked = np.unpackbits(bits.view(np.uint8), axis=1, bitorder="little").astype(bool)
    assert not unpacked[0].any() and not unpacked[-1].any()  # padding rows
    assert not unpacked[:, 0].any() and not unpacked[:, 71:].any()  # padding cells
    assert (unpacked[1:6, 1:71] == ~blocked).all()


def test_start_is_goal_and_a_straight_corridor():
    blocked = np.ones((3, 9), bool)
    blocked[1] = False
    r = grid_jps(blocked, (1, 4), (1, 4))
    assert r.path == [(1, 4)] and r.cost == 0.0
    r = grid_jps(blocked, (1, 0), (1, 8))
    assert r.path == [(1, c) for c in range(9)] and r.cost == 8.0


def test_the_grid_is_a_copy_of_the_map():
    blocked = np.zeros((6, 6), bool)
    grid = JumpPointGrid(blocked)
    blocked[:, 3] = True  # a wall after the grid was made does not change it
    assert grid.route((0, 0), (0, 5)).cost == 5.0
    assert not grid_jps(blocked, (0, 0), (0, 5)).found


def test_kept_arrays_serve_maps_of_different_sizes_in_turn():
    rng = np.random.default_rng(7)
    large = rng.random((90, 90)) < 0.2
    large[0, 0] = large[89, 89] = False
    with pytest.raises(CellError):
        grid_jps(large, (0, 0), (90, 0))
    for blocked in (large, large[:30, :40], large):
        free = [tuple(map(int, c)) for c in np.argwhere(~blocked)]
        for s, t in [(free[0], free[-1]), (free[len(free) // 2], free[1])]:
            a, j = grid_astar(blocked, s, t, 8), grid_jps(blocked, s, t)
            assert a.found == j.found and (not a.found or math.isclose(a.cost, j.cost, rel_tol=1e-12))


@pytest.mark.parametrize("cell,role", [((0, 1), "goal"), ((5, 0), "goal"), ((-1, 0), "goal")])
def test_bad_cells_name_the_cell(cell, role):
    blocked = np.zeros((3, 3), bool)
    blocked[0, 1] = True
    with pytest.raises(CellError, match=role):
        grid_jps(blocked, (0, 0), cell)


def test_three_dimensional_maps_are_refused():
    with pytest.raises(InvalidInputError, match="2D"):
        grid_jps(np.zeros((3, 3, 3), bool), (0, 0, 0), (1, 1, 1))
