"""Several drones driven in parallel, with one state receiver for all of them.

:class:`Swarm` holds one :class:`~uavplan.tello.client.Tello` per drone and a shared
:class:`~uavplan.tello.state_receiver.StateReceiver` (Reibán 2021, section VIII: four
drones on a router, one receiver sorting state by sender IP). It sends to all drones at
once, flies one command list per drone (each at its own pace, or in lock-step with a
barrier after every step), and reports the outcome per drone.

Interrupts: a ``KeyboardInterrupt`` during :meth:`Swarm.fly`, or inside the ``with``
block, lands every airborne drone (each drone first finishes the command it has in
flight); a second ``KeyboardInterrupt`` while they land sends ``emergency`` to all.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Iterable, Mapping, Sequence
from concurrent.futures import Future, ThreadPoolExecutor, wait
from dataclasses import dataclass

from uavplan.errors import InvalidInputError
from uavplan.tello import registry
from uavplan.tello.addresses import COMMAND_PORT, LOOPBACK_CLIENT, STATE_PORT, is_loopback
from uavplan.tello.client import Tello, _host_port
from uavplan.tello.outcome import CommandOutcome, Status
from uavplan.tello.state_receiver import StateReceiver


@dataclass(frozen=True)
class MissionOutcome:
    """What one drone did of its command list.

    Attributes
    ----------
    host : str
    outcomes : tuple of CommandOutcome
        One per command sent, in order.
    planned : int
        Number of commands in the list.
    failed_at : int or None
        Index of the command that failed (error reply or timeout), or where the mission
        was stopped; ``None`` if every command succeeded.
    reason : str or None
        What happened, for a person.
    """

    host: str
    outcomes: tuple[CommandOutcome, ...]
    planned: int
    failed_at: int | None = None
    reason: str | None = None

    @property
    def ok(self) -> bool:
        return self.failed_at is None and len(self.outcomes) == self.planned

    def describe(self) -> str:
        if self.ok:
            return f"drone {self.host}: all {self.planned} commands done"
        return f"drone {self.host}: stopped at command {self.failed_at + 1} of {self.planned}: {self.reason}"


def _succeeded(outcome: CommandOutcome) -> bool:
    return outcome.status in (Status.OK, Status.SENT)


class Swarm:
    """A fleet of Tello clients sharing one state receiver.

    Parameters
    ----------
    hosts : sequence of str or (str, int)
        The drones' IPs, or ``(ip, port)`` pairs (:attr:`Emulator.addresses
        <uavplan.tello.emulator.Emulator.addresses>`).
    port : int
        Command port of drones given by IP only.
    state_port : int
        Port of the shared state receiver (8890).
    local_ip : str, optional
        Address to listen on and send from (loopback for loopback drones).
    time_scale : float
        The emulator's time scale (1 for real drones).
    allow_network : bool
        Needed for drones outside 127.0.0.0/8.
    receiver : StateReceiver, optional
        Use this receiver instead of opening one (it is then not closed with the swarm).
    stale_after : float
        Emulated seconds after which a drone's state counts as stale.
    **options
        Passed to every :class:`~uavplan.tello.client.Tello` (``keepalive``,
        ``timeouts``, ``late_window``, ``settle_window``, ``envelope`` …).
    """

    _close_order = 0

    def __init__(self, hosts: Sequence[str | tuple[str, int]], *, port: int = COMMAND_PORT,
                 state_port: int = STATE_PORT, local_ip: str | None = None, time_scale: float = 1.0,
                 allow_network: bool = False, receiver: StateReceiver | None = None, stale_after: float = 1.0,
                 **options) -> None:
        pairs = [_host_port(h, port) for h in hosts]
        if not pairs:
            raise InvalidInputError("swarm: no drones given")
        ips = [ip for ip, _ in pairs]
        if len(set(ips)) != len(ips):
            raise InvalidInputError("swarm: two drones with the same IP (the state is sorted by sender IP)")
        if local_ip is None:
            local_ip = LOOPBACK_CLIENT if all(is_loopback(ip) for ip in ips) else ""
        self.time_scale = float(time_scale)
        self._owns_receiver = receiver is None
        self.receiver = receiver or StateReceiver(ips, bind_ip=local_ip, port=state_port, time_scale=time_scale,
                                                  stale_after=stale_after, allow_network=allow_network)
        self.tellos: list[Tello] = []
        self._closed = False
        try:
            for pair in pairs:
                self.tellos.append(Tello(pair, time_scale=time_scale, state_receiver=self.receiver,
                                         local_ip=local_ip, allow_network=allow_network, **options))
        except BaseException:
            self._shutdown()
            raise
        self._by_host = {t.host: t for t in self.tellos}
        self._pool = ThreadPoolExecutor(max_workers=2 * len(self.tellos), thread_name_prefix="uavplan-swarm")
        registry.register(self)

    # ------------------------------------------------------------- access
    @property
    def hosts(self) -> list[str]:
        return [t.host for t in self.tellos]

    def __len__(self) -> int:
        return len(self.tellos)

    def __iter__(self):
        return iter(self.tellos)

    def __getitem__(self, key: int | str) -> Tello:
        """A drone by index or by IP."""
        if isinstance(key, int):
            return self.tellos[key]
        try:
            return self._by_host[key]
        except KeyError:
            raise InvalidInputError(f"swarm: no drone {key} (fleet: {', '.join(self.hosts)})") from None

    # ------------------------------------------------------------ parallel
    def _wait(self, futures: Iterable[Future]) -> None:
        futures = list(futures)
        while True:
            _, pending = wait(futures, timeout=0.5)  # short waits keep Ctrl-C responsive
            if not pending:
                return

    def run(self, fn: Callable[[Tello], object], hosts: Iterable[str] | None = None) -> dict[str, object]:
        """Call ``fn(tello)`` for every drone (or those of ``hosts``) in parallel.

        Returns ``{host: result}``; a call that raised gives its exception as the result.
        """
        chosen = [self[h] for h in hosts] if hosts is not None else self.tellos
        futures = {t.host: self._pool.submit(fn, t) for t in chosen}
        try:
            self._wait(futures.values())
        except KeyboardInterrupt:
            self._on_interrupt(list(futures.values()))
            raise
        return {h: (f.exception() if f.exception() is not None else f.result()) for h, f in futures.items()}

    def send(self, command: str | Mapping[str, str]) -> dict[str, CommandOutcome]:
        """Send one command to every drone (or ``{host: command}``) in parallel; the outcome per drone."""
        if isinstance(command, str):
            plan = {h: command for h in self.hosts}
        else:
            plan = dict(command)
        results = self.run(lambda t: t.send(plan[t.host]), hosts=list(plan))
        for result in results.values():
            if isinstance(result, BaseException):
                raise result
        return results

    def connect(self) -> dict[str, CommandOutcome]:
        """Enter SDK mode on every drone and wait for their state."""
        return self.run(lambda t: t.connect())

    def takeoff(self) -> dict[str, CommandOutcome]:
        return self.send("takeoff")

    def land(self) -> dict[str, CommandOutcome]:
        return self.run(lambda t: t.land_safely())

    def emergency(self, hosts: Iterable[str] | None = None) -> None:
        """Send ``emergency`` to every drone (or those of ``hosts``) at once."""
        for t in ([self[h] for h in hosts] if hosts is not None else self.tellos):
            if not t.closed:
                t.emergency()

    def fly(self, missions: Mapping[str, Sequence[str]] | Sequence[Sequence[str]], *, barrier: bool = False,
            stop_on_error: bool = True) -> dict[str, MissionOutcome]:
        """Fly one command list per drone, in parallel.

        Parameters
        ----------
        missions : mapping host -> commands, or one list per drone in fleet order
        barrier : bool
            If true, every drone waits for all the others after each command (lock-step);
            otherwise each drone flies at its own pace.
        stop_on_error : bool
            A drone whose command fails (error reply or timeout) stops its list there;
            nothing is re-sent. The other drones go on.

        Returns
        -------
        dict
            ``{host: MissionOutcome}``.
        """
        if isinstance(missions, Mapping):
            plan = {self[h].host: list(cmds) for h, cmds in missions.items()}
        else:
            if len(missions) != len(self.tellos):
                raise InvalidInputError(f"swarm: {len(missions)} missions for {len(self.tellos)} drones")
            plan = {t.host: list(cmds) for t, cmds in zip(self.tellos, missions)}
        abort = threading.Event()
        sent: dict[str, list[CommandOutcome]] = {h: [] for h in plan}
        stopped: dict[str, tuple[int, str]] = {}

        def step(host: str, i: int) -> None:
            if abort.is_set():
                stopped.setdefault(host, (i, "interrupted"))
                return
            outcome = self[host].send(plan[host][i])
            sent[host].append(outcome)
            if not _succeeded(outcome) and stop_on_error:
                stopped[host] = (i, outcome.describe())

        def whole(host: str) -> None:
            for i in range(len(plan[host])):
                if host in stopped:
                    return
                step(host, i)

        futures: list[Future] = []
        try:
            if barrier:
                for i in range(max((len(c) for c in plan.values()), default=0)):
                    futures = [self._pool.submit(step, h, i) for h in plan if i < len(plan[h]) and h not in stopped]
                    self._wait(futures)
            else:
                futures = [self._pool.submit(whole, h) for h in plan]
                self._wait(futures)
        except KeyboardInterrupt:
            abort.set()
            self._on_interrupt(futures)
            raise
        for f in futures:
            if f.exception() is not None:
                raise f.exception()
        return {h: MissionOutcome(h, tuple(sent[h]), len(plan[h]), *stopped.get(h, (None, None))) for h in plan}

    # ---------------------------------------------------------- interrupts
    def _on_interrupt(self, running: list[Future]) -> None:
        """First Ctrl-C: let commands in flight end, then land all; a second one: emergency."""
        airborne = [t.host for t in self.tellos if t.airborne]
        try:
            self._wait(running)
            self.land_airborne()
        except KeyboardInterrupt:
            self.emergency(airborne)
            raise

    def land_airborne(self) -> dict[str, object]:
        """Land every drone that may be in the air, in parallel (``emergency`` on a second Ctrl-C)."""
        airborne = [t.host for t in self.tellos if t.airborne and not t.closed]
        if not airborne:
            return {}
        futures = {h: self._pool.submit(self[h].land_safely) for h in airborne}
        try:
            self._wait(futures.values())
        except KeyboardInterrupt:
            self.emergency(airborne)
            raise
        return {h: (f.exception() or f.result()) for h, f in futures.items()}

    # ------------------------------------------------------------ lifecycle
    def close(self, land: bool = True) -> None:
        """Land every airborne drone (if ``land``), then close every socket (idempotent)."""
        if self._closed:
            return
        try:
            if land:
                self.land_airborne()
        finally:
            self._shutdown()

    def _shutdown(self) -> None:
        self._closed = True
        for t in self.tellos:
            t.close(land=False)
        pool = getattr(self, "_pool", None)
        if pool is not None:
            pool.shutdown(wait=True, cancel_futures=True)
        if self._owns_receiver:
            self.receiver.close()
        registry.unregister(self)

    def __enter__(self) -> Swarm:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
