"""Jump point search on voxels: least costs against scipy's Dijkstra on the graph of allowed moves
(built apart, in tests/search/test_kernel.py), valid routes voxel by voxel, the MovingAI optimum on
samples of the Warframe maps, the pruning at work, the bounded scans, landmarks and bad input."""

from __future__ import annotations

import copy
import math
import pickle

import numpy as np
import pytest
from hypothesis import example, given
from hypothesis import strategies as st
from scipy.sparse.csgraph import dijkstra as csgraph_dijkstra

from tests.search.test_kernel import assert_valid_route, move_graph
from tests.search.test_kernel_benchmarks import HOG2, REL, evenly
from tests.search.test_landmarks import building
from uavplan.errors import CellError, InvalidInputError
from uavplan.search import VoxelJumpPointGrid, grid_astar, voxel_jps
from uavplan.search.kernel import jps3d
from uavplan.world import load_3dmap, load_3dscen


def assert_route(blocked, result, start, goal):
    """Legal 26-connected moves, the right ends, and the cost counted exactly from the moves."""
    assert result.path[0] == tuple(start) and result.path[-1] == tuple(goal)
    assert_valid_route(blocked, result.path, result.cost, 26)
    e = result.extra
    assert e["straight"] + math.sqrt(2.0) * e["face_diagonal"] + math.sqrt(3.0) * e["space_diagonal"] == result.cost
    assert e["straight"] + e["face_diagonal"] + e["space_diagonal"] == len(result.path) - 1


@st.composite
def voxel_maps(draw):
    """A random map: any density, sometimes a wall with holes across one axis, up to 14 a side."""
    shape = tuple(draw(st.integers(1, 14)) for _ in range(3))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    blocked = rng.random(shape) < draw(st.sampled_from([0.0, 0.05, 0.15, 0.3, 0.45, 0.6]))
    if draw(st.booleans()):
        axis = draw(st.integers(0, 2))
        wall = [slice(None)] * 3
        wall[axis] = draw(st.integers(0, shape[axis] - 1))
        blocked[tuple(wall)] |= rng.random(blocked[tuple(wall)].shape) < 0.85
    free = np.argwhere(~blocked)
    if len(free) == 0:
        blocked.flat[0] = False
        free = np.argwhere(~blocked)
    start = tuple(int(v) for v in free[draw(st.integers(0, len(free) - 1))])
    return blocked, start, free


@given(voxel_maps())
# the moves across a straight line open behind a blocked voxel (a face, and an edge of the ring)
@example((np.array([[[0, 1, 0]], [[0, 0, 0]], [[0, 0, 0]]], bool).repeat(3, axis=1), (0, 0, 0),
          np.argwhere(~np.array([[[0, 1, 0]], [[0, 0, 0]], [[0, 0, 0]]], bool).repeat(3, axis=1))))
def test_every_cost_is_scipys_least_cost_and_every_route_valid(problem):
    blocked, start, free = problem
    truth = csgraph_dijkstra(move_graph(blocked, 26), indices=np.ravel_multi_index(start, blocked.shape))
    for grid in (VoxelJumpPointGrid(blocked), VoxelJumpPointGrid(blocked, jump_table=False)):  # tabled, scanned
        for goal in free[np.random.default_rng(len(free)).permutation(len(free))[:12]]:
            goal = tuple(int(v) for v in goal)
            want = float(truth[np.ravel_multi_index(goal, blocked.shape)])
            result = grid.route(start, goal)
            assert result.found == (want < math.inf), (start, goal)
            if result.found:
                assert result.cost == pytest.approx(want, rel=1e-12, abs=1e-12), (start, goal)
                assert_route(blocked, result, start, goal)
            else:
                assert result.path == [] and result.cost == math.inf and "cannot be reached" in result.message


@pytest.mark.parametrize(("seed", "jump_table"), [(0, True), (1, True), (2, False), (3, False)])
def test_in_a_building_the_cost_is_astars_with_far_fewer_voxels_expanded(seed, jump_table):
    """What the pruning is for: a search that tried every move from every voxel (or that never
    jumped) would expand as many voxels as A*."""
    blocked = building(seed)
    grid = VoxelJumpPointGrid(blocked, jump_table=jump_table)
    free = np.argwhere(~blocked)
    rng = np.random.default_rng(seed)
    plain = pruned = 0
    for _ in range(6):
        s, t = (tuple(map(int, free[i])) for i in rng.integers(0, len(free), 2))
        a, b = grid_astar(blocked, s, t, 26), grid.route(s, t)
        assert a.found == b.found and (not a.found or b.cost == pytest.approx(a.cost, rel=1e-12))
        if b.found:
            assert_route(blocked, b, s, t)
        plain += a.n_expanded
        pruned += b.extra["n_expanded"]
    assert pruned < 0.75 * plain, (plain, pruned)


@pytest.mark.parametrize("axis", range(3))
@pytest.mark.parametrize("forward", [True, False])
@pytest.mark.parametrize("jump_table", [False, True])
def test_a_straight_jump_stops_every_max_scan_voxels(axis, forward, jump_table):
    """A corridor 2 * bound + 5 long: the start, a jump point every bound voxels, the goal (the
    bound: MAX_SCAN scanned, MAX_TABLED_JUMP from the table)."""
    length = 2 * (jps3d.MAX_TABLED_JUMP if jump_table else jps3d.MAX_SCAN) + 5
    shape = [1, 1, 1]
    shape[axis] = length
    blocked = np.zeros(shape, bool)
    ends = [[0, 0, 0], [0, 0, 0]]
    ends[1 if forward else 0][axis] = length - 1
    s, t = tuple(ends[0]), tuple(ends[1])
    result = VoxelJumpPointGrid(blocked, jump_table=jump_table).route(s, t)
    assert result.cost == length - 1 and result.extra["straight"] == length - 1
    assert result.extra["n_expanded"] == 4 and len(result.path) == length


def test_a_space_diagonal_goes_one_voxel_a_jump_point():
    result = voxel_jps(np.zeros((6, 6, 6), bool), (0, 0, 0), (5, 5, 5))
    assert result.extra["space_diagonal"] == 5 and result.cost == pytest.approx(5 * math.sqrt(3.0))
    assert result.extra["n_expanded"] == 6


def test_equal_costs_tie_exactly_so_an_open_room_is_crossed_deepest_first():
    """Costs summed step by step in floats make the plateau of equal f ragged: the search then
    spreads over it (about 330 jump points here instead of about 140)."""
    blocked = np.zeros((40, 40, 40), bool)
    expanded = steps = 0
    for goal in [(39, 25, 10), (39, 39, 5), (30, 7, 20)]:
        r = voxel_jps(blocked, (0, 0, 0), goal)
        assert r.cost == pytest.approx(grid_astar(blocked, (0, 0, 0), goal, 26).cost, rel=1e-12)
        expanded += r.extra["n_expanded"]
        steps += len(r.path)
    assert expanded <= 1.5 * steps, (expanded, steps)


@pytest.fixture(scope="module")
def warframe(shared):
    def load(name):
        return (load_3dmap(shared / f"{HOG2}/maps/warframe/{name}.3dmap"),
                load_3dscen(shared / f"{HOG2}/scenarios/warframe/{name}.3dmap.3dscen"))
    return load


@pytest.mark.parametrize(("name", "n", "jump_table"), [("Simple", 300, True), ("Simple", 100, False),
                                                      ("Complex", 40, True), ("Complex", 20, False)])
def test_the_published_warframe_optimum(warframe, name, n, jump_table):
    blocked, problems = warframe(name)
    grid = VoxelJumpPointGrid(blocked, jump_table=jump_table)
    wrong = []
    for p in evenly(problems, n):
        r = grid.route(p.start, p.goal)
        if not (r.found and r.cost == pytest.approx(p.optimal_length, rel=REL)):
            wrong.append((p.start, p.goal, p.optimal_length, r.cost))
    assert wrong == []


def test_landmarks_keep_the_cost_and_expand_fewer_jump_points():
    blocked = building(5)
    plain, marked = VoxelJumpPointGrid(blocked), VoxelJumpPointGrid(blocked, landmarks=4)
    assert len(marked.landmarks) == 4 and all(not blocked[c] for c in marked.landmarks)
    free = np.argwhere(~blocked)
    rng = np.random.default_rng(1)
    expanded = [0, 0]
    directions = set()
    for _ in range(10):
        s, t = (tuple(map(int, free[i])) for i in rng.integers(0, len(free), 2))
        a, b = plain.route(s, t), marked.route(s, t)
        assert a.found == b.found and (not a.found or b.cost == pytest.approx(a.cost, rel=1e-12))
        if b.found:
            assert_route(blocked, b, s, t)
        expanded[0] += a.extra["n_expanded"]
        expanded[1] += b.extra["n_expanded"]
        directions.add(b.extra["from_goal"])
    assert expanded[1] < expanded[0] / 2, expanded
    assert directions == {True, False}  # both directions were searched, each route given from its start


def test_a_map_above_the_kept_size_routes_on_fresh_arrays_every_time(monkeypatch):
    monkeypatch.setattr(jps3d, "REUSE_CELLS", 1000)
    blocked = np.random.default_rng(2).random((12, 12, 12)) < 0.2  # 2,744 voxels padded
    blocked[0, 0, 0] = blocked[-1, -1, -1] = False
    grid = VoxelJumpPointGrid(blocked)
    want = grid_astar(blocked, (0, 0, 0), (11, 11, 11), 26)
    for _ in range(2):
        got = grid.route((0, 0, 0), (11, 11, 11))
        assert got.found == want.found and (not want.found or got.cost == pytest.approx(want.cost, rel=1e-12))
        assert getattr(grid._kept, "state", None) is None


def test_a_grid_pickles_and_copies_without_its_kept_arrays():
    blocked = building(1)
    grid = VoxelJumpPointGrid(blocked)
    s, t = (1, 1, 1), (46, 46, 25)
    want = grid.route(s, t).cost  # (arrays now kept)
    for other in (pickle.loads(pickle.dumps(grid)), copy.deepcopy(grid)):
        assert other.route(s, t).cost == want == pytest.approx(grid_astar(blocked, s, t, 26).cost, rel=1e-12)
        assert other._kept is not grid._kept


def test_the_grid_is_a_copy_of_the_map():
    blocked = np.zeros((3, 10, 3), bool)
    grid = VoxelJumpPointGrid(blocked)
    blocked[:, 5, :] = True  # after building: the grid still sees an open map
    assert grid.route((0, 0, 0), (0, 9, 0)).cost == 9.0


@pytest.mark.parametrize(("blocked", "match"), [
    (np.zeros((4, 4), bool), "3D map, got 2"), (np.zeros((2, 2, 2, 2), bool), "3D map, got 4"),
    ([[[0, 0], [0]], [[0, 0], [0, 0]]], "not a rectangular array"),
    (np.full((3, 3, 3), "0"), "not booleans or real numbers"),
    (np.broadcast_to(np.zeros((1, 1, 1), bool), (3000, 3000, 3000)), "too large"),  # 27 G voxels, none copied
])
def test_a_bad_map_is_one_line(blocked, match):
    with pytest.raises(InvalidInputError, match=match) as info:
        VoxelJumpPointGrid(blocked)
    assert "\n" not in str(info.value)


def test_a_grid_keeps_its_search_arrays_and_stays_right_after_a_failed_route(monkeypatch):
    """Routes on one grid reuse its arrays (cleared after each); a route stopped half-way by the
    move limit leaves nothing behind that changes the next one. (A search that skipped clearing
    would give the next routes stale costs and parents.)"""
    blocked = building(7)
    grid = VoxelJumpPointGrid(blocked)
    free = np.argwhere(~blocked)
    rng = np.random.default_rng(3)
    pairs = [tuple(tuple(map(int, free[i])) for i in rng.integers(0, len(free), 2)) for _ in range(6)]
    want = [grid_astar(blocked, s, t, 26).cost for s, t in pairs]
    assert [grid.route(s, t).cost for s, t in pairs] == pytest.approx(want, rel=1e-12)
    state = grid._kept.state
    monkeypatch.setattr(jps3d, "MAX_MOVES", 3)
    with pytest.raises(InvalidInputError, match="moves of one kind"):
        grid.route((0, 0, 0), (47, 47, 0))
    monkeypatch.undo()
    assert grid._kept.state is state  # kept, and every voxel the stopped search wrote cleared
    assert not (state.g.any() or state.move.any() or state.length.any() or state.pos.any())
    assert [grid.route(s, t).cost for s, t in pairs[::-1]] == pytest.approx(want[::-1], rel=1e-12)


@pytest.mark.parametrize(("cell", "match"), [((0, 0, 5), "outside"), ((1, 1, 1), "blocked"),
                                             ((0, 0, 1.5), r"pass \(1, 2\)|whole"), ((0, 0), "3")])
def test_bad_cells_name_the_cell(cell, match):
    blocked = np.zeros((3, 3, 3), bool)
    blocked[1, 1, 1] = True
    for start, goal in ((cell, (0, 0, 0)), ((0, 0, 0), cell)):
        with pytest.raises(CellError, match=match) as info:
            voxel_jps(blocked, start, goal)
        assert "\n" not in str(info.value)


def test_a_route_of_more_moves_than_are_counted_is_refused_in_one_line(monkeypatch):
    monkeypatch.setattr(jps3d, "MAX_MOVES", 20)  # (the real limit: 2,097,024 moves of one kind)
    blocked = np.zeros((1, 1, 60), bool)
    assert voxel_jps(blocked, (0, 0, 0), (0, 0, 20)).cost == 20  # 16 moves at its last expansion
    with pytest.raises(InvalidInputError, match=r"more than 20 moves of one kind.*use grid_astar") as info:
        voxel_jps(blocked, (0, 0, 0), (0, 0, 59))
    assert "\n" not in str(info.value)


def test_an_unreachable_goal_says_so():
    blocked = np.zeros((3, 3, 5), bool)
    blocked[:, :, 2] = True
    result = voxel_jps(blocked, (0, 0, 0), (2, 2, 4))
    assert not result.found and result.cost == math.inf and "cannot be reached" in result.message
