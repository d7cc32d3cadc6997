import json
import subprocess
import sys

import pytest


def cli(*args):
    return subprocess.run([sys.executable, "-m", "squeal_model", *args], capture_output=True, text=True, timeout=120)


def test_stability_json_has_the_documented_keys():
    r = cli("stability", "--json")
    assert r.returncode == 0
    modes = json.loads(r.stdout)["modes"]
    assert len(modes) == 37
    assert {"mode", "name", "frequency_hz", "damping_ratio", "unstable"} <= set(modes[0])
    assert sum(m["unstable"] for m in modes) == 10


def test_cases_lists_22_names():
    r = cli("cases")
    assert r.returncode == 0 and len(r.stdout.split()) == 22


def test_run_json(tmp_path):
    out = tmp_path / "r.npz"
    r = cli("run", "V_0.1", "--duration", "0.3", "--json", "--out", str(out))
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    for key in ("case", "peak_to_peak_velocity", "regime", "fundamentals_hz", "energy_balance_residual",
                "integration_seconds"):
        assert key in d
    assert d["case"] == "V_0.1" and d["regime"] in ("periodic", "quasi-periodic")
    assert out.exists()


@pytest.mark.parametrize("args, needle", [
    (("run", "nope"), "case = 'nope'"),
    (("run", "0L2", "--dt", "-1"), "dt = '-1'"),
    (("run", "0L2", "--speed", "nan"), "speed = nan"),
    (("stability", "--base", "/nonexistent.csv"), "does not exist"),
    # a run too short for its analysis (found by a user's review: an IndexError before)
    (("run", "0L2", "--duration", "1e-9"), "--duration = 1e-09 s gives 1 recorded sample(s)"),
    (("run", "0L2", "--duration", "0.01", "--output-interval", "0.5"), "the analysis needs at least 16"),
    (("map", "--nonlinear", "--alpha", "0.004:0.012:2", "--speed", "5:10:2", "--duration", "1e-6"),
     "--duration = 1e-06 s gives 1 recorded sample(s)"),
    (("sweep", "--duration", "1e-6", "--out", "never.csv"), "--duration = 1e-06 s gives 1 recorded sample(s)"),
    # ranges: MIN < MAX for N >= 2, MIN = MAX for N = 1
    (("map", "--alpha", "0.01:0.001:5", "--speed", "1:10:3"), "--alpha = '0.01:0.001:5': MIN:MAX:N needs MIN < MAX"),
    (("map", "--alpha", "0.01:0.02:3", "--speed", "5:5:3"), "--speed = '5:5:3': MIN:MAX:N needs MIN < MAX"),
    (("map", "--nonlinear", "--alpha", "0.01:0.02:1", "--speed", "1:10:3"), "--alpha = '0.01:0.02:1': MIN:MAX:N needs MIN < MAX"),
    # options of the time integration do nothing without --nonlinear; --dt must divide the map's 5e-5 s grid
    (("map", "--initial-conditions", "V_0.1", "--alpha", "0.005:0.01:2", "--speed", "5:10:2"),
     "--initial-conditions: only with --nonlinear"),
    (("map", "--nonlinear", "--dt", "3e-6", "--alpha", "0.005:0.01:2", "--speed", "5:10:2"),
     "--dt = 3e-06 s does not divide the map's 5e-5 s sampling interval"),
    (("map", "--nonlinear", "--initial-conditions", "quasi_static"), "quasi_static is not an initial condition"),
    # output files: the format before the map is computed, an unwritable path as an error, not a traceback
    (("map", "--alpha", "0.01:0.02:3", "--speed", "1:10:3", "--out", "m.txt"), "--out = 'm.txt': the figure's format"),
    (("run", "0L2", "--duration", "0.01", "--out", "/nonexistent/dir/x.npz"), "cannot use the file '/nonexistent/dir/x.npz'"),
])
def test_bad_input_exits_nonzero_without_traceback(args, needle):
    r = cli(*args)
    assert r.returncode == 2, r.stderr
    assert needle in r.stderr
    assert "Traceback" not in r.stderr and "unexpected" not in r.stderr


def test_map_nonlinear_takes_the_generic_base_by_name_as_map_does():
    r = cli("map", "--nonlinear", "--base", "fe-generic", "--alpha", "0.005:0.01:2", "--speed", "5:10:2",
            "--duration", "0.05", "--json")
    assert r.returncode == 0, r.stderr   # before: "modal base file 'fe-generic' does not exist"
    d = json.loads(r.stdout)
    assert d["runs"] == 12 and d["failed"] == 0


def test_sweep_defaults_work_with_another_base(tmp_path):
    """A velocity sweep needs no mode set; 'all_unstable' is the base's own unstable modes where it
    does not name the paper's ten (before: "mode = 'mode16' is not in the modal base")."""
    r = cli("sweep", "--base", "fe-generic", "--duration", "0.05", "--out", str(tmp_path / "v.csv"), "--quiet")
    assert r.returncode == 0, r.stderr
    r = cli("sweep", "--base", "fe-generic", "--kind", "modal", "--duration", "0.05", "--out", str(tmp_path / "m.csv"),
            "--quiet")
    assert r.returncode == 0, r.stderr
    from squeal_model import ModelParameters, stability
    from squeal_model.wheel.generic_base import generic_base
    b = generic_base()
    st = stability(b, ModelParameters())
    row = (tmp_path / "m.csv").read_text().splitlines()[1].split(",")
    assert row[4] == "+".join(b.names[i] for i in st.unstable.nonzero()[0])


def test_a_whole_number_option_out_of_range_is_printed_as_given():
    r = cli("sweep", "--workers", "0", "--duration", "0.05", "--out", "never.csv")
    assert r.returncode == 2 and "workers = 0 is outside the allowed range [1, 1024]" in r.stderr, r.stderr


@pytest.mark.parametrize("scheme, dt", [("hermite", None), ("hermite", "2.5e-5"), ("exponential", "3e-6")])
def test_every_scheme_runs_at_its_defaults_the_output_interval_following_the_step(scheme, dt, tmp_path):
    """`run 0L2 --scheme hermite` (with or without --dt 2.5e-5) stopped on "output_interval = 1e-05 s is not a
    positive integer multiple of dt" (issue 27): the default interval is now 1e-5 s where dt divides it, else
    the smallest multiple of dt above it; the run's samples are that far apart."""
    out = tmp_path / "r.npz"
    r = cli("run", "0L2", "--scheme", scheme, *(["--dt", dt] if dt else []), "--duration", "0.02", "--json",
            "--out", str(out))
    assert r.returncode == 0, r.stderr
    import numpy as np
    step = float(dt or 2.5e-5)
    want = 1e-5 if abs(1e-5 / step - round(1e-5 / step)) < 1e-9 else step * np.ceil(1e-5 / step - 1e-9)
    t = np.load(out)["t"]
    assert t[1] - t[0] == pytest.approx(want, rel=1e-12) and json.loads(r.stdout)["dt"] == step


def test_the_library_settings_follow_the_step_and_an_explicit_interval_is_kept():
    import dataclasses
    from squeal_model import IntegrationSettings, simulate
    s = IntegrationSettings(scheme="hermite", dt=2.5e-5).validate()   # the README's snippet
    assert s.output_interval == 2.5e-5 and s.record_every == 1
    assert dataclasses.replace(s, dt=1e-6).output_interval == 1e-5   # the default follows a replaced dt
    assert IntegrationSettings().output_interval == 1e-5                # the paper's recording, unchanged
    assert IntegrationSettings(dt=3e-6).output_interval == pytest.approx(1.2e-5, rel=1e-15)
    with pytest.raises(Exception, match="output_interval = 1e-05 s is not a positive integer multiple"):
        IntegrationSettings(scheme="hermite", dt=2.5e-5, output_interval=1e-5).validate()   # given: checked
    res = simulate("0L2", settings=IntegrationSettings(scheme="hermite", dt=2.5e-5, duration=0.01))
    assert len(res.t) == 401 and res.t[1] == 2.5e-5


def test_run_takes_a_mode_of_the_base_and_a_custom_initial_condition(tmp_path):
    """Issue 27: `run` refused a mode (`1`, `mode1`) that `hb` accepts; now a mode of the base by name or number
    is a modal disturbance of it (eps 0.1, or --epsilon), `custom` takes --kind/--epsilon/--modes, and an
    unknown name lists what is allowed."""
    by_number = cli("run", "6", "--duration", "0.03", "--json")
    by_name = cli("run", "0L2", "--duration", "0.03", "--json")
    a, b = json.loads(by_number.stdout), json.loads(by_name.stdout)
    a.pop("integration_seconds"), b.pop("integration_seconds")
    assert by_number.returncode == 0 and a == b   # mode 6 is 0L2
    custom = cli("run", "custom", "--kind", "modal", "--modes", "0L2", "--epsilon", "0.1", "--duration", "0.03",
                 "--json")
    assert json.loads(custom.stdout)["peak_to_peak_velocity"] == json.loads(by_name.stdout)["peak_to_peak_velocity"]
    other = cli("run", "mode16", "--epsilon", "0.5", "--duration", "0.03", "--json")
    assert other.returncode == 0, other.stderr
    bad = cli("run", "nope")
    assert bad.returncode == 2 and "nor a mode of the base (names WS1, WS2" in bad.stderr and "numbers 1..37" in bad.stderr
    mixed = cli("run", "0L2", "--modes", "0L3")
    assert mixed.returncode == 2 and "kind and modes go with case = 'custom'" in mixed.stderr


def test_all_unstable_means_this_bases_unstable_modes():
    """On the shipped base All_unstable_V* are Table 3's ten modes; on a base without them (the generic FE
    wheel has no mode16 / mode26) they are that base's own unstable modes at the operating point."""
    from squeal_model import ModelParameters, default_base, stability
    from squeal_model.physics.initial_conditions import UNSTABLE_MODES, resolve
    from squeal_model.wheel.generic_base import generic_base
    assert resolve("All_unstable_V1.0", default_base()).modes == UNSTABLE_MODES
    fe = generic_base()
    st = stability(fe, ModelParameters())
    ic = resolve("All_unstable_V1.0", fe)
    assert ic.kind == "modal" and ic.epsilon == 1.0
    assert ic.modes == tuple(n for n, u in zip(fe.names, st.unstable) if u) and len(ic.modes) >= 3


def test_a_baked_base_runs_its_own_all_unstable_case_in_the_core():
    """The core (every FMU, the library's holder) carries the cases of its built-in base: on the FE wheel
    All_unstable_V1.0 is that wheel's unstable modes, and the holder's run equals the library's."""
    import numpy as np
    from squeal_model import IntegrationSettings, simulate
    from squeal_model.fmu.cosim import CoSimModel
    from squeal_model.physics.initial_conditions import resolve
    from squeal_model.wheel.generic_base import generic_base
    fe = generic_base()
    m = CoSimModel(fe)
    m.initialize({"initial_condition": "All_unstable_V1.0", "scheme": "hermite", "time_step": 2.5e-5},
                 (0.011, 30 / 3.6, 51e3))
    got = [m.contact_velocity]
    for k in range(100):
        m.do_step(k * 2.5e-5, 2.5e-5, 0.011, 30 / 3.6, 51e3)
        got.append(m.contact_velocity)
    lib = simulate(resolve("All_unstable_V1.0", fe), fe,
                   settings=IntegrationSettings(scheme="hermite", dt=2.5e-5, duration=2.5e-3))
    assert np.array_equal(np.array(got), lib.ud)
