"""The fleet check of eight drones: ``uavplan plan`` the eight-drone room with CBS and with prioritized
planning, ``uavplan fly`` each plan on the emulator (no drift), and check on the emulator's true positions,
every 0.05 emulated s, that no two drones ever come closer than the separation, and that each lands on its
goal pad (the thesis rooms' check, tests/cli/test_fly_timed_cli.py, with twice the drones)."""

from __future__ import annotations

import json

import pytest

from tests.cli_harness import fly_through_stalls, run_cli
from uavplan.data import path
from uavplan.fleet import plan_fleet
from uavplan.flight import closest_approach, separation_of
from uavplan.mission import timed_missions
from uavplan.tello.emulator import Drift
from uavplan.world.rooms import Room

pytestmark = pytest.mark.udp

ROOM_FILE = path("environments", "eight-drones.json")
#: emulated seconds per wall second: each flight takes about 6 s of wall time
TIME_SCALE = "40"
#: the emulator's exact (drift-free) motion is floating point: 1 mm is far below any real loss of separation
TOL_M = 1e-3


@pytest.fixture(autouse=True)
def _on_loopback(loopback_only):
    """Every test here: sockets on loopback only, nothing left open (tests/cli/conftest.py)."""


@pytest.mark.parametrize("strategy", ["cbs", "prioritized"])
def test_eight_drones_flown_from_the_command_line_keep_the_separation_at_every_sample(strategy, flown, tmp_path,
                                                                                     capsys):
    plan_file = tmp_path / f"{strategy}.json"
    code, _out, err = run_cli(["plan", ROOM_FILE, "--strategy", strategy, "--out", plan_file])
    assert code == 0, err
    data = json.loads(plan_file.read_text())
    assert data["strategy"] == strategy and len(data["drones"]) == 8 and all(d["schedule"] for d in data["drones"])
    argv = ["fly", plan_file, "--emulate", "--time-scale", TIME_SCALE, "--quiet"]
    code, out = fly_through_stalls(argv, flown, capsys)
    assert code == 0, out
    (run,) = flown
    assert run["drift"] == Drift()  # no drift: the schedules alone keep them apart
    room = Room.load(ROOM_FILE)
    report = plan_fleet(room.voxel_map, room.drones, "tello", strategy=strategy)
    missions = timed_missions(report)
    assert run["commands"] == {k: list(m.mission.commands) for k, m in missions.items()}
    t, tracks = run["tracks"]
    assert sorted(tracks) == list(range(1, 9)) and len(t) > 400  # the whole flight, every 0.05 s
    margin, a, b, sample = closest_approach(tracks, separation_of(report.limits))
    assert margin >= -TOL_M, f"drones {a} and {b} {margin:.3f} m inside the separation at t = {t[sample]:.2f} s"
    for k, (x, y, z, airborne) in run["last"].items():
        gx, gy, _ = room.voxel_map.center((*report[k].goal_cell, 0))
        assert (x, y, z) == pytest.approx((gx, gy, room.voxel_map.origin[2]), abs=0.01) and not airborne, k
