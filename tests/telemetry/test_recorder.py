"""The recorder keeps what was flown: a recorder killed mid-flight leaves every line up to the last second.

The child process flies two emulated drones on loopback (UDP, the real state receiver),
records them, and reports every 50 ms how many state lines each drone had delivered; the
parent kills it with SIGKILL mid-flight and reads the flight folder it left.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

from uavplan.telemetry.export import read_flight
from uavplan.telemetry.recorder import FlightRecorder
from uavplan.telemetry.simulate import simulate_flight
from uavplan.tello.state_receiver import StateRecord

CHILD = textwrap.dedent("""
    import json, sys, threading, time
    from uavplan.tello import emulated_swarm
    from uavplan.telemetry.recorder import FlightRecorder

    folder = sys.argv[1]
    with emulated_swarm(2, time_scale=1, seed=3) as (emu, swarm):
        hosts = emu.hosts
        rec = FlightRecorder(folder, {h: n + 1 for n, h in enumerate(hosts)}, time_scale=1,
                             start_monotonic=emu.clock.start)
        rec.attach(swarm.receiver)
        swarm.connect()
        fly = threading.Thread(target=swarm.fly, args=([["takeoff", "forward 500", "land"]] * 2,), daemon=True)
        fly.start()
        print(json.dumps({"ready": True}), flush=True)
        while True:  # what the receiver has delivered so far, per drone, and when
            counts = {h: swarm.receiver.count(h) for h in hosts}
            print(json.dumps({"t": time.monotonic(), "counts": counts}), flush=True)
            time.sleep(0.05)
""")


@pytest.mark.udp
def test_a_killed_recorder_leaves_every_line_up_to_the_last_second(tmp_path):
    folder = tmp_path / "flight"
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    child = subprocess.Popen([sys.executable, "-c", CHILD, str(folder)], stdout=subprocess.PIPE, text=True, env=env)
    reports = []
    try:
        assert json.loads(child.stdout.readline()).get("ready"), "the child did not start"
        give_up = time.monotonic() + 60.0
        while time.monotonic() < give_up:  # until every drone has streamed for a while
            reports.append(json.loads(child.stdout.readline()))
            if min(reports[-1]["counts"].values()) >= 25:
                break
        streaming = time.monotonic()
        while time.monotonic() - streaming < 1.5:  # then, mid-flight, 1.5 s more
            reports.append(json.loads(child.stdout.readline()))
        killed_at = time.monotonic()
        child.send_signal(signal.SIGKILL)
    finally:
        child.kill()
        child.wait(timeout=30)
        child.stdout.close()
    assert child.returncode == -signal.SIGKILL
    log = read_flight(folder)  # readable, whatever the kill cut
    assert log.meta["complete"] is False and log.meta["format"] == "uavplan.flight"
    # every line delivered one second before the kill is in the file
    old = [r for r in reports if r["t"] <= killed_at - 1.0]
    assert old, "no report older than a second"
    promised = old[-1]["counts"]
    counts = log.frame.groupby("host").size().to_dict()
    for host, n in promised.items():
        assert n >= 25, "the drones were not streaming"
        assert counts.get(host, 0) >= n, (host, counts, promised)
    # and each drone's lines are whole and in order
    for _host, part in log.frame.groupby("host"):
        assert part["seq"].tolist() == list(range(len(part)))
        assert np.all(np.diff(part["t"].to_numpy()) >= 0)
        assert part["raw"].str.endswith(";").all()


def test_lines_are_flushed_while_recording(tmp_path):
    """Without closing: what was fed is on disk within the flush interval."""
    flight = simulate_flight(["takeoff", "land"])
    rec = FlightRecorder(tmp_path, {"127.0.0.11": 1}, start_monotonic=0.0, flush_interval=0.1)
    try:
        for r in flight.records[:25]:
            rec.feed(r)
        deadline = time.monotonic() + 1.0
        lines = 0
        while time.monotonic() < deadline and lines < 26:
            lines = (tmp_path / "state.csv").read_text().count("\n")
            time.sleep(0.02)
        assert lines == 26  # the header and the 25 lines
        assert json.loads((tmp_path / "meta.json").read_text())["complete"] is False
        assert rec.snapshot(1)["t"] == pytest.approx([r.monotonic for r in flight.records[:25]])
    finally:
        rec.close()
    assert json.loads((tmp_path / "meta.json").read_text())["complete"] is True


def test_a_silent_drone_leaves_a_gap_and_does_not_shift_the_others(tmp_path):
    loud = simulate_flight(["takeoff", "forward 100", "land"], host="127.0.0.11", seed=1)
    quiet = simulate_flight(["takeoff", "forward 100", "land"], host="127.0.0.12", seed=1, silent=[(2.0, 6.0)])
    dead = StateRecord("127.0.0.13", 0.0, 0.0, "", None, "nothing")  # a drone that only ever sent rubbish
    with FlightRecorder(tmp_path, {"127.0.0.11": 1, "127.0.0.12": 2, "127.0.0.13": 3}, start_monotonic=0.0) as rec:
        rec.feed(dead)
        for r in sorted(loud.records + quiet.records, key=lambda r: r.monotonic):
            rec.feed(r)
    with FlightRecorder(tmp_path / "alone", {"127.0.0.11": 1}, start_monotonic=0.0) as rec:
        for r in loud.records:
            rec.feed(r)
    log = read_flight(tmp_path)
    one, two = log.drone(1), log.drone(2)
    # drone 1 is untouched by drone 2's silence: the same rows as when it flew alone
    alone = read_flight(tmp_path / "alone").frame
    columns = ["seq", "t", "raw", "x", "y", "z"]
    assert one[columns].reset_index(drop=True).equals(alone[columns])
    t2 = two["t"].to_numpy()
    assert len(two) == len(quiet.records) and not ((t2 >= 2.0) & (t2 < 6.0)).any()
    assert log.drones == ["1", "2", "3"] and len(log.drone(3)) == 0
    assert log.meta["counts"]["3"] == {"lines": 0, "garbled": 1}
