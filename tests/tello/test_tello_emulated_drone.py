"""The emulated drone's SDK behaviour and kinematics, driven by emulated time (no sockets).

Expected timings are computed here from first principles (a trapezoidal speed profile
written out independently) and from the SDK guide's numbers (take-off to about 0.8 m in
about 5 s, landing about 3 s, auto-land after 15 s).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from uavplan.sdk import parse_command, parse_reply
from uavplan.sdk.envelope import FlightEnvelope
from uavplan.sdk.kinematics import Profile
from uavplan.tello.emulator import Drift, EmulatedDrone, FaultConfig, FaultInjector, Sensors

ENV = FlightEnvelope()


def make(seed=1, *, drift=None, battery=100.0, faults=None, sensors=None, start=(0.0, 0.0, 0.0, 0.0), envelope=None):
    return EmulatedDrone(0, np.random.default_rng(seed), FaultInjector(faults or FaultConfig(),
                                                                        np.random.default_rng(seed + 1)),
                         drift=drift, battery=battery, sensors=sensors, start=start, envelope=envelope)


class Flight:
    """Drives one drone: send a command, advance time until its reply, like a patient client."""

    def __init__(self, drone, t=0.0):
        self.drone, self.t = drone, t

    def send(self, text, limit=120.0, step=0.05):
        out = self.drone.receive(text, self.t)
        end = self.t + limit
        while not out and self.t < end and parse_command(text).expects_reply:
            self.t += step
            out = self.drone.poll(self.t)
        if out:
            self.t = max(self.t, out[-1].at)
        return out[-1] if out else None

    def idle(self, seconds, step=0.1):
        """Let time pass, sampling the state (the emulator's 10 Hz ticks)."""
        end = self.t + seconds
        while self.t < end - 1e-9:
            self.t = min(end, self.t + step)
            self.drone.poll(self.t)
            self.drone.state(self.t)

    def state(self):
        self.drone.poll(self.t)
        return self.drone.state(self.t)


def airborne(seed=1, **kw):
    f = Flight(make(seed, **kw))
    assert f.send("command").text == "ok"
    assert f.send("takeoff").text == "ok"
    return f


def trapezoid_time(distance, speed, accel):
    """Time of a move from rest to rest with bounded speed and acceleration (written independently)."""
    if distance <= speed * speed / accel:
        return 2.0 * math.sqrt(distance / accel)
    return distance / speed + speed / accel


def test_nothing_but_command_is_answered_before_sdk_mode():
    f = Flight(make())
    for text in ("takeoff", "battery?", "forward 100", "hello"):
        assert f.drone.receive(text, 0.0) == []
    assert f.send("command").text == "ok"
    assert f.send("battery?").text == "100"


def test_takeoff_climbs_to_80_cm_in_about_5_s_and_land_takes_about_3_s():
    f = Flight(make(sensors=Sensors(0.0, 0.0)))
    f.send("command")
    t0 = f.t
    ok = f.send("takeoff")
    assert ok.text == "ok" and 5.0 <= ok.at - t0 <= 5.1
    s = f.state()
    assert s.h == 80 and s.tof == 80 and s.agz == pytest.approx(-1000.0)
    assert f.drone.truth[-1][3] == pytest.approx(0.80)
    t1 = f.t
    ok = f.send("land")
    assert ok.text == "ok" and 2.5 <= ok.at - t1 <= 3.6
    s = f.state()
    assert (s.h, s.tof, s.vgz) == (0, 10, 0) and f.drone.truth[-1][3] == 0.0
    assert s.time >= 7  # motors ran for the take-off and the landing


@given(st.integers(20, 500), st.integers(10, 100), st.sampled_from(["forward", "back", "left", "right", "up"]))
def test_a_move_takes_its_trapezoid_time_and_ends_where_it_should(distance, speed, direction):
    f = airborne()
    assert f.send(f"speed {speed}").text == "ok"
    t0 = f.t
    reply = f.send(f"{direction} {distance}")
    took = reply.at - t0
    expected = trapezoid_time(distance, speed, ENV.accel)
    assert expected + ENV.latency[0] - 0.051 <= took <= expected + ENV.latency[1] + 0.051
    f.state()
    x, y, z = f.drone.truth[-1][1:4]
    want = {"forward": (distance, 0, 80), "back": (-distance, 0, 80), "left": (0, distance, 80),
            "right": (0, -distance, 80), "up": (0, 0, 80 + distance)}[direction]
    assert (100 * x, 100 * y, 100 * z) == pytest.approx(want, abs=1e-6)


def test_profile_is_consistent_with_its_own_speed():
    for distance, speed in ((20, 100), (100, 50), (500, 10), (300, 100)):
        p = Profile.trapezoid(distance, speed, ENV.accel)
        ts = np.linspace(0, p.duration, 4001)
        v = np.array([p.at(t)[1] for t in ts])
        integral = float(np.sum((v[1:] + v[:-1]) / 2 * np.diff(ts)))
        assert integral == pytest.approx(distance, rel=1e-3)
        assert p.duration == pytest.approx(trapezoid_time(distance, speed, ENV.accel))
        assert v.max() <= speed + 1e-9


def test_rotations_and_moves_compose_in_the_body_frame():
    f = airborne()
    f.send("forward 100")
    assert f.send("cw 90").text == "ok"
    assert f.state().yaw == 90
    f.send("forward 100")  # now facing right: -y
    f.send("right 50")  # right of a drone facing -y is -x
    f.send("go 0 50 30 50")  # left of it is +x; and 30 up
    f.state()
    x, y, z, yaw = f.drone.truth[-1][1:5]
    assert (100 * x, 100 * y, 100 * z, yaw) == pytest.approx((100 - 50 + 50, -100, 110, 90), abs=1e-6)
    f.send("cw 270")
    assert f.state().yaw == 0  # reported yaw wraps into -180..179
    f.send("ccw 90")
    assert f.state().yaw == -90


def test_state_fields_follow_the_motion_with_the_real_drones_conventions():
    f = airborne(sensors=Sensors(accel_noise=0.0, baro_noise=0.0))
    rest = f.state()
    assert rest.agz == pytest.approx(-1000.0) and (rest.vgx, rest.vgy, rest.vgz) == (0, 0, 0)
    assert rest.baro == pytest.approx(Sensors().baro_base + 0.8)
    f.send("speed 50")
    f.drone.receive("forward 200", f.t)
    mid = f.t + 2.0  # cruising at 50 cm/s
    f.drone.poll(mid)
    s = f.drone.state(mid)
    assert s.vgx == -5 and s.vgy == 0 and s.vgz == 0  # vgx negative flying forward, dm/s
    f.drone.poll(f.t + 0.1)
    accel = f.drone.state(f.t + 0.1)  # accelerating forward: nose down, +agx
    assert accel.agx == pytest.approx(1000 * ENV.accel / 980.665, abs=0.01) and accel.pitch < 0


def test_errors_where_the_real_drone_gives_them():
    f = Flight(make())
    f.send("command")
    assert f.send("forward 100").text == "error Motor stop"
    assert f.send("land").text == "error Motor stop"
    assert f.send("forward 5000").text == "out of range"
    assert f.send("go 10 10 10 50").text == "out of range"
    assert f.send("flip l").text == "unknown command: flip"
    assert f.send("forward x").text == "error"
    low = Flight(make(battery=9.5))
    low.send("command")
    assert low.send("takeoff").text == "error"
    f.drone.receive("takeoff", f.t)
    busy = f.drone.receive("forward 100", f.t + 1.0)  # still taking off
    assert [o.text for o in busy] == ["error"]
    assert f.drone.receive("battery?", f.t + 1.0)[0].text == "100"  # reads are answered while busy


def test_faults_of_the_drone_refuse_without_moving():
    f = airborne(faults=FaultConfig())
    f.drone.faults.force("not_joystick")
    before = f.state()
    assert f.send("forward 100").text == "error Not joystick"
    assert f.state().vgx == before.vgx and f.drone.truth[-1][1] == 0.0
    ground = Flight(make())
    ground.send("command")
    ground.drone.faults.force("no_imu")
    assert ground.send("takeoff").text == "error No valid imu"
    assert ground.send("takeoff").text == "ok"


def test_it_lands_by_itself_after_15_s_without_a_command():
    f = airborne()
    t_ok = f.t
    f.idle(14.5)
    assert f.drone.motors_on and f.state().h == 80
    f.idle(1.0)  # the 15 s have passed: landing
    assert [o.text for o in f.drone.receive("forward 50", f.t)] == ["error Auto land"]
    f.idle(4.0)
    assert not f.drone.motors_on and f.state().h == 0
    assert f.t - t_ok > 15
    assert f.send("forward 50").text == "error Motor stop"


def test_commands_keep_it_flying_and_the_battery_drains_at_flight_rate():
    f = airborne(sensors=Sensors(0.0, 0.0))
    b0, t0 = f.drone.battery, f.t
    for _ in range(12):  # 60 s of hovering, a read every 5 s
        f.idle(5.0)
        assert f.send("battery?").text == str(math.ceil(f.drone.battery))
    assert f.drone.motors_on and f.state().h == 80
    drained = b0 - f.drone.battery
    assert drained == pytest.approx((f.t - t0) * 100 / (13 * 60), rel=0.01)
    low = airborne(battery=ENV.auto_land_battery + 1.2, envelope=FlightEnvelope(min_takeoff_battery=0.0))
    low.idle(8.0)  # what is left after the take-off lasts under 5 s of flight: it lands by itself
    assert not low.drone.motors_on and low.drone.battery < ENV.auto_land_battery


def test_the_height_never_goes_below_the_floor():
    f = airborne(drift=Drift(vertical=20.0), seed=3)
    f.send("down 500")
    assert f.state().h >= 0 and f.drone.segment.end.z == pytest.approx(ENV.min_height)
    f.drone.receive("emergency", f.t)
    zs = []
    for _ in range(20):
        f.t += 0.05
        f.state()
        zs.append(f.drone.truth[-1][3])
    assert min(zs) == 0.0 and all(z >= 0 for z in zs)
    assert not f.drone.motors_on and f.state().tof == 10


def test_zero_drift_is_exact_and_drift_is_seeded():
    exact = airborne()
    for text in ("forward 150", "cw 45", "right 80", "up 40"):
        exact.send(text)
        exact.idle(0.5)
    t = np.array(exact.drone.truth)
    assert np.allclose(t[:, 1:5], t[:, 5:9], atol=1e-9)

    def drifted(seed):
        f = airborne(seed, drift=Drift(position=2.0, heading=0.5, heading_rate=0.2, scale=0.03))
        for text in ("forward 150", "cw 45", "right 80", "up 40"):
            f.send(text)
            f.idle(0.5)
        return np.array(f.drone.truth)

    a, b, c = drifted(5), drifted(5), drifted(6)
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    error = np.hypot(a[:, 1] - a[:, 5], a[:, 2] - a[:, 6])
    assert error[-1] > 0.005  # metres: the true pose went its own way
    assert np.allclose(a[-1, 5:9], t[-1, 5:9])  # the drone believes it flew the same route
    assert abs(a[-1, 4] - a[-1, 8]) > 0.0  # heading drift


def test_reads_and_settings():
    f = airborne()
    assert f.send("speed?").text == "100.0"
    f.send("speed 35")
    assert parse_reply(f.send("speed?").text).value == 35.0
    assert f.send("sdk?").text == "20"
    assert f.send("sn?").text.startswith("0TQ")
    assert f.send("height?").text == "8dm"
    assert f.send("time?").text.endswith("s")


def test_rc_flies_without_a_reply_and_mission_pads_change_the_prefix():
    f = airborne()
    assert f.drone.receive("rc 0 50 0 0", f.t) == []
    f.idle(2.0)
    assert f.drone.truth[-1][1] == pytest.approx(2.0 * 0.5 * ENV.rc_speed / 100, rel=1e-6)
    f.drone.receive("rc 0 0 0 0", f.t)
    assert f.state().mid == -2 and f.state().x == -200
    f.send("mon")
    assert f.state().mid == -1 and f.state().x == -100
    f.send("moff")
    assert f.state().mid == -2


def test_the_true_pose_is_logged_in_the_room_frame():
    f = airborne(start=(1.0, 2.0, 0.0, 90.0))  # facing -y of the room
    f.send("forward 100")
    f.state()
    x, y, z, yaw = f.drone.truth[-1][1:5]
    assert (x, y, z, yaw) == pytest.approx((1.0, 1.0, 0.8, 90.0), abs=1e-9)
