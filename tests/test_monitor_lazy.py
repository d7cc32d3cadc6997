"""The monitor's spectrum on demand (sq_wheel_monitor.c): at a refresh the core keeps the window and
takes its FFT, peak and sound power the first time squeal_frequency, sound_power_level or
sound_power_level_a is read. Whatever a master reads, in whichever order, at whichever
communication points, and across get/set/serialize of the state, every value read equals the
value of a run that reads every output right after every step (which takes the spectrum at every
refresh before anything else happens, as the eager monitor did), bit for bit: through the
library's holder of the core (CoSimModel), the native FMI 2.0 and 3.0 FMUs, and the pythonfmu slave.
The FFT's windowed entry point is checked against the plain one of the windowed signal."""
import numpy as np
import pytest
from fmpy import read_model_description

from fmu_helpers import make_slave, unpack, value
from squeal_model import _kernel
from squeal_model.fmu.cosim import CoSimModel

MON = ("squeal_frequency", "sound_power_level", "sound_power_level_a")
ALL = ("contact_velocity", "contact_force", "contact_velocity_rms", *MON, "energy_balance_residual")
H = 1e-3
N = 140                      # 0.14 s: the 50 ms window full after 50 steps, a refresh every 10 steps
INPUTS = (0.011, 30 / 3.6, 51e3)
START = {"initial_condition": "0L8"}


def alpha(k):
    return 0.011 if k < 90 else 0.0105   # an input change: the spectrum moves


# -- the faces: step k, read names, save / restore the state -----------------------------------------
class Core:
    def __init__(self, base=None, start=START):
        self.m = CoSimModel(base)
        self.m.initialize(dict(start), INPUTS)
        self.pos = start.get("contact_position")

    def step(self, k, pos=None):
        self.m.do_step(k * H, H, alpha(k), INPUTS[1], INPUTS[2], pos)

    def read(self, names):
        return [self.m.get(n) for n in names]

    def save(self):
        return self.m.get_state()

    def restore(self, s):
        self.m.set_state(s)


class Fmi2:
    def __init__(self, fmu, start=START):
        from fmpy.fmi2 import FMU2Slave
        md = read_model_description(str(fmu))
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.s = FMU2Slave(guid=md.guid, unzipDirectory=str(unpack(fmu)),
                           modelIdentifier=md.coSimulation.modelIdentifier, instanceName="lazy2")
        self.s.instantiate()
        for k, v in start.items():
            (self.s.setString if isinstance(v, str) else self.s.setReal)([self.vr[k]], [v])
        self.s.setupExperiment(startTime=0.0)
        self.s.enterInitializationMode()
        self.s.exitInitializationMode()

    def step(self, k, pos=None):
        self.s.setReal([self.vr["angle_of_attack"]], [alpha(k)])
        if pos is not None:
            self.s.setReal([self.vr["contact_position"]], [pos])
        self.s.doStep(k * H, H)

    def read(self, names):
        return list(self.s.getReal([self.vr[n] for n in names]))

    def save(self):   # through the serialized bytes: what a master stores
        st = self.s.getFMUstate()
        b = self.s.serializeFMUstate(st)
        self.s.freeFMUstate(st)
        return b

    def restore(self, b):
        st = self.s.deSerializeFMUstate(b)
        self.s.setFMUstate(st)
        self.s.freeFMUstate(st)

    def close(self):
        self.s.terminate()
        self.s.freeInstance()


class Fmi3(Fmi2):
    def __init__(self, fmu, start=START):
        from fmpy.fmi3 import FMU3Slave
        md = read_model_description(str(fmu))
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.s = FMU3Slave(guid=md.guid, unzipDirectory=str(unpack(fmu)),
                           modelIdentifier=md.coSimulation.modelIdentifier, instanceName="lazy3")
        self.s.instantiate()
        for k, v in start.items():
            (self.s.setString if isinstance(v, str) else self.s.setFloat64)([self.vr[k]], [v])
        self.s.enterInitializationMode(startTime=0.0)
        self.s.exitInitializationMode()

    def step(self, k, pos=None):
        self.s.setFloat64([self.vr["angle_of_attack"]], [alpha(k)])
        if pos is not None:
            self.s.setFloat64([self.vr["contact_position"]], [pos])
        self.s.doStep(k * H, H)

    def read(self, names):
        return list(self.s.getFloat64([self.vr[n] for n in names]))

    def save(self):   # the state object itself (FMI 3.0 get/set without serializing)
        return self.s.getFMUState()

    def restore(self, st):
        self.s.setFMUState(st)


class Slave:
    def __init__(self, start=START):
        self.s = make_slave(**start)
        self.by_name = {v.name: v for v in self.s.vars.values()}

    def step(self, k, pos=None):
        self.by_name["angle_of_attack"].setter(alpha(k))
        assert self.s.do_step(k * H, H)

    def read(self, names):
        return [value(self.s, n) for n in names]


def reference(face):
    """Every output read right after every step: ref[k] (k = 0..N-1) in the order of ALL."""
    out = []
    for k in range(N):
        face.step(k)
        out.append(face.read(ALL))
    return np.array(out)


def check_lazy_reads(face, ref):
    """Reads of a master that skips most of them: each value equals ref bit for bit. Returns the count."""
    checked = 0
    for k in range(N):
        face.step(k)
        if k % 3 == 0:
            got = face.read(("contact_velocity", "contact_force"))   # the contact outputs only
            assert got == list(ref[k, :2]), k
        if k % 17 == 5 or k in (59, 60, 61):
            order = MON[::-1] if k % 2 else MON
            got = dict(zip(order, face.read(order)))   # all three, either order
            for n in MON:
                assert got[n] == ref[k, ALL.index(n)], (k, n)
                checked += 1
        elif k % 23 == 11:
            n = MON[k % 3]                             # one of them, read twice
            assert face.read((n,)) == face.read((n,)) == [ref[k, ALL.index(n)]], (k, n)
            checked += 1
    return checked


def nontrivial(ref):
    f = ref[:, ALL.index("squeal_frequency")]
    lwa = ref[:, ALL.index("sound_power_level_a")]
    assert len(set(f[f > 0])) >= 5 and len(set(lwa[lwa > 0])) >= 5 and lwa[-1] > 60.0


# -- the tests --------------------------------------------------------------------------------------
def test_the_fft_windowed_entry_point_equals_the_transform_of_the_windowed_signal():
    for n in (1000, 999, 250, 64, 17):
        x = np.random.default_rng(n).normal(1.0, 0.3, n)
        w, mean = np.hanning(n), float(np.mean(x))
        got = _kernel.power_spectrum(x, mean, w)
        assert np.array_equal(got, _kernel.power_spectrum((x - mean) * w))
        ref = np.abs(np.fft.rfft((x - mean) * w)) ** 2
        assert np.allclose(got, ref, rtol=1e-11, atol=1e-11 * ref.max())


def test_the_core_reads_on_demand_equal_reading_every_output_at_every_step():
    ref = reference(Core())
    nontrivial(ref)
    assert check_lazy_reads(Core(), ref) > 20


def test_a_state_saved_with_a_spectrum_pending_restores_the_same_outputs():
    ref = reference(Core())
    for k_save in (60, 71):                       # right after a refresh; some steps after one
        m = Core()
        for k in range(k_save + 1):
            m.step(k)                             # nothing of the monitor read
        saved = m.save()
        for k in range(k_save + 1, k_save + 25):  # on, over two refreshes never read
            m.step(k)
        m.restore(saved)
        assert m.read(MON) == list(ref[k_save, 3:6])
        for k in range(k_save + 1, N):
            m.step(k)
            if k % 4 == 0:
                assert m.read(ALL) == list(ref[k]), k
        # a state restored into an instance with its own refresh pending replaces it
        m2 = Core()
        for k in range(k_save + 8):
            m2.step(k)
        m2.restore(saved)
        assert m2.read(MON[::-1]) == list(ref[k_save, 3:6][::-1])


def test_a_contact_move_after_a_refresh_keeps_the_sound_power_of_the_old_point():
    from test_contact_position import ramp
    from test_phi_table import table_base
    base = table_base()
    start = {"initial_condition": "V_0.1", "contact_position": ramp(0)}

    def pos(k):   # moves at steps that follow refreshes (k % 10 == 0) and at others
        return ramp(3 * k) if k % 10 in (1, 4) else None

    every = Core(base, start)
    ref = []
    for k in range(N):
        every.step(k, pos(k))
        ref.append(every.read(ALL))
    ref = np.array(ref)
    assert len(set(ref[60:, ALL.index("sound_power_level")])) >= 5
    lazy = Core(base, start)
    for k in range(N):
        lazy.step(k, pos(k))
        if k % 10 == 4:
            assert lazy.read(MON) == list(ref[k, 3:6]), k


@pytest.mark.parametrize("kind", ["fmi2", "fmi3"])
def test_native_fmu_reads_on_demand_equal_reading_every_output(fmus, kind):
    face = Fmi2 if kind == "fmi2" else Fmi3
    r = face(fmus[kind])
    ref = reference(r)
    r.close()
    nontrivial(ref)
    assert np.array_equal(ref, reference(Core()))   # the FMU is the core
    lazy = face(fmus[kind])
    assert check_lazy_reads(lazy, ref) > 20
    lazy.close()
    m = face(fmus[kind])                            # get/set (FMI 2.0: serialized) with a refresh pending
    for k in range(71):
        m.step(k)
    saved = m.save()
    for k in range(71, 95):
        m.step(k)
    m.restore(saved)
    assert m.read(MON[::-1]) == list(ref[70, 3:6][::-1])
    for k in range(71, N):
        m.step(k)
        if k % 9 == 0:
            assert m.read(MON) == list(ref[k, 3:6]), k
    m.close()


def test_the_pythonfmu_slave_reads_on_demand_equal_reading_every_output():
    ref = reference(Slave())
    assert check_lazy_reads(Slave(), ref) > 20


def test_after_a_discarded_step_and_terminate_the_pending_spectrum_gives_the_last_values(fmus):
    """A step refused mid-run (a NaN load: fmi2Discard) leaves the outputs of the last good step; a
    spectrum pending from that step's refresh, read after the refusal and after fmi2Terminate, is
    the one a master reading at every step saw."""
    from fmpy.fmi1 import FMICallException
    ref = reference(Core())
    k_fail = 80                       # the last good step (79) refreshed the monitor
    m = Fmi2(fmus["fmi2"])
    for k in range(k_fail):
        m.step(k)                     # nothing of the monitor read
    m.s.setReal([m.vr["normal_load"]], [float("nan")])
    with pytest.raises(FMICallException) as exc:
        m.step(k_fail)
    assert exc.value.status == 2
    assert m.read(MON[::-1]) == list(ref[k_fail - 1, 3:6][::-1])
    m2 = Fmi2(fmus["fmi2"])
    for k in range(k_fail):
        m2.step(k)
    m2.s.terminate()
    assert m2.read(ALL) == list(ref[k_fail - 1])
    m2.s.freeInstance()
    m.close()


def test_the_line_table_of_a_moving_contact_gives_the_direct_weights():
    """A base with a phi table keeps the weights' phi-independent line table (radiation efficiencies,
    A-weighting, block response); at a fixed point its sound power equals, bit for bit, that of the
    base taken at that point (no table: the weights computed directly)."""
    from test_phi_table import table_base
    y = 0.012
    out = []
    for base, start in ((table_base(), {"initial_condition": "V_0.1", "contact_position": y}),
                        (table_base().at_contact_position(y), {"initial_condition": "V_0.1"})):   # one phi, no table
        m = Core(base, start)
        rows = []
        for k in range(90):
            m.step(k)
            rows.append(m.read(MON))
        out.append(np.array(rows))
    assert np.array_equal(out[0], out[1])
    assert out[0][-1, 2] > 60.0 and len(set(out[0][50:, 1])) >= 3
