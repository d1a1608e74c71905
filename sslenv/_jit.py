"""Compiling the hot numeric loops with numba, when it is there.

The playbook's inner loops — ERRT's tree growth, the velocity check's candidate fan, Go2Point's bisections —
are plain float arithmetic that the interpreter runs slowly. :func:`compiled` hands such a function to numba
(``nopython``, no ``fastmath``: IEEE operations in the order written, so a compiled function returns what its
Python source returns, bit for bit; ``tests/test_kernels.py`` holds every kernel to its Python reference).

Without numba (a Python version it does not support yet), or with ``SSL_SOCCER_JIT=0`` in the environment,
:func:`compiled` returns the function unchanged and the callers use their Python paths; :data:`JIT` says
which is in use. The first call of a compiled function in a process loads its machine code from numba's
on-disk cache (``__pycache__``, or ``NUMBA_CACHE_DIR``), or compiles it once (about a second per kernel).
"""

from __future__ import annotations

import os
from collections.abc import Callable
from typing import TypeVar

__all__ = ["JIT", "compiled"]

F = TypeVar("F", bound=Callable)


def _load_njit():
    if os.environ.get("SSL_SOCCER_JIT", "1").strip().lower() in ("0", "false", "no", "off"):
        return None
    try:
        from numba import njit
    except ImportError:  # pragma: no cover - numba is a dependency; this is the fallback's path
        return None
    return njit


_njit = _load_njit()
JIT: bool = _njit is not None
"""True when the compiled kernels are in use (numba importable and ``SSL_SOCCER_JIT`` not 0)."""


def compiled(fn: F) -> F:
    """``fn`` compiled by numba (cached on disk), or ``fn`` itself without numba."""
    return _njit(cache=True, nogil=True)(fn) if _njit is not None else fn
