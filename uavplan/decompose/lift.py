"""A planar route flown at one height (Reibán 2021, section VI-A, Fig. 31)."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from uavplan.errors import InvalidInputError


def lift(route: Sequence[Sequence[float]], height: float) -> np.ndarray:
    """The 2D route as 3D waypoints at a constant ``height``.

    Reibán 2021, Fig. 31: the obstacles are extruded along z and the route is flown at
    one height (1 m in the thesis), at or above the minimum for safe flight. As the thesis
    notes, such a route stays in one plane and keeps the sharp turns of the 2D route.

    Parameters
    ----------
    route : sequence of (x, y)
        Waypoints [map unit], e.g. ``plan(...).route``.
    height : float
        Flight height above the floor, in the same unit as the route; must be positive.

    Returns
    -------
    numpy.ndarray, shape (len(route), 3)
        ``(x, y, height)`` per waypoint.

    Examples
    --------
    >>> lift([(0.1, 1.8), (1.8, 0.1)], 1.0)
    array([[0.1, 1.8, 1. ],
           [1.8, 0.1, 1. ]])
    """
    try:
        h = float(height)
    except (TypeError, ValueError):
        raise InvalidInputError(f"height must be a number; got {height!r}") from None
    if not (math.isfinite(h) and h > 0):
        raise InvalidInputError(f"height must be a positive finite number; got {height!r}")
    pts = np.asarray(route, dtype=float)
    if pts.size == 0:
        return np.empty((0, 3))
    if pts.ndim != 2 or pts.shape[1] != 2 or not np.isfinite(pts).all():
        raise InvalidInputError(f"route must be a sequence of finite (x, y) points; got shape {pts.shape}")
    return np.column_stack([pts, np.full(len(pts), h)])
