"""EnvironmentBuilder through its Python API and through the mouse messages a browser sends."""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

pytest.importorskip("ipywidgets")
pytest.importorskip("ipympl")

from uavplan.errors import InvalidInputError, MapFormatError
from uavplan.ui import EnvironmentBuilder
from uavplan.ui.grid_canvas import BELOW, BLOCK, FREE, PALETTE
from uavplan.world.rooms import DroneTask, Room
from uavplan.world.voxel_map import VoxelMap


def make(size=(3.0, 3.0, 2.0), voxel=0.5, **kw):
    return EnvironmentBuilder(size, voxel, preview=False, **kw)


def test_a_browser_click_adds_the_block_under_the_pointer_and_a_second_click_removes_it():
    b = make()
    b.layer = 2
    b.grid.send_mouse("button_press", (4, 1))
    b.grid.send_mouse("button_release", (4, 1))
    assert b.voxel_map.occupied_voxels() == [(4, 1, 2)]
    b.grid.send_mouse("button_press", (4, 1))
    b.grid.send_mouse("button_release", (4, 1))
    assert b.voxel_map.occupied_voxels() == []


def test_every_cell_centre_maps_back_to_its_cell_in_a_20_by_20_layer():
    b = make((10.0, 10.0, 4.0))
    assert b.shape == (20, 20, 8)
    for i in range(20):
        for j in range(20):
            x, y_top = b.grid.cell_centre_px((i, j))
            assert b.grid.cell_at_logical(x, b.grid.height_px - y_top) == (i, j)


def test_a_drag_paints_every_cell_it_crosses_as_one_undo_step_and_then_erases():
    b = make()
    path = [(0, 3), (1, 3), (2, 3), (2, 4)]
    b.grid.send_mouse("button_press", path[0])
    for cell in path[1:]:
        b.grid.send_mouse("motion_notify", cell)
    b.grid.send_mouse("button_release", path[-1])
    assert sorted(b.voxel_map.occupied_voxels()) == sorted((i, j, 0) for i, j in path)
    # a stroke that starts on a block removes blocks, and leaves free cells free
    b.grid.send_mouse("button_press", (1, 3))
    b.grid.send_mouse("motion_notify", (1, 4))
    b.grid.send_mouse("motion_notify", (2, 4))
    b.grid.send_mouse("button_release", (2, 4))
    assert sorted(b.voxel_map.occupied_voxels()) == [(0, 3, 0), (2, 3, 0)]
    b.undo()
    assert len(b.voxel_map.occupied_voxels()) == 4
    b.undo()
    assert b.voxel_map.occupied_voxels() == []
    with pytest.raises(InvalidInputError, match="nothing to undo"):
        b.undo()


def test_moving_without_the_button_held_paints_nothing():
    b = make()
    b.grid.send_mouse("motion_notify", (1, 1))
    b.grid.send_mouse("motion_notify", (2, 2))
    assert b.voxel_map.occupied_voxels() == []


def test_the_column_brush_edits_every_layer_of_the_cell():
    b = make()
    b.brush.value = "column"
    b.toggle(3, 2)
    assert b.voxel_map.occupied_voxels() == [(3, 2, k) for k in range(4)]
    b.toggle(3, 2)
    assert b.voxel_map.occupied_voxels() == []


def test_the_grid_shows_the_current_layer_and_what_is_below_it():
    b = make()
    b.paint([(1, 1), (2, 2)], layer=0)
    b.paint([(2, 2), (3, 3)], layer=1)
    b.layer = 1
    expected = np.zeros((6, 6), np.uint8)
    expected[1, 1] = BELOW  # free on layer 1, a block below
    expected[2, 2] = BLOCK
    expected[3, 3] = BLOCK
    assert np.array_equal(b.grid.codes, expected)
    b.layer = 0
    assert {tuple(c) for c in np.argwhere(b.grid.codes == BLOCK)} == {(1, 1), (2, 2)}
    assert not np.any(b.grid.codes == BELOW)


@pytest.mark.parametrize("scale", [1.0, 2.0])
def test_the_image_has_the_block_colour_exactly_at_the_blocked_cells(scale):
    b = make()
    cells = {(0, 0), (5, 5), (2, 4)}
    b.paint(cells)
    img = b.grid.compose(b.grid.codes, scale)
    cp = round(b.grid.cell_px * scale)
    for i in range(6):
        for j in range(6):
            pixel = tuple(img[int((j + 0.5) * cp), int((i + 0.5) * cp)])  # rows count from the bottom
            assert pixel == (PALETTE[BLOCK] if (i, j) in cells else PALETTE[FREE])


# a model of the builder: the occupancy array and a stack of earlier arrays
ops = st.lists(st.one_of(
    st.tuples(st.just("toggle"), st.integers(0, 4), st.integers(0, 3), st.integers(0, 2), st.booleans()),
    st.tuples(st.just("paint"), st.lists(st.tuples(st.integers(0, 4), st.integers(0, 3)), min_size=1, max_size=5),
              st.integers(0, 2), st.booleans()),
    st.tuples(st.just("clear"), st.one_of(st.none(), st.integers(0, 2))),
    st.tuples(st.just("undo")),
), max_size=25)


@settings(max_examples=40)
@given(ops)
def test_any_sequence_of_edits_matches_a_plain_model(sequence):
    b = make((2.5, 2.0, 1.5))
    model = np.zeros((5, 4, 3), bool)
    history = []
    for op in sequence:
        before = model.copy()
        if op[0] == "toggle":
            _, i, j, k, column = op
            b.toggle(i, j, layer=k, column=column)
            target = (i, j, slice(None)) if column else (i, j, k)
            model[target] = not before[i, j, k]
        elif op[0] == "paint":
            _, cells, k, value = op
            b.paint(cells, value, layer=k)
            for i, j in cells:
                model[i, j, k] = value
        elif op[0] == "clear":
            b.clear(layer=op[1])
            if op[1] is None:
                model[:] = False
            else:
                model[:, :, op[1]] = False
        else:
            if not history:
                with pytest.raises(InvalidInputError):
                    b.undo()
                continue
            b.undo()
            model = history.pop()
            continue
        if not np.array_equal(before, model):
            history.append(before)
        assert np.array_equal(b.voxel_map.blocked, model)
    assert np.array_equal(b.voxel_map.blocked, model)


def test_listeners_hear_finished_edits_only():
    b = make()
    heard = []
    b.on_change(lambda builder: heard.append(int(builder.voxel_map.blocked.sum())))
    b.press((0, 0))
    b.drag((1, 0))
    assert heard == []  # mid-stroke
    b.release()
    b.toggle(0, 0)  # removes one
    b.clear()
    assert heard == [2, 1, 0]


def test_save_writes_a_room_file_that_the_project_reads_back(tmp_path):
    b = make(name="lab")
    b.paint([(1, 1), (1, 2)], layer=0)
    b.paint([(4, 4)], layer=3)
    b.drones = (DroneTask(1, (0, 0), (5, 0)),)
    out = b.save(tmp_path / "lab.json")
    room = Room.load(out)
    assert json.loads(out.read_text())["format"] == "uavplan.room"
    assert room.name == "lab" and room.drones == (DroneTask(1, (0, 0), (5, 0)),)
    assert sorted(room.voxel_map.occupied_voxels()) == [(1, 1, 0), (1, 2, 0), (4, 4, 3)]
    other = make()
    other.load(out)
    assert np.array_equal(other.voxel_map.blocked, b.voxel_map.blocked)
    assert other.loaded_drones == room.drones and other.name == "lab"
    other.undo()  # loading is one undo step
    assert other.voxel_map.occupied_voxels() == []


def test_loading_a_voxel_map_file_and_a_thesis_room(tmp_path):
    vm = VoxelMap.from_voxels((4, 2, 2), [(3, 1, 1)], 0.25, name="small")
    vm.to_json(tmp_path / "small.json")
    b = make()
    b.load(tmp_path / "small.json")
    assert b.shape == (4, 2, 2) and b.voxel_map.voxel_size == 0.25
    assert b.voxel_map.occupied_voxels() == [(3, 1, 1)]
    assert b.layer_slider.max == 1 and b.grid.nx == 4 and b.grid.ny == 2


def test_a_bad_file_is_an_error_naming_it_and_the_load_button_shows_it(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"format": "something-else"}))
    b = make()
    with pytest.raises(MapFormatError, match=r"bad\.json"):
        b.load(bad)
    b.path_input.value = str(tmp_path / "missing.json")
    b.load_button.click()
    assert "missing.json" in b.file_message.value and "not found" in b.file_message.value
    assert b.voxel_map.occupied_voxels() == []


def test_resizing_keeps_blocks_in_place_in_metres():
    b = make()
    b.paint([(0, 0), (5, 5)], layer=0)
    b.paint([(2, 3)], layer=3)
    b.resize((2.0, 3.0, 2.0))  # same voxels: what is beyond x = 2 m goes
    assert b.shape == (4, 6, 4)
    assert b.voxel_map.occupied_voxels() == [(0, 0, 0), (2, 3, 3)]
    b.resize((2.0, 3.0, 2.0), 0.25)  # finer voxels: each block becomes 2 x 2 x 2
    assert b.shape == (8, 12, 8)
    expected = np.zeros((4, 6, 4), bool)
    expected[0, 0, 0] = expected[2, 3, 3] = True
    assert np.array_equal(b.voxel_map.blocked, np.kron(expected, np.ones((2, 2, 2), bool)))
    b.undo()
    assert b.shape == (4, 6, 4) and b.voxel_map.voxel_size == 0.5


def test_the_size_fields_refuse_a_room_that_is_not_whole_voxels():
    b = make()
    b.size_inputs[0].value = 3.2
    b.apply_button.click()
    assert "whole number of voxels" in b.size_message.value
    assert b.shape == (6, 6, 4)
    b.size_inputs[0].value = 10.0
    b.size_inputs[1].value = 10.0
    b.size_inputs[2].value = 4.0
    b.apply_button.click()
    assert b.shape == (20, 20, 8) and b.grid.nx == 20


def test_bad_edits_are_errors_naming_the_cell_or_layer():
    b = make()
    with pytest.raises(InvalidInputError, match=r"\(6, 0\) is outside the 6 x 6 layer"):
        b.toggle(6, 0)
    with pytest.raises(InvalidInputError, match=r"layer 4 is not in 0\.\.3"):
        b.layer = 4
    with pytest.raises(InvalidInputError, match="at most 64"):
        make((40.0, 1.0, 1.0))


def test_the_3d_view_follows_the_edits():
    b = EnvironmentBuilder((2.0, 2.0, 1.0), 0.5)
    b.toggle(1, 1)
    b.flush_preview()
    assert b._preview_axes.get_title().endswith("1 blocks")
    b.paint([(0, 0), (3, 3)])
    assert b._preview_axes.get_title().endswith("3 blocks")
