"""Missions flown by the executor on the emulator, over real UDP on loopback.

Ground truth is the emulator's own: the commands it received (with their number and
time), the replies it sent or lost, and the true pose of every drone in the room frame.
The goal pads come from the room (voxel centres), the SDK timings from the envelope.
"""

from __future__ import annotations

import _thread
import functools
import threading

import pytest

from uavplan.data import path
from uavplan.fleet import plan_fleet
from uavplan.flight.executor import TRANSITIONS, DroneState, RecoveryPolicy
from uavplan.flight.fleet import emulated_fleet, fly_fleet
from uavplan.mission import Geofence, to_mission
from uavplan.sdk import DEFAULT_TIMING, parse_command
from uavplan.sdk.replay import replay
from uavplan.tello.emulator import Drift, FaultConfig
from uavplan.tello.testing import loopback_session
from uavplan.world.rooms import Room

pytestmark = pytest.mark.udp

TS = 10.0  # emulated seconds per wall second: a room of four drones flies in about 2-3 s
# The timing check runs slower: a stall of the test machine of 0.1 s of wall time is 0.5 s of emulated time
# there (1 s at TS); at 5x the client's quiet gap is its real 0.1 s, as for real drones.
TS_TIMING = 5.0
EDGES = {(t.source.value, t.trigger, t.target.value) for t in TRANSITIONS}


@pytest.fixture(autouse=True)
def loopback_only():
    """Nothing sent outside 127.0.0.0/8, nothing left open, no mission thread left running."""
    with loopback_session(thread_prefix="uavplan-mission") as guard:
        yield guard


@functools.cache
def room_plan(env: int):
    room = Room.load(path("environments", f"thesis-{env}.json"))
    return room, plan_fleet(room.voxel_map, room.drones, "tello")


def missions_for(env: int, style: str, ts: float = TS) -> dict:
    room, report = room_plan(env)
    fence = Geofence.from_voxel_map(room.voxel_map)
    timing = DEFAULT_TIMING.at_time_scale(ts)
    return {k: to_mission(p, report.limits, style, geofence=fence, timing=timing) for k, p in report.plans.items()}


def goal_pad(env: int, drone) -> tuple[float, float, float]:
    room, report = room_plan(env)
    x, y, _ = room.voxel_map.center((*report[drone].goal_cell, 0))
    return (x, y, room.voxel_map.origin[2])


def motions(emu, host) -> list[str]:
    return [text for _, _, text in emu.commands(host) if parse_command(text).is_motion]


def flown_motions(emu, host) -> list[str]:
    """Motions the drone carried out: received, and not refused with an error reply."""
    refused = {r.seq for r in emu.replies(host) if r.text.startswith("error")}
    return [text for seq, _, text in emu.commands(host) if parse_command(text).is_motion and seq not in refused]


def end_pose(emu, host) -> tuple[float, float, float, bool]:
    tr = emu.truth(host)
    return float(tr["x"][-1]), float(tr["y"][-1]), float(tr["z"][-1]), bool(tr["airborne"][-1])


def check_transitions(result) -> None:
    for r in result.results.values():
        assert all((src, trig, dst) in EDGES for _, src, trig, dst in r.transitions)


@pytest.mark.parametrize("style", ["thesis", "compact"])
@pytest.mark.parametrize("env", [1, 2, 3])
def test_four_drones_fly_each_thesis_room(env, style):
    missions = missions_for(env, style, TS_TIMING)
    with emulated_fleet(missions, time_scale=TS_TIMING) as (emu, clients):
        result = fly_fleet(missions, clients)
        assert emu.errors == []
        for k, m in missions.items():
            r, host = result[k], clients[k].host
            assert host == f"127.0.0.{10 + k}"  # drone n on the thesis's address n (Table II), by id
            assert r.state is DroneState.LANDED and r.steps_done == len(m) and not r.recovered and not r.reissued
            assert motions(emu, host) == [c for c in m.commands if parse_command(c).is_motion]
            x, y, z, airborne = end_pose(emu, host)
            assert (x, y, z) == pytest.approx(goal_pad(env, k), abs=0.01) and not airborne
            # the prediction against the emulated flight, both in emulated seconds
            assert abs(r.time_taken_s - r.predicted_s) <= 0.10 * r.predicted_s, (k, r.time_taken_s, r.predicted_s)
            # the drone's own busy time (command received -> reply due, by the emulator's clock)
            got = {c[0]: c[1] for c in emu.commands(host)}
            busy = sum(rec.due - got[rec.seq] for rec in emu.replies(host) if rec.command != "battery?")
            model = m.predicted_time_s - (len(m) - 1) * DEFAULT_TIMING.at_time_scale(TS_TIMING).command_gap_s
            assert busy == pytest.approx(model, rel=0.03)
        check_transitions(result)


def test_with_drift_the_drones_still_end_on_their_goal_pads():
    """Seeded drift (random walk 1 cm/sqrt(s), 0.2 deg/sqrt(s) of heading, 1 % length error): the true
    end is off the nominal one, but on the goal pad (a 0.5 m voxel: within 0.25 m of its centre)."""
    missions = missions_for(3, "compact")
    drift = Drift(position=1.0, heading=0.2, scale=0.01)
    with emulated_fleet(missions, time_scale=TS, seed=7, drift=drift) as (emu, clients):
        result = fly_fleet(missions, clients)
        assert result.all_landed
        offsets = []
        for k in missions:
            tr = emu.truth(clients[k].host)
            nominal = (tr["x_nominal"][-1], tr["y_nominal"][-1])
            assert nominal == pytest.approx(goal_pad(3, k)[:2], abs=0.01)
            gx, gy, _ = goal_pad(3, k)
            off = max(abs(tr["x"][-1] - gx), abs(tr["y"][-1] - gy))
            offsets.append(off)
            assert off < 0.25
        assert max(offsets) > 0.005  # the drift is really there


# ---------------------------------------------------------------------- faults
# Environment 2, drone 1: command, speed 50, takeoff, up 45, forward 250, ccw 90, forward 50, down 50, land
FAULTED = 1


def fly_with_fault(kind: str, step: int, style: str = "thesis"):
    missions = missions_for(2, style)
    # A late reply comes 10 s after it is due: past the executor's timeout, within the client's late window.
    # No keep-alive reads: a forced fault hits the next reply, which must be the step's, not a `battery?`'s.
    faults = FaultConfig(late_delay=10.0)
    with emulated_fleet(missions, time_scale=TS, faults=faults, keepalive=False) as (emu, clients):
        host = clients[FAULTED].host
        armed = []

        def inject(event):
            if event.drone == FAULTED and event.kind == "sent" and event.step == step and not armed:
                armed.append(event)
                if kind == "silent":  # the drone stops answering: no reply, no state
                    emu.inject(host, "reply_loss", 1000)
                    emu.pause_state(host, 1e6)
                else:
                    emu.inject(host, kind)

        result = fly_fleet(missions, clients, on_event=inject)
        assert armed and emu.errors == []
        others = {k: result[k] for k in missions if k != FAULTED}
        for k, r in others.items():  # the other drones finish, untouched
            assert r.state is DroneState.LANDED and r.steps_done == len(missions[k])
            assert end_pose(emu, clients[k].host)[:3] == pytest.approx(goal_pad(2, k), abs=0.01)
        check_transitions(result)
        return missions[FAULTED], result[FAULTED], result.log.events(FAULTED), emu, host


def policies(events) -> list[str]:
    return [e.data["action"] for e in events if e.kind == "policy"]


@pytest.mark.parametrize("step", [3, 4, 5], ids=["up", "forward", "ccw"])
def test_a_lost_reply_is_judged_from_the_state_and_never_resent(step):
    mission, r, events, emu, host = fly_with_fault("reply_loss", step)
    assert r.state is DroneState.LANDED and r.recovered[:1] == (step,) and r.reissued == ()
    # while the lost reply may still come, the next `ok`s may be its: each is taken only once the state confirms it
    unconfirmed = {e.step for e in events if e.kind == "reply" and e.data.get("unconfirmed")}
    assert set(r.recovered[1:]) <= unconfirmed
    assert "continue" in policies(events)
    assert motions(emu, host) == [c for c in mission.commands if parse_command(c).is_motion]  # each sent once
    assert end_pose(emu, host)[:3] == pytest.approx(goal_pad(2, FAULTED), abs=0.01)


def test_a_motion_flown_unseen_in_a_state_gap_is_never_flown_again():
    """Room 3, drone 3, compact style: the reply of `forward 100` is lost and the state stream stops for
    4 s while the drone flies it. Velocities integrated across the gap read "+0 cm"; that must not
    count as "did not move". `forward 100` is received once; the drone lands early (failed) where
    the one flight took it, or finishes on its pad: never a success off the pad."""
    missions = missions_for(3, "compact")
    drone = 3
    step = missions[drone].commands.index("forward 100")
    with emulated_fleet(missions, time_scale=TS, keepalive=False) as (emu, clients):
        host = clients[drone].host
        armed = []

        def inject(event):
            if event.drone == drone and event.kind == "sent" and event.step == step and not armed:
                armed.append(event)
                emu.inject(host, "reply_loss")
                emu.pause_state(host, 4.0)

        result = fly_fleet(missions, clients, on_event=inject)
        assert armed and emu.errors == []
        r = result[drone]
        assert motions(emu, host).count("forward 100") == 1 and r.reissued == ()
        x, y, z, airborne = end_pose(emu, host)
        assert z == 0.0 and not airborne
        if r.state is DroneState.LANDED:
            assert (x, y) == pytest.approx(goal_pad(3, drone)[:2], abs=0.01)
        else:
            assert r.state is DroneState.FAILED and r.steps_done == step
            m = missions[drone]
            flown_once = replay(m.commands[:step + 1], m.start_m, m.heading_deg).end.position
            assert (x, y) == pytest.approx(flown_once[:2], abs=0.01)
            assert (x, y) != pytest.approx(goal_pad(3, drone)[:2], abs=0.25)
        for k in missions:
            if k != drone:
                assert result[k].state is DroneState.LANDED
                assert end_pose(emu, clients[k].host)[:3] == pytest.approx(goal_pad(3, k), abs=0.01)
        check_transitions(result)


def test_a_late_reply_is_not_credited_to_the_next_command():
    mission, r, events, emu, host = fly_with_fault("late", 4)
    assert r.state is DroneState.LANDED and r.recovered == (4,)
    assert motions(emu, host) == [c for c in mission.commands if parse_command(c).is_motion]
    dropped = [e for e in events if e.kind == "dropped"]
    assert any(e.data["reason"] == "late" and e.data["late_for"] == "forward 250" for e in dropped)
    # every later step got its own reply: the one after the late `ok` waited for it
    replies = [e for e in events if e.kind == "reply" and e.step is not None and e.step > 4]
    assert [e.data["command"] for e in replies] == list(mission.commands[5:])
    assert all(e.data["reply"] == "ok" for e in replies)


def test_a_duplicated_reply_is_dropped():
    mission, r, events, emu, host = fly_with_fault("duplicate", 4)
    assert r.state is DroneState.LANDED and not r.recovered and not r.reissued
    assert motions(emu, host) == [c for c in mission.commands if parse_command(c).is_motion]
    assert any(e.kind == "dropped" for e in events)


@pytest.mark.parametrize("step", [4, 5], ids=["forward", "ccw"])
def test_not_joystick_is_reissued_once_because_the_drone_did_not_move(step):
    mission, r, events, emu, host = fly_with_fault("not_joystick", step)
    assert r.state is DroneState.LANDED and r.reissued == (step,)
    assert "re-issue" in policies(events)
    sent = motions(emu, host)
    assert sent.count(mission.commands[step]) == mission.commands.count(mission.commands[step]) + 1
    # ...but flown once: the drone's log without the refused command is the mission's motions
    assert flown_motions(emu, host) == [c for c in mission.commands if parse_command(c).is_motion]
    assert end_pose(emu, host)[:3] == pytest.approx(goal_pad(2, FAULTED), abs=0.01)


def test_a_refused_takeoff_is_reissued_on_the_ground():
    mission, r, _events, emu, host = fly_with_fault("no_imu", 2)
    assert r.state is DroneState.LANDED and r.reissued == (2,)
    assert flown_motions(emu, host) == [c for c in mission.commands if parse_command(c).is_motion]


def test_a_drone_that_stops_answering_is_landed_and_reported():
    mission, r, events, emu, host = fly_with_fault("silent", 4)
    assert r.state is DroneState.FAILED and "stopped answering" in r.reason
    assert policies(events)[-1] == "land"
    sent = motions(emu, host)
    before = [c for c in mission.commands[:5] if parse_command(c).is_motion]
    assert sent[:len(before)] == before and set(sent[len(before):]) == {"land"}  # no motion again; `land` may be
    _x, _y, z, airborne = end_pose(emu, host)
    assert z == 0.0 and not airborne  # it got the `land` and came down, though it said nothing
    assert [e.data["state"] for e in events if e.kind == "result"] == ["failed"]


def test_abort_all_lands_everyone_when_one_drone_fails():
    missions = missions_for(1, "thesis")
    with emulated_fleet(missions, time_scale=TS, keepalive=False) as (emu, clients):
        armed = []

        # drone 2's take-off is refused and, with no re-issue allowed, it fails on the ground once the
        # take-off's window is over (8.4 s), while the others fly (their missions take 17.6 s)
        def refuse(event):
            if event.drone == 2 and event.kind == "sent" and event.step == 2 and not armed:
                armed.append(event)
                emu.inject(clients[2].host, "no_imu")

        result = fly_fleet(missions, clients, on_event=refuse, abort_all=True, policy=RecoveryPolicy(max_reissue=0))
        assert result[2].state is DroneState.FAILED
        for k in (1, 3, 4):
            assert result[k].state in (DroneState.ABORTED, DroneState.LANDED)
            assert not end_pose(emu, clients[k].host)[3]
        assert any(result[k].state is DroneState.ABORTED for k in (1, 3, 4))


# ------------------------------------------------------------------ interrupts
def test_an_exception_in_an_event_listener_lands_every_drone():
    missions = missions_for(3, "thesis")
    with emulated_fleet(missions, time_scale=TS) as (emu, clients):
        def boom(event):
            if event.drone == 3 and event.kind == "sent" and event.step == 5:
                raise RuntimeError("listener failed")

        with pytest.raises(RuntimeError, match="listener failed") as info:
            fly_fleet(missions, clients, on_event=boom)
        result = info.value.fleet_result
        for k in missions:
            assert result[k].state is DroneState.ABORTED and result[k].on_floor
            assert not end_pose(emu, clients[k].host)[3] and end_pose(emu, clients[k].host)[2] == 0.0
            assert motions(emu, clients[k].host)[-1] == "land"
        assert motions(emu, clients[3].host)[:-1] == [c for c in missions[3].commands[:5]
                                                      if parse_command(c).is_motion]


def test_ctrl_c_lands_every_airborne_drone():
    missions = missions_for(1, "compact")
    with emulated_fleet(missions, time_scale=TS) as (emu, clients):
        timer = threading.Timer(0.9, _thread.interrupt_main)  # ~9 emulated s in: everyone airborne
        timer.start()
        try:
            with pytest.raises(KeyboardInterrupt) as info:
                fly_fleet(missions, clients)
        finally:
            timer.cancel()
        result = info.value.fleet_result
        assert result.interrupted
        for k in missions:
            assert result[k].state is DroneState.ABORTED and result[k].steps_done < len(missions[k])
            _x, _y, z, airborne = end_pose(emu, clients[k].host)
            assert z == 0.0 and not airborne


def test_barrier_mode_keeps_the_drones_in_step():
    missions = missions_for(2, "compact")
    with emulated_fleet(missions, time_scale=TS) as (_emu, clients):
        result = fly_fleet(missions, clients, mode="barrier")
        assert result.all_landed
        sent = {(k, e.step): e.t for k in missions for e in result.log.events(k) if e.kind == "sent"}
        done = {(k, e.step): e.t for k in missions for e in result.log.events(k)
                if e.kind == "reply" and e.step is not None}
        for (k, step), t in sent.items():
            for j in missions:
                if step >= 1 and step - 1 < len(missions[j]):
                    assert done[(j, step - 1)] <= t + 1e-6, (k, step, j)


def test_missions_and_clients_are_matched_by_id_not_position():
    missions = missions_for(1, "thesis")
    shuffled = {k: missions[k] for k in (3, 1, 4, 2)}
    with emulated_fleet(missions, time_scale=TS) as (emu, clients):
        reversed_clients = {k: clients[k] for k in (2, 4, 1, 3)}
        result = fly_fleet(shuffled, reversed_clients)
        for k in missions:
            assert result[k].host == clients[k].host
            assert motions(emu, clients[k].host) == [c for c in missions[k].commands if parse_command(c).is_motion]
