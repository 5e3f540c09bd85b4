"""The compiled grid search against published optimal lengths (MovingAI benchmarks).

3D: the Warframe voxel maps (26-connected, no corner or edge cutting, Brewer & Sturtevant
2018) and the derived 6-connected lengths; 2D: Dragon Age and the 512 x 512 maps
(8-connected, no corner cutting) and the derived 4-connected lengths. The published
lengths are printed to a limited number of digits, hence a relative tolerance of 1e-4.
"""

from __future__ import annotations

import csv

import numpy as np
import pytest

from uavplan.search.kernel.grid import grid_astar
from uavplan.world import load_3dmap, load_3dscen, load_map, load_scen

HOG2 = "benchmarks/hog2"
REL = 1e-4


def evenly(items: list, n: int) -> list:
    """``n`` items spread over the whole list (all of them if it is shorter)."""
    if n >= len(items):
        return list(items)
    return [items[i] for i in np.linspace(0, len(items) - 1, n).round().astype(int)]


def read_tsv(path) -> list[dict]:
    """Rows of a tab-separated file whose comment lines start with '#'."""
    lines = [line for line in path.read_text().splitlines() if not line.startswith("#")]
    return list(csv.DictReader(lines, delimiter="\t"))


def check_3d(shared, name: str, n: int) -> None:
    blocked = load_3dmap(shared / f"{HOG2}/maps/warframe/{name}.3dmap")
    problems = load_3dscen(shared / f"{HOG2}/scenarios/warframe/{name}.3dmap.3dscen")
    wrong = []
    for p in evenly(problems, n):
        r = grid_astar(blocked, p.start, p.goal, 26)
        if not (r.found and r.cost == pytest.approx(p.optimal_length, rel=REL)):
            wrong.append((p.start, p.goal, p.optimal_length, r.cost))
    assert wrong == []


def test_simple_26_connected_sample(shared):
    check_3d(shared, "Simple", 500)


def test_complex_26_connected_sample(shared):
    check_3d(shared, "Complex", 60)


@pytest.mark.slow
def test_simple_26_connected_every_problem(shared):
    check_3d(shared, "Simple", 10_000)


@pytest.mark.slow
def test_complex_26_connected_large_sample(shared):
    check_3d(shared, "Complex", 1_000)


@pytest.mark.slow
def test_a1_26_connected_sample(shared):
    """89 M voxels: the search state must fit in memory (9 bytes a voxel, touched lazily)."""
    check_3d(shared, "A1", 8)


def test_simple_6_connected_derived_lengths(shared):
    blocked = load_3dmap(shared / f"{HOG2}/maps/warframe/Simple.3dmap")
    rows = read_tsv(shared / "benchmarks/derived/6conn_Simple.3dmap.tsv")
    assert len(rows) == 500
    for row in rows:
        start = (int(row["sx"]), int(row["sy"]), int(row["sz"]))
        goal = (int(row["gx"]), int(row["gy"]), int(row["gz"]))
        r = grid_astar(blocked, start, goal, 6)
        assert r.cost == int(row["len6"]), row
        assert len(r.path) == r.cost + 1


def check_2d(shared, name: str, n: int) -> None:
    grid = load_map(shared / f"{HOG2}/maps/{name}.map")
    problems = load_scen(shared / f"{HOG2}/scenarios/{name}.map.scen")
    longest = sorted(problems, key=lambda p: p.optimal_length)[-5:]
    wrong = []
    for p in evenly(problems, n) + longest:
        r = grid_astar(grid.blocked, p.start, p.goal, 8)
        if not (r.found and r.cost == pytest.approx(p.optimal_length, rel=REL, abs=1e-4)):
            wrong.append((p.start, p.goal, p.optimal_length, r.cost))
    assert wrong == []


def test_arena_8_connected_every_problem(shared):
    check_2d(shared, "dao/arena", 160)


@pytest.mark.slow
@pytest.mark.parametrize(("name", "n"), [("mazes/maze512-1-0", 250), ("random/random512-10-0", 400),
                                         ("rooms/8room_000", 400)])
def test_512_maps_8_connected_sample(shared, name, n):
    check_2d(shared, name, n)


def test_4_connected_derived_lengths(shared):
    """Every start/goal pair of arena and the MAPF scenarios, 4-connected (unit steps)."""
    rows = read_tsv(shared / "benchmarks/derived/4conn_lengths.tsv")
    maps: dict = {}
    for row in rows:
        if row["map"] not in maps:
            maps[row["map"]] = load_map(shared / HOG2 / row["map"]).blocked
        start, goal = (int(row["sy"]), int(row["sx"])), (int(row["gy"]), int(row["gx"]))
        r = grid_astar(maps[row["map"]], start, goal, 4)
        expected = int(row["len4"])
        assert (r.cost if r.found else -1) == expected, row
    assert len(rows) > 3000 and len(maps) == 9
