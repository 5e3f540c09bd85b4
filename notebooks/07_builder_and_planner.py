# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # 7. The environment builder and the planner's dialogs (Reibán 2021, Fig. 47–50)
#
# The thesis's system had a window to build the room from fixed-size blocks (Fig. 48), a
# dialog to enter and validate each drone's start and goal (Fig. 49), and a dialog naming
# the drones whose routes could not be built (Fig. 50). Here they are notebook widgets:
# click, type and press buttons in JupyterLab, or drive the same widgets from code, as
# the cells below do so that this notebook also runs headless (in CI).
#
# Every widget's buttons are methods too: `builder.toggle(i, j)` is a click on the grid,
# `setup.set(row, "start", "0, 2")` is typing into a field, `view.plan()` is the Plan button.
#
# The thesis's Fig. 48–50 are screenshots of its windows. Here each is rendered headless
# from the widget itself (`uavplan.viz.widgets`): the builder's layer grid is the very
# image its canvas shows and its 3D view the very figure; the entry rows are the text in
# each field with the message the validator shows beside it; the failure notice is the
# text of the notice the plan view shows, with its 3D view. Buttons, sliders and text
# boxes are drawn as text, not as the browser draws them.

# %%
import tempfile
from pathlib import Path

import numpy as np

import uavplan.data
from uavplan.ui import ControlPad, DroneSetup, EnvironmentBuilder, FlightPanel, PlanView
from uavplan.viz import architecture, save_figure, widgets
from uavplan.world import Room

# %% [markdown]
# ## The room, block by block (Fig. 48)
#
# The grid shows one layer of the room seen from above (x to the right, y up); layer 0
# touches the floor. Click a cell to add a block or remove it, drag to paint, pick the
# layer with the slider; the *column* brush edits every layer of a cell at once. The 3D
# view follows each edit. A light grey cell is free on this layer but occupied below.

# %%
builder = EnvironmentBuilder(size_m=(3.0, 3.0, 2.0), voxel_size=0.5, name="environment-1")
builder

# %% [markdown]
# The blocks of the thesis's first experiment room (3 m × 3 m × 2 m, voxels of 0.5 m),
# layer by layer, as you would click them:

# %%
ENVIRONMENT_1 = {
    0: [(1, 1), (2, 3), (3, 0), (3, 5), (4, 1), (4, 4)],
    2: [(1, 4), (3, 2)],
    3: [(1, 0), (1, 5), (3, 0), (3, 5), (4, 1), (4, 4)],
}
for layer, cells in ENVIRONMENT_1.items():
    builder.layer = layer
    builder.paint(cells)
builder.layer = 0
builder.voxel_map.describe(), len(builder.voxel_map.occupied_voxels())

# %% [markdown]
# It is the room stored with the project (`data/environments/thesis-1.json`):

# %%
stored = Room.load(uavplan.data.path("environments", "thesis-1.json"))
assert np.array_equal(builder.voxel_map.blocked, stored.voxel_map.blocked)

# %% [markdown]
# ## Four drones, checked as you type (Fig. 49)
#
# One row per drone: its id, take-off pad and landing pad (floor cells `i, j`), and its
# address (the emulator's 127.0.0.11 … stand in for the thesis's router addresses
# 192.168.100.11 …). A pad outside the room, on a block, or shared by two drones, and a
# malformed address, are marked next to the field, and Plan stays disabled until every
# entry is valid. The text is read as numbers, never run as code.

# %%
setup = DroneSetup(builder, drones=4)
setup

# %%
[(t.id, t.start_cell, t.goal_cell) for t in setup.tasks()]

# %% [markdown]
# A start outside the room, then a start on a block, then an expression instead of numbers:

# %%
setup.set(1, "start", "9, 2")
print(setup.messages())
assert setup.errors == {(1, "start"): "(9, 2) is outside the floor: i in 0..5, j in 0..5"}
fig = widgets.render_drone_setup(setup, title="Fig. 49: entering the starts and goals (one entry refused)")
save_figure(fig, "07_fig49_coordinates")
assert widgets.setup_rows(setup)[1]["start"] == ("9, 2", "(9, 2) is outside the floor: i in 0..5, j in 0..5")
setup.set(1, "start", "1, 1")
assert setup.errors == {(1, "start"): "(1, 1) is on a block"}
setup.set(1, "start", "__import__('os').getcwd()")
assert "not a floor cell" in setup.errors[(1, "start")] and not setup.valid
setup.set(1, "start", "0, 2")
assert setup.valid

# %% [markdown]
# The builder with the four drones' pads (green: take-off, red: landing), as Fig. 48:

# %%
fig = widgets.render_builder(builder, title="Fig. 48: the environment builder (environment 1, layer 0)")
save_figure(fig, "07_fig48_builder")

# %% [markdown]
# ## Plan, and the failure notice (Fig. 47, 50)
#
# The planner (Fig. 47) takes the room, every drone's start and goal, the drone's physical
# limits and the route conditions, and answers with a route per drone or a failure that
# names the drone and the reason. The diagram is drawn from `plan_fleet`'s parameters, the
# fields of `FlightLimits` and the failure reasons the planner knows.

# %%
concept = architecture.planner_concept("thesis")
ax = architecture.plot_diagram(concept, title="Fig. 47: the path planning system")
save_figure(ax.figure, "07_fig47_planner")

# %% [markdown]
# The Plan button plans the drones one after the other, each route an obstacle for the
# next (section VI-C). With the thesis's own limits (take-off to the 1.25 m layer), every
# route of this room is 5 m long, as in Table V.

# %%
view = PlanView(builder, setup, limits="thesis")
view

# %%
report = view.plan()
lengths = {k: p.length_m for k, p in report.plans.items()}
lengths

# %%
assert report.all_planned and lengths == {1: 5.0, 2: 5.0, 3: 5.0, 4: 5.0}  # Reibán 2021, Table V

# %% [markdown]
# A block above drone 4's landing pad (layer 1, 0.5–1 m) closes its descent. The planner
# names drone 4 and the reason; the other three stay planned.

# %%
builder.toggle(5, 5, layer=1)
report = view.plan()
print("\n".join(view.failure_messages))

# %%
fig = widgets.render_plan_view(view, title="Fig. 50: the failure notice (drone 4's landing column blocked)")
save_figure(fig, "07_fig50_failure")

# %%
failure = report[4]
assert not failure.ok and failure.reason == "pad_blocked" and "drone 4" in view.failure_messages[0]
assert "plan_fleet" in concept.block("planner").text and all(architecture.resolve(t) for t in concept.targets)
assert sorted(report.plans) == [1, 2, 3] and all(p.length_m == 5.0 for p in report.plans.values())

# %% [markdown]
# Undo the block and plan again:

# %%
builder.undo()
report = view.plan()
assert report.all_planned

# %% [markdown]
# ## Fly the plan (Fig. 55)
#
# The flight panel connects to the UDP emulator on loopback (one emulated Tello EDU per
# drone, on its start pad, at 127.0.0.11 …) or, with *drones at their addresses*, to real
# drones on a router. After connecting it runs a preflight check per drone (battery, SDK
# version, state arriving on port 8890). Take-off, Land and Fly plan are enabled only when
# they make sense; EMERGENCY is always there. The line under the buttons gives every
# drone's height (from its state's `tof`) four times a second, and the plots below it are
# the supervisor's live heights and trajectories. *Save log* writes the recorded state
# lines as CSV or XLSX.

# %%
panel = FlightPanel(view, setup, mode="emulator", time_scale=10.0)
panel

# %% [markdown]
# The manual pad moves one airborne drone with `rc` (buttons, the keys once its canvas is
# clicked, or a gamepad):

# %%
pad = ControlPad(panel)
pad

# %% [markdown]
# Connect (the Connect button) and read the preflight table:

# %%
checks = panel.connect()
{k: (c.battery_percent, c.sdk_version, c.ok) for k, c in checks.items()}

# %%
assert all(c.ok for c in checks.values())
assert panel.buttons["takeoff"].disabled is False and panel.buttons["land"].disabled is True

# %% [markdown]
# Take-off: every drone climbs to about 0.8 m and hovers; then land.

# %%
panel.takeoff()
heights = {k: r.height_cm for k, r in panel.control.readings().items()}
print(heights)
assert all(70 <= h <= 90 for h in heights.values()) and panel.buttons["takeoff"].disabled
panel.land()

# %% [markdown]
# Fly the plan in the thesis's style (one axis per command, Table III):

# %%
result = panel.fly(style="thesis")
print(result.table())

# %% [markdown]
# Every drone landed on its goal pad (the emulator knows where each drone really is):

# %%
assert result.all_landed
for k, plan in report.plans.items():
    truth = panel.control.emulator.truth(panel.control.hosts[k])
    end = np.array([truth["x"][-1], truth["y"][-1], truth["z"][-1]])
    assert np.allclose(end, plan.waypoints_m[-1], atol=0.05), (k, end)

# %%
out = Path(tempfile.mkdtemp(prefix="uavplan-07-"))
files = [panel.save_log(out / "flight.csv"), panel.save_log(out / "flight.xlsx")]
assert all(f.stat().st_size > 0 for f in files)
panel.disconnect()
assert panel.control.state == "disconnected" and not panel.buttons["connect"].disabled

# %% [markdown]
# ## A larger room: 20 × 20 × 8 voxels
#
# The grid is one image redrawn from numpy, so a large layer stays quick to edit; here a
# wall with a door, built with the column brush (every layer of a cell at once):

# %%
hall = EnvironmentBuilder(size_m=(10.0, 10.0, 4.0), voxel_size=0.5, name="hall")
hall.paint([(10, j) for j in range(20) if j not in (9, 10)], column=True)
hall

# %%
assert hall.voxel_map.shape == (20, 20, 8) and int(hall.voxel_map.blocked.sum()) == 18 * 8
