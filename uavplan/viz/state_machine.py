"""The per-drone state machine drawn from the executor's own transition table (Reibán 2021, Fig. 53).

:func:`state_graph` turns :data:`uavplan.flight.executor.TRANSITIONS` into a networkx
graph, and :func:`plot_state_machine` draws it: one arrow per pair of states, numbered,
with the triggers of every number listed beside the diagram. Nothing here knows the
states or the triggers: change the table, and the figure changes with it. A drone's
transitions from a flight (``DroneResult.transitions``) can be highlighted on it.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

#: where the states of the executor sit (x, y); a state not listed here is placed by networkx
LAYOUT = {
    "idle": (0.0, 3.0), "sdk_mode": (1.0, 1.5), "aborted": (0.0, 0.0), "executing": (2.8, 3.0),
    "airborne": (5.6, 3.0), "checking": (4.2, 1.9), "holding": (4.4, -0.1), "landing": (7.2, 1.5),
    "landed": (9.2, 3.0), "failed": (9.2, 0.0),
}
_FINAL = ("landed", "aborted", "failed")


def state_graph(transitions: Sequence | None = None):
    """A ``networkx.MultiDiGraph``: a node per state, an edge per transition (attribute ``trigger``)."""
    import networkx as nx

    if transitions is None:
        from uavplan.flight.executor import TRANSITIONS as transitions
    g = nx.MultiDiGraph()
    for t in transitions:
        g.add_edge(str(t.source), str(t.target), trigger=t.trigger)
    return g


def _pairs(graph) -> dict:
    pairs: dict = {}
    for u, v, data in graph.edges(data=True):
        pairs.setdefault((u, v), []).append(data["trigger"])
    return pairs


def plot_state_machine(transitions: Sequence | None = None, ax=None, highlight: Iterable | None = None,
                       title: str | None = "Fig. 53: the state machine of one drone"):
    """Draw the machine; returns the axes.

    Parameters
    ----------
    transitions : sequence of Transition, optional
        Default: the executor's table.
    highlight : iterable of (t, source, trigger, target), optional
        Transitions to draw in colour (a drone's ``DroneResult.transitions``).
    """
    import matplotlib.pyplot as plt
    import networkx as nx

    g = state_graph(transitions)
    pos = {n: LAYOUT[n] for n in g.nodes if n in LAYOUT}
    if len(pos) < g.number_of_nodes():
        pos = nx.spring_layout(g, pos=pos or None, fixed=list(pos) or None, seed=1)
    if ax is None:
        _fig, ax = plt.subplots(figsize=(13, 5.5))
    pairs = _pairs(g)
    lit = {(str(s), str(d)) for _, s, _, d in (highlight or ())}
    simple = nx.DiGraph(list(pairs))
    colours = ["#d7301f" if e in lit else "#777777" for e in simple.edges]
    widths = [2.6 if e in lit else 1.1 for e in simple.edges]
    rad = 0.12
    nx.draw_networkx_edges(simple, pos, ax=ax, edge_color=colours, width=widths, arrows=True, arrowsize=14,
                           connectionstyle=f"arc3,rad={rad}", node_size=1900)
    fill = ["#c7e9c0" if n == "landed" else "#fcbba1" if n in _FINAL else "#fdd49e" for n in g.nodes]
    nx.draw_networkx_nodes(g, pos, ax=ax, node_color=fill, edgecolors="#444444", node_size=1900,
                           linewidths=[2.5 if n in _FINAL else 1.0 for n in g.nodes])
    nx.draw_networkx_labels(g, pos, ax=ax, labels={n: n.replace("_", " ") for n in g.nodes}, font_size=9)
    legend = []
    for number, ((u, v), triggers) in enumerate(pairs.items(), start=1):
        (x1, y1), (x2, y2) = pos[u], pos[v]
        # the middle of the arc (a quadratic Bezier curve bent by `rad`); a loop gets its number above the state
        mx, my = (x1 + x2) / 2 + 0.5 * rad * (y2 - y1), (y1 + y2) / 2 - 0.5 * rad * (x2 - x1)
        if u == v:
            mx, my = x1, y1 + 0.5
        ax.text(mx, my, str(number), fontsize=8, ha="center", va="center",
                bbox={"boxstyle": "circle,pad=0.2", "fc": "white", "ec": "#999999", "lw": 0.6})
        legend.append(f"{number:>2}  {u} → {v}: " + "; ".join(triggers))
    ax.text(1.01, 0.5, "\n".join(legend), transform=ax.transAxes, fontsize=7.5, va="center", family="monospace")
    ax.set_axis_off()
    if title:
        ax.set_title(title)
    return ax
