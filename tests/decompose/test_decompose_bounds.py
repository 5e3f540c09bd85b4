"""How many cells the vertical decomposition makes, against the bounds of the textbooks.

* de Berg, Cheong, van Kreveld, Overmars, *Computational Geometry* (3rd ed., 2008),
  Lemma 6.2: the trapezoidal map of n non-crossing segments inside a bounding rectangle
  has at most 3n + 1 trapezoids. Our workspace is that rectangle and the n obstacle edges
  (n = number of obstacle vertices) are the segments; the map's extensions from every
  endpoint include ours (we do not extend into obstacles), so each of our free cells is a
  union of its trapezoids: at most 3n + 1 cells.
* The sharper count (LaValle, *Planning Algorithms*, 2006, §6.2.2, gives O(n)): each
  vertical extension either splits a region or, once per obstacle that touches no wall,
  cuts a hole open, so cells = 1 + (extensions) - h. An obstacle of k vertices has k + 2
  extensions when no two vertices share an x (its regular vertices one each, its convex
  x-extreme vertices two, its reflex x-extreme vertices none, and the convex extremes
  outnumber the reflex ones by two). Hence, for h obstacles none of which touches a wall,
  at most n + h + 1 cells, with equality in general position; shared x coordinates and
  vertical edges merge extensions and only lower the count. (The ``n + 1`` sometimes quoted
  is too low: one triangle in a room gives 5 cells.)
"""

from __future__ import annotations

from hypothesis import given
from shapely.geometry import box

from tests.decompose.test_decompose_properties import general_rooms, lattice_rooms
from uavplan.decompose import vertical_decomposition
from uavplan.world.polygon_map import PolygonMap


def _touches_a_wall(room: PolygonMap) -> bool:
    walls = box(*room.workspace).exterior
    return any(p.intersects(walls) for p in room.obstacle_polygons())


@given(general_rooms())
def test_general_position_gives_exactly_n_plus_h_plus_1_cells(room):
    assert len(vertical_decomposition(room).cells) == room.n_vertices + len(room.obstacles) + 1


@given(lattice_rooms())
def test_degenerate_rooms_stay_within_the_bounds(room):
    n, h = room.n_vertices, len(room.obstacles)
    cells = len(vertical_decomposition(room).cells)
    assert cells <= 3 * n + 1  # de Berg et al., Lemma 6.2
    if not _touches_a_wall(room):
        assert cells <= n + h + 1


def test_one_triangle_gives_five_cells_not_four():
    # x = 1: up and down; x = 2: up only (the top vertex); x = 3: up and down
    room = PolygonMap((0, 0, 4, 4), [[(1, 1), (3, 1.2), (2, 3)]])
    assert len(vertical_decomposition(room).cells) == 5 == room.n_vertices + 2


def test_shared_x_merges_extensions():
    # two squares one above the other, with the same x range: 5 cells (a general-position
    # room of 8 vertices and 2 obstacles would have 11)
    room = PolygonMap((0, 0, 3, 5), [[(1, 1), (2, 1), (2, 2), (1, 2)], [(1, 3), (2, 3), (2, 4), (1, 4)]])
    d = vertical_decomposition(room)
    assert len(d.cells) == 5
    assert [(c.x_left, c.x_right) for c in d.cells] == [(0, 1), (1, 2), (1, 2), (1, 2), (2, 3)]
    assert sorted((b.left, b.right, b.y_low, b.y_high) for b in d.boundaries) == [
        (0, 1, 0, 1), (0, 2, 2, 3), (0, 3, 4, 5), (1, 4, 0, 1), (2, 4, 2, 3), (3, 4, 4, 5)]
