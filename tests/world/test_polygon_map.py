"""PolygonMap: what a map may hold, the errors that name the polygon and vertex, JSON and units."""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from shapely.geometry import Polygon

from uavplan.errors import InvalidInputError, MapFormatError
from uavplan.world.polygon_map import PolygonError, PolygonMap

ROOM = (0, 0, 10, 10)
SQUARE = [(1, 1), (3, 1), (3, 3), (1, 3)]


# -- what is accepted -----------------------------------------------------------------------
def test_vertex_order_and_closing_vertex_are_free():
    cw = PolygonMap(ROOM, [SQUARE[::-1]])
    closed = PolygonMap(ROOM, [[*SQUARE, SQUARE[0]]])
    assert cw.obstacles[0] == tuple((float(x), float(y)) for x, y in SQUARE[::-1])
    assert closed.obstacles[0] == tuple((float(x), float(y)) for x, y in SQUARE)
    assert cw.free_area() == closed.free_area() == 96.0


def test_obstacles_may_touch_the_walls():
    room = PolygonMap(ROOM, [[(0, 0), (4, 0), (0, 4)], [(10, 5), (8, 6), (10, 7)], [(4, 10), (6, 10), (5, 8)]])
    assert room.free_area() == pytest.approx(100 - 8 - 2 - 2)


def test_non_convex_and_collinear_vertices_are_accepted():
    u_shape = [(1, 1), (5, 1), (5, 4), (4, 4), (4, 2), (2, 2), (2, 4), (1, 4)]
    with_collinear = [(6, 6), (7, 6), (8, 6), (8, 8), (6, 8)]
    room = PolygonMap(ROOM, [u_shape, with_collinear])
    assert room.n_vertices == 13
    assert room.free_area() == pytest.approx(100 - Polygon(u_shape).area - 4)


# -- errors that name the polygon and the vertex ---------------------------------------------
def test_overlapping_obstacles_name_the_vertex_inside():
    with pytest.raises(PolygonError, match=r"obstacle 1, vertex 2 \(2, 2\) lies inside obstacle 0") as err:
        PolygonMap(ROOM, [SQUARE, [(5, 5), (6, 5), (2, 2)]])
    assert (err.value.polygon, err.value.vertex, err.value.other) == (1, 2, 0)
    assert isinstance(err.value, ValueError)


def test_crossing_obstacles_with_no_vertex_inside_name_an_edge():
    # a long thin bar crossing a square from side to side: no vertex of either is inside the other
    with pytest.raises(PolygonError, match=r"obstacle 0 and obstacle 1 overlap: the edge of obstacle 0") as err:
        PolygonMap(ROOM, [SQUARE, [(0.5, 1.9), (3.5, 1.9), (3.5, 2.1), (0.5, 2.1)]])
    assert err.value.polygon == 0 and err.value.other == 1 and err.value.vertex in (1, 3)


@pytest.mark.parametrize("other", [[(3, 1), (5, 1), (5, 3)], [(3, 2), (5, 1), (5, 3)], [(3, 0), (3, 4), (5, 2)]],
                         ids=["shared vertex", "vertex on edge", "shared edge"])
def test_touching_obstacles_are_refused(other):
    with pytest.raises(PolygonError, match=r"touches obstacle 1 .* must be apart") as err:
        PolygonMap(ROOM, [SQUARE, other])
    assert (err.value.polygon, err.value.other) == (0, 1)


def test_self_intersecting_obstacle_names_the_crossing_edge():
    bow_tie = [(1, 1), (3, 3), (3, 1), (1, 3)]  # edges 0 and 2 cross at (2, 2)
    with pytest.raises(PolygonError, match=r"obstacle 0 is not a simple polygon.*near \(2, 2\)") as err:
        PolygonMap(ROOM, [bow_tie])
    assert err.value.polygon == 0 and err.value.vertex in (0, 2)


def test_obstacle_outside_the_workspace_names_the_vertex():
    with pytest.raises(PolygonError, match=r"obstacle 1 \('lamp'\), vertex 1 \(11, 5\) m is outside") as err:
        PolygonMap(ROOM, [SQUARE, [(8, 5), (11, 5), (9, 7)]], names=("desk", "lamp"))
    assert (err.value.polygon, err.value.vertex) == (1, 1)


@pytest.mark.parametrize(("vertices", "message", "vertex"), [
    ([(1, 1), (2, 2)], "has 2 distinct vertices", None),
    ([(1, 1), (2, 1), (2, 1), (2, 2)], r"vertex 2 \(2, 1\) repeats vertex 1", 2),
    ([(1, 1), (2, 2), (3, 3)], "zero area", None),
    ([(1, 1), (2, float("nan")), (3, 1)], "vertex 1: .* not finite", 1),
    ([(1, 1), (2,), (3, 1)], r"vertex 1: \(2,\) is not a point", 1),
])
def test_degenerate_obstacles(vertices, message, vertex):
    with pytest.raises(PolygonError, match=message) as err:
        PolygonMap(ROOM, [SQUARE, vertices])
    assert err.value.polygon == 1 and err.value.vertex == vertex


@pytest.mark.parametrize("workspace", [(0, 0, 0, 5), (0, 5, 5, 0), (0, 0, float("inf"), 1), (1, 2, 3)])
def test_bad_workspace(workspace):
    with pytest.raises(InvalidInputError, match="workspace"):
        PolygonMap(workspace, [])


def test_bad_unit_and_names():
    with pytest.raises(InvalidInputError, match="unit must be one of m, cm, mm"):
        PolygonMap(ROOM, [], unit="ft")
    with pytest.raises(InvalidInputError, match="names has 2 entries for 1 obstacles"):
        PolygonMap(ROOM, [SQUARE], names=("a", "b"))


def test_points_outside_the_room_or_inside_an_obstacle():
    room = PolygonMap(ROOM, [SQUARE], names=("desk",))
    with pytest.raises(InvalidInputError, match=r"start \(11, 5\) m is outside the room \[0, 10\] x \[0, 10\]"):
        room.check_free_point((11, 5), "start")
    with pytest.raises(PolygonError, match=r"goal \(2, 2\) m is inside obstacle 0 \('desk'\)") as err:
        room.check_free_point((2, 2), "goal")
    assert err.value.polygon == 0
    assert room.check_free_point((3, 2), "on an edge") == (3.0, 2.0)
    assert room.check_free_point((0, 10)) == (0.0, 10.0)


# -- JSON and units ------------------------------------------------------------------------------
def test_json_round_trip(tmp_path):
    room = PolygonMap((0, 0, 200, 150), [SQUARE, [(50, 50), (80, 60), (60, 90)]], unit="cm", names=("", "desk"))
    path = tmp_path / "room.json"
    room.to_json(path)
    data = json.loads(path.read_text())
    assert data["unit"] == "cm" and data["obstacles"][1]["name"] == "desk"
    back = PolygonMap.from_json(path)
    assert (back.workspace, back.obstacles, back.unit, back.names) == (
        room.workspace, room.obstacles, room.unit, room.names)


def test_json_accepts_bare_vertex_lists():
    room = PolygonMap.from_dict({"format": "uavplan.polygon-map", "workspace": [0, 0, 4, 4],
                                 "obstacles": [[[1, 1], [2, 1], [2, 2]]]})
    assert room.unit == "m" and room.obstacles == (((1.0, 1.0), (2.0, 1.0), (2.0, 2.0)),)


@pytest.mark.parametrize(("patch", "field"), [
    ({"format": "other"}, "format"),
    ({"unit": "inch"}, "unit"),
    ({"workspace": [0, 0, 10]}, "workspace"),
    ({"obstacles": {"a": 1}}, "obstacles"),
    ({"obstacles": [[[1, 1], [2, 1], [2, 2]], {"vertices": [[1, 1], [2, "x"], [2, 2]]}]},
     "obstacles[1].vertices[1][1]"),
    ({"obstacles": [{"name": 3, "vertices": []}]}, "obstacles[0].name"),
])
def test_json_format_errors_name_file_and_field(tmp_path, patch, field):
    data = {"format": "uavplan.polygon-map", "version": 1, "unit": "m", "workspace": [0, 0, 10, 10], "obstacles": []}
    data.update(patch)
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(data))
    with pytest.raises(MapFormatError) as err:
        PolygonMap.from_json(path)
    assert err.value.field == field and err.value.path == str(path) and str(path) in str(err.value)


def test_json_geometry_errors_name_the_file(tmp_path):
    path = tmp_path / "overlap.json"
    PolygonMap(ROOM, [SQUARE]).to_json(path)
    data = json.loads(path.read_text())
    data["obstacles"].append({"vertices": [[2, 2], [5, 2], [5, 5]]})
    path.write_text(json.dumps(data))
    with pytest.raises(PolygonError, match=f"file {path}: obstacle 1, vertex 0 .* inside obstacle 0") as err:
        PolygonMap.from_json(path)
    assert (err.value.polygon, err.value.vertex) == (1, 0)
    path.write_text("{not json")
    with pytest.raises(MapFormatError, match="not valid JSON"):
        PolygonMap.from_json(path)


def test_unit_conversion_keeps_the_shape():
    room = PolygonMap((0, 0, 200, 200), [[(40, 40), (160, 40), (100, 150)]], unit="cm")
    m = room.to_unit("m")
    assert m.unit == "m" and m.workspace == (0, 0, 2, 2)
    assert np.allclose(m.obstacles[0], [(0.4, 0.4), (1.6, 0.4), (1.0, 1.5)])
    assert m.free_area() == pytest.approx(room.free_area() * 1e-4)
    assert np.allclose(room.to_unit("mm").to_unit("cm").obstacles[0], room.obstacles[0])


@given(st.integers(0, 2**32 - 1), st.integers(0, 30), st.integers(3, 12), st.booleans())
def test_random_rooms_are_valid_and_apart(seed, n, k, convex):
    room = PolygonMap.random(np.random.default_rng(seed), n, k, convex=convex)
    polys = room.obstacle_polygons()
    assert len(polys) == n and room.n_vertices == n * k
    assert all(p.is_valid for p in polys)
    if convex:
        assert all(p.convex_hull.area - p.area < 1e-9 for p in polys)
    assert all(polys[i].distance(polys[j]) > 0 for i in range(n) for j in range(i + 1, n))
