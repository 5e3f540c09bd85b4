"""The state-stream verdicts the executor's policy rests on, from synthetic state lines of known motions."""

from __future__ import annotations

import pytest

from uavplan.flight.assess import Verdict, assess, displacement_cm, is_moving
from uavplan.mission.mission import MissionStep
from uavplan.sdk.state import TelloState
from uavplan.tello.state_receiver import StateRecord


def state(vgx=0, vgy=0, vgz=0, yaw=0, tof=125, h=None) -> TelloState:
    h = (round(tof / 10) * 10 if tof > 10 else 0) if h is None else h
    return TelloState(pitch=0, roll=0, yaw=yaw, vgx=vgx, vgy=vgy, vgz=vgz, templ=60, temph=63, tof=tof, h=h, bat=90,
                      baro=100.0, time=10, agx=0.0, agy=0.0, agz=-1000.0)


def records(states, dt=0.1, t0=100.0):
    """One line every ``dt`` s (time_scale 1), starting at ``t0``."""
    return [StateRecord("127.0.0.11", t0 + i * dt, 0.0, "", s) for i, s in enumerate(states)]


def step(command, start=(0.0, 0.0, 1.25), end=(1.0, 0.0, 1.25), yaw0=0.0, yaw1=0.0, purpose="move"):
    return MissionStep(4, command, purpose, 1, 2.4, start, end, yaw0, yaw1)


def judge(s, lines, heading=0.0, fresh=True):
    return assess(s, lines[0], lines[1:], heading_deg=heading, time_scale=1.0, fresh=fresh)


FORWARD = step("forward 100")


def test_a_flown_move_is_done():
    # 2 s at 50 cm/s (vgx is -5 dm/s flying forward), then 1 s of hovering
    lines = records([state()] + [state(vgx=-5)] * 21 + [state()] * 10)
    a = judge(FORWARD, lines)
    assert a.verdict is Verdict.DONE
    assert a.observed == pytest.approx(100.0, abs=6)


def test_a_move_that_never_started_is_not_flown():
    a = judge(FORWARD, records([state()] * 12))
    assert a.verdict is Verdict.NOT_FLOWN and a.observed == 0


def test_half_a_move_is_partial():
    lines = records([state()] + [state(vgx=-5)] * 10 + [state()] * 10)  # 1 s: 50 cm of 100
    assert judge(FORWARD, lines).verdict is Verdict.PARTIAL


def test_a_move_in_the_wrong_direction_is_not_done():
    lines = records([state()] + [state(vgy=5)] * 21 + [state()] * 10)  # 100 cm to the left instead
    assert judge(FORWARD, lines).verdict is not Verdict.DONE


def test_a_drone_still_moving_is_held():
    lines = records([state()] + [state(vgx=-5)] * 10)
    assert judge(FORWARD, lines).verdict is Verdict.MOVING


def test_no_fresh_state_is_silent():
    lines = records([state()] + [state()] * 5)
    assert judge(FORWARD, lines, fresh=False).verdict is Verdict.SILENT
    assert judge(FORWARD, lines[:1]).verdict is Verdict.SILENT  # nothing since the command


def test_the_take_off_frame_is_turned_by_the_heading():
    """Facing +y (yaw -90), `forward 100` moves the room's +y: forward in the take-off frame, since the
    velocities are given in the frame the drone had at take-off."""
    s = step("forward 100", end=(0.0, 1.0, 1.25), yaw0=-90, yaw1=-90)
    lines = records([state()] + [state(vgx=-5)] * 21 + [state()] * 10)
    assert judge(s, lines, heading=-90.0).verdict is Verdict.DONE
    # with the drone taking off facing +x, the same room move is to its left (vgy > 0)
    lines = records([state()] + [state(vgy=5)] * 21 + [state()] * 10)
    assert judge(s, lines, heading=0.0).verdict is Verdict.DONE


@pytest.mark.parametrize("tof_end,verdict", [(175, Verdict.DONE), (125, Verdict.NOT_FLOWN), (150, Verdict.PARTIAL)])
def test_vertical_moves_are_judged_by_height(tof_end, verdict):
    s = step("up 50", end=(0.0, 0.0, 1.75))
    lines = records([state(tof=125)] * 3 + [state(tof=tof_end)] * 8)
    assert judge(s, lines).verdict is verdict


@pytest.mark.parametrize("yaw_end,verdict", [(-90, Verdict.DONE), (0, Verdict.NOT_FLOWN), (-40, Verdict.PARTIAL)])
def test_turns_are_judged_by_heading(yaw_end, verdict):
    s = step("ccw 90", end=(0.0, 0.0, 1.25), yaw1=-90, purpose="turn")
    lines = records([state(yaw=0)] * 3 + [state(yaw=yaw_end)] * 8)
    assert judge(s, lines).verdict is verdict


def test_a_half_turn_counts_either_way_round():
    s = step("cw 180", end=(0.0, 0.0, 1.25), yaw1=180, purpose="turn")
    lines = records([state(yaw=0)] * 3 + [state(yaw=-180)] * 8)  # the SDK wraps yaw to -180..180
    assert judge(s, lines).verdict is Verdict.DONE


def test_takeoff_and_land():
    takeoff = MissionStep(2, "takeoff", "takeoff", None, 5.1, (0, 0, 0), (0, 0, 0.8))
    on_ground = records([state(tof=10, h=0)] * 8)
    assert judge(takeoff, on_ground).verdict is Verdict.NOT_FLOWN
    assert judge(takeoff, records([state(tof=10, h=0)] + [state(tof=80)] * 8)).verdict is Verdict.DONE
    land = MissionStep(8, "land", "land", 3, 3.3, (0, 0, 0.75), (0, 0, 0))
    assert judge(land, records([state(tof=75)] + [state(tof=10, h=0)] * 8)).verdict is Verdict.DONE
    assert judge(land, records([state(tof=75)] * 9)).verdict is Verdict.NOT_FLOWN


def test_displacement_integrates_the_velocities_by_trapezoids():
    lines = records([state(vgx=0), state(vgx=-10), state(vgx=-10), state(vgx=0)], dt=0.5)
    # 0 -> 100 cm/s in 0.5 s (25 cm), 0.5 s at 100 cm/s (50 cm), back to 0 in 0.5 s (25 cm)
    assert displacement_cm(lines, 1.0) == pytest.approx((100.0, 0.0, 0.0))
    assert displacement_cm(lines, 2.0) == pytest.approx((200.0, 0.0, 0.0))  # emulated time runs twice as fast


def test_is_moving_looks_only_at_the_last_half_second():
    lines = records([state(vgx=-5)] * 5 + [state()] * 6)
    assert not is_moving(lines, 1.0)
    assert is_moving(lines[:7], 1.0)
