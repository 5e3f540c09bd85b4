"""Prioritized planning in space and time: order, retries, failed agents, and valid plans."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from uavplan.errors import InvalidInputError
from uavplan.fleet.check import check_mapf
from uavplan.fleet.prioritized import prioritized
from uavplan.fleet.spacetime.model import GridProblem


@st.composite
def grids(draw):
    w, h = draw(st.integers(3, 6)), draw(st.integers(2, 5))
    cells = [(x, y) for x in range(w) for y in range(h)]
    blocked = np.zeros((w, h), bool)
    for c in draw(st.lists(st.sampled_from(cells), max_size=5, unique=True)):
        blocked[c] = True
    free = [c for c in cells if not blocked[c]]
    n = draw(st.integers(2, 5))
    assume(len(free) >= n)
    return blocked, draw(st.permutations(free))[:n], draw(st.permutations(free))[:n], draw(st.integers(0, 99))


@given(grids())
def test_plans_are_valid_and_the_first_agent_flies_as_if_alone(inst):
    blocked, starts, goals, seed = inst
    p = GridProblem(blocked, starts, goals)
    s = prioritized(p, try_orders=3, seed=seed)
    # an agent without a path stays on its start: the others must not meet it there either
    paths = [[p.xy(n) for n in s.paths[a].nodes()] if a in s.paths else [starts[a]] for a in range(len(starts))]
    ends = [goals[a] if a in s.paths else starts[a] for a in range(len(starts))]
    assert check_mapf(blocked, starts, ends, paths) == []
    first = s.order[0]
    if first in s.paths:
        assert s.paths[first].arrival == p.single_agent_cost(first)
    assert s.stats["orders_tried"] <= 4 and not s.optimal
    for a, failure in s.failures.items():
        assert failure.reason in ("unreachable", "blocked", "limit") and repr(p.agents[a].name) in failure.message


def test_an_agent_without_a_path_stays_on_its_start_and_the_others_go_round_it():
    # y=2:  .  .  #  G0      agent 0's goal is walled in, so it stays on S0;
    # y=1:  .  .  .  #       agent 1 goes round S0 instead of through it
    # y=0:  S1 S0 .  G1
    blocked = np.zeros((4, 3), bool)
    blocked[2, 2] = blocked[3, 1] = True
    p = GridProblem(blocked, [(1, 0), (0, 0)], [(3, 2), (3, 0)])
    s = prioritized(p, try_orders=0)
    assert s.failures[0].reason == "unreachable"
    cells = [p.xy(n) for n in s.paths[1].nodes()]
    assert (1, 0) not in cells and cells[-1] == (3, 0) and s.paths[1].arrival == 5


def test_orders_are_bounded_and_checked():
    blocked = np.ones((5, 2), bool)
    blocked[:, 0] = False
    blocked[2, 1] = False
    p = GridProblem(blocked, [(1, 0), (0, 0)], [(3, 0), (4, 0)])
    given_order = prioritized(p, order=[0, 1], try_orders=0)
    assert given_order.order == (0, 1) and list(given_order.failures) == [1]
    assert prioritized(p, order=[1, 0], try_orders=0).complete
    retried = prioritized(p, try_orders=1)
    assert retried.complete and retried.stats["orders_tried"] == 2 and retried.order == (1, 0)
    with pytest.raises(InvalidInputError, match="every agent index"):
        prioritized(p, order=[0, 0])
    with pytest.raises(InvalidInputError, match="try_orders"):
        prioritized(p, try_orders=-1)
