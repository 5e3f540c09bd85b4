"""Plan a route on the roadmap of a polygon room (Reibán 2021, section VI-A, Fig. 27-30)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import networkx as nx

from uavplan.decompose.cells import CellDecomposition
from uavplan.decompose.roadmap import roadmap
from uavplan.decompose.trapezoids import vertical_decomposition
from uavplan.errors import InvalidInputError
from uavplan.search import astar, dijkstra
from uavplan.search.result import SearchResult
from uavplan.world.polygon_map import PolygonMap

Point = tuple[float, float]

ALGORITHMS = ("dijkstra", "astar")


@dataclass(frozen=True, eq=False)
class RoutePlan:
    """What :func:`plan` found.

    Attributes
    ----------
    route : tuple of (x, y)
        Waypoints from the start to the goal [map unit]; empty when the goal cannot be
        reached.
    search : SearchResult
        The search on the roadmap (nodes are points); ``search.cost`` is the route length.
    cells : CellDecomposition
        The decomposition searched.
    graph : networkx.Graph
        The roadmap with the start and the goal joined to it.
    start_cells, goal_cells : tuple of int
        The cells containing the start and the goal.
    """

    route: tuple[Point, ...]
    search: SearchResult
    cells: CellDecomposition
    graph: nx.Graph
    start_cells: tuple[int, ...]
    goal_cells: tuple[int, ...]

    @property
    def found(self) -> bool:
        return self.search.found

    @property
    def length(self) -> float:
        """Route length [map unit]; ``inf`` when no route was found."""
        return self.search.cost


def plan(polygon_map: PolygonMap, start: Sequence[float], goal: Sequence[float], *,
         algorithm: str = "dijkstra", cells: CellDecomposition | None = None) -> RoutePlan:
    """Shortest route on the roadmap from ``start`` to ``goal``.

    Decomposes the room (Algorithm 1), builds the roadmap (Algorithm 2), joins the start
    and the goal to every node of the cells that contain them (the centre and the
    boundary midpoints; straight segments, inside the convex cell) and to each other when
    they share a cell, and searches with Dijkstra (Algorithm 4, Euclidean weights, as in
    Fig. 30) or A* with the Euclidean heuristic (Algorithm 5).

    Parameters
    ----------
    polygon_map : PolygonMap
    start, goal : (x, y)
        Points of the free space [map unit]; a point on a wall or an obstacle's edge counts.
    algorithm : {"dijkstra", "astar"}
    cells : CellDecomposition, optional
        A decomposition of ``polygon_map`` already computed (to plan many routes in one room).

    Returns
    -------
    RoutePlan
        ``found=False`` (with the search's reason) when the goal is in a part of the room
        the start cannot reach.

    Raises
    ------
    PolygonError
        The start or goal is inside an obstacle (the message names it).
    InvalidInputError
        The start or goal is outside the room, or ``algorithm`` is unknown.

    Examples
    --------
    >>> from uavplan.world.polygon_map import PolygonMap
    >>> room = PolygonMap((0, 0, 200, 200), [[(40, 40), (160, 40), (100, 150)]], unit="cm")
    >>> p = plan(room, (10, 180), (180, 10))
    >>> p.found, len(p.route), round(p.length, 1)
    (True, 5, 305.1)
    """
    if algorithm not in ALGORITHMS:
        raise InvalidInputError(f"algorithm must be one of {', '.join(ALGORITHMS)}; got {algorithm!r}")
    start = polygon_map.check_free_point(start, "start")
    goal = polygon_map.check_free_point(goal, "goal")
    if cells is None:
        cells = vertical_decomposition(polygon_map)
    elif cells.polygon_map is not polygon_map:
        raise InvalidInputError("cells must be the decomposition of this polygon_map")
    graph = roadmap(cells)
    start_cells = _join(graph, cells, start, "start")
    goal_cells = _join(graph, cells, goal, "goal")
    if set(start_cells) & set(goal_cells) and start != goal:
        graph.add_edge(start, goal, weight=math.dist(start, goal))
    if algorithm == "astar":
        result = astar(graph, start, goal, "euclidean")
    else:
        result = dijkstra(graph, start, goal)
    return RoutePlan(tuple(result.path), result, cells, graph, start_cells, goal_cells)


def _join(graph: nx.Graph, cells: CellDecomposition, point: Point, role: str) -> tuple[int, ...]:
    """Add ``point`` to the roadmap, joined to every node of the cells that contain it."""
    found = tuple(cells.locate(point))
    if not found:
        # only a point on an obstacle edge that lies along a wall is in no cell
        raise InvalidInputError(f"{role} {point} {cells.polygon_map.unit} is on the boundary of the "
                                "free space where it has no width")
    graph.add_node(point, endpoint=role)
    for k in found:
        targets = [cells.cells[k].centre] + [b.midpoint for b in cells.boundaries_of(k)]
        for t in targets:
            if t != point:
                graph.add_edge(point, t, weight=math.dist(point, t))
    return found
