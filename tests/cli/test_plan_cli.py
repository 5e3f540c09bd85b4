"""``uavplan plan ROOM.json``: the table, JSON, the plan file and the exit codes 0 / 3 / 2."""

from __future__ import annotations

import json

import pytest

from tests.cli_harness import assert_clean_rejection
from uavplan.cli import main
from uavplan.data import data_dir
from uavplan.errors import MapFormatError
from uavplan.fleet.plan_file import read_plan

ENV = data_dir() / "environments"


def test_all_planned_gives_a_table_and_exit_0(capsys):
    assert main(["plan", str(ENV / "thesis-2.json"), "--limits", "thesis"]) == 0
    out = capsys.readouterr().out
    rows = [line.split() for line in out.splitlines() if line[:1].isdigit() and " of " not in line]
    assert [(r[0], r[1], r[3]) for r in rows] == [("1", "planned", "5.50"), ("2", "planned", "4.50"),
                                                  ("3", "planned", "7.00"), ("4", "planned", "5.00")]
    # each drone's mission time: more than cruising its length at 0.5 m/s, and longer for a longer route
    times = [float(r[4]) for r in rows]
    assert all(t > float(r[3]) / 0.5 for t, r in zip(times, rows))
    assert times[2] == max(times) and times[1] == min(times)
    assert "4 of 4 drones planned" in out


def test_some_failed_gives_exit_3_and_names_the_reason(capsys, tmp_path):
    out_file = tmp_path / "plan.json"
    assert main(["plan", str(ENV / "two-doors.json"), "--out", str(out_file)]) == 3
    out = capsys.readouterr().out
    assert "2          FAILED" in out and "drone 2: blocked_by_earlier_routes - drone 2: no route left" in out
    plan = read_plan(out_file)
    assert [(d["id"], d["status"]) for d in plan["drones"]] == [(1, "planned"), (2, "failed")]
    assert plan["drones"][1]["reason"] == "blocked_by_earlier_routes" and plan["drones"][1]["blocking"] == [1]
    assert main(["plan", str(ENV / "two-doors.json"), "--try-orders", "3"]) == 0


def test_json_output_is_the_plan_file(capsys, tmp_path):
    out_file = tmp_path / "plan.json"
    assert main(["plan", str(ENV / "thesis-3.json"), "--limits", "thesis", "--json", "--out", str(out_file)]) == 0
    printed = json.loads(capsys.readouterr().out)
    written = read_plan(out_file)
    assert printed == written
    assert (written["format"], written["version"]) == ("uavplan.plan", 2)
    assert written["limits"]["name"] == "thesis" and written["limits"]["support_below"] is True
    assert written["room"]["name"] == "thesis-environment-3" and written["room"]["shape"] == [6, 6, 4]
    assert len(written["room"]["sha256"]) == 64
    d1 = written["drones"][0]
    assert d1["length_m"] == 7.5
    # the time of the drone's SDK mission: cruising 7.5 m at 0.5 m/s (15 s) plus take-off, landing, accelerations
    assert d1["predicted_time_s"] > 15.0
    assert d1["route_voxels"][0] == [0, 0, 0] and d1["route_voxels"][-1] == [5, 5, 0]
    assert d1["waypoints_m"][0] == [0.0, 0.0, 0.0] and d1["waypoints_m"][-1] == [2.5, 2.5, 0.0]
    total_time = written["summary"].pop("total_predicted_time_s")
    assert total_time == pytest.approx(sum(d["predicted_time_s"] for d in written["drones"]))
    assert written["summary"] == {"drones": 4, "planned": 4, "failed": 0, "total_length_m": 26.0, "orders_tried": 1}
    assert written["comparison"] is None


def test_diagonal_moves_report_the_comparison(capsys):
    assert main(["plan", str(ENV / "thesis-1.json"), "--connectivity", "26"]) == 0
    out = capsys.readouterr().out
    assert "26-connected moves:" in out and "% shorter" in out and "against 20.00 m" in out


@pytest.mark.parametrize(("content", "field"), [
    ('{"format": "uavplan.room", "version": 1, "name": "x", "voxel_size_m": 0.5, "size_m": [2, 2, 2], '
     '"drones": [{"id": 1, "start_cell": [0], "goal_cell": [1, 1]}]}', "drones[0].start_cell"),
    ('{"format": "uavplan.room", "version": 1, "name": "x", "voxel_size_m": "big", "size_m": [2, 2, 2]}',
     "voxel_size_m"),
    ("{not json", None),
])
def test_invalid_input_gives_exit_2_naming_file_and_field(capsys, tmp_path, content, field):
    f = tmp_path / "room.json"
    f.write_text(content)
    assert main(["plan", str(f)]) == 2
    err = capsys.readouterr().err
    assert str(f) in err and (field is None or repr(field) in err)


def test_limits_that_do_not_fit_the_room_give_exit_2(capsys, tmp_path):
    f = tmp_path / "low.json"
    f.write_text('{"format": "uavplan.room", "version": 1, "name": "low", "voxel_size_m": 0.5, '
                 '"size_m": [2, 2, 1], "drones": [{"id": 1, "start_cell": [0, 0], "goal_cell": [1, 1]}]}')
    assert main(["plan", str(f)]) == 2
    err = capsys.readouterr().err
    assert str(f) in err and "take-off height" in err
    assert main(["plan", str(tmp_path / "missing.json")]) == 2
    assert "file not found" in capsys.readouterr().err


def test_read_plan_checks_the_file(tmp_path, capsys):
    good = tmp_path / "good.json"
    assert main(["plan", str(ENV / "thesis-1.json"), "--out", str(good)]) == 0
    capsys.readouterr()
    data = json.loads(good.read_text())
    assert read_plan(good)["drones"] == data["drones"]
    del data["drones"][1]["waypoints_m"]
    f = tmp_path / "plan.json"
    f.write_text(json.dumps(data))
    with pytest.raises(MapFormatError, match=r"plan\.json.*drones\[1\] \(drone 2\).*missing .*'waypoints_m'"):
        read_plan(f)
    f.write_text(json.dumps({"format": "uavplan.plan", "version": 7}))
    with pytest.raises(MapFormatError, match="version"):
        read_plan(f)


@pytest.mark.parametrize("strategy", ["sequential", "prioritized", "cbs"])
def test_the_plan_file_records_its_strategy(tmp_path, capsys, strategy):
    out_file = tmp_path / "plan.json"
    assert main(["plan", str(ENV / "thesis-2.json"), "--strategy", strategy, "--out", str(out_file)]) == 0
    assert json.loads(out_file.read_text())["strategy"] == strategy
    assert read_plan(out_file)["version"] == 2


@pytest.mark.parametrize(("option", "value"), [
    ("--time-limit", "0"), ("--time-limit", "-5"), ("--time-limit", "nan"), ("--time-limit", "inf"),
    ("--time-limit", "1e9"), ("--try-orders", "-1"), ("--try-orders", "1e3"), ("--try-orders", "99999999"),
    ("--seed", "-1"), ("--seed", "1.5"), ("--seed", str(2 ** 32)), ("--connectivity", "7"),
    ("--connectivity", "six"), ("--connectivity", "nan"),
])
def test_numeric_options_out_of_range_are_one_clean_line(tmp_path, option, value):
    out_file = tmp_path / "plan.json"
    line = assert_clean_rejection(["plan", ENV / "thesis-1.json", f"{option}={value}", "--out", out_file], [option],
                                  leaves_no=[out_file])
    assert repr(value) in line


def test_plan_help_states_the_ranges(capsys):
    with pytest.raises(SystemExit):
        main(["plan", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "above 0 up to 3600" in text and "0 to 10000" in text and "0 to 4294967295" in text


@pytest.mark.parametrize("where", ["folder", "missing-folder"])
def test_out_that_cannot_be_written_is_refused_before_planning(tmp_path, monkeypatch, where):
    import uavplan.cli.plan as plan_cli

    def must_not_plan(*args, **kwargs):
        raise AssertionError("planned before checking --out")

    monkeypatch.setattr(plan_cli, "plan_fleet", must_not_plan)
    out = tmp_path if where == "folder" else tmp_path / "missing" / "plan.json"
    assert_clean_rejection(["plan", str(data_dir() / "environments" / "thesis-1.json"), "--out", str(out)],
                           ["--out"], leaves_no=[tmp_path / "missing"])


def test_a_written_plan_leaves_no_temporary_file(tmp_path):
    out = tmp_path / "plan.json"
    assert main(["plan", str(data_dir() / "environments" / "thesis-1.json"), "--out", str(out)]) == 0
    assert read_plan(out)["drones"] and sorted(p.name for p in tmp_path.iterdir()) == ["plan.json"]
