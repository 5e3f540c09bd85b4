"""The Tello EDU emulator: a real UDP peer on loopback, with kinematics, drift and faults.

* :class:`Emulator` (``uavplan emulate``): a fleet on 127.0.0.11, .12, …, run by a thread;
* :class:`EmulatedDrone`: the SDK behaviour of one drone, without sockets;
* :class:`Drift`, :class:`FaultConfig`: seeded drift of the true pose and faults.

Also public: :data:`FAULT_KINDS`, :class:`FaultInjector`; :data:`TRUTH_COLUMNS` of the true-pose
log; :class:`ReplyRecord`, :class:`Outgoing`, :class:`Sensors`.
"""

from uavplan.tello.emulator.drift import Drift
from uavplan.tello.emulator.drone import EmulatedDrone, Outgoing, Sensors
from uavplan.tello.emulator.emulator import TRUTH_COLUMNS, Emulator, ReplyRecord
from uavplan.tello.emulator.faults import FAULT_KINDS, FaultConfig, FaultInjector

__all__ = [
    "FAULT_KINDS", "TRUTH_COLUMNS", "Drift", "EmulatedDrone", "Emulator", "FaultConfig", "FaultInjector",
    "Outgoing", "ReplyRecord", "Sensors",
]
