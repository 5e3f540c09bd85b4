"""The flight tests' retry on a stalled machine: one more flight after a landing for a state gap only."""

from __future__ import annotations

import tests.cli_harness as harness


def fake_main(outcomes):
    """A ``main`` that prints and returns the next of ``outcomes`` ``(code, stdout)``."""
    calls = []

    def main(argv):
        code, out = outcomes[len(calls)]
        calls.append(argv)
        print(out)
        return code
    return main, calls


def test_a_landing_for_a_state_gap_is_flown_once_more(monkeypatch, capsys):
    main, calls = fake_main([(3, "'up 50': not known whether it was flown (a 21.3 s gap in the state)"), (0, "ok")])
    monkeypatch.setattr(harness, "main", main)
    flown = [{"run": 1}]
    assert harness.fly_through_stalls(["fly", "plan.json"], flown, capsys) == (0, "ok\n")
    assert len(calls) == 2 and flown == []  # the stalled run's record was dropped


def test_any_other_failure_or_a_second_gap_is_the_result(monkeypatch, capsys):
    main, calls = fake_main([(2, "plan.json: bad file")])
    monkeypatch.setattr(harness, "main", main)
    assert harness.fly_through_stalls(["fly", "plan.json"], [], capsys)[0] == 2 and len(calls) == 1
    gap = (3, "a 9.0 s gap in the state")
    main, calls = fake_main([gap] * harness.STALL_TRIES)
    monkeypatch.setattr(harness, "main", main)
    assert harness.fly_through_stalls(["fly", "plan.json"], [], capsys)[0] == 3
    assert len(calls) == harness.STALL_TRIES
