"""numba's ``njit(cache=True)`` for the search kernel, working from a read-only install.

numba caches compiled code next to the source, else in the user's cache folder; when
neither can be written (a read-only install and home folder), the cache goes to
``$TMPDIR/uavplan-numba``; if even that fails, functions compile without a cache
(correct, only slower to start).
"""

from __future__ import annotations

import os
import tempfile


def jit(fn, **options):
    """Compile ``fn`` in nopython mode, releasing the GIL, cached on disk where possible
    (``options`` go to ``numba.njit``)."""
    import numba

    try:
        return numba.njit(cache=True, nogil=True, **options)(fn)
    except RuntimeError:  # "cannot cache function ...: no locator available"
        pass
    fallback = os.path.join(tempfile.gettempdir(), "uavplan-numba")
    try:
        os.makedirs(fallback, exist_ok=True)
        numba.config.CACHE_DIR = fallback
        return numba.njit(cache=True, nogil=True, **options)(fn)
    except (OSError, RuntimeError):
        return numba.njit(cache=False, nogil=True, **options)(fn)


def inline(fn):
    """:func:`jit`, inlined into its callers by numba (``inline="always"``), for short functions
    with a loop called in a hot loop: a call of such a function costs atomic reference-count
    operations on every array it takes (more than a short scan itself; a function without a
    loop is inlined by LLVM, which then drops them). Compiling takes longer."""
    return jit(fn, inline="always")
