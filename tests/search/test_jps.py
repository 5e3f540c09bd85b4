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
from uavplan.search.kernel._loop import landmark_bound
from uavplan.search.kernel.grid import grid_distances
from uavplan.search.kernel.jps import line_bits
from uavplan.search.kernel.landmarks import MAX_LANDMARKS, choose_landmarks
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


@given(maps(), st.integers(1, 6))
@example((np.vstack([np.zeros((3, 9), bool), np.ones((1, 9), bool), np.zeros((3, 9), bool)]), (0, 0), (6, 8)), 3)
def test_landmarks_keep_the_least_cost(problem, count):
    """With the differential heuristic (also on maps of several parts: the wall above splits it)."""
    blocked, start, goal = problem
    result = JumpPointGrid(blocked, landmarks=count).route(start, goal)
    try:
        want = nx.dijkstra_path_length(grid_nx(blocked, 8), start, goal)
    except nx.NetworkXNoPath:
        want = math.inf
    assert math.isclose(result.cost, want, rel_tol=1e-12) or result.cost == want == math.inf
    if result.found:
        assert_route(blocked, result, start, goal)


@given(maps(), st.integers(1, 5))
def test_the_landmark_bound_never_exceeds_the_least_cost(problem, count):
    """The estimate itself, against networkx's distances from the goal to every cell."""
    blocked, _start, goal = problem
    _cells, table, tol = choose_landmarks(blocked, count, 8)
    cols = blocked.shape[1]
    truth = nx.single_source_dijkstra_path_length(grid_nx(blocked, 8), goal)
    for cell, d in truth.items():
        assert landmark_bound(table, cell[0] * cols + cell[1], goal[0] * cols + goal[1], tol) <= d


def test_landmarks_are_chosen_farthest_first():
    """In the largest connected part, the first farthest from its first cell, each next the cell
    farthest from those before it (brute force over networkx's components and distances)."""
    blocked = np.random.default_rng(7).random((30, 40)) < 0.4  # several parts
    cells, table, _tol = choose_landmarks(blocked, 5, 8)
    graph = grid_nx(blocked, 8)
    part = max(nx.connected_components(graph), key=len)
    assert len(part) < graph.number_of_nodes()  # the map has other parts: they get no landmark
    start = min(part)  # (row, column) order = C order
    far = nx.single_source_dijkstra_path_length(graph, start)
    assert cells[0] == max(sorted(far), key=lambda c: far[c])  # the first in C order among equals
    for k in range(1, 5):
        dist = [nx.single_source_dijkstra_path_length(graph, c) for c in cells[:k]]
        nearest = {c: min(d[c] for d in dist) for c in part}
        assert math.isclose(nearest[cells[k]], max(nearest.values()), rel_tol=1e-12)
    for k, cell in enumerate(cells):
        assert cell in part
        np.testing.assert_allclose(table[:, k], grid_distances(blocked, cell, 8).ravel(), rtol=0)


def test_landmarks_cut_the_jump_points_expanded_in_a_maze(shared):
    """What they are for: the same costs with fewer expansions where walls make routes detour."""
    h = shared / "benchmarks/hog2"
    blocked = load_map(h / "maps/mazes/maze512-1-0.map").blocked
    problems = load_scen(h / "scenarios/mazes/maze512-1-0.map.scen")[::500]
    plain, marked = JumpPointGrid(blocked), JumpPointGrid(blocked, landmarks=8)
    before = after = 0
    for p in problems:
        a, b = plain.route(p.start, p.goal), marked.route(p.start, p.goal)
        assert math.isclose(b.cost, p.optimal_length, rel_tol=1e-4) and math.isclose(a.cost, b.cost, rel_tol=1e-12)
        before += a.extra["n_expanded"]
        after += b.extra["n_expanded"]
    assert after < before / 2, (before, after)


def test_every_cell_a_landmark_stops_the_choice():
    cells, table, _tol = choose_landmarks(np.array([[False, False, True]]), 5, 8)
    assert sorted(cells) == [(0, 0), (0, 1)] and table.shape == (3, 2)


@pytest.mark.parametrize("count", [-1, MAX_LANDMARKS + 1, 2.5, True, "8", None])
def test_a_bad_landmark_count_is_one_line(count):
    with pytest.raises(InvalidInputError, match=r"landmarks .*whole number from 0 to") as info:
        JumpPointGrid(np.zeros((3, 3), bool), landmarks=count)
    assert "\n" not in str(info.value)



def test_a_landmark_table_over_2_gib_is_refused_before_any_search():
    with pytest.raises(InvalidInputError, match=r"landmarks 8: the table for 36,000,000 cells would take 2\.1 GiB"):
        JumpPointGrid(np.zeros((6000, 6000), bool), landmarks=8)
