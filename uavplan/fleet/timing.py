"""Predicted flight time of a route: one function, so that a better model can replace it.

The model now: every segment flown at the cruise speed, take-off and landing included
(the thesis's drones flew at 0.5 m/s). Issue 6 (the SDK mission) refines it with the
take-off and landing durations and the pause of each command.

>>> from uavplan.constraints import TELLO
>>> predicted_time_s([(0, 0, 0), (0, 0, 1.25), (2.5, 0, 1.25), (2.5, 0, 0)], TELLO)
10.0
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from uavplan.fleet.waypoints import polyline_length


def predicted_time_s(waypoints_m: Sequence[Sequence[float]], limits: Any) -> float:
    """Seconds to fly the waypoints [m] at ``limits.cruise_speed_m_s``."""
    return round(polyline_length(waypoints_m) / limits.cruise_speed_m_s, 9)
