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
# # 10. Beyond the thesis: planning many drones in space and time
#
# The thesis plans its drones one after the other and makes every route already planned a
# permanent obstacle (Reibán 2021, section VI-C). That keeps the separation, but it
# forbids two drones ever to use the same air, even minutes apart: crossing routes (its
# environment 3) must pass at different heights, and its conclusion expects larger,
# denser rooms to fail.
#
# Here time is part of the plan. Every drone gets a *timed* route: a move to a
# neighbouring voxel or a hover, each lasting whole *ticks* (one voxel at the cruise speed,
# 1 s for 0.5 m at 0.5 m/s); take-off (about 5 s to 0.8 m, then the climb to the 1.25 m
# layer: 6 ticks) and landing (about 3 s: 3 ticks) take their real time and fill their pad
# column. Two drones conflict when their centres come closer than the separation along
# x, y and z at once at *any moment*, checked over continuous time. Three strategies:
#
# * `sequential`: the thesis's method, flown all at once from t = 0;
# * `prioritized`: one drone after the other, each with space-time A* against the timed
#   routes of the earlier ones (other orders tried when one fails);
# * `cbs`: conflict-based search, the least sum of arrival times on this discretised model
#   (Sharon et al. 2015), within a time and node limit.
#
# Every plan below is re-checked by `check_fleet`, an independent checker that samples all
# drones' positions finely over the whole flight.

# %%
import os
import time

import numpy as np

from uavplan.constraints import TELLO, FlightLimits
from uavplan.data import path as data_path
from uavplan.data import shared_path
from uavplan.fleet import (
    STRATEGIES,
    MapfInstance,
    cbs,
    check_fleet,
    compare,
    markdown_table,
    pair_gaps,
    plan_fleet,
    prioritized,
    random_scenario,
    summarise,
)
from uavplan.fleet.spacetime import step_timing
from uavplan.flight import closest_approach, emulated_fleet, fly_timed, separation_of, true_tracks
from uavplan.mission import timed_missions
from uavplan.viz import pads_of, plot_separation, plot_strategy_comparison, plot_voxel_room, save_figure
from uavplan.world import Room

FAST = os.environ.get("UAVPLAN_FAST") == "1"
room3 = Room.load(data_path("environments", "thesis-3.json"))
timing = step_timing(TELLO, 0.5, 4)
print(f"one tick = {timing.tick_s:g} s; take-off {timing.takeoff_s:g} s -> {timing.takeoff_ticks} ticks; "
      f"landing {timing.land_s:g} s -> {timing.land_ticks} ticks")

# %% [markdown]
# ## Environment 3: crossing routes
#
# Drones 1 and 4 fly corner to corner, 2 and 3 swap sides: their routes cross. Under the
# Tello's limits every strategy plans all four, because the room has layers to spare. The
# difference is *how*: the thesis's routes never share a voxel, the time-aware routes do,
# at different moments.

# %%
reports = {s: plan_fleet(room3.voxel_map, room3.drones, TELLO, strategy=s) for s in STRATEGIES}


def shared_voxels(report):
    """Voxels above the floor that more than one drone's route passes through."""
    seen = {}
    for k, plan in report.plans.items():
        for v in set(plan.route):
            if v[2] > 0:
                seen.setdefault(v, set()).add(k)
    return sorted(v for v, ks in seen.items() if len(ks) > 1)


for s, r in reports.items():
    verdict = check_fleet(r)
    print(f"{s:12s} planned {len(r.plans)}/4, sum of arrival times {r.sum_of_costs_s:5.1f} s, "
          f"makespan {r.makespan_s:4.1f} s, voxels shared by two routes {len(shared_voxels(r)):2d}, "
          f"check: {verdict.describe()}")

# %% [markdown]
# ## One cruise layer: now the routes *must* cross in the same air
#
# To take the heights away, limit the drones to one cruise layer (take-off, cruise and
# landing all at 1.25 m). A corner-to-corner route in one plane cuts the room in two, so
# the thesis's method can plan only some of the drones, whatever the order. In space and
# time every drone flies, all of them in that one layer: they cross the same voxels at
# different moments, and a drone hovers a second where it has to.

# %%
one_layer = FlightLimits(name="one-layer", takeoff_height_m=1.0, min_height_m=1.0, max_height_m=1.25)
flat = {s: plan_fleet(room3.voxel_map, room3.drones, one_layer, strategy=s) for s in STRATEGIES}
for s, r in flat.items():
    layers = sorted({k for sch in r.schedules.values() for k in sch.cruise_layers})
    print(f"{s:12s} planned {len(r.plans)}/4 {sorted(r.plans)}, cruise layers used {layers}, "
          f"hover {sum(sch.hover_s for sch in r.schedules.values()):.0f} s, check ok: {check_fleet(r).ok}")
    for f in r.failures.values():
        print("    ", f.message)

# %%
ax = plot_voxel_room(room3.voxel_map, flat["cbs"], pads=pads_of(room3.drones),
                     title="environment 3, one cruise layer: CBS's timed routes cross")
save_figure(ax.figure, "10_env3_one_layer_routes")

# %%
ax = plot_separation(flat["cbs"].schedules, [(1, 4), (2, 3), (1, 2)],
                     title="environment 3, one layer: the crossing pairs keep 0.5 m at every moment")
save_figure(ax.figure, "10_env3_separation")

# %%
for a, b in [(1, 4), (2, 3)]:
    sa, sb = flat["cbs"].schedules[a], flat["cbs"].schedules[b]
    common = sorted(set(v for v in flat["cbs"][a].route if v[2] > 0) & set(v for v in flat["cbs"][b].route if v[2] > 0))
    times = np.arange(0, max(sa.arrival_s, sb.arrival_s), 0.01)
    closest = pair_gaps(sa, sb, times).max(axis=1).min()
    print(f"drones {a} and {b}: {len(common)} voxels in common, never closer than {closest:.2f} m (largest axis gap)")

# %% [markdown]
# ## The comparison, small version (the full one is `benchmarks/bench_fleet_strategies.py`)
#
# Generated rooms of 6 × 6 × 4 voxels (the thesis's room size) and 40 × 40 × 12 voxels
# (20 m × 20 m × 6 m), with a share of the voxels above the floor occupied at random, and
# drones on random distinct pads. Seeded: the same scenarios every run. CBS gets 2 s per
# scenario here; when it stops early it returns the best conflict-free plan it knows (the
# prioritized one) and says so.

# %%
seeds = (1, 2) if FAST else (1, 2, 3)
scenarios = [random_scenario(shape, density, n, np.random.default_rng(seed), seed=seed)
             for shape, density, n in [((6, 6, 4), 0.1, 8), ((6, 6, 4), 0.3, 8), ((6, 6, 4), 0.1, 16),
                                       ((40, 40, 12), 0.2, 16), ((40, 40, 12), 0.3, 32)]
             for seed in seeds]
t0 = time.perf_counter()
rows = compare(scenarios, time_limit_s=2.0)
summary = summarise(rows)
print(f"{len(scenarios)} scenarios x 3 strategies in {time.perf_counter() - t0:.0f} s\n")
print(markdown_table(summary))

# %%
ax = plot_strategy_comparison(summary, title="drones planned: thesis's method against time-aware planning")
save_figure(ax.figure, "10_strategy_comparison")

# %% [markdown]
# ## Sixteen drones in the 40 × 40 × 12 room with CBS (its limit: 10 s)

# %%
big = random_scenario((40, 40, 12), 0.2, 16, np.random.default_rng(2021), seed=2021)
r_big = plan_fleet(big.voxel_map, big.drones, TELLO, strategy="cbs", time_limit_s=10.0)
print(f"{len(r_big.plans)}/16 planned in {r_big.planning_time_s:.2f} s, optimal: {r_big.optimal} ({r_big.message})")

# %% [markdown]
# ## The published 2D instances (libMultiRobotPlanning)
#
# The same searches on the classic model (4-connected moves and waits, vertex and swap
# conflicts): CBS finds the costs those tests assert. `simple1b` is `simple1` with the
# agents listed the other way; the published 2 is prioritized planning in file order, where
# the first agent parks in the second one's only way (the second gets no path).

# %%
mapf = {}
for name in ("simple1", "simple1b", "circle", "atGoal", "swap2"):
    inst = MapfInstance.from_yaml(shared_path("benchmarks", "libMultiRobotPlanning", "test", f"mapf_{name}.yaml"))
    p = inst.problem()
    mapf[name] = (cbs(p), prioritized(p, try_orders=0))
    print(f"{name:9s} CBS {mapf[name][0].sum_of_costs:3d} (optimal {mapf[name][0].optimal}), "
          f"prioritized in file order {mapf[name][1].sum_of_costs:3d} with {len(mapf[name][1].failures)} failed")

# %% [markdown]
# ## Flying the timed plans
#
# Each drone's schedule becomes a *timed mission* (`uavplan.mission.scheduled`): one SDK command
# per schedule step, holds as waits (the client's keep-alive keeps a hovering Tello from
# landing by itself). The run (`uavplan.flight.schedule_gate.fly_timed`) keeps the fleet in step
# with a gate before every step: a step planned to start at `s` waits until every other drone
# has finished its steps planned to end by `s` (a late drone holds the others back), and until
# the box it sweeps keeps 0.5 m from every other drone's claim (its resting point, or the box of
# the step it flies). Here `flat["cbs"]` (environment 3, one layer) flies on the emulator
# (drift off, no faults); the referee is the emulator's true positions of all four drones,
# sampled every 0.05 emulated s over the whole flight.

# %%
flight_scale = 20.0 if FAST else 10.0
timed = timed_missions(flat["cbs"])
with emulated_fleet({k: m.mission for k, m in timed.items()}, time_scale=flight_scale, seed=0) as (emu, clients):
    flight = fly_timed(timed, clients, separation=separation_of(one_layer))
    _t, tracks = true_tracks(emu, {k: c.host for k, c in clients.items()}, dt_s=0.05)
margin, pair_a, pair_b, _i = closest_approach(tracks, separation_of(one_layer))
print(flight.fleet.table())
print(f"steps that waited for another drone: {len(flight.waits)}; closest pair {pair_a}-{pair_b}: "
      f"{0.5 + margin:.3f} m along its best axis (0.5 m needed)")

# %% [markdown]
# ## What this notebook asserts

# %%
# environment 3, Tello limits: every strategy plans all four without conflict; CBS is least
for s, r in reports.items():
    assert r.all_planned and check_fleet(r).ok, s
assert reports["cbs"].optimal
assert reports["cbs"].sum_of_costs_s <= min(r.sum_of_costs_s for r in reports.values())
assert shared_voxels(reports["sequential"]) == []  # the thesis's routes never share air
assert shared_voxels(reports["cbs"])                # the timed ones do, at other moments
# one cruise layer: the thesis's method cannot cross; time-aware routes cross with no height change
assert len(flat["sequential"].plans) < 4
for s in ("prioritized", "cbs"):
    assert flat[s].all_planned and check_fleet(flat[s]).ok
    assert all(set(sch.cruise_layers) == {2} for sch in flat[s].schedules.values())
# the comparison: every plan passes the checker (the time-aware ones also with the drones that got no
# route standing on their pads); on the dense rooms the time-aware strategies plan strictly more drones
# than the thesis's method; CBS is never above prioritized
assert all(r["checked_planned"] for r in rows)
assert all(r["checked"] for r in rows if r["strategy"] != "sequential")
planned = {k: sum(r["planned"] for r in rows if r["strategy"] == k) for k in STRATEGIES}
assert planned["prioritized"] > planned["sequential"] and planned["cbs"] > planned["sequential"]
for sc in {(r["scenario"], r["seed"]) for r in rows}:
    mine = {r["strategy"]: r for r in rows if (r["scenario"], r["seed"]) == sc}
    if mine["cbs"]["all_planned"] and mine["prioritized"]["all_planned"]:
        assert mine["cbs"]["sum_of_costs_s"] <= mine["prioritized"]["sum_of_costs_s"]
# sixteen drones in the 40 x 40 x 12 room: planned and proved optimal within CBS's 10 s limit
assert r_big.all_planned and r_big.optimal and check_fleet(r_big).ok
# the published costs (libMultiRobotPlanning's tests)
assert [mapf[n][0].sum_of_costs for n in ("simple1", "simple1b", "circle", "atGoal", "swap2")] == [8, 8, 4, 0, 12]
assert mapf["simple1b"][1].sum_of_costs == 2 and len(mapf["simple1b"][1].failures) == 1
# the timed plan of environment 3 (one layer) flown on the emulator kept the separation and landed every drone
assert flight.ok, (flight.deadlock, flight.fleet.table())
assert margin >= -1e-3, (margin, pair_a, pair_b)
