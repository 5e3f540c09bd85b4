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
# # 11. Explore the searches step by step (for a path-planning class)
#
# The searches of notebooks 1 to 4 give a route and a count of visited cells; here you
# watch them work. `SearchExplorer` runs several algorithms on the same map and steps
# them **together**: *Step* is one expansion of every search (the node taken off the open
# list), the slider moves to any step, ▶ plays at the chosen speed. Each panel shows
#
# * the **closed** set (orange) and the **open** set, the frontier (blue);
# * the node being expanded (red ring) and an arrow from every reached node to its
#   **parent**, the search tree;
# * the **route so far** (the tree path from the start to the current node; the route
#   found, at the end) and the counters: nodes expanded, nodes open, route cost.
#
# Click **walls** and then a cell to add or remove a wall (drag to paint; drag the S or
# the G to move them), **start** / **goal** to place them, **inspect** to see a cell's
# `g`, `h`, `f = g + h` and parent in every search. Every change re-runs all searches.
# The cells below drive the same widgets from code, so the notebook also runs headless
# and checks its own numbers.

# %%
import os
import tempfile
from pathlib import Path

import networkx as nx
import numpy as np

from uavplan.data import path
from uavplan.fleet import MapfInstance
from uavplan.search import (
    ALGORITHMS,
    differential_heuristic,
    farthest_first,
    inadmissible_nodes,
    replay,
    run_search,
)
from uavplan.ui import CBSExplorer, SearchExplorer, SweepExplorer
from uavplan.viz import figures_dir
from uavplan.world import GridGraph, OccupancyGrid, PolygonMap, VoxelMap

FAST = os.environ.get("UAVPLAN_FAST") == "1"  # under test: shorter animations, nothing else changes
OUT = figures_dir() or Path(tempfile.mkdtemp(prefix="uavplan-11-"))
OUT.mkdir(parents=True, exist_ok=True)

for name, about in ALGORITHMS.items():
    print(f"{name:<15} {about}")

# %% [markdown]
# ## The thesis's grid, every algorithm side by side
#
# The 10 × 10 room of notebook 1 (cells `(row, column)`, row 0 at the top), from the
# thesis's start (1, 1) to its goal (10, 10), 4-connected moves of cost 1.

# %%
grid = OccupancyGrid.from_json(path("grids", "thesis-grid.json"))  # the room of notebook 1
start, goal = (0, 0), (9, 9)
explorer = SearchExplorer(grid, start, goal, list(ALGORITHMS))
explorer

# %% [markdown]
# Ten presses of *Step*: every search has expanded ten nodes (Grassfire grows its wave
# from the goal; the bidirectional search from both ends). Compare the frontiers: the
# breadth-first ones grow a wide band, A* and greedy a narrow one towards the goal.

# %%
explorer.forward(10)
print(f"{'search':<15} {'expanded':>8} {'open':>5} {'route so far':>12}")
for name in explorer.algorithms:
    c = explorer.counters(name)
    print(f"{name:<15} {c['expanded']:>8} {c['open']:>5} {c['route_cost']:>12g}")

# %% [markdown]
# To the end (the last button, or the slider dragged right): each search's route and
# cost, and how many nodes it expanded to find it.

# %%
explorer.to_end()
print(f"{'search':<15} {'expanded':>8} {'route cost':>10}")
for name in explorer.algorithms:
    c = explorer.counters(name)
    print(f"{name:<15} {c['expanded']:>8} {c['route_cost']:>10g}")
explorer.save_still(OUT / "11_all_searches_end.png", dpi=70)

# %% [markdown]
# A wall clicked onto the route (cell (5, 3)): every search runs again and, shown at its
# end, takes the way round.

# %%
explorer.toggle_wall((5, 3))
print({name: explorer.counters(name)["route_cost"] for name in ("dijkstra", "astar", "bidirectional")})

# %% [markdown]
# ## An inadmissible heuristic
#
# A* returns a shortest route when `h` never overestimates the remaining cost (it is
# *admissible*). Manhattan distance is admissible on a 4-connected grid; three times the
# Manhattan distance is not. Here, from the bottom-left corner to the top-right one, A*
# with `3 × manhattan` returns a **longer** route (20 moves instead of 18), and does not
# even save work; the explorer says where the estimate exceeds the true cost. Greedy
# best-first orders the open list by `h` alone, so scaling `h` changes nothing for it.
# Change `h` in the box (back to `manhattan`, or to `manhattan*1.2`) and watch the route.

# %%
lesson = SearchExplorer(grid, (9, 0), (0, 9), ["dijkstra", "astar", "greedy"], heuristic="manhattan*3")
lesson.to_end()
lesson

# %%
print(lesson.admissibility_text)
over = inadmissible_nodes(grid.graph(4), (0, 9), "manhattan*3")
inflated = {name: lesson.counters(name) for name in lesson.algorithms}
lesson.set_heuristic("manhattan")
honest = {name: lesson.counters(name) for name in lesson.algorithms}
for name in lesson.algorithms:
    print(f"{name:<10} 3 x manhattan: cost {inflated[name]['route_cost']:g} after {inflated[name]['expanded']} "
          f"expansions;  manhattan: cost {honest[name]['route_cost']:g} after {honest[name]['expanded']}")
lesson.set_heuristic("manhattan*3")
gif = lesson.save_animation(OUT / "11_inadmissible.gif", max_frames=10 if FAST else 40, dpi=60)
print("animation:", gif)

# %% [markdown]
# ## A tighter estimate: landmarks
#
# An admissible heuristic can also be made *tighter*, and A* then expands fewer cells for the
# same shortest route. Pick a few landmarks `L` and compute, once, the exact cost from each to
# every cell. The triangle inequality gives `|d(L, n) - d(L, goal)| <= d(n, goal)` for every
# cell `n`, so the largest of these (or manhattan, where that is larger) is still admissible.
# Below, the start sits in a cup that opens away from the goal: manhattan points at the wall,
# so A* fills the cup first. The landmarks farthest from the start lie behind the goal, beyond
# the wall, where they tell most.

# %%
cup = np.zeros((21, 21), bool)
cup[3:18, 12] = True
cup[3, 4:13] = cup[17, 4:13] = True
cup_graph = GridGraph(cup, 4)
landmarks = farthest_first(cup_graph, 2, (10, 8))
estimates = {"manhattan": "manhattan", "landmarks": differential_heuristic(cup_graph, landmarks, base="manhattan")}
in_the_cup = {name: run_search(cup_graph, (10, 8), (12, 18), "astar", heuristic=h) for name, h in estimates.items()}
print("landmarks:", landmarks)
for name, r in in_the_cup.items():
    print(f"A* with {name:<9}: cost {r.cost:g} after {r.n_expanded} expansions")

# %% [markdown]
# ## A voxel room, one layer at a time
#
# A room of 8 × 6 × 4 voxels of 0.5 m with a wall across it, open only above 1.5 m: the
# searches must climb over it. The grid shows the layer of the node each search is
# expanding (untick *layer follows the search* to pin one); the 3D view beside it (k3d:
# drag to rotate, scroll to zoom) shows the room and each search's route so far.

# %%
blocked = np.zeros((8, 6, 4), bool)
blocked[4, :, :3] = True
room = VoxelMap.from_array(blocked, voxel_size=0.5)
voxels = SearchExplorer(room, (1, 2, 1), (7, 2, 1), ["bfs", "astar"], connectivity=6)
voxels.forward(25)
voxels

# %%
voxels.to_end()
for name in voxels.algorithms:
    route = voxels.view(name).route
    print(f"{name:<6} cost {voxels.counters(name)['route_cost']:g}, layers visited by the route "
          f"{sorted({v[2] for v in route})}, {voxels.counters(name)['expanded']} expansions")

# %% [markdown]
# ## A roadmap
#
# The weighted graph of notebook 2 (Fig. 11): nodes at their drawn positions, the
# Euclidean distance between them as A*'s heuristic. A click on a node in *walls* mode
# takes it out of the map.

# %%
G = nx.Graph()
G.add_weighted_edges_from([
    ("A", "B", 4), ("A", "C", 2), ("B", "C", 1), ("B", "D", 5), ("C", "D", 8),
    ("C", "E", 10), ("D", "E", 2), ("D", "F", 6), ("E", "F", 3),
])
pos = {"A": (0, 1), "B": (1, 2), "C": (1, 0), "D": (2.2, 2), "E": (2.2, 0), "F": (3.2, 1)}
roads = SearchExplorer(G, "A", "F", ["dijkstra", "astar"], pos=pos)
roads.to_end()
roads

# %% [markdown]
# ## The sweep of the vertical decomposition, and CBS
#
# The same control bar steps the vertical decomposition of notebook 3 (the sweep line, the
# trapezoids, the roadmap, then the search on it) and conflict-based search of notebook 5
# (the constraint tree node by node, the conflict it splits on).

# %%
polygon_room = PolygonMap((0, 0, 6, 4), [[(1, 1), (2.5, 1), (2, 3)], [(3.5, 0.5), (5, 1.5), (4, 3)]])
sweep = SweepExplorer(polygon_room, (0.5, 3.5), (5.5, 0.5))
sweep.to_end()
sweep

# %%
corridor = np.ones((5, 3), bool)
corridor[:, 1] = False
corridor[2, 0] = False
swap = MapfInstance(corridor, ((0, 1), (4, 1)), ((4, 1), (0, 1)), ("a", "b"))  # [x, y]: swap ends, one bay
cbs_view = CBSExplorer(swap)
cbs_view.to_end()
cbs_view

# %% [markdown]
# ## The numbers, checked
#
# What the explorer counts is what the searches did: the expansions in each trace, the
# routes' costs from a fresh search, the shortest cost where it is guaranteed.

# %%
graph = GridGraph(grid.blocked, 4)
fresh = SearchExplorer(grid, start, goal, list(ALGORITHMS))
fresh.to_end()
for name in ALGORITHMS:
    result = run_search(graph, start, goal, name)
    expansions = sum(ev.kind == "expand" for ev in result.trace)
    c = fresh.counters(name)
    assert c["expanded"] == expansions == result.n_expanded == len(replay(result)), name
    assert c["found"] and c["route_cost"] == result.cost, name
for name in ("grassfire", "bfs", "dijkstra", "astar", "bidirectional"):
    assert fresh.counters(name)["route_cost"] == 18  # the thesis's route length
assert fresh.counters("dfs")["route_cost"] > 18
assert fresh.counters("astar")["expanded"] < fresh.counters("dijkstra")["expanded"]
# after ten steps every search had expanded ten nodes (or all it ever expands)
fresh.to_start()
fresh.forward(10)
for name in ALGORITHMS:
    stopped = run_search(graph, start, goal, name, max_expansions=10)
    assert fresh.counters(name)["expanded"] == min(10, len(fresh.replays[name]))
    n_open = len(stopped.open) + len(stopped.extra.get("open_backward", ()))
    assert fresh.counters(name)["open"] == n_open, name
# the wall re-ran every search: the costs equal a fresh search around it
walled = GridGraph(explorer.world.blocked, 4)
assert explorer.world.blocked[5, 3]
for name in ALGORITHMS:
    assert explorer.counters(name)["route_cost"] == run_search(walled, start, goal, name).cost, name
# the inadmissible heuristic: named, and A* pays for it with a longer route
assert over and "NOT admissible" in lesson.admissibility_text
assert inflated["astar"]["route_cost"] > honest["astar"]["route_cost"] == honest["dijkstra"]["route_cost"] == 18
assert inflated["astar"]["route_cost"] == 20 and inflated["greedy"] == honest["greedy"]
# landmarks: the same shortest route (34 moves round the wall), fewer than half the expansions
assert in_the_cup["landmarks"].cost == in_the_cup["manhattan"].cost == 34
assert 2 * in_the_cup["landmarks"].n_expanded < in_the_cup["manhattan"].n_expanded
assert inadmissible_nodes(cup_graph, (12, 18), estimates["landmarks"]) == {}
assert gif.stat().st_size > 0
# the voxel room: the routes climb over the wall (to layer 3) and are as short as a plain BFS says
assert all(max(v[2] for v in voxels.view(n).route) == 3 for n in voxels.algorithms)
assert voxels.counters("astar")["route_cost"] == voxels.counters("bfs")["route_cost"] == 10
assert roads.counters("astar")["route_cost"] == roads.counters("dijkstra")["route_cost"] == 13
