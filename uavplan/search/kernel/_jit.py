"""numba's ``njit(cache=True)`` for the search kernel, working from a read-only install.

numba caches compiled code next to the source, else in the user's cache folder; when
neither can be written (a read-only install and home folder), the cache goes to
``$TMPDIR/uavplan-numba``; if even that fails, functions compile without a cache
(correct, only slower to start).
"""

from __future__ import annotations

import os
import tempfile


def jit(fn):
    """Compile ``fn`` in nopython mode, releasing the GIL, cached on disk where possible."""
    import numba

    try:
        return numba.njit(cache=True, nogil=True)(fn)
    except RuntimeError:  # "cannot cache function ...: no locator available"
        pass
    fallback = os.path.join(tempfile.gettempdir(), "uavplan-numba")
    try:
        os.makedirs(fallback, exist_ok=True)
        numba.config.CACHE_DIR = fallback
        return numba.njit(cache=True, nogil=True)(fn)
    except (OSError, RuntimeError):
        return numba.njit(cache=False, nogil=True)(fn)
