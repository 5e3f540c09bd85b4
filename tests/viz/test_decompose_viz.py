"""The decomposition figures draw what the data say (headless, Agg)."""

from __future__ import annotations

import numpy as np
import pytest

from uavplan.decompose import lift, plan, roadmap, vertical_decomposition
from uavplan.world.polygon_map import PolygonMap

pytest.importorskip("matplotlib")

ROOM = PolygonMap((0, 0, 200, 200), [[(40, 40), (160, 40), (100, 150)], [(0, 170), (30, 160), (20, 200)]],
                  unit="cm", names=("table", ""))


def test_cells_roadmap_and_route_figures():
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection, PolyCollection

    from uavplan.viz.decomposition import plot_cells, plot_map, plot_roadmap, plot_route

    cells = vertical_decomposition(ROOM)
    ax = plot_cells(cells, title="cells")
    polys = [c for c in ax.collections if isinstance(c, PolyCollection)][0]
    drawn = [p.vertices[:4] for p in polys.get_paths()]
    assert len(drawn) == len(cells.cells)
    assert all(np.allclose(d, c.corners) for d, c in zip(drawn, cells.cells))
    assert sorted(t.get_text() for t in ax.texts) == sorted(str(i) for i in range(len(cells.cells)))
    assert ax.get_title() == "cells" and ax.get_xlabel() == "x [cm]"

    g = roadmap(cells)
    ax = plot_roadmap(g, cells=cells)
    lines = [c for c in ax.collections if isinstance(c, LineCollection)][0]
    assert len(lines.get_segments()) == g.number_of_edges()

    route = plan(ROOM, (10, 150), (180, 10)).route
    ax = plot_route(route, polygon_map=ROOM)
    assert np.allclose(ax.lines[0].get_xydata(), route)

    ax = plot_map(ROOM, names=True, start=(10, 150), goal=(180, 10))
    assert sorted(t.get_text() for t in ax.texts) == ["1", "table"]
    plt.close("all")


def test_route_3d_extrudes_every_obstacle():
    import matplotlib.pyplot as plt

    from uavplan.viz.decomposition import plot_lifted_route

    waypoints = lift(plan(ROOM, (10, 150), (180, 10)).route, 100)
    ax = plot_lifted_route(ROOM, waypoints, obstacle_height=150)
    ax.figure.canvas.draw()  # a 3D collection has its (projected) paths once drawn
    faces = ax.collections[0]
    assert len(faces.get_paths()) == sum(2 + len(vs) for vs in ROOM.obstacles)  # floor, top, walls
    x, y, z = ax.lines[0].get_data_3d()
    assert np.allclose(z, 100) and np.allclose(np.column_stack([x, y]), waypoints[:, :2])
    assert ax.get_zlim() == (0, 150)
    plt.close("all")
