"""Render a scene with vedo offscreen into a PNG: ``python -m uavplan.viz._vedo_child DIR OUT.png``.

Run by :func:`uavplan.viz.voxels.render_vedo_png` in a child process, because VTK
segfaults (instead of raising) when no OpenGL library can be loaded. ``DIR`` holds
``faces.npy`` (``(n, 4, 3)`` exposed voxel faces [m]) and ``scene.json`` (routes, pads,
bounds, camera, size). Exit code 0 when the PNG was written.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np


def main(argv: list[str]) -> int:
    folder, out = Path(argv[0]), argv[1]
    import vedo

    scene = json.loads((folder / "scene.json").read_text())
    faces = np.load(folder / "faces.npy")
    actors = []
    if len(faces):
        vertices = faces.reshape(-1, 3)
        quads = np.arange(len(vertices)).reshape(-1, 4)
        actors.append(vedo.Mesh([vertices, quads.tolist()]).c(scene["obstacle"]).alpha(0.85))
    for r in scene["routes"]:
        actors.append(vedo.Line(r["points"]).lw(5).c(r["colour"]))
        actors.append(vedo.Points([r["points"][0], r["points"][-1]], r=9).c(r["colour"]))
    if scene["pads"]:
        actors.append(vedo.Points(scene["pads"], r=7).c("black"))
    lo, hi = np.asarray(scene["bounds"][0]), np.asarray(scene["bounds"][1])
    centre, extent = (lo + hi) / 2, hi - lo
    actors.append(vedo.Box(pos=centre.tolist(), length=extent[0], width=extent[1], height=extent[2])
                  .wireframe().c("#444444"))
    if scene["title"]:
        actors.append(vedo.Text2D(scene["title"], pos="top-center", s=0.9, c="black"))
    az, el = np.radians(scene["azimuth"]), np.radians(scene["elevation"])
    distance = 1.9 * float(np.linalg.norm(extent))
    position = centre + distance * np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
    camera = {"position": position.tolist(), "focal_point": centre.tolist(), "viewup": (0, 0, 1)}
    plotter = vedo.Plotter(offscreen=True, size=tuple(scene["size"]), bg="white")
    plotter.show(*actors, axes=1, camera=camera)
    plotter.screenshot(out)
    plotter.close()
    return 0 if Path(out).is_file() else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
