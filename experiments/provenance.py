"""Where a result came from: the code's commit, whether the tree had uncommitted changes, the machine and when.

Every record the ``ssl-soccer`` command writes — a benchmark's (``bench NAME --json``), a tournament summary,
a pooled record — carries a ``"provenance"`` object, so a figure in the README or in ``docs/results/`` can be
traced to the code that made it without anyone having to remember which worktree they ran from:

>>> p = provenance()
>>> sorted(p) == ["commit", "cpus", "dirty", "machine", "python", "time_utc"]
True

``commit`` is the ``git`` commit of the code that was imported (the checkout holding this package, not the
working directory), None when the package is not the root of a git checkout (an installed copy) or ``git``
is missing; ``dirty`` is True
when tracked files differ from that commit (None when unknown) — a dirty record is not reproducible from the
commit alone.
"""

from __future__ import annotations

import datetime
import os
import platform
import subprocess
from pathlib import Path
from typing import Any

__all__ = ["provenance", "code_root"]

_GIT_TIMEOUT_S = 5.0


def code_root() -> Path:
    """The directory holding the ``experiments`` package (the repository root in a checkout)."""
    return Path(__file__).resolve().parent.parent


def _git(*args: str) -> str | None:
    """``git args`` in :func:`code_root`, its stripped output, or None if git fails or is missing."""
    try:
        out = subprocess.run(
            ["git", *args],
            cwd=code_root(),
            capture_output=True,
            text=True,
            timeout=_GIT_TIMEOUT_S,
            check=False,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    if out.returncode != 0:
        return None
    return out.stdout.strip()


def provenance() -> dict[str, Any]:
    """The commit, dirty flag, Python, machine, CPU count and UTC time of this run (see the module docstring)."""
    # only the package's own checkout counts (.git is a directory, or a file in a worktree): an installed copy
    # inside some other repository (a virtualenv in a project) must not report that project's commit
    commit = _git("rev-parse", "HEAD") if (code_root() / ".git").exists() else None
    if commit is not None and not (len(commit) == 40 and all(c in "0123456789abcdef" for c in commit)):
        commit = None
    dirty = None
    if commit is not None:
        status = _git("status", "--porcelain", "--untracked-files=no")
        dirty = None if status is None else bool(status)
    return {
        "commit": commit,
        "dirty": dirty,
        "python": platform.python_version(),
        "machine": f"{platform.system()} {platform.machine()}",
        "cpus": os.cpu_count(),
        "time_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
    }
