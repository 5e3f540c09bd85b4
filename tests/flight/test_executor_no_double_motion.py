"""The executor never flies a motion twice: checked against a scripted Tello over real UDP on loopback.

The peer (:mod:`scripted_peer`) is scripted per command: its reply lost or replaced, the
command not flown, the state stream stopped for a while from the command's arrival (then
resumed with the pose after the motion). Ground truth is the peer's: what it received,
what it flew, where it is. Every mission is ``command, speed 100, takeoff, <motion>, land``.
"""

from __future__ import annotations

import math
import threading

import pytest

from tests.scripted_peer import Act, scripted_drone
from uavplan.flight.events import EventLog
from uavplan.flight.executor import TRANSITIONS, DroneExecutor, DroneState, RecoveryPolicy
from uavplan.mission.mission import Mission, MissionStep
from uavplan.sdk import DEFAULT_TIMING, parse_command
from uavplan.sdk.replay import replay
from uavplan.tello import TimeoutPolicy
from uavplan.tello.testing import loopback_session

pytestmark = pytest.mark.udp

TS = 20.0  # a mission of 10-20 emulated s flies in about a second; the gap bound is then 1 emulated s
IP = "127.0.0.41"
STEP = 3  # the motion's index in the mission
GAP_S = 3.0  # a state gap longer than every motion here, shorter than its reply timeout
EDGES = {(t.source.value, t.trigger, t.target.value) for t in TRANSITIONS}
HORIZONTAL = ["forward 100", "back 100", "left 100", "right 100", "go 80 60 0 100"]
DIRECT = ["up 50", "down 40", "cw 90", "ccw 90"]  # height and heading: read directly, not integrated


@pytest.fixture(autouse=True)
def loopback_only():
    with loopback_session(thread_prefix="uavplan-") as guard:
        yield guard


def mission_of(motion: str) -> Mission:
    commands = ["command", "speed 100", "takeoff", motion, "land"]
    durations = DEFAULT_TIMING.at_time_scale(TS).durations(commands, takeoff_height_m=0.8)
    r = replay(commands, takeoff_height_m=0.8)
    purposes = {"command": "sdk", "speed": "speed", "takeoff": "takeoff", "land": "land", "cw": "turn",
                "ccw": "turn"}
    steps = tuple(MissionStep(k, c, purposes.get(parse_command(c).name, "move"), None, durations[k],
                              r.before(k).position, r.states[k + 1].position, r.before(k).yaw, r.states[k + 1].yaw)
                  for k, c in enumerate(commands))
    return Mission(1, "compact", steps, (0.0, 0.0, 0.0), 0.0, r.end.position, (), 0.8, 100)


class _Unconfirmed:
    """An outcome as the client gives it, marked as possibly an earlier command's reply."""

    unconfirmed = True

    def __init__(self, outcome) -> None:
        self._outcome = outcome

    def __getattr__(self, name):
        return getattr(self._outcome, name)


class UnconfirmedOk:
    """A client whose ``ok`` to ``command`` is marked unconfirmed (arrived while an earlier reply could
    still be in flight), whether or not the client itself sets the mark."""

    def __init__(self, tello, command: str) -> None:
        self._tello, self._command = tello, command

    def send(self, command, timeout=None, **options):
        outcome = self._tello.send(command, timeout=timeout, **options)
        return _Unconfirmed(outcome) if str(command) == self._command and outcome.ok else outcome

    def __getattr__(self, name):
        return getattr(self._tello, name)


def fly(motion: str, act: Act | None = None, nth: int = 1, unconfirmed: bool = False):
    """Fly ``mission_of(motion)`` on a scripted peer doing ``act`` with the ``nth`` arrival of the motion."""
    mission = mission_of(motion)
    # a short wait for late replies (1 emulated s) and wall slack (0.1 s): less idle time per test
    with scripted_drone(IP, TS, late_window=1.0, timeouts=TimeoutPolicy(wall_slack=0.1)) as (peer, tello):
        if act is not None:
            peer.script(motion, act, nth)
        client = UnconfirmedOk(tello, motion) if unconfirmed else tello
        log = EventLog(clock=lambda: peer.now())
        result = DroneExecutor(mission, client, log.writer(1), threading.Event()).run()
        assert peer.errors == []
        assert all((src, trig, dst) in EDGES for _, src, trig, dst in result.transitions)
        return mission, result, log.events(1), peer


def policies(events) -> list[dict]:
    return [e.data for e in events if e.kind == "policy"]


def at_goal(mission: Mission, peer) -> bool:
    p = peer.pose()
    gx, gy, gz = (100.0 * c for c in mission.goal_m)
    yaw = mission.steps[-1].yaw_end_deg
    return (math.dist((p.x, p.y, p.z), (gx, gy, gz)) < 1.0 and abs((p.yaw - yaw + 180) % 360 - 180) < 1.0
            and not peer.airborne)


@pytest.mark.parametrize("motion", HORIZONTAL + DIRECT)
def test_a_lost_reply_and_a_state_gap_never_fly_a_motion_twice(motion):
    """The reply is lost and the state stream stops for 3 s while the drone flies the motion. A move
    cannot be seen in the gap (the integral of velocities there is 0): not known, the drone lands.
    A climb or a turn shows in the height or heading after the gap: done, the flight goes on."""
    mission, r, events, peer = fly(motion, Act(reply=False, state_gap_s=GAP_S))
    assert peer.count(motion) == 1 and peer.flown.count(motion) == 1
    assert r.reissued == () and "re-issue" not in [p["action"] for p in policies(events)]
    decision = next(p for p in policies(events) if p["command"] == motion)
    assert decision["gap_s"] > GAP_S - 0.5
    if motion in HORIZONTAL:
        assert r.state is DroneState.FAILED and decision["verdict"] == "unknown" and decision["action"] == "land"
        assert "not known" in r.reason and r.on_floor and not peer.airborne
        assert peer.received[-1][1] == "land"
        assert at_goal(mission, peer)  # landed straight down where one flight of the motion took it
    else:
        assert r.state is DroneState.LANDED and r.recovered == (STEP,) and decision["verdict"] == "done"
        assert at_goal(mission, peer)


@pytest.mark.parametrize("motion", ["forward 100", "cw 90"])
def test_a_refused_motion_is_reissued_once_its_window_is_over(motion):
    """`error Not joystick` at once, the state covering the whole window with no motion: one re-issue,
    but only once the window (the longest the motion could take) is over, never before."""
    mission, r, events, peer = fly(motion, Act(reply="error Not joystick"))
    assert r.state is DroneState.LANDED and r.reissued == (STEP,)
    assert peer.count(motion) == 2 and peer.flown.count(motion) == 1 and at_goal(mission, peer)
    first, second = (t for t, c in peer.received if c == motion)
    policy = RecoveryPolicy()  # the window: the longest the motion can take, its reply timeout
    assert second - first >= mission.steps[STEP].expected_s * policy.timeout_factor + policy.timeout_margin_s
    assert [p["action"] for p in policies(events)] == ["wait", "re-issue"]


@pytest.mark.parametrize("motion", ["go 80 60 0 100", "up 50"])
def test_a_lost_command_with_the_state_covering_its_window_is_reissued_once(motion):
    """The command never reaches the drone's controls and no reply comes; the state lines, without a
    gap, cover the whole window and show no motion: re-issued once, flown once."""
    mission, r, events, peer = fly(motion, Act(reply=False, fly=False))
    assert r.state is DroneState.LANDED and r.reissued == (STEP,)
    assert peer.count(motion) == 2 and peer.flown.count(motion) == 1 and at_goal(mission, peer)
    decision = next(p for p in policies(events) if p["action"] == "re-issue")
    assert decision["verdict"] == "not_flown" and decision["gap_s"] <= 1.0


def test_a_state_gap_after_an_error_reply_lands_without_a_reissue():
    """The drone says `error Not joystick`, then its state stops for 1.8 s: no line shows what it did in
    that time, so it is not re-issued (it lands)."""
    _mission, r, _events, peer = fly("forward 100", Act(reply="error Not joystick", state_gap_s=1.8))
    assert peer.count("forward 100") == 1 and r.reissued == ()
    assert r.state is DroneState.FAILED and r.on_floor and not peer.airborne


def test_an_unconfirmed_ok_without_motion_in_the_state_lands():
    """An `ok` comes at the time the move would end, but the drone never flew it (the `ok` was an earlier
    command's): the state, covering the window, shows no motion. Not a success, and not re-sent."""
    _mission, r, events, peer = fly("forward 100", Act(reply="ok", delay_s=1.7, fly=False), unconfirmed=True)
    assert peer.count("forward 100") == 1 and peer.flown.count("forward 100") == 0
    assert r.state is DroneState.FAILED and r.reissued == () and r.on_floor
    assert [p["action"] for p in policies(events)] == ["wait", "land"]
    trig = [e.data["trigger"] for e in events if e.kind == "transition" and e.step == STEP]
    assert "ok, maybe an earlier command's" in trig and "ok (flying)" not in trig


def test_an_unconfirmed_ok_confirmed_by_the_state_continues():
    mission, r, events, peer = fly("forward 100", unconfirmed=True)
    assert r.state is DroneState.LANDED and r.recovered == (STEP,) and r.reissued == ()
    assert peer.count("forward 100") == 1 and at_goal(mission, peer)
    assert policies(events)[-1]["action"] == "continue"


def test_an_unconfirmed_ok_and_a_state_gap_land():
    _mission, r, _events, peer = fly("forward 100", Act(state_gap_s=GAP_S), unconfirmed=True)
    assert peer.count("forward 100") == 1 and peer.flown.count("forward 100") == 1
    assert r.state is DroneState.FAILED and r.reissued == () and r.on_floor and not peer.airborne
