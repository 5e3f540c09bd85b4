"""Fuzzing ``uavplan fly`` with malformed plan files and bad options: every one is refused with exit 2 and
one stderr line naming the file or the option, no traceback, and no event folder made."""

from __future__ import annotations

import copy
import json
import tempfile
from pathlib import Path

import pytest
from hypothesis import example, given
from hypothesis import strategies as st

from tests.cli_harness import assert_clean_rejection
from uavplan.data import path
from uavplan.fleet import plan_fleet
from uavplan.fleet.plan_file import plan_to_dict
from uavplan.tello.registry import open_objects
from uavplan.tello.testing import LoopbackGuard
from uavplan.world.rooms import Room

ROOM_FILE = path("environments", "thesis-1.json")
_room = Room.load(ROOM_FILE)
BASE = plan_to_dict(plan_fleet(_room.voxel_map, _room.drones, "tello"), room_file=ROOM_FILE)
N_DRONES = len(BASE["drones"])

#: values wrong for every field they replace below (none of those fields is a string or nullable)
BAD_VALUES = [None, "1.0", "NaN", "Infinity", "-inf", True, [], {}, [[1]], {"value": 1}, 1e300, -1e300, 10 ** 400,
              "", "\x00\xff"]
#: paths of numbers, cells and lists that a plan must have right
DRONE_FIELDS = ["start_cell", "goal_cell", "route_voxels", "waypoints_m", "length_m", "climb_m", "cruise_m",
                "descent_m", "node_count_length_m", "moves", "predicted_time_s", "id", "status"]
OTHER_PATHS = [("room", "voxel_size_m"), ("room", "shape"), ("room", "origin_m"), ("room", "origin_m", 0),
               ("room", "shape", 2), ("limits", "takeoff_height_m"), ("limits", "min_height_m"),
               ("limits", "connectivity"), ("limits", "support_below"), ("connectivity",), ("drones",), ("order",),
               ("version",), ("format",), ("room",), ("limits",), ("strategy",)]
REQUIRED = [("format",), ("version",), ("room",), ("limits",), ("drones",), ("order",), ("room", "shape"),
            ("room", "voxel_size_m"), ("room", "origin_m"), ("limits", "takeoff_height_m")]


def _set(data, where, value, delete=False):
    target = data
    for key in where[:-1]:
        target = target[key]
    if delete:
        del target[where[-1]]
    else:
        target[where[-1]] = value


def _deep(levels: int) -> str:
    return "[" * levels + "]" * levels


@st.composite
def malformed_plans(draw):
    """(file content as bytes or None for a folder, what was done) of a plan file ``fly`` must refuse."""
    data = copy.deepcopy(BASE)
    kind = draw(st.sampled_from(["value", "drone_value", "missing", "drone_missing", "extra", "nesting", "voxel",
                                 "waypoint", "number", "duplicate", "text", "folder", "garbage"]))
    n = draw(st.integers(0, N_DRONES - 1))
    drone = data["drones"][n]
    if kind == "value":
        _set(data, draw(st.sampled_from(OTHER_PATHS)), draw(st.sampled_from(BAD_VALUES)))
    elif kind == "drone_value":
        field = draw(st.sampled_from(DRONE_FIELDS))
        value = draw(st.sampled_from(BAD_VALUES))
        if field == "id" and isinstance(value, str) and value:
            value = [value]  # a text id is allowed: make it a wrong type
        drone[field] = value
    elif kind == "missing":
        _set(data, draw(st.sampled_from(REQUIRED)), None, delete=True)
    elif kind == "drone_missing":
        del drone[draw(st.sampled_from(DRONE_FIELDS))]
    elif kind == "extra":
        where = draw(st.sampled_from([data, data["room"], data["limits"], drone]))
        where[draw(st.sampled_from(["extra", "Route_voxels", "id2", "comment"]))] = draw(st.sampled_from([1, "x"]))
    elif kind == "nesting":
        field = draw(st.sampled_from(["route_voxels", "waypoints_m", "start_cell", "descent_m"]))
        drone[field] = [drone[field]]
    elif kind == "voxel":
        m = draw(st.integers(0, len(drone["route_voxels"]) - 1))
        axis = draw(st.integers(0, 2))
        drone["route_voxels"][m][axis] += draw(st.sampled_from([-3, -2, -1, 1, 2, 3, 1000]))
    elif kind == "waypoint":
        m = draw(st.integers(0, len(drone["waypoints_m"]) - 1))
        axis = draw(st.integers(0, 2))
        drone["waypoints_m"][m][axis] += draw(st.sampled_from([-1.0, -0.01, 0.001, 0.25, 7.0]))
    elif kind == "number":
        field = draw(st.sampled_from(["length_m", "climb_m", "cruise_m", "descent_m", "node_count_length_m"]))
        drone[field] += draw(st.sampled_from([-100.0, -0.5, 0.01, 0.5, 3.0]))
    elif kind == "duplicate":
        twin = copy.deepcopy(data["drones"][draw(st.integers(0, N_DRONES - 1))])
        twin["id"] = draw(st.sampled_from([drone["id"], str(drone["id"])]))
        data["drones"].insert(draw(st.integers(0, N_DRONES)), twin)
    if kind == "folder":
        return None, kind
    if kind == "garbage":
        return draw(st.sampled_from([b"\x89PNG\r\n\x1a\n\x00\x00", bytes(range(256)), b"", b"   ",
                                     _deep(40).encode(), b'{"format": "uavplan.plan", "version": 1, "room": NaN}',
                                     json.dumps(BASE)[:200].encode(), b"\xef\xbb\xbf[1, 2]",
                                     b'{"format": "uavplan.plan", "version": 1, "x": 1e999}'])), kind
    text = json.dumps(data)
    if kind == "text":  # numbers as JSON can write them but the plan format cannot hold
        text = text.replace('"descent_m": ', '"descent_m": -', 1) if draw(st.booleans()) else \
            text.replace('"origin_m": [', '"origin_m": [Infinity, ', 1)
    return text.encode(), kind


def _place(folder: Path, content: bytes | None) -> Path:
    f = folder / "plan.json"
    if content is None:
        f.mkdir()
    else:
        f.write_bytes(content)
    return f


@pytest.fixture(autouse=True)
def loopback_only():
    with LoopbackGuard() as guard:
        yield guard
    assert guard.destinations == set() and guard.violations == []
    assert open_objects() == []


@given(malformed_plans(), st.sampled_from([["--dry-run"], ["--emulate"], ["--dry-run", "--json"],
                                           ["--emulate", "--quiet", "--time-scale", "50"]]))
@example((None, "folder"), ["--emulate"])
@example((b"\x00\x01\x02", "garbage"), ["--dry-run"])
def test_malformed_plan_files_are_refused_cleanly(case, mode):
    content, _kind = case
    with tempfile.TemporaryDirectory() as tmp:
        f = _place(Path(tmp), content)
        events = Path(tmp) / "events" / "run"
        assert_clean_rejection(["fly", f, *mode, "--events", events], [str(f)], leaves_no=[events.parent])


NUMERIC = {
    "--takeoff-height": st.one_of(st.floats(max_value=0.4999), st.floats(min_value=1.5001),
                                  st.sampled_from(["nan", "inf", "-inf", "0", "-1", "abc", "", "1e999"])),
    "--heading": st.one_of(st.floats(min_value=360.001), st.floats(max_value=-360.001),
                           st.sampled_from(["nan", "inf", "north", "1,5"])),
    "--time-scale": st.one_of(st.floats(max_value=0.0999), st.floats(min_value=100.001),
                              st.sampled_from(["nan", "inf", "fast", "0"])),
    "--seed": st.one_of(st.integers(max_value=-1), st.integers(min_value=2 ** 32),
                        st.sampled_from(["1.5", "x", "nan", "", "0x10"])),
    "--drift": st.one_of(
        st.builds("{}={}".format, st.sampled_from(["position", "vertical", "heading", "scale"]),
                  st.one_of(st.floats(max_value=-0.001), st.floats(min_value=100.001),
                            st.sampled_from(["nan", "inf", "big"]))),
        st.builds("heading_rate={}".format, st.one_of(st.floats(min_value=90.001), st.floats(max_value=-90.001),
                                                       st.just("nan"))),
        st.sampled_from(["position", "wobble=1", "position=1,,=2", "position:1"])),
    "--faults": st.one_of(
        st.builds("{}={}".format, st.sampled_from(["reply_loss", "late", "garble", "loss", "binary"]),
                  st.one_of(st.floats(max_value=-0.001), st.floats(min_value=1.001), st.just("nan"))),
        st.builds("{}={}".format, st.sampled_from(["late_delay", "pause_duration"]),
                  st.one_of(st.floats(max_value=-0.001), st.floats(min_value=3600.1), st.just("inf"))),
        st.sampled_from(["explode=0.1", "late"])),
}


@st.composite
def bad_options(draw):
    option = draw(st.sampled_from(sorted(NUMERIC)))
    value = draw(NUMERIC[option])
    return option, value if isinstance(value, str) else repr(value)


@given(bad_options(), st.sampled_from([["--dry-run"], ["--emulate"]]))
@example(("--takeoff-height", "0"), ["--emulate"])
@example(("--takeoff-height", "-1"), ["--emulate"])
@example(("--takeoff-height", "nan"), ["--emulate"])
@example(("--drift", "position=nan"), ["--emulate"])
def test_bad_options_are_refused_cleanly(option_value, mode):
    option, value = option_value
    with tempfile.TemporaryDirectory() as tmp:
        f = Path(tmp) / "plan.json"
        f.write_text(json.dumps(BASE))
        events = Path(tmp) / "events"
        # `--opt=value`, so that a value starting with '-' stays the option's
        assert_clean_rejection(["fly", f, *mode, f"{option}={value}", "--events", events], [option],
                               leaves_no=[events])


@pytest.mark.parametrize("make", ["file", "below_file"])
def test_events_pointing_at_a_file_is_refused_before_flying(tmp_path, make):
    f = tmp_path / "plan.json"
    f.write_text(json.dumps(BASE))
    blocker = tmp_path / "taken"
    blocker.write_text("keep me")
    events = blocker if make == "file" else blocker / "logs"
    assert_clean_rejection(["fly", f, "--emulate", "--events", events], ["--events"])
    assert blocker.read_text() == "keep me"
