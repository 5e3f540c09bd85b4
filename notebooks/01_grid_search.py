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
# # 1. Grid searches: Grassfire, Dijkstra and A*
#
# Reibán (2021), section II-B and VI-A, Fig. 8–10 and 32–39; Algorithms 3, 4 and 5.
#
# The room is a fixed grid of 10 × 10 cells. The thesis numbers cells matrix-style from
# (1, 1) at the top left; in code indices start at 0, so the thesis's start (1, 1) is
# cell `(0, 0)` and its goal (10, 10) is cell `(9, 9)`. Moves are 4-connected (up,
# right, down, left), each costing one cell. The thesis's own obstacle layout is only in
# its (missing) figure; the one below is ours, built so that the numbers the thesis
# reports hold: Grassfire values the start 18, A* visits far fewer cells than Dijkstra
# and Grassfire, and all three find the same route.

# %%
import matplotlib.pyplot as plt
import numpy as np

from uavplan.search import astar, dijkstra, grassfire
from uavplan.viz import plot_counts, plot_grid, plot_grid_route_3d, plot_search, plot_wave, save_figure
from uavplan.world import OccupancyGrid

rows = [
    "....#.....",
    "###.#.....",
    "....#.....",
    "....#...#.",
    "....#...#.",
    "........#.",
    "...####.#.",
    "........#.",
    "........#.",
    "..........",
]
grid = OccupancyGrid.from_strings(rows, cell_size=0.5)  # cells of 0.5 m
start, goal = (0, 0), (9, 9)  # thesis (1, 1) and (10, 10)
graph = grid.graph(connectivity=4)

ax = plot_grid(grid, start=start, goal=goal, title="Fig. 32: the grid room")
save_figure(ax.figure, "01_fig32_grid")

# %% [markdown]
# ## Grassfire (Algorithm 3, Fig. 33–34)
# A breadth-first wave from the goal values every free cell with its step distance to
# the goal. The route leaves the start and always steps to a neighbour valued one less.

# %%
wave = grassfire(graph, start, goal)
print("start valued", wave.distance[start], "; route of", len(wave.path) - 1, "steps")
ax = plot_wave(wave, grid, title="Fig. 33–34: Grassfire wave and route")
save_figure(ax.figure, "01_fig33_grassfire")

# %% [markdown]
# ## Dijkstra (Algorithm 4, Fig. 35) and A* (Algorithm 5, Fig. 37)
# Visited cells (taken off the priority queue) are numbered in the order of their visit;
# blue cells were put on the queue but never visited. A* uses the Manhattan heuristic,
# admissible for 4-connected moves.

# %%
dij = dijkstra(graph, start, goal)
ast = astar(graph, start, goal, heuristic="manhattan")
fig, axes = plt.subplots(1, 2, figsize=(10, 5))
plot_search(dij, grid, axes[0], title=f"Fig. 35: Dijkstra, {dij.n_expanded} visited")
plot_search(ast, grid, axes[1], title=f"Fig. 37: A*, {ast.n_expanded} visited")
save_figure(fig, "01_fig35_37_dijkstra_astar")

# %% [markdown]
# ## How much each search explored

# %%
results = {"Grassfire": wave, "Dijkstra": dij, "A*": ast}
print(f"{'search':<10} {'visited':>8} {'queued':>7} {'route cost':>10}")
for name, r in results.items():
    print(f"{name:<10} {r.n_expanded:>8} {len(r.queued):>7} {r.cost:>10.0f}")
ax = plot_counts({k: v.n_expanded for k, v in results.items()})
save_figure(ax.figure, "01_visited_counts")

# %% [markdown]
# ## The route lifted to a constant height (Fig. 39)
# The grid route becomes 3D waypoints at 1 m; the turns stay 90°, and the cell spacing
# (0.5 m) is above the Tello's smallest move of 0.2 m.

# %%
height = 1.0
waypoints = np.array([(*grid.cell_center(c), height) for c in ast.path])
print(waypoints[:4], "...")
ax = plot_grid_route_3d(grid, ast.path, height, title="Fig. 39: grid route at 1 m")
save_figure(ax.figure, "01_fig39_route_3d")

# %% [markdown]
# ## The thesis's numbers, checked

# %%
assert wave.distance[start] == 18  # Grassfire values the start 18
assert wave.cost == dij.cost == ast.cost == 18
assert wave.path == dij.path == ast.path  # all three give the same route here
assert ast.n_expanded < dij.n_expanded and ast.n_expanded < wave.n_expanded  # A* visits the fewest
assert np.all(np.diff(waypoints[:, 2]) == 0)  # one flight plane
steps = np.abs(np.diff(waypoints[:, :2], axis=0)).sum(axis=1)
assert np.allclose(steps, grid.cell_size) and grid.cell_size >= 0.2  # moves respect the 20 cm minimum
