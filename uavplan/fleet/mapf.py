"""Published 2D multi-agent path finding instances, as :class:`~uavplan.fleet.spacetime.model.GridProblem`.

Two sources (the shared ``benchmarks`` folder, see its README):

* libMultiRobotPlanning's YAML instances (``test/mapf_*.yaml``): ``map: {dimensions: [W, H],
  obstacles: [[x, y], ...]}`` and ``agents: [{name, start: [x, y], goal: [x, y]}]``;
* the MovingAI MAPF maps with their scenario files: agent *i* is line *i* of the ``.scen``
  file, so the first *k* lines make a *k*-agent instance.

The model is the classic one of both sources: 4-connected moves plus waiting, vertex and
swap conflicts, cost = sum of the agents' arrival times.

Examples
--------
>>> inst = MapfInstance.from_dict({"map": {"dimensions": [2, 2], "obstacles": []},
...     "agents": [{"name": "a", "start": [0, 0], "goal": [1, 1]}]})
>>> inst.problem().single_agent_cost(0), inst.names
(2, ('a',))
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from uavplan.errors import InvalidInputError, MapFormatError
from uavplan.fleet.spacetime.model import GridProblem
from uavplan.world.movingai import load_map, load_scen


@dataclass(frozen=True)
class MapfInstance:
    """A 2D instance: obstacles indexed ``[x, y]``, one start and goal ``(x, y)`` per agent.

    Attributes
    ----------
    blocked : numpy.ndarray of bool, shape (width, height)
    starts, goals : tuple of (x, y)
    names : tuple
    optimal_single : tuple of float
        Each agent's single-agent optimum when the source gives one (MovingAI: 8-connected
        octile length), else empty.
    source : str
    """

    blocked: np.ndarray
    starts: tuple
    goals: tuple
    names: tuple
    optimal_single: tuple = ()
    source: str = ""

    def problem(self) -> GridProblem:
        """The space-time problem (vertex and swap conflicts)."""
        return GridProblem(self.blocked, self.starts, self.goals, self.names)

    @classmethod
    def from_dict(cls, data: Any, source: str = "") -> MapfInstance:
        """From the parsed libMultiRobotPlanning YAML."""
        try:
            w, h = (int(v) for v in data["map"]["dimensions"])
            obstacles = data["map"].get("obstacles") or []
            agents = data["agents"]
        except (KeyError, TypeError, ValueError):
            raise MapFormatError("needs map.dimensions [W, H], map.obstacles and agents", source, "map") from None
        blocked = np.zeros((w, h), dtype=bool)
        for n, (x, y) in enumerate(obstacles):
            if not (0 <= x < w and 0 <= y < h):
                raise MapFormatError(f"obstacle {[x, y]} is outside the {w} x {h} map", source, f"obstacles[{n}]")
            blocked[x, y] = True
        try:
            names = tuple(a["name"] for a in agents)
            starts = tuple(tuple(int(v) for v in a["start"]) for a in agents)
            goals = tuple(tuple(int(v) for v in a["goal"]) for a in agents)
        except (KeyError, TypeError, ValueError):
            raise MapFormatError("every agent needs a name, a start [x, y] and a goal [x, y]", source,
                                 "agents") from None
        return cls(blocked, starts, goals, names, (), source)

    @classmethod
    def from_yaml(cls, path: str | Path) -> MapfInstance:
        """Read a libMultiRobotPlanning ``.yaml`` instance (needs PyYAML)."""
        import yaml

        try:
            data = yaml.safe_load(Path(path).read_text())
        except FileNotFoundError:
            raise MapFormatError("file not found", str(path)) from None
        except yaml.YAMLError as exc:
            raise MapFormatError(f"not valid YAML ({exc})", str(path)) from None
        return cls.from_dict(data, str(path))

    @classmethod
    def from_movingai(cls, map_path: str | Path, scen_path: str | Path, k: int) -> MapfInstance:
        """The first ``k`` lines of a MovingAI ``.scen`` file on its ``.map``."""
        grid = load_map(map_path)
        scens = load_scen(scen_path)
        if not 1 <= k <= len(scens):
            raise InvalidInputError(f"k = {k} agents, but {scen_path} has {len(scens)} lines")
        lines = scens[:k]
        # MovingAI cells are (row, column) = (y, x) here; the problem is indexed [x, y]
        starts = tuple((s.start[1], s.start[0]) for s in lines)
        goals = tuple((s.goal[1], s.goal[0]) for s in lines)
        return cls(np.asarray(grid.blocked, dtype=bool).T.copy(), starts, goals, tuple(range(k)),
                   tuple(s.optimal_length for s in lines), f"{Path(scen_path).name}[:{k}]")
