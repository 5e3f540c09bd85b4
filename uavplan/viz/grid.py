"""Figures of grid searches: the Grassfire wave, visited and queued cells, routes.

Reibán 2021, Fig. 9-10 and 33-39. Each function takes ``ax=None`` (a new figure when
missing) and returns the axes it drew on. Cells are ``(row, column)``, row 0 at the top.
"""

from __future__ import annotations

import numpy as np

FREE = "#ffffff"
BLOCKED = "#3b3b3b"
QUEUED = "#9ecae1"
VISITED = "#fdd49e"
PATH = "#d7301f"


def _axes(ax, figsize=(5, 5)):
    import matplotlib.pyplot as plt

    if ax is None:
        _fig, ax = plt.subplots(figsize=figsize)
    return ax


def plot_grid(grid, ax=None, start=None, goal=None, one_based: bool = True, title: str | None = None):
    """Draw the blocked cells of an :class:`~uavplan.world.OccupancyGrid` (or a bool array).

    ``one_based`` labels the axes 1..n as the thesis does; indices stay 0-based in code.
    """
    from matplotlib.colors import ListedColormap

    blocked = np.asarray(getattr(grid, "blocked", grid), dtype=bool)
    ax = _axes(ax)
    rows, cols = blocked.shape
    ax.imshow(blocked, cmap=ListedColormap([FREE, BLOCKED]), vmin=0, vmax=1,
              extent=(-0.5, cols - 0.5, rows - 0.5, -0.5))
    ax.set_xticks(np.arange(cols))
    ax.set_yticks(np.arange(rows))
    off = 1 if one_based else 0
    ax.set_xticklabels(np.arange(cols) + off)
    ax.set_yticklabels(np.arange(rows) + off)
    ax.set_xticks(np.arange(cols + 1) - 0.5, minor=True)
    ax.set_yticks(np.arange(rows + 1) - 0.5, minor=True)
    ax.grid(which="minor", color="#999999", linewidth=0.6)
    ax.tick_params(which="minor", length=0)
    ax.set_xlabel("column")
    ax.set_ylabel("row")
    for cell, label, colour in ((start, "S", "#1a9850"), (goal, "G", "#2166ac")):
        if cell is not None:
            ax.add_patch(_cell_patch(cell, colour, alpha=0.35))
            ax.text(cell[1], cell[0] + 0.32, label, ha="center", va="center", fontsize=7, color=colour,
                    fontweight="bold")
    if title:
        ax.set_title(title)
    return ax


def _cell_patch(cell, colour, alpha=1.0):
    from matplotlib.patches import Rectangle

    r, c = cell
    return Rectangle((c - 0.5, r - 0.5), 1, 1, facecolor=colour, edgecolor="none", alpha=alpha, zorder=1)


def plot_path(path, ax, colour: str = PATH, arrows: bool = True):
    """Draw a route of cells as arrows from cell centre to cell centre."""
    if len(path) < 2:
        return ax
    rc = np.asarray(path, dtype=float)
    if arrows:
        for (r0, c0), (r1, c1) in zip(rc, rc[1:]):
            ax.annotate("", xy=(c1, r1), xytext=(c0, r0),
                        arrowprops={"arrowstyle": "->", "color": colour, "lw": 1.6}, zorder=4)
    else:
        ax.plot(rc[:, 1], rc[:, 0], color=colour, lw=2, zorder=4)
    return ax


def plot_wave(result, grid, ax=None, title: str = "Grassfire wave", **kw):
    """Each reached cell labelled with its wave value, and the descending route (Fig. 33-34)."""
    ax = plot_grid(grid, ax, start=result.path[0] if result.path else None,
                   goal=result.path[-1] if result.path else None, title=title, **kw)
    wave = np.asarray(result.distance)
    for (r, c), v in np.ndenumerate(wave):
        if np.isfinite(v):
            ax.text(c, r, f"{int(v)}", ha="center", va="center", fontsize=7, zorder=3)
    return plot_path(result.path, ax)


def plot_search(result, grid, ax=None, title: str | None = None, number_visited: bool = True, **kw):
    """Visited cells numbered in the order they were expanded, queued cells coloured (Fig. 35, 37)."""
    ax = plot_grid(grid, ax, start=result.path[0] if result.path else None,
                   goal=result.path[-1] if result.path else None,
                   title=title or f"{result.algorithm}: {len(result.expanded)} visited, "
                                  f"{len(result.queued)} queued", **kw)
    visited = set(result.expanded)
    for cell in result.queued:
        if cell not in visited:
            ax.add_patch(_cell_patch(cell, QUEUED))
    order: dict = {}
    for n, cell in enumerate(result.expanded, start=1):
        order.setdefault(cell, n)
    for cell, n in order.items():
        ax.add_patch(_cell_patch(cell, VISITED))
        if number_visited:
            ax.text(cell[1], cell[0], str(n), ha="center", va="center", fontsize=6.5, zorder=3)
    return plot_path(result.path, ax)


def plot_grid_route_3d(grid, path, height: float, ax=None, obstacle_height: float | None = None,
                  title: str = "route lifted to a constant height"):
    """The grid route at ``height`` [m] above the floor, obstacles extruded (Fig. 39)."""
    import matplotlib.pyplot as plt

    if ax is None:
        fig = plt.figure(figsize=(6, 5))
        ax = fig.add_subplot(projection="3d")
    top = obstacle_height if obstacle_height is not None else 1.5 * height
    s = grid.cell_size
    for r, c in zip(*np.nonzero(grid.blocked)):
        x, y = grid.cell_center((r, c))
        ax.bar3d(x - s / 2, y - s / 2, 0, s, s, top, color="#888888", alpha=0.35, shade=True)
    pts = np.array([grid.cell_center(c) for c in path])
    ax.plot(pts[:, 0], pts[:, 1], np.full(len(pts), height), color=PATH, lw=2.5, marker="o", ms=3)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.set_title(title)
    return ax


def plot_counts(counts: dict, ax=None, title: str = "cells visited"):
    """Bar chart of how many cells each search visited."""
    ax = _axes(ax, figsize=(5, 3))
    names = list(counts)
    bars = ax.bar(names, [counts[n] for n in names], color=["#74a9cf", "#fd8d3c", "#78c679"][: len(names)])
    ax.bar_label(bars)
    ax.set_ylabel("visited cells")
    ax.set_title(title)
    return ax
