"""Write the thesis's three experiment rooms as uavplan room files (thesis-1/2/3.json).

Source: the shared ``data/thesis-environments.json`` (Reibán 2021, section IX, Tables
V, VII and IX), read through :func:`uavplan.data.shared_path`. Nothing else is added
except the origin: the thesis measured positions from the centre of the corner pad
(0, 0), so the room's lower corner is at ``(-0.25, -0.25, 0)`` m and voxel ``(i, j)`` has
its centre at ``(0.5 i, 0.5 j)`` m, as in the original planner's waypoints.

Run from the repository root::

    .venv/bin/python data/environments/make_thesis_rooms.py
"""

from __future__ import annotations

import json
from pathlib import Path

from uavplan.data import shared_path
from uavplan.world.rooms import FORMAT, compact_json

HERE = Path(__file__).resolve().parent


def thesis_room(room: dict, number: int) -> dict:
    """The uavplan room dict of one room of ``thesis-environments.json``."""
    v = room["voxel_m"]
    description = (f"Reibán 2021, section IX, experiment {number}: {room['size_m'][0]:g} m x {room['size_m'][1]:g} m x "
                   f"{room['size_m'][2]:g} m, voxels of {v:g} m. Made by make_thesis_rooms.py from the shared "
                   "thesis-environments.json.")
    if room.get("note"):
        description += " " + room["note"]
    return {
        "format": FORMAT,
        "version": 1,
        "name": room["name"],
        "description": description,
        "voxel_size_m": v,
        "size_m": room["size_m"],
        "origin_m": [-v / 2, -v / 2, 0.0],
        "obstacles": {"voxels": room["obstacle_voxels"]},
        "drones": [
            {"id": d["id"], "start_cell": d["start_cell"], "goal_cell": d["goal_cell"],
             "reference": {"thesis_route_length_m": d["route_length_m"]}}
            for d in room["drones"]
        ],
        "reference": {"source": "shared data/thesis-environments.json", "thesis_table": ["V", "VII", "IX"][number - 1]},
    }


def main() -> None:
    rooms = json.loads(shared_path("data", "thesis-environments.json").read_text())["rooms"]
    for number, room in enumerate(rooms, start=1):
        out = HERE / f"thesis-{number}.json"
        out.write_text(compact_json(thesis_room(room, number)) + "\n")
        print("wrote", out)


if __name__ == "__main__":
    main()
