"""From planned routes to flown missions (Reibán 2021, section VIII, Table III, Fig. 53).

* :func:`to_mission` translates one :class:`~uavplan.fleet.DronePlan` into a
  :class:`Mission` of range-checked SDK commands, in the thesis's style or a compact one;
* :class:`TimingModel` predicts each command's duration with the emulator's own envelope;
* :func:`replay` follows a command list geometrically (the translator's check);
* :mod:`uavplan.mission.executor` flies a mission with a per-drone state machine, and
  :mod:`uavplan.mission.fleet_run` a fleet of them; :mod:`uavplan.mission.cli` is ``uavplan fly``.
"""

from uavplan.mission.events import EventLog, read_events
from uavplan.mission.executor import TRANSITIONS, DroneResult, DroneState, RecoveryPolicy
from uavplan.mission.fleet_run import FleetResult, emulated_fleet, fly_fleet
from uavplan.mission.geofence import Geofence
from uavplan.mission.mission import Mission, MissionError, MissionStep
from uavplan.mission.plan_input import FlightPlan
from uavplan.mission.replay import Replay, ReplayState, replay
from uavplan.mission.timing import DEFAULT_TIMING, TimingModel
from uavplan.mission.translate import STYLES, route_time_s, to_mission

__all__ = [
    "DEFAULT_TIMING", "STYLES", "TRANSITIONS", "DroneResult", "DroneState", "EventLog", "FleetResult", "FlightPlan",
    "Geofence", "Mission", "MissionError", "MissionStep", "RecoveryPolicy", "Replay", "ReplayState", "TimingModel",
    "emulated_fleet", "fly_fleet", "read_events", "replay", "route_time_s", "to_mission",
]
