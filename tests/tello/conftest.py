"""Fixtures of the UDP tests: an emulated drone on loopback, connected and in the air."""

from __future__ import annotations

import pytest

from uavplan.sdk.envelope import FlightEnvelope
from uavplan.tello import FaultConfig, emulated_swarm

#: emulated seconds per wall second of the fixture's drone
TIME_SCALE = 20.0
#: how late (emulated s) a reply with the "late" fault comes: past a short move's timeout
LATE_S = 12.0


@pytest.fixture
def airborne():
    """``(emulator, client, host)``: one emulated drone at time scale 20, connected, taken off and
    hovering, with no keep-alive and an idle auto-land of 120 s (so that it does not land by
    itself while a test waits out a fault), and faults injected only by the test."""
    options = {"envelope": FlightEnvelope(idle_land_time=120.0)}
    with emulated_swarm(1, time_scale=TIME_SCALE, faults=FaultConfig(late_delay=LATE_S), keepalive=False,
                        emulator_options=options) as (emu, swarm):
        t, host = swarm[0], emu.hosts[0]
        assert t.connect().ok and t.takeoff().ok
        yield emu, t, host
