"""MovingAI loaders: terrain, coordinates, and clear errors for malformed files."""

from __future__ import annotations

import pytest

from uavplan.errors import MapFormatError
from uavplan.world import load_map, load_scen


def test_terrain_and_orientation(tmp_path):
    p = tmp_path / "m.map"
    p.write_text("type octile\nheight 2\nwidth 4\nmap\n.@TG\nSWO.\n")
    g = load_map(p)
    assert g.to_strings() == [".##.", ".##."]
    s = tmp_path / "m.scen"
    s.write_text("version 1\n0\tm.map\t4\t2\t3\t0\t0\t1\t3.41421356\n")
    (prob,) = load_scen(s)
    assert prob.start == (0, 3) and prob.goal == (1, 0)  # (row=y, column=x)


@pytest.mark.parametrize("text,field", [
    ("type octile\nheight 2\nwidth 2\n..\n..\n", "map"),
    ("type octile\nheight x\nwidth 2\nmap\n..\n..\n", "height/width"),
    ("type octile\nheight 3\nwidth 2\nmap\n..\n..\n", "map"),
    ("type octile\nheight 1\nwidth 3\nmap\n..\n", "map"),
    ("type octile\nheight 1\nwidth 2\nmap\n.?\n", "map"),
])
def test_bad_map_names_file_and_field(tmp_path, text, field):
    p = tmp_path / "bad.map"
    p.write_text(text)
    with pytest.raises(MapFormatError) as err:
        load_map(p)
    assert "bad.map" in str(err.value) and field in str(err.value)


def test_bad_scen_names_line(tmp_path):
    p = tmp_path / "bad.scen"
    p.write_text("version 1\n0\tm.map\t4\t2\t3\t0\t0\n")
    with pytest.raises(MapFormatError, match="line 2"):
        load_scen(p)
    p.write_text("0\tm.map\n")
    with pytest.raises(MapFormatError, match="version"):
        load_scen(p)
