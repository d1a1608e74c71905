"""Compiling the hot numeric loops with numba, when it is there.

The playbook's inner loops — ERRT's tree growth, the velocity check's candidate fan, Go2Point's bisections —
are plain float arithmetic that the interpreter runs slowly. :func:`compiled` hands such a function to numba
(``nopython``, no ``fastmath``: IEEE operations in the order written, so a compiled function returns what its
Python source returns, bit for bit; ``tests/test_kernels.py`` holds every kernel to its Python reference).

Without numba (a Python version it does not support yet), or with ``SSL_SOCCER_JIT=0`` in the environment,
:func:`compiled` returns the function unchanged and the callers use their Python paths; :data:`JIT` says
which is in use.

The machine code is cached on disk, so only the first process compiles (about 12 s for all kernels; later
processes load it in a fraction of a second). numba keys a cached function on its own file only, while a
kernel here may inline functions of other files (the tracker's integration calls the Kalman filters'
arithmetic): a cache made before such a file changed would go on running the old code. So the cache lives
in a directory named by a hash of every file in :data:`KERNEL_SOURCES` (under ``$XDG_CACHE_HOME`` or
``~/.cache``, ``ssl-soccer/numba-<hash>``): any change to any of them starts a fresh cache. A
``NUMBA_CACHE_DIR`` set by the user is left alone.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import TypeVar

__all__ = ["JIT", "KERNEL_SOURCES", "cache_dir", "cache_is_cold", "compiled"]

F = TypeVar("F", bound=Callable)

_ROOT = Path(__file__).resolve().parent.parent
KERNEL_SOURCES = (
    "sslenv/tracking/kalman.py",
    "sslenv/tracking/_kernels.py",
    "playbook_agent/navigation/_kernels.py",
    "playbook_agent/motion/trapezoid.py",
    "playbook_agent/motion/sync_2d.py",
    "playbook_agent/evaluation/_kernels.py",
    "playbook_agent/tactics/_kernels.py",
)
"""Every module with :func:`compiled` functions, relative to the installation root (a test keeps it complete)."""


def cache_dir() -> Path:
    """The cache directory for this version of the kernel sources."""
    digest = hashlib.sha256()
    for rel in KERNEL_SOURCES:
        path = _ROOT / rel
        digest.update(rel.encode())
        digest.update(path.read_bytes() if path.exists() else b"missing")
    name = f"numba-{digest.hexdigest()[:16]}"
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "ssl-soccer"
    for root in (base, Path(tempfile.gettempdir()) / "ssl-soccer"):  # a home without write access: /tmp
        path = root / name
        try:
            path.mkdir(parents=True, exist_ok=True)
        except OSError:
            continue
        if os.access(path, os.W_OK):
            return path
    return base / name  # numba warns that it cannot cache, and compiles in every process


def _load_njit():
    if os.environ.get("SSL_SOCCER_JIT", "1").strip().lower() in ("0", "false", "no", "off"):
        return None
    try:
        import numba
        from numba import njit
    except ImportError:  # pragma: no cover - numba is a dependency; this is the fallback's path
        return None
    if not os.environ.get("NUMBA_CACHE_DIR"):
        numba.config.CACHE_DIR = str(cache_dir())
    return njit


_njit = _load_njit()
JIT: bool = _njit is not None
"""True when the compiled kernels are in use (numba importable and ``SSL_SOCCER_JIT`` not 0)."""


def compiled(fn: F) -> F:
    """``fn`` compiled by numba (cached on disk), or ``fn`` itself without numba."""
    return _njit(cache=True, nogil=True)(fn) if _njit is not None else fn


def cache_is_cold() -> bool:
    """True when the kernels are in use and this version of them has no machine code cached yet (the next
    process to plan will compile them, about 12 s): for a one-line notice before a long first step."""
    if not JIT:
        return False
    import numba

    root = Path(numba.config.CACHE_DIR) if numba.config.CACHE_DIR else cache_dir()
    return not (root.is_dir() and any(root.rglob("*.nbi")))
