"""Drawing weighted graphs and routes on them (Reibán 2021, Fig. 11-12)."""

from __future__ import annotations


def plot_weighted_graph(graph, pos: dict, ax=None, path=None, labels: dict | None = None,
                        title: str | None = None, weight: str = "weight"):
    """Draw ``graph`` at positions ``pos`` with edge weights; highlight ``path`` if given.

    ``labels`` (node -> value, e.g. Dijkstra's costs) are written under the node names.
    Returns the axes.
    """
    import matplotlib.pyplot as plt
    import networkx as nx

    if ax is None:
        _fig, ax = plt.subplots(figsize=(5, 4))
    path_edges = set(zip(path, path[1:])) | set(zip(path[1:], path)) if path else set()
    colours = ["#d7301f" if (u, v) in path_edges else "#999999" for u, v in graph.edges]
    widths = [3.0 if (u, v) in path_edges else 1.2 for u, v in graph.edges]
    nx.draw_networkx_edges(graph, pos, ax=ax, edge_color=colours, width=widths)
    nx.draw_networkx_nodes(graph, pos, ax=ax, node_color="#fdd49e", edgecolors="#444444", node_size=600)
    names = {n: f"{n}\n{labels[n]:g}" if labels and n in labels else str(n) for n in graph.nodes}
    nx.draw_networkx_labels(graph, pos, labels=names, ax=ax, font_size=9)
    nx.draw_networkx_edge_labels(graph, pos, edge_labels=nx.get_edge_attributes(graph, weight), ax=ax,
                                 font_size=8)
    ax.set_axis_off()
    if title:
        ax.set_title(title)
    return ax
