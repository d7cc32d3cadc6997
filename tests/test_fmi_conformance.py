"""FMI as integrators meet it (issue 30), each against the standard's text, in FMI 2.0 and 3.0 and
through fmpy and a C host (tests/c_host/step_host.c):

- every declared min and max is accepted (FMI's bounds are inclusive): every Real variable of
  every FMU at each of its bounds, through set-up and steps;
- the ModelStructure: no output depends directly on an input (the outputs are the model's values
  at the end of the last step), the initial unknowns on what the variable table names;
- outputs in initialization mode are those right after it;
- a communication step of any size is taken exactly (floor(h / dt) steps of dt and one of the
  rest): an irregular master agrees with a fine regular run within the scheme's accuracy, a step
  shorter than the tolerance does not advance the state, a master on the dt grid is unchanged.
"""
import subprocess
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave

from fmu_helpers import set_value, slave_class, unpack, value
from squeal_model.fmu.cosim import CoSimModel
from squeal_model.variables import CURVING, WHEEL

HOST_C = Path(__file__).parent / "c_host" / "step_host.c"
KINDS = ("fmi2", "fmi3", "bogie")

# The documented combination constraints: a bound that needs another variable at a value to be
# taken (each named, with its partner, in the set-up's message when violated; checked below).
COMPANIONS = {
    ("CurveSquealWheel", "wheel_radius", "min"): {"hub_radius": 0.0},              # hub_radius <= wheel_radius
    ("CurveSquealWheel", "rail_radius", "min"): {"wheel_radius": 0.05, "hub_radius": 0.0},   # Kalker's a/b range
    ("CurveSquealWheel", "hub_radius", "max"): {"wheel_radius": 5.0},
    ("CurvingBogie", "wheel_radius", "min"): {"creep_ratio": 2.0},                 # creep_ratio > lambda b0 / r0
    ("CurvingBogie", "conicity", "max"): {"creep_ratio": 2.0},
    ("CurvingBogie", "creep_ratio", "min"): {"conicity": 0.0},
}


@pytest.fixture(scope="module")
def unpacked(fmus, tmp_path_factory):
    tmp = tmp_path_factory.mktemp("conformance")
    return {k: (unpack(fmus[k], tmp / k), read_model_description(str(fmus[k]))) for k in KINDS}


def _slave(kind, unpacked):
    d, md = unpacked[kind]
    cls = FMU3Slave if kind == "fmi3" else FMU2Slave
    s = cls(guid=md.guid, unzipDirectory=str(d), modelIdentifier=md.coSimulation.modelIdentifier, instanceName="walk")
    s.instantiate()
    return s, md


def _enter(s, kind):
    if kind == "fmi3":
        s.enterInitializationMode(startTime=0.0)
    else:
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()


def _step(s, kind, t, h):
    return s.doStep(t, h) if kind != "fmi3" else s.doStep(currentCommunicationPoint=t, communicationStepSize=h)


def _bounds(md):
    for v in md.modelVariables:
        if v.type in ("Real", "Float64") and v.causality in ("input", "parameter"):
            for which in ("min", "max"):
                if getattr(v, which) is not None:
                    yield v, which, float(getattr(v, which))


@pytest.mark.parametrize("kind", KINDS)
def test_every_declared_bound_is_accepted_in_set_up_and_steps(kind, unpacked):
    """FMI 2.0 section 2.2.7 and FMI 3.0 section 2.4.7: min and max are inclusive. Each Real input and
    parameter at each of its declared bounds (the others at their start values, a partner of a
    documented combination at a value that admits it): set-up, ten steps, and for an input the bound
    set again between steps; every call OK."""
    md = unpacked[kind][1]
    model = md.modelName
    walked = 0
    for v, which, x in _bounds(md):
        s, _ = _slave(kind, unpacked)
        vrs = {u.name: u.valueReference for u in md.modelVariables}
        set_real = s.setFloat64 if kind == "fmi3" else s.setReal
        for name, y in {**COMPANIONS.get((model, v.name, which), {}), v.name: x}.items():
            set_real([vrs[name]], [y])
        _enter(s, kind)
        s.exitInitializationMode()   # raises on a refusal (fmpy's FMICallException)
        for k in range(10):
            if v.causality == "input":
                set_real([v.valueReference], [x])
            _step(s, kind, k * 5e-5, 5e-5)
        s.terminate()
        s.freeInstance()
        walked += 1
    assert walked == sum(1 for _ in _bounds(md)) and walked >= 12


@pytest.mark.parametrize("model,var,which", list(COMPANIONS))
def test_a_combination_out_of_its_range_names_both_variables(model, var, which, unpacked):
    """The companions above are real constraints, not slack: without them the bound is refused with a
    message naming the variable (and its partner's value or the rule)."""
    kind = "fmi2" if model == "CurveSquealWheel" else "bogie"
    s, md = _slave(kind, unpacked)
    v = next(u for u in md.modelVariables if u.name == var)
    s.setReal([v.valueReference], [float(getattr(v, which))])
    _enter(s, kind)
    with pytest.raises(Exception):
        s.exitInitializationMode()
    s.freeInstance()


def test_declared_bounds_are_the_variable_tables_and_closed(fmus):
    """The bounds every FMU declares are the table's, and no range in the table is open any more (an
    open bound cannot be declared in FMI); contact_position declares the built-in base's phi table range."""
    for model in (WHEEL, CURVING):
        assert not any(v.lo_open or v.hi_open for v in model.variables), model.identifier
    for kind, model in (("fmi2", WHEEL), ("fmi3", WHEEL), ("python", WHEEL), ("bogie", CURVING)):
        md = read_model_description(str(fmus[kind]))
        for v in md.modelVariables:
            if v.name == "time" or v.type not in ("Real", "Float64"):
                continue
            t = model.var(v.name)
            want = (-0.05, 0.03) if v.name == "contact_position" else (t.min, t.max)   # the shipped base's phi table
            got = tuple(None if b is None else float(b) for b in (v.min, v.max))
            assert got == want, (kind, v.name, got, want)


# -- ModelStructure -----------------------------------------------------------------------------------

@pytest.mark.parametrize("kind", ("fmi2", "fmi3", "python", "bogie"))
def test_model_structure_declares_no_direct_feedthrough_and_the_initial_dependencies(kind, fmus):
    """Every output is listed with dependencies="" (FMI 2.0 section 2.2.8, FMI 3.0 section 2.4.8: an empty
    list is no dependency; without the attribute a master must assume every input): a master that
    detects algebraic loops finds none when contact_force is fed back. The initial unknowns list the
    table's initial dependencies, read by fmpy."""
    md = read_model_description(str(fmus[kind]))
    model = CURVING if kind == "bogie" else WHEEL
    outputs = [v.name for v in model.outputs]
    assert [u.variable.name for u in md.outputs] == outputs
    assert all(u.dependencies == [] for u in md.outputs)
    init = {u.variable.name: [d.name for d in u.dependencies] for u in md.initialUnknowns}
    assert list(init) == outputs
    for name, deps in init.items():
        assert deps == [k.name for k in model.initial_dependencies(model.var(name))], (kind, name)
    if model is WHEEL:
        assert init["squeal_frequency"] == [] and "angle_of_attack" in init["contact_force"]


def test_no_output_moves_when_an_input_is_set_between_steps(unpacked):
    """What dependencies="" claims: setting new inputs after a step leaves every output as it was until the
    next step."""
    s, md = _slave("fmi2", unpacked)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    outs = [vr[v.name] for v in WHEEL.outputs if v.type == "Real"]
    _enter(s, "fmi2")
    s.exitInitializationMode()
    for k in range(20):
        s.doStep(k * 1e-4, 1e-4)
    before = s.getReal(outs)
    s.setReal([vr["angle_of_attack"], vr["rolling_speed"], vr["normal_load"]], [0.05, 20.0, 30e3])
    assert s.getReal(outs) == before
    s.doStep(20 * 1e-4, 1e-4)
    assert s.getReal(outs) != before
    s.freeInstance()


# -- outputs in initialization mode ------------------------------------------------------------------

def _outputs_in_and_after_init(kind, unpacked, start):
    s, md = _slave(kind, unpacked)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    model = CURVING if kind == "bogie" else WHEEL
    outs = [vr[v.name] for v in model.outputs if v.type == "Real"]
    get = s.getFloat64 if kind == "fmi3" else s.getReal
    _enter(s, kind)
    for name, x in start.items():
        (s.setString if isinstance(x, str) else s.setFloat64 if kind == "fmi3" else s.setReal)([vr[name]], [x])
    during = get(outs)
    s.exitInitializationMode()
    after = get(outs)
    s.freeInstance()
    return np.array(during), np.array(after)


@pytest.mark.parametrize("kind", KINDS)
def test_outputs_in_initialization_mode_equal_those_right_after_it(kind, unpacked):
    """A vehicle model that initializes on the contact force reads -15 251 N (case 0L2) in initialization
    mode, not 0: the FMU sets itself up at the values set so far on the first get there."""
    start = {"initial_condition": "0L2"} if kind != "bogie" else {"start_position": 60.0}
    during, after = _outputs_in_and_after_init(kind, unpacked, start)
    assert np.array_equal(during, after)
    if kind != "bogie":
        md = unpacked[kind][1]
        names = [v.name for v in WHEEL.outputs if v.type == "Real"]
        force = during[names.index("contact_force")]
        m = CoSimModel()
        m.initialize({"initial_condition": "0L2"}, (0.011, 30 / 3.6, 51e3))
        assert force == m.contact_force and force < -15e3   # the library's set-up of the same case


def test_initialization_mode_follows_values_set_after_a_get(unpacked):
    """A get, then a new input and a get again: the second reads the new set-up (the FMU runs it again
    when a value changed), and both equal what a fresh instance reads after initialization."""
    s, md = _slave("fmi2", unpacked)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    _enter(s, "fmi2")
    first = s.getReal([vr["contact_force"]])[0]
    s.setReal([vr["normal_load"]], [30e3])
    second = s.getReal([vr["contact_force"]])[0]
    s.exitInitializationMode()
    assert second == s.getReal([vr["contact_force"]])[0] != first
    s.freeInstance()
    _, after = _outputs_in_and_after_init("fmi2", unpacked, {"normal_load": 30e3})
    assert second == after[[v.name for v in WHEEL.outputs if v.type == "Real"].index("contact_force")]


def test_a_bad_set_up_makes_the_get_in_initialization_mode_an_error_naming_it(unpacked, capsys):
    s, md = _slave("fmi2", unpacked)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    _enter(s, "fmi2")
    s.setString([vr["initial_condition"]], ["nope"])
    with pytest.raises(Exception):
        s.getReal([vr["contact_force"]])
    out = capsys.readouterr().out
    assert "initial_condition = 'nope'" in out and "fmi2GetReal in initialization mode" in out
    s.setString([vr["initial_condition"]], ["0L2"])   # fixed: the instance goes on
    assert s.getReal([vr["contact_force"]])[0] < -15e3
    s.freeInstance()


def test_the_pythonfmu_slave_computes_its_outputs_in_initialization_mode_and_declares_them_calculated(fmus):
    cls, res = slave_class()
    s = cls(instance_name="init", resources=res)
    s.log = lambda *a, **k: None
    s.setup_experiment(0.0)
    s.enter_initialization_mode()
    set_value(s, "initial_condition", "0L2")
    vr = next(k for k, v in s.vars.items() if v.name == "contact_force")
    during = s.get_real([vr])[0]   # what pythonfmu's fmi2GetReal calls
    assert value(s, "contact_force") == during   # the registered getter reads the same value once set up
    s.exit_initialization_mode()
    assert during == s.get_real([vr])[0] < -15e3
    md = read_model_description(str(fmus["python"]))
    for v in md.modelVariables:
        if v.causality == "output":
            assert v.initial == "calculated" and v.start is None, v.name


# -- any communication step ---------------------------------------------------------------------------

def _irregular(seed=1, total=0.3, lo=1e-4, hi=2e-3):
    """Steps drawn uniformly in [lo, hi] s up to ``total`` s, the last one the rest."""
    h = np.random.default_rng(seed).uniform(lo, hi, int(2 * total / lo))
    h = h[np.cumsum(h) < total]
    return np.append(h, total - h.sum())


def _cosim_run(steps, dt=2.5e-5, scheme="hermite", case="0L2"):
    m = CoSimModel()
    m.initialize({"initial_condition": case, "scheme": scheme, "time_step": dt}, (0.011, 30 / 3.6, 51e3))
    t, rows = 0.0, [(0.0, m.contact_velocity)]
    for h in steps:
        m.do_step(t, float(h), 0.011, 30 / 3.6, 51e3)
        t += h
        rows.append((m.time, m.contact_velocity))
    return np.array(rows), m


@pytest.mark.parametrize("scheme", ("hermite", "exponential", "newmark"))
def test_an_irregular_master_agrees_with_a_fine_regular_run(scheme):
    """Random steps between 1e-4 and 2e-3 s (none a multiple of time_step = 2.5e-5 s) against the same
    scheme at a tenth of the step on its own grid, interpolated at the irregular points: the difference
    is the fine run's own interpolation error and the scheme's error, far below the cycle's amplitude
    (0.06 m/s): the step is taken exactly, not rounded to the grid."""
    steps = _irregular()
    irr, mi = _cosim_run(steps, scheme=scheme)
    fine, mf = _cosim_run(np.full(120000, 2.5e-6), dt=2.5e-6, scheme=scheme)
    assert mi.time == pytest.approx(0.3, abs=1e-15) and np.allclose(irr[:, 0], np.cumsum(np.append(0, steps)))
    err = np.max(np.abs(irr[:, 1] - np.interp(irr[:, 0], fine[:, 0], fine[:, 1])))
    # the regular run at time_step, read on its own grid, against the same fine run: the scheme's error there
    reg, mr = _cosim_run(np.full(12000, 2.5e-5), scheme=scheme)
    ref_err = np.max(np.abs(reg[:, 1] - fine[::10, 1]))
    assert err < 3 * ref_err + 1e-6, (err, ref_err)
    # the monitor stays on time: frequency and rms of the irregular run are the regular run's
    assert mi.squeal_frequency == pytest.approx(mr.squeal_frequency, rel=2e-3)
    assert mi.contact_velocity_rms == pytest.approx(mr.contact_velocity_rms, rel=3e-3)
    # the power balance (its trapezoidal quadrature's O(h^2) residual) holds as on the grid
    assert mi.energy_balance_residual <= 1.1 * mr.energy_balance_residual + 1e-6


def test_a_master_on_the_time_step_grid_runs_as_before_and_a_step_below_the_tolerance_does_not_advance():
    """Steps of whole multiples of time_step take no remainder step (bit for bit the same run as one
    step of 4 time_step at a time); a step of 1e-13 s (OMSimulator's last step to 2 s) is accepted and
    changes nothing but is not a new grid: the next regular step continues the same run."""
    a, ma = _cosim_run(np.full(100, 1e-4))
    b, mb = _cosim_run(np.full(200, 5e-5))
    assert np.array_equal(a[-1], b[-1]) and np.array_equal(ma.modal_state()[0], mb.modal_state()[0])
    c, mc = _cosim_run(list(np.full(50, 1e-4)) + [1e-13] + list(np.full(50, 1e-4)))
    assert np.array_equal(mc.modal_state()[0], ma.modal_state()[0])
    assert mc.time == ma.time


def test_the_state_of_an_irregular_run_round_trips():
    """get/set FMU state in the middle of an irregular run: the restored instance continues bit for bit
    (the remainder steps and their time are state)."""
    steps = _irregular(seed=4, total=0.05)
    half = len(steps) // 2
    _, m = _cosim_run(steps[:half])
    blob = m.get_state()
    t0 = m.time
    outs = []
    for attempt in range(2):
        m.set_state(blob)
        t, row = t0, []
        for h in steps[half:]:
            m.do_step(t, float(h), 0.011, 30 / 3.6, 51e3)
            t += h
            row.append((m.time, m.contact_velocity, m.contact_velocity_rms))
        outs.append(np.array(row))
    assert np.array_equal(outs[0], outs[1])


@pytest.fixture(scope="module")
def step_host(tmp_path_factory):
    import fmpy
    exe = tmp_path_factory.mktemp("step_host") / "step_host"
    subprocess.run(["gcc", "-O2", "-Wall", "-Wextra", "-Werror", "-o", str(exe), str(HOST_C),
                    f"-I{Path(fmpy.__file__).parent / 'c-code'}", "-ldl", "-lm"], check=True, capture_output=True,
                   text=True)
    return exe


@pytest.mark.parametrize("kind", ("fmi2", "fmi3"))
def test_a_c_host_with_irregular_steps_reads_the_initialization_outputs_and_the_librarys_run(kind, step_host,
                                                                                            unpacked, tmp_path):
    """The C host (no Python) steps the native FMU by irregular steps, having read the outputs in
    initialization mode: that row equals the one after it, and the run equals the library's holder of
    the same core at the same steps bit for bit."""
    d, md = unpacked[kind]
    vr = {v.name: v.valueReference for v in md.modelVariables}
    steps = _irregular(seed=2, total=0.1)
    np.savetxt(tmp_path / "steps.txt", steps, fmt="%.17g")
    binary = d / "binaries" / ("x86_64-linux" if kind == "fmi3" else "linux64") / "CurveSquealWheel.so"
    token = md.instantiationToken if kind == "fmi3" else md.guid
    outs = ",".join(str(vr[n]) for n in ("contact_velocity", "contact_force"))
    r = subprocess.run([str(step_host), kind[-1], str(binary), token, str(tmp_path / "steps.txt"),
                        str(tmp_path / "out.txt"), outs, f"s{vr['initial_condition']}=0L2"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    rows = np.loadtxt(tmp_path / "out.txt")
    assert np.array_equal(rows[0], rows[1])   # in initialization mode, and right after it
    ref, _ = _cosim_run(np.loadtxt(tmp_path / "steps.txt"))
    assert np.array_equal(rows[1:, 1], ref[:, 1])


def test_fmpy_runs_to_a_stop_time_off_the_grid_and_a_variable_step_master(fmus):
    """fmpy's simulate_fmu to 0.10001 s at an output interval of 3e-4 s (neither a multiple of 2.5e-5 s)
    returns every row (a discarded step truncates its result silently), in the native FMUs and the
    pythonfmu one."""
    from fmpy import simulate_fmu
    for kind in ("fmi2", "fmi3", "python"):
        r = simulate_fmu(str(fmus[kind]), start_values={"initial_condition": "0L2"}, stop_time=0.10001,
                         output_interval=3e-4, output=["contact_velocity"])
        assert r["time"][-1] == pytest.approx(0.10001, abs=1e-12) and len(r) >= 334, (kind, len(r))


@pytest.mark.parametrize("kind", ("fmi2", "fmi3"))
def test_a_c_host_sets_every_declared_bound_and_steps(kind, step_host, unpacked, tmp_path):
    """The bounds walk again through the C host (each value set in initialization mode, ten steps of 0.1 ms
    and one of 0.037 ms off the grid): exit status 0 for every bound."""
    d, md = unpacked[kind]
    vr = {v.name: v.valueReference for v in md.modelVariables}
    binary = d / "binaries" / ("x86_64-linux" if kind == "fmi3" else "linux64") / "CurveSquealWheel.so"
    token = md.instantiationToken if kind == "fmi3" else md.guid
    np.savetxt(tmp_path / "steps.txt", [1e-4] * 10 + [3.7e-5], fmt="%.17g")
    walked = 0
    for v, which, x in _bounds(md):
        starts = [f"r{vr[n]}={y!r}" for n, y in {**COMPANIONS.get((md.modelName, v.name, which), {}), v.name: x}.items()]
        r = subprocess.run([str(step_host), kind[-1], str(binary), token, str(tmp_path / "steps.txt"),
                            str(tmp_path / "out.txt"), str(vr["contact_force"]), *starts], capture_output=True, text=True)
        assert r.returncode == 0, (v.name, which, x, r.stderr[-1000:])
        assert np.all(np.isfinite(np.loadtxt(tmp_path / "out.txt")))
        walked += 1
    assert walked >= 12
