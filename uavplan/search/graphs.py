"""Graphs as the searches see them: a ``neighbours(node)`` function with edge weights.

The reference searches accept any of

* an object with a ``neighbours(node)`` method yielding ``(neighbour, weight)`` pairs
  (for example :class:`uavplan.world.grid_graph.GridGraph`),
* a plain function ``node -> iterable of (neighbour, weight)``,
* a :class:`networkx.Graph` (weights from an edge attribute, default ``"weight"``).

An object may also offer ``check_node(node, role)`` (raise a clear error for a node that
cannot be a start or goal) and ``distance_view(values)`` (turn the dict of distances into
the form users expect, such as an array of the grid's shape).
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Iterable
from typing import Any, Protocol

import networkx as nx

from uavplan.errors import InvalidInputError

Node = Hashable
NeighboursFn = Callable[[Node], Iterable[tuple[Node, float]]]


class Graph(Protocol):
    """Anything with a ``neighbours`` method; see the module docstring."""

    def neighbours(self, node: Node) -> Iterable[tuple[Node, float]]: ...


class FunctionGraph:
    """Wrap a neighbours function so that it behaves as a :class:`Graph`."""

    def __init__(self, neighbours: NeighboursFn) -> None:
        self._fn = neighbours

    def neighbours(self, node: Node) -> Iterable[tuple[Node, float]]:
        return self._fn(node)

    def check_node(self, node: Node, role: str) -> None:
        """Any hashable node is accepted: a function graph has no list of nodes."""
        hash(node)

    def distance_view(self, values: dict) -> dict:
        return values


class NetworkxGraph:
    """A :class:`networkx.Graph` (or DiGraph) seen through its edge-weight attribute.

    Parameters
    ----------
    graph : networkx.Graph
    weight : str
        Edge attribute holding the weight; a missing attribute counts as 1.
    """

    def __init__(self, graph: nx.Graph, weight: str = "weight") -> None:
        self.graph = graph
        self.weight = weight

    def neighbours(self, node: Node) -> Iterable[tuple[Node, float]]:
        for other, data in self.graph.adj[node].items():
            yield other, data.get(self.weight, 1.0)

    def check_node(self, node: Node, role: str) -> None:
        if node not in self.graph:
            raise InvalidInputError(f"{role} node {node!r} is not in the graph")

    def distance_view(self, values: dict) -> dict:
        return values


def as_graph(graph: Any) -> Any:
    """Return ``graph`` as an object with ``neighbours``, ``check_node`` and ``distance_view``."""
    if isinstance(graph, nx.Graph):
        return NetworkxGraph(graph)
    if hasattr(graph, "neighbours"):
        return graph
    if callable(graph):
        return FunctionGraph(graph)
    raise InvalidInputError(
        f"graph must be a networkx graph, an object with neighbours(), or a function; "
        f"got {type(graph).__name__}"
    )


def check_weight(node: Node, neighbour: Node, weight: float) -> float:
    """Return ``weight`` as a float, or raise naming the edge if it is negative or not a number."""
    try:
        w = float(weight)
    except (TypeError, ValueError):
        raise InvalidInputError(
            f"edge {node!r} -> {neighbour!r} has a weight that is not a number: {weight!r}"
        ) from None
    if not w >= 0.0:  # also catches NaN
        raise InvalidInputError(f"edge {node!r} -> {neighbour!r} has a negative weight {w}")
    return w


def check_endpoints(g: Any, start: Node, goal: Node) -> None:
    """Let the graph reject a start or goal it cannot use (outside, blocked, unknown)."""
    check = getattr(g, "check_node", None)
    if check is not None:
        check(start, "start")
        check(goal, "goal")


def view(g: Any, values: dict) -> Any:
    """The graph's preferred form of a node -> value dict (an array for grids)."""
    fn = getattr(g, "distance_view", None)
    return fn(values) if fn is not None else values


def walk_back(parent: dict, goal: Node) -> list:
    """The path from the root of ``parent`` (the node that is its own parent) to ``goal``.

    Reibán 2021, Function 1: follow the parents from the goal and insert each at the front.
    """
    path = [goal]
    node = goal
    while parent[node] != node:
        node = parent[node]
        path.append(node)
    path.reverse()
    return path
