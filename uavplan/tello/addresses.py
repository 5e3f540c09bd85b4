"""Addresses of the fleet, and the loopback-only rule.

The emulator binds each drone to its own loopback address (``127.0.0.11``, ``.12``, …,
mirroring the thesis's router addresses ``192.168.100.11`` …, Reibán 2021, Table II) and
refuses any address outside ``127.0.0.0/8``. The client refuses non-loopback addresses
too, unless it is opened for real drones with ``allow_network=True``; setting the
environment variable ``UAVPLAN_LOOPBACK_ONLY`` to a true value (``1``, ``true``, ``yes``,
``on``, any case; CI sets ``1``) refuses them even then. ``0``, ``false``, ``no``,
``off``, empty or unset leave the choice to ``allow_network``; any other value is an
error, never a silent yes.

>>> fleet_addresses(3)
['127.0.0.11', '127.0.0.12', '127.0.0.13']
>>> is_loopback("127.0.0.11"), is_loopback("192.168.100.11")
(True, False)
"""

from __future__ import annotations

import ipaddress
import os

from uavplan.errors import InvalidInputError
from uavplan.tello.errors import AddressNotAllowedError

#: the SDK's fixed ports: commands to the drone, state to the computer (SDK 2.0 guide)
COMMAND_PORT = 8889
STATE_PORT = 8890
#: the first address of an emulated fleet (the thesis's drones were .11 … .14)
DEFAULT_BASE = "127.0.0.11"
#: the address a loopback client binds its sockets to
LOOPBACK_CLIENT = "127.0.0.1"

_LOOPBACK = ipaddress.ip_network("127.0.0.0/8")
#: the environment variable that forbids non-loopback addresses even with ``allow_network=True``
LOOPBACK_ONLY_VAR = "UAVPLAN_LOOPBACK_ONLY"
_TRUE = frozenset({"1", "true", "yes", "on"})
_FALSE = frozenset({"0", "false", "no", "off", ""})


def _parse(ip: str, what: str) -> ipaddress.IPv4Address:
    try:
        return ipaddress.IPv4Address(ip)
    except (ipaddress.AddressValueError, ValueError) as exc:
        raise InvalidInputError(f"{what}: {ip!r} is not an IPv4 address") from exc


def is_loopback(ip: str) -> bool:
    """Whether ``ip`` is an IPv4 address in 127.0.0.0/8 (False for anything else)."""
    try:
        return ipaddress.IPv4Address(ip) in _LOOPBACK
    except (ipaddress.AddressValueError, ValueError):
        return False


def require_loopback(ip: str, what: str) -> str:
    """Return ``ip`` if it lies in 127.0.0.0/8, else raise :class:`AddressNotAllowedError`.

    ``what`` names the role of the address in the message (``"emulated drone 3"``).
    """
    if _parse(ip, what) not in _LOOPBACK:
        raise AddressNotAllowedError(f"{what}: {ip} is outside 127.0.0.0/8; only loopback is allowed")
    return ip


def loopback_only() -> bool:
    """Whether ``UAVPLAN_LOOPBACK_ONLY`` forbids every address outside 127.0.0.0/8.

    Raises
    ------
    InvalidInputError
        If the variable holds anything but a true or false value (see the module).
    """
    value = os.environ.get(LOOPBACK_ONLY_VAR)
    if value is None:
        return False
    word = value.strip().lower()
    if word in _TRUE:
        return True
    if word in _FALSE:
        return False
    raise InvalidInputError(
        f"{LOOPBACK_ONLY_VAR}={value!r} is neither true (1, true, yes, on) nor false (0, false, no, off, empty)")


def network_allowed(allow_network: bool) -> bool:
    """Whether non-loopback traffic is allowed: opted in, and not vetoed by the environment."""
    return not loopback_only() and bool(allow_network)


def check_destination(ip: str, what: str, allow_network: bool) -> str:
    """Check a client destination or bind address: loopback, or network explicitly allowed."""
    if ip not in ("", "0.0.0.0"):
        _parse(ip, what)
        if is_loopback(ip):
            return ip
    if network_allowed(allow_network):
        return ip
    if loopback_only():
        why = f"{LOOPBACK_ONLY_VAR}={os.environ[LOOPBACK_ONLY_VAR].strip()} forbids it"
    else:
        why = "pass allow_network=True for real drones"
    if ip in ("", "0.0.0.0"):
        raise AddressNotAllowedError(f"{what}: the wildcard address listens on every interface; {why}")
    raise AddressNotAllowedError(f"{what}: {ip} is outside 127.0.0.0/8; {why}")


def fleet_addresses(count: int, base: str = DEFAULT_BASE) -> list[str]:
    """``count`` consecutive loopback addresses starting at ``base``.

    Raises
    ------
    AddressNotAllowedError
        If any of them falls outside 127.0.0.0/8.
    """
    if count < 1:
        raise InvalidInputError(f"drones: need at least one drone, got {count}")
    first = _parse(base, "base address")
    out = []
    for i in range(count):
        try:
            ip = str(first + i)
        except ipaddress.AddressValueError as exc:
            raise AddressNotAllowedError(f"emulated drone {i + 1}: address past 255.255.255.255") from exc
        out.append(require_loopback(ip, f"emulated drone {i + 1}"))
    return out
