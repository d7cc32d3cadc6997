"""The FMUs in a user's process: repeated runs, mixed masters, a host that imported the library,
two different builds side by side (issue 10). A plain install in a fresh venv: test_fresh_machine.py.

Every run here is compared with the same run in a fresh Python process, bit for bit.
"""
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from fmpy import simulate_fmu

ROOT = Path(__file__).resolve().parents[1]
CASES = ("0L2", "0L5", "V_0.1")
STOP, H = 0.2, 5e-5

FRESH_FMPY = """
import sys, numpy as np
from fmpy import simulate_fmu
r = simulate_fmu(sys.argv[1], stop_time={stop}, output_interval={h}, start_values={{"initial_condition": sys.argv[2]}},
                 output=["contact_velocity", "contact_force"])
np.save(sys.argv[3], np.column_stack([r["time"], r["contact_velocity"], r["contact_force"]]))
"""

FRESH_COSIM = """
import sys, numpy as np
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
log_output_level(CosimLogLevel.WARNING)
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy.CosimSlave import CosimLocalSlave
ex = CosimExecution.from_step_size(step_size=100_000)
i = ex.add_local_slave(local_slave=CosimLocalSlave(fmu_path=sys.argv[1], instance_name="w"))
vr = {{v.name.decode(): v.reference for v in ex.slave_variables(i)}}
ex.string_initial_value(i, vr["initial_condition"], sys.argv[2])
obs = CosimObserver.create_last_value()
ex.add_observer(observer=obs)
out = []
for _ in range(500):
    ex.step(step_count=1)
    out.append(obs.last_real_values(i, [vr["contact_velocity"]])[0])
np.save(sys.argv[3], np.array(out))
"""


def fresh(script, fmu, case, tmp_path):
    out = tmp_path / f"fresh_{abs(hash((script, str(fmu), case)))}.npy"
    proc = subprocess.run([sys.executable, "-c", textwrap.dedent(script).format(stop=STOP, h=H), str(fmu), case,
                           str(out)], capture_output=True, text=True, cwd=tmp_path, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    return np.load(out)


def here(fmu, case):
    r = simulate_fmu(str(fmu), stop_time=STOP, output_interval=H, start_values={"initial_condition": case},
                     output=["contact_velocity", "contact_force"])
    return np.column_stack([r["time"], r["contact_velocity"], r["contact_force"]])


def cosim_here(fmu, case):
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave
    ex = CosimExecution.from_step_size(step_size=100_000)
    i = ex.add_local_slave(local_slave=CosimLocalSlave(fmu_path=str(fmu), instance_name="w"))
    vr = {v.name.decode(): v.reference for v in ex.slave_variables(i)}
    ex.string_initial_value(i, vr["initial_condition"], case)
    obs = CosimObserver.create_last_value()
    ex.add_observer(observer=obs)
    out = []
    for _ in range(500):
        ex.step(step_count=1)
        out.append(obs.last_real_values(i, [vr["contact_velocity"]])[0])
    return np.array(out)


@pytest.mark.parametrize("kind", ["fmi2", "python"])
def test_a_loop_of_simulate_fmu_runs_equals_fresh_processes(fmus, kind, tmp_path):
    fmu = fmus[kind]
    got = {case: here(fmu, case) for case in CASES}  # simulate_fmu unzips and deletes a folder per run
    again = here(fmu, CASES[0])
    for case in CASES:
        assert got[case].shape == (int(round(STOP / H)) + 1, 3), case  # not truncated
        assert np.array_equal(got[case], fresh(FRESH_FMPY, fmu, case, tmp_path)), case
    assert np.array_equal(again, got[CASES[0]])


@pytest.mark.parametrize("kind", ["fmi2", "python"])
def test_simulate_fmu_then_libcosimpy_in_one_process_equal_fresh_runs(fmus, kind, tmp_path):
    fmu = fmus[kind]
    a = here(fmu, "0L2")
    b = cosim_here(fmu, "0L2")
    assert np.array_equal(a, fresh(FRESH_FMPY, fmu, "0L2", tmp_path))
    assert np.array_equal(b, fresh(FRESH_COSIM, fmu, "0L2", tmp_path))
    assert np.any(b != 0.0)


@pytest.fixture(scope="module")
def other_build(tmp_path_factory, base):
    """A second build of the FMUs whose built-in base differs (0L2's participation +10 %)."""
    import dataclasses

    from squeal_model.fmu.build import build_all
    phi = base.phi.copy()
    phi[base.index("0L2")] *= 1.1
    table = base.phi_table.copy()   # the core takes phi from the table where the base has one
    table[base.index("0L2")] *= 1.1
    other = dataclasses.replace(base, phi=phi, phi_table=table)
    return build_all(tmp_path_factory.mktemp("other_build"), base=other, quiet=True, kinds=("fmi2", "python"))


@pytest.mark.parametrize("kind", ["fmi2", "python"])
def test_two_different_builds_in_one_process_each_run_their_own(fmus, other_build, kind, tmp_path):
    a1 = here(fmus[kind], "0L2")
    b1 = here(other_build[kind], "0L2")
    a2 = here(fmus[kind], "0L2")
    b2 = here(other_build[kind], "0L2")
    assert not np.array_equal(a1, b1)
    assert np.array_equal(a1, a2) and np.array_equal(b1, b2)
    assert np.array_equal(b1, fresh(FRESH_FMPY, other_build[kind], "0L2", tmp_path))


def test_a_host_that_imported_the_library_runs_the_fmus_own_code(other_build, tmp_path):
    import squeal_model  # this process has the library (and its default base) loaded
    from squeal_model import simulate
    from fmu_helpers import fmu_settings
    before = set(sys.modules)
    got = here(other_build["python"], "0L2")
    lib = simulate("0L2", settings=fmu_settings(duration=STOP, output_interval=H))
    assert not np.array_equal(got[:, 1], lib.ud)  # not the host's base ...
    assert np.array_equal(got, fresh(FRESH_FMPY, other_build["python"], "0L2", tmp_path))  # ... the FMU's
    new = {m for m in set(sys.modules) - before if "squeal" in m.lower()}
    assert all(not m.startswith("squeal_model") for m in new), new  # the slave imports no squeal_model
    assert squeal_model.__file__.startswith(str(ROOT)) or "site-packages" in squeal_model.__file__
