"""The SDK's ``stop`` (hover at once, accepted at any time): grammar, emulated drone, client over UDP."""

from __future__ import annotations

import threading
import time

import numpy as np
import pytest

from uavplan.sdk import parse_command, parse_reply
from uavplan.sdk.commands import CommandKind
from uavplan.sdk.errors import CommandError
from uavplan.sdk.replies import ReplyKind
from uavplan.tello.emulator import Drift, EmulatedDrone, FaultConfig, FaultInjector
from uavplan.tello.outcome import Status


def test_stop_parses_takes_no_argument_and_has_no_range():
    cmd = parse_command("stop")
    assert cmd.kind is CommandKind.CONTROL and cmd.args == () and cmd.text == "stop"
    assert cmd.expects_reply and not cmd.is_motion
    with pytest.raises(CommandError, match="takes 0 argument"):
        parse_command("stop 100")


def _drone() -> EmulatedDrone:
    return EmulatedDrone(0, np.random.default_rng(3), FaultInjector(FaultConfig(), np.random.default_rng(4)),
                         drift=Drift())


def _run_until_reply(drone: EmulatedDrone, text: str, t: float, limit: float = 30.0) -> tuple[str, float]:
    out = drone.receive(text, t)
    while not out and t < limit:
        t += 0.05
        out = drone.poll(t)
    return out[-1].text, max(t, out[-1].at)


def test_the_emulated_drone_ends_a_long_move_where_it_is_and_hovers():
    drone = _drone()
    t = 0.0
    for text in ("command", "takeoff", "speed 50"):
        reply, t = _run_until_reply(drone, text, t)
        assert reply == "ok", text
    x0 = drone.nominal(t).pose.x
    assert drone.receive("forward 300", t) == []  # 300 cm at 50 cm/s: about 6 s
    stop_at = t + 2.5
    assert drone.poll(stop_at) == []
    out = drone.receive("stop", stop_at)
    # the move is answered `forced stop`, then `stop` is answered `ok`, both at once
    assert [(o.text, o.command) for o in out] == [("forced stop", "forward 300"), ("ok", "stop")]
    assert out[0].at == out[1].at and parse_reply(out[0].text).kind is ReplyKind.FORCED_STOP
    x_stop = drone.nominal(stop_at).pose.x
    assert x0 + 50.0 < x_stop < x0 + 300.0 - 50.0
    for later in (stop_at + 1.0, stop_at + 5.0):
        assert drone.poll(later) == []  # no reply of the move comes later
        motion = drone.nominal(later)
        assert motion.pose.x == pytest.approx(x_stop, abs=1e-6) and np.allclose(motion.velocity, 0.0)
        assert drone.airborne
    reply, _ = _run_until_reply(drone, "forward 20", stop_at + 5.0)
    assert reply == "ok"  # it takes the next command: the action is over


def test_stop_is_answered_on_the_ground_and_does_not_cut_a_landing_short():
    drone = _drone()
    reply, t = _run_until_reply(drone, "command", 0.0)
    assert [o.text for o in drone.receive("stop", t)] == ["ok"]
    reply, t = _run_until_reply(drone, "takeoff", t)
    assert reply == "ok"
    drone.receive("land", t)
    assert [o.text for o in drone.receive("stop", t + 0.5)] == ["ok"]
    reply, t = _run_until_reply(drone, "battery?", t + 6.0)
    assert not drone.flying and drone.nominal(t).pose.z == pytest.approx(0.0)


def test_the_client_stops_a_forward_300_in_flight_over_udp(airborne):
    emu, t, host = airborne
    assert t.set_speed(30).ok  # 300 cm at 30 cm/s: about 10 emulated s, half a wall second
    x0 = float(emu.truth(host)["x"][-1])
    result = {}
    mover = threading.Thread(target=lambda: result.setdefault("move", t.forward(300)))
    mover.start()
    deadline = time.monotonic() + 5.0
    while float(emu.truth(host)["x"][-1]) < x0 + 0.4:
        assert time.monotonic() < deadline, "the move did not start"
        time.sleep(0.002)
    sent = t.stop()
    mover.join(5.0)
    assert not mover.is_alive()
    assert sent.status is Status.SENT  # beside the move in flight, not after it
    move = result["move"]
    assert move.status is Status.ERROR and move.reply.kind is ReplyKind.FORCED_STOP
    time.sleep(0.1)  # 2 emulated s of hover
    truth = emu.truth(host)
    x_end = float(truth["x"][-1])
    assert x0 + 0.4 <= x_end < x0 + 3.0 - 0.5  # between the start and the end of the move
    recent = truth["t"] >= truth["t"][-1] - 1.0
    assert np.ptp(truth["x_nominal"][recent]) < 1e-6 and truth["airborne"][-1]  # it hovers
    assert [text for _, _, text in emu.commands(host) if text in ("forward 300", "stop")] == ["forward 300", "stop"]
    assert t.stop().ok  # hovering, nothing in flight: sent like any command, answered ok
