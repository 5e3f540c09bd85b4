"""Hand-checked decompositions of degenerate rooms, the planner's errors and results, and lift."""

from __future__ import annotations

import math

import networkx as nx
import numpy as np
import pytest

from uavplan.decompose import WORKSPACE, EdgeRef, lift, plan, roadmap, vertical_decomposition
from uavplan.errors import InvalidInputError
from uavplan.world.polygon_map import PolygonError, PolygonMap


def sides(d):
    return [(c.x_left, c.x_right, c.lower[0][1], c.lower[1][1], c.upper[0][1], c.upper[1][1]) for c in d.cells]


# -- degenerate rooms, worked out by hand ---------------------------------------------------
def test_axis_aligned_square_vertical_edges():
    d = vertical_decomposition(PolygonMap((0, 0, 3, 3), [[(1, 1), (2, 1), (2, 2), (1, 2)]]))
    assert sides(d) == [(0, 1, 0, 0, 3, 3), (1, 2, 0, 0, 1, 1), (1, 2, 2, 2, 3, 3), (2, 3, 0, 0, 3, 3)]
    assert [(b.left, b.right, b.x, b.y_low, b.y_high) for b in d.boundaries] == [
        (0, 1, 1, 0, 1), (0, 2, 1, 2, 3), (1, 3, 2, 0, 1), (2, 3, 2, 2, 3)]
    assert d.cells[1].upper_edge == EdgeRef(0, 0) and d.cells[1].lower_edge == EdgeRef(WORKSPACE, 0)


def test_triangles_with_a_vertical_edge_give_triangle_cells():
    # right triangle, vertical edge at x = 1 from y = 1 to 3, apex (3, 1)
    d = vertical_decomposition(PolygonMap((0, 0, 4, 4), [[(1, 1), (3, 1), (1, 3)]]))
    assert sides(d) == [(0, 1, 0, 0, 4, 4), (1, 3, 0, 0, 1, 1), (1, 3, 3, 1, 4, 4), (3, 4, 0, 0, 4, 4)]
    # a free triangle: the pocket of a notch opening to the right, between edges from (2, 2)
    notch = [(1, 1), (3, 1), (3, 1.5), (2, 2), (3, 2.5), (3, 3), (1, 3)]
    d = vertical_decomposition(PolygonMap((0, 0, 4, 4), [notch]))
    pocket = [c for c in d.cells if c.x_left == 2]
    assert len(pocket) == 1
    assert pocket[0].corners == ((2, 2), (3, 1.5), (3, 2.5), (2, 2))  # zero-length left side
    assert pocket[0].area == pytest.approx(0.5)
    assert [(b.left, b.right) for b in d.boundaries if b.x == 2] == []  # no adjacency through a point


def test_obstacle_on_the_floor_and_on_the_left_wall():
    room = PolygonMap((0, 0, 4, 3), [[(1, 0), (2, 0), (2, 1), (1, 1)], [(0, 2), (1, 2.5), (0, 3)]])
    d = vertical_decomposition(room)
    # the block on the floor leaves no cell of zero height under it; the wedge on the left wall
    # reaches the ceiling's corner, and the free triangle above it has a zero-length left side
    assert sides(d) == [(0, 1, 0, 0, 2, 2.5), (0, 1, 3, 2.5, 3, 3), (1, 2, 1, 1, 3, 3), (2, 4, 0, 0, 3, 3)]
    assert d.total_area() == pytest.approx(room.free_area())
    assert [(b.left, b.right, b.y_low, b.y_high) for b in d.boundaries] == [
        (0, 2, 1, 2.5), (1, 2, 2.5, 3), (2, 3, 1, 3)]


def test_vertex_touching_the_floor_pinches_the_room():
    room = PolygonMap((0, 0, 4, 2), [[(2, 0), (3, 2), (1, 2)]])  # touches floor and ceiling
    d = vertical_decomposition(room)
    # two triangles meet at the floor vertex (2, 0): no boundary there, the halves are apart
    assert len(d.cells) == 4 and [(b.left, b.right) for b in d.boundaries] == [(0, 1), (2, 3)]
    p = plan(room, (0.5, 1), (3.5, 1))
    assert not p.found and p.route == () and math.isinf(p.length)
    assert p.search.reason == "unreachable" and "cannot be reached" in p.search.message


def test_many_vertices_on_one_vertical_line():
    # three triangles pointing right with their left vertices on x = 1, and one on x = 1 from the right
    obstacles = [[(1, 1), (2, 1.5), (1, 2)], [(1, 3), (2, 3.5), (1, 4)], [(0.5, 5), (1, 5.5), (0.5, 6)]]
    room = PolygonMap((0, 0, 3, 7), obstacles)
    d = vertical_decomposition(room)
    at_one = sorted((b.y_low, b.y_high) for b in d.boundaries if b.x == 1)
    assert at_one == [(0, 1), (2, 3), (4, 5.5), (5.5, 7)]
    assert d.total_area() == pytest.approx(room.free_area())


def test_room_full_of_obstacle():
    room = PolygonMap((0, 0, 2, 2), [[(0, 0), (2, 0), (2, 2), (0, 2)]])
    assert vertical_decomposition(room).cells == ()
    with pytest.raises(PolygonError, match="inside obstacle 0"):
        plan(room, (1, 1), (0.5, 0.5))
    with pytest.raises(InvalidInputError, match="no width"):
        plan(room, (0, 1), (0, 0.5))


# -- the planner --------------------------------------------------------------------------------
THESIS_LIKE = PolygonMap((0, 0, 200, 200), [[(40, 40), (160, 40), (100, 150)]], unit="cm")


@pytest.mark.parametrize(("start", "goal", "message"), [
    ((100, 60), (180, 10), r"start \(100, 60\) cm is inside obstacle 0"),
    ((10, 180), (100, 60), r"goal \(100, 60\) cm is inside obstacle 0"),
    ((-5, 180), (180, 10), r"start \(-5, 180\) cm is outside the room"),
    ((10, 180), (180, 250), r"goal \(180, 250\) cm is outside the room"),
])
def test_start_or_goal_in_an_obstacle_or_outside(start, goal, message):
    with pytest.raises(InvalidInputError, match=message):
        plan(THESIS_LIKE, start, goal)


def test_bad_algorithm_and_foreign_cells():
    with pytest.raises(InvalidInputError, match="algorithm must be one of dijkstra, astar"):
        plan(THESIS_LIKE, (10, 180), (180, 10), algorithm="bfs")
    other = vertical_decomposition(PolygonMap((0, 0, 200, 200), [], unit="cm"))
    with pytest.raises(InvalidInputError, match="decomposition of this polygon_map"):
        plan(THESIS_LIKE, (10, 180), (180, 10), cells=other)


def test_goal_cut_off_by_a_wall_to_wall_obstacle_is_not_found():
    sealed = PolygonMap((0, 0, 6, 6), [[(0, 2), (6, 2), (6, 2.5), (0, 2.5)]])
    p = plan(sealed, (1, 4), (5, 1))
    assert not p.found and p.route == () and p.search.reason
    assert p.search.expanded  # the search ran over the start's side and stopped
    assert plan(sealed, (1, 4), (5, 5)).found


def test_route_matches_networkx_and_astar():
    d = vertical_decomposition(THESIS_LIKE)
    p = plan(THESIS_LIKE, (10, 180), (180, 10), cells=d)
    a = plan(THESIS_LIKE, (10, 180), (180, 10), cells=d, algorithm="astar")
    g = roadmap(d)
    assert p.graph.number_of_nodes() == g.number_of_nodes() + 2
    assert p.length == pytest.approx(nx.dijkstra_path_length(p.graph, (10.0, 180.0), (180.0, 10.0)))
    assert a.length == pytest.approx(p.length) and a.search.n_expanded <= p.search.n_expanded
    # the route goes round the triangle, never shorter than the straight line
    assert p.length > math.dist((10, 180), (180, 10))
    assert p.start_cells == (0,) and p.goal_cells == (len(d.cells) - 1,)


def test_start_and_goal_in_one_cell_fly_straight():
    p = plan(THESIS_LIKE, (5, 10), (30, 190))
    assert p.route == ((5.0, 10.0), (30.0, 190.0))
    assert p.length == pytest.approx(math.dist((5, 10), (30, 190)))
    same = plan(THESIS_LIKE, (5, 10), (5, 10))
    assert same.route == ((5.0, 10.0),) and same.length == 0


def test_start_on_a_shared_side_joins_both_cells():
    p = plan(THESIS_LIKE, (40, 20), (180, 10))  # on the boundary x = 40 below the triangle
    assert len(p.start_cells) == 2
    assert p.found and p.route[0] == (40.0, 20.0)


# -- lift -------------------------------------------------------------------------------------------
def test_lift_keeps_the_route_and_adds_one_height():
    route = plan(THESIS_LIKE, (10, 180), (180, 10)).route
    wp = lift(route, 100)
    assert wp.shape == (len(route), 3)
    assert np.array_equal(wp[:, :2], np.array(route)) and np.all(wp[:, 2] == 100)
    assert lift([], 1.0).shape == (0, 3)


@pytest.mark.parametrize(("route", "height", "message"), [
    ([(0, 0), (1, 1)], 0, "positive"), ([(0, 0), (1, 1)], float("nan"), "positive"),
    ([(0, 0), (1, 1)], "high", "number"), ([(0, 0, 0)], 1.0, "route must be"),
])
def test_lift_rejects_bad_input(route, height, message):
    with pytest.raises(InvalidInputError, match=message):
        lift(route, height)
