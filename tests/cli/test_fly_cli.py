"""``uavplan fly``: dry runs, host parsing and id matching (never sending to a real address), emulated
flights, and Ctrl-C in a subprocess."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from contextlib import contextmanager

import pytest

from tests.cli_harness import assert_clean_rejection
from uavplan.cli import build_parser, fly, main
from uavplan.data import path
from uavplan.errors import InvalidInputError
from uavplan.fleet import plan_fleet
from uavplan.fleet.plan_file import write_plan
from uavplan.flight.events import read_events
from uavplan.mission import to_mission
from uavplan.tello import emulated_swarm
from uavplan.world.rooms import Room


@pytest.fixture(autouse=True)
def _on_loopback(loopback_only):
    """Every test here: sockets on loopback only, nothing left open (tests/cli/conftest.py)."""


def _write(tmp_path, drones, name="plan.json"):
    room = Room.load(path("environments", "thesis-1.json"))
    report = plan_fleet(room.voxel_map, drones, "tello")
    out = tmp_path / name
    write_plan(report, out, room_file=path("environments", "thesis-1.json"))
    return out, report


@pytest.fixture
def plan_file(tmp_path):
    room = Room.load(path("environments", "thesis-1.json"))
    return _write(tmp_path, room.drones)


@pytest.fixture
def plan_with_failure(tmp_path):
    """Drone 2's pads lie outside the room: it fails, and drones 1, 3, 4 keep their own routes."""
    room = Room.load(path("environments", "thesis-1.json"))
    drones = [d if d.id != 2 else (2, (9, 9), (5, 2)) for d in room.drones]
    out, report = _write(tmp_path, drones, "failed.json")
    assert not report[2].ok and report.plans.keys() == {1, 3, 4}
    return out, report


def _args(*argv):
    return build_parser().parse_args(["fly", *map(str, argv)])


def test_dry_run_prints_the_thesis_missions_and_sends_nothing(plan_file, capsys, loopback_only):
    out, report = plan_file
    assert main(["fly", str(out), "--dry-run"]) == 0
    text = capsys.readouterr().out
    for k, p in report.plans.items():
        mission = to_mission(p, report.limits, "thesis", takeoff_height_m=0.8)
        assert f"drone {k} (thesis style): {len(mission)} commands" in text
        for c in mission.commands:
            assert c in text
    assert loopback_only.destinations == set()  # not a datagram


def test_dry_run_json_matches_the_translation_and_the_hosts_by_id(plan_file, capsys):
    out, report = plan_file
    hosts = "3=192.168.100.33,192.168.100.11,4=10.0.0.4:9000,192.168.100.12"
    assert main(["fly", str(out), "--dry-run", "--json", "--style", "compact", "--hosts", hosts]) == 0
    data = json.loads(capsys.readouterr().out)
    by_id = {m["drone_id"]: m for m in data["missions"]}
    assert {k: m["host"] for k, m in by_id.items()} == {1: "192.168.100.11", 2: "192.168.100.12",
                                                         3: "192.168.100.33", 4: "10.0.0.4:9000"}
    for k, p in report.plans.items():
        assert by_id[k]["commands"] == list(to_mission(p, report.limits, "compact", takeoff_height_m=0.8).commands)


def test_a_failed_drone_shifts_no_other_drone(plan_with_failure, capsys):
    out, report = plan_with_failure
    assert main(["fly", str(out), "--dry-run", "--json", "--hosts", "192.168.100.14,192.168.100.11,"
                 "192.168.100.13"]) == 3  # one drone is not flown
    data = json.loads(capsys.readouterr().out)
    by_id = {m["drone_id"]: m for m in data["missions"]}
    assert sorted(by_id) == [1, 3, 4] and [d["drone_id"] for d in data["not_flown"]] == [2]
    assert "outside" in data["not_flown"][0]["reason"]
    for k in (1, 3, 4):
        assert by_id[k]["host"] == f"192.168.100.{10 + k}"
        assert by_id[k]["commands"] == list(to_mission(report[k], report.limits, "thesis",
                                                       takeoff_height_m=0.8).commands)


@pytest.mark.parametrize("hosts,message", [
    ("1=192.168.100.11,1=192.168.100.12", "two addresses"),
    ("1=192.168.100.11,2=192.168.100.11,3=192.168.100.13,4=192.168.100.14", "given to drones"),
    ("9=192.168.100.19", "not in the plan"),
    ("192.168.100.19", "drone 9 by the thesis's convention"),
    ("1=192.168.100.300", "not an IPv4 address"),
    ("1=192.168.100.11:0", "not a UDP port"),
    ("1=192.168.100.11,2=192.168.100.12", r"no address for drone\(s\) 3, 4"),
])
def test_bad_hosts_are_errors_naming_the_host_or_drone(hosts, message):
    with pytest.raises(InvalidInputError, match=message):
        fly.parse_hosts(hosts, [1, 2, 3, 4])


def test_bad_hosts_exit_2_without_sending(plan_file, capsys, loopback_only):
    out, _ = plan_file
    assert main(["fly", str(out), "--hosts", "1=192.168.100.11"]) == 2
    assert "no address for drone(s) 2, 3, 4" in capsys.readouterr().err
    assert main(["fly", str(out)]) == 2  # neither --emulate, --hosts nor --dry-run
    assert loopback_only.destinations == set()


def test_real_addresses_are_refused_under_loopback_only(plan_file, capsys, monkeypatch, loopback_only):
    """CI sets UAVPLAN_LOOPBACK_ONLY=1: the client refuses a real address before any socket exists
    (and the guard of this file would stop a datagram anyway)."""
    monkeypatch.setenv("UAVPLAN_LOOPBACK_ONLY", "1")
    out, _ = plan_file
    hosts = ",".join(f"192.168.100.{10 + k}" for k in (1, 2, 3, 4))
    assert main(["fly", str(out), "--hosts", hosts, "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("uavplan fly: error:") and ("outside 127.0.0.0/8" in err or "wildcard address" in err)
    assert loopback_only.destinations == set() and loopback_only.wildcard_binds == []


def test_real_hosts_are_flown_by_id_through_an_injected_client_factory(plan_with_failure, capsys):
    """No test sends to a real address: the factory stands one emulated loopback drone in for each
    requested address (192.168.100.1N -> 127.0.100.1N) and the flight goes there."""
    out, report = plan_with_failure
    asked = {}

    @contextmanager
    def stand_ins(hosts):
        asked.update(hosts)
        ids = list(hosts)
        loop = {k: "127.0.100." + hosts[k][0].split(".")[-1] for k in ids}
        with emulated_swarm(len(ids), hosts=[loop[k] for k in ids], time_scale=20.0) as (emu, swarm):
            stand_ins.emu, stand_ins.loop = emu, loop
            yield None, {k: swarm[loop[k]] for k in ids}

    args = _args(out, "--hosts", "4=192.168.100.14,3=192.168.100.13,192.168.100.11", "--quiet")
    assert fly.run(args, client_factory=stand_ins) == 3  # drone 2 had no route
    assert asked == {4: ("192.168.100.14", 8889), 3: ("192.168.100.13", 8889), 1: ("192.168.100.11", 8889)}
    for k in (1, 3, 4):
        received = [c for _, _, c in stand_ins.emu.commands(stand_ins.loop[k]) if c != "battery?"]
        assert received == list(to_mission(report[k], report.limits, "thesis", takeoff_height_m=0.8).commands)
    table = capsys.readouterr().out
    assert table.count("landed") >= 3 and "drone 2: not flown" in table


def test_fly_on_the_emulator_end_to_end(plan_file, tmp_path, capsys):
    out, report = plan_file
    events = tmp_path / "events"
    rc = main(["fly", str(out), "--emulate", "--time-scale", "20", "--style", "compact", "--events", str(events)])
    text = capsys.readouterr().out
    assert rc == 0, text
    lines = [ln for ln in text.splitlines() if ln.split()[:1] in (["1"], ["2"], ["3"], ["4"])]
    assert len(lines) == 4 and all(" landed " in ln for ln in lines)
    assert "[" in text and "airborne" in text  # the live lines
    for k in report.plans:
        ev = read_events(events / f"drone-{k}.jsonl")
        assert ev[-1]["kind"] == "result" and ev[-1]["state"] == "landed" and ev[-1]["on_floor"] is True
        assert [e["command"] for e in ev if e["kind"] == "sent"][:3] == ["command", "speed 50", "takeoff"]
        assert all(a["t"] <= b["t"] for a, b in zip(ev, ev[1:]))


@pytest.mark.udp
def test_ctrl_c_in_a_subprocess_lands_every_airborne_drone(plan_file, tmp_path):
    out, report = plan_file
    events = tmp_path / "events"
    env = dict(os.environ, UAVPLAN_LOOPBACK_ONLY="1")
    proc = subprocess.Popen([sys.executable, "-m", "uavplan", "fly", str(out), "--emulate", "--time-scale", "5",
                             "--events", str(events), "--quiet"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env=env)
    try:
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:  # wait until every drone is in the air (its log says so)
            files = [events / f"drone-{k}.jsonl" for k in report.plans]
            if all(f.exists() and '"target": "airborne"' in f.read_text() for f in files):
                break
            time.sleep(0.05)
        else:
            pytest.fail("the drones did not take off")
        proc.send_signal(signal.SIGINT)
        stdout, stderr = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, stderr
    assert "interrupted: every airborne drone was landed" in stdout
    for k in report.plans:
        ev = read_events(events / f"drone-{k}.jsonl")
        result = ev[-1]
        assert result["kind"] == "result" and result["state"] == "aborted" and result["on_floor"] is True
        sent = [e["command"] for e in ev if e["kind"] == "sent"]
        assert sent[-1] == "land" and len(sent) < len(to_mission(report[k], report.limits, "thesis").commands) + 1


@pytest.mark.parametrize("value", ["0", "-1", "nan", "inf", "1.6", "low"])
def test_a_takeoff_height_out_of_range_is_refused_and_nothing_flies(plan_file, tmp_path, value, loopback_only):
    """`--takeoff-height 0` flew `up 225` in a 2 m room; now one line and exit 2, not a datagram sent."""
    out, _ = plan_file
    events = tmp_path / "events"
    line = assert_clean_rejection(["fly", out, "--emulate", f"--takeoff-height={value}", "--events", events],
                                  ["--takeoff-height"], leaves_no=[events])
    assert "0.5 to 1.5" in line or "not a number" in line
    assert loopback_only.destinations == set()


def test_a_takeoff_height_at_the_ceiling_is_refused(tmp_path, loopback_only):
    room = tmp_path / "low.json"
    room.write_text(json.dumps({"format": "uavplan.room", "version": 1, "name": "low", "voxel_size_m": 0.5,
                                "size_m": [2, 1, 1.5],
                                "drones": [{"id": 1, "start_cell": [0, 0], "goal_cell": [3, 0]}]}))
    plan = tmp_path / "plan.json"
    assert main(["plan", str(room), "--out", str(plan)]) == 0
    assert main(["fly", str(plan), "--dry-run"]) == 0
    line = assert_clean_rejection(["fly", plan, "--emulate", "--takeoff-height", "1.5"], ["--takeoff-height"])
    assert "ceiling" in line and loopback_only.destinations == set()


def test_fly_help_states_every_range(capsys):
    with pytest.raises(SystemExit):
        main(["fly", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    for needle in ("0.5 to 1.5", "-360 to 360", "0.1 to 100", "0 to 4294967295", "position 0 to 100",
                   "heading_rate -90 to 90", "rates 0 to 1", "delays 0 to 3600 s"):
        assert needle in text, needle


def test_events_are_written_only_once_the_plan_is_accepted(plan_file, tmp_path):
    out, _ = plan_file
    bad = tmp_path / "bad.json"
    bad.write_text(out.read_text().replace('"descent_m":', '"descent_m":-', 1))
    events = tmp_path / "new" / "events"
    assert_clean_rejection(["fly", bad, "--emulate", "--events", events], [str(bad)], leaves_no=[tmp_path / "new"])
