"""What a new user meets on a fresh machine with only Python and gcc (issue 18).

- the system tools the full suite needs (mingw, wine, valgrind, CalculiX, qemu, the aarch64
  cross compiler) hidden from the PATH: the tests that need them skip, naming the Debian
  package; under CI=true the same tests fail;
- a plain ``pip install .`` (no extras) into a fresh virtual environment made from inside
  this one, then ``reproduce --cases 0L2`` from another folder: the report with its figures;
- an optional package that is missing is named, with its install line, before any work.
"""
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from tools import DEBIAN_PACKAGES

ROOT = Path(__file__).resolve().parents[1]
HIDDEN = tuple(DEBIAN_PACKAGES) + ("wine64", "x86_64-w64-mingw32-gcc-win32", "qemu-aarch64-static")


def _path_without_tools(tmp_path) -> str:
    """A PATH whose folders mirror today's, minus every system tool of DEBIAN_PACKAGES."""
    dirs = []
    for k, d in enumerate(os.environ.get("PATH", "").split(os.pathsep)):
        if not os.path.isdir(d):
            continue
        mirror = tmp_path / f"bin{k}"
        mirror.mkdir()
        for name in os.listdir(d):
            if name in HIDDEN or name.startswith(("x86_64-w64-mingw32-", "aarch64-linux-gnu-", "wine", "qemu-")):
                continue
            try:
                (mirror / name).symlink_to(os.path.join(d, name))
            except OSError:
                pass
        dirs.append(str(mirror))
    return os.pathsep.join(dirs)


PROBE = textwrap.dedent("""
    import pytest
    from tools import DEBIAN_PACKAGES, require

    @pytest.mark.parametrize("tool", sorted(DEBIAN_PACKAGES))
    def test_needs(tool):
        require(tool)
""")


def test_without_the_system_tools_their_tests_skip_naming_the_package_and_fail_under_ci(tmp_path):
    path = _path_without_tools(tmp_path)
    probe = tmp_path / "probe"
    probe.mkdir()
    (probe / "test_probe.py").write_text(PROBE)
    env = {k: v for k, v in os.environ.items() if k not in ("CI", "SQUEAL_FULL_SUITE")}
    env.update(PATH=path, PYTHONPATH=str(ROOT / "tests"))
    cmd = [sys.executable, "-m", "pytest", "-q", "-rs", "-p", "no:cacheprovider", str(probe / "test_probe.py"),
           f"{ROOT / 'tests' / 'test_expm_coefficients.py'}::test_compiles_warning_free"]
    proc = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=tmp_path, timeout=300)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out[-3000:]
    for tool, package in DEBIAN_PACKAGES.items():
        assert f"{tool} is not installed (Debian package {package}" in out, (tool, out[-3000:])
    assert "passed" in out  # the gcc half of the compile test still runs
    proc = subprocess.run(cmd, capture_output=True, text=True, env=dict(env, CI="true"), cwd=tmp_path, timeout=300)
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0
    assert out.count("the full suite (CI=true) needs it") >= len(DEBIAN_PACKAGES), out[-3000:]


def test_the_fmus_build_without_the_cross_compiler(tmp_path):
    """A fresh machine has gcc only: the FMUs get their linux64 binaries and run."""
    path = _path_without_tools(tmp_path)
    script = textwrap.dedent("""
        import sys, zipfile
        from fmpy import simulate_fmu
        from squeal_model.fmu.build import build_all
        out = build_all(sys.argv[1], quiet=True, kinds=("fmi2",))
        names = zipfile.ZipFile(out["fmi2"]).namelist()
        assert not any("win64" in n for n in names), names
        r = simulate_fmu(str(out["fmi2"]), stop_time=0.01, output_interval=1e-3, output=["contact_velocity"])
        print("rows", len(r))
    """)
    env = dict(os.environ, PATH=path)
    proc = subprocess.run([sys.executable, "-c", script, str(tmp_path / "fmus")], capture_output=True, text=True,
                          env=env, cwd=tmp_path, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "rows 11" in proc.stdout


def _pip_cache_dir() -> str:
    """pip's download cache of this interpreter (XDG_CACHE_HOME, moved for the user cache the
    test checks, would move it too and download every dependency again)."""
    out = subprocess.run([sys.executable, "-m", "pip", "cache", "dir"], capture_output=True, text=True, timeout=120)
    return out.stdout.strip() if out.returncode == 0 and out.stdout.strip() else str(Path.home() / ".cache" / "pip")


def test_a_plain_install_in_a_fresh_venv_reproduces_from_another_folder(tmp_path):
    """``pip install .`` with no extras, into a venv made from inside this (virtual) environment:
    no system site packages, so everything the main job needs must be declared."""
    import shutil
    src = tmp_path / "src"
    anywhere = shutil.ignore_patterns(".git", "*.so", "__pycache__", "*.egg-info", "_kernel.c", ".pytest_cache",
                                      ".hypothesis", ".venv*")
    at_root = {"build", "dist", "report", "curve"}  # a checkout's outputs, not the package's report/ or curve.py

    def ignore(folder, names):
        return set(anywhere(folder, names)) | ({n for n in names if n in at_root} if Path(folder) == ROOT else set())

    shutil.copytree(ROOT, src, ignore=ignore)
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, timeout=300)
    py = str(venv / "bin" / "python")
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV", "PYTHONHOME")}
    env.update(XDG_CACHE_HOME=str(tmp_path / "cache"), PYTHONNOUSERSITE="1", MPLBACKEND="Agg")
    env["PIP_CACHE_DIR"] = _pip_cache_dir()   # the downloads this machine has (the install is still a fresh one)
    proc = subprocess.run([py, "-m", "pip", "install", "-q", str(src)], capture_output=True, text=True, env=env,
                          timeout=1500)
    assert proc.returncode == 0, proc.stderr[-3000:]
    work = tmp_path / "elsewhere"
    work.mkdir()
    where = subprocess.run([py, "-c", "import squeal_model; print(squeal_model.__file__)"], capture_output=True,
                           text=True, cwd=work, env=env, timeout=120).stdout.strip()
    assert where.startswith(str(venv)), where  # the installed copy, not the checkout
    proc = subprocess.run([py, "-m", "squeal_model", "reproduce", "--cases", "0L2", "--duration", "0.3", "--jobs", "1",
                           "--out", str(work / "report")], capture_output=True, text=True, cwd=work, env=env,
                          timeout=1500)
    assert proc.returncode == 0, proc.stderr[-3000:]
    report = work / "report"
    assert (report / "summary.json").exists() and (report / "report.html").exists()
    figures = sorted(p.name for p in report.glob("*.png"))
    assert len(figures) >= 5, figures
    assert all((report / f).stat().st_size > 5000 for f in figures)
    assert (tmp_path / "cache" / "squeal_model" / "fmu" / "CurveSquealWheel.fmu").exists()  # the user cache
    site = Path(where).parent.parent
    assert not list(site.rglob("*.fmu"))  # never into site-packages


@pytest.mark.parametrize("module, argv, named", [
    ("distributed", ["sweep", "--scheduler", "tcp://127.0.0.1:1"], "pip install 'dask[distributed]'"),
    ("libcosimpy", ["curve", "--master", "libcosim"], "pip install 'libcosimpy'"),
])
def test_a_missing_optional_package_is_named_before_the_work(module, argv, named, tmp_path):
    """The package is hidden (sys.modules entry None) in a fresh process; the command stops at
    once with the install line, status 2, no traceback."""
    code = (f"import sys; sys.modules[{module!r}] = None; sys.argv = ['squeal_model'] + {argv!r}; "
            "from squeal_model.cli import main; sys.exit(main())")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path, timeout=120)
    assert proc.returncode == 2, proc.stderr[-2000:]
    assert named in proc.stderr and "Traceback" not in proc.stderr
    assert not any(tmp_path.iterdir())  # nothing was written: the work never started
