"""From a voxel route to the metre waypoints the drone flies (Reibán 2021, Fig. 44, Table III).

The route's first and last voxels are the pads on the floor: their waypoints sit on the
floor (height 0 above it), every other waypoint at a voxel centre. Steps in the same
direction are merged into one straight segment; an up is never merged with a down (the
original merged opposite vertical steps, a known defect).

Examples
--------
>>> from uavplan.world.voxel_map import VoxelMap
>>> room = VoxelMap.from_voxels((6, 1, 4), [], 0.5, origin=(-0.25, -0.25, 0.0))
>>> route = [(0, 0, 0), (0, 0, 1), (0, 0, 2), (1, 0, 2), (2, 0, 2), (2, 0, 1), (2, 0, 0)]
>>> route_waypoints(route, room)
((0.0, 0.0, 0.0), (0.0, 0.0, 1.25), (1.0, 0.0, 1.25), (1.0, 0.0, 0.0))
>>> polyline_length(route_waypoints(route, room))
3.5
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

Point = tuple[float, float, float]


def route_points(route: Sequence[Sequence[int]], voxel_map: Any) -> np.ndarray:
    """One point per voxel [m]: voxel centres, the two pads on the floor."""
    pts = voxel_map.centers(np.asarray(route, dtype=int).reshape(-1, 3))
    if len(pts):
        pts[0, 2] = pts[-1, 2] = voxel_map.origin[2]
    return pts


def merge_collinear(points: np.ndarray) -> np.ndarray:
    """Keep the first and last point and every point where the direction changes.

    The direction of a step is the sign of its coordinate differences, so only steps
    with exactly the same direction merge (never an up with a down).
    """
    points = np.asarray(points, dtype=float)
    if len(points) <= 2:
        return points
    direction = np.sign(np.round(np.diff(points, axis=0), 9))
    turn = np.any(direction[1:] != direction[:-1], axis=1)
    keep = np.concatenate([[True], turn, [True]])
    return points[keep]


def route_waypoints(route: Sequence[Sequence[int]], voxel_map: Any) -> tuple[Point, ...]:
    """Merged waypoints [m] of a floor-to-floor voxel route, rounded to the micrometre."""
    merged = merge_collinear(route_points(route, voxel_map))
    return tuple(tuple(round(float(c), 6) + 0.0 for c in p) for p in merged)


def polyline_length(points: Sequence[Sequence[float]]) -> float:
    """Sum of the straight segments [m]."""
    return round(sum(math.dist(a, b) for a, b in zip(points, points[1:])), 9)
