"""``uavplan fly`` of time-aware plans: version-2 plan files with the schedules, flown in step with the
schedule gate on the emulator, the separation judged on the emulator's true positions; ``--record``
then ``uavplan analyze``; version-1 and tampered files refused."""

from __future__ import annotations

import copy
import csv
import json
import math

import pytest

from tests.cli_harness import assert_clean_rejection, fly_through_stalls, run_cli
from uavplan.cli import main
from uavplan.data import path
from uavplan.fleet import plan_fleet
from uavplan.flight import closest_approach, separation_of
from uavplan.mission import timed_missions
from uavplan.world.rooms import Room

pytestmark = pytest.mark.udp

ROOM_FILE = path("environments", "thesis-3.json")
# the emulator integrates its motion in floating point: two drones parked one voxel apart are 0.5 m
# apart to within a few hundredths of a millimetre; 1 mm is far below any real loss (0.5 m)
TOL_M = 1e-3


@pytest.fixture(autouse=True)
def _on_loopback(loopback_only):
    """Every test here: sockets on loopback only, nothing left open (tests/cli/conftest.py)."""


@pytest.fixture(scope="module")
def plans(tmp_path_factory):
    """Thesis room 3 planned through the command line with each time-aware strategy: {strategy: plan file}."""
    folder = tmp_path_factory.mktemp("plans")
    out = {}
    for strategy in ("cbs", "prioritized"):
        f = folder / f"{strategy}.json"
        code, _out, err = run_cli(["plan", ROOM_FILE, "--strategy", strategy, "--out", f])
        assert code == 0, err
        out[strategy] = f
    return out


def _expected(strategy):
    """The room planned again in Python: its report and the timed missions of its schedules."""
    room = Room.load(ROOM_FILE)
    report = plan_fleet(room.voxel_map, room.drones, "tello", strategy=strategy)
    return room, report, timed_missions(report)


@pytest.mark.parametrize("strategy", ["cbs", "prioritized"])
def test_a_time_aware_plan_is_flown_on_its_schedule_and_keeps_the_separation(plans, flown, strategy, capsys):
    data = json.loads(plans[strategy].read_text())
    assert data["version"] == 2 and data["strategy"] == strategy and data["tick_s"] > 0
    assert all(len(d["schedule"]) >= 2 for d in data["drones"])
    argv = ["fly", plans[strategy], "--emulate", "--time-scale", "10", "--quiet"]
    code, out = fly_through_stalls(argv, flown, capsys)
    assert code == 0, out
    assert "in step with its schedule" in out
    (run,) = flown
    assert run["time_scale"] == 10
    room, report, missions = _expected(strategy)
    # each drone got the commands of its own schedule, once each (one command per schedule step)
    assert run["commands"] == {k: list(m.mission.commands) for k, m in missions.items()}
    margin, a, b, sample = closest_approach(run["tracks"][1], separation_of(report.limits))
    assert margin >= -TOL_M, f"drones {a} and {b} {margin:.3f} m inside the separation at sample {sample}"
    for k, (x, y, z, airborne) in run["last"].items():
        gx, gy, _ = room.voxel_map.center((*report[k].goal_cell, 0))
        assert (x, y, z) == pytest.approx((gx, gy, room.voxel_map.origin[2]), abs=0.01) and not airborne, k


def test_a_version_1_file_of_a_cbs_plan_is_refused(plans, tmp_path, loopback_only):
    data = json.loads(plans["cbs"].read_text())
    data["version"] = 1
    del data["tick_s"]
    for d in data["drones"]:
        del d["schedule"]
    f = tmp_path / "v1.json"
    f.write_text(json.dumps(data))
    for where in (["--emulate"], ["--dry-run"]):
        line = assert_clean_rejection(["fly", f, *where], [str(f)])
        assert "'version'" in line and "cbs" in line and "version 2" in line, line
    assert loopback_only.destinations == set()


def test_record_then_analyze_gives_times_and_rmse_for_every_drone(plans, tmp_path, capsys):
    folder = tmp_path / "flights" / "run-1"
    assert main(["fly", str(plans["cbs"]), "--emulate", "--time-scale", "10", "--quiet", "--record",
                 str(folder)]) == 0, capsys.readouterr()
    for name in ("state.csv", "meta.json", "truth.csv", "flight.xlsx", "flight.parquet"):
        assert (folder / name).is_file(), name
    meta = json.loads((folder / "meta.json").read_text())
    assert meta["complete"] and meta["plan"]["strategy"] == "cbs"
    _room, _report, missions = _expected("cbs")
    assert {k: d["commands"] for k, d in meta["mission"]["drones"].items()} == {
        str(k): list(m.mission.commands) for k, m in missions.items()}
    capsys.readouterr()
    assert main(["analyze", str(folder), "--no-figures"]) == 0
    text = capsys.readouterr().out
    assert "RMSE" in text
    with open(folder / "analysis" / "analysis.csv") as fh:
        rows = {r["drone"]: r for r in csv.DictReader(fh)}
    assert sorted(rows) == ["1", "2", "3", "4"]
    for k, r in rows.items():
        for column in ("flight_time_s", "rmse_x_cm", "rmse_y_cm", "rmse_z_cm", "rmse_true_total_cm"):
            assert math.isfinite(float(r[column])), (k, column, r[column])
        assert float(r["flight_time_s"]) > 10  # took off, crossed the room, landed
        assert float(r["rmse_true_total_cm"]) < 30  # the reference follows the flight (send times of each command)


def test_the_dry_run_shows_the_timed_missions_and_says_style_does_not_apply(plans, capsys, loopback_only):
    assert main(["fly", str(plans["cbs"]), "--dry-run", "--json", "--style", "thesis"]) == 0
    data = json.loads(capsys.readouterr().out)
    _room, _report, missions = _expected("cbs")
    assert data["timed"] is True and "--style and --mode do not apply" in data["note"]
    assert {m["drone_id"]: m["commands"] for m in data["missions"]} == {
        k: list(m.mission.commands) for k, m in missions.items()}
    first = data["missions"][0]["schedule_steps"]
    assert [s["start_s"] for s in first] == [s.start_s for s in missions[data["missions"][0]["drone_id"]].steps]
    assert main(["fly", str(plans["cbs"]), "--dry-run"]) == 0
    assert "--style and --mode do not apply" in capsys.readouterr().out
    assert loopback_only.destinations == set()


def test_a_record_folder_that_is_a_file_is_refused_before_anything_flies(plans, tmp_path, loopback_only):
    blocker = tmp_path / "taken"
    blocker.write_text("x")
    line = assert_clean_rejection(["fly", plans["cbs"], "--emulate", "--record", blocker / "run"], ["--record"])
    assert f"{blocker} is a file" in line, line
    assert loopback_only.destinations == set()


def _tamper(data, change):
    data = copy.deepcopy(data)
    change(data)
    return data


def _earlier(d):
    s = d["drones"][1]["schedule"]
    s[3]["t_s"] = s[2]["t_s"] - 0.5


def _moved_point(d):
    d["drones"][0]["schedule"][2]["point_m"][0] += 0.5


def _hold_that_moves(d):
    s = d["drones"][2]["schedule"]
    s[2]["kind"] = "hold"


def _no_schedule(d):
    del d["drones"][3]["schedule"]


def _other_route(d):
    """Drone 1's schedule with one move replaced by a hold there and back: times and points valid, voxels not."""
    s = d["drones"][0]["schedule"]
    w = s[2]
    s.insert(3, {"t_s": w["t_s"], "point_m": list(s[1]["point_m"]), "voxel": list(s[1]["voxel"]), "kind": "move"})
    s.insert(4, {"t_s": w["t_s"], "point_m": list(w["point_m"]), "voxel": list(w["voxel"]), "kind": "move"})


@pytest.mark.parametrize(("change", "field", "why"), [
    (_earlier, "drones[1] (drone 2).schedule[3].t_s", "never decrease"),
    (_moved_point, "drones[0] (drone 1).schedule[2].point_m", "not the point of voxel"),
    (_hold_that_moves, "drones[2] (drone 3).schedule[2].kind", "a hold stays"),
    (_no_schedule, "drones[3] (drone 4).schedule", "needs every planned drone's schedule"),
    (_other_route, "drones[0] (drone 1).schedule", "route_voxels"),
])
def test_a_tampered_schedule_is_refused_naming_the_field(plans, tmp_path, change, field, why, loopback_only):
    f = tmp_path / "tampered.json"
    f.write_text(json.dumps(_tamper(json.loads(plans["cbs"].read_text()), change)))
    line = assert_clean_rejection(["fly", f, "--emulate"], [str(f)])
    assert f"field '{field}'" in line and why in line, line
    assert loopback_only.destinations == set()
