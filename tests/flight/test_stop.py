"""Stopping a fleet flight from outside (a ``threading.Event``): every drone lands, each result says
which step it had reached, and a motion in flight is ended at once by the SDK's ``stop``.

The referee is the emulator: the commands each drone received and the replies it sent, and its
true pose at the end.
"""

from __future__ import annotations

import functools
import threading
import time

import pytest

from uavplan.constraints import FlightLimits
from uavplan.data import path
from uavplan.fleet import plan_fleet
from uavplan.fleet.spacetime.schedule import step_timing_from_mission
from uavplan.flight.executor import DroneState
from uavplan.flight.fleet import emulated_fleet, fly_fleet
from uavplan.flight.schedule_gate import fly_timed
from uavplan.mission import Geofence, to_mission
from uavplan.mission.scheduled import timed_missions
from uavplan.sdk import DEFAULT_TIMING, parse_command
from uavplan.tello.testing import loopback_session
from uavplan.world.rooms import Room

pytestmark = pytest.mark.udp

TS = 10.0
ONE_LAYER = FlightLimits(name="one-layer", takeoff_height_m=1.0, min_height_m=1.0, max_height_m=1.25)


@pytest.fixture(autouse=True)
def loopback_only():
    with loopback_session(thread_prefix="uavplan-") as guard:
        yield guard


@functools.cache
def room(env: int) -> Room:
    return Room.load(path("environments", f"thesis-{env}.json"))


def thesis_missions(env: int) -> dict:
    r = room(env)
    report = plan_fleet(r.voxel_map, r.drones, "tello")
    fence = Geofence.from_voxel_map(r.voxel_map)
    timing = DEFAULT_TIMING.at_time_scale(TS)
    return {k: to_mission(p, report.limits, "thesis", geofence=fence, timing=timing) for k, p in report.plans.items()}


def moves_received(emu, host) -> list[str]:
    return [text for _, _, text in emu.commands(host)
            if parse_command(text).is_motion and text not in ("takeoff", "land")]


def stop_when(condition, stop: threading.Event) -> threading.Thread:
    """Set ``stop`` as soon as ``condition()`` holds (at the latest after 30 s)."""
    def watch():
        deadline = time.monotonic() + 30.0
        while time.monotonic() < deadline and not condition():
            time.sleep(0.002)
        stop.set()
    thread = threading.Thread(target=watch, name="test-stopper", daemon=True)
    thread.start()
    return thread


def check_stopped(emu, clients, missions, result) -> None:
    stopped_moves = 0
    for k, m in missions.items():
        r, host = result[k], clients[k].host
        assert r.state is DroneState.ABORTED and r.stopped, (k, r)
        assert r.reason.startswith(f"stopped from outside at step {r.reached_step}"), r.reason
        assert 0 <= r.reached_step < len(m.steps) - 1  # not its last step (landing on the goal)
        assert r.reached_command == m.steps[r.reached_step].command
        assert r.steps_done == r.reached_step  # the step reached is not counted done
        assert r.on_floor is True
        tr = emu.truth(host)
        assert tr["z"][-1] == pytest.approx(room_floor(), abs=0.01) and not tr["airborne"][-1], k
        texts = [text for _, _, text in emu.commands(host)]
        if "stop" in texts:  # a motion was in flight: `stop` ended it, then only `land` (and reads) followed
            after = texts[texts.index("stop") + 1:]
            assert all(t == "land" or t.endswith("?") for t in after), after
            assert "land" in after
        if any(rec.text == "forced stop" for rec in emu.replies(host)):
            stopped_moves += 1
        # every move up to the step reached was sent once, none after it: a motion ended by stop is never re-sent
        sent_moves = moves_received(emu, host)
        planned = [s.command for s in m.steps[: r.reached_step + 1]
                   if s.is_motion and s.name not in ("takeoff", "land")]
        assert sent_moves in (planned, planned[:-1]), (sent_moves, planned)
    assert stopped_moves >= 1  # at least one drone was mid-move when the flight was stopped


def room_floor() -> float:
    return room(1).voxel_map.origin[2]


def test_fly_fleet_stop_event_lands_all_four_drones_where_they_are():
    missions = thesis_missions(1)
    assert len(missions) == 4
    stop = threading.Event()
    with emulated_fleet(missions, time_scale=TS) as (emu, clients):
        stopper = stop_when(lambda: all(len(moves_received(emu, c.host)) >= 2 for c in clients.values()), stop)
        result = fly_fleet(missions, clients, stop=stop)
        stopper.join(1.0)
        assert emu.errors == []
        check_stopped(emu, clients, missions, result)
        assert not result.all_landed and result.error is None


def test_fly_fleet_stop_set_before_the_start_takes_nothing_off():
    missions = thesis_missions(1)
    stop = threading.Event()
    stop.set()
    with emulated_fleet(missions, time_scale=TS) as (emu, clients):
        result = fly_fleet(missions, clients, stop=stop)
        for k in missions:
            r = result[k]
            assert r.state is DroneState.ABORTED and r.stopped and r.reached_step == 0 and r.steps_done == 0
            assert emu.commands(clients[k].host) == []


def test_fly_timed_stop_event_lands_every_drone_of_a_cbs_plan():
    r = room(3)
    timing = step_timing_from_mission(ONE_LAYER, r.voxel_map.voxel_size, r.voxel_map.shape[2])
    report = plan_fleet(r.voxel_map, r.drones, ONE_LAYER, strategy="cbs", timing=timing)
    assert report.all_planned
    missions = timed_missions(report, geofence=Geofence.from_voxel_map(r.voxel_map))
    plain = {k: m.mission for k, m in missions.items()}
    stop = threading.Event()
    with emulated_fleet(plain, time_scale=TS, seed=0) as (emu, clients):
        stopper = stop_when(lambda: any(len(moves_received(emu, c.host)) >= 2 for c in clients.values()), stop)
        result = fly_timed(missions, clients, separation=(0.5, 0.5, 0.5), stop=stop)
        stopper.join(1.0)
        assert emu.errors == []
        assert result.deadlock is None and not result.ok
        for k, m in plain.items():
            res, host = result.fleet[k], clients[k].host
            assert res.state is DroneState.ABORTED and res.stopped, (k, res)
            assert res.reached_command == m.steps[res.reached_step].command
            assert res.steps_done == res.reached_step
            tr = emu.truth(host)
            assert tr["z"][-1] == pytest.approx(r.voxel_map.origin[2], abs=0.01) and not tr["airborne"][-1], k
