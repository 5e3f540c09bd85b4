"""Write the two example rooms that are not from the thesis.

``warehouse.json``
    A 60 m x 40 m x 6 m warehouse (0.5 m voxels: 120 x 80 x 12): racks 4.5 m high in
    rows with aisles, pillars on a 10 m grid, an office block with 3 m walls and a door,
    two overhead ducts, and 40 drones flying from the loading strips on the south and north
    walls to pads on the opposite side, crossing one another.
``two-doors.json``
    A 4.5 m x 3 m x 2 m room split by two walls with one-voxel doors, where the order of
    planning decides: planned as listed, drone 1 takes the low door and the middle door
    and leaves drone 2 without a route; planned the other way round both fly
    (``uavplan plan two-doors.json --try-orders 5``).
``mesh-room.obj`` and ``mesh-room.json``
    A 6 m x 4 m x 3 m room whose obstacles come from a mesh made with trimesh: a shelf, a
    round pillar, a table on four thin legs and a hanging lamp. The room file references
    the OBJ; :meth:`uavplan.world.VoxelMap.from_mesh` voxelises it.

Run from the repository root (needs trimesh)::

    .venv/bin/python data/environments/make_example_rooms.py
"""

from __future__ import annotations

from pathlib import Path

from uavplan.world.rooms import FORMAT, compact_json

HERE = Path(__file__).resolve().parent


def block(lo, hi, label):
    return {"min": [float(c) for c in lo], "max": [float(c) for c in hi], "label": label}


def warehouse() -> dict:
    blocks = []
    # racks: 1 m deep, 4.5 m high, rows along x from y = 6 m to 34 m, 2.5 m aisles, a cross aisle at x = 30-33 m
    for n, y in enumerate(range(6, 35, 4)):
        for x0, x1 in ((4, 30), (33, 46)):
            blocks.append(block((x0, y, 0), (x1, y + 1, 4.5), f"rack row {n + 1} ({x0}-{x1} m)"))
    # pillars 0.5 m square on a 10 m grid, floor to ceiling, where they do not stand in a rack
    for x in range(10, 60, 10):
        for y in range(10, 40, 10):
            if not any(b["min"][0] <= x < b["max"][0] and b["min"][1] <= y + 0.5 and y < b["max"][1] for b in blocks):
                blocks.append(block((x, y, 0), (x + 0.5, y + 0.5, 6), f"pillar at ({x}, {y}) m"))
    # office block 48-60 m x 12-28 m, walls 0.5 m thick and 3 m high, a 2 m door in the west wall
    blocks += [
        block((48, 12, 0), (60, 12.5, 3), "office south wall"),
        block((48, 27.5, 0), (60, 28, 3), "office north wall"),
        block((48, 12.5, 0), (48.5, 19, 3), "office west wall (south of the door)"),
        block((48, 21, 0), (48.5, 27.5, 3), "office west wall (north of the door)"),
        block((48, 12, 3), (60, 28, 3.5), "office ceiling"),
    ]
    # overhead ducts at 5-5.5 m across the hall
    blocks += [block((0, 15, 5), (60, 16, 5.5), "duct 1"), block((0, 25, 5), (60, 26, 5.5), "duct 2")]
    drones = []
    south, north = 3, 76  # pad rows j (y = 1.75 m and 38.25 m)
    columns = list(range(6, 106, 5))  # 20 pads per wall, 2.5 m apart
    for n, i in enumerate(columns):
        drones.append({"id": n + 1, "start_cell": [i, south], "goal_cell": [columns[-1 - n], north]})
    for n, i in enumerate(columns):
        drones.append({"id": 21 + n, "start_cell": [i + 2, north - 2], "goal_cell": [columns[(n + 7) % 20] + 2,
                                                                                         south + 2]})
    return {
        "format": FORMAT, "version": 1, "name": "warehouse",
        "description": "A 60 m x 40 m x 6 m warehouse with racks, pillars, an office block and ducts; 40 drones "
                       "cross it from the loading strips on the south and north walls. Made by make_example_rooms.py.",
        "voxel_size_m": 0.5, "size_m": [60.0, 40.0, 6.0], "origin_m": [0.0, 0.0, 0.0],
        "obstacles": {"blocks_m": blocks}, "drones": drones,
    }


def two_doors() -> dict:
    low_door, high_door, middle_door = (4, 1, 1), (4, 4, 3), (6, 2, 1)
    wall = [[4, j, k] for j in range(6) for k in range(4) if (4, j, k) not in (low_door, high_door)]
    wall += [[i, 2, k] for i in range(5, 9) for k in range(4) if (i, 2, k) != middle_door]
    return {
        "format": FORMAT, "version": 1, "name": "two-doors",
        "description": "A wall at x = 2 m with a low door (voxel 4, 1, 1) and a high door (4, 4, 3); behind it a "
                       "wall at y = 1 m with a middle door (6, 2, 1). Drone 1 can use either door, drone 2 only the "
                       "low one: planned first, drone 1 takes the low and the middle door and drone 2 has no way "
                       "left. Made by make_example_rooms.py.",
        "voxel_size_m": 0.5, "size_m": [4.5, 3.0, 2.0], "origin_m": [0.0, 0.0, 0.0],
        "obstacles": {"voxels": wall},
        "drones": [{"id": 1, "start_cell": [0, 1], "goal_cell": [7, 4]},
                   {"id": 2, "start_cell": [1, 0], "goal_cell": [7, 0]}],
    }


def mesh_room_mesh():
    import trimesh

    def box(lo, hi):
        lo, hi = [float(c) for c in lo], [float(c) for c in hi]
        centre = [(a + b) / 2 for a, b in zip(lo, hi)]
        return trimesh.creation.box(extents=[b - a for a, b in zip(lo, hi)],
                                    transform=trimesh.transformations.translation_matrix(centre))

    parts = [
        box((2.5, 0.0, 0.0), (3.0, 3.0, 2.0)),  # shelf against the south wall, 2 m high
        trimesh.creation.cylinder(radius=0.3, height=3.0, sections=32,
                                  transform=trimesh.transformations.translation_matrix([4.5, 2.75, 1.5])),
        box((0.5, 2.5, 0.7), (2.0, 3.5, 0.8)),  # table top
        trimesh.creation.icosphere(subdivisions=2, radius=0.2).apply_translation([1.25, 1.25, 2.4]),  # lamp
    ]
    for x in (0.55, 1.9):
        for y in (2.55, 3.4):
            parts.append(box((x, y, 0.0), (x + 0.05, y + 0.05, 0.7)))  # 5 cm table legs
    return trimesh.util.concatenate(parts)


def mesh_room() -> dict:
    return {
        "format": FORMAT, "version": 1, "name": "mesh-room",
        "description": "A 6 m x 4 m x 3 m room whose obstacles come from mesh-room.obj (a shelf, a round pillar, a "
                       "table on thin legs, a hanging lamp). Made by make_example_rooms.py with trimesh.",
        "voxel_size_m": 0.5, "size_m": [6.0, 4.0, 3.0], "origin_m": [0.0, 0.0, 0.0],
        "obstacles": {"mesh": {"file": "mesh-room.obj"}},
        "drones": [
            {"id": 1, "start_cell": [0, 0], "goal_cell": [11, 0]},
            {"id": 2, "start_cell": [0, 3], "goal_cell": [11, 7]},
            {"id": 3, "start_cell": [1, 7], "goal_cell": [10, 3]},
            {"id": 4, "start_cell": [4, 3], "goal_cell": [7, 6]},
        ],
    }


def main() -> None:
    (HERE / "warehouse.json").write_text(compact_json(warehouse()) + "\n")
    (HERE / "two-doors.json").write_text(compact_json(two_doors()) + "\n")
    mesh_room_mesh().export(HERE / "mesh-room.obj", include_normals=False, include_color=False,
                            include_texture=False, header=None)
    (HERE / "mesh-room.json").write_text(compact_json(mesh_room()) + "\n")
    for name in ("warehouse.json", "two-doors.json", "mesh-room.obj", "mesh-room.json"):
        print("wrote", HERE / name)


if __name__ == "__main__":
    main()
