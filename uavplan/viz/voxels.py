"""3D figures of voxel rooms, routes and searches (Reibán 2021, Fig. 40-46).

Two ways to draw, the same picture:

* **vedo** (VTK) renders offscreen to a PNG, headless. VTK crashes the whole process
  (segfault) when no OpenGL library is present, so the rendering runs in a child
  process (``python -m uavplan.viz._vedo_child``); when vedo is missing, no EGL/OSMesa/X
  library is found, or the child fails, the figure falls back to matplotlib.
* **matplotlib** (``mplot3d``): the exposed faces of the occupied voxels as one
  ``Poly3DCollection``, routes as lines. Always available with the ``viz`` extra.

:func:`render_room` returns a matplotlib ``Figure`` either way (the vedo PNG shown in
it), so notebooks save it with :func:`uavplan.viz.figures.save_figure`. The environment
variable ``UAVPLAN_VIZ3D`` (``auto``, ``vedo`` or ``matplotlib``) sets the default
backend. Routes may be given as a :class:`~uavplan.fleet.PlanReport`, a dict of
:class:`~uavplan.fleet.DronePlan`, or a dict of id -> points: an integer ``(n, 3)``
array is a voxel route (drawn through voxel centres, ending on the floor), a float one
is a list of waypoints [m].
"""

from __future__ import annotations

import ctypes.util
import functools
import itertools
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

OBSTACLE = "#8c8c8c"
ROUTE_COLOURS = ["#d62728", "#1f77b4", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf"]


# -- geometry shared by both backends ----------------------------------------------------------------
def voxel_faces(blocked: np.ndarray, voxel_size: float = 1.0, origin=(0.0, 0.0, 0.0)) -> np.ndarray:
    """Exposed square faces of the occupied voxels, as an ``(n, 4, 3)`` array of corners [m].

    A face is exposed when the voxel on its other side is free or outside the room; so a
    block of voxels is drawn as its outer surface only.

    >>> voxel_faces(np.ones((1, 1, 1), bool)).shape
    (6, 4, 3)
    >>> voxel_faces(np.ones((2, 1, 1), bool)).shape  # the shared face is hidden
    (10, 4, 3)
    """
    blocked = np.asarray(blocked, dtype=bool)
    padded = np.pad(blocked, 1)
    quads = []
    for axis in range(3):
        for side in (-1, 1):
            neighbour = np.roll(padded, -side, axis=axis)[1:-1, 1:-1, 1:-1]
            idx = np.argwhere(blocked & ~neighbour).astype(float)
            if not len(idx):
                continue
            u, w = [a for a in range(3) if a != axis]
            base = idx.copy()
            base[:, axis] += 1.0 if side > 0 else 0.0
            corners = []
            for du, dw in ((0, 0), (1, 0), (1, 1), (0, 1)):
                c = base.copy()
                c[:, u] += du
                c[:, w] += dw
                corners.append(c)
            quads.append(np.stack(corners, axis=1))
    if not quads:
        return np.zeros((0, 4, 3))
    return np.asarray(origin, dtype=float) + np.concatenate(quads) * voxel_size


def route_lines(routes: Any, voxel_map: Any) -> dict:
    """id -> ``(n, 3)`` points [m] for the accepted kinds of ``routes`` (see the module notes)."""
    from uavplan.route.waypoints import route_points

    if routes is None:
        return {}
    if hasattr(routes, "plans"):  # a PlanReport
        routes = routes.plans
    elif not isinstance(routes, dict):
        routes = dict(enumerate(routes, start=1))
    out = {}
    for k, r in routes.items():
        if hasattr(r, "waypoints_m"):
            out[k] = np.asarray(r.waypoints_m, dtype=float)
            continue
        r = getattr(r, "route", getattr(r, "path", r))
        arr = np.asarray(r)
        if not len(arr):
            continue
        out[k] = route_points(arr, voxel_map) if np.issubdtype(arr.dtype, np.integer) else arr.astype(float)
    return out


def _pads(pads: Any, voxel_map: Any) -> np.ndarray:
    """Pad cells ``(i, j)`` -> floor points [m]."""
    if pads is None:
        return np.zeros((0, 3))
    cells = np.asarray([tuple(p)[:2] for p in pads], dtype=float).reshape(-1, 2)
    v, (ox, oy, oz) = voxel_map.voxel_size, voxel_map.origin
    return np.column_stack([ox + (cells[:, 0] + 0.5) * v, oy + (cells[:, 1] + 0.5) * v, np.full(len(cells), oz)])


def _label(key: Any) -> str:
    """``drone 3`` for a drone id, the text itself for a string label such as ``"plain A*"``."""
    return key if isinstance(key, str) and not key.isdigit() else f"drone {key}"


def _colour(n: int) -> str:
    return ROUTE_COLOURS[n % len(ROUTE_COLOURS)]


# -- matplotlib ----------------------------------------------------------------------------------------
def plot_voxel_room(voxel_map: Any, routes: Any = None, *, ax=None, pads=None, points=None, title: str | None = None,
                    highlight=None, elev: float = 25, azim: float = -60, labels: bool = True):
    """Draw the occupied voxels and routes with matplotlib (Fig. 40, 44-46).

    Parameters
    ----------
    voxel_map : VoxelMap
    routes : see the module notes, optional
    ax : mpl_toolkits.mplot3d.Axes3D, optional
    pads : iterable of (i, j), optional
        Floor pads to mark.
    points : dict label -> (n, 3) array [m], optional
        Extra markers (e.g. the voxels a search expanded).
    highlight : iterable of (i, j, k), optional
        Voxels drawn as translucent boxes (e.g. a voxel and its neighbours, Fig. 41).

    Returns
    -------
    Axes3D
    """
    import matplotlib.pyplot as plt
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    if ax is None:
        fig = plt.figure(figsize=(7, 5.5))
        ax = fig.add_subplot(projection="3d")
    faces = voxel_faces(voxel_map.blocked, voxel_map.voxel_size, voxel_map.origin)
    if len(faces):
        edges = 0.2 if len(faces) < 3000 else 0.0  # edges would paint a large room solid grey
        ax.add_collection3d(Poly3DCollection(faces, facecolor=OBSTACLE, edgecolor="#555555", linewidth=edges,
                                             alpha=0.55))
    if highlight is not None:
        cells = np.zeros(voxel_map.shape, bool)
        for c in highlight:
            cells[tuple(c)] = True
        hl = voxel_faces(cells, voxel_map.voxel_size, voxel_map.origin)
        ax.add_collection3d(Poly3DCollection(hl, facecolor="#9ecae1", edgecolor="#3182bd", linewidth=0.4, alpha=0.3))
    lines = route_lines(routes, voxel_map)
    for n, (k, pts) in enumerate(lines.items()):
        label = _label(k) if len(lines) <= 10 else None
        ax.plot(pts[:, 0], pts[:, 1], pts[:, 2], color=_colour(n), linewidth=2.2, label=label)
        ax.scatter(*pts[[0, -1]].T, color=_colour(n), s=18)
    pad_pts = _pads(pads, voxel_map)
    if len(pad_pts):
        ax.scatter(*pad_pts.T, marker="s", color="black", s=14, label="pads")
    for n, (label, pts) in enumerate((points or {}).items()):
        pts = np.asarray(pts, dtype=float).reshape(-1, 3)
        ax.scatter(*pts.T, s=8, alpha=0.6, color=["#fdae6b", "#9ecae1", "#a1d99b"][n % 3], label=label)
    lo = np.asarray(voxel_map.origin)
    hi = lo + np.asarray(voxel_map.size_m)
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(lo[2], hi[2])
    ax.set_box_aspect(tuple(np.maximum(hi - lo, 1e-9)))
    ax.view_init(elev=elev, azim=azim)
    if labels:
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_zlabel("z [m]")
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="upper left", fontsize=7)
    if title:
        ax.set_title(title)
    return ax


def neighbour_voxels(connectivity: int, centre=(1, 1, 1)) -> list[tuple[int, int, int]]:
    """The neighbours of ``centre`` for 6, 18 or 26 moves (Fig. 41), in the searches' order."""
    from uavplan.world.grid_graph import neighbour_offsets

    return [tuple(c + o for c, o in zip(centre, off)) for off in neighbour_offsets(3, connectivity)]


def plot_neighbours(connectivity: int = 6, ax=None, title: str | None = None):
    """A voxel (dark) and its 6, 18 or 26 neighbours (light), as in Fig. 41."""
    from uavplan.world.voxel_map import VoxelMap

    centre = np.zeros((3, 3, 3), bool)
    centre[1, 1, 1] = True
    vm = VoxelMap(centre, 1.0)
    ax = plot_voxel_room(vm, ax=ax, highlight=neighbour_voxels(connectivity), labels=False,
                         title=title or f"{connectivity} neighbours")
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_ticklabels([])
    return ax


# -- vedo ------------------------------------------------------------------------------------------
def gl_window() -> str | None:
    """The VTK render window class to use headless, or None when no GL library is found."""
    if os.environ.get("VTK_DEFAULT_OPENGL_WINDOW"):
        return os.environ["VTK_DEFAULT_OPENGL_WINDOW"]
    if ctypes.util.find_library("EGL"):
        return "vtkEGLRenderWindow"
    if ctypes.util.find_library("OSMesa"):
        return "vtkOSOpenGLRenderWindow"
    if os.environ.get("DISPLAY") and ctypes.util.find_library("GL"):
        return "vtkXOpenGLRenderWindow"
    return None


@functools.lru_cache(maxsize=1)
def vedo_usable() -> bool:
    """Whether vedo is installed and a GL library for offscreen rendering is found."""
    import importlib.util

    return importlib.util.find_spec("vedo") is not None and gl_window() is not None


def render_vedo_png(voxel_map: Any, routes: Any, out: str | Path, *, pads=None, title: str | None = None,
                    size=(900, 650), azimuth: float = -60, elevation: float = 30, timeout: float = 120) -> bool:
    """Render the room with vedo into ``out`` (PNG) in a child process; False if that failed.

    The camera looks at the room's centre from ``azimuth`` degrees (from +x towards +y)
    and ``elevation`` degrees above the horizontal.
    """
    if not vedo_usable():
        return False
    faces = voxel_faces(voxel_map.blocked, voxel_map.voxel_size, voxel_map.origin)
    lines = route_lines(routes, voxel_map)
    lo = np.asarray(voxel_map.origin)
    scene = {
        "size": list(size), "title": title or "", "azimuth": azimuth, "elevation": elevation,
        "bounds": [lo.tolist(), (lo + np.asarray(voxel_map.size_m)).tolist()],
        "routes": [{"label": _label(k), "colour": _colour(n), "points": pts.tolist()}
                   for n, (k, pts) in enumerate(lines.items())],
        "pads": _pads(pads, voxel_map).tolist(), "obstacle": OBSTACLE,
    }
    with tempfile.TemporaryDirectory(prefix="uavplan-vedo-") as tmp:
        np.save(Path(tmp) / "faces.npy", faces)
        (Path(tmp) / "scene.json").write_text(json.dumps(scene))
        env = dict(os.environ, VTK_DEFAULT_OPENGL_WINDOW=gl_window() or "")
        try:
            done = subprocess.run([sys.executable, "-m", "uavplan.viz._vedo_child", tmp, str(out)], env=env,
                                  capture_output=True, timeout=timeout, check=False)
        except subprocess.TimeoutExpired:
            return False
    return done.returncode == 0 and Path(out).is_file()


def render_room(voxel_map: Any, routes: Any = None, *, pads=None, title: str | None = None, backend: str | None = None,
                size=(900, 650)):
    """A 3D figure of the room and its routes: vedo offscreen when usable, else matplotlib.

    Parameters
    ----------
    backend : {"auto", "vedo", "matplotlib"}, optional
        Default: ``$UAVPLAN_VIZ3D`` or ``"auto"``. ``"vedo"`` still falls back to
        matplotlib when vedo cannot render here.

    Returns
    -------
    matplotlib.figure.Figure
        With ``fig.uavplan_backend`` set to the backend that drew it.
    """
    import matplotlib.pyplot as plt

    backend = backend or os.environ.get("UAVPLAN_VIZ3D", "auto")
    if backend not in ("auto", "vedo", "matplotlib"):
        raise ValueError(f"backend must be auto, vedo or matplotlib, got {backend!r}")
    if backend != "matplotlib":
        with tempfile.TemporaryDirectory(prefix="uavplan-png-") as tmp:
            png = Path(tmp) / "room.png"
            if render_vedo_png(voxel_map, routes, png, pads=pads, title=title, size=size):
                image = plt.imread(png)
                fig = plt.figure(figsize=(size[0] / 100, size[1] / 100))
                ax = fig.add_axes((0, 0, 1, 1))
                ax.imshow(image)
                ax.set_axis_off()
                fig.uavplan_backend = "vedo"
                return fig
    ax = plot_voxel_room(voxel_map, routes, pads=pads, title=title)
    ax.figure.uavplan_backend = "matplotlib"
    return ax.figure


def pads_of(drones: Any) -> list:
    """All start and goal pads of a list of drones (DroneTask or anything with those attributes)."""
    return list(itertools.chain.from_iterable((d.start_cell, d.goal_cell) for d in drones))
