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
# # 9. The three experiments: route lengths, flight times, RMSE
#
# Reibán (2021), section IX, Fig. 56–71, Tables IV–IX, eq. (11). Four Tello EDU drones
# flew planned routes in three rooms of 3 m × 3 m × 2 m (voxels of 0.5 m); the thesis
# reports each route's length, its execution time and the RMSE per axis of the executed
# trajectory against the planned one.
#
# **What is reproduced here, and what is not.**
#
# * The route lengths (Tables V, VII, IX) come from the planner and are reproduced exactly.
# * The flights here are on the package's **emulator**, not on drones. The emulator flies
#   the SDK's commands with the drone's own timings (take-off, speed profiles, reply
#   latency), and perturbs the true pose with a drift model that is **ours**
#   (`uavplan.tello.emulator.Drift`: a random walk of the position and of the heading, a
#   constant heading rate, a random length error per move). Its magnitudes
#   (`EXPERIMENT_DRIFT`) are our choice of plausible values for a small drone that
#   positions itself by optical flow: not measured on a Tello, not fitted to the thesis.
# * The thesis's times and RMSE were measured on **real drones**, and its text gives them
#   only as bar charts (Fig. 59–60, 63–64, 67–68) whose values are not in the text we have;
#   those cells say so instead of showing a number.
# * Two RMSE are shown: of the drone's **odometry** against the plan (what the thesis's
#   supervisor could measure: the drone's own belief, Fig. 54–55) and of the emulator's
#   **true pose** against the plan (the real error, which only an emulator, or an external
#   positioning system, can know).

# %%
import os
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from uavplan.experiments import (
    EXPERIMENT_DRIFT,
    THESIS_ROOMS,
    results_table,
    route_comparison,
    run_experiments,
    style_comparison,
)
from uavplan.reproduce import save_table, tables_dir
from uavplan.telemetry import FIGURE_ONLY, Reference, analyze, error_growth, odometry_error, thesis_tables
from uavplan.viz import (
    plot_flight_times,
    plot_heights,
    plot_odometry_error,
    plot_rmse,
    plot_style_rmse,
    plot_trajectories,
    save_figure,
)

FAST = os.environ.get("UAVPLAN_FAST") == "1"
# Emulated seconds per wall second. The client waits at least 20 ms of wall time between
# commands, so a fast clock makes every flight a few seconds longer than the timing model;
# and a pause of the whole process (a busy machine) is a gap of time_scale times as long
# in the state stream, which dead reckoning cannot bridge.
TIME_SCALE = 10.0 if FAST else 5.0
SEEDS = (11,) if FAST else (11, 12, 13)
flights_root = (tables_dir().parent / "flights") if tables_dir() else Path(tempfile.mkdtemp(prefix="uavplan-09-"))
pd.set_option("display.width", 160)
print("drift of the experiments:", EXPERIMENT_DRIFT)
print(f"time scale {TIME_SCALE:g}, drift seeds {SEEDS}, flights in {flights_root}")

# %% [markdown]
# ## Flying the rooms
# Every room is planned with the thesis planner's limits (its numbers are then the
# thesis's), each drone's route becomes SDK commands (thesis style: turn to face each
# segment, then `forward`; compact style: no turns), and the four drones fly at once on
# the emulator, each with its own state machine, while a recorder keeps every state line
# (CSV, flushed as it arrives). Each room is flown once exactly (drift off), then once per
# seed with drift, in both styles.

# %%
flights = run_experiments(flights_root, seeds=SEEDS, time_scale=TIME_SCALE, progress=lambda name: print("flying", name))
results = results_table(flights)
print(f"{len(flights)} flights, {len(results)} drone flights, all landed: {bool(results['landed'].all())}")

# %% [markdown]
# ## Tables IV–IX: starts, goals and route lengths
# Read from the thesis's text, beside our plans of the same rooms (the obstacle layouts are
# reconstructions: the thesis has them only in its figures).

# %%
thesis = thesis_tables()
routes = route_comparison(thesis, flights)
routes["same"] = np.isclose(routes["thesis_length_m"], routes["our_length_m"])
save_table(routes, "09_tables_IV_IX_routes", title="Tables IV-IX: starts, goals and route lengths, thesis and ours",
           main=True)
routes

# %% [markdown]
# ## Per room: executed trajectories, flight times, RMSE, heights
# The first drifted flight in the thesis's style, as the thesis's figures show them.

# %%
FIGS = {1: (58, 59, 60, 69), 2: (62, 63, 64, 70), 3: (66, 67, 68, 71)}
first = {env: flights[(env, "thesis", SEEDS[0])] for env in THESIS_ROOMS}
for env, f in first.items():
    fig_traj, fig_time, fig_rmse, fig_h = FIGS[env]
    refs = {str(k): Reference.from_mission(m) for k, m in f.missions.items()}
    table = f.analysis.table()
    fig = plt.figure(figsize=(13, 4.5))
    plot_trajectories(f.log.frame, refs, fig.add_subplot(1, 2, 1, projection="3d"),
                      title=f"Fig. {fig_traj}: room {env}, odometry over the plan (white)")
    plot_trajectories(f.log.frame, refs, fig.add_subplot(1, 2, 2, projection="3d"), source="true",
                      title=f"room {env}, true pose (emulator) over the plan")
    save_figure(fig, f"09_fig{fig_traj}_trajectories_env{env}")
    fig, axes = plt.subplots(1, 3, figsize=(16, 3.8))
    plot_flight_times(table, axes[0], title=f"Fig. {fig_time}: room {env}, flight time")
    plot_rmse(table, axes[1], title=f"Fig. {fig_rmse}: room {env}, RMSE of the odometry")
    plot_rmse(table, axes[2], which="rmse_true", title=f"room {env}, RMSE of the true pose")
    fig.tight_layout()
    save_figure(fig, f"09_fig{fig_time}_fig{fig_rmse}_times_rmse_env{env}")
    axes = plot_heights(f.log.frame, references=refs, title=f"Fig. {fig_h}: room {env}, heights (plan dashed)")
    save_figure(axes[0].figure, f"09_fig{fig_h}_heights_env{env}")

# %% [markdown]
# ## The results table: thesis and ours, per drone
# Lengths in metres, times in seconds (time off the floor), RMSE in centimetres, time
# alignment (each sample against where the plan, timed by the commands as they were sent,
# puts the drone). Our numbers are the means over the drifted flights.

# %%
drifted = results[results["drift"] & (results["style"] == "thesis")]
ours = drifted.groupby(["environment", "drone"]).agg(
    our_length_m=("planned_length_m", "first"), predicted_time_s=("predicted_time_s", "mean"),
    flight_time_s=("flight_time_s", "mean"), rmse_x_cm=("rmse_x_cm", "mean"), rmse_y_cm=("rmse_y_cm", "mean"),
    rmse_z_cm=("rmse_z_cm", "mean"), rmse_true_x_cm=("rmse_true_x_cm", "mean"),
    rmse_true_y_cm=("rmse_true_y_cm", "mean"), rmse_true_z_cm=("rmse_true_z_cm", "mean")).reset_index()
main = ours.copy()
main.insert(2, "thesis_length_m", [thesis[(thesis.environment == e) & (thesis.route == int(d))].length_m.iloc[0]
                                   for e, d in zip(main.environment, main.drone)])
main.insert(4, "thesis_time_and_rmse", [f"{FIGURE_ONLY[e][0]} / {FIGURE_ONLY[e][1]} (real drones, not in the text)"
                                        for e in main.environment])
save_table(main, "09_results_thesis_vs_ours",
           title="Route lengths, flight times and RMSE per axis: thesis (real drones) and ours (emulator, our drift)",
           main=True)
main

# %% [markdown]
# ## An exact flight has no error
# With drift off the true pose follows the plan exactly, in time and in space, in both
# styles: the RMSE of the true pose is zero along the path (nearest-point alignment) and,
# in time, zero up to the receive delay of the state lines. The odometry is a little off:
# the velocities come in whole dm/s and at jittered receive times. A drone whose state
# stream had a gap (longer than 0.5 s here) is shown apart: across a gap dead reckoning
# can only guess.

# %%
exact = results[~results["drift"]]
nearest_true = pd.concat([analyze(f.log, method="nearest").table().assign(environment=k[0], style=k[1])
                          for k, f in flights.items() if k[2] is None], ignore_index=True)
steady = exact[exact["longest_gap_s"] <= 0.5]
exact_summary = pd.DataFrame({
    "nearest point, true pose [cm]": nearest_true.groupby("style")["rmse_true_total_cm"].max(),
    "time alignment, true pose [cm]": steady.groupby("style")["rmse_true_total_cm"].max(),
    "time alignment, odometry [cm]": steady.groupby("style")["rmse_total_cm"].max(),
    "odometry vs truth [cm]": steady.groupby("style")["odometry_total_cm"].max(),
    "drones without a gap": steady.groupby("style").size(),
    "drones with a gap": exact[exact["longest_gap_s"] > 0.5].groupby("style").size(),
}).fillna(0)
save_table(exact_summary.reset_index(), "09_exact_flights", title="Largest RMSE of the exact flights (drift off)")
exact_summary

# %% [markdown]
# ## Dead reckoning drifts with the distance flown
# The drone's odometry cannot see the drift: its error against the true pose grows as it
# flies (room 3, thesis style, first seed).

# %%
errors = odometry_error(first[3].log.frame)
ax = plot_odometry_error(errors, title="room 3: odometry error against distance flown")
save_figure(ax.figure, "09_odometry_error_growth")
growth = error_growth(errors)
save_table(growth, "09_odometry_error_growth", title="Odometry error growth, room 3 (m per m flown)")
growth

# %% [markdown]
# ## Do fewer direction changes lower the RMSE?
# The thesis concluded that direction changes (its routes 2 and 4 of room 3) raise the
# RMSE. Here the same rooms are flown in the compact style, which keeps the heading (no
# `cw`/`ccw`): fewer commands, shorter flights. Same seeds for both styles, so each pair
# meets the same drift draws. In our drift model a turn carries no error of its own; what
# a turn costs is time, in which the drift grows.

# %%
styles = style_comparison(results)
save_table(styles, "09_style_comparison", title="True-pose RMSE [cm] and flight time [s]: thesis against compact style",
           main=True)
ax = plot_style_rmse(results[results["drift"]], title="true-pose RMSE, thesis style against compact style")
save_figure(ax.figure, "09_style_rmse")
share = styles["compact_lower"].mean()
mean_thesis, mean_compact = styles["thesis_rmse_true_total_cm"].mean(), styles["compact_rmse_true_total_cm"].mean()
turning = styles[styles["thesis_turns"] > 0]
turn_thesis, turn_compact = turning["thesis_rmse_true_total_cm"].mean(), turning["compact_rmse_true_total_cm"].mean()
print(f"compact style lower for {share:.0%} of the drones; mean true RMSE {mean_thesis:.1f} cm (thesis style) "
      f"against {mean_compact:.1f} cm (compact); for the drones that turn: {turn_thesis:.1f} against "
      f"{turn_compact:.1f} cm")
by_turns = results[results["drift"] & (results["style"] == "thesis")].groupby("turns")["rmse_true_total_cm"].mean()
print("thesis style, mean true RMSE [cm] by number of turns:", by_turns.round(1).to_dict())
# paired by room, drone and seed (the same drift draws), for the drones whose thesis-style mission turns
pairs = results[results["drift"]].pivot_table(index=["environment", "drone", "seed"], columns="style",
                                               values=["rmse_true_total_cm", "turns"])
turned = pairs[pairs[("turns", "thesis")] > 0]
gain = turned[("rmse_true_total_cm", "thesis")] - turned[("rmse_true_total_cm", "compact")]
spread = gain.std(ddof=1) / np.sqrt(len(gain)) if len(gain) > 1 else float("nan")
verdict = ("lowers" if gain.mean() > 2 * spread else "raises" if gain.mean() < -2 * spread else
           "does not clearly change")
print(f"over {len(gain)} paired flights of turning drones the compact style {verdict} the true RMSE: "
      f"{gain.mean():+.1f} cm on average (standard error {spread:.1f} cm)")

# %% [markdown]
# Read these numbers for what they are: the emulator's drift grows with flight time, so
# a style that flies the same route in less time meets less of it, and a route with more
# direction changes takes longer in the thesis's style. Whether a real Tello also loses
# accuracy in the turns themselves (as the thesis's measurements suggest) is not something
# an emulator with our drift model can confirm or refute: that takes real drones and an
# external reference (a motion-capture system, or the mission pads).

# %% [markdown]
# ## Checks

# %%
assert routes["same"].all()  # Tables V, VII, IX: every route length reproduced
assert results["landed"].all()  # every drone of every flight flew its route and landed
assert (exact_summary["nearest point, true pose [cm]"] < 0.1).all()  # exact flights lie on the plan
assert (steady["rmse_true_total_cm"] < 3.0).all()  # and, in time, keep the plan's timing
assert (steady["odometry_total_cm"] < 5.0).all()  # odometry without drift within the stated bound
assert results[results["drift"]]["rmse_true_total_cm"].median() > 5 * exact["rmse_true_total_cm"].median()
assert (growth["per_metre"] > 0).all()  # the odometry error grows with distance
turns = styles[styles["thesis_turns"] > 0]
assert (turns["compact_flight_time_s"] < turns["thesis_flight_time_s"]).all()  # no turns to fly: shorter flights
