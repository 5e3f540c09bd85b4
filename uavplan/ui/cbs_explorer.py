"""Watch conflict-based search: the constraint tree node by node, the conflict split, the paths in time.

:class:`CBSExplorer` records :func:`uavplan.fleet.cbs_steps` on a 2D multi-agent instance
and shows one node of the constraint tree at a time, in the order CBS takes them off its
open list: the node's constraints and cost, every agent's path (and where the agents are at
the tick of the *time* slider), the conflict chosen, and the new constraint of each of its
two children; beside it, the tree made so far. The control bar is the one every explorer
shares; a step or a tick can be typed (a bad entry is reported and changes nothing).

Examples
--------
>>> import numpy as np
>>> from uavplan.fleet.spacetime.model import GridProblem
>>> blocked = np.ones((5, 2), bool); blocked[:, 0] = False; blocked[2, 1] = False
>>> ex = CBSExplorer(GridProblem(blocked, [(0, 0), (1, 0)], [(4, 0), (3, 0)]), render=False)
>>> ex.n_steps, ex.counters["node"], ex.counters["cost"], ex.t
(10, '0', '6', 3)
>>> ex.to_end(); ex.counters["kind"], ex.counters["cost"]
('solution', '8')
>>> ex.t_input.value = "-2"           # typed: not a tick, nothing changes
>>> ex.t, "out of range" in ex.message.value
(0, True)
"""

from __future__ import annotations

import html
from typing import Any

from uavplan.errors import InvalidInputError
from uavplan.ui._common import html_widget, message_html
from uavplan.ui._step_explorer import _StepExplorer, parse_whole

#: ticks the time slider offers after the latest arrival (everyone parked)
EXTRA_TICKS = 1


class CBSExplorer(_StepExplorer):
    """Step through the constraint tree of CBS on one 2D instance.

    Parameters
    ----------
    instance : MapfInstance or GridProblem
    speed : float
        Steps per second while playing [1/s].
    render : bool
        Draw the picture at every change (False: only the labels, for scripts and tests).
    **cbs_options
        Passed to :func:`uavplan.fleet.cbs_steps` (``merge_threshold``, ``node_limit``, ...).

    Attributes
    ----------
    steps : CBSSteps
    widget : ipywidgets.VBox
    stepper : StepControls
    t_slider : ipywidgets.IntSlider
        The tick shown; moves to the conflict's tick when the step changes.
    t_input : ipywidgets.Text
        The tick, typed.
    counters_box, constraints_box, children_box : ipywidgets.HTML
    """

    css = "uavplan-cbs-explorer"
    layout = (1, 2)
    figsize = (11.0, 5.0)

    def __init__(self, instance: Any, *, speed: float = 1, render: bool = True, **cbs_options: Any) -> None:
        import ipywidgets as w

        from uavplan.fleet.cbs_steps import cbs_steps
        from uavplan.viz.cbs_steps import default_tick

        self.steps = cbs_steps(instance, **cbs_options)
        self.render = render
        self._t = default_tick(self.steps, 0)
        self.t_slider = w.IntSlider(value=self._t, min=0, max=self._t_max(0), description="time",
                                    continuous_update=True, layout=w.Layout(width="320px"),
                                    style={"description_width": "40px"})
        self.t_slider.add_class(f"{self.css}-time")
        self.t_input = w.Text(value=str(self._t), description="t", continuous_update=False,
                              layout=w.Layout(width="100px"), style={"description_width": "15px"})
        self.t_input.add_class(f"{self.css}-tick")
        self.counters_box = html_widget(f"{self.css}-counters")
        self.constraints_box = html_widget(f"{self.css}-constraints")
        self.children_box = html_widget(f"{self.css}-children")
        self._quiet = False
        self.t_slider.observe(lambda ch: self._t_moved(ch["new"]), names="value")
        self.t_input.observe(lambda ch: self._typed_tick(ch["new"]), names="value")
        side = w.VBox([self.counters_box, self.children_box, self.constraints_box],
                      layout=w.Layout(margin="0 0 0 12px", min_width="280px"))
        self._build(len(self.steps), speed, lambda image: [w.HBox([self.t_slider, self.t_input]),
                                                           w.HBox([image, side])])

    # -- what is shown ---------------------------------------------------------------------------
    @property
    def step(self) -> Any:
        """The CBSStep shown."""
        return self.steps[self.k]

    @property
    def t(self) -> int:
        """The tick shown [ticks]."""
        return self._t

    def set_t(self, t: int) -> None:
        """Show the agents at tick ``t`` (``0 ..`` the time slider's end).

        Raises
        ------
        InvalidInputError
            ``t`` is not a whole number in range (nothing changes).
        """
        t = parse_whole(t, "tick", 0, self._t_max(self.k))
        self.t_slider.value = t

    @property
    def counters(self) -> dict[str, str]:
        """The counters shown, as text (what the table says)."""
        return dict(self._counters)

    def draw(self, ax: Any, k: int, t: int | None = None) -> Any:
        """Step ``k`` on ``ax``: the paths at tick ``t`` (default: the conflict's); with two axes, the tree too."""
        from uavplan.viz.cbs_steps import draw_cbs_step, draw_cbs_tree

        if t is None and k == self.k:
            t = self._t
        axes = list(getattr(ax, "flat", [ax]))
        draw_cbs_step(axes[0], self.steps, k, t)
        if len(axes) > 1:
            draw_cbs_tree(axes[1], self.steps, k)
        return ax

    def save_animation(self, path, *, fps: float = 1.0, max_frames: int = 120, dpi: int = 70):
        """Every node (at most ``max_frames``), each at its conflict's tick, as an animated GIF."""
        from uavplan.viz.animation import frame_indices, save_animation

        def draw(ax: Any, k: int) -> Any:
            from uavplan.viz.cbs_steps import draw_cbs_step, draw_cbs_tree

            draw_cbs_step(ax.flat[0], self.steps, k)
            return draw_cbs_tree(ax.flat[1], self.steps, k)

        return save_animation(draw, frame_indices(self.n_steps, max_frames), path, fps=fps, layout=self.layout,
                              figsize=self.figsize, dpi=dpi)

    # -- internals ---------------------------------------------------------------------------------
    def _t_max(self, k: int) -> int:
        return self.steps.horizon(k) + EXTRA_TICKS

    def _show_step(self) -> None:
        from uavplan.viz.cbs_steps import default_tick

        k = self.k
        if getattr(self, "_shown_k", None) != k:  # a new node: the time slider goes to its conflict
            self._shown_k = k
            self._t = default_tick(self.steps, k)
            self._quiet = True
            try:
                self.t_slider.max = max(self._t_max(k), self._t)
                self.t_slider.value = self._t
                self.t_input.value = str(self._t)
            finally:
                self._quiet = False
        step = self.step
        node = step.node
        rows = [("node", str(node.id)), ("parent", "-" if node.parent is None else str(node.parent)),
                ("depth", str(node.depth)), ("kind", step.kind), ("cost", str(node.cost)),
                ("constraints", str(len(node.constraints))), ("conflicts", str(len(step.conflicts))),
                ("conflict", step.conflict.describe() if step.conflict is not None else "-"),
                ("nodes made", str(sum(1 for _ in _made(self.steps, k))))]
        self.counters_box.value = f"<b>{html.escape(step.describe())}</b>{self._counters_table(rows)}"
        kids = "".join(
            f'<li data-child="{c.node if c.node is not None else "none"}">{html.escape(str(c.constraint))}: '
            + (f"node {c.node}, cost {c.cost}" if c.node is not None else "no path") + "</li>"
            for c in step.children)
        self.children_box.value = f"<b>children's new constraints</b><ul>{kids}</ul>" if kids else ""
        cons = "".join(f"<li>{html.escape(str(c))}</li>" for c in node.constraints)
        self.constraints_box.value = f"<b>constraints of node {node.id}</b><ul>{cons or '<li>none</li>'}</ul>"

    def _t_moved(self, t: int) -> None:
        if self._quiet:
            return
        self._t = int(t)
        self._quiet = True
        try:
            self.t_input.value = str(self._t)
        finally:
            self._quiet = False
        self.message.value = ""
        if self.render:
            self.image.value = self.png()

    def _typed_tick(self, text: str) -> None:
        if self._quiet:
            return
        try:
            self.set_t(text)
        except InvalidInputError as exc:
            self.message.value = message_html(f"{exc}; still showing t = {self._t}", "error")


def _made(steps: Any, k: int):
    """The tree nodes made up to step ``k``."""
    seen = set()
    for st in steps.steps[: k + 1]:
        for i in (st.node.id, *(c.node for c in st.children if c.node is not None)):
            if i not in seen:
                seen.add(i)
                yield i
