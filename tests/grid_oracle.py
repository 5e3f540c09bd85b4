"""An independent description of grid moves, written apart from uavplan.world.grid_graph.

Builds the networkx graph of a grid: 4-connected steps between free cells, and for
8-connectivity the diagonal steps whose two orthogonal neighbours are both free (the
MovingAI no-corner-cutting rule), weighted 1 and sqrt 2.
"""

from __future__ import annotations

import math

import networkx as nx
import numpy as np


def grid_nx(blocked: np.ndarray, connectivity: int) -> nx.Graph:
    rows, cols = blocked.shape
    g = nx.Graph()
    for r in range(rows):
        for c in range(cols):
            if not blocked[r, c]:
                g.add_node((r, c))
    for r, c in list(g.nodes):
        for dr, dc in ((0, 1), (1, 0)):
            if (r + dr, c + dc) in g:
                g.add_edge((r, c), (r + dr, c + dc), weight=1.0)
        if connectivity == 8:
            for dc in (-1, 1):
                q = (r + 1, c + dc)
                if q in g and (r + 1, c) in g and (r, c + dc) in g:
                    g.add_edge((r, c), q, weight=math.sqrt(2.0))
    return g


def is_legal_step(blocked: np.ndarray, a, b, connectivity: int) -> bool:
    dr, dc = b[0] - a[0], b[1] - a[1]
    if max(abs(dr), abs(dc)) != 1:
        return False
    if abs(dr) + abs(dc) == 1:
        return True
    return connectivity == 8 and not blocked[a[0] + dr, a[1]] and not blocked[a[0], a[1] + dc]
