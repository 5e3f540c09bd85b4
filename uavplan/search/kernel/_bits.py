"""Count trailing and leading zero bits of a uint64 in compiled code (one machine instruction).

numba's own ``trailing_zeros``/``leading_zeros`` intrinsics (LLVM's ``cttz``/``ctlz``), imported
from where numba keeps them; a pure-Python fallback for a numba that moved them (correct, slow).
"""

from __future__ import annotations

try:
    from numba.cpython.unsafe.numbers import leading_zeros, trailing_zeros
except ImportError:  # pragma: no cover  (every numba the package supports has them)
    from uavplan.search.kernel._jit import jit

    @jit
    def trailing_zeros(x):
        n = 0
        while (x >> n) & 1 == 0:
            n += 1
        return n

    @jit
    def leading_zeros(x):
        n = 0
        while (x << n) >> 63 == 0:
            n += 1
        return n
