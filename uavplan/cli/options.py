"""argparse ``type=`` functions that range-check a numeric option and fail in one clean line.

>>> number_in(0, 10)("2.5"), integer_in(0, 3)("2")
(2.5, 2)
>>> number_in(0, 10)("nan")
Traceback (most recent call last):
...
argparse.ArgumentTypeError: 'nan' is outside the accepted range 0 to 10
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable


def number_in(low: float, high: float, *, low_open: bool = False) -> Callable[[str], float]:
    """A finite float in ``[low, high]`` (``(low, high]`` with ``low_open``)."""
    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
        above = value > low if low_open else value >= low
        if not math.isfinite(value) or not above or value > high:
            bracket = "above" if low_open else "from"
            raise argparse.ArgumentTypeError(f"{text!r} is outside the accepted range {low:g} to {high:g}"
                                             + (f" ({bracket} {low:g})" if low_open else ""))
        return value
    parse.__name__ = "number"
    return parse


def integer_in(low: int, high: int) -> Callable[[str], int]:
    """An integer in ``[low, high]``."""
    def parse(text: str) -> int:
        try:
            value = int(text.strip())
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(f"{text!r} is outside the accepted range {low} to {high}")
        return value
    parse.__name__ = "integer"
    return parse


def one_of(*values: int) -> Callable[[str], int]:
    """An integer among ``values``."""
    def parse(text: str) -> int:
        try:
            value = int(text.strip())
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
        if value not in values:
            raise argparse.ArgumentTypeError(f"{text!r} is not one of {', '.join(map(str, values))}")
        return value
    parse.__name__ = "integer"
    return parse
