"""Timing shared by the benchmark scripts (run them as ``python benchmarks/bench_*.py``)."""

from __future__ import annotations

import gc
import math
import time


def best_of(repeat: int, fn, *args, **kwargs):
    """Best wall time [s] of ``repeat`` calls, with garbage collection paused (as timeit does),
    and the last call's result: ``(seconds, result)``."""
    best, out = math.inf, None
    for _ in range(repeat):
        gc.collect()
        gc.disable()
        try:
            t0 = time.perf_counter()
            out = fn(*args, **kwargs)
            best = min(best, time.perf_counter() - t0)
        finally:
            gc.enable()
    return best, out
