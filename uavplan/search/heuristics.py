"""Distance estimates for A* on coordinate tuples (grid cells, voxels, points).

Each heuristic takes two tuples of equal length and returns a float in the same unit as
the edge weights (cells for grid graphs, metres for roadmaps).

Which heuristic is admissible (never above the true cost):

=========  ====================================================
manhattan  4-connected 2D, 6-connected 3D grids
euclidean  any grid or geometric graph with Euclidean weights
octile     8-connected 2D and 26-connected 3D grids (and fewer)
zero       always (A* then expands like Dijkstra)
=========  ====================================================
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

from uavplan.errors import InvalidInputError

Heuristic = Callable[[Sequence[float], Sequence[float]], float]

SQRT2 = math.sqrt(2.0)
SQRT3 = math.sqrt(3.0)


def manhattan(a: Sequence[float], b: Sequence[float]) -> float:
    """Sum of the absolute coordinate differences (thesis eq. 2)."""
    return float(sum(abs(x - y) for x, y in zip(a, b)))


def euclidean(a: Sequence[float], b: Sequence[float]) -> float:
    """Straight-line distance (thesis eq. 8)."""
    return math.sqrt(sum((x - y) ** 2 for x, y in zip(a, b)))


def octile(a: Sequence[float], b: Sequence[float]) -> float:
    """Exact grid distance with diagonal moves and no obstacles.

    In 2D: ``max + (sqrt 2 - 1) * min`` of the two differences. In 3D, with the
    differences sorted ``d1 >= d2 >= d3``: ``d1 + (sqrt 2 - 1) d2 + (sqrt 3 - sqrt 2) d3``
    (the 3D octile distance of the MovingAI voxel benchmarks).
    """
    d = sorted((abs(x - y) for x, y in zip(a, b)), reverse=True)
    if len(d) == 1:
        return float(d[0])
    if len(d) == 2:
        return d[0] + (SQRT2 - 1.0) * d[1]
    if len(d) == 3:
        return d[0] + (SQRT2 - 1.0) * d[1] + (SQRT3 - SQRT2) * d[2]
    raise InvalidInputError(f"octile heuristic is defined for 1 to 3 dimensions, got {len(d)}")


def zero(a: Sequence[float], b: Sequence[float]) -> float:
    """No estimate at all: A* with it is Dijkstra."""
    return 0.0


HEURISTICS: dict[str, Heuristic] = {
    "manhattan": manhattan,
    "euclidean": euclidean,
    "octile": octile,
    "zero": zero,
}


def resolve(heuristic: str | Heuristic | None) -> Heuristic:
    """Return the heuristic function for a name (or the function itself; ``None`` is zero)."""
    if heuristic is None:
        return zero
    if callable(heuristic):
        return heuristic
    try:
        return HEURISTICS[heuristic]
    except (KeyError, TypeError):
        raise InvalidInputError(
            f"unknown heuristic {heuristic!r}; choose one of {', '.join(HEURISTICS)} or pass a function"
        ) from None
