"""A manual control pad: one drone moved by hand with ``rc`` (buttons, keys, a gamepad).

The SDK's ``rc a b c d`` sets the four sticks of one drone, each -100..100: ``a``
left/right, ``b`` forward/back, ``c`` up/down, ``d`` yaw; the drone keeps that motion
until the next ``rc`` (and the command is never answered). The pad offers:

* arrow **buttons**: each click moves for ``pulse_s`` (drone) seconds, then stops;
* **keys**, on a small canvas that takes the keyboard once clicked: the arrows move,
  ``w``/``s`` climb and descend, ``a``/``d`` turn, space stops; a key moves while it
  is held and stops when it is released;
* a **gamepad** through ``ipywidgets.Controller`` when the browser sees one: the left
  stick moves, the right stick turns and climbs (a dead zone keeps a resting stick still).

Only an airborne drone takes ``rc``: the pad is disabled otherwise (take off from the
flight panel first).

Examples
--------
>>> rc_for("forward", 40), rc_for("yaw_left", 40), rc_for("stop", 40)
((0, 40, 0, 0), (0, 0, 0, -40), (0, 0, 0, 0))
>>> gamepad_rc([0.5, -1.0, 0.05, 0.0], speed=60)  # half right, full forward; the yaw stick rests
(30, 60, 0, 0)
"""

from __future__ import annotations

import threading
from collections.abc import Sequence
from typing import Any

from uavplan.errors import InvalidInputError
from uavplan.ui._common import WidgetMixin, button, html_widget, message_html
from uavplan.ui.flight_control import PanelState

#: command -> (axis, sign): axis 0 = a (left/right), 1 = b (forward/back), 2 = c (up/down), 3 = d (yaw)
MOVES = {
    "forward": (1, 1), "back": (1, -1), "left": (0, -1), "right": (0, 1),
    "up": (2, 1), "down": (2, -1), "yaw_left": (3, -1), "yaw_right": (3, 1),
}
#: key name (as matplotlib reports it) -> command
KEYS = {"up": "forward", "down": "back", "left": "left", "right": "right", "w": "up", "s": "down",
        "a": "yaw_left", "d": "yaw_right", " ": "stop"}
DEAD_ZONE = 0.1


def rc_for(command: str, speed: int) -> tuple[int, int, int, int]:
    """The ``rc`` sticks for one pad command at ``speed`` (10-100)."""
    sticks = [0, 0, 0, 0]
    if command != "stop":
        if command not in MOVES:
            raise InvalidInputError(f"unknown pad command {command!r}; one of {sorted(MOVES)} or 'stop'")
        axis, sign = MOVES[command]
        sticks[axis] = sign * int(speed)
    return tuple(sticks)


def gamepad_rc(axes: Sequence[float], speed: int, dead_zone: float = DEAD_ZONE) -> tuple[int, int, int, int]:
    """``rc`` sticks from a standard gamepad's axes (left x, left y, right x, right y; y is +1 down).

    Left stick: left/right and forward/back; right stick: yaw and up/down.
    """
    values = [float(v) for v in list(axes)[:4]] + [0.0] * max(0, 4 - len(axes))

    def stick(v: float) -> int:
        return 0 if abs(v) < dead_zone else round(max(-1.0, min(1.0, v)) * speed)

    lx, ly, rx, ry = values
    return stick(lx), stick(-ly), stick(-ry), stick(rx)


class ControlPad(WidgetMixin):
    """Move one drone by hand.

    Parameters
    ----------
    panel : FlightPanel or FlightControl
        The connected fleet.
    drone_id : optional
        The drone to move (default: the first); a dropdown changes it.
    speed : int
        Stick deflection of the buttons and keys (10-100; the emulator flies 100 at 1 m/s).
    pulse_s : float
        How long a button click moves [drone s: at the emulator's time scale, less wall time].
    gamepad : bool
        Listen to a gamepad (``ipywidgets.Controller``).
    """

    def __init__(self, panel: Any, drone_id: Any = None, speed: int = 40, pulse_s: float = 1.0, *,
                 gamepad: bool = True) -> None:
        import ipywidgets as w

        self.control = getattr(panel, "control", panel)
        self.pulse_s = float(pulse_s)
        self._held: dict[int, int] = {}
        self._timer: threading.Timer | None = None
        self.sent: list[tuple[Any, tuple[int, int, int, int]]] = []
        self.drone_input = w.Dropdown(description="drone", options=[], layout=w.Layout(width="160px"))
        self.speed_input = w.IntSlider(value=speed, min=10, max=100, step=5, description="speed",
                                       layout=w.Layout(width="260px"))
        self.message = html_widget("uavplan-pad-message")
        labels = {"forward": ("↑", "forward"), "back": ("↓", "back"), "left": ("←", "left"),
                  "right": ("→", "right"), "up": ("▲ up", "climb"), "down": ("▼ down", "descend"),
                  "yaw_left": ("↺", "turn left"), "yaw_right": ("↻", "turn right"), "stop": ("■", "stop")}
        self.buttons = {}
        for name, (text, tip) in labels.items():
            b = button(text, f"uavplan-pad-{name.replace('_', '-')}", tooltip=tip, width="64px")
            b.on_click(lambda _b, _n=name: self._guard(lambda: self.press(_n)))
            self.buttons[name] = b
        B = self.buttons
        cross = w.VBox([w.HBox([B["yaw_left"], B["forward"], B["yaw_right"]]),
                        w.HBox([B["left"], B["stop"], B["right"]]),
                        w.HBox([w.Label(layout=w.Layout(width="68px")), B["back"]])])
        self.keypad = self._keypad()
        self.gamepad = None
        children = [w.HBox([self.drone_input, self.speed_input]),
                    w.HBox([cross, w.VBox([B["up"], B["down"]]), self.keypad.canvas]), self.message]
        if gamepad:
            self.gamepad = w.Controller(index=0)
            self.gamepad.observe(lambda ch: self._gamepad_connected(), names="connected")
            self.gamepad_label = html_widget("uavplan-pad-gamepad", message_html("no gamepad seen (press a button "
                                                                                 "on it to wake it)", "muted"))
            children.append(w.HBox([self.gamepad_label, self.gamepad]))
        self.widget = w.VBox(children)
        self.widget.add_class("uavplan-control-pad")
        self._drone_wanted = drone_id
        self.control.on_change(lambda _c: self._refresh())
        self._refresh()

    # -- API ----------------------------------------------------------------------------------------
    @property
    def drone(self) -> Any:
        """The drone the pad moves."""
        return self.drone_input.value

    def press(self, command: str) -> tuple[int, int, int, int]:
        """A button: move by ``command`` for ``pulse_s``, then stop (``"stop"``: stop now)."""
        sticks = rc_for(command, self.speed_input.value)
        self._held.clear()
        self._send(sticks)
        if command != "stop":
            self._stop_later()
        return sticks

    def key_down(self, key: str) -> tuple[int, int, int, int] | None:
        """A key went down: hold its move (several keys add up); unknown keys are ignored."""
        command = KEYS.get(key)
        if command is None:
            return None
        if command == "stop":
            self._held.clear()
        else:
            axis, sign = MOVES[command]
            self._held[axis] = sign * int(self.speed_input.value)
        return self._send(self._sticks())

    def key_up(self, key: str) -> tuple[int, int, int, int] | None:
        """A key went up: its move stops."""
        command = KEYS.get(key)
        if command is None or command == "stop":
            return None
        self._held.pop(MOVES[command][0], None)
        return self._send(self._sticks())

    def stick(self, axes: Sequence[float]) -> tuple[int, int, int, int]:
        """A gamepad's axes moved (what the Controller's observers call)."""
        return self._send(gamepad_rc(axes, self.speed_input.value))

    # -- internals ----------------------------------------------------------------------------------
    def _sticks(self) -> tuple[int, int, int, int]:
        return tuple(self._held.get(axis, 0) for axis in range(4))

    def _send(self, sticks: tuple[int, int, int, int]) -> tuple[int, int, int, int]:
        if self._timer is not None:
            self._timer.cancel()
            self._timer = None
        if self.drone is None:
            raise InvalidInputError("no drone to move: connect first")
        self.control.rc(self.drone, *sticks)
        self.sent.append((self.drone, sticks))
        self.message.value = message_html(f"drone {self.drone}: rc {' '.join(map(str, sticks))}", "muted")
        return sticks

    def _stop_later(self) -> None:
        def stop() -> None:
            try:
                if self.control.state is PanelState.AIRBORNE:
                    self.control.rc(self.drone, 0, 0, 0, 0)
                    self.sent.append((self.drone, (0, 0, 0, 0)))
            except InvalidInputError:
                pass

        self._timer = threading.Timer(self.pulse_s / max(self.control.time_scale, 1e-9), stop)
        self._timer.daemon = True
        self._timer.start()

    def _guard(self, action) -> None:
        try:
            action()
        except InvalidInputError as exc:
            self.message.value = message_html(str(exc), "error")

    def _refresh(self) -> None:
        ids = list(self.control.clients)
        if list(self.drone_input.options) != ids:
            self.drone_input.options = ids
            if ids:
                self.drone_input.value = self._drone_wanted if self._drone_wanted in ids else ids[0]
        airborne = self.control.state is PanelState.AIRBORNE
        for b in self.buttons.values():
            b.disabled = not airborne
        if not airborne:
            self._held.clear()

    def _keypad(self):
        from uavplan.ui._figure import interactive_figure

        fig, canvas = interactive_figure(230, 120)
        canvas.add_class("uavplan-pad-keys")
        fig.text(0.5, 0.78, "click here, then use the keys", ha="center", fontsize=9, weight="bold")
        fig.text(0.5, 0.5, "← ↑ → ↓ move · w / s up / down", ha="center", fontsize=8)
        fig.text(0.5, 0.3, "a / d turn · space stops", ha="center", fontsize=8)
        fig.patch.set_facecolor("#eef3fb")
        fig.canvas.mpl_connect("key_press_event", lambda e: self._guard(lambda: self.key_down(e.key)))
        fig.canvas.mpl_connect("key_release_event", lambda e: self._guard(lambda: self.key_up(e.key)))
        fig.canvas.draw_idle()
        return fig

    def _gamepad_connected(self) -> None:
        pad = self.gamepad
        if not pad.connected:
            self.gamepad_label.value = message_html("gamepad disconnected", "muted")
            return
        self.gamepad_label.value = message_html(f"gamepad: {pad.name}", "ok")
        def moved(_change) -> None:
            if self.control.state is PanelState.AIRBORNE:  # a resting stick on the ground is no error
                self._guard(lambda: self.stick([a.value for a in pad.axes]))

        for axis in pad.axes:
            axis.observe(moved, names="value")
