"""The flight panel: connect, check, take off, land, emergency, fly the plan, watch, save (Fig. 55).

Reibán 2021, section VIII: the supervisor showed four height plots and a trajectory plot
while the drones flew, with a button that saved the odometry as CSV and XLSX.
:class:`FlightPanel` puts that, and the commands, in one widget:

* **Connect** to the UDP emulator on loopback (one emulated drone per drone of the
  setup, each on its start pad) or to real drones at the setup's addresses; a
  **preflight** check per drone follows (battery, SDK version, state arriving);
* **Take-off**, **Land**, **Hold** (every drone hovers where it is at once: the SDK's
  ``stop``, also in the middle of a move; during a flight of the plan the flight stops and
  the drones land), and an **emergency** button that is always there and always enabled:
  it stops every motor at once, even in the middle of another command;
* **Fly plan** in the thesis's command style or the compact one, in parallel or in
  lock-step;
* live telemetry: one line per drone with its height (``tof``) and battery, refreshed
  four times a second, and the live plots of :class:`uavplan.viz.live.LiveSupervisor`;
* **Save** the recorded log as CSV or XLSX.

A button that makes no sense in the current state is disabled
(:data:`uavplan.ui.flight_control.ALLOWED`). The work happens in a worker thread, so the
kernel stays free while drones fly; the same methods (:meth:`FlightPanel.connect`,
:meth:`~FlightPanel.takeoff`, ...) drive the panel from code and wait by default.
"""

from __future__ import annotations

import html
import threading
from collections.abc import Callable
from pathlib import Path
from typing import Any

from uavplan.errors import InvalidInputError
from uavplan.ui._common import WidgetMixin, button, html_widget, message_html
from uavplan.ui.flight_control import FlightControl, PanelState

READING_INTERVAL_S = 0.25
#: the panel states in which Hold is enabled: drones in the air, hovering or flying (a take-off or a
#: landing under way is not cut short by ``stop``)
_HOLD_STATES = frozenset({PanelState.AIRBORNE, PanelState.FLYING})


class FlightPanel(WidgetMixin):
    """Fly the fleet from a notebook.

    Parameters
    ----------
    plan : PlanView or PlanReport, optional
        Where the routes come from (a PlanView: its latest plan).
    setup : DroneSetup, optional
        The drones' ids and addresses (default: the plan's drones on the emulator's
        addresses 127.0.0.11 ...).
    mode : {"emulator", "hosts"}
        Connect to the emulator or to the drones at their addresses.
    time_scale : float
        The emulator's emulated seconds per wall second.
    seed : int
        Seeds the emulator.
    log_dir : path, optional
        Where the flight folders go (default: a temporary folder).
    live_plots : bool
        Show the live plots (height and trajectory, :class:`~uavplan.viz.live.LiveSupervisor`).
    emulator_options : dict, optional
        More for :func:`uavplan.tello.emulated_swarm` (``drift``, ``faults``, ``battery``).

    Attributes
    ----------
    widget : ipywidgets.VBox
    control : FlightControl
        The fleet behind the buttons.
    """

    def __init__(self, plan: Any = None, setup: Any = None, *, mode: str = "emulator", time_scale: float = 10.0,
                 seed: int = 0, log_dir: str | Path | None = None, live_plots: bool = True,
                 emulator_options: dict | None = None) -> None:
        import ipywidgets as w

        if mode not in ("emulator", "hosts"):
            raise InvalidInputError(f"mode must be 'emulator' or 'hosts', got {mode!r}")
        self.control = FlightControl(log_dir)
        self.seed = seed
        self.emulator_options = dict(emulator_options or {})
        self._plan_source, self._report = plan, None
        self.setup = setup
        self.live_plots = live_plots
        self.supervisor: Any = None
        self._worker: threading.Thread | None = None
        self._worker_error: BaseException | None = None
        self._ticker_stop = threading.Event()
        self._ticker: threading.Thread | None = None
        self._last_result: Any = None
        self._busy = False

        self.mode_input = w.Dropdown(options=[("emulator (loopback)", "emulator"),
                                              ("drones at their addresses", "hosts")],
                                     value=mode, description="connect to", layout=w.Layout(width="320px"))
        self.time_scale_input = w.BoundedFloatText(value=time_scale, min=1.0, max=200.0, step=1.0,
                                                   description="time scale", layout=w.Layout(width="170px"))
        self.buttons = {
            "connect": button("Connect", "uavplan-flight-connect", icon="plug", style="info"),
            "disconnect": button("Disconnect", "uavplan-flight-disconnect", icon="power-off"),
            "preflight": button("Preflight", "uavplan-flight-preflight", icon="check"),
            "takeoff": button("Take-off", "uavplan-flight-takeoff", icon="arrow-up", style="success"),
            "land": button("Land", "uavplan-flight-land", icon="arrow-down", style="warning"),
            "fly": button("Fly plan", "uavplan-flight-fly", icon="paper-plane", style="primary"),
            "save": button("Save log", "uavplan-flight-save", icon="save"),
        }
        self.hold_button = button("Hold", "uavplan-flight-hold", icon="pause", style="warning",
                                  tooltip="every drone hovers where it is, now")
        self.emergency_button = button("EMERGENCY", "uavplan-flight-emergency", icon="stop", style="danger",
                                       tooltip="stop every motor now", width="160px")
        self.style_input = w.ToggleButtons(options=["thesis", "compact"], value="thesis",
                                           tooltips=["one axis per command (Table III)", "go x y z where it fits"],
                                           style={"button_width": "80px"})
        self.fleet_mode_input = w.Dropdown(options=["parallel", "barrier"], value="parallel", description="drones",
                                           layout=w.Layout(width="180px"))
        self.log_path_input = w.Text(value="flight.csv", description="log file", layout=w.Layout(width="280px"))
        self.state_label = html_widget("uavplan-flight-state")
        self.message = html_widget("uavplan-flight-message")
        self.preflight_table = html_widget("uavplan-flight-preflight-table")
        self.readings = html_widget("uavplan-flight-readings")
        self.result_table = html_widget("uavplan-flight-result")
        self.live_image = w.Image(format="png", layout=w.Layout(max_width="900px"))
        self.live_image.add_class("uavplan-flight-live-plot")
        self.live_controls = w.HBox()
        self.live_box = w.VBox([self.live_image, self.live_controls])

        handlers: dict[str, Callable[[], Any]] = {
            "connect": lambda: self.connect(wait=False), "disconnect": lambda: self.disconnect(wait=False),
            "preflight": lambda: self.preflight(wait=False), "takeoff": lambda: self.takeoff(wait=False),
            "land": lambda: self.land(wait=False), "fly": lambda: self.fly(wait=False),
            "save": lambda: self.save_log(self.log_path_input.value),
        }
        for name, b in self.buttons.items():
            b.on_click(lambda _b, _h=handlers[name]: self._clicked(_h))
        self.emergency_button.on_click(lambda _b: self.emergency())
        self.hold_button.on_click(lambda _b: self.hold())
        self.control.on_change(lambda _c: self._refresh())
        if hasattr(plan, "on_plan"):
            plan.on_plan(lambda report: self._refresh())
        if hasattr(setup, "on_change"):
            setup.on_change(lambda _s: self._refresh())

        b = self.buttons
        self.widget = w.VBox([
            w.HBox([self.mode_input, self.time_scale_input, b["connect"], b["disconnect"], self.emergency_button]),
            w.HBox([self.state_label, self.message]),
            w.HBox([w.VBox([b["preflight"], w.HBox([b["takeoff"], b["land"], self.hold_button]),
                            w.HBox([b["fly"], self.style_input]), self.fleet_mode_input]),
                    w.VBox([self.preflight_table, self.result_table])]),
            self.readings,
            self.live_box,
            w.HBox([self.log_path_input, b["save"]]),
        ])
        self.widget.add_class("uavplan-flight-panel")
        self._refresh()

    # -- what is flown ------------------------------------------------------------------------------
    @property
    def report(self):
        """The plan to fly (the PlanView's latest), or None."""
        source = self._plan_source
        return getattr(source, "report", source) if source is not None else None

    def drone_hosts(self) -> dict:
        """drone id -> address to connect to, in the setup's order."""
        from uavplan.flight.fleet import emulator_hosts
        from uavplan.tello.addresses import is_loopback

        if self.setup is not None:
            hosts = self.setup.hosts()
        elif self.report is not None:
            hosts = emulator_hosts(list(self.report.results))
        else:
            raise InvalidInputError("the flight panel needs a DroneSetup or a plan to know its drones")
        if self.mode_input.value == "emulator" and not all(is_loopback(h) for h in hosts.values()):
            hosts = emulator_hosts(list(hosts))  # the emulator lives on loopback only
        return hosts

    def drone_starts(self, ids: list) -> dict:
        """drone id -> (x, y, z, yaw) of its start pad [m, degrees] (from the plan, else the setup)."""
        report = self.report
        starts: dict = {}
        if report is not None:
            for k in ids:
                r = report.results.get(k)
                if r is not None and r.ok:
                    starts[k] = (*r.waypoints_m[0], 0.0)
                elif r is not None and report.voxel_map is not None and _on_floor(report.voxel_map, r.start_cell):
                    x, y, _ = report.voxel_map.center((*r.start_cell, 0))
                    starts[k] = (x, y, report.voxel_map.origin[2], 0.0)
        if self.setup is not None:
            vm = self.setup.voxel_map
            for t in self.setup.tasks():
                if t.id in ids and t.id not in starts:
                    x, y, _ = vm.center((*t.start_cell, 0))
                    starts[t.id] = (x, y, vm.origin[2], 0.0)
        return starts

    # -- actions ---------------------------------------------------------------------------------------
    def connect(self, wait: bool = True) -> Any:
        """Connect (emulator or addresses, by the mode switch), then run the preflight check."""
        hosts = self.drone_hosts()
        starts = self.drone_starts(list(hosts))
        if self.mode_input.value == "emulator":
            action = lambda: self.control.connect_emulator(hosts, starts, time_scale=self.time_scale_input.value,
                                                           seed=self.seed, **self.emulator_options)
        else:
            action = lambda: self.control.connect_hosts(hosts, starts)

        def connect_and_watch():
            self.result_table.value = ""
            result = action()
            self._start_live()
            return result

        return self._run(connect_and_watch, wait)

    def disconnect(self, wait: bool = True) -> None:
        """Stop the live plots, land what flies, close the connection."""
        def stop_and_close():
            self._stop_live()
            self.control.disconnect()
        return self._run(stop_and_close, wait)

    def preflight(self, wait: bool = True) -> Any:
        return self._run(self.control.preflight, wait)

    def takeoff(self, wait: bool = True) -> Any:
        return self._run(self.control.takeoff, wait)

    def land(self, wait: bool = True) -> Any:
        """Land every drone; during a flight of the plan, stop it (every drone lands)."""
        if self.control.state is PanelState.FLYING:
            return self.control.land()  # only sets the stop flag: the flight's worker lands them
        return self._run(self.control.land, wait)

    def fly(self, style: str | None = None, mode: str | None = None, wait: bool = True) -> Any:
        """Fly the plan (style ``thesis`` or ``compact``; drones ``parallel`` or ``barrier``)."""
        report = self.report
        if report is None or not report.plans:
            raise InvalidInputError("there is no plan to fly: press Plan first")
        if style is not None:
            self.style_input.value = style
        if mode is not None:
            self.fleet_mode_input.value = mode
        style, mode = self.style_input.value, self.fleet_mode_input.value

        def fly_and_show():
            result = self.control.fly(report, style, mode)
            self.result_table.value = "<pre>" + html.escape(result.table()) + "</pre>"
            return result
        return self._run(fly_and_show, wait)

    def hold(self) -> dict:
        """Every drone hovers where it is now (``stop``; runs at once, in the kernel's thread, even while
        another action runs); during a flight of the plan the flight stops and the drones land."""
        return self.control.hold()

    def emergency(self) -> None:
        """Stop every motor now (runs at once, in the kernel's thread, even while another action runs)."""
        self.control.emergency()

    def save_log(self, path: str | Path, fmt: str | None = None) -> Path | None:
        """Save the recorded log as CSV or XLSX (by ``fmt`` or the file's suffix)."""
        try:
            return self.control.save_log(path, fmt)
        except (InvalidInputError, OSError) as exc:
            self.message.value = message_html(str(exc), "error")
            return None

    def wait(self, timeout: float | None = None) -> Any:
        """Wait for the action under way (if any); raises what it raised."""
        worker = self._worker
        if worker is not None:
            worker.join(timeout)
            if worker.is_alive():
                raise TimeoutError(f"the panel is still busy after {timeout} s")
        error, self._worker_error = self._worker_error, None
        if error is not None:
            raise error
        return getattr(self, "_last_result", None)

    def close(self) -> None:
        """Stop everything and disconnect (the end of a notebook)."""
        self._stop_live()
        if self._worker is not None:
            self._worker.join(60)
        self.control.close()

    # -- internals ----------------------------------------------------------------------------------
    @property
    def busy(self) -> bool:
        """An action (connect, take-off, a flight ...) is under way."""
        return self._busy

    def _run(self, action: Callable[[], Any], wait: bool) -> Any:
        if self.busy:
            raise InvalidInputError("the panel is busy with another action; wait for it (or press EMERGENCY)")
        self._worker_error = None
        self._busy = True

        def work():
            try:
                self._last_result = action()
            except BaseException as exc:  # shown in the panel; wait() raises it again
                self._worker_error = exc
                self.message.value = message_html(f"{type(exc).__name__}: {exc}", "error")
            finally:
                self._busy = False
                self._refresh()

        self._worker = threading.Thread(target=work, name="uavplan-flight-panel", daemon=True)
        self._worker.start()
        self._refresh()
        if wait:
            return self.wait()
        return None

    def _clicked(self, handler: Callable[[], Any]) -> None:
        try:
            handler()
        except InvalidInputError as exc:
            self.message.value = message_html(str(exc), "error")

    def _refresh(self) -> None:
        c = self.control
        allowed = c.allowed_actions()
        busy = self.busy
        report = self.report
        for name, b in self.buttons.items():
            ok = name in allowed
            if busy and not (name == "land" and c.state is PanelState.FLYING):
                ok = False  # one action at a time; Land may stop a flight of the plan
            if name == "fly":
                ok = ok and report is not None and bool(report.plans)
            b.disabled = not ok
            b.tooltip = c.why_not(name) or b.description
        if self.setup is not None and not self.setup.valid and c.state is PanelState.DISCONNECTED:
            self.buttons["connect"].disabled = True  # nothing runs until every drone entry is valid
            self.buttons["connect"].tooltip = "fix the drone entries first"
        self.emergency_button.disabled = False  # always there, always enabled
        self.hold_button.disabled = c.state not in _HOLD_STATES  # whenever something may fly, busy or not
        self.mode_input.disabled = self.time_scale_input.disabled = c.state is not PanelState.DISCONNECTED
        kind = "error" if c.state is PanelState.STOPPED else "ok" if c.connected else "muted"
        self.state_label.value = message_html(f"[{c.state}]", kind)
        if c.message:
            self.message.value = message_html(c.message, "error" if "fail" in c.message or "EMERG" in c.message
                                              else "info")
        self.preflight_table.value = _preflight_html(c.preflight_results)

    def _show_readings(self) -> None:
        self.readings.value = _readings_html(self.control.readings())

    def _tick(self) -> None:
        while not self._ticker_stop.wait(READING_INTERVAL_S):
            try:
                self._show_readings()
            except Exception as exc:  # a reading error must not stop the labels
                self.message.value = message_html(f"telemetry: {exc!r}", "error")

    def _start_live(self) -> None:
        self._ticker_stop.clear()
        self._show_readings()
        self._ticker = threading.Thread(target=self._tick, name="uavplan-flight-readings", daemon=True)
        self._ticker.start()
        if self.live_plots:
            self._start_supervisor()

    def _start_supervisor(self) -> None:
        from uavplan.viz.live import LiveSupervisor

        report = self.report
        references, room = {}, None
        if report is not None:
            import numpy as np

            references = {k: np.asarray(p.waypoints_m) for k, p in report.plans.items() if k in self.control.clients}
            vm = report.voxel_map
            if vm is not None:
                (x0, y0, _), (sx, sy, _) = vm.origin, vm.size_m
                room = (x0, y0, x0 + sx, y0 + sy)
        self.supervisor = LiveSupervisor(self.control.recorder, references, interval=0.5, room=room, mode="image",
                                         display=self._live_display)
        self.supervisor.start()

    def _live_display(self, obj: Any, display_id: Any = None, **_: Any) -> Any:
        """Where the supervisor shows its plot (a PNG, replaced in place) and its controls: in this panel."""
        data = getattr(obj, "data", None)
        if isinstance(data, bytes):
            self.live_image.value = data
            return _ImageHandle(self.live_image)
        self.live_controls.children = (obj,)
        return None

    def _stop_live(self) -> None:
        self._ticker_stop.set()
        if self._ticker is not None:
            self._ticker.join(5)
            self._ticker = None
        if self.supervisor is not None:
            self.supervisor.stop()
            self.supervisor = None


class _ImageHandle:
    """A display handle whose ``update(Image)`` replaces the panel's plot image."""

    def __init__(self, image_widget: Any) -> None:
        self.widget = image_widget

    def update(self, obj: Any, **_: Any) -> None:
        self.widget.value = obj.data


def _on_floor(voxel_map: Any, cell: tuple) -> bool:
    return 0 <= cell[0] < voxel_map.shape[0] and 0 <= cell[1] < voxel_map.shape[1]


def _preflight_html(results: dict) -> str:
    if not results:
        return ""
    rows = []
    for k, c in results.items():
        verdict = "ready" if c.ok else "; ".join(c.problems)
        colour = "#1b7a1b" if c.ok else "#b00020"
        cells = (k, c.host, "—" if c.battery_percent is None else f"{c.battery_percent} %",
                 "—" if c.sdk_version is None else c.sdk_version, "arriving" if c.state_fresh else "no",
                 verdict)
        rows.append(f'<tr style="color:{colour}">' + "".join(f"<td style='padding:0 6px'>{html.escape(str(x))}</td>"
                                                              for x in cells) + "</tr>")
    head = "".join(f"<th style='padding:0 6px'>{h}</th>" for h in
                   ("drone", "host", "battery", "SDK", "state", "preflight"))
    return f"<table class='uavplan-preflight'><tr>{head}</tr>{''.join(rows)}</table>"


def _readings_html(readings: dict) -> str:
    parts = []
    for k, r in readings.items():
        key = html.escape(str(k), quote=True)
        height = "—" if r.height_cm is None else str(r.height_cm)
        battery = "—" if r.battery_percent is None else f"{r.battery_percent} %"
        age = "no state" if r.height_cm is None else ("silent" if r.age_s > 1.0 else "live")
        parts.append(f"<span style='margin-right:14px'><b>drone {html.escape(str(k))}</b>: "
                     f"<span class='uavplan-height' data-drone='{key}'>{height}</span> cm, {battery}, {age}</span>")
    return "<div class='uavplan-readings'>" + "".join(parts) + "</div>"
