"""Several drones: routes planned one after the other, each an obstacle for the next.

Reibán 2021, section VI-C, Fig. 45-46, Table I. :func:`plan_fleet` returns a
:class:`PlanReport` with one :class:`DronePlan` or :class:`DroneFailure` per drone, keyed
by drone id; :mod:`uavplan.fleet.plan_file` writes it as the versioned plan file that
``uavplan fly`` reads; :mod:`uavplan.fleet.cli` is ``uavplan plan``.
"""

from uavplan.fleet.planner import plan_fleet
from uavplan.fleet.report import ConnectivityComparison, DroneFailure, DronePlan, PlanReport, Reason, format_report
from uavplan.fleet.timing import predicted_time_s

__all__ = ["ConnectivityComparison", "DroneFailure", "DronePlan", "PlanReport", "Reason", "format_report",
           "plan_fleet", "predicted_time_s"]
