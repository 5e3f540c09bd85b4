"""Predicted flight time of a route: the time of the SDK mission it becomes.

The planner's report uses the missions' timing model (:mod:`uavplan.sdk.timing`: take-off,
the climb, every move with its acceleration at the cruise speed, landing, and the client's gap
between commands), so that the time ``uavplan plan`` prints is the time ``uavplan fly``
predicts and the emulator flies. The route is timed as the compact-style mission
of a Tello that takes off to its real 0.8 m.

>>> from uavplan.constraints import TELLO
>>> round(predicted_time_s([(0, 0, 0), (0, 0, 1.25), (2.5, 0, 1.25), (2.5, 0, 0)], TELLO, landing_height_m=1.25), 1)
16.7
>>> cruise_time_s([(0, 0, 0), (0, 0, 1.25), (2.5, 0, 1.25), (2.5, 0, 0)], TELLO)
10.0
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from uavplan.constraints import TELLO_TAKEOFF_HEIGHT_M
from uavplan.route.waypoints import polyline_length


def cruise_time_s(waypoints_m: Sequence[Sequence[float]], limits: Any) -> float:
    """Seconds to fly the waypoints [m] at ``limits.cruise_speed_m_s``, nothing else counted."""
    return round(polyline_length(waypoints_m) / limits.cruise_speed_m_s, 9)


def predicted_time_s(waypoints_m: Sequence[Sequence[float]], limits: Any,
                     landing_height_m: float | None = None) -> float:
    """Seconds from ``command`` to the reply of ``land`` for the mission of these waypoints [m].

    A route the SDK cannot fly (a climb after take-off shorter than its 20 cm) gets
    :func:`cruise_time_s` instead; ``uavplan fly`` then refuses it, naming the segment.
    """
    # imported here: the mission layer builds on the fleet's types, and the planner's report
    # needs only this one function of it
    from uavplan.mission.mission import MissionError
    from uavplan.mission.translate import route_time_s

    try:
        return round(route_time_s(waypoints_m, limits, landing_height_m=landing_height_m,
                                  takeoff_height_m=TELLO_TAKEOFF_HEIGHT_M), 9)
    except MissionError:
        return cruise_time_s(waypoints_m, limits)
