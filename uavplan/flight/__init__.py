"""Flying missions on Tello drones (Reibán 2021, section VIII, Fig. 53): the layer above the UDP client.

Public names:

* :func:`fly_fleet`, :class:`FleetResult`, :func:`emulated_fleet`, :data:`MODES`: a fleet of
  missions flown in parallel or step by step;
* :func:`fly_timed`, :class:`ScheduleGate`, :class:`TimedFleetResult`: time-aware plans flown
  in step with their schedule; :func:`true_tracks`, :func:`closest_approach`, :func:`separation_of` check the
  separation on the emulator's true positions;
* :class:`DroneResult`, :class:`DroneState`, :data:`TRANSITIONS`, :class:`RecoveryPolicy`:
  the per-drone state machine and what it decides after a lost or late reply;
* :class:`EventLog`, :func:`read_events`: the JSON-lines event log of every drone;
* :class:`FlightPlan`: a plan file read and checked for flight.
"""

from uavplan.flight.events import EventLog, read_events
from uavplan.flight.executor import TRANSITIONS, DroneResult, DroneState, RecoveryPolicy
from uavplan.flight.fleet import MODES, FleetResult, emulated_fleet, fly_fleet
from uavplan.flight.plan_input import FlightPlan
from uavplan.flight.schedule_gate import (
    ScheduleGate,
    TimedFleetResult,
    closest_approach,
    fly_timed,
    separation_of,
    true_tracks,
)

__all__ = [
    "MODES", "TRANSITIONS", "DroneResult", "DroneState", "EventLog", "FleetResult", "FlightPlan", "RecoveryPolicy",
    "ScheduleGate", "TimedFleetResult", "closest_approach", "emulated_fleet", "fly_fleet", "fly_timed",
    "read_events", "separation_of", "true_tracks",
]
