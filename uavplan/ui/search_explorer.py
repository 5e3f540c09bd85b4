"""Watch searches think: several algorithms on one map, side by side, stepped together.

:class:`SearchExplorer` runs each chosen algorithm of :data:`uavplan.search.ALGORITHMS` (on grids and
voxel rooms also Theta* and Lazy Theta*, :data:`uavplan.search.ANY_ANGLE`) with
:func:`uavplan.search.run_search` and steps through them with :func:`uavplan.search.replay`:
one control bar (step back and forward, play and pause at a chosen speed, a slider over every
step, the first and the last step) moves every panel to the same step ``k``, the state after
``k`` expansions (a search that has finished stays on its last step). Each panel shows

* the map (walls dark), the **closed** set (orange), the **open** set (blue), the node
  expanded at this step (a red ring), an arrow from every reached node to its **parent** (the
  search tree), and the **route so far** (the tree path from the start to the current node;
  the route found, once the search has ended);
* counters that follow the step: nodes expanded, nodes on the open list, the route's cost.

Click a cell (or roadmap node) to see its ``g``, ``h``, ``f`` and parent in every search.

Editing, with the *click* buttons: **walls** (click or drag to add or remove walls; drag the S
or the G to move the start or the goal), **start** and **goal** (click to place), **inspect**
(clicks change nothing). Connectivity, heuristic, weight, start and goal can also be typed;
typed text is checked (numbers and known names only, never evaluated) and a bad entry is
reported and changes nothing. After every change all searches run again and the explorer
goes back to step 0, or to the new last step when it was showing the last one. When the
heuristic overestimates somewhere on the map (:func:`uavplan.search.inadmissible_nodes`),
the explorer says so and compares the route A* finds with the shortest one.

Maps: a 2D occupancy grid (4- or 8-connected), a roadmap (a networkx graph with node
coordinates; a "wall" takes a node out of the search), or a voxel room (6, 18 or 26 moves),
drawn one layer at a time (the layer of the node being expanded, or a pinned one) beside the
3D view of the room and the routes (:class:`~uavplan.ui.voxel_view3d.VoxelView3D`).

The map is drawn by the browser (:class:`~uavplan.ui.search_canvas.SearchCanvas`), so a click
is redrawn within about one kernel round trip. Every control is also a method, for notebooks
run headless and for tests: :meth:`~SearchExplorer.go`, :meth:`~SearchExplorer.forward`,
:meth:`~SearchExplorer.toggle_wall`, :meth:`~SearchExplorer.set_start`,
:meth:`~SearchExplorer.set_heuristic`, :meth:`~SearchExplorer.inspect`,
:meth:`~SearchExplorer.save_animation`, ...

Examples
--------
>>> ex = SearchExplorer(["....", ".##.", "...."], (0, 0), (2, 3), ["bfs", "astar"], view3d="static")
>>> ex.to_end(); ex.counters("astar")["route_cost"]
5.0
>>> ex.toggle_wall((1, 0)); ex.counters("astar")["route_cost"]  # the search ran again
5.0
>>> ex.set_heuristic("no such thing")
>>> ex.heuristic, "unknown heuristic" in ex.message.value
(None, True)
"""

from __future__ import annotations

import html
import math
from collections.abc import Hashable, Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from uavplan.errors import InvalidInputError
from uavplan.ui._common import Callbacks, WidgetMixin, button, html_widget, message_html
from uavplan.ui._explorer_worlds import GraphWorld, make_world
from uavplan.ui._stepper import StepControls, Stepping
from uavplan.ui.search_canvas import CLOSED, OPEN, SearchCanvas

Node = Hashable
INFORMED = ("greedy", "astar", "weighted_astar")
HEURISTIC_CHOICES = ("default", "manhattan", "euclidean", "octile", "chebyshev", "zero", "manhattan*2",
                     "octile*1.5", "euclidean*3")
MODES = ("walls", "start", "goal", "inspect")
MAX_TEXT = 60


@dataclass(frozen=True)
class StepView:
    """What a panel shows at one step (both trees of a bidirectional search merged).

    ``route`` is the tree path from the start to ``current`` while the search runs, and the
    route found at its last step (none when the goal is unreachable); ``route_cost`` is that
    route's cost (``g`` of ``current`` while it runs, ``inf`` without a route).
    """

    k: int
    current: Node | None
    open: frozenset
    closed: frozenset
    parent: dict
    route: list
    n_expanded: int
    n_open: int
    route_cost: float
    finished: bool
    snapshot: Any = field(repr=False, default=None)


class _Panel:
    """One algorithm's canvas, header and counters."""

    def __init__(self, algorithm: str, canvas: SearchCanvas) -> None:
        import ipywidgets as w

        self.algorithm = algorithm
        self.canvas = canvas
        self.header = html_widget("uavplan-explorer-header")
        about = html.escape(_known(None)[algorithm])
        width = max(canvas.width_px, 260)
        self.header.value = (f'<div title="{about}" style="width:{width}px;white-space:nowrap;overflow:hidden;'
                             f'text-overflow:ellipsis"><b>{html.escape(algorithm)}</b> '
                             f'<span style="color:#666;font-size:90%">{about}</span></div>')
        self.counters = html_widget("uavplan-explorer-counters")
        self.status = html_widget("uavplan-explorer-status")
        self.widget = w.VBox([self.header, canvas, self.counters, self.status],
                             layout=w.Layout(margin="0 12px 8px 0", max_width=f"{max(canvas.width_px, 260) + 10}px"))
        self.widget.add_class("uavplan-explorer-panel")
        self.widget.add_class(f"uavplan-explorer-panel-{algorithm}")
        self.layer = 0


class SearchExplorer(Stepping, WidgetMixin):
    """Step several searches through one map together, edit the map, inspect any node.

    Parameters
    ----------
    world : OccupancyGrid, list of str, bool array, VoxelMap, 3D bool array or networkx.Graph
        The map (``#`` in a list of strings is a wall).
    start, goal : node
        ``(row, column)`` on a grid, ``(i, j, k)`` in a voxel room, a node of a roadmap.
    algorithms : sequence of str
        Keys of :data:`uavplan.search.ALGORITHMS` (and, on grids and voxel rooms, of
        :data:`uavplan.search.ANY_ANGLE`), shown left to right.
    heuristic : str, optional
        For greedy, A* and weighted A*: a name of :data:`uavplan.search.HEURISTICS`, possibly
        scaled (``"manhattan*2"``); default: admissible for the map
        (:func:`uavplan.search.teaching.default_heuristic`).
    weight : float
        ``w >= 1`` of weighted A*.
    connectivity : int, optional
        4 or 8 on a grid (default 4), 6, 18 or 26 in a voxel room (default 6).
    pos : dict, optional
        Node coordinates of a roadmap whose nodes have neither coordinates nor ``"pos"``.
    max_expansions : int, optional
        Stop every search after this many expansions.
    cell_px : int, optional
        Side of a grid cell on screen [CSS pixels]; default: the grid fits in about 420 pixels
        (300 with three or more panels).
    view3d : {"auto", "k3d", "static"}
        The 3D view of a voxel room (see :class:`~uavplan.ui.voxel_view3d.VoxelView3D`).
    speed : float
        Steps per second while playing [1/s].

    Attributes
    ----------
    widget : ipywidgets.VBox
    results : dict algorithm -> SearchResult
        Of the last run (missing for a search that could not run; see :attr:`errors`).
    replays : dict algorithm -> Replay
    errors : dict algorithm -> str
    admissibility_text : str
        Whether the heuristic overestimates on this map (empty when no search uses one).
    stepper : StepControls
    """

    def __init__(self, world: Any, start: Node, goal: Node, algorithms: Sequence[str] = ("bfs", "dijkstra", "astar"),
                 *, heuristic: str | None = None, weight: float = 2.0, connectivity: int | None = None,
                 pos: dict | None = None, max_expansions: int | None = None, cell_px: int | None = None,
                 view3d: str = "auto", speed: float = 5) -> None:
        import ipywidgets as w

        self.world = make_world(world, connectivity, pos)
        self.algorithms = _check_algorithms(algorithms, self.world)
        self.start = self._endpoint(start, "start")
        self.goal = self._endpoint(goal, "goal")
        self.heuristic = _check_heuristic(heuristic)
        self.weight = _check_weight(weight)
        self.max_expansions = max_expansions
        self._cell_px = cell_px
        self.results: dict = {}
        self.replays: dict = {}
        self.errors: dict[str, str] = {}
        self.selected: Node | None = None
        self.follow_layer = True
        self.pinned_layer = int(self.start[2]) if self.world.kind == "voxel" else 0
        self.rerun_count = 0
        self.changed = Callbacks()
        self._stroke: dict | None = None
        self._admissibility = ""
        self._views: dict = {}
        self._frame_base = True

        self.algorithms_input = w.TagsInput(value=list(self.algorithms), allowed_tags=list(_known(self.world)),
                                            allow_duplicates=False, layout=w.Layout(width="420px"))
        self.algorithms_input.add_class("uavplan-explorer-algorithms")
        conn = self.world.connectivities
        self.connectivity_input = w.Dropdown(options=list(conn) or ["-"],
                                             value=self.world.connectivity if conn else "-", description="moves",
                                             disabled=not conn,
                                             layout=w.Layout(width="130px", display="" if conn else "none"),
                                             style={"description_width": "45px"})
        self.connectivity_input.add_class("uavplan-explorer-connectivity")
        self.heuristic_input = w.Combobox(value=self.heuristic or "default", options=list(HEURISTIC_CHOICES),
                                          ensure_option=False, continuous_update=False, description="h",
                                          layout=w.Layout(width="190px"), style={"description_width": "15px"})
        self.heuristic_input.add_class("uavplan-explorer-heuristic")
        self.weight_input = w.Text(value=f"{self.weight:g}", description="w", continuous_update=False,
                                   layout=w.Layout(width="90px"), style={"description_width": "15px"})
        self.weight_input.add_class("uavplan-explorer-weight")
        self.start_input = w.Text(value=self.world.label(self.start), description="start", continuous_update=False,
                                  layout=w.Layout(width="150px"), style={"description_width": "35px"})
        self.start_input.add_class("uavplan-explorer-start")
        self.goal_input = w.Text(value=self.world.label(self.goal), description="goal", continuous_update=False,
                                 layout=w.Layout(width="150px"), style={"description_width": "35px"})
        self.goal_input.add_class("uavplan-explorer-goal")
        self.mode_input = w.ToggleButtons(options=list(MODES), value="walls",
                                          tooltips=["add or remove walls (drag S or G to move them)",
                                                    "place the start", "place the goal", "only show a node's values"],
                                          style={"button_width": "62px"})
        self.mode_input.add_class("uavplan-explorer-mode")
        self.tree_input = w.Checkbox(value=True, description="tree arrows", indent=False,
                                     layout=w.Layout(width="110px"))
        self.follow_input = w.Checkbox(value=True, description="layer follows the search", indent=False,
                                       layout=w.Layout(width="190px"))
        nz = self.world.n_layers if self.world.kind == "voxel" else 1
        self.layer_input = w.IntSlider(value=self.pinned_layer, min=0, max=max(nz - 1, 0), description="layer",
                                       layout=w.Layout(width="240px"), style={"description_width": "40px"})
        self.layer_input.add_class("uavplan-explorer-layer")
        self.message = html_widget("uavplan-explorer-message")
        self.admissibility = html_widget("uavplan-explorer-admissibility")
        self.inspector = html_widget("uavplan-explorer-inspector",
                                     message_html("click a cell to see its g, h, f and parent", "muted"))
        self.export_path = w.Text(value="search.gif", description="file", layout=w.Layout(width="260px"),
                                  style={"description_width": "30px"})
        self.gif_button = button("Save animation", "uavplan-explorer-save-gif", icon="film")
        self.still_button = button("Save this step", "uavplan-explorer-save-still", icon="image")
        self.export_message = html_widget("uavplan-explorer-export-message")
        self.stepper = StepControls(1, speed=speed, css_prefix="uavplan-explorer-step")
        self.panels_box = w.HBox(layout=w.Layout(flex_flow="row wrap", align_items="flex-start"))
        self.panels: dict[str, _Panel] = {}
        self.view3d = None
        side = []
        if self.world.kind == "voxel":
            from uavplan.ui.voxel_view3d import VoxelView3D

            self.view3d = VoxelView3D(self.world.voxel_map(), backend=view3d, css_class="uavplan-explorer-3d")
            side = [self.view3d.widget]

        self.algorithms_input.observe(lambda ch: self._guard(lambda: self.set_algorithms(ch["new"])), names="value")
        self.connectivity_input.observe(lambda ch: self._guard(lambda: self.set_connectivity(ch["new"])),
                                        names="value")
        self.heuristic_input.observe(lambda ch: self.set_heuristic(ch["new"]), names="value")
        self.weight_input.observe(lambda ch: self.set_weight(ch["new"]), names="value")
        self.start_input.observe(lambda ch: self.set_start(ch["new"]), names="value")
        self.goal_input.observe(lambda ch: self.set_goal(ch["new"]), names="value")
        self.tree_input.observe(lambda ch: self._tree_toggled(), names="value")
        self.follow_input.observe(lambda ch: self._follow_toggled(ch["new"]), names="value")
        self.layer_input.observe(lambda ch: self._layer_moved(ch["new"]), names="value")
        self.gif_button.on_click(lambda _: self._export("gif"))
        self.still_button.on_click(lambda _: self._export("still"))
        self.stepper.on_step(lambda k: self._show_step())

        rows = [w.HBox([self.algorithms_input, self.connectivity_input, self.heuristic_input, self.weight_input]),
                w.HBox([self.start_input, self.goal_input, w.Label("click:"), self.mode_input, self.tree_input])]
        if self.world.kind == "voxel":
            rows.append(w.HBox([self.follow_input, self.layer_input]))
        self.widget = w.VBox([*rows, self.message, self.admissibility, self.stepper.widget,
                              w.HBox([self.panels_box, *side], layout=w.Layout(align_items="flex-start")),
                              self.inspector, w.HBox([self.export_path, self.gif_button, self.still_button]),
                              self.export_message])
        self.widget.add_class("uavplan-explorer")
        self._build_panels()
        self.rerun(reset="start")

    # -- stepping: n_steps (the longest search's, plus step 0), k, go_to, forward, back, to_end, to_start ----
    def on_change(self, listener) -> None:
        """Call ``listener(explorer)`` after every re-run of the searches."""
        self.changed.add(listener)

    # -- what is shown ----------------------------------------------------------------------------------
    def view(self, algorithm: str, k: int | None = None) -> StepView | None:
        """What ``algorithm``'s panel shows at step ``k`` (default: the step shown); None if it did not run."""
        rp = self.replays.get(algorithm)
        if rp is None:
            return None
        k = self.k if k is None else int(k)
        k = max(0, min(k, len(rp)))
        cached = self._views.get((algorithm, k))
        if cached is not None:
            return cached
        s = rp.at(k)
        finished = k == len(rp)
        result = self.results[algorithm]
        parent = dict(s.parent.items())
        open_, closed = s.open, s.closed
        if algorithm == "bidirectional":
            parent.update(s.parent_backward.items())
            open_, closed = open_ | s.open_backward, closed | s.closed_backward
        route, cost = list(s.route), float(s.route_cost)
        if finished and result.found:
            route, cost = list(result.path), float(result.cost)
        elif finished and result.reason == "unreachable":
            route, cost = [], math.inf  # no route: nothing to show at the end
        v = StepView(k=k, current=s.current, open=frozenset(open_), closed=frozenset(closed), parent=parent,
                     route=route, n_expanded=s.n_expanded, n_open=s.n_open, route_cost=cost, finished=finished,
                     snapshot=s)
        if len(self._views) > 64:
            self._views.clear()
        self._views[(algorithm, k)] = v
        return v

    def counters(self, algorithm: str) -> dict:
        """``{"expanded", "open", "route_cost", "finished", "found"}`` of a panel at the step shown."""
        v = self.view(algorithm)
        if v is None:
            return {"expanded": 0, "open": 0, "route_cost": math.inf, "finished": False, "found": False}
        return {"expanded": v.n_expanded, "open": v.n_open, "route_cost": v.route_cost, "finished": v.finished,
                "found": v.finished and self.results[algorithm].found}

    def inspect(self, node: Any) -> dict:
        """Select ``node`` and return ``algorithm -> {"state", "g", "h", "f", "parent"}`` at the step shown.

        ``state`` is ``"wall"``, ``"open"``, ``"closed"`` or ``"unreached"``; ``g`` (Grassfire: steps to
        the goal), ``h`` and ``f`` are None where the search has not reached the node; ``f`` is
        ``g + h`` (``g + w h`` for weighted A*).
        """
        node = self._node(node, "cell")
        self.selected = node
        out = {}
        for a in self.algorithms:
            out[a] = self._values(a, node)
        self._show_inspector(node, out)
        self._show_step()
        return out

    # -- editing ----------------------------------------------------------------------------------------
    def toggle_wall(self, node: Any) -> None:
        """Add a wall at ``node`` or remove the one there; the searches run again."""
        self.set_walls([node], None)

    def set_walls(self, nodes: Iterable[Any], value: bool | None = True) -> None:
        """Make ``nodes`` walls (``value=True``), free them (False) or flip each (None); one re-run.

        The start and the goal cannot become walls (an error that changes nothing).
        """
        nodes = [self._node(n, "cell") for n in nodes]
        for n in nodes:
            if value is not False and n in (self.start, self.goal):
                raise InvalidInputError(f"cell {self.world.label(n)} is the {'start' if n == self.start else 'goal'}:"
                                        " move it before putting a wall there")
        for n in nodes:
            self.world.toggle(n, value)
        self.rerun()

    def set_start(self, node: Any) -> None:
        """Move the start (a node, or text such as ``"3, 4"``); a bad one is reported and changes nothing."""
        self._set_endpoint("start", node)

    def set_goal(self, node: Any) -> None:
        """Move the goal (as :meth:`set_start`)."""
        self._set_endpoint("goal", node)

    def set_connectivity(self, connectivity: Any) -> None:
        """4 or 8 moves on a grid, 6, 18 or 26 in a voxel room."""
        if connectivity == "-" or not self.world.connectivities:
            return
        from uavplan.ui._explorer_worlds import _check_connectivity

        c = _check_connectivity(connectivity, self.world.connectivities)
        if c != self.world.connectivity:
            self.world.connectivity = c
            self.connectivity_input.value = c
            self.rerun()

    def set_heuristic(self, text: Any) -> None:
        """The heuristic by name (``"default"`` or empty: admissible for the map); a bad name is
        reported and changes nothing."""
        try:
            h = _check_heuristic(text)
        except InvalidInputError as exc:
            self._error(f"heuristic: {exc}")
            return
        if self.heuristic_input.value != (h or "default"):
            self.heuristic_input.value = h or "default"  # its observer finds the heuristic unchanged
        if h != self.heuristic:
            self.heuristic = h
            self.rerun()
        else:
            self._error("")

    def set_weight(self, text: Any) -> None:
        """Weighted A*'s ``w >= 1`` (a number, or its text); a bad one is reported and changes nothing."""
        try:
            w = _check_weight(text)
        except InvalidInputError as exc:
            self._error(f"weight: {exc}")
            return
        if self.weight_input.value != f"{w:g}":
            self.weight_input.value = f"{w:g}"
        if w != self.weight:
            self.weight = w
            self.rerun()
        else:
            self._error("")

    def set_algorithms(self, algorithms: Sequence[str]) -> None:
        """The searches shown, left to right."""
        algorithms = _check_algorithms(algorithms, self.world)
        if list(algorithms) != list(self.algorithms):
            self.algorithms = algorithms
            if list(self.algorithms_input.value) != list(algorithms):
                self.algorithms_input.value = list(algorithms)
            self._build_panels()
            self.rerun()

    def set_layer(self, layer: int | None) -> None:
        """Voxel rooms: pin the layer shown (None: follow each search's current node)."""
        if self.world.kind != "voxel":
            raise InvalidInputError("only a voxel room has layers")
        if layer is None:
            self.follow_layer = True
        else:
            nz = self.world.n_layers
            if isinstance(layer, bool) or not isinstance(layer, int | np.integer) or not 0 <= layer < nz:
                raise InvalidInputError(f"layer {layer!r} is not in 0..{self.world.n_layers - 1}")
            self.follow_layer, self.pinned_layer = False, int(layer)
        with self.follow_input.hold_trait_notifications():
            self.follow_input.value = self.follow_layer
        if layer is not None and self.layer_input.value != layer:
            self.layer_input.value = int(layer)
        self._show_step(full=True)

    # -- running ------------------------------------------------------------------------------------------
    def rerun(self, reset: str = "auto") -> None:
        """Run every search again on the map as it is and reset the steps.

        ``reset``: ``"start"`` (step 0), ``"end"`` (the last step) or ``"auto"`` (the last step
        when it was shown, else step 0).
        """
        from uavplan.search import replay, run_search

        at_end = self.stepper.value >= self.stepper.n_steps - 1 and self.rerun_count > 0
        graph = self.world.graph()
        self.results, self.replays, self.errors, self._views = {}, {}, {}, {}
        for a in self.algorithms:
            try:
                r = run_search(graph, self.start, self.goal, a, heuristic=self.heuristic if a in INFORMED else None,
                               weight=self.weight, max_expansions=self.max_expansions)
                self.results[a], self.replays[a] = r, replay(r)
            except InvalidInputError as exc:
                self.errors[a] = str(exc)
        self._check_admissibility(graph)
        self.rerun_count += 1
        n = max([len(rp) + 1 for rp in self.replays.values()] or [1])
        k = n - 1 if reset == "end" or (reset == "auto" and at_end) else 0
        self._error("")
        self._frame_base = True
        self.stepper.set_steps(n, k)  # shows the step
        if self.view3d is not None:
            self.view3d.set_room(self.world.voxel_map())
        self.changed(self)

    # -- export ---------------------------------------------------------------------------------------------
    def draw(self, axes: Any, k: int) -> None:
        """Draw step ``k`` of every panel with matplotlib on ``axes`` (one per algorithm)."""
        from uavplan.viz.search_replay import draw_snapshot

        axes = list(np.ravel(axes)) if not hasattr(axes, "set_title") else [axes]
        for ax, a in zip(axes, self.algorithms):
            v = self.view(a, k)
            if v is None:
                ax.set_title(f"{a}: {self.errors.get(a, 'did not run')}", fontsize=8)
                ax.set_axis_off()
                continue
            layer = None
            if self.world.kind == "voxel" and not self.follow_layer:
                layer = self.pinned_layer
            draw_snapshot(ax, v, self._drawing_world(), start=self.start, goal=self.goal, name=a, layer=layer,
                          tree=self.tree_input.value)

    def save_animation(self, path: str | Path, *, fps: float = 8, max_frames: int = 120, dpi: int = 80) -> Path:
        """Every step (at most ``max_frames``, evenly spread, the last included) as an animated GIF
        (or MP4, by the suffix: :func:`uavplan.viz.save_animation`)."""
        from uavplan.viz.animation import frame_indices, save_animation

        n = len(self.algorithms)
        return save_animation(self.draw, frame_indices(self.n_steps, max_frames), path, fps=fps, layout=(1, n),
                              figsize=(4.2 * n, 4.4), dpi=dpi)

    def save_still(self, path: str | Path, k: int | None = None, *, dpi: int = 100) -> Path:
        """Step ``k`` (default: the one shown) as an image (:func:`uavplan.viz.save_still`)."""
        from uavplan.viz.animation import save_still

        n = len(self.algorithms)
        k = self.k if k is None else k
        if isinstance(k, bool) or not isinstance(k, int) or not 0 <= k < self.n_steps:
            raise InvalidInputError(f"step {k!r} is not in 0..{self.n_steps - 1}")
        return save_still(self.draw, k, path, layout=(1, n), figsize=(4.2 * n, 4.4), dpi=dpi)

    # -- internals: panels and drawing ------------------------------------------------------------------------
    def _drawing_world(self):
        if isinstance(self.world, GraphWorld):
            return self.world.graph()
        return self.world.blocked

    def _build_panels(self) -> None:
        old = self.panels
        self.panels = {}
        rows, cols = self.world.canvas_shape
        for a in self.algorithms:
            if a in old:
                self.panels[a] = old[a]
                continue
            if isinstance(self.world, GraphWorld):
                size = 420 if len(self.algorithms) < 3 else 320
                canvas = SearchCanvas.for_graph(self.world.xy, self.world.edges, size_px=size)
            else:
                cp = self._cell_px or max(6, min(40, (420 if len(self.algorithms) < 3 else 300) // max(rows, cols)))
                canvas = SearchCanvas.for_grid(rows, cols, cell_px=cp)
            canvas.add_class(f"uavplan-explorer-canvas-{a}")
            canvas.on_press = lambda i, a=a: self._canvas_press(a, i)
            canvas.on_drag = lambda i, a=a: self._canvas_drag(a, i)
            canvas.on_release = self._canvas_release
            self.panels[a] = _Panel(a, canvas)
        self.panels_box.children = tuple(p.widget for p in self.panels.values())

    def _panel_layer(self, a: str, v: StepView | None) -> int:
        if self.world.kind != "voxel":
            return 0
        if not self.follow_layer:
            return self.pinned_layer
        cur = v.current if v is not None and v.current is not None else self.start
        return int(cur[2])

    def _show_step(self, full: bool = False) -> None:
        """Send every panel the state of the step shown."""
        idx = self.world.index
        for a, panel in self.panels.items():
            v = self.view(a)
            layer = self._panel_layer(a, v)
            new_layer = layer != panel.layer or full or getattr(self, "_frame_base", False)
            panel.layer = layer
            n = panel.canvas.n_nodes
            state = np.zeros(n, np.uint8)
            tree: list = []
            route: list = []
            if v is not None:
                for nodes, code in ((v.closed, CLOSED), (v.open, OPEN)):
                    for node in nodes:
                        i = idx(node, layer)
                        if i is not None:
                            state[i] = code
                if self.tree_input.value:
                    for child, par in v.parent.items():
                        if par != child:
                            i, j = idx(child, layer), idx(par, layer)
                            if i is not None and j is not None:
                                tree.append((i, j))
                route = _pieces([idx(node, layer) for node in v.route])
            sel = idx(self.selected, layer) if self.selected is not None else None
            panel.canvas.show(
                base=self.world.base(layer) if new_layer else None, state=state, route=route, tree=tree,
                current=_or(idx(v.current, layer) if v is not None and v.current is not None else None),
                start=_or(idx(self.start, layer)), goal=_or(idx(self.goal, layer)), selected=_or(sel),
                title=(f"layer {layer} ({layer * self.world.voxel_size:g}–{(layer + 1) * self.world.voxel_size:g} m)"
                       if self.world.kind == "voxel" else ""))
            panel.counters.value = _counters_html(self.counters(a))
            panel.status.value = self._status_html(a, v)
        self._frame_base = False
        if self.selected is not None:
            self._show_inspector(self.selected, {a: self._values(a, self.selected) for a in self.algorithms})
        if self.view3d is not None and (self.view3d.backend == "k3d" or self.k == self.n_steps - 1):
            self._show_3d()

    def _show_3d(self) -> None:
        routes, marks = {}, {}
        for a in self.algorithms:
            v = self.view(a)
            routes[a] = self.world.points_m(v.route) if v is not None and len(v.route) > 1 else np.zeros((0, 3))
            marks[f"{a}: current"] = (self.world.points_m([v.current]) if v is not None and v.current is not None
                                      else np.zeros((0, 3)))
        marks["start"] = self.world.points_m([self.start])
        marks["goal"] = self.world.points_m([self.goal])
        self.view3d.update(routes, marks)

    def _status_html(self, a: str, v: StepView | None) -> str:
        if a in self.errors:
            return message_html(self.errors[a], "error")
        r = self.results[a]
        if not v.finished:
            cur = "" if v.current is None else f"expanding {self.world.label(v.current)}"
            return message_html(cur or "the start is on the open list", "muted")
        if r.found:
            steps = len(r.path) - 1
            return (f'<span class="uavplan-explorer-reached" style="color:#1b7a1b">goal reached: route of '
                    f'{steps} moves, cost {r.cost:g}</span>')
        return message_html(r.message or "no route", "error")

    def _values(self, a: str, node: Node) -> dict:
        v = self.view(a)
        wall = self.world.is_wall(node)
        if v is None:
            return {"state": "wall" if wall else "unreached", "g": None, "h": None, "f": None, "parent": None}
        s = v.snapshot
        g_map, h_map, p_map = s.g, s.h, s.parent
        if a == "bidirectional" and node not in g_map and node in s.g_backward:
            g_map, h_map, p_map = s.g_backward, s.h_backward, s.parent_backward
        state = ("wall" if wall else "open" if node in v.open else "closed" if node in v.closed else "unreached")
        if node not in g_map:
            return {"state": state, "g": None, "h": None, "f": None, "parent": None}
        g, h = float(g_map[node]), float(h_map[node])
        f = g + (self.weight if a == "weighted_astar" else 1.0) * h
        return {"state": state, "g": g, "h": h, "f": f, "parent": p_map[node]}

    def _show_inspector(self, node: Node, values: dict) -> None:
        lab = self.world.label
        rows = []
        for a, d in values.items():
            def num(x):
                return "–" if x is None else f"{x:.3g}"
            parent = "–" if d["parent"] is None else ("(root)" if d["parent"] == node else lab(d["parent"]))
            rows.append(f'<tr data-algorithm="{html.escape(a)}"><td>{html.escape(a)}</td><td>{d["state"]}</td>'
                        f'<td class="g">{num(d["g"])}</td><td class="h">{num(d["h"])}</td>'
                        f'<td class="f">{num(d["f"])}</td><td class="parent">{html.escape(parent)}</td></tr>')
        self.inspector.value = (
            f'<div><b>{html.escape(lab(node))}</b> at step {self.k}'
            '<table class="uavplan-explorer-values" style="border-collapse:collapse;font-size:90%">'
            '<tr><th align="left">search</th><th>state</th><th>g</th><th>h</th><th>f</th><th>parent</th></tr>'
            + "".join(rows) + "</table></div>")

    def _check_admissibility(self, graph: Any) -> None:
        """Say when the heuristic overestimates on this map and goal, and what it costs A*."""
        from uavplan.search import exact_costs_to, inadmissible_nodes
        from uavplan.search.teaching import default_heuristic

        informed = [a for a in self.algorithms if a in INFORMED and a in self.results]
        name = self.heuristic or default_heuristic(graph)
        self.admissibility_text = ""
        if not informed:
            self._admissibility = ""
        else:
            try:
                bad = inadmissible_nodes(graph, self.goal, name)
            except InvalidInputError as exc:
                bad, self._admissibility = {}, message_html(str(exc), "error")
            if not bad:
                self.admissibility_text = (f"heuristic {name} is admissible here: it never overestimates the cost "
                                           "to the goal")
                self._admissibility = message_html(self.admissibility_text, "ok")
            else:
                node, (est, true) = max(bad.items(), key=lambda kv: kv[1][0] - kv[1][1])
                best = exact_costs_to(graph, self.goal).get(self.start, math.inf)
                parts = [f"heuristic {name} is NOT admissible here: it overestimates the cost to the goal at "
                         f"{len(bad)} nodes (at {self.world.label(node)}: h = {est:.3g} > {true:.3g})."]
                for a in informed:
                    r = self.results[a]
                    if r.found and r.cost > best * (1 + 1e-9):
                        parts.append(f"{a} finds a route of cost {r.cost:g}, longer than the shortest ({best:g}).")
                    elif r.found and a == "astar":
                        parts.append(f"astar still finds a shortest route here (cost {r.cost:g}).")
                self.admissibility_text = " ".join(parts)
                self._admissibility = ('<span class="uavplan-explorer-inadmissible" style="color:#b00020">'
                                       + html.escape(self.admissibility_text) + "</span>")
        self.admissibility.value = self._admissibility

    # -- internals: events ------------------------------------------------------------------------------------
    def _canvas_press(self, a: str, index: int) -> None:
        panel = self.panels[a]
        node = self.world.node(index, panel.layer)
        mode = self.mode_input.value
        try:
            if mode == "inspect":
                self.inspect(node)
            elif mode in ("start", "goal"):
                self.selected = node
                self._set_endpoint(mode, node)
            elif node in (self.start, self.goal):
                self._stroke = {"move": "start" if node == self.start else "goal"}
                self.selected = node
                self._show_step()
            else:
                value = not self.world.is_wall(node)
                self._stroke = {"value": value}
                self.selected = node
                self.set_walls([node], value)
        except InvalidInputError as exc:
            self._error(str(exc))

    def _canvas_drag(self, a: str, index: int) -> None:
        if self._stroke is None:
            return
        node = self.world.node(index, self.panels[a].layer)
        try:
            if "move" in self._stroke:
                if not self.world.is_wall(node) and node not in (self.start, self.goal):
                    self.selected = node
                    self._set_endpoint(self._stroke["move"], node)
            elif node not in (self.start, self.goal) and self.world.is_wall(node) != self._stroke["value"]:
                self.set_walls([node], self._stroke["value"])
        except InvalidInputError as exc:
            self._error(str(exc))

    def _canvas_release(self) -> None:
        self._stroke = None

    def _set_endpoint(self, role: str, node: Any) -> None:
        try:
            n = self._endpoint(node, role)
            other = self.goal if role == "start" else self.start
            if n == other:
                raise InvalidInputError(f"{role} {self.world.label(n)} is already the "
                                        f"{'goal' if role == 'start' else 'start'}")
        except InvalidInputError as exc:
            self._error(str(exc))
            return
        box = self.start_input if role == "start" else self.goal_input
        changed = n != getattr(self, role)
        setattr(self, role, n)
        if box.value != self.world.label(n):
            box.value = self.world.label(n)  # its observer finds the endpoint unchanged
        if changed:
            self.rerun()
        else:
            self._error("")

    def _endpoint(self, node: Any, role: str) -> Node:
        n = self._node(node, role)
        if self.world.is_wall(n):
            raise InvalidInputError(f"{role} {self.world.label(n)} is a wall")
        return n

    def _node(self, node: Any, role: str) -> Node:
        if isinstance(node, str) and len(node) > MAX_TEXT:
            raise InvalidInputError(f"{role}: {len(node)} characters is too long for a node")
        if isinstance(self.world, GraphWorld):
            return self.world.parse_node(node, role)
        if isinstance(node, tuple | list) and all(isinstance(c, int | np.integer) for c in node):
            node = tuple(int(c) for c in node)
            return self.world.parse_node(node, role)
        return self.world.parse_node(node, role)

    def _tree_toggled(self) -> None:
        for p in self.panels.values():
            p.canvas.show_tree = bool(self.tree_input.value)
        self._show_step()

    def _follow_toggled(self, value: bool) -> None:
        if value != self.follow_layer:
            self.follow_layer = bool(value)
            self._show_step(full=True)

    def _layer_moved(self, layer: int) -> None:
        if self.world.kind == "voxel":
            self.set_layer(int(layer))

    def _error(self, text: str) -> None:
        self.message.value = message_html(text, "error") if text else ""

    def _guard(self, action) -> None:
        try:
            action()
        except InvalidInputError as exc:
            self._error(str(exc))

    def _export(self, kind: str) -> None:
        path = self.export_path.value.strip()
        try:
            if kind == "gif":
                out = self.save_animation(path)
            else:
                out = self.save_still(Path(path).with_suffix(".png"))
        except (InvalidInputError, OSError) as exc:
            self.export_message.value = message_html(str(exc), "error")
        else:
            self.export_message.value = message_html(f"saved {out}", "ok")


# -- helpers ---------------------------------------------------------------------------------------------------
def _pieces(indices: list) -> list[int]:
    """Canvas indices of a route, ``-1`` where it leaves the layer shown (the line is broken there)."""
    out: list[int] = []
    for i in indices:
        if i is not None:
            out.append(int(i))
        elif out and out[-1] != -1:
            out.append(-1)
    while out and out[-1] == -1:
        out.pop()
    return out


def _or(i: int | None) -> int:
    return -1 if i is None else int(i)


def _counters_html(c: dict) -> str:
    cost = c["route_cost"]
    cost_text = f"{cost:g}" if math.isfinite(cost) else "–"
    return (f'<span class="uavplan-explorer-expanded">{c["expanded"]}</span> expanded · '
            f'<span class="uavplan-explorer-open">{c["open"]}</span> open · route cost '
            f'<span class="uavplan-explorer-cost">{cost_text}</span>')


def _known(world: Any) -> dict[str, str]:
    """The algorithms the explorer can run on ``world``: every one of :data:`uavplan.search.ALGORITHMS`,
    on occupancy grids and voxel rooms (``None``: any world) the any-angle ones of
    :data:`uavplan.search.ANY_ANGLE` (Theta*, Lazy Theta*: their line of sight needs the cells), and
    on 2D grids the jump point search of :data:`uavplan.search.JUMP_POINT` (with 8 moves; with 4 its
    panel says so)."""
    from uavplan.search import ALGORITHMS, ANY_ANGLE, JUMP_POINT

    if world is not None and world.kind == "graph":
        return dict(ALGORITHMS)
    if world is not None and world.kind == "voxel":
        return {**ALGORITHMS, **ANY_ANGLE}
    return {**ALGORITHMS, **ANY_ANGLE, **JUMP_POINT}


def _check_algorithms(algorithms: Any, world: Any) -> list[str]:
    known = _known(world)
    if isinstance(algorithms, str):
        algorithms = [algorithms]
    algorithms = list(algorithms)
    if not algorithms:
        raise InvalidInputError("choose at least one algorithm")
    for a in algorithms:
        if a not in known:
            raise InvalidInputError(f"unknown algorithm {str(a)[:40]!r}; choose from {', '.join(known)}")
    if len(set(algorithms)) != len(algorithms):
        raise InvalidInputError("each algorithm may be shown once")
    if len(algorithms) > 8:
        raise InvalidInputError("at most 8 algorithms side by side")
    return algorithms


def _check_heuristic(text: Any) -> str | None:
    """A heuristic name (or ``name*factor``) checked against the known ones; None for the default."""
    from uavplan.search.heuristics import resolve

    if text is None:
        return None
    if not isinstance(text, str):
        raise InvalidInputError(f"heuristic must be a name, got {type(text).__name__}")
    s = text.strip()
    if s in ("", "default"):
        return None
    if len(s) > 40:
        raise InvalidInputError(f"heuristic name of {len(s)} characters is too long")
    resolve(s)  # raises InvalidInputError for an unknown name or a bad factor
    name, star, factor = s.partition("*")
    if star:
        f = float(factor)
        if not math.isfinite(f) or f < 0 or f > 1000:
            raise InvalidInputError(f"heuristic {s!r}: the factor must be between 0 and 1000")
        return f"{name.strip()}*{f:g}"
    return s


def _check_weight(value: Any) -> float:
    if isinstance(value, str):
        if len(value) > 30:
            raise InvalidInputError("weight: too long for a number")
        try:
            value = float(value.strip())
        except ValueError:
            raise InvalidInputError(f"weight {value.strip()!r} is not a number") from None
    if isinstance(value, bool) or not isinstance(value, int | float | np.number):
        raise InvalidInputError(f"weight must be a number >= 1, got {value!r}")
    w = float(value)
    if not (math.isfinite(w) and 1.0 <= w <= 100.0):
        raise InvalidInputError(f"weight must be a number from 1 to 100, got {value!r}")
    return w
