"""The compiled grid search against the reference A* and an independent shortest path.

The independent answer is scipy's Dijkstra on a sparse graph of the allowed moves, built
here with numpy from the rule as stated (a move of offset ``o`` is allowed when every
corner of its bounding box, i.e. every cell ``a + c`` with each ``c_i`` in ``{0, o_i}``,
is inside the map and free), not from :mod:`uavplan.world.grid_graph`.
"""

from __future__ import annotations

import itertools
import math
import re

import numpy as np
import pandas as pd
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra as csgraph_dijkstra

from uavplan.errors import CellError, InvalidInputError
from uavplan.search import astar
from uavplan.search.kernel.grid import AUTO, grid_astar, grid_dijkstra, grid_distances
from uavplan.world import GridGraph

MAX_NONZERO = {4: 1, 8: 2, 6: 1, 18: 2, 26: 3}
HEURISTICS = ("manhattan", "euclidean", "octile", "zero")


def move_offsets(ndim: int, connectivity: int) -> list[tuple[int, ...]]:
    k = MAX_NONZERO[connectivity]
    return [o for o in itertools.product((-1, 0, 1), repeat=ndim) if 1 <= np.count_nonzero(o) <= k]


def move_graph(blocked: np.ndarray, connectivity: int):
    """Sparse matrix of the allowed moves, weighted by their length [cells]."""
    free = ~blocked
    index = np.arange(blocked.size).reshape(blocked.shape)
    rows, cols, weights = [], [], []
    for o in move_offsets(blocked.ndim, connectivity):
        base = tuple(slice(max(0, -d), n - max(0, d)) for d, n in zip(o, blocked.shape))
        ok = np.ones(tuple(s.stop - s.start for s in base), bool)
        for corner in itertools.product(*[(0, d) if d else (0,) for d in o]):
            ok &= free[tuple(slice(s.start + c, s.stop + c) for s, c in zip(base, corner))]
        end = tuple(slice(s.start + d, s.stop + d) for s, d in zip(base, o))
        rows.append(index[base][ok])
        cols.append(index[end][ok])
        weights.append(np.full(int(ok.sum()), math.sqrt(np.count_nonzero(o))))
    n = blocked.size
    return coo_matrix((np.concatenate(weights), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n)).tocsr()


def independent_cost(blocked, start, goal, connectivity) -> float:
    d = csgraph_dijkstra(move_graph(blocked, connectivity), indices=np.ravel_multi_index(start, blocked.shape))
    return float(d[np.ravel_multi_index(goal, blocked.shape)])


def assert_valid_route(blocked, path, cost, connectivity):
    """Connected under the connectivity, never on or cutting past a blocked cell, cost = sum of steps."""
    total = 0.0
    for a, b in zip(path, path[1:]):
        step = tuple(q - p for p, q in zip(a, b))
        assert max(map(abs, step)) == 1 and np.count_nonzero(step) <= MAX_NONZERO[connectivity], (a, b)
        for corner in itertools.product(*[(0, d) if d else (0,) for d in step]):
            cell = tuple(p + c for p, c in zip(a, corner))
            assert all(0 <= c < n for c, n in zip(cell, blocked.shape)) and not blocked[cell], (a, b, cell)
        total += math.sqrt(np.count_nonzero(step))
    assert not blocked[path[0]]
    assert total == pytest.approx(cost, rel=1e-12, abs=1e-12)


@st.composite
def problems(draw, ndim: int):
    """A random map (random density) with a free start and goal."""
    if ndim == 2:
        shape = (draw(st.integers(1, 40)), draw(st.integers(1, 40)))
        connectivity = draw(st.sampled_from((4, 8)))
    else:
        shape = (draw(st.integers(1, 24)), draw(st.integers(1, 24)), draw(st.integers(1, 8)))
        connectivity = draw(st.sampled_from((6, 18, 26)))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    blocked = rng.random(shape) < draw(st.sampled_from((0.0, 0.1, 0.25, 0.4, 0.55)))
    free = np.argwhere(~blocked)
    if len(free) == 0:
        blocked.flat[0] = False
        free = np.argwhere(~blocked)
    start = tuple(int(v) for v in free[draw(st.integers(0, len(free) - 1))])
    goal = tuple(int(v) for v in free[draw(st.integers(0, len(free) - 1))])
    return blocked, start, goal, connectivity


def check_against_references(blocked, start, goal, connectivity):
    result = grid_astar(blocked, start, goal, connectivity)
    named = AUTO[connectivity] if AUTO[connectivity] in HEURISTICS else "octile"  # 18: face-diagonal
    reference = astar(GridGraph(blocked, connectivity), start, goal, named)
    independent = independent_cost(blocked, start, goal, connectivity)
    assert result.found == reference.found == math.isfinite(independent)
    assert result.algorithm == "grid_astar"
    if result.found:
        assert result.cost == pytest.approx(reference.cost, rel=1e-9, abs=1e-9)
        assert result.cost == pytest.approx(independent, rel=1e-9, abs=1e-9)
        assert result.path[0] == start and result.path[-1] == goal
        assert all(type(c) is int for cell in result.path for c in cell)
        assert_valid_route(blocked, result.path, result.cost, connectivity)
        assert result.reason is None
    else:
        assert result.cost == math.inf and result.path == [] and result.reason == "unreachable"
        assert "cannot be reached" in result.message
    assert result.expanded == [] and result.queued == [] and result.distance is None
    assert result.extra["n_expanded"] == result.n_expanded > 0 and result.extra["n_queued"] >= 1


@given(problems(2))
def test_2d_cost_matches_reference_and_scipy(problem):
    check_against_references(*problem)


@given(problems(3))
def test_3d_cost_matches_reference_and_scipy(problem):
    check_against_references(*problem)


@pytest.mark.parametrize("connectivity", [4, 8, 6, 18, 26])
def test_full_size_random_maps(connectivity):
    """The largest maps of the property tests, at densities from open to mostly blocked."""
    rng = np.random.default_rng(connectivity)
    shape = (40, 40) if connectivity in (4, 8) else (24, 24, 8)
    for density in (0.0, 0.15, 0.3, 0.45):
        blocked = rng.random(shape) < density
        free = np.argwhere(~blocked)
        for _ in range(3):
            start, goal = (tuple(int(v) for v in free[rng.integers(len(free))]) for _ in range(2))
            check_against_references(blocked, start, goal, connectivity)


@given(problems(3), st.sampled_from(HEURISTICS))
def test_trace_is_the_reference_exploration(problem, heuristic):
    """Same moves, order and tie-breaking: the same cells expanded and queued, in order."""
    blocked, start, goal, connectivity = problem
    result = grid_astar(blocked, start, goal, connectivity, heuristic, trace=True)
    reference = astar(GridGraph(blocked, connectivity), start, goal, heuristic)
    assert result.path == reference.path
    assert result.cost == reference.cost
    assert result.expanded == reference.expanded
    assert result.queued == reference.queued
    np.testing.assert_array_equal(result.distance, reference.distance)
    assert result.n_expanded == len(reference.expanded)


@given(problems(2), st.sampled_from(HEURISTICS))
def test_2d_every_heuristic_gives_the_reference_route(problem, heuristic):
    blocked, start, goal, connectivity = problem
    result = grid_astar(blocked, start, goal, connectivity, heuristic)
    reference = astar(GridGraph(blocked, connectivity), start, goal, heuristic)
    assert (result.path, result.cost, result.n_expanded) == (reference.path, reference.cost, len(reference.expanded))


@given(problems(3))
def test_dijkstra_is_the_zero_heuristic(problem):
    blocked, start, goal, connectivity = problem
    result = grid_dijkstra(blocked, start, goal, connectivity, trace=True)
    reference = astar(GridGraph(blocked, connectivity), start, goal, "zero")
    assert result.algorithm == "grid_dijkstra"
    assert (result.path, result.expanded) == (reference.path, reference.expanded)


@given(st.one_of(problems(2), problems(3)))
def test_the_distance_field_is_scipys_dijkstra_from_the_source(problem):
    blocked, start, _goal, connectivity = problem
    got = grid_distances(blocked, start, connectivity)
    want = csgraph_dijkstra(move_graph(blocked, connectivity), indices=np.ravel_multi_index(start, blocked.shape))
    assert got.shape == blocked.shape
    assert np.all(np.isinf(got[blocked]))  # blocked cells are never reached
    np.testing.assert_allclose(got.ravel(), want, rtol=1e-12, atol=0)  # inf where scipy has inf
    assert got[start] == 0.0 and not np.signbit(got[start])


def test_the_distance_field_names_a_bad_source():
    with pytest.raises(CellError, match="source"):
        grid_distances(np.ones((3, 3), bool), (1, 1), 8)


def test_face_diagonal_heuristic_is_the_obstacle_free_18_connected_distance():
    """The 18-connected "auto" heuristic equals the true distance on an empty grid (so it is
    admissible and consistent) and is tighter than octile wherever a cube diagonal would help."""
    n = 7
    empty = np.zeros((n, n, n), bool)
    centre = (3, 3, 3)
    exact = csgraph_dijkstra(move_graph(empty, 18), indices=np.ravel_multi_index(centre, empty.shape))
    exact = exact.reshape(empty.shape)
    tighter = 0
    for cell in itertools.product(range(n), repeat=3):
        r = grid_astar(empty, centre, cell, 18)
        assert r.cost == pytest.approx(exact[cell], abs=1e-12)
        # the search never expands a cell off the straight corridor when h is exact: A* with
        # an exact heuristic expands only cells on shortest routes
        assert r.n_expanded <= sum(map(abs, np.subtract(cell, centre))) + 1
        octile = astar(GridGraph(empty, 18), centre, cell, "octile")
        tighter += r.n_expanded < len(octile.expanded)
    assert tighter > 0


@pytest.mark.parametrize("connectivity", [6, 18, 26])
def test_start_is_goal(connectivity):
    r = grid_astar(np.zeros((3, 3, 3), bool), (1, 1, 1), (1, 1, 1), connectivity, trace=True)
    assert (r.path, r.cost, r.found, r.expanded) == ([(1, 1, 1)], 0.0, True, [(1, 1, 1)])
    assert math.copysign(1.0, r.cost) == 1.0 and r.distance[1, 1, 1] == 0.0


def test_no_corner_cutting_3d():
    """A 26-connected route may not squeeze diagonally past the edge of a blocked voxel."""
    blocked = np.zeros((2, 2, 2), bool)
    blocked[1, 0, 0] = True
    r = grid_astar(blocked, (0, 0, 0), (1, 1, 1), 26)
    assert r.cost == pytest.approx(1 + math.sqrt(2)) == independent_cost(blocked, (0, 0, 0), (1, 1, 1), 26)
    assert_valid_route(blocked, r.path, r.cost, 26)
    assert (1, 0, 0) not in r.path


def test_unreachable_goal_is_a_result():
    blocked = np.zeros((5, 5, 5), bool)
    blocked[2, :, :] = True
    r = grid_astar(blocked, (0, 0, 0), (4, 4, 4), 26)
    assert not r.found and r.path == [] and r.cost == math.inf
    assert r.n_expanded == 2 * 5 * 5  # every cell on the start's side
    assert r.reason == "unreachable" and "(4, 4, 4)" in r.message


def test_numpy_integer_cells_and_non_contiguous_maps():
    rng = np.random.default_rng(7)
    blocked = rng.random((20, 16, 6)) < 0.3
    view = np.asfortranarray(blocked)[:, ::-1]
    free = np.argwhere(~view)
    start, goal = tuple(free[0]), tuple(free[-1])
    r = grid_astar(view, start, goal, 18)
    assert r.path[0] == tuple(int(c) for c in start)
    assert r.cost == pytest.approx(independent_cost(np.ascontiguousarray(view), start, goal, 18), nan_ok=True)


def test_a_long_trace_is_kept_whole():
    """More expansions than cells (manhattan overestimates on 8-connected grids, so cells
    are expanded again) still give the reference's full trace."""
    rng = np.random.default_rng(3)
    for _ in range(20):
        blocked = rng.random((12, 12)) < 0.35
        free = np.argwhere(~blocked)
        s, t = tuple(map(int, free[0])), tuple(map(int, free[-1]))
        r = grid_astar(blocked, s, t, 8, "manhattan", trace=True)
        ref = astar(GridGraph(blocked, 8), s, t, "manhattan")
        assert r.expanded == ref.expanded


# ---- bad input ----

@pytest.mark.parametrize(
    ("shape", "start", "goal", "connectivity", "match"),
    [
        ((5, 5), (5, 0), (0, 0), 4, r"start cell \(5, 0\) is outside the 5 x 5 grid"),
        ((5, 5), (0, 0), (0, -1), 8, r"goal cell \(0, -1\) is outside"),
        ((4, 4, 4), (0, 0, 4), (0, 0, 0), 6, r"start cell \(0, 0, 4\) is outside the 4 x 4 x 4 grid"),
        ((4, 4, 4), (0, 0, 0), (0, 0), 26, r"goal cell \(0, 0\) is outside"),
        ((4, 4, 4), (1, 1, 1), (0, 0, 0), 26, r"start cell \(1, 1, 1\) is blocked"),
        ((4, 4, 4), (0, 0, 0), (1, 1, 1), 18, r"goal cell \(1, 1, 1\) is blocked"),
    ],
)
def test_bad_cells_raise_cell_error_naming_the_cell(shape, start, goal, connectivity, match):
    blocked = np.zeros(shape, bool)
    blocked[(1,) * len(shape)] = True
    with pytest.raises(CellError, match=match) as info:
        grid_astar(blocked, start, goal, connectivity)
    assert info.value.cell in (start, goal)


@pytest.mark.parametrize(
    ("shape", "connectivity"),
    [((5,), 4), ((2, 2, 2, 2), 26), ((5, 5), 6), ((5, 5), 26), ((3, 3, 3), 8), ((3, 3, 3), 4), ((5, 5), 5)],
)
def test_wrong_dimension_or_connectivity(shape, connectivity):
    zero = (0,) * len(shape)
    with pytest.raises(InvalidInputError, match=f"connectivity {connectivity} is not valid for a {len(shape)}D grid"):
        grid_astar(np.zeros(shape, bool), zero, zero, connectivity)


@pytest.mark.parametrize("connectivity", ["26", True, [26], None, 25.5])
def test_a_connectivity_that_is_not_one_of_the_numbers_is_one_line(connectivity):
    with pytest.raises(InvalidInputError, match=rf"connectivity {re.escape(repr(connectivity))} is not valid") as info:
        grid_astar(np.zeros((3, 3, 3), bool), (0, 0, 0), (1, 1, 1), connectivity)
    assert "\n" not in str(info.value)


def test_a_whole_number_float_connectivity_is_that_number():
    """As the reference search takes it (FlightLimits accepts 26.0 too)."""
    assert grid_astar(np.zeros((3, 3, 3), bool), (0, 0, 0), (1, 1, 1), 26.0).cost == math.sqrt(3)


@pytest.mark.parametrize("cell", [(1.5, 0, 0), (math.nan, 0, 0), "111", 5, (0, 0, None)])
def test_a_cell_that_is_not_whole_numbers_names_the_cell(cell):
    with pytest.raises(CellError, match=r"goal .* is not a cell index tuple") as info:
        grid_astar(np.zeros((3, 3, 3), bool), (0, 0, 0), cell, 26)
    assert "\n" not in str(info.value)
    with pytest.raises(CellError, match=r"goal .* is not a cell index tuple"):  # the reference search alike
        astar(GridGraph(np.zeros((3, 3, 3), bool), 26), (0, 0, 0), cell)


def test_whole_number_float_cells_are_those_cells():
    assert grid_astar(np.zeros((3, 3, 3), bool), (0.0, 0.0, 0.0), (2.0, 2.0, 2.0), 26).cost == 2 * math.sqrt(3)


@pytest.mark.parametrize("heuristic", ["chebyshev", "Octile", "", None, 3])
def test_unknown_heuristic(heuristic):
    with pytest.raises(InvalidInputError, match="unknown heuristic"):
        grid_astar(np.zeros((3, 3), bool), (0, 0), (2, 2), 8, heuristic)


def test_start_not_a_cell():
    with pytest.raises(CellError, match="not a cell index tuple"):
        grid_astar(np.zeros((3, 3), bool), 7, (2, 2), 4)


def test_jit_falls_back_to_a_temporary_cache_folder(monkeypatch, tmp_path):
    """Where numba finds no writable cache folder (read-only install and home), the kernel
    still compiles, caching under the temporary folder."""
    import tempfile

    import numba

    from uavplan.search.kernel import _jit as _kernel_jit

    real_njit = numba.njit
    calls = []

    def njit(*args, **options):
        if args or "cache" not in options:  # numba's own use while compiling
            return real_njit(*args, **options)
        calls.append(dict(options, cache_dir=numba.config.CACHE_DIR))
        if len(calls) == 1:
            raise RuntimeError("cannot cache function 'f': no locator available for file 'f.py'")
        return real_njit(**options)

    monkeypatch.setattr(numba, "njit", njit)
    monkeypatch.setattr(numba.config, "CACHE_DIR", "")
    monkeypatch.setattr(tempfile, "gettempdir", lambda: str(tmp_path))
    compiled = _kernel_jit.jit(_add_one)
    assert compiled(41) == 42
    assert [c["cache"] for c in calls] == [True, True]
    assert calls[1]["cache_dir"] == str(tmp_path / "uavplan-numba")


def _add_one(x):
    return x + 1


def test_the_reference_search_names_a_float_cell_instead_of_failing_on_it():
    """The compiled search takes whole-number floats; the reference's nodes are tuples of int."""
    with pytest.raises(CellError, match=r"start \(1\.0, 2\.0\): the reference searches take cells as tuples of int; "
                                        r"pass \(1, 2\)"):
        astar(GridGraph(np.zeros((4, 5), bool), 4), (1.0, 2.0), (3, 4))
    assert grid_astar(np.zeros((4, 5), bool), (1.0, 2.0), (3, 4), 4).cost == 4.0


def test_a_ragged_map_is_one_line_for_the_reference_grid_too():
    with pytest.raises(InvalidInputError, match="the map is not a rectangular array of occupancy values"):
        GridGraph([[0, 1, 0], [0, 0]], 4)


@pytest.mark.parametrize("blocked", [np.full((3, 3), "0"), [[0, None, 0], [0, 0, 0]], np.zeros((3, 3), complex),
                                     pd.DataFrame({"a": [True, pd.NA], "b": [False, False]}, dtype="boolean")])
def test_a_map_of_strings_none_complex_or_missing_values_is_one_line(blocked):
    """A map of the strings "0" would otherwise count every cell as occupied; None as free."""
    for search in (lambda: grid_astar(blocked, (0, 0), (1, 2), 8), lambda: GridGraph(blocked, 4)):
        with pytest.raises(InvalidInputError, match=r"not booleans or real numbers|not a rectangular array") as info:
            search()
        assert "\n" not in str(info.value)


def test_a_map_of_python_bools_and_numbers_as_objects_is_taken():
    blocked = np.array([[False, True, 0], [0.0, False, np.bool_(False)]], dtype=object)
    assert grid_astar(blocked, (0, 0), (1, 2), 4).cost == 3.0
    assert astar(GridGraph(blocked, 4), (0, 0), (1, 2)).cost == 3.0


def test_a_float_cell_given_as_a_generator_is_named_too():
    """The check reads the coordinates once: a generator is not consumed before its type is seen."""
    with pytest.raises(CellError, match=r"the reference searches take cells as tuples of int; pass \(1, 2\)"):
        astar(GridGraph(np.zeros((4, 5), bool), 4), (c for c in (1.0, 2.0)), (3, 4))
