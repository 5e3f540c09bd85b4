"""A polygonal room: a rectangular workspace with simple polygon obstacles (Reibán 2021, Fig. 27).

The map the vertical cell decomposition works on (:mod:`uavplan.decompose`). Coordinates
are in one unit for the whole map, named in the ``unit`` field (``"m"``, ``"cm"`` or
``"mm"``); :meth:`PolygonMap.to_unit` converts.

Rules a map must keep (checked when it is built, each failure names the polygon and vertex):

* the workspace is a rectangle ``(xmin, ymin, xmax, ymax)`` with positive width and height;
* every obstacle is a simple polygon (at least three vertices, no crossing or touching
  edges, non-zero area), given clockwise or counter-clockwise, convex or not; a closing
  vertex equal to the first is dropped; collinear vertices are allowed;
* every obstacle lies inside the workspace; it may touch the walls (a vertex or a whole
  edge on the boundary);
* obstacles neither overlap **nor touch** each other. A point or an edge shared by two
  obstacles is a gap of zero width that no drone can pass, so nothing is lost by joining
  them into one polygon (``shapely.union_all``), and keeping obstacles apart means that
  the sweep never has to order two edges that meet outside their own polygon.

JSON (``format`` ``"uavplan.polygon-map"``)::

    {"format": "uavplan.polygon-map", "version": 1, "unit": "cm",
     "workspace": [0, 0, 200, 200],
     "obstacles": [{"name": "desk", "vertices": [[40, 60], [90, 60], [90, 100]]}, ...]}

An obstacle may also be written as a bare list of vertices.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from uavplan.errors import InvalidInputError, MapFormatError
from uavplan.validation import atomic_write_text, check_schema, read_json_file
from uavplan.world.json_format import check_format
from uavplan.world.schemas import POLYGON_MAP_SCHEMA

FORMAT = "uavplan.polygon-map"
UNITS: dict[str, float] = {"m": 1.0, "cm": 0.01, "mm": 0.001}
"""Length of one unit of each supported map unit [m]."""

Point = tuple[float, float]


class PolygonError(InvalidInputError):
    """A polygon of a map is not acceptable; ``polygon`` and ``vertex`` say which (0-based).

    ``polygon`` is the obstacle's index (``None`` for the workspace or a point), ``vertex``
    the index of the vertex (or of the edge starting at that vertex) where the problem is.
    """

    def __init__(self, message: str, polygon: int | None = None, vertex: int | None = None,
                 other: int | None = None) -> None:
        super().__init__(message)
        self.polygon = polygon
        self.vertex = vertex
        self.other = other


def _fmt(p: Sequence[float]) -> str:
    return f"({p[0]:g}, {p[1]:g})"


@dataclass(frozen=True, eq=False)
class PolygonMap:
    """A rectangular room with polygon obstacles.

    Parameters
    ----------
    workspace : (xmin, ymin, xmax, ymax)
        The room, in ``unit``.
    obstacles : sequence of vertex sequences
        Each obstacle a simple polygon ``[(x, y), ...]`` in ``unit``, in either order.
    unit : {"m", "cm", "mm"}
        Unit of every coordinate of the map.
    names : sequence of str, optional
        One name per obstacle, used in error messages and figures.

    Raises
    ------
    PolygonError
        A self-intersecting, degenerate, overlapping, touching or out-of-room obstacle;
        the message names the polygon and the vertex.
    InvalidInputError
        A bad workspace, unit or list of names.

    Examples
    --------
    >>> room = PolygonMap((0, 0, 200, 200), [[(50, 50), (150, 50), (100, 120)]], unit="cm")
    >>> room.n_vertices, room.free_area()
    (3, 36500.0)
    >>> room.to_unit("m").workspace
    (0.0, 0.0, 2.0, 2.0)
    """

    workspace: tuple[float, float, float, float]
    obstacles: tuple[tuple[Point, ...], ...] = ()
    unit: str = "m"
    names: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if self.unit not in UNITS:
            raise InvalidInputError(f"unit must be one of {', '.join(UNITS)}; got {self.unit!r}")
        object.__setattr__(self, "workspace", _check_workspace(self.workspace, self.unit))
        names = tuple(str(n) for n in self.names)
        obstacles = tuple(self.obstacles)
        if names and len(names) != len(obstacles):
            raise InvalidInputError(f"names has {len(names)} entries for {len(obstacles)} obstacles")
        object.__setattr__(self, "names", names)
        object.__setattr__(self, "obstacles",
                           tuple(self._check_polygon(i, vs) for i, vs in enumerate(obstacles)))
        self._check_apart()

    # -- description -----------------------------------------------------------------------
    def label(self, i: int) -> str:
        """``"obstacle 2"``, or ``"obstacle 2 ('desk')"`` when it has a name."""
        return f"obstacle {i} ({self.names[i]!r})" if self.names and self.names[i] else f"obstacle {i}"

    @property
    def n_vertices(self) -> int:
        """Total number of obstacle vertices (the n of the decomposition's O(n log n))."""
        return sum(len(vs) for vs in self.obstacles)

    @property
    def width(self) -> float:
        return self.workspace[2] - self.workspace[0]

    @property
    def height(self) -> float:
        return self.workspace[3] - self.workspace[1]

    def __repr__(self) -> str:
        return (f"PolygonMap(workspace={self.workspace}, {len(self.obstacles)} obstacles, "
                f"{self.n_vertices} vertices, unit={self.unit!r})")

    # -- geometry (shapely) --------------------------------------------------------------------
    def obstacle_polygons(self) -> list:
        """The obstacles as :class:`shapely.Polygon` objects."""
        from shapely.geometry import Polygon

        return [Polygon(vs) for vs in self.obstacles]

    def free_space(self):
        """The free space (workspace minus obstacles) as a shapely geometry."""
        import shapely
        from shapely.geometry import box

        ws = box(*self.workspace)
        if not self.obstacles:
            return ws
        return ws.difference(shapely.union_all(self.obstacle_polygons()))

    def free_area(self) -> float:
        """Area of the free space [unit squared]."""
        return float(self.free_space().area)

    def check_free_point(self, point: Sequence[float], role: str = "point") -> Point:
        """Return ``point`` as a float pair, or raise if it is outside the room or inside an obstacle.

        A point on a wall or on an obstacle's edge counts as free (it is in the closure of
        the free space). ``role`` ("start", "goal") goes into the message.
        """
        try:
            x, y = (float(v) for v in point)
        except (TypeError, ValueError):
            raise InvalidInputError(f"{role} must be a point (x, y); got {point!r}") from None
        if not (math.isfinite(x) and math.isfinite(y)):
            raise InvalidInputError(f"{role} {_fmt((x, y))} is not a finite point")
        xmin, ymin, xmax, ymax = self.workspace
        if not (xmin <= x <= xmax and ymin <= y <= ymax):
            raise InvalidInputError(
                f"{role} {_fmt((x, y))} {self.unit} is outside the room "
                f"[{xmin:g}, {xmax:g}] x [{ymin:g}, {ymax:g}] {self.unit}")
        import shapely

        polys = self.obstacle_polygons()
        for i, poly in enumerate(polys):
            if shapely.contains_xy(poly, x, y):  # interior only: the boundary is free
                raise PolygonError(f"{role} {_fmt((x, y))} {self.unit} is inside {self.label(i)}", polygon=i)
        return (x, y)

    # -- units and JSON -----------------------------------------------------------------------
    def to_unit(self, unit: str) -> PolygonMap:
        """The same map with every coordinate converted to ``unit``."""
        if unit not in UNITS:
            raise InvalidInputError(f"unit must be one of {', '.join(UNITS)}; got {unit!r}")
        k = UNITS[self.unit] / UNITS[unit]
        return PolygonMap(tuple(v * k for v in self.workspace),
                          [[(x * k, y * k) for x, y in vs] for vs in self.obstacles], unit, self.names)

    def to_dict(self) -> dict:
        obstacles = []
        for i, vs in enumerate(self.obstacles):
            entry: dict[str, Any] = {"vertices": [list(v) for v in vs]}
            if self.names and self.names[i]:
                entry = {"name": self.names[i], **entry}
            obstacles.append(entry)
        return {"format": FORMAT, "version": 1, "unit": self.unit,
                "workspace": list(self.workspace), "obstacles": obstacles}

    def to_json(self, path: str | Path) -> None:
        """Write the map as JSON (see the module docstring for the format)."""
        atomic_write_text(path, json.dumps(self.to_dict(), indent=1) + "\n")

    @classmethod
    def from_dict(cls, data: Any, source: str | None = None) -> PolygonMap:
        """Build a map from the dict of :meth:`to_dict`; errors name ``source`` and the field."""
        check_format(data, FORMAT, None, source)
        check_schema(data, POLYGON_MAP_SCHEMA, source)
        unit = data.get("unit", "m")
        if unit not in UNITS:
            raise MapFormatError(f"must be one of {', '.join(UNITS)}; got {unit!r}", source, "unit")
        ws = data.get("workspace")
        if not (isinstance(ws, list) and len(ws) == 4 and all(_is_number(v) for v in ws)):
            raise MapFormatError(f"must be [xmin, ymin, xmax, ymax]; got {ws!r}", source, "workspace")
        raw = data.get("obstacles", [])
        if not isinstance(raw, list):
            raise MapFormatError("must be a list of obstacles", source, "obstacles")
        obstacles, names = [], []
        for i, item in enumerate(raw):
            field = f"obstacles[{i}]"
            name = ""
            if isinstance(item, dict):
                name = item.get("name", "")
                if not isinstance(name, str):
                    raise MapFormatError(f"must be a string; got {name!r}", source, f"{field}.name")
                field, item = f"{field}.vertices", item.get("vertices")
            if not isinstance(item, list):
                raise MapFormatError(f"must be a list of [x, y] vertices; got {item!r}", source, field)
            for j, v in enumerate(item):
                if not (isinstance(v, list) and len(v) == 2 and all(_is_number(c) for c in v)):
                    raise MapFormatError(f"must be [x, y] with two numbers; got {v!r}", source, f"{field}[{j}]")
            obstacles.append([tuple(v) for v in item])
            names.append(name)
        try:
            return cls(tuple(ws), obstacles, unit, tuple(names) if any(names) else ())
        except InvalidInputError as exc:
            if source is None:
                raise
            err = PolygonError(f"file {source}: {exc}", getattr(exc, "polygon", None),
                               getattr(exc, "vertex", None), getattr(exc, "other", None))
            raise err from None

    @classmethod
    def from_json(cls, path: str | Path) -> PolygonMap:
        """Read a map written by :meth:`to_json`."""
        return cls.from_dict(read_json_file(path, "polygon map file"), str(path))

    # -- random rooms (benchmarks, tests, teaching) ------------------------------------------
    @classmethod
    def random(cls, rng: np.random.Generator, n_obstacles: int, vertices: int = 10, *,
               slot: float = 1.0, convex: bool = False, unit: str = "m") -> PolygonMap:
        """A room of ``n_obstacles`` random star-shaped polygons of ``vertices`` vertices each.

        The obstacles sit one per square slot of side ``slot`` on a near-square layout, each
        inside the disc inscribed in its slot, so they never touch; vertex angles and radii
        are random (``convex=True`` puts all vertices on one circle), so coordinates are in
        general position. Used by the benchmark (n = ``n_obstacles * vertices``).
        """
        if n_obstacles < 0 or vertices < 3:
            raise InvalidInputError("n_obstacles must be >= 0 and vertices >= 3")
        cols = max(1, math.ceil(math.sqrt(n_obstacles)))
        rows = max(1, math.ceil(n_obstacles / cols))
        obstacles = []
        for k in range(n_obstacles):
            cx, cy = (k % cols + 0.5) * slot, (k // cols + 0.5) * slot
            gaps = rng.uniform(0.5, 1.5, vertices)
            angles = 2 * math.pi * np.cumsum(gaps) / gaps.sum() + rng.uniform(0, 2 * math.pi)
            radii = np.full(vertices, 0.4 * slot) if convex else rng.uniform(0.12, 0.42, vertices) * slot
            obstacles.append(list(zip((cx + radii * np.cos(angles)).tolist(),
                                      (cy + radii * np.sin(angles)).tolist())))
        return cls((0.0, 0.0, cols * slot, rows * slot), obstacles, unit)

    # -- validation ----------------------------------------------------------------------------
    def _check_polygon(self, i: int, vertices: Any) -> tuple[Point, ...]:
        label = self.label(i)
        try:
            raw = list(vertices)
        except TypeError:
            raise PolygonError(f"{label} must be a sequence of (x, y) vertices; got {vertices!r}", i) from None
        pts: list[Point] = []
        for j, v in enumerate(raw):
            try:
                x, y = (float(c) for c in v)
            except (TypeError, ValueError):
                raise PolygonError(f"{label}, vertex {j}: {v!r} is not a point (x, y)", i, j) from None
            if not (math.isfinite(x) and math.isfinite(y)):
                raise PolygonError(f"{label}, vertex {j}: {_fmt((x, y))} is not finite", i, j)
            pts.append((x, y))
        if len(pts) > 1 and pts[0] == pts[-1]:
            pts.pop()  # a closed ring written out in full
        if len(pts) < 3:
            raise PolygonError(f"{label} has {len(pts)} distinct vertices; a polygon needs at least 3", i)
        for j, p in enumerate(pts):
            if p == pts[j - 1]:
                raise PolygonError(f"{label}, vertex {j} {_fmt(p)} repeats vertex {(j - 1) % len(pts)}", i, j)
        xmin, ymin, xmax, ymax = self.workspace
        for j, (x, y) in enumerate(pts):
            if not (xmin <= x <= xmax and ymin <= y <= ymax):
                raise PolygonError(
                    f"{label}, vertex {j} {_fmt((x, y))} {self.unit} is outside the workspace "
                    f"[{xmin:g}, {xmax:g}] x [{ymin:g}, {ymax:g}]", i, j)
        if _collinear(pts):
            raise PolygonError(f"{label} has zero area (its vertices are collinear)", i)
        import shapely
        from shapely.geometry import Polygon

        poly = Polygon(pts)
        if not poly.is_valid:
            reason = shapely.is_valid_reason(poly)
            where = _reason_point(reason)
            j = nearest_edge(pts, where) if where is not None else 0
            at = f" near {_fmt(where)}" if where is not None else ""
            raise PolygonError(
                f"{label} is not a simple polygon: its boundary crosses or touches itself{at}, "
                f"at the edge from vertex {j} {_fmt(pts[j])} to vertex {(j + 1) % len(pts)} "
                f"{_fmt(pts[(j + 1) % len(pts)])} ({reason})", i, j)
        return tuple(pts)

    def _check_apart(self) -> None:
        """Raise naming the first pair of obstacles that overlap or touch (bounding-box tree)."""
        if len(self.obstacles) < 2:
            return
        import shapely

        polys = self.obstacle_polygons()
        tree = shapely.STRtree(polys)
        pairs = tree.query(polys, predicate="intersects")
        pairs = sorted((int(a), int(b)) for a, b in pairs.T if a < b)
        if not pairs:
            return
        i, k = pairs[0]
        a, b = polys[i], polys[k]
        li, lk = self.label(i), self.label(k)
        if shapely.relate_pattern(a, b, "T********"):  # the interiors share area
            for first, second, pa, pb in ((i, k, self.obstacles[i], b), (k, i, self.obstacles[k], a)):
                inside = np.flatnonzero(shapely.contains_xy(pb, *np.asarray(pa).T))
                if inside.size:
                    j = int(inside[0])
                    raise PolygonError(
                        f"{self.label(first)}, vertex {j} {_fmt(pa[j])} lies inside {self.label(second)}: "
                        "obstacles must not overlap", first, j, second)
            where = a.boundary.intersection(b.boundary).representative_point()
            j = nearest_edge(self.obstacles[i], (where.x, where.y))
            raise PolygonError(
                f"{li} and {lk} overlap: the edge of {li} from vertex {j} {_fmt(self.obstacles[i][j])} "
                f"crosses {lk} near {_fmt((where.x, where.y))}", i, j, k)
        where = a.intersection(b).representative_point()
        j = nearest_edge(self.obstacles[i], (where.x, where.y))
        raise PolygonError(
            f"{li} touches {lk} at {_fmt((where.x, where.y))} (edge from vertex {j} {_fmt(self.obstacles[i][j])}): "
            "obstacles must be apart; join touching obstacles into one polygon", i, j, k)


def signed_area(vertices: Sequence[Point]) -> float:
    """Shoelace area: positive for counter-clockwise vertices, negative for clockwise."""
    a = 0.0
    n = len(vertices)
    for j in range(n):
        x0, y0 = vertices[j]
        x1, y1 = vertices[(j + 1) % n]
        a += x0 * y1 - x1 * y0
    return a / 2.0


def nearest_edge(vertices: Sequence[Point], point: Sequence[float]) -> int:
    """Index j of the edge (vertex j to vertex j+1) nearest to ``point``."""
    p = np.asarray(vertices, dtype=float)
    q = np.roll(p, -1, axis=0)
    d = q - p
    t = np.clip(np.einsum("ij,ij->i", np.asarray(point) - p, d) / np.maximum(np.einsum("ij,ij->i", d, d), 1e-300),
                0.0, 1.0)
    closest = p + t[:, None] * d
    return int(np.argmin(np.hypot(*(closest - np.asarray(point)).T)))


def _collinear(pts: Sequence[Point]) -> bool:
    """All vertices on one line (zero area; a bow-tie's signed area is zero too, but it is not this)."""
    (x0, y0), (x1, y1) = pts[0], pts[1]
    return all((x - x0) * (y1 - y0) == (y - y0) * (x1 - x0) for x, y in pts[2:])


def _reason_point(reason: str) -> tuple[float, float] | None:
    m = re.search(r"\[\s*([-+0-9.eE]+)\s+([-+0-9.eE]+)", reason)
    return (float(m.group(1)), float(m.group(2))) if m else None


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _check_workspace(ws: Any, unit: str) -> tuple[float, float, float, float]:
    try:
        xmin, ymin, xmax, ymax = (float(v) for v in ws)
    except (TypeError, ValueError):
        raise InvalidInputError(f"workspace must be (xmin, ymin, xmax, ymax); got {ws!r}") from None
    if not all(math.isfinite(v) for v in (xmin, ymin, xmax, ymax)) or not (xmin < xmax and ymin < ymax):
        raise InvalidInputError(
            f"workspace (xmin, ymin, xmax, ymax) must be finite with xmin < xmax and ymin < ymax; "
            f"got {ws!r} {unit}")
    return (xmin, ymin, xmax, ymax)
