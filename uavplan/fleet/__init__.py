"""Several drones in one room (Reibán 2021, section VI-C, Fig. 45-46, Table I, and beyond).

Public names:

* :func:`plan_fleet`: the one entry, for every strategy (:data:`STRATEGIES`: the thesis's
  ``"sequential"``, and the time-aware ``"prioritized"`` and ``"cbs"``); it returns a
  :class:`PlanReport` with one :class:`DronePlan` or :class:`DroneFailure` per drone, keyed by
  id, the strategy, and each drone's schedule; :class:`Reason` codes why a drone failed;
  :class:`ConnectivityComparison`; :func:`format_report` prints it;
* :func:`check_fleet`, :class:`FleetCheck`: an independent check of any plan over continuous time;
* :func:`write_plan`, :func:`read_plan`, :func:`plan_to_dict`: the plan file ``uavplan fly`` reads;
* :func:`compare`, :func:`random_scenario`: strategy comparisons on generated rooms;
* :mod:`uavplan.fleet.spacetime.model`: the space-time model, search, conflict rules and schedules.
"""

from uavplan.fleet.check import FleetCheck, check_fleet
from uavplan.fleet.compare import STRATEGIES, compare, plan_fleet
from uavplan.fleet.plan_file import plan_to_dict, read_plan, write_plan
from uavplan.fleet.report import ConnectivityComparison, DroneFailure, DronePlan, PlanReport, Reason, format_report
from uavplan.fleet.scenarios import Scenario, random_scenario

__all__ = [
    "STRATEGIES", "ConnectivityComparison", "DroneFailure", "DronePlan", "FleetCheck", "PlanReport", "Reason",
    "Scenario", "check_fleet", "compare", "format_report", "plan_fleet", "plan_to_dict", "random_scenario",
    "read_plan", "write_plan",
]
