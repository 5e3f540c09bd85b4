"""Space-time A* against reservations and constraints, checked by a time-expanded breadth-first search."""

from __future__ import annotations

import numpy as np
from hypothesis import assume, given
from hypothesis import strategies as st

from uavplan.fleet.spacetime.conflicts import ReservationTable
from uavplan.fleet.spacetime.model import AgentPath, GridProblem
from uavplan.fleet.spacetime.search import Constraints, spacetime_astar


def earliest_arrival(blocked, start, goal, others):
    """Earliest tick to reach ``goal`` and stay there, avoiding moving agents (vertex and swap rules).

    ``others`` are lists of cells per tick; each other agent stays on its last cell for ever.
    A plain breadth-first search over (cell, tick), independent of the planner.
    """
    w, h = blocked.shape
    at = lambda path, t: path[min(t, len(path) - 1)]
    settle = max([len(p) for p in others] + [1])
    horizon = settle + w * h + 2
    if any(at(p, 0) == start for p in others):
        return None
    frontier = {start}
    for t in range(horizon):
        if goal in frontier and all(at(p, u) != goal for p in others for u in range(t, settle + 1)):
            return t
        nxt = set()
        for c in frontier:
            x, y = c
            for d in ((0, 0), (1, 0), (-1, 0), (0, 1), (0, -1)):
                n = (x + d[0], y + d[1])
                if not (0 <= n[0] < w and 0 <= n[1] < h) or blocked[n]:
                    continue
                if any(at(p, t + 1) == n for p in others):
                    continue
                if any(at(p, t) == n and at(p, t + 1) == c and n != c for p in others):
                    continue
                nxt.add(n)
        frontier = nxt
    return None


@st.composite
def scenes(draw):
    w, h = draw(st.integers(2, 5)), draw(st.integers(2, 4))
    cells = [(x, y) for x in range(w) for y in range(h)]
    blocked = np.zeros((w, h), bool)
    for c in draw(st.lists(st.sampled_from(cells), max_size=4, unique=True)):
        blocked[c] = True
    free = [c for c in cells if not blocked[c]]
    assume(len(free) >= 4)
    order = draw(st.permutations(free))
    n_others = draw(st.integers(1, 2))
    walks = []
    for k in range(n_others):  # random walks of the other agents (they may meet each other: irrelevant here)
        walk = [order[k]]
        for _ in range(draw(st.integers(0, 8))):
            x, y = walk[-1]
            options = [(x + dx, y + dy) for dx, dy in ((0, 0), (1, 0), (-1, 0), (0, 1), (0, -1))
                       if 0 <= x + dx < w and 0 <= y + dy < h and not blocked[x + dx, y + dy]]
            walk.append(draw(st.sampled_from(options)))
        walks.append(walk)
    me_start, me_goal = order[n_others], draw(st.sampled_from(free))
    assume(len({walk[-1] for walk in walks} | {me_goal}) == n_others + 1)
    return blocked, walks, me_start, me_goal


@given(scenes())
def test_earliest_arrival_among_reservations_matches_a_time_expanded_search(scene):
    blocked, walks, start, goal = scene
    starts = [w[0] for w in walks] + [start]
    goals = [w[-1] for w in walks] + [goal]
    p = GridProblem(blocked, starts, goals)
    table = ReservationTable(p)
    for k, walk in enumerate(walks):
        # the walk as a path of the problem: the problem's own moves between the walk's cells
        steps = []
        for t, (a, b) in enumerate(zip(walk, walk[1:])):
            act = next(x for x in p.actions(k, p.node(a)) if x.dst == p.node(b))
            steps.append((t, act))
        table.add_path(AgentPath(k, tuple(steps), len(steps), p.wait(p.node(walk[-1]))))
    r = spacetime_astar(p, len(walks), reservations=table)
    want = earliest_arrival(blocked, start, goal, walks)
    if want is None:
        assert not r.found
        return
    assert r.found and r.path.arrival == want
    mine = [p.xy(n) for n in r.path.nodes()]
    assert mine[0] == start and mine[-1] == goal
    at = lambda path, t: path[min(t, len(path) - 1)]
    for t in range(max(len(mine), max(len(w) for w in walks)) + 1):
        for walk in walks:
            assert at(mine, t) != at(walk, t)
            swap = at(mine, t) == at(walk, t + 1) and at(mine, t + 1) == at(walk, t) and at(walk, t) != at(walk, t + 1)
            assert not swap


def test_constraints_forbid_actions_and_the_goal_until_a_tick():
    p = GridProblem(np.zeros((3, 1), bool), [(0, 0)], [(2, 0)])
    free = spacetime_astar(p, 0).path
    assert free.arrival == 2
    t0, act = free.steps[0]
    slowed = spacetime_astar(p, 0, constraints=Constraints().adding(t0, act, p.agents[0].goal)).path
    assert slowed.arrival == 3 and slowed.steps[0][1].kind == "wait"
    # may not stand on the goal during tick 5: it arrives at 6 at the earliest
    wait_goal = p.wait(p.agents[0].goal)
    late = spacetime_astar(p, 0, constraints=Constraints().adding(5, wait_goal, p.agents[0].goal)).path
    assert late.arrival == 6
    assert all(not (t == 5 and a is wait_goal) for t, a in late.steps)


def test_failures_say_why():
    blocked = np.zeros((3, 1), bool)
    blocked[1, 0] = True
    p = GridProblem(blocked, [(0, 0)], [(2, 0)], names=["cut off"])
    r = spacetime_astar(p, 0)
    assert not r.found and r.reason == "unreachable" and "'cut off'" in r.message
    # a corridor whose far end another agent parks on, for good
    p = GridProblem(np.zeros((4, 1), bool), [(3, 0), (0, 0)], [(2, 0), (3, 0)], names=["first", "second"])
    table = ReservationTable(p)
    table.add_path(spacetime_astar(p, 0).path)
    r = spacetime_astar(p, 1, reservations=table)
    assert not r.found and r.reason == "blocked" and r.blockers == ("first",)
    big = GridProblem(np.zeros((30, 30), bool), [(0, 0)], [(29, 29)])
    r = spacetime_astar(big, 0, max_expansions=10)
    assert not r.found and r.reason == "limit" and r.n_expanded == 10
