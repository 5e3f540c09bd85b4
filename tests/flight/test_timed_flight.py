"""Time-aware plans flown on the emulator, kept in step by the schedule gate.

The referee is the emulator's ground truth: every drone's true pose log, interpolated here
on one time grid every 0.05 emulated s, and the separation rule of Reibán 2021, Table I
(centres at least 0.5 m apart along x, or y, or z), computed in this file.
"""

from __future__ import annotations

import functools
import itertools
import time

import numpy as np
import pytest

from uavplan.constraints import FlightLimits, resolve_limits
from uavplan.data import path
from uavplan.fleet import plan_fleet
from uavplan.fleet.spacetime.schedule import step_timing_from_mission
from uavplan.flight.fleet import emulated_fleet, fly_fleet
from uavplan.flight.schedule_gate import fly_timed
from uavplan.mission.geofence import Geofence
from uavplan.mission.scheduled import timed_missions
from uavplan.tello.testing import loopback_session
from uavplan.world.rooms import Room
from uavplan.world.voxel_map import VoxelMap

pytestmark = pytest.mark.udp

TS = 10.0  # emulated seconds per wall second
DT = 0.05  # emulated seconds between samples of the truth
SEP = 0.5  # [m] along x, y and z
# the emulator integrates its motion in floating point: a drone parked one voxel from another is
# 0.5 m away to within a few hundredths of a millimetre; 1 mm is far below any real loss (0.5 m)
TOL = 1e-3
ONE_LAYER = FlightLimits(name="one-layer", takeoff_height_m=1.0, min_height_m=1.0, max_height_m=1.25)


@pytest.fixture(autouse=True)
def loopback_only():
    with loopback_session(thread_prefix="uavplan-mission") as guard:
        yield guard


def plan(voxel_map, drones, strategy):
    timing = step_timing_from_mission(ONE_LAYER, voxel_map.voxel_size, voxel_map.shape[2])
    return plan_fleet(voxel_map, drones, ONE_LAYER, strategy=strategy, timing=timing)


@functools.cache
def env3():
    room = Room.load(path("environments", "thesis-3.json"))
    return room.voxel_map, plan(room.voxel_map, room.drones, "cbs")


@functools.cache
def eight_drones():
    """A 10 x 10 x 4 room: four drones cross it along x, four along y, all in one layer."""
    vm = VoxelMap.from_voxels((10, 10, 4), [], 0.5)
    drones = ([(1 + n, (0, y), (9, 8 - y)) for n, y in enumerate((1, 3, 5, 7))]
              + [(5 + n, (x, 0), (10 - x, 9)) for n, x in enumerate((2, 4, 6, 8))])
    return vm, plan(vm, drones, "prioritized")


def truth_on_grid(emu, clients) -> dict:
    """Every drone's true (x, y, z) on one grid of emulated times over the whole flight."""
    logs = {k: emu.truth(c.host) for k, c in clients.items()}
    t = np.arange(min(lg["t"][0] for lg in logs.values()), max(lg["t"][-1] for lg in logs.values()) + DT, DT)
    return {k: np.stack([np.interp(t, lg["t"], lg[a]) for a in "xyz"], axis=1) for k, lg in logs.items()}


def losses(tracks) -> list:
    """(drone a, drone b, samples) of every pair closer than the separation along all three axes."""
    out = []
    for a, b in itertools.combinations(tracks, 2):
        apart = (np.abs(tracks[a] - tracks[b]) >= SEP - TOL).any(axis=1)
        if not apart.all():
            out.append((a, b, int((~apart).sum())))
    return out


def assert_on_goal_pads(emu, clients, voxel_map, report):
    for k, c in clients.items():
        tr = emu.truth(c.host)
        x, y, _ = voxel_map.center((*report[k].goal_cell, 0))
        assert (tr["x"][-1], tr["y"][-1], tr["z"][-1]) == pytest.approx((x, y, voxel_map.origin[2]), abs=0.01), k
        assert not tr["airborne"][-1], k


def mission_commands(emu, host) -> list:
    """(received, reply sent) [emulated s] of each mission command the drone got (keep-alive reads left out)."""
    replies = {r.seq: r.sent for r in emu.replies(host)}
    return [(t, replies.get(seq)) for seq, t, text in emu.commands(host) if not text.endswith("?")]


def fly(voxel_map, report, clients_wrap=None):
    missions = timed_missions(report, geofence=Geofence.from_voxel_map(voxel_map))
    assert set(missions) == set(report.schedules)
    with emulated_fleet({k: m.mission for k, m in missions.items()}, time_scale=TS, seed=0) as (emu, clients):
        flying = {k: (clients_wrap(k, c) if clients_wrap else c) for k, c in clients.items()}
        result = fly_timed(missions, flying, separation=(SEP, SEP, SEP))
        tracks = truth_on_grid(emu, clients)
        assert_on_goal_pads(emu, clients, voxel_map, report)
        sent = {k: mission_commands(emu, c.host) for k, c in clients.items()}
    for k, m in missions.items():
        assert len(sent[k]) == len(m.mission.steps), k  # every command once: nothing re-issued, nothing lost
    return missions, result, tracks, sent


def test_environment_3_one_layer_keeps_separation():
    vm, report = env3()
    assert report.all_planned
    # the crossing routes share the single cruise layer: some voxel is flown by two drones at different times
    assert {k for s in report.schedules.values() for k in s.cruise_layers} == {2}
    visits = [set(v for v in s.voxels if v[2] == 2) for s in report.schedules.values()]
    assert any(a & b for a, b in itertools.combinations(visits, 2))
    _missions, result, tracks, _sent = fly(vm, report)
    assert result.ok, (result.deadlock, result.fleet.table())
    assert losses(tracks) == []


def test_eight_drones_keep_separation_and_unsynchronised_do_not():
    vm, report = eight_drones()
    assert report.all_planned and len(report.schedules) == 8
    _missions, result, tracks, _sent = fly(vm, report)
    assert result.ok, (result.deadlock, result.fleet.table())
    assert losses(tracks) == []
    # the same missions flown each at its own pace (no gate, hovers dropped) lose the separation:
    # the referee above sees it, and the gate is what kept it
    missions = timed_missions(report)
    with emulated_fleet({k: m.mission for k, m in missions.items()}, time_scale=TS, seed=0) as (emu, clients):
        fly_fleet({k: m.mission for k, m in missions.items()}, clients, mode="parallel")
        assert losses(truth_on_grid(emu, clients))


class Late:
    """A client that holds one command back (a drone that falls behind)."""

    def __init__(self, client, command_index: int, delay_wall_s: float) -> None:
        self._client, self._index, self._delay = client, command_index, delay_wall_s
        self._sent = 0

    def send(self, command, *args, **kwargs):
        if self._sent == self._index:
            time.sleep(self._delay)
        self._sent += 1
        return self._client.send(command, *args, **kwargs)

    def __getattr__(self, name):
        return getattr(self._client, name)


def test_a_drone_that_falls_behind_makes_the_others_wait():
    vm, report = env3()
    late, held = 1, 6
    # drone 1 is held 4 emulated s before its third move (mission step 6); the others must wait for it
    missions, result, tracks, sent = fly(vm, report, lambda k, c: Late(c, held, 4.0 / TS) if k == late else c)
    assert result.ok, (result.deadlock, result.fleet.table())
    assert losses(tracks) == []
    waited = {k for k, _step, wall_s in result.waits if wall_s * TS > 1.0}
    assert waited - {late}, result.waits
    # no step planned to start after the held step ends was sent before the held step was done
    held_end_s = missions[late].step_at(held).end_s
    done_at = sent[late][held][1]
    later = [(k, s.first) for k, m in missions.items() if k != late for s in m.steps if s.start_s >= held_end_s - 1e-9]
    assert later
    assert all(sent[k][first][0] >= done_at for k, first in later), [(k, f, sent[k][f][0], done_at) for k, f in later]


@pytest.mark.parametrize("env", [1, 2])
def test_thesis_rooms_1_and_2_time_aware_keep_separation(env):
    """The other two thesis rooms, planned by CBS under the Tello's own limits, flown in sync."""
    room = Room.load(path("environments", f"thesis-{env}.json"))
    limits = "tello"
    timing = step_timing_from_mission(resolve_limits(limits), room.voxel_map.voxel_size, room.voxel_map.shape[2])
    report = plan_fleet(room.voxel_map, room.drones, limits, strategy="cbs", timing=timing)
    assert report.all_planned
    _missions, result, tracks, _sent = fly(room.voxel_map, report)
    assert result.ok, (result.deadlock, result.fleet.table())
    assert losses(tracks) == []
