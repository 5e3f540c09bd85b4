"""DroneSetup and its checks: every invalid entry is named next to its field, and blocks planning."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

pytest.importorskip("ipywidgets")

from uavplan.errors import InvalidInputError
from uavplan.ui import DroneSetup, EnvironmentBuilder
from uavplan.ui.entries import DroneEntry, check_entries, parse_cell
from uavplan.world.rooms import DroneTask
from uavplan.world.voxel_map import VoxelMap

ROOM = VoxelMap.from_voxels((6, 6, 4), [(1, 1, 0), (2, 2, 1)], 0.5)


def field_message(setup, row, field):
    return setup.rows[row].messages[field].value


def test_defaults_are_the_thesis_pads_and_emulator_addresses():
    setup = DroneSetup(ROOM, drones=4)
    assert setup.valid
    assert [(t.id, t.start_cell, t.goal_cell) for t in setup.tasks()] == [
        (1, (0, 0), (5, 0)), (2, (0, 2), (5, 2)), (3, (0, 3), (5, 3)), (4, (0, 5), (5, 5))]
    assert setup.hosts() == {1: "127.0.0.11", 2: "127.0.0.12", 3: "127.0.0.13", 4: "127.0.0.14"}


@pytest.mark.parametrize(("field", "text", "message"), [
    ("start", "6, 0", "(6, 0) is outside the floor: i in 0..5, j in 0..5"),
    ("start", "-1, 2", "(-1, 2) is outside the floor"),
    ("goal", "1, 1", "(1, 1) is on a block"),
    ("start", "one, two", "not a floor cell: 'one, two'"),
    ("goal", "5, 2", "(5, 2) is also drone 2's goal pad"),
    ("goal", "0, 0", "(0, 0) is the drone's own start pad"),
    ("host", "192.168.100", "'192.168.100' is not an IPv4 address"),
    ("host", "127.0.0.12", "127.0.0.12 is also drone 2's address"),
    ("id", "2", "drone id 2 is also the id of row 2"),
    ("id", " ", "give the drone a number or a name"),
])
def test_each_kind_of_error_is_shown_next_to_its_field_and_blocks_the_tasks(field, text, message):
    setup = DroneSetup(ROOM, drones=3)
    setup.set(0, field, text)
    assert not setup.valid
    assert message in setup.errors[(0, field)]
    assert message in field_message(setup, 0, field).replace("&#x27;", "'")
    assert setup.rows[0].inputs[field].layout.border  # the field is outlined
    with pytest.raises(InvalidInputError, match="not valid"):
        setup.tasks()
    assert any(line.startswith("row 1") and f"{field}: " in line for line in setup.messages())


def test_a_shared_pad_marks_both_drones():
    setup = DroneSetup(ROOM, drones=3)
    setup.set(2, "start", "5, 0")  # drone 1's goal
    assert setup.errors == {(0, "goal"): "(5, 0) is also drone 3's start pad",
                            (2, "start"): "(5, 0) is also drone 1's goal pad"}
    setup.set(2, "start", "0, 4")
    assert setup.valid and field_message(setup, 0, "goal") == "" and field_message(setup, 2, "start") == ""


def test_fixing_the_entry_clears_the_error():
    setup = DroneSetup(ROOM, drones=2)
    setup.set(1, "start", "9, 9")
    assert setup.errors.keys() == {(1, "start")}
    setup.set(1, "start", "(0, 4)")
    assert setup.valid and setup.tasks()[1].start_cell == (0, 4)


def test_coordinates_are_never_run_as_code(tmp_path):
    marker = tmp_path / "ran"
    setup = DroneSetup(ROOM, drones=1)
    setup.set(0, "start", f"__import__('pathlib').Path({str(marker)!r}).touch()")
    setup.set(0, "goal", "(lambda: 1)(), 2")
    assert not marker.exists()
    assert "not a floor cell" in setup.errors[(0, "start")] and "not a floor cell" in setup.errors[(0, "goal")]


@given(st.integers(-10**5, 10**5), st.integers(-10**5, 10**5),
       st.sampled_from(["{}, {}", "({}, {})", "[{},{}]", "  {}   {} ", "({} {})"]))
def test_parse_cell_reads_back_any_pair_of_integers(i, j, form):
    assert parse_cell(form.format(i, j)) == (i, j)


@given(st.text(max_size=30))
def test_check_entries_answers_any_text_with_messages_not_exceptions(text):
    rows = [DroneEntry(text, text, text, text), DroneEntry("2", "0, 1", "5, 1", "127.0.0.12")]
    errors = check_entries(rows, ROOM)
    assert all(isinstance(m, str) and m for m in errors.values())
    assert all(row in (0, 1) for row, _ in errors)


def test_the_builder_room_is_checked_again_after_each_edit_and_shows_the_pads():
    builder = EnvironmentBuilder((3.0, 3.0, 2.0), 0.5, preview=False)
    setup = DroneSetup(builder, drones=2)
    assert setup.valid and builder.drones == tuple(setup.tasks())
    assert builder.grid._pads == {(0, 0): "start", (5, 0): "goal", (0, 5): "start", (5, 5): "goal"}
    builder.toggle(5, 5)  # a block on drone 2's goal pad
    assert setup.errors == {(1, "goal"): "(5, 5) is on a block"}
    assert builder.drones == ()  # an invalid setup saves no drones with the room
    builder.undo()
    assert setup.valid


def test_adding_and_removing_drones():
    setup = DroneSetup(ROOM, drones=[DroneTask("a", (0, 0), (5, 0))])
    setup.add_drone(start="0, 3", goal="5, 3")
    assert [r.entry for r in setup.rows][1] == DroneEntry("2", "0, 3", "5, 3", "127.0.0.12")
    assert setup.valid
    setup.add_drone()  # empty pads
    assert setup.errors.keys() == {(2, "start"), (2, "goal")}
    setup.remove_drone()
    assert setup.valid and len(setup.tasks()) == 2
    setup.remove_drone()
    setup.remove_drone()
    assert not setup.valid and setup.messages() == ["add at least one drone"]
    with pytest.raises(InvalidInputError):
        setup.remove_drone()


def test_host_checks_can_be_turned_off_for_planning_only():
    setup = DroneSetup(ROOM, drones=2, hosts=["", ""], check_hosts=False)
    assert setup.valid
    with pytest.raises(InvalidInputError, match="check_hosts"):
        setup.hosts()
