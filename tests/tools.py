"""System tools the tests need beyond Python and gcc: found, or the test skips naming the
Debian package, except in the full suite (CI sets ``CI=true``; ``pytest --full-suite`` or
``SQUEAL_FULL_SUITE=1`` ask for it locally), where a missing tool is a failure, so CI still
proves everything.

One line installs them all on Debian (what ``.ci/run`` does)::

    sudo apt-get install gcc-mingw-w64-x86-64 wine wine64 valgrind calculix-ccx gcc-aarch64-linux-gnu qemu-user libtbb12
"""
from __future__ import annotations

import os
import shutil

import pytest

__all__ = ["full_suite", "require", "require_library", "skip_or_fail", "DEBIAN_PACKAGES"]

# tool -> Debian package
DEBIAN_PACKAGES = {
    "x86_64-w64-mingw32-gcc": "gcc-mingw-w64-x86-64",
    "x86_64-w64-mingw32-objdump": "binutils-mingw-w64-x86-64",
    "x86_64-w64-mingw32-nm": "binutils-mingw-w64-x86-64",
    "nm": "binutils",   # gcc's own dependency
    "aarch64-linux-gnu-nm": "binutils-aarch64-linux-gnu",
    "wine": "wine",
    "valgrind": "valgrind",
    "ccx": "calculix-ccx",
    "aarch64-linux-gnu-gcc": "gcc-aarch64-linux-gnu",
    "qemu-aarch64": "qemu-user",
    "cmake": "cmake",   # also a pip dependency of fmpy (its source builds), so usually in the venv
    "libtbb.so.12": "libtbb12",  # ecospy's libecosc.so needs it (the Ecos co-simulation engine)
}


def full_suite() -> bool:
    """True where a missing tool must fail the test: CI (CI=true) or an explicit request."""
    return os.environ.get("CI", "").lower() == "true" or os.environ.get("SQUEAL_FULL_SUITE", "") == "1"


def require(tool: str, *alternatives: str) -> str:
    """The path of ``tool`` (or of the first of ``alternatives`` found). Missing: skip with the
    Debian package named, or fail in the full suite."""
    for name in (tool, *alternatives):
        path = shutil.which(name)
        if path:
            return path
    _missing(tool)


def require_library(soname: str) -> str:
    """Load the shared library ``soname`` (e.g. ``libtbb.so.12``) through the dynamic loader;
    missing: skip with the Debian package named, or fail in the full suite."""
    import ctypes
    try:
        ctypes.CDLL(soname)
    except OSError:
        _missing(soname)
    return soname


def skip_or_fail(msg: str):
    """What this machine lacks for a test (a tool, a library, a CPU feature): skip saying so, or,
    in the full suite (CI=true), fail: CI's machine must run every test."""
    if full_suite():
        pytest.fail(msg + "; the full suite (CI=true) needs it", pytrace=False)
    pytest.skip(msg)


def _missing(tool: str):
    package = DEBIAN_PACKAGES.get(tool, tool)
    skip_or_fail(f"{tool} is not installed (Debian package {package}: sudo apt-get install {package})")
