"""Scratch folders: made under the system's temporary folder with a ``squeal_`` prefix and
removed when the process that made them ends, so that nothing of a run stays behind (unpacked
FMUs, FMU builds, SSP runs).

    d = scratch_dir("squeal_fmu_")   # removed at exit; remove(d) removes it now

The main process removes its folders at exit (``atexit``, through multiprocessing's exit
function); a worker of a process pool by multiprocessing's exit finalizers, which run there
where ``atexit`` does not (a forked worker starts with none of its parent's: it removes only
what it made). A process that ends by ``os._exit`` (the test session, after pythonfmu's
exit-time bug) calls :func:`remove_all` first. Nothing here is numerics: the standard library's
``tempfile``, ``shutil`` and ``multiprocessing.util.Finalize``.
"""
from __future__ import annotations

import os
import shutil
import tempfile
from multiprocessing import util

__all__ = ["scratch_dir", "remove", "remove_all", "PREFIX"]

PREFIX = "squeal_"
_MINE: dict = {}   # path -> Finalize, of this process


def _remove(path: str, pid: int) -> None:
    if os.getpid() == pid:   # never a folder of another process (a forked copy of this table)
        shutil.rmtree(path, ignore_errors=True)


def scratch_dir(prefix: str = PREFIX) -> str:
    """A new empty folder ``<tmp>/<prefix>XXXX`` (``prefix`` starts with ``squeal_``), removed when
    this process ends."""
    if not prefix.startswith(PREFIX):
        raise ValueError(f"prefix = {prefix!r} must start with {PREFIX!r}")
    path = tempfile.mkdtemp(prefix=prefix)
    _MINE[path] = util.Finalize(None, _remove, args=(path, os.getpid()), exitpriority=0)
    return path


def remove(path) -> None:
    """Remove a folder of :func:`scratch_dir` now (and forget it)."""
    fin = _MINE.pop(str(path), None)
    if fin is not None:
        fin()


def remove_all() -> None:
    """Remove every folder this process made with :func:`scratch_dir` (before an ``os._exit``)."""
    for path in list(_MINE):
        remove(path)
