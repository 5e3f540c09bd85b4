"""Properties of the vertical decomposition, roadmap and planner, checked against shapely and a grid.

Rooms are drawn two ways:

* ``lattice_rooms``: every vertex on an integer lattice (then scaled by a random factor),
  obstacles convex or not, in either vertex order, inside boxes of at most 3 x 3 lattice
  units, some touching the walls; they share x coordinates and have vertical edges all
  the time. Two obstacles that do not touch are at least 1/sqrt(18) ~ 0.236 lattice units
  apart (the distance between lattice points and a line through lattice points with
  direction (a, b) is a multiple of 1/sqrt(a^2 + b^2), and edges are at most 3 sqrt 2
  long), and obstacles never touch each other (the map forbids it). So every gap in the
  free space is either zero (an obstacle on a wall) or at least 0.236 units wide, which a
  flood fill on cells of 1/24 unit (0.042) resolves: a passage of width w holds a
  4-connected chain of free cells once w > 2 sqrt 2 / 24 ~ 0.118, and a zero gap blocks
  the cells around it. That is how the connectivity test avoids the grid's ambiguity.
* ``general_rooms``: random star-shaped polygons in general position (no shared x).
"""

from __future__ import annotations

import math

import networkx as nx
import numpy as np
import pytest
import shapely
from hypothesis import given
from hypothesis import strategies as st
from scipy import ndimage
from shapely.geometry import LineString, Polygon, box

from uavplan.decompose import plan, roadmap, vertical_decomposition
from uavplan.world import OccupancyGrid
from uavplan.world.polygon_map import PolygonMap

FLOOD_CELLS_PER_UNIT = 24


def _shape(draw, x0: int, y0: int, w: int, h: int) -> list[tuple[int, int]]:
    kind = draw(st.sampled_from(["rectangle", "triangle", "L", "star"]))
    if kind == "rectangle":
        pts = [(x0, y0), (x0 + w, y0), (x0 + w, y0 + h), (x0, y0 + h)]
    elif kind == "triangle":
        lattice = [(x0 + i, y0 + j) for i in range(w + 1) for j in range(h + 1)]
        pts = draw(st.lists(st.sampled_from(lattice), min_size=3, max_size=3, unique=True))
    elif kind == "L" and w >= 2 and h >= 2:
        pts = [(0, 0), (w, 0), (w, 1), (1, 1), (1, h), (0, h)]
        fx, fy = draw(st.booleans()), draw(st.booleans())
        pts = [(x0 + (w - x if fx else x), y0 + (h - y if fy else y)) for x, y in pts]
    else:  # a random lattice polygon, star-shaped around the box's centre
        lattice = [(x0 + i, y0 + j) for i in range(w + 1) for j in range(h + 1)]
        pts = draw(st.lists(st.sampled_from(lattice), min_size=3, max_size=7, unique=True))
        cx, cy = x0 + w / 2 + 0.013, y0 + h / 2 + 0.007
        pts.sort(key=lambda p: math.atan2(p[1] - cy, p[0] - cx))
    if draw(st.booleans()):
        pts.reverse()
    return pts


@st.composite
def lattice_rooms(draw, max_obstacles: int = 7, scaled: bool = True) -> PolygonMap:
    width, height = draw(st.integers(4, 9)), draw(st.integers(4, 9))
    scale = draw(st.sampled_from([1.0, 0.37, 2.5, 0.1])) if scaled else 1.0
    accepted: list[Polygon] = []
    obstacles = []
    for _ in range(draw(st.integers(0, 2 * max_obstacles))):
        if len(obstacles) == max_obstacles:
            break
        w, h = draw(st.integers(1, 3)), draw(st.integers(1, 3))
        x0, y0 = draw(st.integers(0, width - w)), draw(st.integers(0, height - h))
        pts = _shape(draw, x0, y0, w, h)
        poly = Polygon(pts)
        if not poly.is_valid or poly.area == 0 or any(poly.intersects(q) for q in accepted):
            continue  # not simple, or it would touch an obstacle already placed
        accepted.append(poly)
        obstacles.append([(x * scale, y * scale) for x, y in pts])
    return PolygonMap((0.0, 0.0, width * scale, height * scale), obstacles)


@st.composite
def general_rooms(draw) -> PolygonMap:
    seed = draw(st.integers(0, 2**32 - 1))
    n = draw(st.integers(0, 9))
    vertices = draw(st.integers(3, 9))
    return PolygonMap.random(np.random.default_rng(seed), n, vertices, slot=draw(st.sampled_from([1.0, 3.3])),
                             convex=draw(st.booleans()))


rooms = st.one_of(lattice_rooms(), general_rooms())


def cell_polygon(c) -> Polygon:
    return Polygon(c.corners)


def room_scale(room: PolygonMap) -> float:
    return max(room.width, room.height)


# -- the cells ---------------------------------------------------------------------------------
@given(rooms)
def test_cells_tile_the_free_space(room):
    cells = vertical_decomposition(room)
    free = room.free_space()
    tol = 1e-9 * room_scale(room) ** 2
    polys = [cell_polygon(c) for c in cells.cells]
    assert all(p.area > 0 for p in polys)  # a triangle has a zero-length side but positive area
    assert [c.index for c in cells.cells] == list(range(len(polys)))
    # every cell lies in the workspace and outside every obstacle
    for p in polys:
        assert p.difference(free).area <= tol
    # interiors are pairwise disjoint
    tree = shapely.STRtree(polys)
    for i, k in tree.query(polys, predicate="intersects").T:
        if i < k:
            assert polys[i].intersection(polys[k]).area <= tol
    # the areas add up to the free area, and together they cover it
    assert math.isclose(sum(p.area for p in polys), free.area, rel_tol=1e-9, abs_tol=tol)
    if polys:
        assert free.difference(shapely.union_all(polys)).area <= 1e-7 * room_scale(room) ** 2


@given(rooms)
def test_cells_are_numbered_left_to_right_with_vertical_sides(room):
    cells = vertical_decomposition(room).cells
    keys = [(c.x_left, c.lower[0][1]) for c in cells]
    assert keys == sorted(keys)
    for c in cells:
        assert c.x_left < c.x_right
        assert c.lower[0][0] == c.upper[0][0] == c.x_left and c.lower[1][0] == c.upper[1][0] == c.x_right
        assert c.lower[0][1] <= c.upper[0][1] and c.lower[1][1] <= c.upper[1][1]


@given(rooms)
def test_boundaries_are_exactly_the_shared_vertical_sides(room):
    d = vertical_decomposition(room)
    polys = [cell_polygon(c) for c in d.cells]
    tol = 1e-9 * room_scale(room)
    listed = {}
    for b in d.boundaries:
        assert b.length > 0
        assert d.cells[b.left].x_right == b.x == d.cells[b.right].x_left
        seg = LineString([(b.x, b.y_low), (b.x, b.y_high)])
        shared = polys[b.left].intersection(polys[b.right])
        assert abs(shared.length - seg.length) <= tol and shared.hausdorff_distance(seg) <= tol
        listed[(b.left, b.right)] = b
    assert len(listed) == len(d.boundaries)  # no pair twice
    # every pair of cells whose closures share a segment of positive length is listed
    tree = shapely.STRtree(polys)
    for i, k in tree.query(polys, predicate="intersects").T:
        if i < k:
            shared = polys[i].intersection(polys[k])
            if shared.length > tol:
                assert (i, k) in listed or (k, i) in listed


# -- the roadmap ----------------------------------------------------------------------------
@given(rooms)
def test_roadmap_joins_centres_to_boundary_midpoints(room):
    d = vertical_decomposition(room)
    g = roadmap(d)
    assert g.number_of_nodes() == len(d.cells) + len(d.boundaries)
    assert g.number_of_edges() == 2 * len(d.boundaries)
    free = room.free_space().buffer(1e-9 * room_scale(room))
    for u, v, w in g.edges(data="weight"):
        assert math.isclose(w, math.dist(u, v))
        assert free.covers(LineString([u, v]))
    for c in d.cells:
        assert cell_polygon(c).contains(shapely.Point(c.centre))
        assert g.nodes[c.centre] == {"kind": "centre", "cell": c.index}


def _free_grid_labels(room: PolygonMap):
    """A flood fill of the free grid cells of a lattice room (lattice unit 1)."""
    grid = OccupancyGrid.from_polygons(room.workspace, room.obstacles, 1 / FLOOD_CELLS_PER_UNIT)
    labels, _ = ndimage.label(grid.free)  # 4-connected
    return grid, labels


def _cells_of_grid_centres(d, grid) -> np.ndarray:
    """Index of a trapezoid containing each grid cell's centre, -1 if none (vectorised)."""
    rows, cols = grid.shape
    xs = grid.origin[0] + (np.arange(cols) + 0.5) * grid.cell_size
    ys = grid.origin[1] + (rows - np.arange(rows) - 0.5) * grid.cell_size
    X, Y = np.meshgrid(xs, ys)
    owner = np.full(grid.shape, -1)
    for c in d.cells:
        (xl, yll), (xr, ylr) = c.lower
        (_, yul), (_, yur) = c.upper
        t = (X - xl) / (xr - xl)
        inside = (X >= xl) & (X <= xr) & (Y >= yll + t * (ylr - yll)) & (Y <= yul + t * (yur - yul))
        owner[inside & (owner < 0)] = c.index
    return owner


@given(lattice_rooms(scaled=False), st.data())
def test_roadmap_connects_exactly_what_the_free_space_connects(room, data):
    """Roadmap components and flood-fill components partition the free grid cells the same way."""
    d = vertical_decomposition(room)
    g = roadmap(d)
    component = {}
    for k, nodes in enumerate(nx.connected_components(g)):
        for node in nodes:
            if g.nodes[node]["kind"] == "centre":
                component[g.nodes[node]["cell"]] = k
    grid, labels = _free_grid_labels(room)
    owner = _cells_of_grid_centres(d, grid)
    free = labels > 0
    assert (owner[free] >= 0).all()  # every free grid cell's centre is in some trapezoid
    road = np.full(grid.shape, -1)
    road[free] = [component[c] for c in owner[free]]
    pairs = set(zip(labels[free].tolist(), road[free].tolist()))
    # a bijection between grid regions and roadmap components
    assert len({a for a, _ in pairs}) == len(pairs) == len({b for _, b in pairs})
    assert len(pairs) == len(set(component.values()))  # no roadmap component without free cells
    # and plan() agrees on two free points drawn at random
    cells_free = np.argwhere(free)
    if len(cells_free):
        a = tuple(cells_free[data.draw(st.integers(0, len(cells_free) - 1))])
        b = tuple(cells_free[data.draw(st.integers(0, len(cells_free) - 1))])
        p = plan(room, grid.cell_center(a), grid.cell_center(b), cells=d)
        assert p.found == (labels[a] == labels[b])
        if not p.found:
            assert p.route == () and p.search.reason


# -- routes ------------------------------------------------------------------------------------
def _free_point(room: PolygonMap, data) -> tuple[float, float]:
    polys = room.obstacle_polygons()
    while True:
        x = data.draw(st.floats(room.workspace[0], room.workspace[2]))
        y = data.draw(st.floats(room.workspace[1], room.workspace[3]))
        if not any(shapely.contains_xy(p, x, y) for p in polys):
            return (x, y)


@given(rooms, st.data())
def test_routes_are_collision_free_and_shortest_on_the_roadmap(room, data):
    if room.free_area() == 0:
        return
    start, goal = _free_point(room, data), _free_point(room, data)
    d = vertical_decomposition(room)
    if not d.locate(start) or not d.locate(goal):
        return  # a point on an obstacle edge lying along a wall: rejected, see test_decompose_plan
    dij = plan(room, start, goal, cells=d)
    ast = plan(room, start, goal, cells=d, algorithm="astar")
    assert dij.found == ast.found == nx.has_path(dij.graph, start, goal)
    if not dij.found:
        return
    # the package's Dijkstra agrees with networkx on the same graph, and A* with both
    expected = nx.dijkstra_path_length(dij.graph, start, goal)
    assert math.isclose(dij.length, expected, rel_tol=1e-12)
    assert math.isclose(ast.length, expected, rel_tol=1e-12)
    route = np.array(dij.route)
    assert tuple(route[0]) == start and tuple(route[-1]) == goal
    assert math.isclose(np.hypot(*np.diff(route, axis=0).T).sum(), dij.length, rel_tol=1e-12)
    free = room.free_space()
    for a, b in zip(dij.route, dij.route[1:]):
        seg = LineString([a, b])
        assert seg.difference(free).length <= 1e-9 * room_scale(room)


@pytest.mark.parametrize("scale", [1.0, 0.01])
def test_empty_room_is_one_cell(scale):
    room = PolygonMap((0, 0, 3 * scale, 2 * scale), [])
    d = vertical_decomposition(room)
    assert len(d.cells) == 1 and d.boundaries == ()
    assert d.cells[0].corners == ((0, 0), (3 * scale, 0), (3 * scale, 2 * scale), (0, 2 * scale))
    assert box(0, 0, 3 * scale, 2 * scale).area == pytest.approx(d.total_area())
