"""Checkpoints of long runs: what has finished survives a crash, a machine restart or a session's end, and the
same command run again plays only what is missing.

``ssl-soccer tournament ... --checkpoint RUN.jsonl`` keeps every finished game, ``ssl-soccer bench
opponent-model ... --checkpoint RUN.jsonl`` every finished series (one arm against one opponent). The file is
JSON lines: a header naming the run (its parameters, ``key``) and the code that plays it (``code``:
:func:`code_digest`), then one line per finished item (``{"id": ..., "result": ...}``), appended and flushed
to disk as each item ends. Run again with the same file, the items already there are taken from it and the
rest are played; the record is the one an uninterrupted run makes (the items are the same seeded games).

A checkpoint is refused (``ValueError``, before anything is played) when it was written for another run — other
teams, seeds, lengths, options — or by other code (a different digest of the source and the playbook): mixing
the games of two versions would report neither. A last line cut off by a crash is dropped (and the file cut
back to its last whole line); any other unreadable line is an error that names the line.
"""

from __future__ import annotations

import hashlib
import json
import os
import sys
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import Any

__all__ = ["Checkpoint", "InMemory", "code_digest", "run_missing"]

FORMAT = "ssl-soccer checkpoint 1"
_SOURCES = ("sslenv", "playbook_agent", "experiments", "learners", "plays")
_SUFFIXES = (".py", ".play", ".plb", ".lark")


def code_digest(root: str | Path | None = None) -> str:
    """SHA-256 (hex, 16 characters) of the code a run plays: every ``.py``, ``.play``, ``.plb`` and ``.lark`` file
    under the project's packages and playbook (paths and contents; caches left out). Two checkouts with the
    same files give the same digest, whatever their git state."""
    from experiments.provenance import code_root

    base = Path(root) if root is not None else code_root()
    h = hashlib.sha256()
    for top in _SOURCES:
        folder = base / top
        if not folder.is_dir():
            continue
        files = sorted(
            p for p in folder.rglob("*") if p.suffix in _SUFFIXES and p.is_file() and "__pycache__" not in p.parts
        )
        for p in files:
            h.update(p.relative_to(base).as_posix().encode())
            h.update(b"\0")
            h.update(p.read_bytes())
            h.update(b"\0")
    return h.hexdigest()[:16]


class Checkpoint:
    """One run's checkpoint file (see the module docstring).

    Args:
        path: The JSON-lines file; created (with its folder) if missing.
        key: The run's parameters (JSON values); a file written for other ones is refused.
        code: The code's digest; default :func:`code_digest`.

    Raises:
        ValueError: when the file is not a checkpoint, was written for another run or by other code, or has an
            unreadable line before its last.
    """

    def __init__(self, path: str | Path, key: dict[str, Any], code: str | None = None) -> None:
        self.path = Path(path)
        self.key = json.loads(json.dumps(key))  # as it reads back from the file
        self.code = code if code is not None else code_digest()
        self.done: dict[str, Any] = {}
        if self.path.exists() and self.path.stat().st_size > 0:
            self._load()
        else:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._start()

    def _start(self) -> None:
        """(Re)write the file as its header alone."""
        with open(self.path, "wb") as fh:
            fh.write((json.dumps({"format": FORMAT, "key": self.key, "code": self.code}) + "\n").encode())
            fh.flush()
            os.fsync(fh.fileno())

    def _load(self) -> None:
        raw = self.path.read_bytes()
        pos, n, header = 0, 0, False
        while pos < len(raw):
            nl = raw.find(b"\n", pos)
            complete = nl >= 0
            line = raw[pos : nl if complete else len(raw)]
            n += 1
            if line.strip():
                try:
                    item = json.loads(line)
                except ValueError:
                    if not complete:  # the last line, cut off by a crash while it was written
                        print(f"checkpoint {self.path}: dropped an unfinished last line", file=sys.stderr)
                        break
                    raise ValueError(f"checkpoint {self.path}, line {n}: not a JSON line ({line[:60]!r})") from None
                if not header:
                    self._check_header(item)
                    header = True
                elif isinstance(item, dict) and isinstance(item.get("id"), str) and "result" in item:
                    self.done[item["id"]] = item["result"]
                else:
                    raise ValueError(f'checkpoint {self.path}, line {n}: expected {{"id": ..., "result": ...}}')
            pos = nl + 1 if complete else len(raw)
        if not header:  # nothing whole was written: start the file again
            self._start()
            return
        with open(self.path, "r+b") as fh:
            fh.truncate(pos)
            if raw[pos - 1 : pos] != b"\n":
                fh.seek(pos)
                fh.write(b"\n")

    def _check_header(self, header: Any) -> None:
        if not (isinstance(header, dict) and header.get("format") == FORMAT):
            raise ValueError(f"{self.path} is not an ssl-soccer checkpoint (its first line has no {FORMAT!r} format)")
        theirs = header.get("key")
        if theirs != self.key:
            names = sorted(set(theirs or {}) | set(self.key))
            differ = [k for k in names if (theirs or {}).get(k) != self.key.get(k)]
            detail = "; ".join(f"{k}: {(theirs or {}).get(k)!r} there, {self.key.get(k)!r} now" for k in differ)
            raise ValueError(f"checkpoint {self.path} was written for another run ({detail}): use a new file")
        if header.get("code") != self.code:
            raise ValueError(
                f"checkpoint {self.path} was written by other code (digest {header.get('code')}, this code "
                f"{self.code}): its games would mix two versions; use a new file"
            )

    def add(self, item_id: str, result: Any) -> None:
        """Record a finished item (appended and flushed to disk at once)."""
        line = json.dumps({"id": item_id, "result": result})
        with open(self.path, "a", encoding="utf-8") as fh:
            fh.write(line + "\n")
            fh.flush()
            os.fsync(fh.fileno())
        self.done[item_id] = json.loads(line)["result"]


class InMemory:
    """The finished items of a run without a checkpoint file: :class:`Checkpoint`'s ``done`` and ``add``, kept in
    memory (results stay the objects they were)."""

    def __init__(self) -> None:
        self.done: dict[str, Any] = {}

    def add(self, item_id: str, result: Any) -> None:
        """Record a finished item."""
        self.done[item_id] = result


def run_missing(
    store: Checkpoint | InMemory,
    jobs: Sequence[Any],
    ids: Sequence[str],
    work: Callable[[Any], Any],
    workers: int,
    finished: Callable[[Any, Any], None] | None = None,
) -> list[Any]:
    """Every job's result in the order of ``jobs``: from ``store`` for the ids it has, the others computed by
    ``work(job)`` (in ``workers`` processes when more than one, ``work`` then a picklable module-level function)
    and added to ``store`` as each ends; ``finished(job, result)`` is called after each one computed."""
    todo = [(job, i) for job, i in zip(jobs, ids) if i not in store.done]

    def record(job: Any, i: str, result: Any) -> None:
        store.add(i, result)
        if finished is not None:
            finished(job, store.done[i])

    if workers > 1 and len(todo) > 1:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            futures = {pool.submit(work, job): (job, i) for job, i in todo}
            for f in as_completed(futures):
                record(*futures[f], f.result())
    else:
        for job, i in todo:
            record(job, i, work(job))
    return [store.done[i] for i in ids]
