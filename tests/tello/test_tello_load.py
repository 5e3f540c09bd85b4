"""Load: 50 emulated drones sending state at 10 Hz to one receiver.

The receiver must lose nothing beyond what the emulator injected: per drone, the lines
received equal the lines sent minus those garbled on purpose, garbled and binary
datagrams are counted exactly, and the rate is 10 Hz of emulated time.
"""

from __future__ import annotations

import time

import pytest

from uavplan.tello import FaultConfig, emulated_swarm
from uavplan.tello.testing import loopback_session

pytestmark = pytest.mark.udp


@pytest.fixture(autouse=True)
def loopback_only():
    with loopback_session() as guard:
        yield guard


def fleet_for(emulated_seconds, time_scale, drones=50):
    faults = FaultConfig(state_loss=0.01, garble=0.01, binary=0.01)
    with emulated_swarm(drones, time_scale=time_scale, seed=11, faults=faults, keepalive=False) as (emu, swarm):
        swarm.connect()
        start = time.monotonic()
        time.sleep(emulated_seconds / time_scale)
        elapsed = (time.monotonic() - start) * time_scale
        emu.close()  # stop the streams, then compare what was sent with what arrived
        time.sleep(0.2)
        rx = swarm.receiver
        for host in emu.hosts:
            sent, got = emu.stats(host), rx.stats(host)
            assert got["garbled"] == sent.get("state_garbled", 0), host
            assert got["received"] == sent["state_sent"] - sent.get("state_garbled", 0), host
            assert got["binary"] == sent.get("binary_to_state", 0), host
            assert len(rx.history(host)) == got["received"]
            assert 9.0 * elapsed <= sent["state_sent"] + sent.get("state_lost", 0) <= 11.0 * elapsed + 10
        injected = sum(emu.stats(h).get("state_lost", 0) + emu.stats(h).get("state_garbled", 0) for h in emu.hosts)
        assert injected > 0 and emu.errors == [] and rx.callback_errors == []
        assert sum(rx.count(h) for h in emu.hosts) > 9 * drones * elapsed * 0.95
        return rx


def test_fifty_drones_for_ten_seconds():
    fleet_for(emulated_seconds=10.0, time_scale=5.0)


@pytest.mark.slow
def test_fifty_drones_for_a_minute_at_real_rate():
    fleet_for(emulated_seconds=60.0, time_scale=1.0)
