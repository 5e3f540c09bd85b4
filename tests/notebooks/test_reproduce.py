"""``uavplan reproduce``: notebooks run headless, their figures and CSV tables collected, one report."""

from __future__ import annotations

import re
import textwrap

import pandas as pd
import pytest

from uavplan.cli import main

HEADER = """# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: percent
# ---
"""

GOOD = HEADER + textwrap.dedent("""
    # %%
    import os
    import matplotlib.pyplot as plt
    import pandas as pd
    from uavplan.reproduce import save_table
    from uavplan.viz.figures import save_figure

    fast = os.environ.get("UAVPLAN_FAST") == "1"
    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 1])
    save_figure(fig, "01_line")
    save_table(pd.DataFrame({"drone": [1, 2], "rmse_cm": [1.234, 5.678], "fast": [fast, fast]}), "01_main",
               title="The main table", main=True)
    save_table(pd.DataFrame({"n": [1]}), "01_side", title="A side table")
""")
BAD = HEADER + "\n# %%\nassert 1 == 2, 'a reproduction check that fails'\n"


def _links(report: str, kind: str) -> list[str]:
    pattern = r"!\[[^\]]*\]\((figures/[^)]+)\)" if kind == "figures" else r"\]\((tables/[^)]+\.csv)\)"
    return sorted(set(re.findall(pattern, report)))


@pytest.mark.notebook
def test_report_collects_figures_and_tables_and_reports_failures(tmp_path, monkeypatch):
    books = tmp_path / "books"
    books.mkdir()
    (books / "01_good.py").write_text(GOOD)
    (books / "02_bad.py").write_text(BAD)
    monkeypatch.chdir(tmp_path)  # a relative --out must not end up beside the notebooks
    assert main(["reproduce", "--notebooks", str(books), "--out", "out", "--fast"]) == 1  # one notebook failed
    out = tmp_path / "out"
    report = (out / "report.md").read_text()
    assert "| 01_good | ok |" in report and re.search(r"\| 02_bad \| FAILED: CellExecutionError", report)
    # the main table is shown, rounded, and both tables are linked; the figure is embedded
    assert "### The main table" in report and "| 1 | 1.23 | True |" in report
    assert _links(report, "tables") == ["tables/01_main.csv", "tables/01_side.csv"]
    assert _links(report, "figures") == ["figures/01_line.png"]
    for link in _links(report, "tables") + _links(report, "figures"):
        assert (out / link).stat().st_size > 0
    assert pd.read_csv(out / "tables" / "01_main.csv")["rmse_cm"].tolist() == [1.234, 5.678]
    assert (out / "notebooks" / "01_good.ipynb").is_file()
    assert not list(books.glob("out*")) and not (books / "figures").exists()
    assert main(["reproduce", "--notebooks", str(books), "--only", "nothing-matches"]) == 2


@pytest.mark.notebook
def test_the_experiments_are_reproduced_with_a_short_time_scale(tmp_path, capsys):
    """Notebook 09 through the main job: the thesis's three rooms flown, every listed figure and table written."""
    assert main(["reproduce", "--only", "09_experiments", "--fast", "--out", str(tmp_path)]) == 0
    report = (tmp_path / "report.md").read_text()
    assert "| 09_experiments | ok |" in report and "--fast" in report
    figures, tables = _links(report, "figures"), _links(report, "tables")
    for link in figures + tables:
        assert (tmp_path / link).stat().st_size > 0, link
    for fig in (58, 59, 60, 62, 63, 64, 66, 67, 68, 69, 70, 71):
        assert any(f"fig{fig}" in f for f in figures), fig
    assert {"tables/09_tables_IV_IX_routes.csv", "tables/09_results_thesis_vs_ours.csv",
            "tables/09_style_comparison.csv"} <= set(tables)
    # the main table: our route lengths are the thesis's, and its times and RMSE are said to be figure-only
    assert "## Main tables" in report and "Fig. 59 / Fig. 60 (real drones, not in the text)" in report
    routes = pd.read_csv(tmp_path / "tables" / "09_tables_IV_IX_routes.csv")
    assert len(routes) == 12 and (routes["thesis_length_m"] == routes["our_length_m"]).all()
    results = pd.read_csv(tmp_path / "tables" / "09_results_thesis_vs_ours.csv")
    assert len(results) == 12 and (results["rmse_true_x_cm"] > 0).all()
    assert (tmp_path / "flights").is_dir()  # the flight logs of the experiments are kept beside the report
    capsys.readouterr()
