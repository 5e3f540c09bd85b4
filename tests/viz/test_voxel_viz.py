"""3D figures: the voxel faces drawn, the routes drawn, vedo offscreen or the matplotlib fallback."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

pytest.importorskip("matplotlib")

from mpl_toolkits.mplot3d.art3d import Poly3DCollection

from uavplan.data import data_dir
from uavplan.fleet import plan_fleet
from uavplan.viz import voxels as vz
from uavplan.world.rooms import Room
from uavplan.world.voxel_map import VoxelMap


@pytest.mark.parametrize("seed", range(5))
def test_voxel_faces_are_the_faces_between_occupied_and_free(seed):
    blocked = np.random.default_rng(seed).random((5, 4, 3)) < 0.4
    expected = set()
    for idx in map(tuple, np.argwhere(blocked)):
        for axis, side in itertools.product(range(3), (-1, 1)):
            other = list(idx)
            other[axis] += side
            if not (0 <= other[axis] < blocked.shape[axis]) or not blocked[tuple(other)]:
                lo = np.array(idx, float)
                lo[axis] += 1 if side > 0 else 0
                expected.add((axis, *lo))
    faces = vz.voxel_faces(blocked, 0.5, (1.0, 2.0, 0.0))
    found = set()
    for quad in faces:
        cells = (quad - (1.0, 2.0, 0.0)) / 0.5
        axis = int(np.flatnonzero(np.ptp(cells, axis=0) == 0)[0])  # the face is flat along one axis
        assert sorted(np.ptp(cells, axis=0).tolist()) == [0.0, 1.0, 1.0]
        found.add((axis, *cells.min(axis=0)))
    assert found == expected and len(faces) == len(expected)


def test_plot_voxel_room_draws_obstacles_and_routes():
    room = Room.load(data_dir() / "environments" / "thesis-1.json")
    report = plan_fleet(room.voxel_map, room.drones, "thesis")
    ax = vz.plot_voxel_room(room.voxel_map, report, pads=vz.pads_of(room.drones), title="Fig. 45")
    ax.figure.canvas.draw()  # 3D polygons are projected when drawn
    collections = [c for c in ax.collections if isinstance(c, Poly3DCollection)]
    assert len(collections) == 1
    assert len(collections[0].get_paths()) == len(vz.voxel_faces(room.voxel_map.blocked))
    lines = [line for line in ax.get_lines() if line.get_label().startswith("drone")]
    assert [line.get_label() for line in lines] == ["drone 1", "drone 2", "drone 3", "drone 4"]
    for line, plan in zip(lines, report.plans.values()):
        x, y, z = line.get_data_3d()
        assert np.allclose(np.column_stack([x, y, z]), plan.waypoints_m)
    assert ax.get_title() == "Fig. 45"


def test_routes_as_voxels_or_metres():
    vm = VoxelMap(np.zeros((3, 3, 3), bool), 0.5)
    lines = vz.route_lines({"v": [(0, 0, 0), (0, 0, 1), (1, 0, 1), (1, 0, 0)],
                            "m": np.array([[0.0, 0.0, 0.0], [1.0, 1.0, 1.0]])}, vm)
    assert np.allclose(lines["v"], [[0.25, 0.25, 0.0], [0.25, 0.25, 0.75], [0.75, 0.25, 0.75], [0.75, 0.25, 0.0]])
    assert np.allclose(lines["m"], [[0, 0, 0], [1, 1, 1]])


@pytest.mark.parametrize("connectivity", [6, 18, 26])
def test_neighbour_figure(connectivity):
    neighbours = vz.neighbour_voxels(connectivity)
    assert len(neighbours) == len(set(neighbours)) == connectivity and (1, 1, 1) not in neighbours
    assert all(max(abs(c - 1) for c in v) == 1 for v in neighbours)
    ax = vz.plot_neighbours(connectivity)
    assert len([c for c in ax.collections if isinstance(c, Poly3DCollection)]) == 2


def test_render_room_falls_back_to_matplotlib(monkeypatch):
    vm = Room.load(data_dir() / "environments" / "thesis-2.json").voxel_map
    fig = vz.render_room(vm, backend="matplotlib")
    assert fig.uavplan_backend == "matplotlib"
    monkeypatch.setattr(vz, "gl_window", lambda: None)
    vz.vedo_usable.cache_clear()
    try:
        assert vz.render_room(vm, backend="vedo").uavplan_backend == "matplotlib"
    finally:
        vz.vedo_usable.cache_clear()
    with pytest.raises(ValueError, match="backend"):
        vz.render_room(vm, backend="opengl")


def test_vedo_renders_a_png_offscreen(tmp_path):
    if not vz.vedo_usable():
        pytest.skip("vedo or a GL library (EGL, OSMesa) is not installed here; the fallback is tested above")
    import matplotlib.pyplot as plt

    room = Room.load(data_dir() / "environments" / "thesis-3.json")
    report = plan_fleet(room.voxel_map, room.drones, "thesis")
    out = tmp_path / "room.png"
    assert vz.render_vedo_png(room.voxel_map, report, out, pads=vz.pads_of(room.drones), size=(320, 240))
    image = plt.imread(out)
    assert image.shape[:2] == (240, 320)
    red = (image[..., 0] > 0.7) & (image[..., 1] < 0.3) & (image[..., 2] < 0.3)
    assert red.sum() > 50  # drone 1's route is drawn in red
