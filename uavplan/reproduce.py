"""``uavplan reproduce``: the main job. Every notebook executed headless, figures and a report.

Each notebook in ``notebooks/`` runs top to bottom in a fresh kernel (its closing
assertions are the reproduction checks); its figures go to ``OUT/figures`` and the
executed notebook to ``OUT/notebooks``. ``OUT/report.md`` lists what ran, how long it
took, and every figure.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from uavplan.data import REPO_ROOT


def notebooks_dir() -> Path:
    return REPO_ROOT / "notebooks"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", default="out", help="folder for figures, tables and the report (default: out)")
    parser.add_argument("--only", default=None, help="run only notebooks whose name contains this text")
    parser.add_argument("--fast", action="store_true",
                        help="shorter emulator time scales (the planning numbers are computed in full)")


def run(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from uavplan.notebook_runner import execute

    out = Path(args.out)
    figures = out / "figures"
    paths = sorted(notebooks_dir().glob("[0-9][0-9]_*.py"))
    if args.only:
        paths = [p for p in paths if args.only in p.stem]
    if not paths:
        print(f"no notebooks found in {notebooks_dir()}")
        return 2
    rows = []
    env = {"UAVPLAN_FAST": "1"} if args.fast else {}
    for path in tqdm(paths, desc="notebooks", unit="nb"):
        t0 = time.perf_counter()
        try:
            execute(path, out=out / "notebooks" / f"{path.stem}.ipynb", figures_dir=figures, env=env)
            status = "ok"
        except Exception as exc:  # a failed notebook is reported, the others still run
            status = f"FAILED: {type(exc).__name__}: {str(exc).strip().splitlines()[-1][:200]}"
        rows.append((path.stem, status, time.perf_counter() - t0))
    _write_report(out, rows, sorted(figures.glob("*.png")) if figures.is_dir() else [])
    failed = [r for r in rows if r[1] != "ok"]
    for name, status, secs in rows:
        print(f"{name:<32} {status:<8} {secs:6.1f} s")
    print(f"report: {out / 'report.md'}")
    return 1 if failed else 0


def _write_report(out: Path, rows, figures) -> None:
    out.mkdir(parents=True, exist_ok=True)
    lines = ["# uavplan: reproduction of Reibán (2021)", "",
             "| notebook | status | time [s] |", "|---|---|---|"]
    lines += [f"| {n} | {s} | {t:.1f} |" for n, s, t in rows]
    lines += ["", "## Figures", ""]
    lines += [f"### {f.stem}\n\n![{f.stem}](figures/{f.name})\n" for f in figures]
    (out / "report.md").write_text("\n".join(lines) + "\n")
