"""Dead reckoning from the state stream: against scipy's integration, and against the emulator's true pose."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.integrate import cumulative_trapezoid

from uavplan.errors import InvalidInputError
from uavplan.telemetry.export import read_flight
from uavplan.telemetry.odometry import Odometer, error_growth, estimate_positions, height_cm, odometry_error
from uavplan.telemetry.recorder import FlightRecorder
from uavplan.telemetry.simulate import simulate_flight
from uavplan.tello.emulator import Drift

#: the bounds the odometry docstring states for a flight without drift
HORIZONTAL_BOUND_M, VERTICAL_BOUND_M = 0.02, 0.05


def _rotate_cw(forward, left, degrees):
    """Clockwise yaw: the body's forward axis is (cos a, -sin a) in a frame with y to the left."""
    a = np.radians(degrees)
    return forward * np.cos(a) + left * np.sin(a), -forward * np.sin(a) + left * np.cos(a)


@given(st.lists(st.tuples(st.floats(0.01, 0.5), st.integers(-10, 10), st.integers(-10, 10), st.integers(-180, 180)),
                min_size=2, max_size=40),
       st.floats(-180, 180), st.sampled_from(["takeoff", "body"]))
def test_integration_matches_scipy(rows, pad_yaw, frame):
    dts, vgx, vgy, yaw = (np.array(c, dtype=float) for c in zip(*rows))
    t = np.concatenate([[0.0], np.cumsum(dts[1:])])
    forward, left = -0.1 * vgx, 0.1 * vgy  # m/s, the real drone's sign convention
    if frame == "body":
        forward, left = _rotate_cw(forward, left, yaw)
    vx, vy = _rotate_cw(forward, left, pad_yaw)
    expect_x = 1.5 + cumulative_trapezoid(vx, t, initial=0.0)
    expect_y = -0.5 + cumulative_trapezoid(vy, t, initial=0.0)
    odo = Odometer((1.5, -0.5, 0.2, pad_yaw), frame)
    got = np.array([odo.update(ti, vgx=a, vgy=b, yaw=c, tof=95, h=90) for ti, a, b, c in zip(t, vgx, vgy, yaw)])
    np.testing.assert_allclose(got[:, 0], expect_x, atol=1e-9)
    np.testing.assert_allclose(got[:, 1], expect_y, atol=1e-9)
    np.testing.assert_allclose(got[:, 2], 0.2 + 0.95)


def test_height_and_sign_conventions():
    odo = Odometer((0.0, 0.0, 0.0, 0.0))
    odo.update(0.0, vgx=-5, vgy=3, yaw=0, tof=10, h=0)
    x, y, z = odo.update(1.0, vgx=-5, vgy=3, yaw=0, tof=6553, h=120)
    assert (x, y) == pytest.approx((0.5, 0.3))  # vgx < 0 is forward (+x), vgy > 0 is left (+y)
    assert z == pytest.approx(1.2)  # tof invalid: h
    assert height_cm(10, 0) == 0 and height_cm(57, 60) == 57
    # a line that does not advance in time is not integrated
    assert odo.update(1.0, vgx=-9, vgy=0, yaw=0, tof=80, h=80)[:2] == pytest.approx((0.5, 0.3))
    with pytest.raises(InvalidInputError, match="velocity_frame"):
        Odometer(velocity_frame="world")
    with pytest.raises(InvalidInputError, match="start"):
        Odometer(start=(0, 0))


MISSION = ["speed 50", "takeoff", "up 45", "forward 250", "cw 90", "forward 100", "ccw 90", "forward 100",
           "down 45", "land"]


def _recorded(flight, start, tmp_path):
    with FlightRecorder(tmp_path, {"127.0.0.11": 1}, start_monotonic=0.0, starts={1: start}) as rec:
        for r in flight.records:
            rec.feed(r)
        rec.add_truth({1: flight.truth})
    return read_flight(tmp_path)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_without_drift_the_estimate_stays_within_the_stated_bound(seed, tmp_path):
    start = (0.25, 0.75, 0.0, 30.0 * seed)
    flight = simulate_flight(MISSION, start=start, seed=seed, jitter=0.2)
    log = _recorded(flight, start, tmp_path)
    err = odometry_error(log.frame)
    assert len(err) == len(flight.records)
    assert err["horizontal"].max() <= HORIZONTAL_BOUND_M
    assert err["ez"].abs().max() <= VERTICAL_BOUND_M
    # and it ends on the goal pad: start + (3.5 m forward, 1 m right) turned by the pad's heading
    dx, dy = _rotate_cw(3.5, -1.0, start[3])
    last = log.frame.iloc[-1]
    assert (last["x"], last["y"], last["z"]) == pytest.approx((start[0] + dx, start[1] + dy, 0.0), abs=0.02)


def test_a_scale_error_grows_in_proportion_to_the_distance(tmp_path):
    """One long move with a length error: the truth goes f times as far as the drone believes."""
    flight = simulate_flight(["speed 50", "takeoff", "forward 500", "land"], drift=Drift(scale=0.04), seed=5)
    log = _recorded(flight, (0.0, 0.0, 0.0, 0.0), tmp_path)
    err = odometry_error(log.frame)
    true_forward = flight.truth["x"][-1]
    factor = true_forward / 5.0  # the drawn length factor, read from the truth
    assert abs(factor - 1.0) > 0.005
    rate = abs(factor - 1.0) / factor
    # along the move, error = |f - 1| / f x the distance really flown forward
    np.testing.assert_allclose(err["horizontal"], rate * log.frame["x_true"].abs(), atol=0.01)
    # against the whole distance (the climb has no horizontal error) the growth rate is a little less
    growth = error_growth(err)
    assert 0.5 * rate < growth["per_metre"].iloc[0] < rate


def test_a_heading_drift_makes_the_error_grow_with_distance(tmp_path):
    drift = Drift(heading_rate=1.0, position=0.5)
    flight = simulate_flight(MISSION, drift=drift, seed=3)
    log = _recorded(flight, (0.0, 0.0, 0.0, 0.0), tmp_path)
    err = odometry_error(log.frame)
    by_distance = err.groupby(pd.cut(err["distance"], [0.0, 1.5, 3.0, 4.5, 7.0]), observed=True)["horizontal"].mean()
    assert by_distance.is_monotonic_increasing and by_distance.iloc[-1] > 5 * max(by_distance.iloc[0], 0.01)
    # the heading drift is not in the state: the estimate follows the plan, the truth does not
    assert err["horizontal"].iloc[-1] > 0.1
    growth = error_growth(err)
    assert growth["per_metre"].iloc[0] > 0.02 and growth["distance_m"].iloc[0] == pytest.approx(7.0, abs=0.3)


def test_estimate_positions_recomputes_what_the_recorder_wrote(tmp_path):
    start = (1.0, 1.0, 0.0, 45.0)
    log = _recorded(simulate_flight(MISSION, start=start, jitter=0.2, seed=4), start, tmp_path)
    again = estimate_positions(log.frame.drop(columns=["x", "y", "z"]), {"1": start})
    np.testing.assert_allclose(again[["x", "y", "z"]].to_numpy(), log.frame[["x", "y", "z"]].to_numpy(), atol=2e-6)
    # a drone given no start starts at the origin facing +x
    plain = estimate_positions(log.frame)
    assert plain["x"].iloc[0] == 0.0 and not math.isclose(plain["x"].iloc[-1], log.frame["x"].iloc[-1])
