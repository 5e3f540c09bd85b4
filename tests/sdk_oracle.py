"""An independent reading of the Tello SDK 2.0 User Guide's ranges, for checking generated commands.

Written from the guide, not from :mod:`uavplan.sdk.commands`, so that a wrong range in the package's
grammar cannot hide itself: moves 20-500 cm, turns 1-360 degrees, speed 10-100 cm/s, ``go`` with
x, y, z in -500..500 cm, not all within 20 cm, at 10-100 cm/s.
"""

from __future__ import annotations

_MOVES = {"up", "down", "left", "right", "forward", "back"}


def sdk_in_range(command: str) -> bool:
    """True when ``command`` is one the SDK accepts with its arguments in range."""
    word, *args = command.split()
    values = [int(a) for a in args]
    if word in ("command", "takeoff", "land"):
        return not values
    if word in _MOVES:
        return len(values) == 1 and 20 <= values[0] <= 500
    if word in ("cw", "ccw"):
        return len(values) == 1 and 1 <= values[0] <= 360
    if word == "speed":
        return len(values) == 1 and 10 <= values[0] <= 100
    if word == "go":
        x, y, z, s = values
        return all(-500 <= v <= 500 for v in (x, y, z)) and 10 <= s <= 100 and max(abs(x), abs(y), abs(z)) > 20
    return False
