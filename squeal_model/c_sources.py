"""The one list of the C core's sources: which files of ``squeal_model/core`` each build compiles.

``core/sources.txt`` holds one line per list, ``name: item item ...``, each item a ``.c`` file
of the core or the name of an earlier list (its files, in order). ``setup.py`` compiles the
``kernel`` list into the library's extension; ``fmu/build.py`` the ``wheel`` and ``bogie``
lists into the FMUs. A ``.c`` file of the core that is in no list is an error naming it (a
file added to the core but not to a list would otherwise leave an undefined symbol that only
shows when the library is loaded).

Standard library only: ``setup.py`` loads this module by path before the package is built.
"""
from __future__ import annotations

from pathlib import Path

__all__ = ["MANIFEST", "read_manifest", "model_sources", "unlisted", "include_dirs"]

MANIFEST = "sources.txt"


def read_manifest(core_dir) -> dict:
    """{list name: [file names]} of ``core_dir/sources.txt``; a bad line or an unknown file is a
    ValueError naming it."""
    core_dir = Path(core_dir)
    path = core_dir / MANIFEST
    lists: dict = {}
    for k, raw in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        name, sep, items = line.partition(":")
        name = name.strip()
        if not sep or not name or name in lists:
            raise ValueError(f"{path}:{k}: expected 'name: file.c ...' with a new name, got {raw!r}")
        files = []
        for item in items.split():
            if item in lists:
                files += [f for f in lists[item] if f not in files]
            elif item.endswith(".c") and (core_dir / item).is_file() and ".." not in Path(item).parts:
                if item not in files:
                    files.append(item)
            else:
                raise ValueError(f"{path}:{k}: {item!r} is neither a .c file under {core_dir} nor an earlier list")
        lists[name] = files
    return lists


def unlisted(core_dir) -> list:
    """The ``.c`` files under ``core_dir`` (paths from it) that are in no list."""
    listed = {f for files in read_manifest(core_dir).values() for f in files}
    core_dir = Path(core_dir)
    return sorted(r for r in (p.relative_to(core_dir).as_posix() for p in core_dir.rglob("*.c")) if r not in listed)


def include_dirs(core_dir) -> list:
    """The folders under ``core_dir`` that hold headers (every build passes each with -I)."""
    core_dir = Path(core_dir)
    return sorted({p.parent for p in core_dir.rglob("*.h")})


def model_sources(core_dir, name: str) -> list:
    """The file names of list ``name`` (kernel, wheel, bogie); a ValueError if the list is
    unknown or a core file is in no list."""
    lists = read_manifest(core_dir)
    if name not in lists:
        raise ValueError(f"{Path(core_dir) / MANIFEST} has no list {name!r} (lists: {', '.join(lists)})")
    missing = unlisted(core_dir)
    if missing:
        raise ValueError(f"{', '.join(missing)} in {core_dir} is in no list of {MANIFEST}: add it to the list(s) "
                         f"of the model(s) it belongs to")
    return list(lists[name])
