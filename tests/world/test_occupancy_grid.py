"""OccupancyGrid: rasterising polygons, coordinates, JSON with validation."""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from uavplan.errors import CellError, InvalidInputError, MapFormatError
from uavplan.world import OccupancyGrid


def _overlap_area(rect, cell):
    (ax0, ay0, ax1, ay1), (bx0, by0, bx1, by1) = rect, cell
    return max(0.0, min(ax1, bx1) - max(ax0, bx0)) * max(0.0, min(ay1, by1) - max(ay0, by0))


@given(
    rects=st.lists(st.tuples(st.integers(0, 19), st.integers(0, 19), st.integers(1, 8), st.integers(1, 8)),
                   max_size=5),
    cell=st.sampled_from([0.25, 0.5, 1.0, 0.3]),
)
def test_axis_aligned_obstacles_block_exactly_the_overlapped_cells(rects, cell):
    # an independent rasteriser for rectangles: blocked iff the overlap area is positive
    room = (0.0, 0.0, 6.0, 5.0)
    boxes = [(x * 0.25, y * 0.25, min(6.0, x * 0.25 + w * 0.25), min(5.0, y * 0.25 + h * 0.25))
             for x, y, w, h in rects]
    boxes = [b for b in boxes if b[2] > b[0] and b[3] > b[1]]
    polys = [[(x0, y0), (x1, y0), (x1, y1), (x0, y1)] for x0, y0, x1, y1 in boxes]
    grid = OccupancyGrid.from_polygons(room, polys, cell)
    rows, cols = grid.shape
    assert cols == int(np.ceil(6.0 / cell - 1e-9)) and rows == int(np.ceil(5.0 / cell - 1e-9))
    for (r, c), value in np.ndenumerate(grid.blocked):
        x0, y0 = c * cell, (rows - 1 - r) * cell  # anchored at the lower-left corner
        cbox = (x0, y0, x0 + cell, y0 + cell)
        outside = cbox[2] > 6.0 + 1e-9 or cbox[3] > 5.0 + 1e-9  # partial cells at the top and right
        expected = outside or any(_overlap_area(b, cbox) > 1e-12 for b in boxes)
        assert value == expected, (r, c)


def test_touching_a_cell_edge_does_not_block_it():
    grid = OccupancyGrid.from_polygons((0, 0, 4, 4), [[(1, 1), (2, 1), (2, 2), (1, 2)]], 1.0)
    assert grid.blocked.sum() == 1
    assert grid.blocked[grid.cell_at(1.5, 1.5)]


def test_triangle_blocks_cells_it_overlaps():
    grid = OccupancyGrid.from_polygons((0, 0, 3, 3), [[(0, 0), (3, 0), (0, 3)]], 1.0)
    # the hypotenuse x + y = 3 passes through corners; cells above it stay free
    assert grid.to_strings() == ["#..", "##.", "###"]


def test_cell_centre_and_cell_at_are_inverse():
    grid = OccupancyGrid(np.zeros((4, 7), bool), 0.5, origin=(1.0, -2.0))
    for cell in [(0, 0), (3, 6), (2, 5)]:
        assert grid.cell_at(*grid.cell_center(cell)) == cell
    assert grid.cell_center((3, 0)) == (1.25, -1.75)  # bottom-left cell
    with pytest.raises(CellError):
        grid.cell_at(0.0, 0.0)


def test_json_round_trip(tmp_path):
    rng = np.random.default_rng(3)
    grid = OccupancyGrid(rng.random((6, 9)) < 0.3, 0.2, origin=(0.5, 1.5))
    grid.to_json(tmp_path / "g.json")
    back = OccupancyGrid.from_json(tmp_path / "g.json")
    np.testing.assert_array_equal(back.blocked, grid.blocked)
    assert (back.cell_size, back.origin) == (0.2, (0.5, 1.5))


@pytest.mark.parametrize("mutate,field", [
    (lambda d: d.update(format="other"), "format"),
    (lambda d: d.update(rows=[]), "rows"),
    (lambda d: d.update(rows=["..", "..."]), "rows"),
    (lambda d: d.update(rows=[".x"]), "rows"),
    (lambda d: d.update(cell_size_m=-1), "cell_size_m"),
    (lambda d: d.update(cell_size_m="big"), "cell_size_m"),
    (lambda d: d.update(origin_m=[0]), "origin_m"),
])
def test_json_errors_name_file_and_field(tmp_path, mutate, field):
    data = OccupancyGrid(np.zeros((2, 2), bool), 1.0).to_dict()
    mutate(data)
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(data))
    with pytest.raises(MapFormatError) as err:
        OccupancyGrid.from_json(path)
    assert str(path) in str(err.value) and repr(field) in str(err.value)


def test_not_json(tmp_path):
    path = tmp_path / "x.json"
    path.write_text("{nope")
    with pytest.raises(MapFormatError, match="not valid JSON"):
        OccupancyGrid.from_json(path)


def test_bad_constructor_arguments():
    with pytest.raises(InvalidInputError):
        OccupancyGrid(np.zeros((3,), bool))
    with pytest.raises(InvalidInputError, match="cell_size"):
        OccupancyGrid(np.zeros((3, 3), bool), 0.0)
    with pytest.raises(InvalidInputError, match="obstacle 0"):
        OccupancyGrid.from_polygons((0, 0, 2, 2), [[(0, 0), (1, 1), (1, 0), (0, 1)]], 0.5)  # bow tie
