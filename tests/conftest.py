import os
import sys

import pytest
from hypothesis import settings

sys.path.insert(0, os.path.dirname(__file__))

# Property-based tests draw the same examples on every run unless asked otherwise
# (HYPOTHESIS_PROFILE=explore draws new ones): CI stays deterministic.
settings.register_profile("ci", derandomize=True, deadline=None)
settings.register_profile("explore", deadline=None)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))


def pytest_addoption(parser):
    parser.addoption("--full-suite", action="store_true",
                     help="a missing system tool (mingw, wine, valgrind, CalculiX, qemu) fails instead of skipping "
                          "(what CI=true does)")


def pytest_configure(config):
    if config.getoption("--full-suite"):
        os.environ["SQUEAL_FULL_SUITE"] = "1"
    if os.environ.get("PYTEST_XDIST_WORKER"):   # the workers share the cores: one BLAS thread each (OpenBLAS's
        os.environ["OPENBLAS_NUM_THREADS"] = "1"  # threads spin while they wait), for the subprocesses too
        os.environ["OMP_NUM_THREADS"] = "1"
        from threadpoolctl import threadpool_limits
        threadpool_limits(1)


_EXIT_STATUS = []


def pytest_sessionfinish(session, exitstatus):
    _EXIT_STATUS.append(int(exitstatus))


@pytest.hookimpl(trylast=True)
def pytest_unconfigure(config):
    """After the last test and every other plugin's unconfigure: the recipe of docs/c_hosts.md for the
    pythonfmu FMUs the tests loaded in this process (pythonfmu's exit-time use-after-free;
    fmu_helpers), then os._exit(the session's exit status).

    The recipe reaches only the binaries still mapped. fmpy unloads a binary at freeInstance, and
    one that is really unmapped then (after a single fmpy run of the pythonfmu FMU none is left
    mapped at this point) has run pythonfmu's destructors without the call, so the heap may be
    corrupted when the C runtime frees at exit: "corrupted double-linked list", rc 134, after all
    tests had passed, in 1 of about 10 full runs even with the recipe. So the session ends without
    the C runtime's exit-time frees, once everything is written, as the CLI's worker processes that
    run the pythonfmu FMU do; tests/test_pythonfmu_exit.py keeps showing the bug itself."""
    from fmu_helpers import finalize_loaded_pythonfmu
    finalize_loaded_pythonfmu()
    from squeal_model.scratch import remove_all
    remove_all()   # the session's scratch folders (built and unpacked FMUs): os._exit runs no atexit
    _pytest_temp_cleanup(config)
    if _EXIT_STATUS:
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(_EXIT_STATUS[-1])


def _pytest_temp_cleanup(config):
    """What pytest does at exit by atexit, which os._exit skips: remove this session's lock on its numbered
    temp folder (pytest-N) and the folders beyond the retention count. Without it every session's folder
    stayed locked and was never removed (about 0.8 GB a full run)."""
    try:
        from _pytest.pathlib import LOCK_TIMEOUT, cleanup_numbered_dir
        factory = getattr(config, "_tmp_path_factory", None)
        bt = getattr(factory, "_basetemp", None)
        if bt is None or getattr(factory, "_given_basetemp", None) is not None or os.environ.get("PYTEST_XDIST_WORKER"):
            return   # no numbered folder of this process's own (--basetemp, or an xdist worker's)
        lock = bt / ".lock"
        if lock.exists():
            lock.unlink()
        try:
            keep = int(config.getini("tmp_path_retention_count"))
        except (ValueError, KeyError):
            keep = 3
        cleanup_numbered_dir(bt.parent, "pytest-", keep, bt.stat().st_mtime - LOCK_TIMEOUT)
    except Exception:  # noqa: BLE001 - housekeeping of pytest's private helpers only; the session's result stands
        pass


@pytest.fixture(scope="session")
def base():
    from squeal_model import default_base
    return default_base()


@pytest.fixture(scope="session")
def fmus():
    """{fmi2, fmi3, python: path} built once for the whole session."""
    from fmu_helpers import built_fmus
    return built_fmus()


@pytest.fixture(scope="session")
def built_fmu(fmus):
    """The native FMI 2.0 FMU."""
    return str(fmus["fmi2"])


@pytest.fixture(scope="session", autouse=True)
def _quiet_libcosim():
    try:
        from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
        log_output_level(CosimLogLevel.WARNING)
    except Exception:  # noqa: BLE001 - only the log level
        pass
    yield
