"""Test helpers: a guard that no socket of this process talks outside 127.0.0.0/8.

:class:`LoopbackGuard` patches :class:`socket.socket` so that ``connect``, ``sendto`` and
``bind`` to an address outside loopback raise :class:`AssertionError` (and are recorded).
The tests of this package run under it; a subprocess running a third-party client
(djitellopy, which binds ``0.0.0.0``) installs it with ``rebind_wildcard=True``, which
turns wildcard binds into loopback binds and records that they were asked for.

>>> import socket
>>> with LoopbackGuard() as guard:
...     s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
...     try:
...         s.sendto(b"x", ("192.0.2.1", 9))
...     except AssertionError:
...         pass
...     s.close()
>>> guard.violations
[('sendto', '192.0.2.1')]
"""

from __future__ import annotations

import socket
import threading
from collections.abc import Iterator
from contextlib import contextmanager

from uavplan.tello.addresses import is_loopback

_METHODS = ("bind", "connect", "connect_ex", "sendto")


class LoopbackGuard:
    """Refuse and record any non-loopback address given to a socket of this process."""

    def __init__(self, rebind_wildcard: bool = False) -> None:
        self.rebind_wildcard = rebind_wildcard
        self.violations: list[tuple[str, str]] = []
        self.wildcard_binds: list[int] = []
        self.destinations: set[str] = set()
        self._saved: dict = {}

    def _check(self, method: str, address) -> object:
        if not (isinstance(address, tuple) and len(address) >= 2 and isinstance(address[0], str)):
            return address  # AF_UNIX (socket pairs) and the like
        host = address[0]
        if method == "bind" and host in ("", "0.0.0.0"):
            self.wildcard_binds.append(int(address[1]))
            if self.rebind_wildcard:
                return ("127.0.0.1", *address[1:])
        if host == "localhost" or is_loopback(host):
            if method != "bind":
                self.destinations.add(host)
            return address
        self.violations.append((method, host))
        raise AssertionError(f"socket.{method} to {host}: only 127.0.0.0/8 is allowed in tests")

    def install(self) -> LoopbackGuard:
        guard = self
        for name in _METHODS:
            original = getattr(socket.socket, name)
            self._saved[name] = original

            def patched(sock, *args, _name=name, _original=original):
                if args:
                    args = (*args[:-1], guard._check(_name, args[-1]))
                return _original(sock, *args)
            setattr(socket.socket, name, patched)
        return self

    def uninstall(self) -> None:
        for name, original in self._saved.items():
            setattr(socket.socket, name, original)
        self._saved.clear()

    def __enter__(self) -> LoopbackGuard:
        return self.install()

    def __exit__(self, *exc) -> None:
        self.uninstall()


@contextmanager
def loopback_session(thread_prefix: str = "uavplan-") -> Iterator[LoopbackGuard]:
    """Run a test under a :class:`LoopbackGuard`; afterwards check that nothing was sent
    outside loopback, that every client, receiver and emulator was closed, and that no
    thread whose name starts with ``thread_prefix`` is left.

    Use it as an autouse fixture::

        @pytest.fixture(autouse=True)
        def loopback_only():
            with loopback_session() as guard:
                yield guard
    """
    from uavplan.tello.registry import open_objects

    with LoopbackGuard() as guard:
        yield guard
    assert guard.violations == [], f"sent outside 127.0.0.0/8: {guard.violations}"
    assert open_objects() == [], f"left open: {open_objects()}"
    left = [t.name for t in threading.enumerate() if t.name.startswith(thread_prefix)]
    assert not left, f"threads left running: {left}"
