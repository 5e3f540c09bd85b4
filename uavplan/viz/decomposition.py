"""Figures of the vertical decomposition planner (Reibán 2021, Fig. 27-31).

Each function takes ``ax=None`` (a new figure is made) and returns the axes it drew on;
the library's data are only read. matplotlib is imported inside the functions.

* :func:`plot_map`: the room, its obstacles, the start and the goal (Fig. 27);
* :func:`plot_cells`: the trapezoids, numbered left to right (Fig. 28);
* :func:`plot_roadmap`: centres, boundary midpoints and their links (Fig. 29);
* :func:`plot_route`: a planar route (Fig. 30);
* :func:`plot_lifted_route`: the lifted route over the extruded obstacles (Fig. 31).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

OBSTACLE = "#7f7f7f"
CELL_EDGE = "#1f77b4"
ROADMAP = "#2ca02c"
ROUTE = "#d62728"
START = "#2ca02c"
GOAL = "#d62728"


def _axes(ax, projection: str | None = None):
    if ax is not None:
        return ax
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(5.5, 5.5))
    return fig.add_subplot(projection=projection) if projection else fig.add_subplot()


def plot_map(polygon_map, ax=None, start: Sequence[float] | None = None, goal: Sequence[float] | None = None,
             names: bool = False, title: str | None = None):
    """The workspace and its obstacles, with optional start (green) and goal (red) marks (Fig. 27).

    ``names=True`` writes each obstacle's name (or index) at its vertex mean.
    """
    from matplotlib.patches import Polygon as PolygonPatch
    from matplotlib.patches import Rectangle

    ax = _axes(ax)
    xmin, ymin, xmax, ymax = polygon_map.workspace
    ax.add_patch(Rectangle((xmin, ymin), xmax - xmin, ymax - ymin, fill=False, lw=1.5, ec="k"))
    for i, vs in enumerate(polygon_map.obstacles):
        ax.add_patch(PolygonPatch(vs, closed=True, fc=OBSTACLE, ec="k", lw=0.8, alpha=0.9))
        if names:
            c = np.mean(vs, axis=0)
            text = polygon_map.names[i] if polygon_map.names and polygon_map.names[i] else str(i)
            ax.annotate(text, c, ha="center", va="center", fontsize=8, color="w")
    for point, colour, label in ((start, START, "start"), (goal, GOAL, "goal")):
        if point is not None:
            ax.plot(*point, "o", ms=8, color=colour, mec="k", label=label, zorder=5)
    pad = 0.02 * max(xmax - xmin, ymax - ymin)
    ax.set_xlim(xmin - pad, xmax + pad)
    ax.set_ylim(ymin - pad, ymax + pad)
    ax.set_aspect("equal")
    ax.set_xlabel(f"x [{polygon_map.unit}]")
    ax.set_ylabel(f"y [{polygon_map.unit}]")
    if title:
        ax.set_title(title)
    return ax


def plot_cells(cells, ax=None, numbers: bool = True, first: int = 0, fill: bool = True,
               title: str | None = None):
    """The trapezoids over the map, numbered left to right from ``first`` (Fig. 28 counts from 1)."""
    from matplotlib.collections import PolyCollection

    ax = plot_map(cells.polygon_map, ax=ax, title=title)
    polys = [c.corners for c in cells.cells]
    faces = [(*c[:3], 0.35) for c in _cell_colours(len(polys))] if fill else "none"
    ax.add_collection(PolyCollection(polys, facecolors=faces, edgecolors=CELL_EDGE, linewidths=0.8))
    if numbers and len(polys) <= 400:
        size = 8 if len(polys) <= 60 else 5
        for c in cells.cells:
            ax.annotate(str(c.index + first), c.centre, ha="center", va="center", fontsize=size)
    return ax


def plot_roadmap(graph, ax=None, cells=None, node_size: float = 12, title: str | None = None):
    """The roadmap: centres (dots), boundary midpoints (squares) and links (Fig. 29).

    ``cells`` (a CellDecomposition) draws the trapezoids underneath.
    """
    from matplotlib.collections import LineCollection

    ax = plot_cells(cells, ax=ax, numbers=False, fill=False) if cells is not None else _axes(ax)
    if title:
        ax.set_title(title)
    ax.add_collection(LineCollection([(u, v) for u, v in graph.edges], colors=ROADMAP, linewidths=1.0))
    kinds = {"centre": ("o", "k"), "boundary": ("s", ROADMAP)}
    for kind, (marker, colour) in kinds.items():
        pts = np.array([n for n, d in graph.nodes(data=True) if d.get("kind") == kind]).reshape(-1, 2)
        ax.scatter(pts[:, 0], pts[:, 1], s=node_size, marker=marker, color=colour, zorder=4,
                   label="cell centre" if kind == "centre" else "boundary midpoint")
    ax.set_aspect("equal")
    return ax


def plot_route(route: Sequence[Sequence[float]], ax=None, polygon_map=None, label: str = "route",
               color: str = ROUTE, title: str | None = None, **kwargs):
    """A planar route as a polyline with its waypoints (Fig. 30); ``polygon_map`` draws the room first."""
    ax = plot_map(polygon_map, ax=ax) if polygon_map is not None else _axes(ax)
    if title:
        ax.set_title(title)
    pts = np.asarray(route, dtype=float).reshape(-1, 2)
    ax.plot(pts[:, 0], pts[:, 1], "-o", color=color, lw=2, ms=4, label=label, zorder=6, **kwargs)
    if len(pts):
        ax.plot(*pts[0], "o", ms=8, color=START, mec="k", zorder=7)
        ax.plot(*pts[-1], "o", ms=8, color=GOAL, mec="k", zorder=7)
    return ax


def plot_lifted_route(polygon_map, waypoints, ax=None, obstacle_height: float | None = None,
                  title: str | None = None):
    """The lifted route over the obstacles extruded along z (Fig. 31); a matplotlib 3D axes.

    ``obstacle_height`` [map unit] defaults to 1.5 times the route's highest waypoint.
    """
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    ax = _axes(ax, projection="3d")
    wp = np.asarray(waypoints, dtype=float).reshape(-1, 3)
    top = obstacle_height if obstacle_height is not None else 1.5 * (wp[:, 2].max() if len(wp) else 1.0)
    faces = []
    for vs in polygon_map.obstacles:
        v = np.asarray(vs, dtype=float)
        faces.append(np.column_stack([v, np.zeros(len(v))]))
        faces.append(np.column_stack([v, np.full(len(v), top)]))
        for a, b in zip(v, np.roll(v, -1, axis=0)):
            faces.append(np.array([[*a, 0], [*b, 0], [*b, top], [*a, top]]))
    if faces:
        ax.add_collection3d(Poly3DCollection(faces, facecolors=OBSTACLE, edgecolors="k", linewidths=0.3,
                                             alpha=0.35))
    if len(wp):
        ax.plot(wp[:, 0], wp[:, 1], wp[:, 2], "-o", color=ROUTE, lw=2, ms=3, label="route")
        ax.scatter(*wp[0], color=START, s=40)
        ax.scatter(*wp[-1], color=GOAL, s=40)
    xmin, ymin, xmax, ymax = polygon_map.workspace
    ax.set_xlim(xmin, xmax)
    ax.set_ylim(ymin, ymax)
    ax.set_zlim(0, top)
    unit = polygon_map.unit
    ax.set_xlabel(f"x [{unit}]")
    ax.set_ylabel(f"y [{unit}]")
    ax.set_zlabel(f"z [{unit}]")
    if title:
        ax.set_title(title)
    return ax


def _cell_colours(n: int) -> list:
    import matplotlib

    cmap = matplotlib.colormaps["tab20"]
    return [cmap(k % 20) for k in range(n)]
