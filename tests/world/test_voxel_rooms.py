"""Room files: the committed rooms, the thesis rooms against the shared file, round trips, bad input."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from uavplan.data import data_dir
from uavplan.errors import MapFormatError
from uavplan.world.rooms import DroneTask, Room
from uavplan.world.voxel_map import VoxelMap

ENV = data_dir() / "environments"
ROOM_FILES = sorted(ENV.glob("*.json"))


def test_the_committed_rooms():
    names = {p.stem for p in ROOM_FILES}
    assert {"thesis-1", "thesis-2", "thesis-3", "warehouse", "mesh-room", "two-doors"} <= names
    for p in ROOM_FILES:
        room = Room.load(p)
        assert room.drones, p
    big = Room.load(ENV / "warehouse.json").voxel_map
    assert all(s >= m for s, m in zip(big.size_m, (60, 40, 6)))
    assert len(Room.load(ENV / "warehouse.json").drones) >= 40
    assert Room.load(ENV / "mesh-room.json").obstacles["mesh"]["file"].endswith("mesh-room.obj")


@pytest.mark.parametrize("n", [1, 2, 3])
def test_thesis_rooms_are_the_shared_file(n, shared):
    src = json.loads((shared / "data" / "thesis-environments.json").read_text())["rooms"][n - 1]
    room = Room.load(ENV / f"thesis-{n}.json")
    vm = room.voxel_map
    assert room.name == src["name"] and vm.voxel_size == src["voxel_m"]
    assert vm.size_m == tuple(src["size_m"])
    assert sorted(map(list, vm.occupied_voxels())) == sorted(src["obstacle_voxels"])
    assert [(d.id, list(d.start_cell), list(d.goal_cell), d.reference["thesis_route_length_m"])
            for d in room.drones] == [(d["id"], d["start_cell"], d["goal_cell"], d["route_length_m"])
                                      for d in src["drones"]]
    # the thesis measures from the centre of pad (0, 0)
    assert vm.center((0, 0, 0))[:2] == (0.0, 0.0)


def test_save_and_load_round_trip(tmp_path):
    for p in ROOM_FILES:
        room = Room.load(p)
        out = tmp_path / "sub" / p.name
        out.parent.mkdir(exist_ok=True)
        room.save(out)
        back = Room.load(out)
        assert np.array_equal(back.voxel_map.blocked, room.voxel_map.blocked), p
        assert back.drones == room.drones and back.voxel_map.origin == room.voxel_map.origin
    # the mesh reference is rewritten relative to the new file
    mesh_file = Path(json.loads((tmp_path / "sub" / "mesh-room.json").read_text())["obstacles"]["mesh"]["file"])
    assert not mesh_file.is_absolute()
    assert (tmp_path / "sub" / mesh_file).resolve() == (ENV / "mesh-room.obj").resolve()


def test_a_room_from_a_map_saves_its_voxels(tmp_path):
    vm = VoxelMap.from_voxels((4, 4, 4), [(1, 1, 0), (2, 3, 3)], 0.5, name="tiny")
    room = Room.from_voxel_map(vm, [(1, (0, 0), (3, 3)), {"id": "b", "start_cell": [3, 0], "goal_cell": [0, 3]}])
    room.save(tmp_path / "tiny.json")
    back = Room.load(tmp_path / "tiny.json")
    assert back.name == "tiny" and back.drones == (DroneTask(1, (0, 0), (3, 3)), DroneTask("b", (3, 0), (0, 3)))
    assert np.array_equal(back.voxel_map.blocked, vm.blocked)


GOOD = {"format": "uavplan.room", "version": 1, "name": "r", "voxel_size_m": 0.5, "size_m": [2, 2, 2],
        "obstacles": {"voxels": [[1, 1, 0]], "blocks_m": [{"min": [0, 0, 1.5], "max": [1, 1, 2]}]},
        "drones": [{"id": 1, "start_cell": [0, 0], "goal_cell": [3, 3]}]}


def _with(path: str, value):
    data = json.loads(json.dumps(GOOD))
    keys = path.split(".")
    node = data
    for k in keys[:-1]:
        node = node[int(k)] if isinstance(node, list) else node[k]
    last = keys[-1]
    if value is KeyError:
        del node[last]
    elif isinstance(node, list):
        node[int(last)] = value
    else:
        node[last] = value
    return data


@pytest.mark.parametrize(("edit", "value", "field", "words"), [
    ("format", "uavplan.map", "format", "expected"),
    ("version", 2, "version", "version"),
    ("name", "", "name", "must not be empty"),
    ("voxel_size_m", 0, "voxel_size_m", "greater than 0"),
    ("size_m", [2.2, 2, 2], "size_m", "whole number"),
    ("size_m", [2, 2], "size_m", "at least 3 items"),
    ("origin_m", "here", "origin_m", "expected array"),
    ("colour", "red", "colour", "unknown"),
    ("obstacles.voxels", [[1, 1, 9]], "obstacles.voxels[0]", "outside the room"),
    ("obstacles.voxels", [[1, 1]], "obstacles.voxels[0]", "at least 3 items"),
    ("obstacles.blocks_m", [{"min": [5, 5, 5], "max": [6, 6, 6]}], "obstacles.blocks_m[0]", "outside the room"),
    ("obstacles.blocks_m", [{"min": [0, 0, 0]}], "obstacles.blocks_m[0].max", "missing required field"),
    ("obstacles.blocks_m", [{"min": [1, 0, 0], "max": [0, 1, 1]}], "obstacles.blocks_m[0]", "max > min"),
    ("obstacles.mesh", {"file": "nowhere.obj"}, "obstacles.mesh.file", "not found"),
    ("obstacles.cones", [], "obstacles.cones", "unknown"),
    ("drones", {}, "drones", "expected array"),
    ("drones.0.id", True, "drones[0].id", "expected integer or string"),
    ("drones.0.start_cell", [0.5, 0], "drones[0].start_cell[0]", "expected integer"),
    ("drones.0.goal_cell", KeyError, "drones[0].goal_cell", "missing required field"),
    ("drones.0.speed", 3, "drones[0].speed", "unknown"),
    ("drones.0.reference", [], "drones[0].reference", "expected object"),
])
def test_bad_room_files_name_the_file_and_field(tmp_path, edit, value, field, words):
    f = tmp_path / "room.json"
    f.write_text(json.dumps(_with(edit, value)))
    with pytest.raises(MapFormatError, match=words) as err:
        Room.load(f)
    assert str(f) in str(err.value) and repr(field) in str(err.value)


def test_repeated_drone_ids_and_unreadable_files(tmp_path):
    data = json.loads(json.dumps(GOOD))
    data["drones"].append({"id": 1, "start_cell": [1, 0], "goal_cell": [0, 1]})
    f = tmp_path / "twice.json"
    f.write_text(json.dumps(data))
    with pytest.raises(MapFormatError, match=r"drone id 1 is used twice") as err:
        Room.load(f)
    assert "'drones[1].id'" in str(err.value)
    with pytest.raises(MapFormatError, match="file not found"):
        Room.load(tmp_path / "missing.json")
    (tmp_path / "broken.json").write_text("[1, 2")
    with pytest.raises(MapFormatError, match="not valid JSON"):
        Room.load(tmp_path / "broken.json")


def test_pads_outside_the_room_are_not_format_errors(tmp_path):
    f = tmp_path / "room.json"
    f.write_text(json.dumps(_with("drones.0.goal_cell", [7, 7])))
    assert Room.load(f).drones[0].goal_cell == (7, 7)  # the planner reports it as drone 1's failure


def test_a_mesh_room_moves_with_its_mesh(tmp_path):
    for name in ("mesh-room.json", "mesh-room.obj"):
        shutil.copy(ENV / name, tmp_path / name)
    room = Room.load(tmp_path / "mesh-room.json")
    assert np.array_equal(room.voxel_map.blocked, Room.load(ENV / "mesh-room.json").voxel_map.blocked)
    assert room.voxel_map.blocked.any()
