"""Small UDP helpers shared by the client, the state receiver and the emulator.

* :func:`bind_udp` binds a datagram socket and turns "address already in use" into a
  :class:`~uavplan.tello.errors.PortInUseError` that says what to do;
* :class:`SelectLoop` is the wait of a service thread: a selector over its sockets plus a
  wake-up socket pair, so that closing never waits for a timeout.
"""

from __future__ import annotations

import errno
import selectors
import socket
import threading


def bind_udp(ip: str, port: int, what: str, hint: str, *, rcvbuf: int | None = None) -> socket.socket:
    """A non-blocking UDP socket bound to ``(ip, port)``.

    Raises
    ------
    PortInUseError
        If the address is taken; the message names ``what`` and gives ``hint``.
    """
    from uavplan.tello.errors import PortInUseError

    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        if rcvbuf:
            sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, rcvbuf)
        sock.bind((ip, int(port)))
    except OSError as exc:
        sock.close()
        if exc.errno == errno.EADDRINUSE:
            raise PortInUseError(f"{what}: {ip or '*'}:{port} is already in use ({hint})") from None
        raise
    sock.setblocking(False)
    return sock


class SelectLoop:
    """A selector over sockets (each with a non-``None`` key) and a wake-up pair."""

    def __init__(self) -> None:
        self.selector = selectors.DefaultSelector()
        self._wake_r, self._wake_w = socket.socketpair()
        self._wake_r.setblocking(False)
        self.selector.register(self._wake_r, selectors.EVENT_READ, None)
        self.stopping = False

    def add(self, sock: socket.socket, key: object) -> None:
        self.selector.register(sock, selectors.EVENT_READ, key)

    def wait(self, timeout: float) -> list:
        """The keys of the sockets ready within ``timeout`` s (a wake-up returns early)."""
        ready = []
        for key, _ in self.selector.select(timeout):
            if key.data is None:
                try:
                    while self._wake_r.recv(4096):
                        pass
                except BlockingIOError:
                    pass
            else:
                ready.append(key.data)
        return ready

    def wake(self) -> None:
        try:
            self._wake_w.send(b"x")
        except OSError:
            pass

    def stop(self, thread: threading.Thread | None, sockets: list[socket.socket]) -> None:
        """Wake and join ``thread``, then close the selector, ``sockets`` and the wake-up pair."""
        self.stopping = True
        if thread is not None:
            self.wake()
            thread.join(timeout=5.0)
        self.selector.close()
        for s in (*sockets, self._wake_r, self._wake_w):
            s.close()


def drain(sock: socket.socket, handle, size: int = 4096) -> None:
    """Read every datagram waiting on a non-blocking socket, calling ``handle(data, address)``."""
    while True:
        try:
            data, addr = sock.recvfrom(size)
        except (BlockingIOError, InterruptedError):
            return
        except OSError:  # an ICMP error from a peer that has gone, or the socket closed
            return
        handle(data, addr)
