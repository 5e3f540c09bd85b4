"""A room as voxels: boolean occupancy in 3D (Reibán 2021, section VI-B, Fig. 40).

Voxel ``(i, j, k)``: ``i`` along x, ``j`` along y, ``k`` the height layer, ``k = 0`` the
layer that touches the floor (as in the shared ``thesis-environments.json``). The voxel
spans ``origin + v * [i, i + 1] x v * [j, j + 1] x v * [k, k + 1]`` for a voxel size ``v``
[m]; its centre is ``origin + v * (index + 0.5)``. ``origin`` is the room's lower corner
on the floor [m], so ``origin[2]`` is the floor height.

Examples
--------
>>> vm = VoxelMap.from_blocks((3.0, 3.0, 2.0), 0.5, [((0.5, 0.5, 0.0), (1.0, 1.0, 0.5))])
>>> vm.shape, int(vm.blocked.sum()), bool(vm.blocked[1, 1, 0])
((6, 6, 4), 1, True)
>>> vm.center((1, 1, 0))
(0.75, 0.75, 0.25)
>>> vm.index_of((0.8, 0.7, 0.3))
(1, 1, 0)
>>> int(vm.inflate(0.3).blocked.sum())  # 0.3 m of clearance: the voxels around it (the floor cuts the box)
18
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from uavplan.errors import CellError, InvalidInputError, MapFormatError
from uavplan.validation import atomic_write_text, check_schema, read_json_file
from uavplan.world.json_format import check_format
from uavplan.world.schemas import MAX_MESH_VOXELS, MAX_VOXELS, VOXEL_MAP_SCHEMA, sci

FORMAT = "uavplan.voxel-map"
_EPS = 1e-9

Box = tuple[Sequence[float], Sequence[float]]


def box_dilate(mask: np.ndarray, radii: Sequence[int]) -> np.ndarray:
    """Grow the True voxels of ``mask`` by a box of half-widths ``radii`` [voxels] per axis.

    A voxel becomes True when a True voxel lies within ``radii[a]`` voxels of it along
    every axis ``a`` (a Chebyshev box). Pure numpy (a running maximum along each axis),
    so the core needs no scipy.

    >>> m = np.zeros((5, 1, 1), bool); m[2] = True
    >>> box_dilate(m, (1, 0, 0))[:, 0, 0].astype(int).tolist()
    [0, 1, 1, 1, 0]
    """
    out = np.asarray(mask, dtype=bool).copy()
    for axis, r in enumerate(radii):
        r = int(r)
        if r <= 0 or out.shape[axis] == 0:
            continue
        grown = out.copy()
        n = out.shape[axis]
        for shift in range(1, min(r, n - 1) + 1):
            lo = [slice(None)] * out.ndim
            hi = [slice(None)] * out.ndim
            lo[axis], hi[axis] = slice(0, n - shift), slice(shift, n)
            grown[tuple(lo)] |= out[tuple(hi)]
            grown[tuple(hi)] |= out[tuple(lo)]
        out = grown
    return out


@dataclass(frozen=True, eq=False)
class VoxelMap:
    """Boolean occupancy of a room in voxels.

    Attributes
    ----------
    blocked : numpy.ndarray of bool, shape (nx, ny, nz)
        True where a voxel is occupied. Read-only.
    voxel_size : float
        Side of a voxel [m] (the thesis: 0.5 m, the drone's safety cube).
    origin : tuple of float
        ``(x, y, z)`` of the room's lower corner on the floor [m].
    name : str
        A label for reports and figures.
    """

    blocked: np.ndarray
    voxel_size: float = 0.5
    origin: tuple[float, float, float] = (0.0, 0.0, 0.0)
    name: str = ""

    def __post_init__(self) -> None:
        arr = np.array(self.blocked, dtype=bool)
        if arr.ndim != 3 or 0 in arr.shape:
            raise InvalidInputError(f"voxel map {self.name!r}: blocked must be a non-empty 3D array, got {arr.shape}")
        v = self.voxel_size
        if isinstance(v, bool) or not isinstance(v, (int, float, np.floating)) or not (math.isfinite(v) and v > 0):
            raise InvalidInputError(f"voxel map {self.name!r}: voxel_size must be a positive number of metres, "
                                    f"got {v!r}")
        origin = tuple(float(c) for c in self.origin)
        if len(origin) != 3 or not all(math.isfinite(c) for c in origin):
            raise InvalidInputError(f"voxel map {self.name!r}: origin must be (x, y, z) in metres, got {self.origin!r}")
        arr.setflags(write=False)
        object.__setattr__(self, "blocked", arr)
        object.__setattr__(self, "voxel_size", float(v))
        object.__setattr__(self, "origin", origin)

    # -- geometry -------------------------------------------------------------------------------
    @property
    def shape(self) -> tuple[int, int, int]:
        """``(nx, ny, nz)`` [voxels]."""
        return self.blocked.shape

    @property
    def size_m(self) -> tuple[float, float, float]:
        """Extent of the room along x, y, z [m]."""
        return tuple(n * self.voxel_size for n in self.shape)

    @property
    def free(self) -> np.ndarray:
        return ~self.blocked

    def inside(self, index: Sequence[int]) -> bool:
        """Whether ``index`` is a voxel of the room."""
        return len(index) == 3 and all(0 <= int(c) < n for c, n in zip(index, self.shape))

    def is_free(self, index: Sequence[int]) -> bool:
        """Inside the room and not occupied."""
        return self.inside(index) and not self.blocked[tuple(int(c) for c in index)]

    def center(self, index: Sequence[int]) -> tuple[float, float, float]:
        """Centre of voxel ``(i, j, k)`` [m]."""
        v = self.voxel_size
        return tuple(o + (int(c) + 0.5) * v for o, c in zip(self.origin, index))

    def centers(self, indices: np.ndarray) -> np.ndarray:
        """Centres [m] of an ``(n, 3)`` array of voxel indices, as an ``(n, 3)`` array."""
        return np.asarray(self.origin) + (np.asarray(indices, dtype=float) + 0.5) * self.voxel_size

    def layer_height(self, k: int) -> float:
        """Height of the centre of layer ``k`` above the floor [m]."""
        return (k + 0.5) * self.voxel_size

    def index_of(self, point: Sequence[float]) -> tuple[int, int, int]:
        """The voxel containing ``point`` ``(x, y, z)`` [m]; raises :class:`CellError` outside."""
        idx = tuple(math.floor((p - o) / self.voxel_size) for p, o in zip(point, self.origin))
        if not self.inside(idx):
            raise CellError(f"point {tuple(point)} m is outside the room {self.describe()}", idx)
        return idx

    def describe(self) -> str:
        """``'name' (6 x 6 x 4 voxels of 0.5 m)``."""
        nx, ny, nz = self.shape
        label = f"{self.name!r} " if self.name else ""
        return f"{label}({nx} x {ny} x {nz} voxels of {self.voxel_size:g} m)"

    # -- operations ------------------------------------------------------------------------------
    def inflate(self, metres: float) -> VoxelMap:
        """Grow the obstacles so that every free voxel centre keeps ``metres`` of clearance.

        A voxel stays free when, for every occupied voxel, its centre is at least
        ``metres`` away from that voxel's box along at least one axis (the clearance is a
        box, like the drone's safety cube). An occupied voxel ``d`` voxels away along an
        axis leaves a gap of ``(d - 0.5) * voxel_size`` to the centre, so the obstacles
        grow by ``ceil(metres / voxel_size + 0.5) - 1`` voxels along each axis. With 0.5 m voxels a 0.25 m
        clearance (half the Tello's safety cube) changes nothing.
        """
        if not (math.isfinite(metres) and metres >= 0):
            raise InvalidInputError(f"inflate: metres must be a non-negative number, got {metres!r}")
        r = max(0, math.ceil(metres / self.voxel_size + 0.5 - _EPS) - 1)
        return self.with_blocked(box_dilate(self.blocked, (r, r, r)))

    def refine(self, factor: int) -> VoxelMap:
        """The same room in voxels ``factor`` times smaller along each axis (each voxel split in ``factor**3``).

        >>> VoxelMap.from_voxels((2, 1, 1), [(1, 0, 0)], 0.5).refine(2).blocked[:, 0, 0].tolist()
        [False, False, True, True]
        """
        if not isinstance(factor, int) or factor < 1:
            raise InvalidInputError(f"refine: factor must be a positive integer, got {factor!r}")
        fine = self.blocked.repeat(factor, 0).repeat(factor, 1).repeat(factor, 2)
        return VoxelMap(fine, self.voxel_size / factor, self.origin, self.name)

    def with_blocked(self, blocked: np.ndarray, name: str | None = None) -> VoxelMap:
        """The same room geometry with another occupancy array."""
        return VoxelMap(blocked, self.voxel_size, self.origin, self.name if name is None else name)

    def occupied_voxels(self) -> list[tuple[int, int, int]]:
        """Occupied voxels as ``(i, j, k)`` tuples, in index order."""
        return [tuple(int(c) for c in row) for row in np.argwhere(self.blocked)]

    # -- construction ---------------------------------------------------------------------------
    @classmethod
    def from_array(cls, blocked: Any, voxel_size: float = 0.5, origin: Sequence[float] = (0.0, 0.0, 0.0),
                   name: str = "") -> VoxelMap:
        """From a dense ``(nx, ny, nz)`` boolean array."""
        return cls(np.asarray(blocked, dtype=bool), voxel_size, tuple(origin), name)

    @classmethod
    def from_voxels(cls, shape: Sequence[int], voxels: Iterable[Sequence[int]], voxel_size: float = 0.5,
                    origin: Sequence[float] = (0.0, 0.0, 0.0), name: str = "") -> VoxelMap:
        """From a list of occupied ``(i, j, k)`` voxels; one outside the room is an error."""
        check_voxel_count(shape)
        blocked = np.zeros(tuple(int(n) for n in shape), dtype=bool)
        for n, v in enumerate(voxels):
            idx = tuple(int(c) for c in v)
            if len(idx) != 3 or not all(0 <= c < s for c, s in zip(idx, blocked.shape)):
                raise CellError(f"occupied voxel {n} {tuple(v)} is outside the {'x'.join(map(str, shape))} room", idx)
            blocked[idx] = True
        return cls(blocked, voxel_size, tuple(origin), name)

    @classmethod
    def from_blocks(cls, size_m: Sequence[float], voxel_size: float, blocks: Iterable[Box],
                    origin: Sequence[float] = (0.0, 0.0, 0.0), name: str = "") -> VoxelMap:
        """Rasterise axis-aligned boxes ``((xmin, ymin, zmin), (xmax, ymax, zmax))`` [m].

        A voxel is occupied when a box overlaps its interior (touching a face does not
        count). A box partly outside the room is clipped; one wholly outside is an error.
        The room is ``size_m`` [m], a whole number of voxels along each axis.
        """
        shape = shape_for(size_m, voxel_size)
        blocked = np.zeros(shape, dtype=bool)
        vm = cls(blocked, voxel_size, tuple(origin), name)
        for n, box in enumerate(blocks):
            lo_hi = vm.box_slices(box, f"block {n}")
            blocked[lo_hi] = True
        return cls(blocked, voxel_size, tuple(origin), name)

    def box_slices(self, box: Box, label: str = "block") -> tuple[slice, slice, slice]:
        """Index slices of the voxels whose interior a box ``(min, max)`` [m] overlaps."""
        try:
            lo, hi = (tuple(float(c) for c in corner) for corner in box)
        except (TypeError, ValueError):
            raise InvalidInputError(f"{label} must be ((xmin, ymin, zmin), (xmax, ymax, zmax)) in metres") from None
        if len(lo) != 3 or len(hi) != 3 or any(b <= a for a, b in zip(lo, hi)):
            raise InvalidInputError(f"{label} {box!r} must have 3 coordinates per corner and max > min on every axis")
        out = []
        for a, b, o, n in zip(lo, hi, self.origin, self.shape):
            first = max(0, math.floor((a - o) / self.voxel_size + _EPS))
            last = min(n, math.ceil((b - o) / self.voxel_size - _EPS))
            if last <= first:
                raise InvalidInputError(f"{label} {box!r} lies outside the room {self.describe()}")
            out.append(slice(first, last))
        return tuple(out)

    @classmethod
    def from_mesh(cls, mesh: Any, voxel_size: float, size_m: Sequence[float] | None = None,
                  origin: Sequence[float] | None = None, name: str = "") -> VoxelMap:
        """Voxelise the obstacles of a mesh (an STL/OBJ file or a trimesh object) with trimesh.

        Parameters
        ----------
        mesh : str, Path, trimesh.Trimesh or trimesh.Scene
            The obstacles; each body should be closed (watertight) so that its inside is known.
        voxel_size : float
            [m].
        size_m, origin : sequence of float, optional
            The room box [m]; by default the mesh's bounding box, rounded up to whole voxels.

        Notes
        -----
        A voxel is occupied when its centre is inside a body, or when the body's surface
        passes strictly through the voxel's interior (points of the surface, subdivided
        to half a voxel, that lie on no voxel face). So boxes whose faces lie on voxel
        faces give exactly their voxels, and thin walls are not lost. trimesh and rtree are
        imported here only (the ``viz`` extra).
        """
        bodies = _mesh_bodies(mesh)
        lo = np.min([b.bounds[0] for b in bodies], axis=0)
        hi = np.max([b.bounds[1] for b in bodies], axis=0)
        origin = tuple(lo if origin is None else origin)
        if size_m is None:
            size_m = [math.ceil((h - o) / voxel_size - _EPS) * voxel_size for h, o in zip(hi, origin)]
        shape = shape_for(size_m, voxel_size)
        if math.prod(shape) > MAX_MESH_VOXELS:
            raise InvalidInputError(f"voxelising a mesh into {sci(math.prod(shape))} voxels exceeds the "
                                    f"{sci(MAX_MESH_VOXELS)}-voxel limit for meshes; use a larger voxel size")
        vm = cls(np.zeros(shape, bool), voxel_size, origin, name)
        centres = vm.centers(np.argwhere(np.ones(shape, bool)))
        blocked = np.zeros(shape, dtype=bool)
        for n, body in enumerate(bodies):
            if not body.is_watertight:
                raise InvalidInputError(f"mesh body {n} of {name or 'the mesh'} is not closed (watertight): "
                                        "its inside is not defined")
            blocked |= body.contains(centres).reshape(shape)
            blocked |= _surface_voxels(vm, body)
        return cls(blocked, voxel_size, origin, name)

    # -- JSON -----------------------------------------------------------------------------------
    def to_dict(self) -> dict:
        """``{"format": "uavplan.voxel-map", "version": 1, ...}`` with the occupied voxels listed."""
        return {"format": FORMAT, "version": 1, "name": self.name, "voxel_size_m": self.voxel_size,
                "shape": list(self.shape), "origin_m": list(self.origin),
                "occupied_voxels": [list(v) for v in self.occupied_voxels()]}

    def to_json(self, path: str | Path) -> None:
        """Write :meth:`to_dict` as JSON (atomically: the file is whole or untouched)."""
        atomic_write_text(path, json.dumps(self.to_dict()) + "\n")

    @classmethod
    def from_dict(cls, data: Any, source: str | None = None) -> VoxelMap:
        """From :meth:`to_dict`; errors name ``source`` and the field."""
        check_format(data, FORMAT, 1, source)
        check_schema(data, VOXEL_MAP_SCHEMA, source)
        v = positive_number(data.get("voxel_size_m"), source, "voxel_size_m")
        shape = int_list(data.get("shape"), 3, source, "shape", minimum=1)
        try:
            check_voxel_count(shape)
        except InvalidInputError as exc:
            raise MapFormatError(str(exc), source, "shape") from None
        origin = number_list(data.get("origin_m", [0.0, 0.0, 0.0]), 3, source, "origin_m")
        voxels = data.get("occupied_voxels", [])
        if not isinstance(voxels, list):
            raise MapFormatError("must be a list of [i, j, k]", source, "occupied_voxels")
        cells = [int_list(c, 3, source, f"occupied_voxels[{n}]", minimum=0) for n, c in enumerate(voxels)]
        try:
            return cls.from_voxels(shape, cells, v, origin, str(data.get("name", "")))
        except CellError as exc:
            raise MapFormatError(str(exc), source, "occupied_voxels") from None

    @classmethod
    def from_json(cls, path: str | Path) -> VoxelMap:
        return cls.from_dict(read_json(path), str(path))


# -- helpers shared with the room reader ----------------------------------------------------------
def shape_for(size_m: Sequence[float], voxel_size: float) -> tuple[int, int, int]:
    """Voxels along x, y, z for a room of ``size_m`` [m]; it must be a whole number of voxels."""
    if len(size_m) != 3:
        raise InvalidInputError(f"room size must be (x, y, z) in metres, got {size_m!r}")
    shape = []
    for axis, s in zip("xyz", size_m):
        n = s / voxel_size
        if not (n >= 1 - _EPS and abs(n - round(n)) < 1e-6):
            raise InvalidInputError(
                f"room size along {axis} ({s} m) is not a whole number of voxels of {voxel_size} m")
        shape.append(round(n))
    check_voxel_count(shape)
    return tuple(shape)


def check_voxel_count(shape: Sequence[int]) -> int:
    """The number of voxels of ``shape``; more than :data:`~uavplan.world.schemas.MAX_VOXELS`
    is an :class:`InvalidInputError` (checked before any array is allocated)."""
    count = math.prod(int(n) for n in shape)
    if count > MAX_VOXELS:
        raise InvalidInputError(f"room of {sci(count)} voxels ({' x '.join(str(int(n)) for n in shape)}) exceeds "
                                f"the {sci(MAX_VOXELS)}-voxel limit; use a larger voxel size")
    return count


def read_json(path: str | Path, what: str = "file") -> Any:
    """Parse a JSON file with :func:`uavplan.validation.read_json_file`: a missing, folder,
    binary, oversized, too deeply nested or malformed file is a :class:`MapFormatError` naming it."""
    return read_json_file(path, what)



def _is_number(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def positive_number(x: Any, source: str | None, field: str) -> float:
    if not _is_number(x) or not x > 0:
        raise MapFormatError(f"must be a positive number, got {x!r}", source, field)
    return float(x)


def number_list(x: Any, n: int, source: str | None, field: str) -> tuple[float, ...]:
    if not isinstance(x, list) or len(x) != n or not all(_is_number(c) for c in x):
        raise MapFormatError(f"must be a list of {n} numbers, got {x!r}", source, field)
    return tuple(float(c) for c in x)


def int_list(x: Any, n: int, source: str | None, field: str, minimum: int | None = None) -> tuple[int, ...]:
    if not isinstance(x, list) or len(x) != n or not all(isinstance(c, int) and not isinstance(c, bool) for c in x):
        raise MapFormatError(f"must be a list of {n} integers, got {x!r}", source, field)
    if minimum is not None and any(c < minimum for c in x):
        raise MapFormatError(f"values must be at least {minimum}, got {x!r}", source, field)
    return tuple(x)


def _mesh_bodies(mesh: Any) -> list:
    import trimesh

    if isinstance(mesh, (str, Path)):
        source = str(mesh)
        if not Path(source).is_file():
            raise MapFormatError("mesh file not found" if not Path(source).exists() else "the mesh is a folder",
                                 source)
        try:
            mesh = trimesh.load(source, force=None)
        except NotImplementedError:
            raise MapFormatError("not a mesh file trimesh can read (use STL, OBJ, PLY, OFF or GLB)",
                                 source) from None
        except (OSError, ValueError, KeyError, IndexError) as exc:
            raise MapFormatError(f"cannot read the mesh ({' '.join(str(exc).split())[:120]})", source) from None
        if not isinstance(mesh, (trimesh.Scene, trimesh.Trimesh)) or not _has_faces(mesh):
            raise MapFormatError("not a mesh: the file has no faces", source)
    if isinstance(mesh, trimesh.Scene):
        bodies = list(mesh.dump())
    elif isinstance(mesh, trimesh.Trimesh):
        bodies = list(mesh.split(only_watertight=False)) if mesh.body_count > 1 else [mesh]
    else:
        raise InvalidInputError(f"from_mesh needs a file name or a trimesh mesh or scene, got {type(mesh).__name__}")
    bodies = [b for b in bodies if len(b.faces)]
    if not bodies:
        raise InvalidInputError("the mesh has no faces")
    return bodies


def _has_faces(mesh: Any) -> bool:
    import trimesh

    if isinstance(mesh, trimesh.Scene):
        return any(len(getattr(g, "faces", ())) for g in mesh.geometry.values())
    return len(mesh.faces) > 0


def _surface_voxels(vm: VoxelMap, body: Any) -> np.ndarray:
    """Voxels whose interior the surface of ``body`` passes through (see ``from_mesh``)."""
    from trimesh.remesh import subdivide_to_size

    vertices, faces = subdivide_to_size(body.vertices, body.faces, max_edge=vm.voxel_size / 2)
    points = np.vstack([vertices, vertices[faces].mean(axis=1)])
    rel = (points - np.asarray(vm.origin)) / vm.voxel_size
    on_face = np.abs(rel - np.round(rel)) < 1e-6
    keep = ~on_face.any(axis=1)
    idx = np.floor(rel[keep]).astype(int)
    inside = np.all((idx >= 0) & (idx < np.asarray(vm.shape)), axis=1)
    out = np.zeros(vm.shape, dtype=bool)
    out[tuple(idx[inside].T)] = True
    return out
