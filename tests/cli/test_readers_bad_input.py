"""Each kind of bad input to ``plan``, ``analyze`` and ``emulate``: exit 2, one line naming the file
or option, no traceback, nothing written."""

from __future__ import annotations

import json
import shutil
import time
from pathlib import Path
from unittest import mock

import pytest

from tests.cli_harness import assert_clean_rejection, run_cli
from uavplan.data import path as data_path
from uavplan.errors import MapFormatError
from uavplan.world.rooms import Room

ROOM = {"format": "uavplan.room", "version": 1, "name": "box", "voxel_size_m": 0.5, "size_m": [2, 2, 2],
        "drones": [{"id": 1, "start_cell": [0, 0], "goal_cell": [3, 3]}]}


def _room(tmp_path: Path, data=None, text: str | None = None, name: str = "room.json") -> Path:
    f = tmp_path / name
    f.write_text(text if text is not None else json.dumps(data))
    return f


# ------------------------------------------------------------------------------ plan: the room file
def test_a_folder_as_the_room_file(tmp_path):
    line = assert_clean_rejection(["plan", tmp_path], [str(tmp_path)])
    assert "is a folder" in line


def test_deeply_nested_json(tmp_path):
    f = _room(tmp_path, text='{"reference": ' + "[" * 100_000 + "]" * 100_000 + "}")
    assert "nests" in assert_clean_rejection(["plan", f], [str(f)])


def test_binary_and_nan_room_files(tmp_path):
    f = tmp_path / "room.json"
    f.write_bytes(b"\xff\xfe\x00garbage")
    assert "UTF-8" in assert_clean_rejection(["plan", f], [str(f)])
    f = _room(tmp_path, text=json.dumps(ROOM).replace("0.5", "NaN"))
    assert "NaN" in assert_clean_rejection(["plan", f], [str(f)])


@pytest.mark.parametrize("content", [b"hello, not a mesh\n", b"\x00\x01\x02\x03", b'{"a": 1}', b"v 1 2\n"])
@pytest.mark.parametrize("suffix", [".obj", ".stl", ".json", ".txt"])
def test_a_file_that_is_not_a_mesh(tmp_path, content, suffix):
    (tmp_path / f"mesh{suffix}").write_bytes(content)
    f = _room(tmp_path, {**ROOM, "obstacles": {"mesh": {"file": f"mesh{suffix}"}}})
    line = assert_clean_rejection(["plan", f], [str(f)])
    assert "'obstacles.mesh.file'" in line and f"mesh{suffix}" in line


def test_a_folder_as_the_mesh(tmp_path):
    (tmp_path / "mesh.obj").mkdir()
    f = _room(tmp_path, {**ROOM, "obstacles": {"mesh": {"file": "mesh.obj"}}})
    assert "is a folder, not a file" in assert_clean_rejection(["plan", f], ["obstacles.mesh.file"])


@pytest.mark.parametrize(("size", "voxels"), [([1e4, 1e4, 1e4], "1e12"), ([1000, 1000, 1000], "1e9")])
def test_huge_rooms_are_refused_before_allocating(tmp_path, size, voxels):
    f = _room(tmp_path, {**ROOM, "voxel_size_m": 1.0, "size_m": size})
    t0 = time.perf_counter()
    line = assert_clean_rejection(["plan", f], [str(f)])
    assert time.perf_counter() - t0 < 2.0
    assert f"room of {voxels} voxels" in line and "exceeds the 2e8-voxel limit; use a larger voxel size" in line


def test_huge_voxel_maps_and_grids_are_refused(tmp_path):
    from uavplan.world.occupancy_grid import OccupancyGrid
    from uavplan.world.voxel_map import VoxelMap

    f = _room(tmp_path, {"format": "uavplan.voxel-map", "version": 1, "voxel_size_m": 0.1,
                         "shape": [100_000, 100_000, 10]}, name="vm.json")
    with pytest.raises(MapFormatError, match=r"1e11 voxels .* exceeds the 2e8-voxel limit") as err:
        VoxelMap.from_json(f)
    assert str(f) in str(err.value)
    grid = {"format": "uavplan.occupancy-grid", "cell_size_m": 1.0, "rows": ["." * 20_000] * 10_000}
    with pytest.raises(MapFormatError, match=r"grid.json, field 'rows': grid of 2e8 cells exceeds the 1e8-cell limit"):
        OccupancyGrid.from_dict(grid, "grid.json")


@pytest.mark.parametrize(("first", "second"), [(1, "1"), ("7", 7), ("a", " a")])
def test_drone_ids_are_unique_after_normalisation(tmp_path, first, second):
    drones = [{"id": first, "start_cell": [0, 0], "goal_cell": [3, 3]},
              {"id": 2, "start_cell": [1, 0], "goal_cell": [2, 3]},
              {"id": second, "start_cell": [0, 1], "goal_cell": [3, 2]}]
    f = _room(tmp_path, {**ROOM, "drones": drones})
    line = assert_clean_rejection(["plan", f], [str(f)])
    assert "drones[0]" in line and "drones[2]" in line and "used twice" in line
    with pytest.raises(MapFormatError, match="same drone"):
        Room.load(f)


def test_an_interrupted_truth_log_leaves_no_half_file(tmp_path):
    """The true poses are written atomically: a failure half-way leaves no file and no temporary."""
    from uavplan.cli.emulate import _write_truth
    from uavplan.tello.emulator import TRUTH_COLUMNS

    class Emu:
        hosts = ("127.0.0.11", "127.0.0.12")

        def truth(self, host):
            if host == "127.0.0.12":
                raise RuntimeError("the second drone's log is gone")
            return {c: [0.0, 1.0] for c in (*TRUTH_COLUMNS, "monotonic")}

    with pytest.raises(RuntimeError):
        _write_truth(Emu(), str(tmp_path / "truth.csv"))
    assert list(tmp_path.iterdir()) == []


# ------------------------------------------------------------------------------ analyze
@pytest.fixture
def flight(tmp_path):
    """A small flight folder: the exact sample flight cut to its first 60 state lines."""
    src = data_path("flights", "thesis-3-exact")
    dst = tmp_path / "flight"
    dst.mkdir()
    for name in ("state.csv", "truth.csv"):
        lines = (src / name).read_text().splitlines(keepends=True)
        (dst / name).write_text("".join(lines[:60]))
    shutil.copy(src / "garbled.csv", dst / "garbled.csv")
    shutil.copy(src / "meta.json", dst / "meta.json")
    return dst


def _analyze_rejects(flight: Path, file: Path, *extra) -> str:
    out = flight.parent / "out"
    line = assert_clean_rejection(["analyze", flight, "--no-figures", "--out", out, *extra], [str(file)],
                                  leaves_no=[out / "analysis.csv"])
    return line


def test_the_small_flight_is_fine(flight, tmp_path):
    code, _out, err = run_cli(["analyze", flight, "--no-figures", "--out", tmp_path / "out"])
    assert code == 0, err
    assert (tmp_path / "out" / "analysis.csv").is_file()
    assert not [p for p in (tmp_path / "out").iterdir() if p.name.startswith(".")]


@pytest.mark.parametrize("name", ["state.csv", "truth.csv", "garbled.csv"])
@pytest.mark.parametrize(("kind", "content"), [
    ("empty", b""),
    ("blank", b"\n\n"),
    ("binary", b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR"),
    ("latin-1", "drone,caf\xe9\n1,2\n".encode("latin-1")),
    ("garbage", b"lorem ipsum\ndolor sit amet\n"),
    ("wrong columns", b"a,b,c\n1,2,3\n"),
])
def test_malformed_csv_files(flight, name, kind, content):
    (flight / name).write_bytes(content)
    _analyze_rejects(flight, flight / name)


@pytest.mark.parametrize("name", ["state.csv", "truth.csv", "garbled.csv"])
def test_cut_headers(flight, name):
    header = (flight / name).read_text().splitlines()[0]
    (flight / name).write_text(header[:4])  # the header cut short, as by a crash while writing it
    _analyze_rejects(flight, flight / name)
    (flight / name).write_text(header[:4] + "\n")
    _analyze_rejects(flight, flight / name)


def test_a_non_number_in_the_true_pose(flight):
    lines = (flight / "truth.csv").read_text().splitlines()
    cells = lines[3].split(",")
    cells[1] = "soon"
    lines[3] = ",".join(cells)
    (flight / "truth.csv").write_text("\n".join(lines) + "\n")
    assert "'monotonic'" in _analyze_rejects(flight, flight / "truth.csv")


@pytest.mark.parametrize("content", [b"\x00\x01binary", b"[1, 2, 3]", b'"text"', b"", b"{",
                                     b'{"drones": "all"}', b'{"time_scale": -1}', b'{"plan": {"drones": [{"id": 1, '
                                     b'"status": "planned"}]}}', b'{"mission": {"drones": {"1": {"commands": "x"}}}}'])
def test_malformed_metadata(flight, content):
    (flight / "meta.json").write_bytes(content)
    _analyze_rejects(flight, flight / "meta.json")


def _xlsx(flight: Path, tmp_path: Path, meta_sheet) -> Path:
    import pandas as pd

    from uavplan.telemetry.export import read_flight, write_xlsx

    book = tmp_path / "flight.xlsx"
    write_xlsx(read_flight(flight), book)
    if meta_sheet is not None:
        sheets = pd.read_excel(book, sheet_name=None)
        sheets["meta"] = meta_sheet
        with pd.ExcelWriter(book, engine="openpyxl") as w:
            for name, frame in sheets.items():
                frame.to_excel(w, sheet_name=name, index=False)
    return book


@pytest.mark.parametrize("sheet", ["bad json", "list", "no column", "wrong type"])
def test_a_bad_meta_sheet(flight, tmp_path, sheet):
    import pandas as pd

    frame = {"bad json": pd.DataFrame({"meta_json": ['{"drones": [']}),
             "list": pd.DataFrame({"meta_json": ["[1, 2]"]}),
             "no column": pd.DataFrame({"something": ["{}"]}),
             "wrong type": pd.DataFrame({"meta_json": ['{"counts": {"1": {"lines": "many"}}}']})}[sheet]
    book = _xlsx(flight, tmp_path, frame)
    line = assert_clean_rejection(["analyze", book, "--no-figures", "--out", tmp_path / "out"], [str(book)],
                                  leaves_no=[tmp_path / "out" / "analysis.csv"])
    assert "meta" in line


@pytest.mark.parametrize("members", [
    {"[Content_Types].xml": "<<not xml", "xl/workbook.xml": "<<not xml"},
    {"[Content_Types].xml": '<?xml version="1.0"?><Types xmlns="http://schemas.openxmlformats.org/package/2006/'
                            'content-types"><Override PartName="/xl/workbook.xml" ContentType="application/'
                            'vnd.openxmlformats-officedocument.spreadsheetml.sheet.main+xml"/></Types>',
     "xl/workbook.xml": "<unclosed"},
])
def test_a_workbook_with_broken_xml(tmp_path, members):
    import zipfile

    book = tmp_path / "flight.xlsx"
    with zipfile.ZipFile(book, "w") as z:
        for name, text in members.items():
            z.writestr(name, text)
    line = assert_clean_rejection(["analyze", book, "--no-figures"], [str(book)],
                                  leaves_no=[tmp_path / "analysis"])
    assert "not a readable workbook" in line


def test_plan_a_folder_and_out_a_file(flight, tmp_path):
    (tmp_path / "plan.json").mkdir()
    _analyze_rejects(flight, tmp_path / "plan.json", "--plan", tmp_path / "plan.json")
    blocker = tmp_path / "out.txt"
    blocker.write_text("keep me")
    line = assert_clean_rejection(["analyze", flight, "--no-figures", "--out", blocker], [str(blocker)])
    assert "not a folder" in line and blocker.read_text() == "keep me"
    # the default output folder beside the log, a file in the way
    (flight / "analysis").write_text("keep me too")
    assert_clean_rejection(["analyze", flight, "--no-figures"], [str(flight / "analysis")])


# ------------------------------------------------------------------------------ emulate
class _NoSockets:
    """Stands in for the emulator: constructing it means a bad option was not refused in time."""

    def __init__(self, *args, **kwargs) -> None:
        raise AssertionError("the emulator was built (sockets would open) for an option that is not acceptable")


@pytest.mark.parametrize(("args", "named"), [
    (["--drones", "0"], "--drones"), (["--drones", "100000000"], "--drones"),
    (["--time-scale", "0"], "--time-scale"), (["--time-scale", "nan"], "--time-scale"),
    (["--time-scale", "inf"], "--time-scale"), (["--time-scale=-5"], "--time-scale"),
    (["--seed=-1"], "--seed"), (["--battery", "101"], "--battery"), (["--battery", "nan"], "--battery"),
    (["--duration=-1"], "--duration"), (["--state-port", "70000"], "--state-port"),
    (["--drift", "position=nan"], "--drift"), (["--drift", "heading_rate=inf"], "--drift"),
    (["--faults", "late_delay=inf"], "--faults"), (["--faults", "reply_loss=nan"], "--faults"),
])
def test_emulate_refuses_bad_numbers_before_opening_sockets(args, named):
    with mock.patch("uavplan.cli.emulate.Emulator", _NoSockets):
        assert_clean_rejection(["emulate", "--port", "0", *args], [named])


def test_emulate_refuses_a_truth_log_it_cannot_write(tmp_path):
    with mock.patch("uavplan.cli.emulate.Emulator", _NoSockets):
        line = assert_clean_rejection(["emulate", "--port", "0", "--truth-log", tmp_path], [str(tmp_path)])
        assert "folder" in line
        missing = tmp_path / "nowhere" / "truth.csv"
        assert_clean_rejection(["emulate", "--port", "0", "--truth-log", missing], [str(missing)])


# ------------------------------------------------------------------------------ MovingAI text maps
def test_movingai_maps_binary_folders_and_huge_headers(tmp_path):
    from uavplan.world.movingai import load_map, load_scen
    from uavplan.world.movingai3d import load_3dmap

    binary = tmp_path / "x.map"
    binary.write_bytes(b"type octile\n\xff\xfe\x00\x01")
    for load in (load_map, load_scen, load_3dmap):
        with pytest.raises(MapFormatError, match=r"not text|not UTF-8") as err:
            load(binary)
        assert str(binary) in str(err.value)
        with pytest.raises(MapFormatError, match="is a folder"):
            load(tmp_path)
    huge = tmp_path / "huge.3dmap"
    huge.write_text("voxel 100000 100000 100000\n1 1 1\n")
    with pytest.raises(MapFormatError, match=r"room of 1e15 voxels .* exceeds the 2e8-voxel limit") as err:
        load_3dmap(huge)
    assert str(huge) in str(err.value) and "'voxel'" in str(err.value)
