"""Published optimal answers: the MovingAI 2D scenarios (octile) and the derived 4-connected lengths.

Shared data is read in place from ``shared/benchmarks`` (never copied into the repository).
"""

from __future__ import annotations

import csv
import math
from functools import cache

import pytest

from uavplan.search import astar
from uavplan.world import load_map, load_scen

MAPF = ["empty-8-8", "empty-16-16", "empty-32-32", "maze-32-32-2", "random-32-32-10",
        "random-32-32-20", "room-32-32-4", "warehouse-10-20-10-2-1"]


@cache
def _graph(path: str, connectivity: int):
    return load_map(path).graph(connectivity)


def _mismatches(map_path, problems, connectivity, heuristic, expected):
    graph = _graph(str(map_path), connectivity)
    bad = []
    for p, want in zip(problems, expected):
        got = astar(graph, p.start, p.goal, heuristic).cost
        if not (math.isclose(got, want, rel_tol=1e-4) or (want < 0 and got == math.inf)):
            bad.append((p.start, p.goal, want, got))
    return bad


def test_arena_every_problem_octile(shared):
    h = shared / "benchmarks/hog2"
    problems = load_scen(h / "scenarios/dao/arena.map.scen")
    assert len(problems) == 160
    assert _mismatches(h / "maps/dao/arena.map", problems, 8, "octile", [p.optimal_length for p in problems]) == []


@pytest.mark.parametrize("kind", ["random", "even"])
@pytest.mark.parametrize("name", MAPF)
def test_mapf_scenarios_every_line_octile(shared, name, kind):
    h = shared / "benchmarks/hog2"
    problems = load_scen(h / f"scenarios/mapf/scen-{kind}/{name}-{kind}-1.scen")
    assert problems
    bad = _mismatches(h / f"maps/mapf/{name}.map", problems, 8, "octile", [p.optimal_length for p in problems])
    assert bad == []


def _derived_rows(shared):
    with open(shared / "benchmarks/derived/4conn_lengths.tsv") as f:
        rows = [r for r in csv.DictReader((line for line in f if not line.startswith("#")), delimiter="\t")]
    return rows


def test_four_connected_lengths_match_derived_table(shared):
    h = shared / "benchmarks/hog2"
    rows = _derived_rows(shared)
    assert len(rows) == 3376
    by_map: dict = {}
    for r in rows:
        by_map.setdefault(r["map"], []).append(r)
    for map_name, group in by_map.items():
        graph = _graph(str(h / map_name), 4)
        for r in group:
            start, goal = (int(r["sy"]), int(r["sx"])), (int(r["gy"]), int(r["gx"]))
            want = int(r["len4"])
            got = astar(graph, start, goal, "manhattan").cost
            assert got == (want if want >= 0 else math.inf), (map_name, r["line"])


@pytest.mark.slow
@pytest.mark.parametrize("name,folder", [("maze512-1-0", "mazes"), ("random512-10-0", "random"),
                                         ("8room_000", "rooms")])
def test_512_maps_sample_octile(shared, name, folder):
    h = shared / "benchmarks/hog2"
    problems = load_scen(h / f"scenarios/{folder}/{name}.map.scen")
    sample = problems[:: max(1, len(problems) // 40)] + problems[-3:]
    bad = _mismatches(h / f"maps/{folder}/{name}.map", sample, 8, "octile", [p.optimal_length for p in sample])
    assert bad == []
