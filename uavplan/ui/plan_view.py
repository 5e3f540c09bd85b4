"""The Plan button: routes for every drone, in 3D and as a table, failures named (Fig. 47, 50).

:class:`PlanView` runs :func:`uavplan.fleet.plan_fleet` on the builder's room and the
setup's drones. The button stays disabled while an entry is invalid (the reason is shown
beside it). After planning, the routes are drawn in 3D, every drone gets a row of the
table, and every drone without a route gets a notice that names it and the reason, as the
thesis's failure dialog did; the other drones stay planned.

Examples
--------
>>> from uavplan.ui.builder import EnvironmentBuilder
>>> from uavplan.ui.drone_setup import DroneSetup
>>> builder = EnvironmentBuilder((3.0, 3.0, 2.0), 0.5, preview=False)
>>> setup = DroneSetup(builder, drones=2)
>>> view = PlanView(builder, setup, limits="thesis", preview=False)
>>> report = view.plan()
>>> [round(p.length_m, 2) for p in report], view.failure_messages
([5.0, 5.0], [])
"""

from __future__ import annotations

from typing import Any

from uavplan.errors import InvalidInputError
from uavplan.ui._common import Callbacks, WidgetMixin, button, html_widget, message_html
from uavplan.ui.report_html import failure_html, failure_text, plan_table_html


class PlanView(WidgetMixin):
    """Plan the fleet and show the result.

    Parameters
    ----------
    builder : EnvironmentBuilder or VoxelMap
        The room.
    setup : DroneSetup
        The drones.
    limits : {"tello", "thesis"} or FlightLimits
        Initial flight limits (a dropdown changes the preset).
    connectivity : {6, 18, 26}
        Initial moves of the cruise search.
    preview : bool
        Draw the routes in 3D.
    **plan_options
        Passed on to :func:`~uavplan.fleet.plan_fleet` (``order``, ``try_orders``, ...).

    Attributes
    ----------
    widget : ipywidgets.VBox
    report : PlanReport or None
        The last plan.
    """

    def __init__(self, builder: Any, setup: Any, limits: Any = "tello", connectivity: int = 6, *,
                 preview: bool = True, **plan_options: Any) -> None:
        import ipywidgets as w

        self.builder, self.setup = builder, setup
        self.plan_options = plan_options
        self.report = None
        self.planned = Callbacks()
        self._custom_limits = None if isinstance(limits, str) else limits
        presets = ["tello", "thesis"] + (["custom"] if self._custom_limits is not None else [])
        self.limits_input = w.Dropdown(options=presets, value=limits if isinstance(limits, str) else "custom",
                                       description="limits", layout=w.Layout(width="200px"))
        self.connectivity_input = w.Dropdown(options=[6, 18, 26], value=connectivity, description="moves",
                                             layout=w.Layout(width="160px"))
        self.plan_button = button("Plan", "uavplan-plan-button", icon="route", style="primary")
        self.message = html_widget("uavplan-plan-message")
        self.failures_box = w.VBox()
        self.failures_box.add_class("uavplan-plan-failures")
        self.table = html_widget("uavplan-plan-table-box")
        self.preview_box = w.VBox(layout=w.Layout(min_width="530px" if preview else "0px"))
        self._show_preview = preview
        self._figure = None
        self.plan_button.on_click(lambda _: self._clicked())
        self.widget = w.VBox([w.HBox([self.limits_input, self.connectivity_input, self.plan_button]), self.message,
                              self.failures_box, w.HBox([self.preview_box, self.table])])
        self.widget.add_class("uavplan-plan-view")
        setup.on_change(lambda _: self._entries_changed())
        self._entries_changed()

    @property
    def voxel_map(self):
        """The room to plan in (the builder's current room)."""
        return getattr(self.builder, "voxel_map", self.builder)

    @property
    def failure_messages(self) -> list[str]:
        """One line per drone without a route (empty before planning or when all are planned)."""
        return [failure_text(f) for f in self.report.failures.values()] if self.report is not None else []

    def on_plan(self, listener) -> None:
        """Call ``listener(report)`` after every plan."""
        self.planned.add(listener)

    def limits(self):
        """The chosen :class:`~uavplan.constraints.FlightLimits`."""
        from uavplan.constraints import resolve_limits

        value = self.limits_input.value
        base = self._custom_limits if value == "custom" else resolve_limits(value)
        return base.with_connectivity(int(self.connectivity_input.value))

    def plan(self):
        """Plan every drone now (what the button does); returns the PlanReport.

        Raises
        ------
        InvalidInputError
            While a drone entry is invalid (the message lists them).
        """
        from uavplan.fleet import plan_fleet

        tasks = self.setup.tasks()
        report = plan_fleet(self.voxel_map, tasks, self.limits(), **self.plan_options)
        self.report = report
        self._show(report, tasks)
        self.planned(report)
        return report

    # -- internals ----------------------------------------------------------------------------------
    def _entries_changed(self) -> None:
        valid = self.setup.valid
        self.plan_button.disabled = not valid
        if valid:
            self.plan_button.tooltip = "plan every drone"
            if self.report is None:
                self.message.value = message_html(f"{len(self.setup.rows)} drones ready: press Plan", "muted")
            else:
                self.message.value = message_html("the room or the entries changed since the last plan: "
                                                  "press Plan again", "muted")
        else:
            lines = self.setup.messages()
            self.plan_button.tooltip = "fix the drone entries first"
            self.message.value = message_html("Plan is disabled until every entry is valid: " + "; ".join(lines),
                                              "error")

    def _clicked(self) -> None:
        try:
            self.plan()
        except InvalidInputError as exc:
            self.message.value = message_html(str(exc), "error")

    def _show(self, report: Any, tasks: list) -> None:
        import ipywidgets as w

        n_ok, n = len(report.plans), len(report)
        kind = "ok" if report.all_planned else "error"
        text = (f"{n_ok} of {n} drones planned, total {report.total_length_m:.2f} m, "
                f"{report.total_time_s:.1f} s flight ({report.planning_time_s * 1000:.0f} ms to plan)")
        self.failures_box.children = tuple(w.HTML(failure_html(f)) for f in report.failures.values())
        self.table.value = plan_table_html(report)
        if self._show_preview:
            self._draw(report, tasks)
        self.message.value = message_html(text, kind)  # last: the sign that the rest is shown

    def _draw(self, report: Any, tasks: list) -> None:
        from uavplan.ui._figure import interactive_figure
        from uavplan.viz.voxels import pads_of, plot_voxel_room

        if self._figure is None:
            fig, canvas = interactive_figure(520, 440, toolbar=False)
            canvas.add_class("uavplan-plan-preview")
            self._figure, self._axes = fig, fig.add_subplot(projection="3d")
            self.preview_box.children = (canvas,)
        self._axes.cla()
        plot_voxel_room(report.voxel_map, report, ax=self._axes, pads=pads_of(tasks),
                        title=f"{len(report.plans)} of {len(report)} routes")
        self._figure.subplots_adjust(0, 0, 1, 0.95)
        self._figure.canvas.draw_idle()
