"""Figures of timed fleet plans and of the strategy comparison (beyond the thesis; notebook 10).

matplotlib is imported inside the functions. Each takes ``ax=None`` and returns the axes
it drew on.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

COLOURS = ["#d62728", "#1f77b4", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf"]


def plot_separation(schedules: dict, pairs: Sequence[tuple], separation_m: float = 0.5, ax=None,
                    dt_s: float = 0.05, title: str | None = None):
    """How far apart two drones are over time: the largest of their gaps along x, y and z [m].

    They keep the separation (Table I, 0.5 m along some axis) while the curve stays on or
    above the dashed line.

    Parameters
    ----------
    schedules : dict
        drone id -> :class:`~uavplan.fleet.spacetime.schedule.TimedRoute` (a report's ``schedules``).
    pairs : sequence of (id, id)
    separation_m : float
        The dashed line [m].
    """
    import matplotlib.pyplot as plt

    from uavplan.fleet.check import pair_gaps

    if ax is None:
        _fig, ax = plt.subplots(figsize=(7, 3.2))
    end = max(s.arrival_s for s in schedules.values())
    times = np.arange(0.0, end + dt_s, dt_s)
    for n, (a, b) in enumerate(pairs):
        apart = pair_gaps(schedules[a], schedules[b], times).max(axis=1)
        ax.plot(times, apart, color=COLOURS[n % len(COLOURS)], label=f"drones {a} and {b}")
    ax.axhline(separation_m, color="black", linestyle="--", linewidth=1, label=f"separation {separation_m:g} m")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("largest gap along x, y, z [m]")
    ax.set_ylim(bottom=0)
    ax.legend(fontsize=8)
    if title:
        ax.set_title(title)
    return ax


def plot_strategy_comparison(summary: Sequence[dict], strategies: Sequence[str] = ("sequential", "prioritized", "cbs"),
                             ax=None, title: str | None = None):
    """Share of the drones each strategy planned, per group of scenarios (bars side by side).

    ``summary`` is :func:`uavplan.fleet.compare.summarise`'s output.
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _fig, ax = plt.subplots(figsize=(max(6, 0.7 * len(summary)), 3.4))
    x = np.arange(len(summary))
    width = 0.8 / len(strategies)
    for n, k in enumerate(strategies):
        share = [100.0 * e[k]["planned"] / e[k]["drones"] for e in summary]
        ax.bar(x + (n - (len(strategies) - 1) / 2) * width, share, width, color=COLOURS[n], label=k)
    ax.set_xticks(x)
    ax.set_xticklabels(["\n".join(_label(e["group"])) for e in summary], fontsize=7)
    ax.set_ylabel("drones planned [%]")
    ax.set_ylim(0, 105)
    ax.legend(fontsize=8, loc="lower left")
    if title:
        ax.set_title(title)
    return ax


def _label(group: Any) -> list[str]:
    room, density, drones = group
    return [str(room), "" if density is None else f"d={density:g}", f"{drones} drones"]
