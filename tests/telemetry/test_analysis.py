"""RMSE (thesis eq. 11) and alignment, against values worked out by hand and exact emulated flights."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from uavplan.data import path
from uavplan.errors import InvalidInputError
from uavplan.fleet import plan_fleet
from uavplan.mission import to_mission
from uavplan.telemetry.analysis import (
    align,
    analyze,
    analyze_drone,
    flight_window,
    gaps,
    nearest_on_path,
    path_length_m,
    rmse,
)
from uavplan.telemetry.export import read_flight
from uavplan.telemetry.recorder import FlightRecorder
from uavplan.telemetry.reference import Reference
from uavplan.telemetry.simulate import simulate_flight
from uavplan.world.rooms import Room


def test_rmse_by_hand():
    executed = np.array([[3.0, 0.0, 1.0], [0.0, 4.0, 1.0], [1.0, 1.0, 2.0], [0.0, 0.0, 1.0]])
    reference = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 1.0], [1.0, 1.0, 1.0], [0.0, 0.0, 1.0]])
    r = rmse(executed, reference)
    # x errors 3, 0, 0, 0; y errors 0, 4, 0, 0; z errors 0, 0, 1, 0
    assert (r.x, r.y, r.z) == pytest.approx((math.sqrt(9 / 4), math.sqrt(16 / 4), math.sqrt(1 / 4)))
    assert r.total == pytest.approx(math.sqrt(26 / 4)) and r.n == 4
    assert r.cm()["y"] == pytest.approx(200.0)
    # a sample without a value on one side is left out, not counted as zero
    executed[1] = np.nan
    assert rmse(executed, reference).x == pytest.approx(math.sqrt(9 / 3)) and rmse(executed, reference).n == 3
    assert math.isnan(rmse(np.full((2, 3), np.nan), reference[:2]).total)
    with pytest.raises(InvalidInputError, match="shape"):
        rmse(executed, reference[:2])


def test_nearest_point_by_hand():
    square = np.array([[0, 0, 0], [2, 0, 0], [2, 2, 0], [2, 2, 1]], dtype=float)
    points = np.array([[1.0, 0.5, 0.0], [3.0, 1.0, 0.0], [-1.0, -1.0, 0.0], [2.0, 2.0, 3.0], [1.5, 1.0, 0.5]])
    near, along = nearest_on_path(points, square)
    np.testing.assert_allclose(near, [[1, 0, 0], [2, 1, 0], [0, 0, 0], [2, 2, 1], [2, 1, 0]])
    np.testing.assert_allclose(along, [1.0, 3.0, 0.0, 5.0, 3.0])
    r = align([0, 1, 2, 3, 4], points, square, "nearest").rmse()
    # errors: (0, .5, 0), (1, 0, 0), (-1, -1, 0), (0, 0, 2), (-.5, 0, .5)
    assert (r.x, r.y, r.z) == pytest.approx((math.sqrt(2.25 / 5), math.sqrt(1.25 / 5), math.sqrt(4.25 / 5)))


@given(st.lists(st.tuples(*[st.floats(-3, 3)] * 3), min_size=2, max_size=6),
       st.lists(st.tuples(*[st.floats(-4, 4)] * 3), min_size=1, max_size=8))
def test_nearest_point_is_no_farther_than_any_point_of_the_path(polyline, points):
    """Brute force: the path sampled every 2 mm."""
    poly, pts = np.array(polyline), np.array(points)
    near, along = nearest_on_path(pts, poly)
    dense = np.concatenate([a + np.linspace(0, 1, 2 + int(np.linalg.norm(b - a) / 0.002))[:, None] * (b - a)
                            for a, b in zip(poly[:-1], poly[1:])])
    best = np.min(np.linalg.norm(pts[:, None, :] - dense[None], axis=2), axis=1)
    got = np.linalg.norm(pts - near, axis=1)
    assert np.all(got <= best + 1e-9) and np.all(got >= best - 0.002)
    total = np.linalg.norm(np.diff(poly, axis=0), axis=1).sum()
    assert np.all((along >= -1e-9) & (along <= total + 1e-9))


COMMANDS = ["speed 50", "takeoff", "up 45", "forward 200", "ccw 90", "forward 100", "down 50", "land"]


def test_time_alignment_against_a_known_offset_and_a_known_delay():
    ref = Reference.from_commands(COMMANDS, (0.25, 0.25, 0.0))
    t = np.arange(ref.start_time, ref.end_time, 0.1)
    on_plan = ref.at(t)
    r = align(t, on_plan + [0.03, -0.04, 0.0], ref, "time").rmse()
    assert (r.x, r.y, r.z, r.total) == pytest.approx((0.03, 0.04, 0.0, 0.05))
    # a drone 0.5 s late is off the plan in time, but on it in space
    late = ref.at(t - 0.5)
    assert align(t, late, ref, "time").rmse().total > 0.1
    assert align(t, late, ref, "nearest").rmse().total == pytest.approx(0.0, abs=1e-12)
    assert align(t, late, ref.shifted(0.5), "time").rmse().total == pytest.approx(0.0, abs=1e-12)
    # the reference lifts off 10 cm after the take-off's spin-up and climb to it
    assert ref.aligned_to_takeoff(ref.lift_off_time() + 2.0).offset == pytest.approx(2.0)
    with pytest.raises(InvalidInputError, match="Reference"):
        align(t, on_plan, ref.path, "time")
    with pytest.raises(InvalidInputError, match="alignment"):
        align(t, on_plan, ref, "dtw")


def test_window_lengths_and_gaps_of_a_recorded_flight(tmp_path):
    flight = simulate_flight(COMMANDS, silent=[(9.0, 10.5)], seed=1)
    with FlightRecorder(tmp_path, {"127.0.0.11": 1}, start_monotonic=0.0) as rec:
        for r in flight.records:
            rec.feed(r)
        rec.add_truth({1: flight.truth})
    log = read_flight(tmp_path)
    part = log.frame
    first, last = flight_window(part)
    up = flight.truth["z"] >= 0.05  # h reads above 0 from 5 cm up
    assert first == pytest.approx(flight.truth["t"][up][0]) and last == pytest.approx(flight.truth["t"][up][-1])
    assert [(round(a, 6), round(b, 6)) for a, b in gaps(part)] == [(8.9, 10.5)]
    assert path_length_m([[0, 0, 0], [3, 4, 0], [np.nan, 0, 0], [3, 4, 2]]) == pytest.approx(7.0)
    result = analyze(log, {"1": Reference.from_commands(COMMANDS, (0.0, 0.0, 0.0), send_times=[t for _, t in
                                                                                              flight.sent])})["1"]
    assert result.longest_gap_s == pytest.approx(1.6)
    assert result.planned_length_m == pytest.approx(1.25 + 2.0 + 1.0 + 0.5 + 0.75)
    # the true pose is exact: the reference's time and place at every sample
    assert result.rmse_true.total == pytest.approx(0.0, abs=1e-6)
    # the samples off the floor: all but the first and last 5 cm of the 5.5 m
    assert result.true_length_m == pytest.approx(5.4, abs=0.05)


def _thesis_missions(room_file: str, style: str):
    room = Room.load(path("environments", room_file))
    report = plan_fleet(room.voxel_map, room.drones, "thesis")
    assert report.all_planned
    return [to_mission(p, report.limits, style, takeoff_height_m=0.8) for p in report.plans.values()]


@pytest.mark.parametrize("style", ["thesis", "compact"])
@pytest.mark.parametrize("room_file", ["thesis-1.json", "thesis-3.json"])
def test_exact_emulated_flights_have_zero_error_in_both_styles(room_file, style, tmp_path):
    """Drift off: the true pose is on the reference in time and in space, for every drone."""
    missions = _thesis_missions(room_file, style)
    hosts = {f"127.0.0.{11 + n}": m.drone_id for n, m in enumerate(missions)}
    flights = {m.drone_id: simulate_flight(m.commands[1:], start=(*m.start_m, m.heading_deg), host=h, seed=n,
                                           jitter=0.2)
               for n, (h, m) in enumerate(zip(hosts, missions))}
    starts = {m.drone_id: (*m.start_m, m.heading_deg) for m in missions}
    with FlightRecorder(tmp_path, hosts, start_monotonic=0.0, starts=starts) as rec:
        for r in sorted((r for f in flights.values() for r in f.records), key=lambda r: r.monotonic):
            rec.feed(r)
        rec.add_truth({k: f.truth for k, f in flights.items()})
    log = read_flight(tmp_path)
    refs = {m.drone_id: Reference.from_mission(m, send_times=[t for _, t in flights[m.drone_id].sent])
            for m in missions}
    for method in ("time", "nearest"):
        result = analyze(log, refs, method)
        for m in missions:
            r = result[m.drone_id]
            assert r.rmse_true.total == pytest.approx(0.0, abs=1e-6), (m.drone_id, method)
            # the odometry estimate is near the plan too (the stated bounds: 2 cm across, 5 cm in height)
            assert r.rmse.x < 0.02 and r.rmse.y < 0.02 and r.rmse.z < 0.05
            assert r.planned_length_m == pytest.approx(sum(math.dist(a, b) for a, b in
                                                           zip(m.waypoints_m, m.waypoints_m[1:])))


def _recorded(tmp_path, flight, start_monotonic):
    with FlightRecorder(tmp_path, {"127.0.0.11": 1}, start_monotonic=start_monotonic) as rec:
        for r in flight.records:
            rec.feed(r)
        rec.add_truth({1: flight.truth})
    return read_flight(tmp_path).frame


def test_without_send_times_the_reference_is_placed_at_the_take_off(tmp_path):
    # a client that waits 0.1 s after each reply, as the timing model expects; recording began 4 s early
    part = _recorded(tmp_path / "a", simulate_flight(COMMANDS, seed=7, pause=0.1), start_monotonic=-4.0)
    ref = Reference.from_commands(COMMANDS, (0.0, 0.0, 0.0))  # the timing model's schedule
    raw = analyze_drone(part, ref, "time")
    placed = analyze_drone(part, ref, "time", align_takeoff=True)
    # placed at the take-off, only the reply latency (30-60 ms against the model's 45 ms) is left
    assert raw.rmse_true.total > 0.5 and placed.rmse_true.total < 0.03
    assert analyze_drone(part, ref, "nearest").rmse_true.total == pytest.approx(0.0, abs=1e-6)
    assert placed.flight_time_s == pytest.approx(placed.predicted_time_s, abs=0.15)
    # an executor that waits 0.4 s after each reply: 6 waits while airborne, the drone is late on the plan
    slow = analyze_drone(_recorded(tmp_path / "b", simulate_flight(COMMANDS, seed=7, pause=0.4), 0.0), ref, "time",
                         align_takeoff=True)
    assert slow.flight_time_s == pytest.approx(slow.predicted_time_s + 6 * 0.3, abs=0.15)
    assert slow.rmse_true.total > 5 * placed.rmse_true.total
