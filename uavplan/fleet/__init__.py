"""Several drones: routes planned one after the other, each an obstacle for the next.

Reibán 2021, section VI-C, Fig. 45-46, Table I. :func:`plan_fleet` returns a
:class:`PlanReport` with one :class:`DronePlan` or :class:`DroneFailure` per drone, keyed
by drone id (``strategy="prioritized"`` or ``"cbs"`` plans in space and time instead,
:mod:`uavplan.fleet.strategies`; :func:`check_fleet` checks any plan over continuous time);
:mod:`uavplan.fleet.plan_file` writes it as the versioned plan file that
``uavplan fly`` reads; :mod:`uavplan.fleet.cli` is ``uavplan plan``.
"""

from uavplan.fleet.check import check_fleet
from uavplan.fleet.planner import plan_fleet
from uavplan.fleet.report import ConnectivityComparison, DroneFailure, DronePlan, PlanReport, Reason, format_report
from uavplan.fleet.strategies import STRATEGIES, TimedPlanReport, plan_fleet_timed
from uavplan.fleet.timing import predicted_time_s

__all__ = ["STRATEGIES", "ConnectivityComparison", "DroneFailure", "DronePlan", "PlanReport", "Reason",
           "TimedPlanReport", "check_fleet", "format_report", "plan_fleet", "plan_fleet_timed", "predicted_time_s"]
