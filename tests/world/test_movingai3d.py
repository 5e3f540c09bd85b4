"""MovingAI .3dmap / .3dscen loaders: the Warframe files, round trips and bad files."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from uavplan.errors import MapFormatError
from uavplan.world.movingai3d import VoxelScenario, load_3dmap, load_3dscen

WARFRAME = "benchmarks/hog2/maps/warframe"
SCENARIOS = "benchmarks/hog2/scenarios/warframe"


def test_simple_map_voxels_are_the_listed_ones(shared):
    path = shared / WARFRAME / "Simple.3dmap"
    blocked = load_3dmap(path)
    lines = path.read_text().split("\n")
    assert lines[0] == "voxel 105 132 105"
    listed = {tuple(int(v) for v in line.split()) for line in lines[1:] if line.strip()}
    assert blocked.shape == (105, 132, 105) and blocked.dtype == bool
    assert {tuple(int(v) for v in c) for c in np.argwhere(blocked)} == listed
    assert blocked.sum() == 512


@pytest.mark.parametrize(("name", "shape"), [("Complex", (246, 154, 205)), ("A1", (896, 390, 255))])
def test_large_maps_load_with_their_size(shared, name, shape):
    path = shared / WARFRAME / f"{name}.3dmap"
    blocked = load_3dmap(path)
    n_lines = sum(1 for line in path.read_text().splitlines()[1:] if line.strip())
    assert blocked.shape == shape
    assert 0 < blocked.sum() <= n_lines  # a voxel may be listed twice


def test_scenarios_are_the_file_lines(shared):
    path = shared / SCENARIOS / "Simple.3dmap.3dscen"
    problems = load_3dscen(path)
    lines = path.read_text().splitlines()
    assert len(problems) == len(lines) - 2 == 10_000
    for problem, line in zip(problems[::997], lines[2::997]):
        f = line.split()
        start, goal = tuple(int(v) for v in f[0:3]), tuple(int(v) for v in f[3:6])
        assert problem == VoxelScenario("Simple.3dmap", start, goal, float(f[6]), float(f[7]))
    blocked = load_3dmap(shared / WARFRAME / "Simple.3dmap")
    for p in problems:  # every start and goal is a free voxel of its map
        assert not blocked[p.start] and not blocked[p.goal]


@given(hnp.arrays(bool, hnp.array_shapes(min_dims=3, max_dims=3, max_side=6)), st.booleans())
def test_round_trip(tmp_path_factory, blocked, repeat):
    cells = [f"{x} {y} {z}" for x, y, z in np.argwhere(blocked)]
    if repeat:
        cells = cells + cells[:3] + [""]  # duplicates and a blank line are harmless
    path = tmp_path_factory.mktemp("map") / "m.3dmap"
    path.write_text("voxel {} {} {}\n".format(*blocked.shape) + "\n".join(cells) + "\n")
    np.testing.assert_array_equal(load_3dmap(path), blocked)


MAP, SCEN = (load_3dmap, "bad.3dmap"), (load_3dscen, "bad.3dscen")


@pytest.mark.parametrize(
    ("kind", "text", "field", "match"),
    [
        (MAP, "", "voxel", "first line must be 'voxel X Y Z'"),
        (MAP, "type octile\n", "voxel", "first line must be 'voxel X Y Z'"),
        (MAP, "voxel 2 2\n", "voxel", "first line must be 'voxel X Y Z'"),
        (MAP, "voxel 2 x 2\n", "voxel", "non-integer map size"),
        (MAP, "voxel 2 0 2\n", "voxel", "must be positive"),
        (MAP, "voxel 2 2 2\n0 0\n", "line 2", "line 2 has 2 fields, expected 3"),
        (MAP, "voxel 2 2 2\n0 0 0\n1 a 1\n", "line 3", "line 3 is not three integers"),
        (MAP, "voxel 2 2 2\n0 0 0\n1 1 2\n", "line 3", r"voxel \(1, 1, 2\) is outside the \(2, 2, 2\) map"),
        (MAP, "voxel 2 2 2\n-1 0 0\n", "line 2", "outside"),
        (SCEN, "", "version", "first line must be 'version 1'"),
        (SCEN, "version 2\nm.3dmap\n", "version", "first line must be 'version 1'"),
        (SCEN, "version 1\n", "map name", "second line must name the map"),
        (SCEN, "version 1\nm.3dmap\n0 0 0 1 1 1 1.7\n", "line 3", "line 3 has 7 fields, expected 8"),
        (SCEN, "version 1\nm.3dmap\n0 0 0 1 1 1 1.7 1.0\n0 0 0 1 1 x 1 1\n", "line 4", "line 4 has a non-numeric"),
    ],
)
def test_bad_files_name_file_and_field(tmp_path, kind, text, field, match):
    load, name = kind
    path = tmp_path / name
    path.write_text(text)
    with pytest.raises(MapFormatError, match=match) as info:
        load(path)
    assert info.value.path == str(path) and info.value.field == field
    assert str(path) in str(info.value)
