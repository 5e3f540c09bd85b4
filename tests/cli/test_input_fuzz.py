"""Generated bad input for ``plan`` (room files), ``analyze`` (flight logs) and ``emulate`` (options).

Every example is malformed by construction; each must give exit 2, one stderr line naming the
file or option, no traceback, and no output file.
"""

from __future__ import annotations

import json
import shutil
import tempfile
from pathlib import Path
from unittest import mock

from hypothesis import example, given
from hypothesis import strategies as st

from tests.cli_harness import assert_clean_rejection
from uavplan.data import path as data_path

ROOM = {"format": "uavplan.room", "version": 1, "name": "box", "voxel_size_m": 0.5, "size_m": [2.0, 2.0, 1.5],
        "origin_m": [0.0, 0.0, 0.0],
        "obstacles": {"voxels": [[1, 1, 0]], "blocks_m": [{"min": [0.0, 1.5, 0.0], "max": [0.5, 2.0, 0.5]}]},
        "drones": [{"id": 1, "start_cell": [0, 0], "goal_cell": [3, 3]},
                   {"id": "b", "start_cell": [3, 0], "goal_cell": [0, 2]}]}

JSON = st.recursive(st.none() | st.booleans() | st.integers(-10**6, 10**6) | st.floats(allow_nan=False,
                    allow_infinity=False) | st.text(max_size=8),
                    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=6), inner, max_size=3),
                    max_leaves=8)


def _number(v) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool)


def _ints(n: int, low: int = -10**9):
    return lambda v: isinstance(v, list) and len(v) == n and all(
        isinstance(c, int) and not isinstance(c, bool) and c >= low for c in v)


#: field path -> what a valid value is; a generated replacement must fail it
VALID = {
    ("format",): lambda v: v == "uavplan.room",
    ("version",): lambda v: v == 1 and not isinstance(v, bool),
    ("name",): lambda v: isinstance(v, str) and v != "",
    # a positive size may still be a valid room: only wrong types and signs are drawn
    ("voxel_size_m",): lambda v: _number(v) and v > 0,
    ("size_m",): lambda v: isinstance(v, list) and len(v) == 3 and all(_number(c) and c > 0 for c in v),
    ("origin_m",): lambda v: isinstance(v, list) and len(v) == 3 and all(_number(c) for c in v),
    ("obstacles",): lambda v: isinstance(v, dict) and all(k in ("voxels", "blocks_m") and w == []
                                                          for k, w in v.items()),
    ("obstacles", "voxels"): lambda v: isinstance(v, list) and not v,
    ("obstacles", "voxels", 0): lambda v: _ints(3, 0)(v) and all(c < n for c, n in zip(v, (4, 4, 3))),
    ("obstacles", "blocks_m", 0): lambda v: False,
    ("drones",): lambda v: isinstance(v, list) and not v,
    ("drones", 0): lambda v: False,
    ("drones", 0, "id"): lambda v: ((isinstance(v, int) and not isinstance(v, bool))
                                    or (isinstance(v, str) and v.strip() != "")) and str(v).strip() != "b",
    ("drones", 0, "start_cell"): _ints(2),
    ("drones", 1, "goal_cell"): _ints(2),
    ("drones", 1, "reference"): lambda v: isinstance(v, dict),
}
REQUIRED = [("format",), ("version",), ("name",), ("voxel_size_m",), ("size_m",), ("drones", 0, "id"),
            ("drones", 1, "start_cell"), ("drones", 0, "goal_cell"), ("obstacles", "blocks_m", 0, "max")]


def _set(data: dict, path: tuple, value=None, delete: bool = False) -> dict:
    data = json.loads(json.dumps(data))
    node = data
    for key in path[:-1]:
        node = node[key]
    if delete:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return data


@st.composite
def bad_room_text(draw) -> bytes:
    """The text of a room file that is wrong in one way."""
    text = json.dumps(ROOM, indent=1)
    kind = draw(st.sampled_from(["field", "missing", "unknown", "truncated", "binary", "deep", "huge", "twice",
                                 "constant"]))
    if kind == "field":
        path = draw(st.sampled_from(sorted(VALID, key=str)))
        value = draw(JSON.filter(lambda v: not VALID[path](v)))
        return json.dumps(_set(ROOM, path, value)).encode()
    if kind == "missing":
        return json.dumps(_set(ROOM, draw(st.sampled_from(REQUIRED)), delete=True)).encode()
    if kind == "unknown":
        where = draw(st.sampled_from([(), ("obstacles",), ("drones", 1), ("obstacles", "blocks_m", 0)]))
        key = draw(st.text(min_size=1, max_size=8).filter(lambda k: k not in {
            "format", "version", "name", "description", "voxel_size_m", "size_m", "origin_m", "obstacles", "drones",
            "reference", "voxels", "blocks_m", "mesh", "id", "start_cell", "goal_cell", "min", "max", "label"}))
        return json.dumps(_set(ROOM, (*where, key), draw(JSON))).encode()
    if kind == "truncated":
        return text[:draw(st.integers(0, len(text) - 2))].encode()
    if kind == "binary":
        junk = draw(st.binary(min_size=1, max_size=16))
        return text[:draw(st.integers(0, len(text)))].encode() + b"\xff" + junk
    if kind == "deep":
        depth = draw(st.integers(33, 5000))
        return json.dumps(_set(ROOM, ("reference",), None)).replace("null", "[" * depth + "]" * depth).encode()
    if kind == "huge":
        scale = draw(st.sampled_from([1e3, 1e4, 1e5]))
        return json.dumps(_set(ROOM, ("size_m",), [2.0 * scale, 2.0 * scale, 1.5 * scale])).encode()
    if kind == "twice":
        first = draw(st.sampled_from([1, "1", " 1", "1 "]))
        return json.dumps(_set(ROOM, ("drones", 1, "id"), first)).encode()
    return text.replace("0.5", draw(st.sampled_from(["NaN", "Infinity", "-Infinity"])), 1).encode()


@given(bad_room_text())
@example(json.dumps({**ROOM, "reference": json.loads("[" * 40 + "]" * 40)}).encode())
@example(json.dumps(_set(ROOM, ("drones", 1, "id"), "1")).encode())
def test_plan_refuses_every_malformed_room(content):
    with tempfile.TemporaryDirectory() as d:
        room, out = Path(d) / "room.json", Path(d) / "plan.json"
        room.write_bytes(content)
        assert_clean_rejection(["plan", room, "--out", out], [str(room)], leaves_no=[out])


# ------------------------------------------------------------------------------ analyze
_SAMPLE = data_path("flights", "thesis-3-exact")
_HEADERS = {name: (_SAMPLE / name).read_text().splitlines()[0] for name in ("state.csv", "truth.csv", "garbled.csv")}
#: how much of each header may be kept by a cut and still miss a required column
_CUT = {"state.csv": len(_HEADERS["state.csv"]) - 1, "truth.csv": len("drone,monotonic,t,x,y,z") - 1,
        "garbled.csv": len(_HEADERS["garbled.csv"]) - 1}
_REQUIRED = {"state.csv": ["drone", "seq", "t", "monotonic", "pitch", "tof", "raw"],
             "truth.csv": ["drone", "monotonic", "x", "y", "z"], "garbled.csv": ["raw"]}


def _small_flight(folder: Path) -> Path:
    folder.mkdir()
    for name in ("state.csv", "truth.csv"):
        lines = (_SAMPLE / name).read_text().splitlines(keepends=True)
        (folder / name).write_text("".join(lines[:40]))
    shutil.copy(_SAMPLE / "garbled.csv", folder / "garbled.csv")
    shutil.copy(_SAMPLE / "meta.json", folder / "meta.json")
    return folder


@st.composite
def bad_log(draw) -> tuple[str, bytes | None]:
    """(file of the flight folder, its new content): a log broken in one way."""
    name = draw(st.sampled_from(["state.csv", "truth.csv", "garbled.csv", "meta.json"]))
    if name == "meta.json":
        kind = draw(st.sampled_from(["binary", "not an object", "bad field", "not JSON"]))
        if kind == "binary":
            return name, b"\x00" + draw(st.binary(max_size=20))
        if kind == "not an object":
            return name, json.dumps(draw(JSON.filter(lambda v: not isinstance(v, dict)))).encode()
        if kind == "bad field":
            field, value = draw(st.sampled_from([
                ("drones", "all"), ("drones", [{"host": "x"}]), ("time_scale", 0), ("time_scale", "fast"),
                ("counts", [1]), ("counts", {"1": {"lines": -1}}), ("mission", {"style": "fancy"}),
                ("mission", {"drones": {"1": {"commands": [1, 2]}}}), ("plan", {"drones": [{"status": "planned"}]}),
                ("label", 5)]))
            meta = json.loads((_SAMPLE / "meta.json").read_text())
            meta[field] = value
            return name, json.dumps(meta).encode()
        return name, json.dumps({"a": 1})[:draw(st.integers(0, 6))].encode()
    header = _HEADERS[name]
    kind = draw(st.sampled_from(["empty", "binary", "cut header", "wrong columns", "garbage", "not UTF-8"]))
    if kind == "empty":
        return name, draw(st.sampled_from([b"", b"\n", b"  \n\n"]))
    if kind == "binary":
        return name, draw(st.binary(max_size=30)) + b"\x00" + draw(st.binary(max_size=30))
    if kind == "cut header":
        cut = header[:draw(st.integers(1, _CUT[name]))]
        return name, (cut + draw(st.sampled_from(["", "\n"]))).encode()
    if kind == "wrong columns":
        column = draw(st.sampled_from(_REQUIRED[name]))
        other = draw(st.text(alphabet="abcdefghij_", min_size=1, max_size=6))
        lines = (_SAMPLE / name).read_text().splitlines()[:5]
        lines[0] = ",".join(other if c == column else c for c in lines[0].split(","))
        return name, ("\n".join(lines) + "\n").encode()
    if kind == "garbage":
        words = draw(st.lists(st.text(alphabet="xyz ;:", min_size=1, max_size=10), min_size=1, max_size=4))
        return name, ("\n".join(words) + "\n").encode()
    return name, header.encode() + b"\n" + "1,caf\xe9".encode("latin-1") + b"\n"


@given(bad_log())
@example(("meta.json", b"[1, 2]"))
@example(("truth.csv", b"drone,monotonic,t,x,y\n"))
def test_analyze_refuses_every_malformed_log(case):
    name, content = case
    with tempfile.TemporaryDirectory() as d:
        flight = _small_flight(Path(d) / "flight")
        (flight / name).write_bytes(content)
        out = Path(d) / "out"
        assert_clean_rejection(["analyze", flight, "--no-figures", "--out", out], [str(flight / name)],
                               leaves_no=[out / "analysis.csv"])


# ------------------------------------------------------------------------------ emulate
class _NoSockets:
    def __init__(self, *args, **kwargs) -> None:
        raise AssertionError("the emulator was built (sockets would open) for an option that is not acceptable")


_FLOATS = st.floats(allow_nan=True, allow_infinity=True)


@st.composite
def bad_emulate_option(draw) -> tuple[list[str], str]:
    """(arguments, the option the error must name)."""
    option = draw(st.sampled_from(["--drones", "--time-scale", "--seed", "--battery", "--duration", "--state-port",
                                   "--drift", "--faults"]))
    if option == "--drones":
        value = draw(st.integers(max_value=0) | st.integers(min_value=1001, max_value=10**12))
    elif option == "--time-scale":
        value = draw(_FLOATS.filter(lambda v: not 0 < v <= 1000))
    elif option == "--seed":
        value = draw(st.integers(max_value=-1) | st.integers(min_value=2**63))
    elif option == "--battery":
        value = draw(_FLOATS.filter(lambda v: not 0 <= v <= 100))
    elif option == "--duration":
        value = draw(_FLOATS.filter(lambda v: not 0 <= v <= 1e9))
    elif option == "--state-port":
        value = draw(st.integers(max_value=0) | st.integers(min_value=65536))
    elif option == "--drift":
        key = draw(st.sampled_from(["position", "vertical", "heading", "heading_rate", "scale"]))
        number = draw(st.sampled_from(["nan", "inf", "-inf"]) | st.floats(max_value=-1e-6).map(repr))
        if key == "heading_rate" and number not in ("nan", "inf", "-inf"):
            number = "nan"
        value = f"{key}={number}"
    else:
        key = draw(st.sampled_from(["reply_loss", "late", "garble", "late_delay", "pause_duration", "bogus"]))
        if key == "bogus":
            value = f"{key}=0.1"
        elif key.endswith(("delay", "duration")):
            value = f"{key}={draw(st.sampled_from(['nan', 'inf', '-1', '-0.5']))}"
        else:
            value = f"{key}={draw(_FLOATS.filter(lambda v: not 0 <= v <= 1))!r}"
    return [f"{option}={value}"], option


@given(bad_emulate_option())
@example((["--seed=-1"], "--seed"))
@example((["--faults=reply_loss=nan"], "--faults"))
def test_emulate_refuses_bad_options_before_any_socket(case):
    args, option = case
    with tempfile.TemporaryDirectory() as d, mock.patch("uavplan.cli.emulate.Emulator", _NoSockets):
        log = Path(d) / "truth.csv"
        assert_clean_rejection(["emulate", "--port", "0", "--truth-log", log, *args], [option], leaves_no=[log])


@given(st.sampled_from(["folder", "missing folder", "file as folder"]))
def test_emulate_refuses_a_truth_log_it_cannot_write(kind):
    with tempfile.TemporaryDirectory() as d, mock.patch("uavplan.cli.emulate.Emulator", _NoSockets):
        root = Path(d)
        (root / "file").write_text("x")
        target = {"folder": root, "missing folder": root / "no" / "t.csv", "file as folder": root / "file" / "t.csv"}
        assert_clean_rejection(["emulate", "--port", "0", "--truth-log", target[kind]], [str(target[kind])])
