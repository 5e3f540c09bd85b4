"""The roadmap through cell centres and boundary midpoints (Reibán 2021, Algorithm 2, Fig. 5 and 29)."""

from __future__ import annotations

import math

import networkx as nx

from uavplan.decompose.cells import CellDecomposition


def roadmap(cells: CellDecomposition) -> nx.Graph:
    """Connect each cell's centre to the midpoints of the boundaries it shares.

    Reibán 2021, Algorithm 2: mark the centre of every trapezoid and the midpoint of every
    boundary between two adjacent trapezoids; join each centre to the midpoints of its
    boundaries. Every edge lies inside one (convex) cell, so it is collision-free.

    Parameters
    ----------
    cells : CellDecomposition
        From :func:`uavplan.decompose.vertical_decomposition`.

    Returns
    -------
    networkx.Graph
        Nodes are the points ``(x, y)`` [map unit], with attributes ``kind`` (``"centre"``
        or ``"boundary"``) and ``cell`` (the cell index, for a centre) or ``boundary`` and
        ``cells`` (the boundary index and its two cells). Edge attribute ``weight``: the
        Euclidean length [map unit] (thesis eq. 8). A cell with no neighbour is a node
        with no edge.

    Examples
    --------
    >>> from uavplan.world.polygon_map import PolygonMap
    >>> from uavplan.decompose import vertical_decomposition
    >>> g = roadmap(vertical_decomposition(PolygonMap((0, 0, 4, 4), [[(1, 1), (3, 1), (2, 3)]])))
    >>> g.number_of_nodes(), g.number_of_edges()
    (10, 10)
    >>> g.nodes[(1.0, 2.5)]
    {'kind': 'boundary', 'boundary': 1, 'cells': (0, 2)}
    """
    g = nx.Graph()
    centres = [c.centre for c in cells.cells]
    for c, p in zip(cells.cells, centres):
        g.add_node(p, kind="centre", cell=c.index)
    for b in cells.boundaries:
        m = b.midpoint
        g.add_node(m, kind="boundary", boundary=b.index, cells=(b.left, b.right))
        for k in (b.left, b.right):
            g.add_edge(centres[k], m, weight=math.dist(centres[k], m))
    return g
