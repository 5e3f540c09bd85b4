"""Flight logs: one schema whatever the file, and XLSX / Parquet round trips that lose nothing."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from uavplan.errors import InvalidInputError
from uavplan.sdk import parse_state
from uavplan.telemetry.export import read_flight, write_parquet, write_xlsx
from uavplan.telemetry.recorder import FlightRecorder
from uavplan.telemetry.schema import COLUMNS, SCHEMA, conform
from uavplan.telemetry.simulate import simulate_flight
from uavplan.tello.state_receiver import StateRecord

HOSTS = {"127.0.0.11": 1, "127.0.0.12": "b", "127.0.0.13": 3}
NON_EDU = ("pitch:0;roll:0;yaw:0;vgx:0;vgy:0;vgz:0;templ:60;temph:63;tof:10;h:0;bat:87;baro:100.25;time:0;"
           "agx:0.00;agy:0.00;agz:-1000.00;")


@pytest.fixture(scope="module")
def flight_dir(tmp_path_factory):
    """Two emulated drones, a third one without mission pads (a plain Tello), a garbled line,
    a silent spell, and the true pose of the first two."""
    folder = tmp_path_factory.mktemp("flight") / "f"
    one = simulate_flight(["takeoff", "forward 100", "land"], host="127.0.0.11", seed=1, jitter=0.2)
    two = simulate_flight(["takeoff", "cw 90", "forward 50", "land"], host="127.0.0.12", seed=2,
                          silent=[(3.0, 5.0)], start=(1.0, 2.0, 0.0, 90.0))
    plain = [StateRecord("127.0.0.13", 0.1 * k, 1.6e9 + 0.1 * k, NON_EDU, parse_state(NON_EDU)) for k in range(30)]
    records = sorted(one.records + two.records + plain, key=lambda r: r.monotonic)
    with FlightRecorder(folder, HOSTS, start_monotonic=0.0, starts={"b": (1.0, 2.0, 0.0, 90.0)},
                        metadata={"emulator": {"seed": 1}}) as rec:
        for r in records:
            rec.feed(r)
        rec.feed(StateRecord("127.0.0.12", 2.05, 1.6e9 + 2.05, "pitch:0;roll:x;", None, "state field 'roll'"))
        rec.feed(StateRecord("127.0.0.99", 2.06, 1.6e9 + 2.06, NON_EDU, parse_state(NON_EDU)))
        rec.add_truth({1: one.truth, "b": two.truth})
    return folder, one, two, len(plain)


def test_folder_reads_into_the_schema(flight_dir):
    folder, one, two, n_plain = flight_dir
    log = read_flight(folder)
    frame = log.frame
    assert tuple(frame.columns) == COLUMNS
    assert {c: str(frame[c].dtype) for c in COLUMNS if SCHEMA[c][0] != "str"} == {
        c: d for c, (d, _) in SCHEMA.items() if d != "str"}
    counts = frame["drone"].value_counts().to_dict()
    assert counts == {"1": len(one.records), "b": len(two.records), "3": n_plain}
    # the receive times are the records' own (t0 = 0, time_scale 1) and sorted
    assert np.all(np.diff(frame["monotonic"].to_numpy()) >= 0)
    assert frame.loc[frame["drone"] == "1", "t"].to_numpy() == pytest.approx([r.monotonic for r in one.records],
                                                                               abs=5e-7)
    # a line without mission pads leaves them empty, not invented
    plain = frame[frame["drone"] == "3"]
    assert plain["pad_x"].isna().all() and plain["mid"].isna().all()
    assert frame.loc[frame["drone"] == "1", "pad_x"].eq(-200).all()
    # the raw line is kept exactly, and per drone seq counts its lines
    assert frame.loc[frame["drone"] == "1", "raw"].tolist() == [r.raw for r in one.records]
    assert frame.loc[frame["drone"] == "b", "seq"].tolist() == list(range(len(two.records)))
    # the silent spell is a gap, not rows
    tb = frame.loc[frame["drone"] == "b", "t"].to_numpy()
    assert not ((tb >= 3.0) & (tb < 5.0)).any() and np.diff(tb).max() == pytest.approx(2.0, abs=0.11)
    # truth where there is an emulator, NaN for the plain drone
    assert plain[["x_true", "y_true", "z_true"]].isna().all().all()
    last = frame[frame["drone"] == "1"].iloc[-1]
    assert (last["x_true"], last["y_true"]) == pytest.approx((1.0, 0.0), abs=1e-9)


def test_garbled_and_unknown_lines_are_counted_not_fatal(flight_dir):
    folder = flight_dir[0]
    log = read_flight(folder)
    assert log.meta["counts"]["b"]["garbled"] == 1
    assert log.meta["unknown_hosts"] == {"127.0.0.99": 1}
    assert log.meta["complete"] is True and log.meta["emulator"] == {"seed": 1}
    assert log.garbled["raw"].tolist() == ["pitch:0;roll:x;"] and log.garbled["drone"].tolist() == ["b"]
    assert "127.0.0.99" not in set(log.frame["host"])


@pytest.mark.parametrize("suffix", ["xlsx", "parquet"])
def test_round_trip_gives_the_same_frame(flight_dir, tmp_path, suffix):
    log = read_flight(flight_dir[0])
    path = tmp_path / f"flight.{suffix}"
    (write_xlsx if suffix == "xlsx" else write_parquet)(log, path)
    back = read_flight(path)
    pd.testing.assert_frame_equal(back.frame, log.frame, check_exact=True)
    pd.testing.assert_frame_equal(back.garbled, log.garbled, check_exact=True)
    assert back.meta == json.loads(json.dumps(log.meta))


def test_recorder_export_writes_both_files(tmp_path):
    flight = simulate_flight(["takeoff", "land"])
    with FlightRecorder(tmp_path / "f", {"127.0.0.11": 7}, start_monotonic=0.0) as rec:
        for r in flight.records:
            rec.feed(r)
        files = rec.export()
    assert set(files) == {"csv", "xlsx", "parquet"}
    a, b = read_flight(files["xlsx"]).frame, read_flight(files["parquet"]).frame
    pd.testing.assert_frame_equal(a, b, check_exact=True)
    assert len(a) == len(flight.records) and set(a["drone"]) == {"7"}


def test_a_line_cut_short_by_a_crash_is_left_out(flight_dir, tmp_path):
    folder = tmp_path / "cut"
    folder.mkdir()
    src = (flight_dir[0] / "state.csv").read_bytes()
    (folder / "state.csv").write_bytes(src[: src.rfind(b"\n", 0, len(src) - 1) + 40])  # last line half written
    frame = read_flight(folder).frame
    assert len(frame) == src.count(b"\n") - 2  # header and the half line


def test_bad_inputs_name_the_file_and_column(tmp_path):
    with pytest.raises(FileNotFoundError):
        read_flight(tmp_path / "nothing")
    (tmp_path / "empty").mkdir()
    with pytest.raises(InvalidInputError, match=r"no state\.csv"):
        read_flight(tmp_path / "empty")
    bad = tmp_path / "bad.csv"
    bad.write_text("drone,t\n1,0.5\n")
    with pytest.raises(InvalidInputError, match=r"bad\.csv.*missing column"):
        read_flight(bad)
    frame = conform(pd.DataFrame({c: ["1"] for c in COLUMNS}))
    assert frame["t"].iloc[0] == 1.0
    with pytest.raises(InvalidInputError, match="'vgx'"):
        conform(pd.DataFrame({c: ["1"] if c != "vgx" else ["fast"] for c in COLUMNS}))
    with pytest.raises(InvalidInputError, match="exists already"):
        FlightRecorder(tmp_path / "twice", {"127.0.0.11": 1}).close()
        FlightRecorder(tmp_path / "twice", {"127.0.0.11": 1})
