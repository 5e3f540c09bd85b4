"""The state-stream verdicts the executor's policy rests on, from synthetic state lines of known motions.

Every step here expects 2.4 s, so its window (the longest it can take) is 2.4 × 1.25 + 2 = 5 s from
sending; "not flown" needs lines covering all of it, so those cases get :func:`covering` lines.
"""

from __future__ import annotations

import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from uavplan.flight.assess import Tolerances, Verdict, assess, coverage, displacement_cm, is_moving, longest_s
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


def covering(states, n=56):
    """``states`` followed by the last one repeated, ``n`` lines in all: 5.5 s at 10 Hz, past a 5 s window."""
    return list(states) + [states[-1]] * (n - len(states))


def step(command, start=(0.0, 0.0, 1.25), end=(1.0, 0.0, 1.25), yaw0=0.0, yaw1=0.0, purpose="move"):
    return MissionStep(4, command, purpose, 1, 2.4, start, end, yaw0, yaw1)


def judge(s, lines, heading=0.0, fresh=True, time_scale=1.0, **window):
    """Judge ``s`` from ``lines``: the first is the last line before sending, sent 10 ms after it."""
    sent = lines[0].monotonic + 0.01 / time_scale
    return assess(s, lines[0], lines[1:], heading_deg=heading, time_scale=time_scale, fresh=fresh, sent_at=sent,
                  **window)


FORWARD = step("forward 100")


def test_a_flown_move_is_done():
    # 2 s at 50 cm/s (vgx is -5 dm/s flying forward), then 1 s of hovering
    lines = records([state()] + [state(vgx=-5)] * 21 + [state()] * 10)
    a = judge(FORWARD, lines)
    assert a.verdict is Verdict.DONE
    assert a.observed == pytest.approx(100.0, abs=6)


def test_a_move_that_never_started_is_not_flown():
    a = judge(FORWARD, records(covering([state()])))
    assert a.verdict is Verdict.NOT_FLOWN and a.observed == 0 and a.gap_s == pytest.approx(0.1)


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
    lines = records(covering([state(tof=125)] * 3 + [state(tof=tof_end)] * 8))
    assert judge(s, lines).verdict is verdict


@pytest.mark.parametrize("yaw_end,verdict", [(-90, Verdict.DONE), (0, Verdict.NOT_FLOWN), (-40, Verdict.PARTIAL)])
def test_turns_are_judged_by_heading(yaw_end, verdict):
    s = step("ccw 90", end=(0.0, 0.0, 1.25), yaw1=-90, purpose="turn")
    lines = records(covering([state(yaw=0)] * 3 + [state(yaw=yaw_end)] * 8))
    assert judge(s, lines).verdict is verdict


def test_a_half_turn_counts_either_way_round():
    s = step("cw 180", end=(0.0, 0.0, 1.25), yaw1=180, purpose="turn")
    lines = records([state(yaw=0)] * 3 + [state(yaw=-180)] * 8)  # the SDK wraps yaw to -180..180
    assert judge(s, lines).verdict is Verdict.DONE


def test_takeoff_and_land():
    takeoff = MissionStep(2, "takeoff", "takeoff", None, 5.1, (0, 0, 0), (0, 0, 0.8))
    on_ground = records([state(tof=10, h=0)] * 90)  # its window: 5.1 × 1.25 + 2 = 8.4 s
    assert judge(takeoff, on_ground).verdict is Verdict.NOT_FLOWN
    assert judge(takeoff, records([state(tof=10, h=0)] + [state(tof=80)] * 8)).verdict is Verdict.DONE
    land = MissionStep(8, "land", "land", 3, 3.3, (0, 0, 0.75), (0, 0, 0))
    assert judge(land, records([state(tof=75)] + [state(tof=10, h=0)] * 8)).verdict is Verdict.DONE
    assert judge(land, records([state(tof=75)] * 70)).verdict is Verdict.NOT_FLOWN


def test_displacement_integrates_the_velocities_by_trapezoids():
    lines = records([state(vgx=0), state(vgx=-10), state(vgx=-10), state(vgx=0)], dt=0.5)
    # 0 -> 100 cm/s in 0.5 s (25 cm), 0.5 s at 100 cm/s (50 cm), back to 0 in 0.5 s (25 cm)
    assert displacement_cm(lines, 1.0) == pytest.approx((100.0, 0.0, 0.0))
    assert displacement_cm(lines, 2.0) == pytest.approx((200.0, 0.0, 0.0))  # emulated time runs twice as fast


def test_is_moving_looks_only_at_the_last_half_second():
    lines = records([state(vgx=-5)] * 5 + [state()] * 6)
    assert not is_moving(lines, 1.0)
    assert is_moving(lines[:7], 1.0)


# ------------------------------------------------------------ the window rule
def test_a_move_flown_while_the_state_stream_paused_is_unknown_not_unflown():
    """Hovering before and after, the whole `forward 100` (2 s at 50 cm/s) inside a 3 s gap: the
    integral across the gap is 0 cm, which must not read as "did not move"."""
    before = records([state()] * 3)
    after = records(covering([state()], n=30), t0=before[-1].monotonic + 3.0)
    a = judge(FORWARD, before + after)
    assert a.verdict is Verdict.UNKNOWN and not a.pending
    assert a.gap_s == pytest.approx(3.0) and "gap" in a.detail


def test_a_gap_shorter_than_the_bound_still_covers():
    lines = records(covering([state()]))
    del lines[20:22]  # two lines lost: a 0.3 s gap, the bound
    assert judge(FORWARD, lines).verdict is Verdict.NOT_FLOWN
    del lines[20]  # three: 0.4 s
    assert judge(FORWARD, lines).verdict is Verdict.UNKNOWN


def test_not_flown_waits_for_the_end_of_the_window():
    """1.1 s of still lines after an early error reply: the drone may still start the move."""
    a = judge(FORWARD, records([state()] * 12))
    assert a.verdict is Verdict.UNKNOWN and a.pending and a.window_left_s == pytest.approx(3.91, abs=0.01)
    assert judge(FORWARD, records([state()] * 12), window_s=1.0).verdict is Verdict.NOT_FLOWN
    # an open gap: the last line is 0.5 s old at the judgement
    lines = records([state()] * 12)
    a = judge(FORWARD, lines, now=lines[-1].monotonic + 0.5)
    assert a.verdict is Verdict.UNKNOWN and not a.pending and a.gap_s == pytest.approx(0.5)


def test_the_gap_bound_and_the_window_are_emulated_seconds():
    """Lines 0.1 wall s apart are 0.1 emulated s apart at time_scale 1 (covered) and 0.5 at 5 (gaps);
    lines 0.05 wall s apart at 5 are 0.25 emulated s apart (covered), and a 5 s window is 1 wall s."""
    wall_tenth = records(covering([state()]), dt=0.1)
    assert judge(FORWARD, wall_tenth, time_scale=1.0).verdict is Verdict.NOT_FLOWN
    assert judge(FORWARD, wall_tenth, time_scale=5.0).verdict is Verdict.UNKNOWN
    twentieth = records([state()] * 23, dt=0.05)  # 1.1 wall s: 5.5 emulated s at 5x
    assert judge(FORWARD, twentieth, time_scale=5.0).verdict is Verdict.NOT_FLOWN
    assert judge(FORWARD, twentieth[:18], time_scale=5.0).pending  # 0.85 wall s: 4.25 emulated s
    # a stall of a busy machine at a high time_scale: never under 50 ms of wall time
    assert Tolerances().gap_bound_s(1.0) == 0.3 and Tolerances().gap_bound_s(20.0) == pytest.approx(1.0)


def test_no_line_before_sending_counts_as_a_gap_from_the_send():
    lines = records(covering([state()]))
    s = FORWARD
    a = assess(s, None, lines[5:], heading_deg=0.0, time_scale=1.0, fresh=True, sent_at=lines[0].monotonic)
    assert a.verdict is Verdict.UNKNOWN and a.gap_s == pytest.approx(0.5)
    c = coverage(lines[1:], lines[0].monotonic, longest_s(s), 1.0)
    assert not c.gap and c.complete


def test_velocities_are_never_integrated_across_a_gap():
    # 1 s at 50 cm/s, a 1 s gap, 1 s at 50 cm/s: 100 cm flown, 50 cm seen outside the gap
    moving = [state(vgx=-5)] * 10
    first = records([state()] + moving)
    second = records(moving + covering([state()], n=30), t0=first[-1].monotonic + 1.0)
    lines = first + second
    assert displacement_cm(lines, 1.0, max_gap_s=0.3)[0] == pytest.approx(95.0, abs=1)
    assert displacement_cm(lines, 1.0)[0] == pytest.approx(145.0, abs=1)  # across the gap: 50 cm too many
    assert judge(FORWARD, lines).verdict is Verdict.DONE  # 95 cm outside the gap: it was flown
    short = first[:6] + records([state(vgx=-5)] * 5 + covering([state()], n=30), t0=first[5].monotonic + 1.5)
    a = judge(FORWARD, short)  # 50 cm seen, the rest may be in the gap
    assert a.verdict is Verdict.UNKNOWN and not a.pending


def test_height_and_heading_are_read_across_a_gap():
    up = step("up 50", end=(0.0, 0.0, 1.75))
    before = records([state(tof=125)] * 3)
    after = records(covering([state(tof=175)], n=30), t0=before[-1].monotonic + 3.0)
    assert judge(up, before + after).verdict is Verdict.DONE
    still = records(covering([state(tof=125)], n=30), t0=before[-1].monotonic + 3.0)
    assert judge(up, before + still).verdict is Verdict.UNKNOWN


@settings(deadline=None)
@given(start=st.integers(1, 45), lost=st.integers(3, 40), name=st.sampled_from(
    ["forward 100", "up 50", "ccw 90", "go 60 80 0 50"]))
@example(start=1, lost=3, name="forward 100")
def test_any_gap_in_the_window_is_never_not_flown(start, lost, name):
    """Still lines with any run of 3 or more lost (a gap of 0.4 s or more) anywhere in the window."""
    s = {"forward 100": FORWARD, "up 50": step("up 50", end=(0.0, 0.0, 1.75)),
         "ccw 90": step("ccw 90", end=(0.0, 0.0, 1.25), yaw1=-90, purpose="turn"),
         "go 60 80 0 50": step("go 60 80 0 50", end=(0.6, 0.8, 1.25))}[name]
    lines = records(covering([state()]))
    del lines[start:start + lost]
    assert judge(s, lines).verdict is Verdict.UNKNOWN
    assert judge(s, records(covering([state()]))).verdict is Verdict.NOT_FLOWN
