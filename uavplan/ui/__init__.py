"""Notebook widgets (ipywidgets); import the library, never imported by it.

The widgets of the thesis's tools (Reibán 2021, Fig. 48-50, 55), for JupyterLab:

* :class:`EnvironmentBuilder`: the room, one layer at a time, as a clickable grid;
* :class:`DroneSetup`: each drone's id, start pad, goal pad and address, checked as you type;
* :class:`PlanView`: the Plan button, the routes in 3D, the table, the failure notices;
* :class:`FlightPanel`: connect, preflight, take-off, land, emergency, fly, live telemetry;
* :class:`ControlPad`: fly one drone by hand (buttons, keys, a gamepad).

The names are imported on first use, so ``import uavplan.ui`` does not load ipywidgets.
"""

from __future__ import annotations

import importlib

_EXPORTS = {
    "EnvironmentBuilder": "uavplan.ui.builder",
    "DroneSetup": "uavplan.ui.drone_setup",
    "PlanView": "uavplan.ui.plan_view",
    "FlightPanel": "uavplan.ui.flight_panel",
    "ControlPad": "uavplan.ui.control_pad",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str):
    if name in _EXPORTS:
        return getattr(importlib.import_module(_EXPORTS[name]), name)
    raise AttributeError(f"module 'uavplan.ui' has no attribute {name!r}")


def __dir__():
    return sorted(list(globals()) + list(_EXPORTS))
