"""FlightPanel and FlightControl on the UDP emulator: the buttons follow the flight state, the drones
do what the buttons say (checked against the emulator's true poses), the log is saved."""

from __future__ import annotations

import re
import time

import numpy as np
import pytest

pytest.importorskip("ipywidgets")

import uavplan.data
from uavplan.errors import InvalidInputError
from uavplan.tello.testing import LoopbackGuard
from uavplan.ui import DroneSetup, EnvironmentBuilder, FlightPanel, PlanView
from uavplan.ui.flight_control import FlightControl, PanelState

pytestmark = pytest.mark.udp
SCALE = 50.0


@pytest.fixture
def guard():
    with LoopbackGuard() as g:
        yield g
    assert g.violations == []


@pytest.fixture
def lab(guard, tmp_path):
    builder = EnvironmentBuilder((3.0, 3.0, 2.0), 0.5, preview=False)
    builder.load(uavplan.data.path("environments", "thesis-1.json"))
    setup = DroneSetup(builder, drones=builder.loaded_drones)
    view = PlanView(builder, setup, limits="thesis", preview=False)
    panel = FlightPanel(view, setup, time_scale=SCALE, log_dir=tmp_path / "flights", live_plots=False)
    yield builder, setup, view, panel
    panel.close()


def enabled(panel) -> set[str]:
    return {name for name, b in panel.buttons.items() if not b.disabled}


def wait_until(condition, timeout: float = 20.0) -> None:
    deadline = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < deadline, "timed out"
        time.sleep(0.005)


def truth_end(control, drone_id) -> np.ndarray:
    t = control.emulator.truth(control.hosts[drone_id])
    return np.array([t["x"][-1], t["y"][-1], t["z"][-1]])


def test_the_buttons_follow_the_flight_state(lab):
    _, _, view, panel = lab
    assert enabled(panel) == {"connect"} and not panel.emergency_button.disabled
    view.plan()
    panel.connect()
    assert panel.control.state is PanelState.ON_GROUND
    assert enabled(panel) == {"disconnect", "preflight", "takeoff", "fly", "save"}
    panel.takeoff()
    assert panel.control.state is PanelState.AIRBORNE
    assert enabled(panel) == {"land", "save"} and not panel.emergency_button.disabled
    panel.land()
    assert enabled(panel) == {"disconnect", "preflight", "takeoff", "fly", "save"}
    panel.fly()
    assert "fly" not in enabled(panel)  # the drones now sit on their goal pads
    assert "reconnect" in panel.buttons["fly"].tooltip
    panel.disconnect()
    assert enabled(panel) == {"connect", "save"}  # the log of the flight can still be saved


def test_connect_waits_for_valid_drone_entries(lab):
    _, setup, _, panel = lab
    setup.set(2, "host", "127.0.0.1.5")
    assert panel.buttons["connect"].disabled
    with pytest.raises(InvalidInputError, match="not valid"):
        panel.connect()
    setup.set(2, "host", "127.0.0.13")
    assert not panel.buttons["connect"].disabled


def test_fly_is_disabled_without_a_plan_and_refused_from_code(lab):
    _, _, _, panel = lab
    panel.connect()
    assert panel.buttons["fly"].disabled
    with pytest.raises(InvalidInputError, match="no plan to fly"):
        panel.fly()


def test_preflight_reports_every_drone_and_a_weak_battery_blocks_take_off(guard, tmp_path):
    control = FlightControl(tmp_path)
    hosts = {1: "127.0.0.11", 2: "127.0.0.12"}
    checks = control.connect_emulator(hosts, time_scale=SCALE, battery=[90, 12])
    try:
        assert checks[1].ok and checks[1].battery_percent == 90 and checks[1].sdk_version == 20
        assert checks[1].state_fresh and checks[1].state_lines > 0
        assert not checks[2].ok and checks[2].problems == ("battery 12 % is below 20 %",)
        assert "takeoff" not in control.allowed_actions() and "fly" not in control.allowed_actions()
        with pytest.raises(InvalidInputError, match="preflight check has not passed"):
            control.takeoff()
    finally:
        control.close()
    assert control.state is PanelState.DISCONNECTED


def test_take_off_lifts_every_drone_and_land_brings_them_down(lab):
    _, _, view, panel = lab
    view.plan()
    panel.connect()
    panel.takeoff()
    readings = panel.control.readings()
    for k in readings:
        true_z = truth_end(panel.control, k)[2]
        assert 0.7 <= true_z <= 0.9  # the Tello's take-off height, from the emulator's truth
        assert abs(readings[k].height_cm - 100 * true_z) <= 5  # what the label shows
    time.sleep(2 * 0.25)  # the labels refresh four times a second
    shown = dict(re.findall(r"data-drone='(\w+)'>(\d+)</span> cm", panel.readings.value))
    assert shown.keys() == {"1", "2", "3", "4"}
    assert all(abs(int(h) - 100 * truth_end(panel.control, int(k))[2]) <= 5 for k, h in shown.items())
    panel.land()
    assert all(truth_end(panel.control, k)[2] == pytest.approx(0.0, abs=0.01) for k in readings)


def test_flying_the_plan_lands_every_drone_on_its_goal_pad(lab, tmp_path):
    _, _, view, panel = lab
    report = view.plan()
    panel.connect()
    result = panel.fly(style="compact", mode="barrier")
    assert result.all_landed and result.mode == "barrier"
    for k, plan in report.plans.items():
        assert np.allclose(truth_end(panel.control, k), plan.waypoints_m[-1], atol=0.05)
    assert "landed" in panel.result_table.value
    csv = panel.save_log(tmp_path / "out" / "log.csv")
    xlsx = panel.save_log(tmp_path / "out" / "log.xlsx")
    import pandas as pd

    frame = pd.read_csv(csv)
    assert set(frame["drone"].astype(str)) == {"1", "2", "3", "4"}
    assert frame["h"].max() >= 120  # the cruise layer is 1.25 m up
    telemetry = pd.read_excel(xlsx, sheet_name="telemetry")  # saved a moment later: the same rows and more
    assert len(telemetry) >= len(frame)
    assert telemetry["raw"].iloc[: len(frame)].tolist() == frame["raw"].tolist()


def test_a_failed_drone_is_not_flown_and_stays_on_its_pad(lab):
    builder, _, view, panel = lab
    builder.toggle(5, 5, layer=1)  # drone 4 cannot land
    report = view.plan()
    assert sorted(report.plans) == [1, 2, 3]
    panel.connect()
    start_4 = truth_end(panel.control, 4)
    result = panel.fly()
    assert sorted(result.results) == [1, 2, 3] and result.all_landed
    assert np.allclose(truth_end(panel.control, 4), start_4)  # drone 4 never moved
    assert np.allclose(start_4[:2], builder.voxel_map.center((0, 5, 0))[:2])


def test_land_during_a_flight_stops_it_and_lands_everyone(lab):
    _, _, view, panel = lab
    view.plan()
    panel.connect()
    panel.fly(wait=False)
    wait_until(lambda: panel.control.state is PanelState.FLYING
               and any(truth_end(panel.control, k)[2] > 0.5 for k in panel.control.clients))
    assert not panel.buttons["land"].disabled and panel.buttons["takeoff"].disabled
    panel.land()
    result = panel.wait(timeout=60)
    assert not result.all_landed and "stopped from the panel" in panel.control.message
    assert all(truth_end(panel.control, k)[2] == pytest.approx(0.0, abs=0.01) for k in panel.control.clients)
    assert panel.control.state is PanelState.ON_GROUND


def test_emergency_stops_the_motors_at_once_even_mid_command(lab):
    _, _, view, panel = lab
    view.plan()
    panel.connect()
    panel.takeoff(wait=False)
    wait_until(lambda: truth_end(panel.control, 1)[2] >= 0.3)
    panel.emergency()  # while take-off is still under way
    assert panel.control.state is PanelState.STOPPED
    panel.wait(timeout=30)
    time.sleep(2.0 / SCALE * 10)
    assert all(truth_end(panel.control, k)[2] == pytest.approx(0.0, abs=0.01) for k in panel.control.clients)
    assert enabled(panel) == {"disconnect", "preflight", "save"}
    assert all("emergency" in [o.command for o in t.outcomes] for t in panel.control.clients.values())


def test_an_action_in_the_wrong_state_is_refused_with_the_reason(guard, tmp_path):
    control = FlightControl(tmp_path)
    with pytest.raises(InvalidInputError, match=r"land is not possible now \(disconnected\): nothing is flying"):
        control.land()
    with pytest.raises(InvalidInputError, match="save is not possible now"):
        control.save_log(tmp_path / "x.csv")
    control.emergency()  # always allowed; nothing to stop
    assert "nothing is connected" in control.message
    control.connect_emulator({1: "127.0.0.11"}, time_scale=SCALE)
    try:
        with pytest.raises(InvalidInputError, match="connect is not possible now"):
            control.connect_emulator({1: "127.0.0.11"}, time_scale=SCALE)
        with pytest.raises(InvalidInputError, match="save the log as csv or xlsx"):
            control.save_log(tmp_path / "x.json")
    finally:
        control.close()


def test_connecting_to_drones_at_their_addresses(guard, tmp_path):
    """The 'hosts' mode, against an emulator running on its own (as ``uavplan emulate`` would)."""
    import socket

    from uavplan.tello import Emulator

    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:  # a free port for the drones' state
        s.bind(("127.0.0.1", 0))
        state_port = s.getsockname()[1]
    with Emulator(2, port=0, state_port=state_port, time_scale=SCALE) as emu:
        control = FlightControl(tmp_path)
        ids = {"alpha": emu.addresses[0], "beta": emu.addresses[1]}
        checks = control.connect_hosts(ids, allow_network=False, state_port=state_port, time_scale=SCALE)
        try:
            assert control.mode == "hosts" and all(c.ok for c in checks.values())
            assert control.hosts == {"alpha": "127.0.0.11", "beta": "127.0.0.12"}
            control.takeoff()
            assert emu.truth("127.0.0.12")["z"][-1] == pytest.approx(0.8, abs=0.1)
            assert control.readings()["beta"].height_cm >= 70
            control.land()
        finally:
            control.close()
