"""Client, swarm, state receiver and emulator over real UDP on loopback addresses.

Ground truth comes from the emulator's own logs (commands received, replies sent with
their command number and send time, the true pose) and is compared with what the client
reports. Every test runs under a guard that fails on any socket address outside
127.0.0.0/8, and checks that every socket was closed at the end.
"""

from __future__ import annotations

import os
import re
import signal
import socket
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

from uavplan.sdk import CommandError, ReplyKind, format_state, parse_state
from uavplan.sdk.envelope import FlightEnvelope
from uavplan.tello import (
    AddressNotAllowedError,
    Emulator,
    FaultConfig,
    PortInUseError,
    StateReceiver,
    Status,
    Swarm,
    Tello,
    emulated_swarm,
)
from uavplan.tello.addresses import check_destination
from uavplan.tello.registry import open_objects
from uavplan.tello.testing import loopback_session

pytestmark = pytest.mark.udp

TS = 20.0  # emulated seconds per wall second in these tests
# A late reply comes LATE emulated s after it is due: past the client's timeout of a short move
# (4.75 s + 0.25 wall s of slack), within the settle window that follows it (3 s + 0.25 wall s).
LATE = 12.0


@pytest.fixture(autouse=True)
def loopback_only():
    with loopback_session() as guard:
        yield guard


def received_in_order(tello):
    """Every reply datagram the client got, credited or dropped, in arrival order."""
    items = [(o.replied_at, "credited", o) for o in tello.outcomes if o.replied_at is not None]
    items += [(d.received_at, "dropped", d) for d in tello.dropped]
    return sorted(items, key=lambda item: item[0])


def assert_no_resend_and_right_attribution(emu, tello):
    """The drone got exactly what the client sent, and each credited reply was the one to that command.

    On one loopback socket pair datagrams arrive in the order they were sent, so the
    k-th reply the client received is the k-th reply the emulator sent.
    """
    host = tello.host
    sent = [o.command for o in tello.outcomes]
    assert [text for _, _, text in emu.commands(host)] == sent  # nothing re-sent, nothing extra
    emitted = [r for r in emu.replies(host) if r.sent is not None]
    got = received_in_order(tello)
    assert len(got) == len(emitted)
    index = {id(o): i + 1 for i, o in enumerate(tello.outcomes)}
    for (_, how, item), record in zip(got, emitted):
        assert item.text if how == "dropped" else item.reply.text == record.text
        if how == "credited":
            assert record.seq == index[id(item)], f"{item.command!r} was credited the reply to {record.command!r}"
        elif item.late_for is not None:
            assert record.command == item.late_for


def fly_one(ts=TS, **kw):
    """One drone, no keep-alive; it does not land by itself while the client waits out a fault."""
    kw.setdefault("keepalive", False)
    options = {"envelope": FlightEnvelope(idle_land_time=120.0)}
    return emulated_swarm(1, time_scale=ts, faults=kw.pop("faults", FaultConfig(late_delay=LATE)),
                          emulator_options=options, **kw)


# ---------------------------------------------------------------- the mission
def test_a_four_drone_swarm_flies_a_short_mission():
    starts = [(0.0, 0.5 * i, 0.0, 0.0) for i in range(4)]
    missions = [["takeoff", f"forward {100 + 50 * i}", "cw 90", "forward 50", "up 30", "land"] for i in range(4)]
    with emulated_swarm(4, time_scale=TS, seed=7, starts=starts, keepalive=False) as (emu, swarm):
        assert all(o.ok for o in swarm.connect().values())
        result = swarm.fly(missions)
        assert [m.ok for m in result.values()] == [True] * 4, [m.describe() for m in result.values()]
        for i, host in enumerate(emu.hosts):
            tello = swarm[host]
            assert_no_resend_and_right_attribution(emu, tello)
            truth = emu.truth(host)
            end = (truth["x"][-1], truth["y"][-1], truth["z"][-1], truth["yaw"][-1])
            assert end == pytest.approx(((100 + 50 * i) / 100, 0.5 * i - 0.5, 0.0, 90.0), abs=1e-6)
            assert truth["z"].max() == pytest.approx(1.1, abs=1e-6)
            takeoff = result[host].outcomes[0]
            assert 5.0 <= takeoff.duration <= 5.0 + 0.06 + 2.0  # emulated s, scheduling slack included
            history = tello.state_history()
            assert len(history) > 10 * (sum(o.duration for o in result[host].outcomes) - 2)
            assert all(r.host == host for r in history)
            assert np.all(np.diff([r.monotonic for r in history]) >= 0)
            assert max(r.state.h for r in history) == 110 and history[-1].state.h == 0
        assert emu.errors == []


def test_lock_step_with_a_barrier():
    missions = [["takeoff", "forward 200", "land"], ["takeoff", "forward 20", "land"]]
    with emulated_swarm(2, time_scale=TS, keepalive=False) as (emu, swarm):
        swarm.connect()
        result = swarm.fly(missions, barrier=True)
        a, b = (result[h].outcomes for h in emu.hosts)
        for step in (1, 2):  # nobody starts step k before everybody finished step k-1
            assert min(a[step].sent_at, b[step].sent_at) >= max(a[step - 1].replied_at, b[step - 1].replied_at)
        free = swarm.fly([["takeoff", "forward 200", "land"], ["takeoff", "forward 20", "land"]])
        a, b = (free[h].outcomes for h in emu.hosts)
        assert b[2].sent_at < a[1].replied_at  # without the barrier the short one lands first


def test_the_physics_is_the_same_at_any_time_scale():
    mission = ["takeoff", "speed 40", "forward 120", "ccw 45", "go 50 30 20 60", "land"]
    runs = {}
    for ts in (4.0, 8.0):
        with emulated_swarm(1, time_scale=ts, seed=3, keepalive=False) as (emu, swarm):
            swarm.connect()
            outcome = swarm.fly([mission])[emu.hosts[0]]
            truth = emu.truth(emu.hosts[0])
            runs[ts] = ([o.duration for o in outcome.outcomes], [truth[c][-1] for c in ("x", "y", "z", "yaw")])
    (d1, p1), (d2, p2) = runs[4.0], runs[8.0]
    assert p1 == pytest.approx(p2, abs=1e-9)  # the same end pose, exactly
    # durations in emulated s: a pause of the machine of t wall-clock seconds adds 8 t at time scale 8,
    # so 0.5 allows about 60 ms (a loaded 2-core machine compiling beside it paused a run at 25x by ~40 ms)
    assert d1 == pytest.approx(d2, abs=0.5)


# ------------------------------------------------------------------ faults
def test_a_lost_motion_reply_is_reported_not_resent():
    with fly_one() as (emu, swarm):
        t, host = swarm[0], emu.hosts[0]
        t.connect()
        assert t.takeoff().ok
        emu.inject(host, "reply_loss")
        out = t.forward(50)
        assert out.status is Status.TIMEOUT and out.reply is None and "not re-sent" in out.describe()
        assert emu.truth(host)["x"][-1] == pytest.approx(0.5)  # it did fly: the state stream would tell
        assert t.read("battery?").ok
        assert t.never_answered == ["forward 50"]
        assert [c for _, _, c in emu.commands(host)].count("forward 50") == 1
        assert_no_resend_and_right_attribution(emu, t)


def test_a_lost_read_reply_is_retried():
    with fly_one() as (emu, swarm):
        t, host = swarm[0], emu.hosts[0]
        t.connect()
        emu.inject(host, "reply_loss")
        out = t.read("battery?")
        assert out.ok and out.attempt == 2 and out.value == emu.drone(host).battery_percent
        assert [c for _, _, c in emu.commands(host)] == ["command", "battery?", "battery?"]


def test_a_duplicated_reply_is_dropped_and_not_credited_to_the_next_command(airborne):
    emu, t, host = airborne
    emu.inject(host, "duplicate")
    assert t.forward(50).ok
    assert t.set_speed(50).ok  # a quick "ok" right after: must be its own
    assert emu.stats(host)["duplicate"] == 1
    assert [d.reason for d in t.dropped] == ["unexpected"]
    assert_no_resend_and_right_attribution(emu, t)


def test_a_late_reply_is_dropped_not_credited_to_the_next_command(airborne):
    emu, t, host = airborne
    emu.inject(host, "late")  # the reply comes 12 s (emulated) after it is due
    out = t.forward(50)
    assert out.timed_out
    assert t.outstanding == ["forward 50"]
    follow = t.set_speed(60)  # waits for the late reply first
    assert follow.ok and not follow.unconfirmed  # the late reply came alone: nothing is missing
    late = [d for d in t.dropped if d.reason == "late"]
    assert [(d.text, d.late_for) for d in late] == [("ok", "forward 50")]
    assert late[0].received_at < follow.sent_at
    assert_no_resend_and_right_attribution(emu, t)


def test_the_late_reply_can_be_awaited_explicitly(airborne):
    emu, t, host = airborne
    emu.inject(host, "late")
    assert t.forward(50).timed_out
    late = t.wait_late_reply(10.0)
    assert late is not None and late.late_for == "forward 50" and late.reason == "late"
    assert t.outstanding == []
    turn = t.cw(90)
    assert turn.ok and not turn.unconfirmed
    assert_no_resend_and_right_attribution(emu, t)


def test_a_reordered_reply_is_not_taken_for_the_next_one(airborne):
    emu, t, host = airborne
    emu.inject(host, "reorder")  # held back until the next reply, then sent after it
    assert t.forward(50).timed_out
    turn = t.cw(90)
    assert turn.ok and turn.unconfirmed  # the held reply comes right behind it: it could have been either
    time.sleep(0.2)
    assert emu.stats(host)["reorder"] == 1
    assert [d.reason for d in t.dropped] == ["unexpected"]
    assert_no_resend_and_right_attribution(emu, t)


def test_error_not_joystick_is_reported_and_nothing_moves(airborne):
    emu, t, host = airborne
    emu.inject(host, "not_joystick")
    out = t.forward(100)
    assert out.status is Status.ERROR and out.reply.kind is ReplyKind.NOT_JOYSTICK
    assert emu.truth(host)["x"][-1] == 0.0
    with pytest.raises(Exception, match="Not joystick"):
        out.raise_for_error()
    assert t.forward(100).ok
    assert_no_resend_and_right_attribution(emu, t)


def test_lost_and_garbled_state_lines_and_stray_binary_datagrams_are_counted():
    with fly_one(keep_state_lines=True) as (emu, swarm):
        t, host = swarm[0], emu.hosts[0]
        garbled_seen = []
        sub = swarm.receiver.subscribe(lambda r: garbled_seen.append(r) if r.state is None else None, garbled=True)
        t.connect()
        emu.inject(host, "state_loss", 5)
        emu.inject(host, "garble", 4)
        emu.inject(host, "binary", 6)
        t.takeoff()
        assert t.read("battery?").ok
        time.sleep(0.3)
        assert t.land().ok
        emu.close()  # the stream stops: what was sent can be compared with what arrived
        time.sleep(0.1)
        sub.cancel()
        stats, rx, lines = emu.stats(host), swarm.receiver.stats(host), emu.state_lines(host)
        assert (stats["state_lost"], stats["state_garbled"]) == (5, 4)
        assert stats["binary_to_command"] == 3 and stats["binary_to_state"] == 3
        assert rx["garbled"] == 4 and len(garbled_seen) == 4
        assert rx["received"] + rx["garbled"] == len(lines) == stats["state_sent"]
        assert rx["binary"] == 3 and t.binary_dropped == 3
        assert [r.raw + "\r\n" for r in t.state_history()] == [ln for ln in lines if _parses(ln)]
        assert_no_resend_and_right_attribution(emu, t)


def _parses(line):
    try:
        parse_state(line)
    except ValueError:
        return False
    return True


def test_a_pause_in_the_state_stream_is_detected_as_stale():
    with emulated_swarm(2, time_scale=TS, keepalive=False, faults=FaultConfig(pause_duration=4.0)) as (emu, swarm):
        swarm.connect()
        a, b = emu.hosts
        assert swarm.receiver.stale_hosts() == []
        emu.inject(a, "pause")
        deadline = time.monotonic() + 2.0
        while not swarm.receiver.is_stale(a) and time.monotonic() < deadline:
            time.sleep(0.01)
        assert swarm.receiver.stale_hosts() == [a]
        assert swarm.receiver.age(a) > 1.0 and not swarm[b].state_is_stale()
        assert swarm.receiver.wait_for_state(a, timeout=10.0, after=time.monotonic()) is not None
        assert swarm.receiver.stale_hosts() == []


def test_state_from_an_unknown_sender_is_ignored():
    with fly_one() as (emu, swarm):
        host = emu.hosts[0]
        swarm[0].connect()
        rx = swarm.receiver
        before = rx.count(host)
        line = format_state(rx.latest(host).state).encode()
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as stranger:
            stranger.bind(("127.0.0.99", 0))
            for _ in range(5):
                stranger.sendto(line, rx.address)
        time.sleep(0.1)
        assert rx.ignored["127.0.0.99"] == 5
        assert "127.0.0.99" not in rx.hosts and rx.count(host) >= before
        with pytest.raises(ValueError, match="not in the fleet"):
            rx.latest("127.0.0.99")


# ------------------------------------------------------------ the client side
def test_out_of_range_commands_are_refused_before_anything_is_sent():
    with fly_one() as (emu, swarm):
        t, host = swarm[0], emu.hosts[0]
        t.connect()
        for bad in ("forward 501", "cw 0", "go 10 10 10 50", "speed 101", "flip l"):
            with pytest.raises(CommandError):
                t.send(bad)
        with pytest.raises(CommandError, match="argument x=19"):
            t.up(19)
        assert [c for _, _, c in emu.commands(host)] == ["command"]


def test_typed_reads():
    with fly_one() as (emu, swarm):
        t, host = swarm[0], emu.hosts[0]
        t.connect()
        assert t.battery() == emu.drone(host).battery_percent
        assert t.current_speed() == 100.0 and isinstance(t.current_speed(), float)
        assert t.serial_number() == emu.drone(host).serial and t.sdk_version() == 20
        assert isinstance(t.flight_time(), int) and isinstance(t.wifi_snr(), int)


def test_hooks_see_every_state_line_and_every_outcome():
    with fly_one() as (_, swarm):
        t = swarm[0]
        lines, events = [], []
        sub = swarm.receiver.subscribe(lines.append)
        cancel = t.subscribe(events.append)
        t.connect()
        t.takeoff()
        t.land()
        time.sleep(0.05)
        sub.cancel()
        cancel()
        history = [r for r in t.state_history() if r.monotonic <= lines[-1].monotonic]
        assert [r.raw for r in lines] == [r.raw for r in history[-len(lines):]]
        r = lines[-1]
        assert r.host == t.host and isinstance(r.wall, float) and r.state.bat == parse_state(r.raw).bat
        assert [e.command for e in events] == ["command", "takeoff", "land"]


def test_keepalive_keeps_a_hovering_drone_in_the_air():
    with emulated_swarm(1, time_scale=TS) as (emu, swarm):
        t, host = swarm[0], emu.hosts[0]
        t.connect()
        t.takeoff()
        time.sleep(22.0 / TS)  # 22 s emulated with nothing to do
        assert emu.drone(host).motors_on and t.keepalives_sent >= 3
        assert t.latest_state().state.h == 80
        assert t.land().ok
    with emulated_swarm(1, time_scale=TS, keepalive=False) as (emu, swarm):  # keepalive off: it lands by itself
        t, host = swarm[0], emu.hosts[0]
        t.connect()
        t.takeoff()
        time.sleep(22.0 / TS)
        assert not emu.drone(host).motors_on
        assert t.forward(50).reply.kind is ReplyKind.MOTOR_STOP and not t.airborne


def _interrupt_main_when(condition, timeout=10.0):
    main = threading.main_thread().ident

    def watch():
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if condition():
                signal.pthread_kill(main, signal.SIGINT)
                return
            time.sleep(0.002)
    thread = threading.Thread(target=watch, daemon=True)
    thread.start()
    return thread


def test_ctrl_c_lands_every_airborne_drone():
    with pytest.raises(KeyboardInterrupt):
        with emulated_swarm(2, time_scale=TS, keepalive=False) as (emu, swarm):
            swarm.connect()
            swarm.takeoff()
            raise KeyboardInterrupt
    for host in emu.hosts:
        assert [c for _, _, c in emu.commands(host)][-1] == "land"
        assert not emu.drone(host).motors_on and emu.truth(host)["z"][-1] == 0.0


def test_ctrl_c_during_a_mission_lands_and_a_second_one_sends_emergency():
    with emulated_swarm(2, time_scale=TS, keepalive=False) as (emu, swarm):
        swarm.connect()
        a, b = emu.hosts
        watcher = _interrupt_main_when(lambda: "forward 200" in [c for _, _, c in emu.commands(a)])
        with pytest.raises(KeyboardInterrupt):
            swarm.fly([["takeoff", "forward 200", "cw 90", "forward 100"], ["takeoff", "up 50", "back 300"]])
        watcher.join()
        for host in (a, b):  # each finished its command in flight, then landed
            cmds = [c for _, _, c in emu.commands(host)]
            assert cmds[-1] == "land" and "cw 90" not in cmds
            assert not emu.drone(host).motors_on
        swarm.takeoff()

        def last(host):
            return [c for _, _, c in emu.commands(host)][-1]
        first = _interrupt_main_when(lambda: last(a) == "forward 300")
        second = _interrupt_main_when(lambda: last(a) == "land" and last(b) == "land")
        with pytest.raises(KeyboardInterrupt):
            swarm.fly([["forward 300"], ["forward 300"]])  # Ctrl-C while flying, again while landing
        first.join()
        second.join()
        time.sleep(0.1)
        for host in (a, b):
            assert [c for _, _, c in emu.commands(host)][-1] == "emergency"
            assert not emu.drone(host).motors_on and emu.drone(host).segment.kind == "fall"


# ----------------------------------------------------------- sockets, addresses
def test_sockets_are_freed_on_exit_and_a_rerun_binds_the_same_ports():
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
        probe.bind(("127.0.0.1", 0))
        state_port = probe.getsockname()[1]
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
        probe.bind(("127.0.0.201", 0))
        drone_port = probe.getsockname()[1]
    for _ in range(2):  # the same cell, run twice
        with Emulator(hosts=["127.0.0.201", "127.0.0.202"], port=drone_port, state_port=state_port,
                      time_scale=TS) as emu, Swarm(emu.hosts, port=drone_port, state_port=state_port,
                                                   time_scale=TS, keepalive=False) as swarm:
            assert all(o.ok for o in swarm.connect().values())
            assert swarm[1].takeoff().ok
        assert open_objects() == []
    for addr in (("127.0.0.201", drone_port), ("127.0.0.202", drone_port), ("127.0.0.1", state_port)):
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as again:
            again.bind(addr)


def test_a_port_in_use_is_a_clear_error():
    with StateReceiver(port=0) as rx:
        with pytest.raises(PortInUseError, match="close_all"):
            StateReceiver(port=rx.port)
        with Emulator(1, port=0, state_port=rx.port) as emu:
            with pytest.raises(PortInUseError, match="already in use"):
                Emulator(hosts=emu.hosts, port=emu.addresses[0][1]).start()


def test_addresses_outside_loopback_are_refused(monkeypatch):
    monkeypatch.delenv("UAVPLAN_LOOPBACK_ONLY", raising=False)  # CI sets it; checked both ways (nothing sent)
    for make in (lambda: Emulator(base="192.168.100.11"), lambda: Emulator(hosts=["127.0.0.11", "10.0.0.1"]),
                 lambda: Emulator(drones=300, base="127.255.255.200"), lambda: Tello("192.168.100.11"),
                 lambda: Swarm(["127.0.0.11", "192.168.100.12"]), lambda: StateReceiver(bind_ip="0.0.0.0"),
                 lambda: StateReceiver(bind_ip="192.168.1.5")):
        with pytest.raises(AddressNotAllowedError):
            make()
    assert check_destination("192.168.100.11", "drone", allow_network=True) == "192.168.100.11"
    monkeypatch.setenv("UAVPLAN_LOOPBACK_ONLY", "1")
    with pytest.raises(AddressNotAllowedError, match="UAVPLAN_LOOPBACK_ONLY"):
        check_destination("192.168.100.11", "drone", allow_network=True)
    with Emulator(1, port=0, time_scale=TS) as emu:  # the emulator never sends outside loopback
        slot = emu._slot(emu.hosts[0])
        assert emu.call(lambda: emu._sendto(slot, b"ok", ("192.0.2.1", 8890))) is False
        assert emu.stats(emu.hosts[0])["refused"] == 1


# ---------------------------------------------------------------------- CLI
def test_uavplan_emulate_runs_a_fleet_in_the_foreground(tmp_path):
    log = tmp_path / "truth.csv"
    with StateReceiver(["127.0.0.61", "127.0.0.62"], port=0, time_scale=TS) as rx:
        proc = subprocess.Popen(
            [sys.executable, "-m", "uavplan", "emulate", "--drones", "2", "--base", "127.0.0.61", "--port", "0",
             "--state-port", str(rx.port), "--time-scale", str(TS), "--seed", "4", "--truth-log", str(log)],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env={**os.environ, "PYTHONUNBUFFERED": "1"})
        try:
            addresses = []
            while len(addresses) < 2:
                line = proc.stdout.readline()
                assert line, proc.stderr.read()
                m = re.match(r"drone \d+: ([\d.]+):(\d+)", line)
                if m:
                    addresses.append((m.group(1), int(m.group(2))))
            assert [a[0] for a in addresses] == ["127.0.0.61", "127.0.0.62"]
            with Swarm(addresses, receiver=rx, time_scale=TS, keepalive=False) as swarm:
                swarm.connect()
                result = swarm.fly([["takeoff", "forward 60", "land"], ["takeoff", "land"]])
                assert all(m.ok for m in result.values())
                assert rx.count("127.0.0.61") > 0
        finally:
            proc.send_signal(signal.SIGINT)
            out, err = proc.communicate(timeout=20)
        assert proc.returncode == 0, err
        assert "127.0.0.61: 4 commands" in out
    rows = log.read_text().splitlines()
    assert rows[0].startswith("host,t,x,y,z,yaw")
    last = [r for r in rows if r.startswith("127.0.0.61,")][-1].split(",")
    assert float(last[2]) == pytest.approx(0.6)


def test_uavplan_emulate_refuses_bad_options():
    for args in (["--base", "10.1.1.1"], ["--faults", "reply_loss=2"], ["--drift", "heading"]):
        proc = subprocess.run([sys.executable, "-m", "uavplan", "emulate", "--port", "0", *args],
                              capture_output=True, text=True, timeout=60)
        assert proc.returncode == 2 and "uavplan emulate:" in proc.stderr


def test_close_all_closes_what_a_notebook_left_open_and_lands_first():
    from uavplan.tello import close_all

    rx = StateReceiver(port=0, time_scale=TS)
    emu = Emulator(1, port=0, state_port=rx.port, time_scale=TS).start()
    swarm = Swarm(emu.addresses, receiver=rx, time_scale=TS)
    swarm.connect()
    swarm.takeoff()
    assert close_all() == 3 + len(swarm)  # swarm, its client, the receiver, the emulator
    assert open_objects() == []
    assert [c for _, _, c in emu.commands(emu.hosts[0])][-1] == "land"
    assert not emu.drone(emu.hosts[0]).motors_on
