"""Watch the vertical decomposition happen: the sweep line, the roadmap, the route search, step by step.

:class:`SweepExplorer` records :func:`uavplan.decompose.sweep_steps` for a polygon room and
shows one step at a time (Reibán 2021, Algorithms 1 and 2, Fig. 28-30): the sweep line
moving from vertex to vertex with the edges it meets highlighted and the trapezoids closing
behind it, then the roadmap growing (cell centres, then boundary midpoints and their links),
then the search on it (the nodes expanded, the open list, the route). The control bar is
the one every explorer shares (step back and forward, play and pause at a speed, a slider,
the first and the last step); a step can be typed into *go to* (a bad entry is reported and
changes nothing). Beside the picture: the counters of the step and the sweep status (the
edges the line crosses, bottom to top).

Examples
--------
>>> from uavplan.world.polygon_map import PolygonMap
>>> room = PolygonMap((0, 0, 4, 4), [[(1, 1), (3, 1), (2, 3)]])
>>> ex = SweepExplorer(room, (0.5, 3.5), (3.5, 0.5), render=False)
>>> ex.n_steps, ex.phase
(24, 'sweep')
>>> ex.go_to(1); ex.counters["x"], ex.counters["cells closed"]
('1', '1')
>>> ex.step_input.value = "99"          # typed: out of range, nothing changes
>>> ex.k, "out of range" in ex.message.value
(1, True)
"""

from __future__ import annotations

import html
from collections.abc import Sequence
from typing import Any

from uavplan.decompose.cells import WORKSPACE
from uavplan.ui._common import html_widget
from uavplan.ui._step_explorer import _StepExplorer


class SweepExplorer(_StepExplorer):
    """Step through the sweep, the roadmap and the route search of one polygon room.

    Parameters
    ----------
    polygon_map : PolygonMap
    start, goal : (x, y), optional
        Both or neither [map unit]; with them the roadmap's last step joins them and the
        search steps follow.
    algorithm : {"dijkstra", "astar"}
    speed : float
        Steps per second while playing [1/s].
    render : bool
        Draw the picture at every step (False: only the labels, for scripts and tests).

    Attributes
    ----------
    steps : SweepSteps
    widget : ipywidgets.VBox
    stepper : StepControls
    counters_box, status_box, phase_label : ipywidgets.HTML
    """

    css = "uavplan-sweep-explorer"
    figsize = (6.0, 6.0)

    def __init__(self, polygon_map: Any, start: Sequence[float] | None = None, goal: Sequence[float] | None = None,
                 *, algorithm: str = "dijkstra", speed: float = 2, render: bool = True) -> None:
        import ipywidgets as w

        from uavplan.decompose.sweep_steps import sweep_steps

        self.steps = sweep_steps(polygon_map, start, goal, algorithm=algorithm)
        self.render = render
        self.phase_label = html_widget(f"{self.css}-phase")
        self.counters_box = html_widget(f"{self.css}-counters")
        self.status_box = html_widget(f"{self.css}-status")
        side = w.VBox([self.phase_label, self.counters_box, self.status_box], layout=w.Layout(margin="0 0 0 12px"))
        self._build(len(self.steps), speed, lambda image: [w.HBox([image, side])])

    # -- what is shown ---------------------------------------------------------------------------
    @property
    def step(self) -> Any:
        """The step shown (a SweepEvent, RoadmapStep or SearchStep)."""
        return self.steps[self.k]

    @property
    def phase(self) -> str:
        """``"sweep"``, ``"roadmap"`` or ``"search"``."""
        return self.step.phase

    @property
    def counters(self) -> dict[str, str]:
        """The counters shown beside the picture, as text (what the table says)."""
        return dict(self._counters)

    def draw(self, ax: Any, k: int) -> Any:
        """Step ``k`` on ``ax`` (:func:`uavplan.viz.sweep_steps.draw_sweep_step`)."""
        from uavplan.viz.sweep_steps import draw_sweep_step

        return draw_sweep_step(ax, self.steps, k)

    def _show_step(self) -> None:
        s, k = self.steps, self.k
        step = s[k]
        unit = s.polygon_map.unit
        event = s.event_at(k)
        if step.phase == "sweep":
            title = f"sweep: event {event.index + 1} of {s.n_events}"
            rows = [("x", f"{event.x:g}"), ("vertices", str(len(event.vertices))),
                    ("edges met", str(len(event.crossed))), ("status size", str(len(event.status))),
                    ("cells closed", str(len(event.closed))), ("cells opened", str(len(event.opened))),
                    ("cells complete", str(len(event.cells_so_far))), ("cells open", str(len(event.open_cells)))]
        elif step.phase == "roadmap":
            n = k - s.n_events
            title = f"roadmap: step {n + 1} of {len(s.roadmap_steps)}"
            rows = [("nodes added", str(len(step.nodes_added))), ("links added", str(len(step.edges_added))),
                    ("nodes", str(step.n_nodes)), ("links", str(step.n_edges)), ("cells", str(len(s.cells.cells)))]
        else:
            n = k - s.n_events - len(s.roadmap_steps)
            title = f"search: step {n + 1} of {len(s.search_steps)}"
            rows = [("expanded", str(len(step.expanded))), ("open list", str(len(step.frontier))),
                    ("g", f"{step.g:.4g}"), ("route length", f"{step.g:.4g}" if step.route else "-")]
        self._show_phase(title, step.describe(unit))
        self.counters_box.value = self._counters_table(rows)
        crossed = event.status if step.phase == "sweep" else ()
        items = "".join(f"<li>{html.escape(self._edge_name(r))}</li>" for r in reversed(crossed))
        self.status_box.value = (f"<b>status</b> (top to bottom)<ol>{items}</ol>" if step.phase == "sweep" else "")

    def _edge_name(self, ref: Any) -> str:
        if ref.polygon == WORKSPACE:
            return "ceiling" if ref.edge == 2 else "floor"
        return f"{self.steps.polygon_map.label(ref.polygon)}, edge {ref.edge}"
