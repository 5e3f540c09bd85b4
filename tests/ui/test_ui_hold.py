"""The flight panel's Hold button on the UDP emulator: every drone hovers where it is at once (the SDK's
``stop``), also mid-move; during a flight of the plan the flight stops and every drone lands."""

from __future__ import annotations

import time

import numpy as np
import pytest

pytest.importorskip("ipywidgets")

import uavplan.data
from uavplan.flight.executor import DroneState
from uavplan.tello.testing import LoopbackGuard
from uavplan.ui import DroneSetup, EnvironmentBuilder, FlightPanel, PlanView
from uavplan.ui.flight_control import PanelState

pytestmark = pytest.mark.udp
SCALE = 50.0


@pytest.fixture
def lab(tmp_path):
    with LoopbackGuard() as guard:
        builder = EnvironmentBuilder((3.0, 3.0, 2.0), 0.5, preview=False)
        builder.load(uavplan.data.path("environments", "thesis-1.json"))
        setup = DroneSetup(builder, drones=builder.loaded_drones)
        view = PlanView(builder, setup, limits="thesis", preview=False)
        panel = FlightPanel(view, setup, time_scale=SCALE, log_dir=tmp_path / "flights", live_plots=False)
        try:
            yield view, panel
        finally:
            panel.close()
    assert guard.violations == []


def wait_until(condition, timeout: float = 20.0) -> None:
    deadline = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < deadline, "timed out"
        time.sleep(0.002)


def truth(control, drone_id) -> dict:
    return control.emulator.truth(control.hosts[drone_id])


def test_hold_stops_every_drone_where_it_is_during_manual_flight(lab):
    _, panel = lab
    panel.connect()
    assert panel.hold_button.disabled  # nothing in the air
    panel.takeoff()
    assert panel.control.state is PanelState.AIRBORNE and not panel.hold_button.disabled
    control = panel.control
    start = {k: truth(control, k)["x_nominal"][-1] for k in control.clients}
    for k in control.clients:
        control.rc(k, 0, 60, 0, 0)  # forward: the drones drift on until told otherwise
    wait_until(lambda: all(abs(truth(control, k)["x_nominal"][-1] - start[k]) > 0.2 for k in control.clients))
    panel.hold_button.click()
    time.sleep(1.0 / SCALE * 5)  # let the last state lines of the move come in
    held = {k: (truth(control, k)["x_nominal"][-1], truth(control, k)["y_nominal"][-1]) for k in control.clients}
    time.sleep(0.1)  # 5 emulated s later: still there
    for k, c in control.clients.items():
        tr = truth(control, k)
        assert (tr["x_nominal"][-1], tr["y_nominal"][-1]) == pytest.approx(held[k], abs=1e-6), k
        assert tr["airborne"][-1]
        assert [o.command for o in c.outcomes if o.command == "stop"] == ["stop"]
        assert next(o for o in c.outcomes if o.command == "stop").ok  # nothing in flight: answered ok
    assert "hold" in control.message and control.state is PanelState.AIRBORNE
    panel.land()
    assert control.state is PanelState.ON_GROUND


def test_hold_during_a_flight_stops_the_moves_and_lands_every_drone(lab):
    view, panel = lab
    view.plan()
    panel.connect()
    panel.fly(wait=False)
    control = panel.control

    def moving_forward(k) -> bool:
        texts = [text for _, _, text in control.emulator.commands(control.hosts[k])]
        return any(t.startswith("forward") for t in texts)

    wait_until(lambda: control.state is PanelState.FLYING and all(moving_forward(k) for k in control.clients))
    assert not panel.hold_button.disabled  # busy with the flight, yet Hold is there
    panel.hold_button.click()
    result = panel.wait(timeout=60)
    assert "stopped from the panel" in control.message
    forced = 0
    for k, r in result.results.items():
        assert r.state is DroneState.ABORTED and r.stopped and r.reached_command is not None, (k, r)
        tr = truth(control, k)
        assert tr["z"][-1] == pytest.approx(0.0, abs=0.01) and not tr["airborne"][-1]
        forced += any(rec.text == "forced stop" for rec in control.emulator.replies(control.hosts[k]))
    assert forced >= 1  # at least one move was ended where the drone was
    assert control.state is PanelState.ON_GROUND
    assert np.all([not c.airborne for c in control.clients.values()])
