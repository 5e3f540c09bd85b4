"""Exact flights over UDP on the emulator, in both mission styles: on the plan, and odometry within its bound."""

from __future__ import annotations

import pytest

from uavplan.experiments import fly_recorded, plan_room
from uavplan.telemetry.analysis import analyze
from uavplan.telemetry.odometry import odometry_error


@pytest.mark.udp
@pytest.mark.parametrize("style", ["thesis", "compact"])
def test_an_exact_emulated_flight_has_zero_error(style, tmp_path):
    _room, report = plan_room("thesis-2.json", "thesis")
    flight = fly_recorded(report, tmp_path / style, style=style, time_scale=10.0, seed=4)
    assert flight.fleet.all_landed
    along = analyze(flight.log, method="nearest").table()
    # the true pose lies on the planned path: zero error, whatever the timing
    assert (along["rmse_true_total_cm"] < 1e-6).all()
    timed = flight.analysis.table()
    steady = timed[timed["longest_gap_s"] <= 0.5]  # a drone whose state stream paused is judged apart
    # in time: the plan placed by the commands' send times; only the receive delay is left
    assert (steady["rmse_true_total_cm"] < 3.0).all()
    # the odometry: within the bound the odometry module states over UDP (5 cm across and in height)
    err = odometry_error(flight.log.frame)
    for drone in steady["drone"]:
        part = err[err["drone"] == drone]
        assert part["horizontal"].max() < 0.05 and part["ez"].abs().max() <= 0.05, drone
    assert timed["planned_length_m"].tolist() == [5.5, 4.5, 7.0, 5.0]  # Table VII
