"""PlanView: the Plan button follows the entries, failures name the drone, the others stay planned."""

from __future__ import annotations

import html

import pytest

pytest.importorskip("ipywidgets")

import uavplan.data
from uavplan.ui import DroneSetup, EnvironmentBuilder, PlanView
from uavplan.world.rooms import Room


@pytest.fixture
def lab():
    builder = EnvironmentBuilder((3.0, 3.0, 2.0), 0.5, preview=False)
    builder.load(uavplan.data.path("environments", "thesis-1.json"))
    setup = DroneSetup(builder, drones=builder.loaded_drones)
    view = PlanView(builder, setup, limits="thesis", preview=False)
    return builder, setup, view


def test_the_thesis_room_gives_the_table_v_lengths(lab):
    _, _, view = lab
    report = view.plan()
    assert {k: p.length_m for k, p in report.plans.items()} == {1: 5.0, 2: 5.0, 3: 5.0, 4: 5.0}
    table = view.table.value
    assert table.count("<tr>") == 1 + 4 + 1  # header, one row per drone, total
    assert "20.00" in table  # total length [m]
    assert view.failure_messages == [] and view.failures_box.children == ()


def test_plan_is_disabled_while_an_entry_is_invalid_and_says_why(lab):
    _, setup, view = lab
    assert not view.plan_button.disabled
    setup.set(1, "start", "7, 2")
    assert view.plan_button.disabled
    assert "row 2 (drone 2), start: (7, 2) is outside the floor" in html.unescape(view.message.value)
    view.plan_button.click()  # a disabled button's handler refuses as well
    assert view.report is None
    setup.set(1, "start", "0, 2")
    assert not view.plan_button.disabled
    view.plan_button.click()
    assert view.report is not None and view.report.all_planned


def test_a_failed_drone_is_named_with_its_reason_and_the_others_stay_planned(lab):
    builder, _, view = lab
    builder.toggle(5, 5, layer=1)  # over drone 4's landing pad
    report = view.plan()
    assert sorted(report.plans) == [1, 2, 3] and report[4].reason == "pad_blocked"
    [message] = view.failure_messages
    assert message.startswith("Route not built for drone 4 — an obstacle is on its pad or above it")
    [notice] = view.failures_box.children
    assert "Route not built for drone 4" in notice.value and "(5, 5, 1)" in notice.value
    assert html.unescape(view.table.value).count("failed") == 1
    builder.undo()
    assert view.plan().all_planned and view.failures_box.children == ()


def test_the_limits_and_moves_dropdowns_are_used():
    room = Room.load(uavplan.data.path("environments", "thesis-3.json"))
    setup = DroneSetup(room.voxel_map, drones=room.drones)
    view = PlanView(room.voxel_map, setup, limits="thesis", preview=False)
    six = view.plan()
    view.connectivity_input.value = 26
    diagonal = view.plan()
    assert view.limits().connectivity == 26 and diagonal.limits.connectivity == 26
    assert diagonal.total_length_m < six.total_length_m
    assert {k: p.length_m for k, p in six.plans.items()} == {1: 7.5, 2: 5.5, 3: 5.5, 4: 7.5}  # Table IX


def test_listeners_get_the_report_and_the_3d_view_draws_every_route(lab):
    builder, setup, _ = lab
    view = PlanView(builder, setup, limits="thesis")
    got = []
    view.on_plan(got.append)
    report = view.plan()
    assert got == [report]
    assert len(view._axes.get_lines()) == 4 and view._axes.get_title() == "4 of 4 routes"
