"""``uavplan analyze``: the tables and figures of the sample flights, and clear errors."""

from __future__ import annotations

import json
import shutil

import pandas as pd
import pytest

from uavplan.cli import main
from uavplan.data import path
from uavplan.experiments import plan_room
from uavplan.fleet.plan_file import write_plan
from uavplan.telemetry.analysis import analyze
from uavplan.telemetry.export import read_flight


def test_analyze_prints_the_table_and_writes_the_figures(tmp_path, capsys):
    flight = path("flights", "thesis-3-drift")
    assert main(["analyze", str(flight), "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    rows = [line for line in out.splitlines() if line.strip().split(" ")[0] in {"1", "2", "3", "4"}]
    assert len(rows) == 4 and "RMSE cm" in out
    table = pd.read_csv(tmp_path / "analysis.csv", dtype={"drone": str})
    expected = analyze(read_flight(flight)).table()
    pd.testing.assert_frame_equal(table, expected, check_dtype=False, atol=1e-9)
    assert table["planned_length_m"].tolist() == [7.5, 5.5, 5.5, 7.5]  # Table IX
    for name in ("trajectories", "flight_times", "rmse", "heights", "rmse_true"):
        assert (tmp_path / f"{name}.png").read_bytes().startswith(b"\x89PNG")


def test_references_from_a_plan_when_the_log_has_no_missions(tmp_path, capsys):
    """The exact sample flight, its missions removed: the plan file gives the references."""
    flight = tmp_path / "flight"
    shutil.copytree(path("flights", "thesis-3-exact"), flight)
    meta = json.loads((flight / "meta.json").read_text())
    meta["mission"] = meta["plan"] = None
    (flight / "meta.json").write_text(json.dumps(meta))
    _room, report = plan_room("thesis-3.json", "thesis")
    write_plan(report, tmp_path / "plan.json")
    assert main(["analyze", str(flight), "--plan", str(tmp_path / "plan.json"), "--style", "compact",
                 "--align", "nearest", "--no-figures", "--out", str(tmp_path / "a")]) == 0
    table = pd.read_csv(tmp_path / "a" / "analysis.csv")
    assert table["planned_length_m"].tolist() == [7.5, 5.5, 5.5, 7.5]
    assert (table["rmse_true_total_cm"] < 0.01).all()  # an exact flight lies on its plan
    # time alignment without send times: placed at the take-off, timed by the timing model
    assert main(["analyze", str(flight), "--plan", str(tmp_path / "plan.json"), "--style", "compact",
                 "--no-figures", "--out", str(tmp_path / "b")]) == 0
    timed = pd.read_csv(tmp_path / "b" / "analysis.csv")
    assert (timed["rmse_true_total_cm"] < 10.0).all() and (timed["rmse_true_total_cm"] > 0.01).any()
    capsys.readouterr()


def test_bad_input_exits_2_and_names_it(tmp_path, capsys):
    assert main(["analyze", str(tmp_path / "nowhere")]) == 2
    assert "nowhere" in capsys.readouterr().err
    (tmp_path / "bad.xlsx").write_text("not a workbook")
    assert main(["analyze", str(tmp_path / "bad.xlsx")]) == 2
    assert "bad.xlsx" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["analyze", str(tmp_path), "--align", "dtw"])
