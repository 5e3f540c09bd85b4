"""Watch a sampling-based planner grow its tree in a polygon room, iteration by iteration.

:class:`SamplingExplorer` runs one of :data:`uavplan.sampling.PLANNERS` (PRM, RRT,
RRT-Connect, RRT*) seeded, on a :class:`~uavplan.world.PolygonMap`, and shows its
:class:`~uavplan.sampling.TreeReplay` one iteration at a time: the sample drawn (a cross),
the tree's links (RRT-Connect's two trees in two colours; PRM's roadmap edges), the nodes
added (green) and rewired (orange) at this iteration, and the best route so far. The last
step is the end of the run with its final route. The control bar is the one every explorer
shares (step back and forward, play and pause at a speed, a slider, the first and the last
step); a step can be typed into *go to* (a bad entry is reported and changes nothing).
Beside the picture: the counters of the step.

Examples
--------
>>> from uavplan.world import PolygonMap
>>> room = PolygonMap((0, 0, 4, 4), [[(1, 1), (3, 1), (3, 3), (1, 3)]])
>>> ex = SamplingExplorer(room, (0.5, 0.5), (3.5, 3.5), "rrt_star", seed=1, max_iterations=200, render=False)
>>> ex.n_steps, ex.result.iterations
(201, 200)
>>> ex.go_to(0); ex.counters["nodes"], ex.counters["route length"]
('1', '-')
>>> ex.step_input.value = "abc"          # typed: not a number, nothing changes
>>> ex.k, "not a whole number" in ex.message.value
(0, True)
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from uavplan.errors import InvalidInputError
from uavplan.ui._common import html_widget
from uavplan.ui._step_explorer import _StepExplorer

_SIDE_COLOURS = ("#1f77b4", "#9467bd")  # the start's tree, the goal's tree (RRT-Connect)


class SamplingExplorer(_StepExplorer):
    """Step through the growth of one sampling-based planner's tree (or roadmap) in a polygon room.

    Parameters
    ----------
    polygon_map : PolygonMap
    start, goal : (x, y)
        Free points [map unit].
    algorithm : {"prm", "rrt", "rrt_connect", "rrt_star"}
    seed : int
    max_iterations : int
        Iterations to run (the steps are 0 to ``max_iterations``, or fewer when the planner
        stops at its first route).
    speed : float
        Steps per second while playing [1/s].
    render : bool
        Draw the picture at every step (False: only the labels, for scripts and tests).
    **options
        Passed to the planner (``step``, ``goal_bias``, ``k``, ``gamma_factor``, ...).

    Attributes
    ----------
    result : SamplingResult
    replay : TreeReplay
    widget : ipywidgets.VBox
    stepper : StepControls
    counters_box, phase_label : ipywidgets.HTML

    Raises
    ------
    InvalidInputError
        A bad start or goal (named), an unknown planner, a bad budget or option.
    """

    css = "uavplan-sampling-explorer"
    figsize = (6.0, 6.0)

    def __init__(self, polygon_map: Any, start: Sequence[float], goal: Sequence[float], algorithm: str = "rrt_star",
                 *, seed: int = 0, max_iterations: int = 300, speed: float = 10, render: bool = True,
                 **options: Any) -> None:
        import ipywidgets as w

        from uavplan.sampling import plan
        from uavplan.world import PolygonMap

        if not isinstance(polygon_map, PolygonMap):
            raise InvalidInputError(f"the sampling explorer shows a PolygonMap; got {type(polygon_map).__name__}")
        if "time_limit_s" in options:
            raise InvalidInputError("the sampling explorer runs an iteration budget (max_iterations), so that a seed "
                                    "always shows the same tree")
        self.polygon_map = polygon_map
        self.result = plan(polygon_map, start, goal, algorithm, seed=seed, max_iterations=max_iterations, **options)
        self.replay = self.result.replay()
        self.start = tuple(float(c) for c in start)
        self.goal = tuple(float(c) for c in goal)
        self.render = render
        self.phase_label = html_widget(f"{self.css}-phase")
        self.counters_box = html_widget(f"{self.css}-counters")
        side = w.VBox([self.phase_label, self.counters_box], layout=w.Layout(margin="0 0 0 12px"))
        self._build(len(self.replay) + 1, speed, lambda image: [w.HBox([image, side])])

    # -- what is shown ---------------------------------------------------------------------------
    @property
    def snapshot(self) -> Any:
        """The :class:`~uavplan.sampling.TreeSnapshot` shown."""
        return self.replay.at(self.k)

    @property
    def counters(self) -> dict[str, str]:
        """The counters shown beside the picture, as text (what the table says)."""
        return dict(self._counters)

    def draw(self, ax: Any, k: int) -> Any:
        """Iteration ``k`` on ``ax``: the room, the tree, the sample, the new and rewired nodes, the route."""
        from matplotlib.collections import LineCollection

        from uavplan.viz.decomposition import plot_map

        r = self.result
        snap = self.replay.at(k)
        plot_map(self.polygon_map, ax=ax, start=self.start, goal=self.goal)
        if len(snap.edges):
            colours = [_SIDE_COLOURS[int(snap.sides[b])] for _a, b in snap.edges]
            ax.add_collection(LineCollection(snap.segments(), colors=colours, linewidths=0.6, alpha=0.7, zorder=2))
        pts = snap.points
        ax.scatter(pts[:, 0], pts[:, 1], s=4, color="k", zorder=3)
        for ids, colour, label in ((snap.added, "#2ca02c", "added"), (snap.rewired, "#ff7f0e", "rewired")):
            if ids:
                sel = pts[list(ids)]
                ax.scatter(sel[:, 0], sel[:, 1], s=30, color=colour, edgecolors="k", zorder=4, label=label)
        if snap.sample is not None:
            ax.plot(*snap.sample, "x", color="#d62728", ms=8, mew=2, zorder=5, label="sample")
        if len(snap.route):
            ax.plot(snap.route[:, 0], snap.route[:, 1], "-", color="#d62728", lw=2.2, zorder=6,
                    label=f"route {snap.route_cost:.3g} {r.unit}")
        ax.set_title(f"{r.algorithm}, seed {r.seed}: iteration {k} of {len(self.replay)}")
        ax.legend(loc="best", fontsize=7)
        return ax

    def _show_step(self) -> None:
        snap = self.replay.at(self.k)
        r = self.result
        last = self.k == len(self.replay)
        title = f"{r.algorithm}: iteration {self.k} of {len(self.replay)}" + (" (the end)" if last else "")
        if last:
            detail = (f"route found: {r.length:.4g} {r.unit}, {r.nodes} nodes, {r.planning_time_s * 1000:.3g} ms"
                      if r.found else (r.message or "no route"))
        elif snap.sample is not None:
            detail = f"sample ({', '.join(f'{c:.3g}' for c in snap.sample)}) {r.unit}"
        else:
            detail = "the roots" if r.algorithm != "prm" else "start and goal"
        rows = [("nodes", str(snap.n_nodes)), ("links", str(len(snap.edges))), ("added", str(len(snap.added))),
                ("rewired", str(len(snap.rewired))),
                ("route length", f"{snap.route_cost:.4g}" if len(snap.route) else "-")]
        self._show_phase(title, detail)
        self.counters_box.value = self._counters_table(rows)
