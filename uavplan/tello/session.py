"""An emulated fleet and a swarm connected to it, in one ``with`` block.

Every port is chosen free (the drones' command ports and the state port), so re-running
a notebook cell, or running tests in parallel, never meets "address already in use" nor
a running ``uavplan emulate``.

>>> from uavplan.tello import emulated_swarm
>>> with emulated_swarm(2, time_scale=20, seed=1) as (emu, swarm):
...     _ = swarm.connect()
...     missions = swarm.fly([["takeoff", "forward 50", "land"], ["takeoff", "up 30", "land"]])
...     [m.ok for m in missions.values()]
[True, True]
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from contextlib import contextmanager

from uavplan.tello.addresses import DEFAULT_BASE, LOOPBACK_CLIENT
from uavplan.tello.client import DEFAULT_LATE_WINDOW
from uavplan.tello.emulator import Drift, Emulator, FaultConfig
from uavplan.tello.state_receiver import StateReceiver
from uavplan.tello.swarm import Swarm


def late_window_for(faults: FaultConfig | None) -> float:
    """The client's ``late_window`` [emulated s] that covers an emulator's fault delays.

    A reply may come ``late_delay`` (plus ``duplicate_delay`` for its copy) or
    ``reorder_hold`` after it was due; the window is the largest of these plus 2 s, and
    never less than :data:`~uavplan.tello.client.DEFAULT_LATE_WINDOW`.

    >>> late_window_for(FaultConfig(reorder_hold=60.0))
    62.0
    """
    cfg = faults or FaultConfig()
    return max(DEFAULT_LATE_WINDOW, cfg.late_delay + cfg.duplicate_delay + 2.0, cfg.reorder_hold + 2.0)


@contextmanager
def emulated_swarm(drones: int = 4, *, time_scale: float = 10.0, seed: int | None = 0, drift: Drift | None = None,
                   faults: FaultConfig | None = None, base: str = DEFAULT_BASE, hosts: Sequence[str] | None = None,
                   battery: float | Sequence[float] = 100.0,
                   starts: Sequence[tuple[float, float, float, float]] | None = None, keep_state_lines: bool = False,
                   emulator_options: dict | None = None, **swarm_options) -> Iterator[tuple[Emulator, Swarm]]:
    """Start an :class:`Emulator` on free ports and a :class:`Swarm` on it; yield ``(emulator, swarm)``.

    On exit the swarm lands what is in the air and every socket is closed. Emulator
    parameters are named here (and ``emulator_options``); the rest goes to the Swarm. The
    clients' ``late_window`` defaults to :func:`late_window_for` the faults.
    """
    receiver = StateReceiver(bind_ip=LOOPBACK_CLIENT, port=0, time_scale=time_scale)
    try:
        emu = Emulator(drones, base=base, hosts=hosts, port=0, state_port=receiver.port, time_scale=time_scale,
                       seed=seed, drift=drift, faults=faults, battery=battery, starts=starts,
                       keep_state_lines=keep_state_lines, **(emulator_options or {}))
        with emu:
            swarm_options.setdefault("envelope", emu.envelope)
            swarm_options.setdefault("late_window", late_window_for(emu.faults))
            with Swarm(emu.addresses, time_scale=time_scale, receiver=receiver, **swarm_options) as swarm:
                yield emu, swarm
    finally:
        receiver.close()
