"""Figures of recorded flights, after the thesis's (Reibán 2021, section IX and annexes).

* :func:`plot_trajectories`: executed trajectories over the reference routes (Fig. 58, 62, 66);
* :func:`plot_flight_times`: execution time per drone, with the prediction (Fig. 59, 63, 67);
* :func:`plot_rmse`: RMSE per axis per drone in centimetres (Fig. 60, 64, 68);
* :func:`plot_heights`: four heights against time (Fig. 69–71, and the live Fig. 55);
* :func:`plot_odometry_error`: the dead-reckoning error against the distance flown;
* :func:`plot_style_rmse`: RMSE of the thesis's and the compact missions side by side.

Each takes ``ax=None`` (or ``axes``) and returns what it drew on; colours follow the
drones' order (:func:`drone_colour`), the references are drawn in white on a dark
background as in the thesis.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

PALETTE = ("#e41a1c", "#377eb8", "#4daf4a", "#ff7f00", "#984ea3", "#a65628", "#f781bf", "#999999")
DARK = "#1f1f24"


def drone_colour(index: int) -> str:
    """The colour of the ``index``-th drone (0-based)."""
    return PALETTE[index % len(PALETTE)]


def _figure(ax, figsize, projection=None):
    import matplotlib.pyplot as plt

    if ax is None:
        fig = plt.figure(figsize=figsize)
        ax = fig.add_subplot(111, projection=projection)
    return ax


def _drones(frame: Any, order: Sequence[str] | None) -> list[str]:
    """The drones to draw, in ``order`` or else by id (numbers as numbers), so colours match the tables."""
    if order is not None:
        return [str(d) for d in order]
    ids = list(dict.fromkeys(frame["drone"].astype(str)))
    return sorted(ids, key=lambda d: (0, int(d), "") if d.isdigit() else (1, 0, d))


def plot_trajectories(frame: Any, references: Mapping[Any, Any] | None = None, ax=None, *, source: str = "estimate",
                      order: Sequence[str] | None = None, title: str | None = None, view: str = "3d",
                      room: Sequence[float] | None = None):
    """Executed trajectories in colour over the reference routes in white (Fig. 58, 62, 66).

    Parameters
    ----------
    frame : pandas.DataFrame
        A telemetry frame.
    references : mapping drone id -> Reference or (n, 3) path, optional
    source : {"estimate", "true"}
        The odometry estimate (what the thesis plotted) or the emulator's true pose.
    view : {"3d", "top"}
    room : (x0, y0, x1, y1), optional
        The floor to frame [m].
    """
    cols = ["x", "y", "z"] if source == "estimate" else ["x_true", "y_true", "z_true"]
    ax = _figure(ax, (7, 6), "3d" if view == "3d" else None)
    ax.set_facecolor(DARK)
    if view == "3d":
        for pane in (ax.xaxis.pane, ax.yaxis.pane, ax.zaxis.pane):
            pane.set_facecolor(DARK)
    refs = {str(k): v for k, v in (references or {}).items()}
    for n, drone in enumerate(_drones(frame, order)):
        part = frame[frame["drone"] == drone]
        xyz = part[cols].to_numpy(float)
        ref = refs.get(drone)
        if ref is not None:
            path = np.asarray(getattr(ref, "path", ref), dtype=float)
            args = (path[:, 0], path[:, 1], path[:, 2]) if view == "3d" else (path[:, 0], path[:, 1])
            ax.plot(*args, color="white", lw=1.6, ls="--", zorder=1)
        if len(xyz):
            args = (xyz[:, 0], xyz[:, 1], xyz[:, 2]) if view == "3d" else (xyz[:, 0], xyz[:, 1])
            ax.plot(*args, color=drone_colour(n), lw=1.8, label=f"drone {drone}", zorder=2)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    if view == "3d":
        ax.set_zlabel("z [m]")
    else:
        ax.set_aspect("equal")
    if room is not None:
        ax.set_xlim(room[0], room[2])
        ax.set_ylim(room[1], room[3])
    ax.legend(loc="upper left", fontsize=8)
    ax.set_title(title or f"executed ({'odometry' if source == 'estimate' else 'true pose'}) over the reference "
                 "(white)")
    return ax


def _bar_labels(ax, bars, fmt: str) -> None:
    for b in bars:
        h = b.get_height()
        if np.isfinite(h):
            ax.annotate(fmt.format(h), (b.get_x() + b.get_width() / 2, h), ha="center", va="bottom", fontsize=8,
                        xytext=(0, 2), textcoords="offset points")


def plot_flight_times(table: Any, ax=None, *, title: str | None = None):
    """Flight time per drone with its value on the bar, and the predicted time beside it (Fig. 59)."""
    ax = _figure(ax, (6, 4))
    drones = table["drone"].astype(str).tolist()
    x = np.arange(len(drones))
    bars = ax.bar(x - 0.2, table["flight_time_s"], 0.4, color=[drone_colour(i) for i in range(len(drones))],
                  label="flown")
    pred = ax.bar(x + 0.2, table["predicted_time_s"], 0.4, color="#bbbbbb", label="predicted (timing model)")
    _bar_labels(ax, bars, "{:.1f}")
    _bar_labels(ax, pred, "{:.1f}")
    ax.set_xticks(x, [f"drone {d}" for d in drones])
    ax.set_ylabel("time off the floor [s]")
    ax.legend(fontsize=8, loc="lower right")
    ax.set_title(title or "flight time per drone")
    return ax


def plot_rmse(table: Any, ax=None, *, which: str = "rmse", title: str | None = None):
    """RMSE per axis x, y, z per drone [cm], values on the bars (Fig. 60, 64, 68).

    ``which`` is the column prefix: ``"rmse"`` (odometry against the plan),
    ``"rmse_true"`` (true pose against the plan) or ``"odometry"`` (estimate against truth).
    """
    ax = _figure(ax, (7, 4))
    drones = table["drone"].astype(str).tolist()
    x = np.arange(len(drones))
    for k, (axis, colour) in enumerate(zip("xyz", ("#d95f02", "#1b9e77", "#7570b3"))):
        bars = ax.bar(x + (k - 1) * 0.27, table[f"{which}_{axis}_cm"], 0.27, color=colour, label=axis)
        _bar_labels(ax, bars, "{:.1f}")
    ax.set_xticks(x, [f"drone {d}" for d in drones])
    ax.set_ylabel("RMSE [cm]")
    ax.legend(fontsize=8)
    ax.set_title(title or "RMSE per axis")
    return ax


def plot_heights(frame: Any, axes=None, *, references: Mapping[Any, Any] | None = None,
                 order: Sequence[str] | None = None, title: str | None = None, source: str = "estimate"):
    """Height [cm] against time [s], one panel per drone (Fig. 69–71; four panels of Fig. 55).

    The reference's height is dashed when ``references`` (drone id -> Reference) are given.
    """
    import matplotlib.pyplot as plt

    drones = _drones(frame, order)
    if axes is None:
        _fig, axes = plt.subplots(len(drones), 1, figsize=(7, 1.8 * len(drones) + 0.6), sharex=True, squeeze=False)
        axes = axes[:, 0]
    refs = {str(k): v for k, v in (references or {}).items()}
    column = "z" if source == "estimate" else "z_true"
    for n, (drone, ax) in enumerate(zip(drones, axes)):
        part = frame[frame["drone"] == drone]
        t = part["t"].to_numpy(float)
        ax.plot(t, 100.0 * part[column].to_numpy(float), color=drone_colour(n), lw=1.5)
        ref = refs.get(drone)
        if ref is not None and hasattr(ref, "at") and len(t):
            grid = np.linspace(t[0], t[-1], 400)
            ax.plot(grid, 100.0 * ref.at(grid)[:, 2], color="#444444", lw=1.0, ls="--")
        ax.set_ylabel(f"drone {drone}\n[cm]")
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("t [s]")
    axes[0].set_title(title or "heights")
    return axes


def plot_odometry_error(errors: Any, ax=None, *, order: Sequence[str] | None = None, title: str | None = None):
    """Horizontal error of the odometry against the true distance flown.

    ``errors`` is the table of :func:`uavplan.telemetry.odometry.odometry_error`.
    """
    ax = _figure(ax, (6, 4))
    for n, drone in enumerate(_drones(errors, order)):
        part = errors[errors["drone"] == drone]
        ax.plot(part["distance"], 100.0 * part["horizontal"], color=drone_colour(n), lw=1.4, label=f"drone {drone}")
    ax.set_xlabel("distance flown [m]")
    ax.set_ylabel("horizontal error of the odometry [cm]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(title or "dead-reckoning error grows with distance")
    return ax


def plot_style_rmse(table: Any, ax=None, *, column: str = "rmse_true_total_cm", title: str | None = None):
    """Mean RMSE per room and drone, thesis style against compact style (bars side by side).

    ``table`` has the columns ``environment``, ``drone``, ``style`` and ``column``.
    """
    ax = _figure(ax, (9, 4))
    mean = table.groupby(["environment", "drone", "style"], sort=False)[column].mean().unstack("style")
    labels = [f"room {r}\ndrone {d}" for r, d in mean.index]
    x = np.arange(len(labels))
    for k, (style, colour) in enumerate((("thesis", "#6a51a3"), ("compact", "#fd8d3c"))):
        if style in mean:
            ax.bar(x + (k - 0.5) * 0.4, mean[style], 0.4, color=colour, label=f"{style} style")
    ax.set_xticks(x, labels, fontsize=7)
    ax.set_ylabel(column.replace("_cm", " [cm]").replace("_", " "))
    ax.legend(fontsize=8)
    ax.set_title(title or "RMSE: thesis style against compact style")
    return ax
