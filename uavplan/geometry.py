"""Small geometry of polylines shared by the translator and the replay.

:func:`corners` keeps the points where a polyline changes direction. It compares the
directions themselves (a cross product), unlike
:func:`uavplan.route.waypoints.merge_collinear`, which compares the signs of voxel steps
and is meant for voxel routes: here the points are any waypoints, and two segments
``(1, 1)`` and ``(1, 2)`` are not collinear.

>>> corners([(0, 0, 0), (0, 0, 0.8), (0, 0, 1.25), (1, 0, 1.25), (1, 0, 1.25), (2, 0, 1.25), (2, 1, 1.25)])
[(0.0, 0.0, 0.0), (0.0, 0.0, 1.25), (2.0, 0.0, 1.25), (2.0, 1.0, 1.25)]
>>> corners([(0, 0, 0), (1, 1, 0), (2, 3, 0)])
[(0.0, 0.0, 0.0), (1.0, 1.0, 0.0), (2.0, 3.0, 0.0)]
>>> corners([(0, 0, 1), (0, 0, 2), (0, 0, 1)])  # up then down is two segments, never one
[(0.0, 0.0, 1.0), (0.0, 0.0, 2.0), (0.0, 0.0, 1.0)]
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

Point = tuple[float, float, float]


def corners(points: Sequence[Sequence[float]], tol: float = 1e-6) -> list[Point]:
    """The first and last point and every point where the direction changes.

    Repeated points (closer than ``tol``) count once; a point is dropped when the
    segments before and after it point the same way (their cross product is below
    ``tol`` times their lengths and their dot product positive). ``tol`` is in the
    points' unit.
    """
    pts = [np.asarray(p, dtype=float) for p in points]
    out: list[np.ndarray] = []
    for p in pts:
        if out and np.linalg.norm(p - out[-1]) <= tol:
            continue
        if len(out) >= 2:
            a, b = out[-1] - out[-2], p - out[-1]
            na, nb = np.linalg.norm(a), np.linalg.norm(b)
            if np.linalg.norm(np.cross(a, b)) <= tol * max(na, nb) and float(a @ b) > 0:
                out[-1] = p
                continue
        out.append(p)
    return [tuple(round(float(c), 9) + 0.0 for c in p) for p in out]


def segment_text(a: Sequence[float], b: Sequence[float]) -> str:
    """``(0, 0, 1.25) -> (2.5, 0, 1.25) m`` for messages."""
    fmt = lambda p: "(" + ", ".join(f"{float(c):g}" for c in p) + ")"
    return f"{fmt(a)} -> {fmt(b)} m"
