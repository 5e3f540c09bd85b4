"""A* with landmarks (``LandmarkGrid``): the least cost against scipy's Dijkstra on random 2D and
3D maps at every connectivity, valid routes, the bound below scipy's distances, far fewer
expansions than plain A* in a building, maps above the size whose state arrays are kept, a copy
of the map, and bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.sparse.csgraph import dijkstra as csgraph_dijkstra

from tests.search.test_kernel import assert_valid_route, independent_cost, move_graph, problems
from uavplan.errors import CellError, InvalidInputError
from uavplan.search import JumpPointGrid, LandmarkGrid, grid_astar, grid_distances
from uavplan.search.kernel._loop import landmark_bound
from uavplan.search.kernel.grid import REUSE_CELLS
from uavplan.search.kernel.landmarks import MAX_LANDMARKS, choose_landmarks


@given(st.one_of(problems(2), problems(3)), st.integers(1, 5))
def test_the_cost_is_the_least_and_the_route_valid(problem, count):
    blocked, start, goal, connectivity = problem
    result = LandmarkGrid(blocked, connectivity, landmarks=count).route(start, goal)
    want = independent_cost(blocked, start, goal, connectivity)
    assert result.found == (want < math.inf)
    if result.found:
        assert result.cost == pytest.approx(want, rel=1e-12)
        assert result.path[0] == start and result.path[-1] == goal
        assert_valid_route(blocked, result.path, result.cost, connectivity)
        assert result.algorithm == "grid_astar_landmarks" and 1 <= result.extra["landmarks"] <= count
    else:
        assert result.path == [] and "cannot be reached" in result.message


@given(problems(3), st.integers(1, 4))
def test_the_bound_never_exceeds_scipys_least_cost(problem, count):
    blocked, _start, goal, connectivity = problem
    _cells, table, tol = choose_landmarks(blocked, count, connectivity)
    g = int(np.ravel_multi_index(goal, blocked.shape))
    truth = csgraph_dijkstra(move_graph(blocked, connectivity), indices=g)
    for cell in np.flatnonzero(np.isfinite(truth)):
        assert landmark_bound(table, int(cell), g, tol) <= truth[cell]


def building(seed: int) -> np.ndarray:
    """Three storeys of rooms with doors and stair holes (the benchmark's kind of map, smaller)."""
    rng = np.random.default_rng(seed)
    b = np.zeros((48, 48, 30), bool)
    for z in (10, 20):
        b[:, :, z] = True
        for _ in range(2):
            x, y = rng.integers(0, 44, 2)
            b[x:x + 4, y:y + 4, z] = False
    for k in (16, 32):
        b[k, :, :] = True
        b[:, k, :] = True
    for z0 in (0, 10, 20):
        for k in (16, 32):
            for a0 in (0, 16, 32):
                a = a0 + rng.integers(2, 12)
                b[k, a:a + 3, z0:z0 + 6] = False
                b[a:a + 3, k, z0:z0 + 6] = False
    return b


def test_far_fewer_cells_are_expanded_in_a_building_for_the_same_costs():
    """What landmarks are for; a search that ignored the table would expand as many as plain A*."""
    blocked = building(3)
    grid = LandmarkGrid(blocked, 26, landmarks=4)
    free = np.argwhere(~blocked)
    rng = np.random.default_rng(0)
    plain = marked = 0
    for _ in range(12):
        s, t = (tuple(map(int, free[i])) for i in rng.integers(0, len(free), 2))
        a, b = grid_astar(blocked, s, t, 26), grid.route(s, t)
        assert a.found == b.found and (not a.found or b.cost == pytest.approx(a.cost, rel=1e-12))
        plain += a.n_expanded
        marked += b.n_expanded
    assert marked < plain / 2, (plain, marked)


def test_a_map_above_the_kept_size_routes_on_fresh_state():
    blocked = np.random.default_rng(1).random((130, 130, 63)) < 0.2  # 1,064,700 cells
    assert blocked.size > REUSE_CELLS
    blocked[0, 0, 0] = blocked[-1, -1, -1] = False
    grid = LandmarkGrid(blocked, 6, landmarks=1)
    a, b = grid_astar(blocked, (0, 0, 0), (129, 129, 62), 6), grid.route((0, 0, 0), (129, 129, 62))
    assert b.found == a.found and (not a.found or b.cost == a.cost)
    assert b.n_expanded <= a.n_expanded


def test_the_grid_is_a_copy_of_the_map():
    blocked = np.zeros((10, 10), bool)
    grid = LandmarkGrid(blocked, 8, landmarks=2)
    blocked[:, 5] = True  # after building: the grid still sees an open map
    assert grid.route((0, 0), (0, 9)).cost == 9.0


def test_every_cell_a_landmark_stops_the_choice_in_3d():
    blocked = np.ones((2, 2, 2), bool)
    blocked[0, 0, 0] = blocked[1, 1, 1] = False  # two cells, joined by a cube diagonal only if 26 and the box free
    cells, table, _tol = choose_landmarks(blocked, 4, 26)
    assert len(cells) == 1 and table.shape == (8, 1)  # the box is not free: the other cell is unreachable


@pytest.mark.parametrize("count", [0, -1, MAX_LANDMARKS + 1, 2.5, True, None])
def test_a_bad_landmark_count_is_one_line(count):
    with pytest.raises(InvalidInputError, match=r"landmarks .*whole number from") as info:
        LandmarkGrid(np.zeros((3, 3), bool), 8, landmarks=count)
    assert "\n" not in str(info.value)


def test_a_table_over_the_memory_limit_is_refused_before_any_search():
    with pytest.raises(InvalidInputError, match=r"landmarks 4: the table for 1,000,000 cells would take 0\.0 GiB"):
        LandmarkGrid(np.zeros((100, 100, 100), bool), 26, landmarks=4, max_bytes=1000)


@pytest.mark.parametrize("shape,connectivity", [((4, 4), 6), ((4, 4, 4), 8), ((4,), 4)])
def test_a_bad_connectivity_is_refused(shape, connectivity):
    with pytest.raises(InvalidInputError):
        LandmarkGrid(np.zeros(shape, bool), connectivity, landmarks=2)


def test_bad_cells_name_the_cell():
    grid = LandmarkGrid(np.zeros((4, 4, 4), bool), 26, landmarks=2)
    with pytest.raises(CellError, match="goal"):
        grid.route((0, 0, 0), (4, 0, 0))


def test_a_landmark_at_the_start_turns_the_search_round(monkeypatch):
    """From a landmark, the forward search meets a plateau of f = C*; from the goal the same landmark
    is nearly exact. The route is still given from the start."""
    import uavplan.search.kernel.landmarks as lm

    rooms = np.zeros((40, 40, 10), bool)
    rooms[20, :35, :] = True  # a wall with a gap
    grid = LandmarkGrid(rooms, 26, landmarks=4)
    start = grid.landmarks[1]
    goal = (39, 39, 5) if start[0] < 20 else (0, 39, 5)
    turned = grid.route(start, goal)
    assert turned.extra["from_goal"] and turned.path[0] == start and turned.path[-1] == goal
    assert_valid_route(rooms, turned.path, turned.cost, 26)
    monkeypatch.setattr(lm, "search_from_goal", lambda *_: False)
    forward = grid.route(start, goal)
    assert not forward.extra["from_goal"] and forward.cost == pytest.approx(turned.cost, rel=1e-12)
    assert turned.n_expanded * 3 < forward.n_expanded, (turned.n_expanded, forward.n_expanded)


def test_an_unreachable_goal_searched_from_the_goal_says_so():
    blocked = np.zeros((9, 9), bool)
    blocked[:, 6] = True  # a wall: the right part is cut off, and gets no landmark
    grid = LandmarkGrid(blocked, 8, landmarks=2)
    start = grid.landmarks[0]
    result = grid.route(start, (0, 8))
    assert not result.found and result.path == []
    assert result.extra["from_goal"]  # the goal is nearest no landmark (inf): its side is searched
    assert result.message.startswith(f"the goal (0, 8) cannot be reached from the start {start!r}")
    assert result.message.endswith("the 18 cells reachable from the goal")  # columns 7 and 8, 9 rows


@pytest.mark.parametrize("max_bytes", [None, "1", 1.5, math.nan, -1, True])
def test_a_bad_memory_limit_is_one_line(max_bytes):
    with pytest.raises(InvalidInputError, match=r"max_bytes .*: must be a whole number of bytes") as info:
        LandmarkGrid(np.zeros((3, 3), bool), 8, landmarks=1, max_bytes=max_bytes)
    assert "\n" not in str(info.value)


def comb(rows: int, cols: int, connectivity: int) -> np.ndarray:
    """Walls from alternate sides every other row: one corridor snaking through the whole map, so
    the least costs run far past the manhattan distance's largest value (the bucket ring's width)."""
    blocked = np.zeros((rows, cols) if connectivity == 4 else (rows, cols, 2), bool)
    for r in range(1, rows - 1, 2):
        if r % 4 == 1:
            blocked[r, :-1] = True
        else:
            blocked[r, 1:] = True
    return blocked


@pytest.mark.parametrize("connectivity", [4, 6])
def test_unit_cost_grids_keep_the_bucket_queue_with_a_ring_as_wide_as_the_longest_distance(connectivity):
    """Landmark bounds are whole numbers at 4 and 6 neighbours (tol 0), so the O(1) bucket queue
    serves them; its ring must then reach the table's longest distance, far past the map's sides."""
    from uavplan.search.kernel import grid as kernel_grid

    blocked = comb(31, 40, connectivity)
    grid = LandmarkGrid(blocked, connectivity, landmarks=3)
    assert grid._tol == 0.0 and grid._longest > 4 * sum(blocked.shape)
    free = np.argwhere(~blocked)
    rng = np.random.default_rng(2)
    for _ in range(20):
        s, t = (tuple(map(int, free[i])) for i in rng.integers(0, len(free), 2))
        got = grid.route(s, t)
        assert got.cost == independent_cost(blocked, s, t, connectivity)
        assert_valid_route(blocked, got.path, got.cost, connectivity)
    shape3, _strides, offset, cost, need, delta = kernel_grid._layout(blocked.shape, connectivity)
    lists = np.full((4 * (int(shape3.sum()) - 2), 2), -1, np.int64)
    with pytest.raises(ValueError, match="need the heap"):  # a bound lowered by a margin is no whole number
        kernel_grid._k.search(blocked.view(np.uint8).reshape(-1), shape3, 0, 1, delta, offset, cost, need, 1, 0.0,
                              np.zeros(blocked.size), np.zeros(blocked.size, np.uint8), None, None, lists, None,
                              np.empty((64, 4)), np.empty((64, 2), np.int64), grid._table, 0.5)


@pytest.mark.parametrize("build", [
    lambda m: grid_astar(m, (0, 0), (1, 1), 8),
    lambda m: grid_distances(m, (0, 0), 8),
    lambda m: JumpPointGrid(m, landmarks=2),
    lambda m: LandmarkGrid(m, 8, landmarks=2),
], ids=["grid_astar", "grid_distances", "JumpPointGrid", "LandmarkGrid"])
def test_a_ragged_map_is_one_line(build):
    with pytest.raises(InvalidInputError, match="the map is not a rectangular array of occupancy values") as info:
        build([[0, 1, 0], [0, 0]])
    assert "\n" not in str(info.value)
