"""Every client and emulator this process holds open, so that one call closes them all.

In a notebook, a cell that opened a :class:`~uavplan.tello.client.Swarm` without a
``with`` block and then failed keeps its sockets; re-running it would meet "address
already in use". ``uavplan.tello.close_all()`` closes whatever is still open.
"""

from __future__ import annotations

import threading
import weakref

_OPEN: weakref.WeakSet = weakref.WeakSet()
_LOCK = threading.Lock()


def register(obj) -> None:
    """Remember an open object (it must have ``close()``)."""
    with _LOCK:
        _OPEN.add(obj)


def unregister(obj) -> None:
    with _LOCK:
        _OPEN.discard(obj)


def open_objects() -> list:
    """The clients, receivers and emulators still open."""
    with _LOCK:
        return list(_OPEN)


def close_all() -> int:
    """Close every open client, state receiver and emulator; the number closed.

    Clients are closed first (they land airborne drones), emulators last.
    """
    objs = open_objects()
    objs.sort(key=lambda o: getattr(o, "_close_order", 0))
    for obj in objs:
        obj.close()
    return len(objs)
