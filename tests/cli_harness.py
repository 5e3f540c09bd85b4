"""Run ``uavplan`` commands in-process and check the promise made for bad input.

The promise (``uavplan.cli``): bad input gives exit code 2 and exactly one line on stderr that
names the file (or option) at fault, no traceback, and no output file left behind.
"""

from __future__ import annotations

import contextlib
import io
from collections.abc import Iterable
from pathlib import Path

from uavplan.cli import main


def run_cli(argv: list[str]) -> tuple[int, str, str]:
    """``uavplan ARGV`` in this process: (exit code, stdout, stderr). argparse's own
    ``SystemExit`` (usage errors, exit 2) is caught and returned like any exit code."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main([str(a) for a in argv])
        except SystemExit as exc:
            code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 2)
    return int(code), out.getvalue(), err.getvalue()


def assert_clean_rejection(argv: list[str], names: Iterable[str], *, leaves_no: Iterable[Path] = ()) -> str:
    """Assert that ``uavplan ARGV`` exits 2 with one stderr line (no traceback) mentioning one of
    ``names`` (a file or option), and that none of the ``leaves_no`` paths exists afterwards.
    Returns the line."""
    code, _out, err = run_cli(argv)
    lines = [line for line in err.splitlines() if line.strip()]
    assert code == 2, f"exit {code} for {argv}: {err!r}"
    assert "Traceback" not in err, err
    # argparse writes a usage line before its one-line error; our own errors are one line
    message = [line for line in lines if not line.startswith("usage:") and not line.startswith("  ")]
    assert len(message) == 1, f"expected one error line for {argv}, got {lines!r}"
    names = [str(n) for n in names]
    assert any(n in message[0] for n in names), f"{message[0]!r} names none of {names}"
    for p in leaves_no:
        assert not Path(p).exists(), f"{p} was left behind by {argv}"
    return message[0]


#: flights at most when an emulated fleet is landed for a gap in its state stream: at a high time
#: scale a short stall of a busy test machine is a long gap in emulated time (at 40, a 0.5 s stall
#: is 20 s), and the executor then rightly lands every drone; that rule has its own tests
#: (tests/flight/test_executor_udp.py). Any other failure, or a gap in every try, is the result.
STALL_TRIES = 2


def fly_through_stalls(argv: list[str], flown: list, capsys) -> tuple[int, str]:
    """``main(argv)`` (an emulated ``uavplan fly``) and its stdout, flown again (``flown``, the
    runs kept by the ``flown`` fixture, emptied first) if it was landed for a gap in the state."""
    for attempt in range(STALL_TRIES):
        code = main([str(a) for a in argv])
        out = capsys.readouterr().out
        if code == 0 or "gap in the state" not in out or attempt == STALL_TRIES - 1:
            break
        flown.clear()
    return code, out
