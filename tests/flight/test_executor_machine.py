"""The executor's transition table (Fig. 53) and the figure drawn from it."""

from __future__ import annotations

from collections import Counter

import networkx as nx
import pytest

from uavplan.flight.executor import TRANSITIONS, DroneState, Transition

pytest.importorskip("matplotlib")


def _graph():
    g = nx.DiGraph()
    g.add_nodes_from(str(s) for s in DroneState)
    g.add_edges_from((str(t.source), str(t.target)) for t in TRANSITIONS)
    return g


def test_the_machine_is_deterministic_and_complete():
    keys = Counter((t.source, t.trigger) for t in TRANSITIONS)
    assert max(keys.values()) == 1  # one target per state and trigger
    g = _graph()
    finals = {str(s) for s in DroneState if s.final}
    assert finals == {"landed", "aborted", "failed"}
    assert all(g.out_degree(f) == 0 for f in finals)
    assert nx.descendants(g, "idle") | {"idle"} == set(g.nodes)  # every state is reachable
    for s in set(g.nodes) - finals:  # and from every state the flight can end
        assert nx.descendants(g, s) & finals, s


def test_every_state_that_can_fly_can_be_aborted_into_a_landing():
    """Ctrl-C, an exception or abort-all: every non-final state has a way down (`executing` first
    ends its command, then aborts from where the reply leaves it)."""
    aborts = {t.source: t.target for t in TRANSITIONS if t.trigger == "abort"}
    for s in DroneState:
        if s.final or s in (DroneState.EXECUTING, DroneState.LANDING):
            continue
        assert s in aborts, s
        assert aborts[s] in (DroneState.LANDING, DroneState.ABORTED)
    assert aborts[DroneState.IDLE] is DroneState.ABORTED  # on the ground: nothing to land
    assert aborts[DroneState.AIRBORNE] is DroneState.LANDING


def test_a_motion_is_never_resent_without_looking_at_the_state_stream():
    """Every way back into `executing` after a failed reply goes through `checking`, whose triggers
    are verdicts of the state stream (or the re-send of a command that moves nothing); an `ok` that
    may be an earlier command's goes to `checking` too, not to `airborne`."""
    back = [t for t in TRANSITIONS if t.target is DroneState.EXECUTING and t.source is not DroneState.IDLE
            and t.source not in (DroneState.SDK_MODE, DroneState.AIRBORNE)]
    assert {t.source for t in back} == {DroneState.CHECKING}
    assert {t.trigger for t in back} == {"state: not flown, re-issue", "re-send (moves nothing)"}
    failed = [t for t in TRANSITIONS if t.source is DroneState.EXECUTING and t.target is DroneState.CHECKING]
    assert [t.trigger for t in failed] == ["error or timeout", "ok, maybe an earlier command's"]
    # out of `checking`, only a full-window "not flown" re-issues; a gap lands, a window not over waits
    out = {t.trigger: t.target for t in TRANSITIONS if t.source is DroneState.CHECKING}
    assert out["state: gap in the window, unknown: land"] is DroneState.LANDING
    assert out["state: window not over, wait"] is DroneState.HOLDING


def test_the_figure_is_drawn_from_the_table():
    from matplotlib.patches import FancyArrowPatch

    from uavplan.viz.state_machine import plot_state_machine, state_graph

    g = state_graph()
    assert Counter((u, v, d["trigger"]) for u, v, d in g.edges(data=True)) == Counter(
        (str(t.source), str(t.target), t.trigger) for t in TRANSITIONS)
    ax = plot_state_machine()
    pairs = {(str(t.source), str(t.target)) for t in TRANSITIONS}
    arrows = [p for p in ax.patches if isinstance(p, FancyArrowPatch)]
    assert len(arrows) == len(pairs)
    texts = "\n".join(t.get_text() for t in ax.texts)
    for t in TRANSITIONS:
        assert t.trigger in texts
        assert f"{t.source} → {t.target}" in texts
    assert {t.get_text() for t in ax.texts if t.get_text() in {s.replace("_", " ") for s in DroneState}} == {
        s.replace("_", " ") for s in DroneState}


def test_another_table_gives_another_figure_and_highlights_a_flight():
    from matplotlib.patches import FancyArrowPatch

    from uavplan.viz.state_machine import plot_state_machine

    S = DroneState
    small = [Transition(S.IDLE, "go", S.EXECUTING), Transition(S.EXECUTING, "done", S.LANDED),
             Transition(S.EXECUTING, "oops", S.FAILED)]
    flight = [(0.0, "idle", "go", "executing"), (1.0, "executing", "done", "landed")]
    ax = plot_state_machine(small, highlight=flight)
    arrows = [p for p in ax.patches if isinstance(p, FancyArrowPatch)]
    assert len(arrows) == 3
    widths = sorted(round(a.get_linewidth(), 1) for a in arrows)
    assert widths == [1.1, 2.6, 2.6]  # the two transitions flown, in colour
    assert "oops" in "\n".join(t.get_text() for t in ax.texts)
