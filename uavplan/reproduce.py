"""``uavplan reproduce``: the main job. Every notebook executed headless, figures, tables and a report.

Each notebook in ``notebooks/`` runs top to bottom in a fresh kernel (its closing
assertions are the reproduction checks; notebook 09 flies the thesis's three experiments
on the emulator); its figures go to ``OUT/figures`` (:func:`uavplan.viz.figures.save_figure`),
its tables to ``OUT/tables`` as CSV (:func:`save_table`), and the executed notebook to
``OUT/notebooks``. ``OUT/report.md`` lists what ran and how long it took, shows the main
tables, links every table and shows every figure.

Notebooks write tables with :func:`save_table`; when the environment variable
``UAVPLAN_TABLES`` names a folder (``uavplan reproduce`` sets it) the table is written
there, otherwise nothing is written:

>>> import os, tempfile, pandas as pd
>>> with tempfile.TemporaryDirectory() as d:
...     os.environ["UAVPLAN_TABLES"] = d
...     p = save_table(pd.DataFrame({"drone": [1], "rmse_cm": [2.5]}), "demo", title="Demo", main=True)
...     del os.environ["UAVPLAN_TABLES"]
...     sorted(f.name for f in Path(d).iterdir())
['demo.csv', 'demo.json']
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import time
from pathlib import Path
from typing import Any

from uavplan.data import REPO_ROOT

__all__ = ["TABLES_ENV", "markdown_table", "notebooks_dir", "save_table", "tables_dir"]

TABLES_ENV = "UAVPLAN_TABLES"


def notebooks_dir() -> Path:
    return REPO_ROOT / "notebooks"


def tables_dir() -> Path | None:
    """The folder tables go to, or None when tables are only shown."""
    d = os.environ.get(TABLES_ENV)
    return Path(d) if d else None


def save_table(frame: Any, name: str, *, title: str | None = None, main: bool = False, digits: int = 2
               ) -> Path | None:
    """Write a pandas DataFrame as ``<UAVPLAN_TABLES>/<name>.csv``; returns the path or None.

    ``title`` and ``main`` go to ``<name>.json``: a main table is shown in the report
    (numbers rounded to ``digits``), the others are linked.
    """
    d = tables_dir()
    if d is None:
        return None
    d.mkdir(parents=True, exist_ok=True)
    out = d / f"{name}.csv"
    frame.to_csv(out, index=False)
    (d / f"{name}.json").write_text(json.dumps({"title": title or name, "main": bool(main), "digits": digits}) + "\n")
    return out


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", default="out", help="folder for figures, tables and the report (default: out)")
    parser.add_argument("--only", default=None, help="run only notebooks whose name contains this text")
    parser.add_argument("--fast", action="store_true",
                        help="shorter emulator time scales (the planning numbers are computed in full)")
    parser.add_argument("--notebooks", default=None, metavar="DIR",
                        help="run the notebooks of another folder (default: the repository's notebooks/)")


def run(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from uavplan.notebook_runner import execute

    out = Path(args.out)
    figures, tables = out / "figures", out / "tables"
    source = Path(args.notebooks) if getattr(args, "notebooks", None) else notebooks_dir()
    paths = sorted(source.glob("[0-9][0-9]_*.py"))
    if args.only:
        paths = [p for p in paths if args.only in p.stem]
    if not paths:
        print(f"no notebooks found in {source}")
        return 2
    rows = []
    env = {TABLES_ENV: str(tables.resolve())}
    if args.fast:
        env["UAVPLAN_FAST"] = "1"
    for path in tqdm(paths, desc="notebooks", unit="nb"):
        t0 = time.perf_counter()
        try:
            execute(path, out=out / "notebooks" / f"{path.stem}.ipynb", figures_dir=figures.resolve(), env=env)
            status = "ok"
        except Exception as exc:  # a failed notebook is reported, the others still run
            status = f"FAILED: {failure_text(exc)}"
        rows.append((path.stem, status, time.perf_counter() - t0))
    _write_report(out, rows, _in_order(figures.glob("*.png")) if figures.is_dir() else [],
                  _in_order(tables.glob("*.csv")) if tables.is_dir() else [], args.fast)
    failed = [r for r in rows if r[1] != "ok"]
    for name, status, secs in rows:
        print(f"{name:<32} {status:<8} {secs:6.1f} s")
    print(f"report: {out / 'report.md'}")
    return 1 if failed else 0


_ANSI = re.compile(r"\x1b\[[0-9;]*m")


def failure_text(exc: BaseException) -> str:
    """One line saying why a notebook failed: the error and, for a cell error, the failing line.

    >>> failure_text(ValueError("bad\\n----> 3 assert x == 2  # the check\\nAssertionError: "))
    'ValueError: AssertionError: (at: assert x == 2  # the check)'
    """
    lines = [_ANSI.sub("", line).strip() for line in str(exc).strip().splitlines()]
    last = lines[-1] if lines else ""
    marked = [line for line in lines if line.startswith("---->")]
    where = ""
    if marked:
        where = " (at: " + re.sub(r"^---->\s*\d*\s*", "", marked[-1])[:160] + ")"
    return f"{type(exc).__name__}: {last[:200]}{where}".replace("|", "/")


def _in_order(paths: Any) -> list[Path]:
    """By notebook (the name's number), then in the order the notebook wrote them."""
    return sorted(paths, key=lambda p: (p.stem.split("_")[0], p.stat().st_mtime_ns, p.name))


def _cell(value: Any, digits: int) -> str:
    if isinstance(value, float):
        if math.isnan(value):
            return "–"
        return f"{value:.{digits}f}"
    return str(value).replace("|", "\\|")


def markdown_table(frame: Any, digits: int = 2) -> str:
    """A DataFrame as a Markdown table (floats to ``digits`` decimals, NaN as a dash).

    >>> import pandas as pd
    >>> print(markdown_table(pd.DataFrame({"drone": [1, 2], "rmse [cm]": [2.345, float("nan")]})))
    | drone | rmse [cm] |
    |---|---|
    | 1 | 2.35 |
    | 2 | – |
    """
    head = "| " + " | ".join(str(c) for c in frame.columns) + " |"
    rule = "|" + "---|" * len(frame.columns)
    body = ["| " + " | ".join(_cell(v, digits) for v in row) + " |" for row in frame.itertuples(index=False)]
    return "\n".join([head, rule, *body])


def _table_info(path: Path) -> dict:
    side = path.with_suffix(".json")
    info = {"title": path.stem, "main": False, "digits": 2}
    if side.is_file():
        info.update(json.loads(side.read_text()))
    return info


def _write_report(out: Path, rows, figures, tables=(), fast: bool = False) -> None:
    import pandas as pd

    out.mkdir(parents=True, exist_ok=True)
    lines = ["# uavplan: reproduction of Reibán (2021)", "",
             f"Every notebook executed headless{' with short emulator time scales (--fast)' if fast else ''}; "
             "the flights are on the package's Tello emulator, not on real drones.", "",
             "| notebook | status | time [s] |", "|---|---|---|"]
    lines += [f"| {n} | {s} | {t:.1f} |" for n, s, t in rows]
    infos = [(p, _table_info(p)) for p in tables]
    main = [(p, i) for p, i in infos if i["main"]]
    if main:
        lines += ["", "## Main tables", ""]
        for p, info in main:
            lines += [f"### {info['title']}", "", markdown_table(pd.read_csv(p), info["digits"]), "",
                      f"([{p.name}](tables/{p.name}))", ""]
    if infos:
        lines += ["", "## Tables (CSV)", ""]
        lines += [f"- [{p.name}](tables/{p.name}): {i['title']}" for p, i in infos]
    lines += ["", "## Figures", ""]
    lines += [f"### {f.stem}\n\n![{f.stem}](figures/{f.name})\n" for f in figures]
    (out / "report.md").write_text("\n".join(lines) + "\n")
