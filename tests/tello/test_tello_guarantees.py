"""What the Tello client guarantees: unconfirmed replies, airborne from the state, keep-alive in
emulated time at any time scale, and the loopback-only switch.

Ground truth is the emulator's own logs (the replies it sent, with the command each answers
and when it left; the commands it received, with their emulated times) or a scripted UDP peer
that sends exactly the replies a test asks for.
"""

from __future__ import annotations

import heapq
import socket
import threading
import time
from concurrent.futures import ThreadPoolExecutor

import pytest

from uavplan.errors import InvalidInputError
from uavplan.sdk.envelope import FlightEnvelope
from uavplan.tello import AddressNotAllowedError, FaultConfig, Status, Tello, emulated_swarm
from uavplan.tello.addresses import check_destination, loopback_only
from uavplan.tello.client import DEFAULT_LATE_WINDOW, LATE_WALL_SLACK
from uavplan.tello.testing import loopback_session

pytestmark = pytest.mark.udp

TS = 20.0  # emulated seconds per wall second


@pytest.fixture(autouse=True)
def loopback_guard():
    with loopback_session() as guard:
        yield guard


class ScriptedDrone:
    """A loopback UDP peer that answers each command with the scripted ``(delay [emulated s], text)`` replies.

    A command missing from the script gets ``ok`` at once, a read ``87``; an empty list is a lost reply.
    """

    def __init__(self, script: dict[str, list[tuple[float, str]]], time_scale: float = TS) -> None:
        self.script, self.time_scale = script, time_scale
        self.received: list[str] = []
        self.sent: list[tuple[float, str, str]] = []  # (monotonic, text, the command it answers)
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.71", 0))
        self.sock.settimeout(0.002)
        self.address = self.sock.getsockname()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="scripted-drone", daemon=True)
        self._thread.start()

    def _run(self) -> None:
        due: list = []
        n = 0
        while not self._stop.is_set():
            try:
                data, peer = self.sock.recvfrom(2048)
            except TimeoutError:
                data = None
            if data is not None:
                text = data.decode()
                self.received.append(text)
                default = [(0.03, "87" if text.endswith("?") else "ok")]
                for delay, reply in self.script.get(text, default):
                    n += 1
                    heapq.heappush(due, (time.monotonic() + delay / self.time_scale, n, reply, peer, text))
            while due and due[0][0] <= time.monotonic():
                _, _, reply, peer, text = heapq.heappop(due)
                self.sent.append((time.monotonic(), reply, text))
                self.sock.sendto(reply.encode(), peer)

    def close(self) -> None:
        self._stop.set()
        self._thread.join(2.0)
        self.sock.close()

    def __enter__(self) -> ScriptedDrone:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def scripted_client(drone: ScriptedDrone, **kw) -> Tello:
    kw.setdefault("keepalive", False)
    return Tello(drone.address, time_scale=drone.time_scale, state_port=None, **kw)


def fly_one(ts=TS, **kw):
    """One emulated drone without keep-alive; it does not land by itself while the client waits out a fault."""
    kw.setdefault("keepalive", False)
    options = {"envelope": FlightEnvelope(idle_land_time=120.0)}
    return emulated_swarm(1, time_scale=ts, emulator_options=options, **kw)


# ------------------------------------------------------------ unconfirmed replies
def test_a_held_back_ok_delivered_during_a_later_motion_is_unconfirmed():
    """The emulator's default reorder hold (30 s): the `ok` of `up 45` is held back, the client times out
    and goes on with a 25 s `left 250`; the held `ok` arrives in the middle of it. It is credited to
    `left 250` (it fits, and no sequence number tells otherwise) but flagged, never as a clean success."""
    faults = FaultConfig()
    assert faults.reorder_hold == 30.0 and faults.late_delay == 6.0
    with fly_one(faults=faults) as (emu, swarm):
        t, host = swarm[0], emu.hosts[0]
        assert t.late_window >= max(faults.reorder_hold, faults.late_delay)
        t.connect()
        assert t.takeoff().ok
        assert t.set_speed(10).ok
        emu.inject(host, "reorder")
        up = t.up(45)
        assert up.timed_out
        left = t.left(250)
        assert left.ok and left.unconfirmed
        assert "unconfirmed" in left.describe()
        held = [r for r in emu.replies(host) if r.fault == "reorder"]
        assert [r.command for r in held] == ["up 45"]
        assert left.sent_at < held[0].monotonic <= left.replied_at  # what it was credited is the held reply
        deadline = time.monotonic() + 40.0 / TS
        while not t.dropped and time.monotonic() < deadline:
            time.sleep(0.01)
        own = [r for r in emu.replies(host) if r.command == "left 250"]
        assert own[0].due > emu.clock.at(left.replied_at)  # its own reply was not even due then
        assert [d.text for d in t.dropped] == ["ok"]  # the real reply of `left 250`, credited to nothing
        assert t.dropped[0].received_at >= own[0].monotonic
        assert emu.errors == []


def test_a_duplicate_does_not_account_for_a_missing_reply_but_an_extra_reply_does():
    """Scripted: `up 45` is never answered; `left 200` gets an `ok` and a copy right behind it. The copy
    may be a duplicate, so the missing reply may still come: `forward 100` is unconfirmed too. A lone
    extra `ok` after `cw 90` accounts for it: `back 100` is confirmed."""
    script = {"up 45": [], "left 200": [(2.2, "ok"), (2.2, "ok")], "forward 100": [(1.2, "ok")],
              "cw 90": [(1.0, "ok"), (3.5, "ok")], "back 100": [(1.2, "ok")]}
    with ScriptedDrone(script) as drone, scripted_client(drone, settle_window=1.0) as t:
        assert t.send("command").ok and not t.outcomes[-1].unconfirmed
        assert t.up(45).timed_out
        left = t.left(200)
        assert left.ok and left.unconfirmed
        assert t.outstanding == ["up 45"]
        forward = t.forward(100)
        assert forward.ok and forward.unconfirmed and t.outstanding == ["up 45"]
        cw = t.cw(90)
        assert cw.ok and cw.unconfirmed
        time.sleep(4.0 / TS)  # the lone extra `ok` comes while nothing is in flight
        assert t.outstanding == []
        back = t.back(100)
        assert back.ok and not back.unconfirmed
        assert [d.reason for d in t.dropped] == ["unexpected", "late"]
        assert drone.received == ["command", "up 45", "left 200", "forward 100", "cw 90", "back 100"]


def test_the_late_window_ends_and_replies_are_confirmed_again():
    """After a lost reply, a read's value cannot be a motion's `ok` (confirmed), a motion's `ok` within
    the late window is unconfirmed, and one after the window (extended by that credit) is confirmed."""
    script = {"forward 50": [], "right 50": [(0.8, "ok")], "left 50": [(0.8, "ok")]}
    with ScriptedDrone(script) as drone, scripted_client(drone, late_window=6.0, settle_window=0.5) as t:
        t.send("command")
        lost = t.forward(50)
        assert lost.timed_out and lost.describe().endswith("(check the state stream before deciding)")
        read = t.send("battery?")
        assert read.ok and read.value == 87 and not read.unconfirmed
        right = t.right(50)
        assert right.unconfirmed and t.outstanding == ["forward 50"]
        # the missing reply is `forward 50`'s or `right 50`'s: the window runs from the later timeout
        time.sleep(max(0.0, right.sent_at + right.timeout + 6.0 / TS + LATE_WALL_SLACK + 0.05 - time.monotonic()))
        assert t.outstanding == [] and t.never_answered == ["forward 50"]
        late = t.left(50)
        assert late.ok and not late.unconfirmed


def test_every_wrong_credit_under_heavy_faults_is_flagged():
    """Seeded faults at high rates (lost, late, held back, duplicated replies) with slow moves and pauses:
    every reply credited to the wrong command (found from the emulator's log) is unconfirmed."""
    faults = FaultConfig(reply_loss=0.12, late=0.1, reorder=0.12, duplicate=0.05)
    plan = ["takeoff", "speed 15", "forward 120", "right 100", "cw 90", "back 150", "up 40", "left 160",
            "ccw 45", "down 30", "forward 100", "right 120", "land"]
    pauses = {2: 14.0, 5: 22.0, 8: 9.0}
    seen = {"checked": 0, "wrong": 0}
    with fly_one(faults=faults, seed=4) as (emu, swarm):
        t, host = swarm[0], emu.hosts[0]
        received = []
        original = t._on_datagram

        def logged(data, at):
            received.append(at)
            original(data, at)
        t._on_datagram = logged
        t.connect()
        for i, command in enumerate(plan):
            t.send(command)
            if i in pauses:
                time.sleep(pauses[i] / TS)
        time.sleep(0.2)
        emitted = [r for r in emu.replies(host) if r.sent is not None]
        assert len(received) == len(emitted)
        by_time = dict(zip(received, emitted))
        commands = [(seq, emu.clock.start + at / TS, text) for seq, at, text in emu.commands(host)]
        for o in t.outcomes:
            if o.replied_at is None:
                continue
            seq = min(s for s, at, text in commands if text == o.command and at >= o.sent_at - 1e-3)
            seen["checked"] += 1
            if by_time[o.replied_at].seq != seq:
                seen["wrong"] += 1
                assert o.unconfirmed, f"{o.command!r} silently credited the reply to {by_time[o.replied_at].command!r}"
    assert seen["wrong"] >= 1 and seen["checked"] >= 8, seen  # the seed does produce misattributions


# ------------------------------------------------------------ airborne from the state
def test_a_lost_land_reply_leaves_the_client_on_the_floor_once_the_state_shows_it():
    with fly_one() as (emu, swarm):
        t, host = swarm[0], emu.hosts[0]
        t.connect()
        assert t.takeoff().ok and t.airborne
        emu.inject(host, "reply_loss")
        out = t.land()
        assert out.timed_out
        assert not emu.drone(host).motors_on
        assert not t.airborne  # the state has shown the floor for longer than state_confirm


def test_a_lost_takeoff_reply_is_airborne_and_the_spin_up_on_the_floor_does_not_clear_it():
    with fly_one() as (emu, swarm):
        t, host = swarm[0], emu.hosts[0]
        t.connect()
        samples = []
        stop = threading.Event()

        def sample():
            while not stop.is_set():
                samples.append((time.monotonic(), t.airborne))
                time.sleep(0.005)
        emu.inject(host, "reply_loss")
        watcher = threading.Thread(target=sample)
        watcher.start()
        try:
            out = t.takeoff()  # 2 s spinning up on the floor (h == 0, tof 10), then the climb
        finally:
            stop.set()
            watcher.join()
        assert out.timed_out and emu.drone(host).airborne
        during = [value for at, value in samples if at >= out.sent_at]
        assert len(during) > 10 and all(during)
        assert t.airborne


def test_a_client_opened_on_a_flying_drone_knows_it_is_airborne_and_lands_it():
    with fly_one() as (emu, swarm):
        first, host = swarm[0], emu.hosts[0]
        first.connect()
        assert first.takeoff().ok
        with Tello(emu.addresses[0], time_scale=TS, state_receiver=swarm.receiver, keepalive=False,
                   envelope=emu.envelope) as second:
            deadline = time.monotonic() + 3.0 / TS
            while not second.airborne and time.monotonic() < deadline:
                time.sleep(0.005)
            assert second.airborne and not second.outcomes
        # land_on_exit: it landed what the state showed in the air
        assert [c for _, _, c in emu.commands(host)][-1] == "land"
        assert not emu.drone(host).motors_on
        deadline = time.monotonic() + 3.0 / TS
        while first.airborne and time.monotonic() < deadline:
            time.sleep(0.005)
        assert not first.airborne  # the first client was told nothing, the state says it


# ------------------------------------------------------------ keep-alive
def _hover_with_a_lost_takeoff_reply(ts: float) -> dict:
    """Take off, lose the reply (the client waits 20 s for it), then stay idle: 20+ s of hovering."""
    envelope = FlightEnvelope(takeoff_time=2.0, spinup_time=0.5)
    with emulated_swarm(1, time_scale=ts, emulator_options={"envelope": envelope}) as (emu, swarm):
        t, host = swarm[0], emu.hosts[0]
        t.connect()
        emu.inject(host, "reply_loss")
        out = t.takeoff()
        time.sleep(3.0 / ts)
        now = emu.clock.now()
        times = [at for _, at, text in emu.commands(host) if text != "command"]
        takeoff_end = times[0] + envelope.takeoff_time
        gaps = [b - a for a, b in zip(times, times[1:])] + [now - times[-1]]
        swarm.close(land=False)  # no landing to wait for at time scale 1
        return {"timed_out": out.timed_out, "idle": now - takeoff_end, "max_gap": max(gaps),
                "motors_on": emu.drone(host).motors_on, "auto_land": emu.drone(host).auto_landing,
                "limit": envelope.idle_land_time, "errors": emu.errors,
                "replies": [r.text for r in emu.replies(host) if r.sent is not None]}


def test_the_keepalive_holds_a_hovering_drone_up_at_every_time_scale():
    """At time scales 1, 10 and 20 a hovering drone is kept up over 20 emulated s without a command of the
    caller, most of it while the client waits for a lost take-off reply; the largest gap between commands
    the drone received stays under its 15 s auto-land limit."""
    scales = (1.0, 10.0, 20.0)
    with ThreadPoolExecutor(len(scales)) as pool:
        runs = dict(zip(scales, pool.map(_hover_with_a_lost_takeoff_reply, scales)))
    for ts, run in runs.items():
        assert run["timed_out"] and run["idle"] >= 20.0, (ts, run)
        assert run["motors_on"] and not run["auto_land"], (ts, run)
        assert "error Auto land" not in run["replies"] and run["errors"] == []
        assert run["max_gap"] < run["limit"], (ts, run["max_gap"])


def test_keepalive_reads_beside_a_slow_motion_leave_its_ok_to_it():
    with emulated_swarm(1, time_scale=TS) as (emu, swarm):
        t, host = swarm[0], emu.hosts[0]
        t.connect()
        assert t.takeoff().ok and t.set_speed(10).ok
        before = t.keepalives_sent
        out = t.forward(120)  # 12 s: keep-alive reads go out while it flies
        assert out.ok and not out.unconfirmed and out.status is Status.OK
        assert out.duration == pytest.approx(12.07, abs=1.5)
        assert t.keepalives_sent - before >= 1
        texts = [text for _, _, text in emu.commands(host)]
        assert texts.count("forward 120") == 1 and "battery?" in texts[texts.index("forward 120"):]
        assert t.dropped == [] and abs(t.last_battery - emu.drone(host).battery_percent) <= 1


# ------------------------------------------------------------ UAVPLAN_LOOPBACK_ONLY
@pytest.mark.parametrize("value", ["1", "true", "TRUE", " yes ", "On", "\ton\n"])
def test_true_values_forbid_the_network_and_never_suggest_allow_network(monkeypatch, value):
    monkeypatch.setenv("UAVPLAN_LOOPBACK_ONLY", value)
    assert loopback_only() is True
    for allow in (True, False):
        for address in ("192.168.100.11", "0.0.0.0", ""):
            with pytest.raises(AddressNotAllowedError) as info:
                check_destination(address, "drone 1", allow_network=allow)
            message = str(info.value)
            assert "UAVPLAN_LOOPBACK_ONLY" in message and "allow_network" not in message
            assert message.startswith("drone 1: ")
    with pytest.raises(AddressNotAllowedError, match="UAVPLAN_LOOPBACK_ONLY"):
        Tello("192.168.100.11", allow_network=True)
    assert check_destination("127.0.0.11", "drone 1", allow_network=False) == "127.0.0.11"


@pytest.mark.parametrize("value", ["0", "false", "FALSE", " no ", "Off", "", "  ", None])
def test_false_values_leave_it_to_allow_network(monkeypatch, value):
    if value is None:
        monkeypatch.delenv("UAVPLAN_LOOPBACK_ONLY", raising=False)
    else:
        monkeypatch.setenv("UAVPLAN_LOOPBACK_ONLY", value)
    assert loopback_only() is False
    assert check_destination("192.168.100.11", "drone 1", allow_network=True) == "192.168.100.11"
    with pytest.raises(AddressNotAllowedError, match="pass allow_network=True"):
        check_destination("192.168.100.11", "drone 1", allow_network=False)


@pytest.mark.parametrize("value", ["2", "maybe", "ture", "yes please", "-1", "y"])
def test_unknown_values_are_refused_never_taken_as_no(monkeypatch, value):
    monkeypatch.setenv("UAVPLAN_LOOPBACK_ONLY", value)
    for call in (loopback_only, lambda: check_destination("192.168.100.11", "drone 1", allow_network=True),
                 lambda: Tello("192.168.100.11", allow_network=True)):
        with pytest.raises(InvalidInputError) as info:
            call()
        message = str(info.value)
        assert "UAVPLAN_LOOPBACK_ONLY" in message and repr(value) in message and "\n" not in message


def test_the_default_late_window_covers_the_emulators_fault_delays():
    faults = FaultConfig()
    assert DEFAULT_LATE_WINDOW >= max(faults.late_delay, faults.reorder_hold, faults.duplicate_delay)
    with emulated_swarm(1, time_scale=TS, keepalive=False, faults=FaultConfig(reorder_hold=50.0)) as (_, swarm):
        assert swarm[0].late_window >= 50.0
