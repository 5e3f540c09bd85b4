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
# # 4. Voxel A* under the Tello's flight limits
#
# Reibán (2021), section III, V-B and VI-B: Fig. 13, 23–26, 40–44 and Table I.
#
# The room becomes voxels of 0.5 m, the size of the drone's safety cube. A voxel is
# `(i, j, k)`: `i` along x, `j` along y, `k` the height layer, with `k = 0` the layer that
# touches the floor (0 to 0.5 m). A* searches this 3D grid with six neighbours, unit steps
# and the Manhattan heuristic. Plain 3D A* does not know that a drone cannot slide along the
# floor; the thesis's fix makes the route climb straight up to the take-off layer, cruise
# between the minimum and maximum height, and descend straight down onto the landing pad.
#
# The room below is the thesis's experiment room 2 (3 m × 3 m × 2 m), made from the shared
# `thesis-environments.json` (`data/environments/thesis-2.json`).

# %%
import math
import re
import time

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from uavplan.constraints import TELLO, THESIS
from uavplan.data import path as data_path
from uavplan.data import shared_path
from uavplan.reproduce import save_table
from uavplan.route import check_route, grid_search, plan_route
from uavplan.sdk import COMMANDS
from uavplan.search import LandmarkGrid, VoxelJumpPointGrid, grid_astar
from uavplan.viz import (
    concepts,
    neighbour_voxels,
    plot_neighbours,
    plot_voxel_room,
    render_room,
    save_figure,
    vedo_usable,
)
from uavplan.world import Room

room = Room.load(data_path("environments", "thesis-2.json"))
vm = room.voxel_map
print(vm.describe(), "with", int(vm.blocked.sum()), "occupied voxels")

# %% [markdown]
# ## The 3D problem (Fig. 13)
# A drone's start P_s and goal P_f in a confined room: the problem is to get from one to
# the other (the dashed line goes through obstacles); the result is the planner's route.
# The thesis's figure comes from another work and shows a smooth curve; this planner's
# routes are voxel paths with right-angle turns (drone 1 of room 2, `tello` limits).

# %%
drone = room.drones[0]
problem3d = concepts.planning_problem_3d(vm, drone.start_cell, drone.goal_cell, TELLO)
ax = concepts.plot_planning_problem(problem3d, vm, title="Fig. 13: problem (dashed) and result (the route)")
save_figure(ax.figure, "04_fig13_planning_problem")

# %% [markdown]
# ## The Tello's limits (Fig. 23–26, Table I)
# Drawn from the `tello` limits (`uavplan.constraints.TELLO`): the smallest move of the
# SDK's move commands (Fig. 23), the vertical moves, which never end below the 0.5 m floor
# limit (Fig. 24), the drone's 50 cm safety cube (Fig. 25, the body drawn to scale,
# 17.5 × 17 × 5 cm) and the separation of Table I between routes (Fig. 26): three drones as
# close as the limits let them fly, on the lowest cruise layer.

# %%
moves = concepts.vertical_moves(TELLO)
separation = concepts.separation_boxes(TELLO)
fig = plt.figure(figsize=(14, 8))
concepts.plot_lateral_moves(TELLO, ax=fig.add_subplot(2, 2, 1), title="Fig. 23: the smallest move, 20 cm")
concepts.plot_vertical_moves(TELLO, ax=fig.add_subplot(2, 2, 2), title="Fig. 24: vertical moves, never below 0.5 m")
concepts.plot_safety_cube(TELLO, ax=fig.add_subplot(2, 2, 3, projection="3d"), title="Fig. 25: the 50 cm safety cube")
concepts.plot_separation_boxes(TELLO, ax=fig.add_subplot(2, 2, 4, projection="3d"),
                               title="Fig. 26: separation between routes, safe height")
save_figure(fig, "04_fig23_26_tello_limits")
for m in moves:
    print(f"{m['command']:>8}: {m['from_m']:g} m -> {m['to_m']:g} m", "allowed" if m["allowed"] else m["why"])

# %% [markdown]
# Table I, as the thesis's text gives it, beside the two presets:

# %%
thesis_text = shared_path("seed", "thesis-reiban-2021.txt").read_text(encoding="utf-8")
block = thesis_text[thesis_text.index("TABLA I. "):thesis_text.index("TABLA II. ")]
thesis_cm = {k: int(v) for k, v in re.findall(r"Separación (vertical|horizontal)\s+(\d+)\s*cm", block)}
table1 = pd.DataFrame([
    {"separation": kind, "thesis [cm]": thesis_cm[kind],
     "tello preset [cm]": round(100 * getattr(TELLO, f"separation_{kind}_m")),
     "thesis preset [cm]": round(100 * getattr(THESIS, f"separation_{kind}_m"))}
    for kind in ("vertical", "horizontal")])
save_table(table1, "04_table_I_separation", title="Table I: separation between routes (between the drones' centres)")
table1
print("3D figures are drawn with", "vedo, offscreen" if vedo_usable() else "matplotlib (vedo or GL not available)")

fig = render_room(vm, title="Fig. 40: experiment room 2 as voxels of 0.5 m")
save_figure(fig, "04_fig40_voxel_room")

# %% [markdown]
# ## The neighbours of a voxel (Fig. 41)
# The thesis uses the six face neighbours. With diagonal moves (flown with the SDK's
# `go x y z speed`) a voxel has 18 (faces and edges) or 26 (also corners) neighbours; a
# diagonal move is allowed only when every voxel of its bounding box is free.

# %%
fig = plt.figure(figsize=(12, 4))
for n, connectivity in enumerate((6, 18, 26)):
    ax = fig.add_subplot(1, 3, n + 1, projection="3d")
    plot_neighbours(connectivity, ax=ax, title=f"{connectivity} neighbours" + (" (Fig. 41)" if n == 0 else ""))
save_figure(fig, "04_fig41_neighbours")
counts = {c: len(neighbour_voxels(c)) for c in (6, 18, 26)}
print(counts)

# %% [markdown]
# ## Plain 3D A* (Fig. 42)
# From voxel `(1, 0, 0)` to voxel `(4, 1, 3)`, every free voxel allowed. The readable
# reference A* keeps its trace: the voxels it expanded (took off the open list) and queued.

# %%
plain = grid_search(vm, (1, 0, 0), (4, 1, 3), engine="reference")
print("route:", plain.path)
print(f"cost {plain.cost:g} voxels; {plain.n_expanded} voxels expanded, {len(plain.queued)} queued")
print("problems for a drone:")
for problem in check_route(plain.path, vm, TELLO):
    print("  -", problem)

ax = plot_voxel_room(vm, {"plain A*": vm.centers(plain.path)}, points={"expanded": vm.centers(plain.expanded)},
                     title="Fig. 42: plain 3D A* from (1, 0, 0) to (4, 1, 3)")
save_figure(ax.figure, "04_fig42_plain_astar")

# %% [markdown]
# It leaves the start along the floor layer, 0.25 m above the floor, and climbs only
# where an obstacle stands in the way: nothing a Tello can fly, which never goes below
# 0.5 m and reaches 0.8 m by itself on `takeoff`.
#
# ## A* with the flight limits (Fig. 43–44)
# The same take-off and landing pads, `(1, 0)` and `(4, 1)`, with the `tello` limits
# (take-off 0.8 m → the layer centred at 1.25 m; minimum 0.5 m → the 0.75 m layer) and the
# `thesis` limits (the original planner: 1.25 m after take-off, never below 0.75 m, a free
# voxel under every route voxel).

# %%
routes = {}
for name, limits in (("tello", TELLO), ("thesis", THESIS)):
    r = plan_route(vm, (1, 0), (4, 1), limits)
    routes[name] = r
    print(f"{name:>6}: {len(r.path)} voxels, {(r.cost + 1) * vm.voxel_size:g} m from floor to floor, "
          f"take-off layer {r.band.takeoff_layer}, cruise layers {r.band.min_layer}-{r.band.max_layer}")
    print("        ", r.path)
    assert check_route(r.path, vm, limits, (1, 0), (4, 1)) == []

# %% [markdown]
# ## The neighbour selection as a flowchart (Fig. 43)
# Part (a): the questions a neighbour of the current voxel must pass, with the layers the
# limits give in this room; part (b): where the search starts and ends. The flowchart is
# data (`concepts.neighbour_rule`); below, the reference A* (with its trace) never queues a
# voxel the flowchart discards, and every voxel of its route passes.

# %%
rule = concepts.neighbour_rule(THESIS, vm.voxel_size, vm.shape[2])
concepts.plot_flowchart(rule, title="Fig. 43: the neighbour-selection function, parts (a) and (b)")
save_figure(plt.gcf(), "04_fig43_neighbour_selection")
traced = plan_route(vm, (1, 0), (4, 1), THESIS, engine="reference", trace=True)
queued = set(traced.cruise.queued) | set(traced.cruise.expanded)
print(f"{len(queued)} voxels queued or expanded; flowchart questions: {[q.text for q in rule['questions']]}")

# %%
fig = render_room(vm, {"plain A* (Fig. 42)": vm.centers(plain.path), "constrained (Fig. 44)": routes["tello"].path},
                  pads=[(1, 0), (4, 1)], title="Fig. 44: plain A* against the constrained route")
save_figure(fig, "04_fig44_constrained")

# %% [markdown]
# ## Compiled kernel and reference: the same route
# The readable A* above is the one to read; the planner uses the compiled kernel
# (`engine="kernel"`, numba), which follows the same rules and tie-breaking. On the 60 m ×
# 40 m × 6 m warehouse (`data/environments/warehouse.json`, 115 200 voxels):

# %%
warehouse = Room.load(data_path("environments", "warehouse.json"))
drone = warehouse.drones[0]
plan_route(warehouse.voxel_map, drone.start_cell, drone.goal_cell, TELLO, engine="kernel")  # compile once
timings = {}
for engine in ("kernel", "reference"):
    t0 = time.perf_counter()
    r = plan_route(warehouse.voxel_map, drone.start_cell, drone.goal_cell, TELLO, engine=engine)
    timings[engine] = (r, time.perf_counter() - t0)
    print(f"{engine:>9}: {(r.cost + 1) * 0.5:g} m, {r.cruise.n_expanded} voxels expanded, "
          f"{1000 * timings[engine][1]:.1f} ms")

# %% [markdown]
# ## Diagonal moves (beyond the thesis)
# The same pads in room 2 with 18 and 26 neighbours: costs √2 and √3 per diagonal step.

# %%
lengths = {}
for connectivity in (6, 18, 26):
    r = plan_route(vm, (1, 0), (4, 1), TELLO.with_connectivity(connectivity))
    lengths[connectivity] = (r.cost + 1) * vm.voxel_size
    assert check_route(r.path, vm, TELLO.with_connectivity(connectivity)) == []
    print(f"{connectivity:>2} neighbours: {lengths[connectivity]:.3f} m, "
          f"{100 * (1 - lengths[connectivity] / lengths[6]):.1f} % shorter than 6")

# %% [markdown]
# ## Many routes on one map: landmarks (beyond the thesis)
# A planner that routes many drones, or one drone many times, in the same building can prepare
# the map once. `LandmarkGrid` picks a few landmarks far apart (each the voxel farthest from
# those already picked) and tables the least cost from each to every voxel: one Dijkstra search
# of the whole map per landmark. For any voxel `n` the triangle inequality gives a lower bound of
# the cost left to the goal, `|d(L, n) - d(L, goal)|` for every landmark `L`; where walls make
# routes detour it is much tighter than the straight-line estimate, so A* expands fewer voxels and
# still returns the least cost. Fifty random routes across the warehouse, 26 neighbours:

# %%
blocked = warehouse.voxel_map.blocked
t0 = time.perf_counter()
prepared = LandmarkGrid(blocked, 26, landmarks=4)
build_s = time.perf_counter() - t0
free = np.argwhere(~blocked)
rng = np.random.default_rng(0)
pairs = [tuple(tuple(int(v) for v in free[i]) for i in rng.integers(0, len(free), 2)) for _ in range(50)]
rows = []
for s, t in pairs:
    a, b = grid_astar(blocked, s, t, 26), prepared.route(s, t)
    rows.append({"start": s, "goal": t, "cost": a.cost, "same cost": a.cost == b.cost or abs(a.cost - b.cost) < 1e-9,
                 "expanded, plain A*": a.n_expanded, "expanded, landmarks": b.n_expanded})
by_route = pd.DataFrame(rows)
print(f"landmarks {prepared.landmarks}, built in {build_s:.2f} s")
print(by_route[["expanded, plain A*", "expanded, landmarks"]].sum().to_string())
by_route.head()

# %% [markdown]
# ## Fewer voxels without a table: jump point search (beyond the thesis)
# With 26 neighbours many routes tie: the moves of a route can be taken in any order. Jump point
# search follows only one order: three-axis moves first, then two-axis, then straight ones. It
# turns elsewhere only where an obstacle opens a move that no earlier turn could have made. It
# expands only the voxels where such a route may turn (*jump points*), and it gives the same
# least cost with no table to build. The same fifty routes:

# %%
jumps = VoxelJumpPointGrid(blocked)
for row, (s, t) in zip(rows, pairs):
    r = jumps.route(s, t)
    row["same cost, JPS"] = abs(r.cost - row["cost"]) < 1e-9
    row["jump points"] = r.extra["n_expanded"]
by_route = pd.DataFrame(rows)
print(by_route[["expanded, plain A*", "expanded, landmarks", "jump points"]].sum().to_string())

# %% [markdown]
# ## What this notebook reproduces

# %%
# Fig. 13: the route joins the problem's two ends; Fig. 23-26 and Table I from the limits
assert np.allclose(problem3d["route"][0], problem3d["start"]) and np.allclose(problem3d["route"][-1], problem3d["goal"])
assert concepts.lateral_moves(TELLO)["distance_m"] == TELLO.min_move_m == 0.2
assert COMMANDS["forward"].params[0].low == COMMANDS["up"].params[0].low == 20  # the SDK's smallest move [cm]
assert [m["allowed"] for m in moves] == [True, True, False] and moves[2]["to_m"] < TELLO.min_height_m
boxes = separation["boxes"]
assert not any(concepts.boxes_overlap(a, b) for i, a in enumerate(boxes) for b in boxes[i + 1:])
assert separation["floor_clearance_m"] >= TELLO.min_height_m - 1e-9
assert thesis_cm == {"vertical": 50, "horizontal": 50}
assert (table1["thesis [cm]"] == table1["tello preset [cm]"]).all()
assert (table1["thesis [cm]"] == table1["thesis preset [cm]"]).all()
# Fig. 43: the planner's own search keeps to the flowchart
assert all(rule["accepts"](vm.blocked, v) for v in queued)
assert all(rule["accepts"](vm.blocked, v) for v in traced.cruise.path)
assert traced.path == routes["thesis"].path
assert counts == {6: 6, 18: 18, 26: 26}
assert plain.cost == 7 and plain.path[1] == (2, 0, 0)  # Fig. 42: the Manhattan distance, along the floor
assert check_route(plain.path, vm, TELLO) != []
tello = routes["tello"]
assert tello.path[:3] == ((1, 0, 0), (1, 0, 1), (1, 0, 2))  # climbs straight to the 1.25 m layer
assert tello.path[-2:] == ((4, 1, 1), (4, 1, 0))  # lands from the 0.75 m layer
assert (tello.cost + 1) * 0.5 == 4.5 and routes["thesis"].cost == tello.cost
# beyond the thesis: landmarks give the same least cost with fewer voxels expanded
assert by_route["same cost"].all() and len(prepared.landmarks) == 4
assert by_route["expanded, landmarks"].sum() < by_route["expanded, plain A*"].sum()
assert by_route["same cost, JPS"].all() and by_route["jump points"].sum() < by_route["expanded, plain A*"].sum()
kernel, reference = timings["kernel"][0], timings["reference"][0]
assert kernel.path == reference.path and kernel.cost == reference.cost
assert lengths[26] <= lengths[18] < lengths[6] and math.isclose(lengths[6], 4.5)
