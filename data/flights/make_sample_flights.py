"""Make the sample flight logs of data/flights/ with the emulator (run from the repository root).

    .venv/bin/python data/flights/make_sample_flights.py

Two flights of the thesis's room 3 (Reibán 2021, section IX-C: crossing routes), four
emulated drones each, at a time scale of 5, seeded: ``thesis-3-drift`` in the thesis's
command style with the experiments' drift (uavplan.experiments.EXPERIMENT_DRIFT,
our own model, not measured), ``thesis-3-exact`` in the compact style with drift off.
Each folder holds state.csv (every state line), meta.json (plan, missions with send
times, emulator seed and drift), truth.csv (the emulator's true pose), garbled.csv and
events/ (the state machines' event logs). ``uavplan analyze data/flights/thesis-3-drift``
prints their tables.
"""

from pathlib import Path

from uavplan.experiments import EXPERIMENT_DRIFT, fly_recorded, plan_room, remove_flight
from uavplan.tello.emulator import Drift

HERE = Path(__file__).resolve().parent

if __name__ == "__main__":
    _room, report = plan_room("thesis-3.json", "thesis")
    for name, style, drift in (("thesis-3-drift", "thesis", EXPERIMENT_DRIFT), ("thesis-3-exact", "compact", Drift())):
        remove_flight(HERE / name)
        flight = fly_recorded(report, HERE / name, style=style, time_scale=5.0, seed=3, drift=drift, label=name,
                              room_file="thesis-3.json")
        print(name, "all landed:", flight.fleet.all_landed)
        print(flight.analysis.table().round(2).to_string())
