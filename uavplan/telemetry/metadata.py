"""The metadata of a recorded flight: each drone's commands and when they were sent, and its result.

:func:`uavplan.telemetry.analysis.references_from_meta` reads it back, so that a recording
(``meta.json``) can be analysed without its plan.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any


def send_times(outcomes: list, commands: tuple[str, ...], start_monotonic: float, time_scale: float) -> list | None:
    """When each mission command was sent, in the recording's time base [s] (``None`` if one is missing).

    ``outcomes`` are the client's :class:`~uavplan.tello.outcome.CommandOutcome` in the
    order sent; each command takes the first not yet used outcome of the same text, and a
    re-issued command its last one.
    """
    times, i = [], 0
    for n, command in enumerate(commands):
        while i < len(outcomes) and outcomes[i].command != command:
            i += 1
        if i == len(outcomes):
            return None
        j = i
        nxt = commands[n + 1] if n + 1 < len(commands) else None
        while j + 1 < len(outcomes) and outcomes[j + 1].command == command and command != nxt:
            j += 1
        times.append((outcomes[j].sent_at - start_monotonic) * time_scale)
        i = j + 1
    return times


def mission_metadata(missions: Mapping, clients: Mapping, rec: Any, style: str) -> dict:
    """The ``mission`` metadata of a flight (see :func:`uavplan.telemetry.analysis.references_from_meta`).

    ``missions`` and ``clients`` are keyed by drone id; the send times come from each
    client's outcomes, in ``rec``'s time base.
    """
    drones = {}
    for k, m in missions.items():
        drones[str(k)] = {
            "commands": list(m.commands), "start_m": list(m.start_m), "heading_deg": m.heading_deg,
            "waypoints_m": [list(p) for p in m.waypoints_m], "predicted_time_s": m.predicted_time_s,
            "send_times": send_times(list(clients[k].outcomes), m.commands, rec.start_monotonic, rec.time_scale),
        }
    return {"style": style, "drones": drones}


def fleet_results_metadata(result: Any) -> dict:
    """The ``fleet`` metadata of a flight: drone id -> its state, steps, times and reason."""
    return {str(k): {"state": str(r.state), "steps_done": r.steps_done, "steps_total": r.steps_total,
                     "time_taken_s": r.time_taken_s, "predicted_s": r.predicted_s, "reason": r.reason}
            for k, r in result.results.items()}
