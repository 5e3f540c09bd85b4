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
# # 2. Dijkstra on a weighted graph
#
# Reibán (2021), section II-B-b, Fig. 11–12 and Algorithm 4. Dijkstra keeps, for every
# node, the cheapest known cost from the start and settles nodes in order of that cost.
# The thesis draws a small weighted graph; its exact weights are in the (missing)
# figure, so this is a graph of the same kind. networkx's own `dijkstra_path` is the
# independent check.

# %%
import matplotlib.pyplot as plt
import networkx as nx

from uavplan.search import astar, dijkstra
from uavplan.viz import plot_weighted_graph, save_figure

G = nx.Graph()
G.add_weighted_edges_from([
    ("A", "B", 4), ("A", "C", 2), ("B", "C", 1), ("B", "D", 5), ("C", "D", 8),
    ("C", "E", 10), ("D", "E", 2), ("D", "F", 6), ("E", "F", 3),
])
pos = {"A": (0, 1), "B": (1, 2), "C": (1, 0), "D": (2.2, 2), "E": (2.2, 0), "F": (3.2, 1)}

result = dijkstra(G, "A", "F")
print("route", " -> ".join(result.path), "cost", result.cost)
print("settled in order:", ", ".join(result.expanded))
print("final costs:", {n: result.distance[n] for n in sorted(result.distance)})

# %%
fig, axes = plt.subplots(1, 2, figsize=(10, 4))
plot_weighted_graph(G, pos, ax=axes[0], title="Fig. 11: weighted graph")
plot_weighted_graph(G, pos, ax=axes[1], path=result.path, labels=result.distance,
                    title=f"Fig. 12: Dijkstra route, cost {result.cost:g}")
save_figure(fig, "02_fig11_12_dijkstra_graph")

# %% [markdown]
# ## Checks against networkx

# %%
nx_path = nx.dijkstra_path(G, "A", "F")
nx_cost = nx.dijkstra_path_length(G, "A", "F")
nx_all = nx.single_source_dijkstra_path_length(G, "A")
print("networkx:", nx_path, nx_cost)

assert result.path == nx_path
assert result.cost == nx_cost == 13
assert all(result.distance[n] == nx_all[n] for n in result.expanded)  # settled costs are final
assert astar(G, "A", "F", heuristic="zero").cost == result.cost  # A* with h = 0 is Dijkstra
assert [result.distance[n] for n in result.expanded] == sorted(result.distance[n] for n in result.expanded)
