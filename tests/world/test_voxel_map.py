"""VoxelMap: index <-> metres, blocks, inflation, JSON, meshes (Reibán 2021, Fig. 40)."""

from __future__ import annotations

import itertools
import json

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy import ndimage

from uavplan.data import path as data_path
from uavplan.errors import CellError, InvalidInputError, MapFormatError
from uavplan.world.voxel_map import VoxelMap, box_dilate


@given(st.sampled_from([0.2, 0.25, 0.5, 1.0]), st.tuples(*[st.floats(-5, 5)] * 3),
       st.tuples(st.integers(0, 9), st.integers(0, 7), st.integers(0, 5)))
def test_centre_and_index_are_inverse(voxel, origin, index):
    vm = VoxelMap(np.zeros((10, 8, 6), bool), voxel, origin)
    centre = vm.center(index)
    assert vm.index_of(centre) == index
    assert centre[2] - origin[2] == pytest.approx(vm.layer_height(index[2]))
    assert vm.centers(np.array([index]))[0] == pytest.approx(centre)


def test_index_convention_matches_the_thesis_file():
    # k = 0 touches the floor: its voxel spans 0 to 0.5 m above the floor
    vm = VoxelMap(np.zeros((6, 6, 4), bool), 0.5, (-0.25, -0.25, 0.0))
    assert vm.index_of((0.0, 0.0, 0.1)) == (0, 0, 0)
    assert vm.index_of((2.5, 1.0, 1.9)) == (5, 2, 3)
    with pytest.raises(CellError, match="outside"):
        vm.index_of((0.0, 0.0, 2.1))


@given(st.lists(st.tuples(st.tuples(*[st.floats(-0.5, 3.5)] * 3), st.tuples(*[st.floats(0.05, 2.0)] * 3)),
                min_size=1, max_size=4))
def test_blocks_occupy_the_voxels_whose_interior_they_overlap(boxes):
    voxel, size = 0.5, (3.0, 2.5, 2.0)
    blocks = [(lo, tuple(a + s for a, s in zip(lo, ext))) for lo, ext in boxes]
    inside = [b for b in blocks if all(lo < s - 1e-9 and hi > 1e-9 for lo, hi, s in zip(*b, size))]
    if len(inside) < len(blocks):
        with pytest.raises(InvalidInputError, match="outside the room"):
            VoxelMap.from_blocks(size, voxel, blocks)
        return
    vm = VoxelMap.from_blocks(size, voxel, blocks)
    for idx in itertools.product(*map(range, vm.shape)):
        cell_lo = [c * voxel for c in idx]
        overlaps = any(all(max(a, c) < min(b, c + voxel) - 1e-9 for a, b, c in zip(lo, hi, cell_lo))
                       for lo, hi in blocks)
        assert vm.blocked[idx] == overlaps, idx


@given(st.integers(0, 2**32 - 1), st.tuples(st.integers(0, 3), st.integers(0, 3), st.integers(0, 2)))
def test_box_dilate_equals_scipy(seed, radii):
    mask = np.random.default_rng(seed).random((9, 7, 5)) < 0.05
    structure = np.ones(tuple(2 * r + 1 for r in radii), bool)
    assert np.array_equal(box_dilate(mask, radii), ndimage.binary_dilation(mask, structure))


@pytest.mark.parametrize(("voxel", "metres"), [(0.5, 0.25), (0.5, 0.3), (0.25, 0.25), (0.2, 0.5), (0.5, 0.0)])
def test_inflate_leaves_only_voxels_with_the_clearance(voxel, metres):
    rng = np.random.default_rng(7)
    vm = VoxelMap(rng.random((8, 8, 6)) < 0.04, voxel)
    grown = vm.inflate(metres)
    occupied = np.argwhere(vm.blocked)
    for idx in itertools.product(*map(range, vm.shape)):
        # gap from this centre to each occupied voxel's box along each axis, metres
        gaps = np.maximum(np.abs(occupied - idx) - 0.5, 0) * voxel
        clear = bool(np.all(gaps.max(axis=1) >= metres - 1e-9)) if len(occupied) else True
        assert grown.blocked[idx] == (not clear) or vm.blocked[idx], idx


def test_refine_keeps_the_geometry():
    vm = VoxelMap.from_blocks((3, 3, 2), 0.5, [((0.5, 1.0, 0.0), (1.5, 1.5, 1.0))], (-0.25, -0.25, 0.0))
    fine = vm.refine(2)
    assert fine.shape == (12, 12, 8) and fine.voxel_size == 0.25
    assert int(fine.blocked.sum()) == 8 * int(vm.blocked.sum())
    assert fine.size_m == vm.size_m
    for idx in np.argwhere(fine.blocked):
        assert vm.blocked[vm.index_of(fine.center(idx))]


def test_json_round_trip_and_errors(tmp_path):
    vm = VoxelMap.from_voxels((4, 3, 2), [(1, 2, 0), (3, 0, 1)], 0.25, (1.0, 2.0, 0.5), "r")
    f = tmp_path / "vm.json"
    vm.to_json(f)
    back = VoxelMap.from_json(f)
    assert np.array_equal(back.blocked, vm.blocked)
    assert (back.voxel_size, back.origin, back.name) == (0.25, (1.0, 2.0, 0.5), "r")
    data = json.loads(f.read_text())
    for field, value, words in [("voxel_size_m", -1, "greater than 0"), ("shape", [4, 3], "at least 3 items"),
                                ("occupied_voxels", [[9, 0, 0]], "outside"), ("version", 2, "version"),
                                ("origin_m", [0, 0], "at least 3 items")]:
        bad = tmp_path / f"bad-{field}.json"
        bad.write_text(json.dumps({**data, field: value}))
        with pytest.raises(MapFormatError, match=words) as err:
            VoxelMap.from_json(bad)
        assert str(bad) in str(err.value) and field in str(err.value)
    broken = tmp_path / "broken.json"
    broken.write_text("{")
    with pytest.raises(MapFormatError, match="not valid JSON"):
        VoxelMap.from_json(broken)


def test_bad_arrays_and_sizes():
    with pytest.raises(InvalidInputError, match="3D"):
        VoxelMap(np.zeros((3, 3), bool))
    with pytest.raises(InvalidInputError, match="voxel_size"):
        VoxelMap(np.zeros((3, 3, 3), bool), 0.0)
    with pytest.raises(InvalidInputError, match="whole number of voxels"):
        VoxelMap.from_blocks((3.2, 3, 2), 0.5, [])
    with pytest.raises(CellError, match="outside"):
        VoxelMap.from_voxels((2, 2, 2), [(2, 0, 0)])


# -- meshes ----------------------------------------------------------------------------------------
def test_an_aligned_box_mesh_gives_exactly_its_voxels():
    trimesh = pytest.importorskip("trimesh")
    lo, hi = (1.0, 0.5, 0.0), (2.0, 2.0, 1.5)
    box = trimesh.creation.box(extents=np.subtract(hi, lo),
                               transform=trimesh.transformations.translation_matrix(np.add(lo, hi) / 2))
    vm = VoxelMap.from_mesh(box, 0.5, size_m=(3, 3, 2), origin=(0, 0, 0))
    assert np.array_equal(vm.blocked, VoxelMap.from_blocks((3, 3, 2), 0.5, [(lo, hi)]).blocked)


def test_thin_walls_are_not_lost_and_open_meshes_are_refused():
    trimesh = pytest.importorskip("trimesh")
    wall = trimesh.creation.box(extents=(0.05, 2.0, 1.0),
                                transform=trimesh.transformations.translation_matrix((1.1, 1.0, 0.5)))
    vm = VoxelMap.from_mesh(wall, 0.5, size_m=(3, 2, 2), origin=(0, 0, 0))
    assert np.array_equal(np.unique(np.argwhere(vm.blocked)[:, 0]), [2])  # x 1.075-1.125 m is in voxel 2
    assert vm.blocked[2, :, :2].all() and not vm.blocked[2, :, 2:].any()
    open_mesh = trimesh.Trimesh(vertices=[[0, 0, 0], [1, 0, 0], [0, 1, 0]], faces=[[0, 1, 2]])
    with pytest.raises(InvalidInputError, match="watertight"):
        VoxelMap.from_mesh(open_mesh, 0.5, size_m=(2, 2, 2), origin=(0, 0, 0))


def test_the_mesh_room_file_voxelises_its_parts():
    pytest.importorskip("trimesh")
    vm = VoxelMap.from_mesh(data_path("environments", "mesh-room.obj"), 0.5, size_m=(6, 4, 3), origin=(0, 0, 0))
    # the shelf: x 2.5-3.0 m, y 0-3 m, z 0-2 m -> voxels i 5, j 0-5, k 0-3, nothing above
    assert vm.blocked[5, 0:6, 0:4].all() and not vm.blocked[5, 0:6, 4:].any()
    # the 5 cm table legs stand in layer 0 and the table top (0.7-0.8 m) lies in layer 1
    for x, y in ((0.575, 2.575), (1.925, 2.575), (0.575, 3.425), (1.925, 3.425)):
        assert vm.blocked[vm.index_of((x, y, 0.3))]
    assert vm.blocked[vm.index_of((1.25, 3.0, 0.75))] and not vm.blocked[vm.index_of((1.25, 3.0, 0.3))]
    # the lamp, a 0.2 m ball at 2.4 m, touches layers 4 and 5 of one column only
    assert vm.blocked[2, 2, 4] and vm.blocked[2, 2, 5] and not vm.blocked[2, 2, :4].any()
    # the round pillar of radius 0.3 m at (4.5, 2.75) m stands from floor to ceiling
    assert vm.blocked[vm.index_of((4.5, 2.75, 0.1))] and vm.blocked[vm.index_of((4.5, 2.75, 2.9))]
