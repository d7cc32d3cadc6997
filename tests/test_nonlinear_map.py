"""The nonlinear squeal map (`map --nonlinear`): each grid point's final states are those of
single `run`s there (same scheme, duration and sampling: p-p and regime bit for bit, the same
dominant line), the map finds where the initial condition changes the final state, and bad
options are errors naming the option."""
import json
import math

import numpy as np
import pytest

from squeal_model import IntegrationSettings, ModelParameters, analyse, default_base, simulate, stability
from squeal_model.cli import main
from squeal_model.studies.nonlinear_map import QUIET_PP, nonlinear_map

DURATION = 0.6
ALPHA = (0.004, 0.012)
SPEED = (8.0, 15.0)
ICS = ("V_0.1", "0L4")


@pytest.fixture(scope="module")
def small_map():
    s = IntegrationSettings(scheme="hermite", dt=2.5e-5, duration=DURATION, output_interval=5e-5)
    return nonlinear_map(ALPHA, SPEED, ICS, settings=s, workers=2)


def _run_json(capsys, case, alpha, speed):
    rc = main(["run", case, "--scheme", "hermite", "--duration", str(DURATION), "--output-interval", "5e-5",
               "--angle-of-attack", repr(alpha), "--speed", repr(speed), "--json"])
    assert rc == 0
    return json.loads(capsys.readouterr().out)


def test_map_points_equal_single_runs(small_map, capsys):
    assert small_map.regime.shape == (2, 2, 2) and not small_map.messages
    for i, a in enumerate(ALPHA):
        for j, v in enumerate(SPEED):
            for k, name in enumerate(ICS):
                one = _run_json(capsys, name, a, v)
                assert one["dt"] == 2.5e-5 and one["scheme"] == "hermite"  # the map's default scheme and step
                pp = small_map.peak_to_peak_velocity[i, j, k]
                assert pp == one["peak_to_peak_velocity"]  # the same integration and analysis: bit for bit
                if pp >= QUIET_PP:
                    assert small_map.regime[i, j, k] == one["regime"]
                    assert [round(f, 3) for f in analyse(_lib(name, a, v)).fundamentals_hz] == one["fundamentals_hz"]
                    lc = analyse(_lib(name, a, v))
                    assert small_map.dominant_frequency_hz[i, j, k] == lc.peak_freq[0]
                    assert small_map.sound_power_level_dba[i, j, k] > 60.0
                else:
                    assert small_map.regime[i, j, k] == "quiet" and math.isnan(small_map.dominant_frequency_hz[i, j, k])


def _lib(name, a, v):
    return simulate(name, params=ModelParameters().replace(angle_of_attack=a, speed=v),
                    settings=IntegrationSettings(scheme="hermite", dt=2.5e-5, duration=DURATION,
                                                 output_interval=5e-5))


def test_the_map_finds_where_the_initial_condition_changes_the_final_state(small_map):
    # below the friction peak (5.7 mrad) no mode is unstable (the linear analysis): every run decays
    assert not stability(default_base(), ModelParameters().replace(angle_of_attack=0.004, speed=8.0)).unstable.any()
    assert np.all(small_map.regime[0] == "quiet") and not small_map.coexisting[0].any()
    # above it, the 0L4 disturbance stays on the periodic cycle at 0L4 (1854 Hz) while the velocity
    # disturbance leaves it: two final states at the same operating point
    for j in range(2):
        assert small_map.family[1, j, 1] == "P-0L4"
        assert abs(small_map.dominant_frequency_hz[1, j, 1] - 1854) < 15
        assert small_map.family[1, j, 0] != "P-0L4"
        assert small_map.coexisting[1, j] and small_map.n_states[1, j] == 2
    assert small_map.point_regime()[1, 0] == "coexisting"


def test_json_and_png_output(tmp_path, capsys):
    png = tmp_path / "map.png"
    rc = main(["map", "--nonlinear", "--alpha", "0.004:0.012:2", "--speed", "8", "--initial-conditions", "V_0.1",
               "--duration", "0.1", "--jobs", "1", "--json", "--out", str(png)])
    assert rc == 0
    d = json.loads(capsys.readouterr().out)
    assert d["alpha"] == [0.004, 0.012] and d["speed"] == [8.0] and d["initial_conditions"] == ["V_0.1"]
    assert np.array(d["regime"]).shape == (2, 1, 1) and d["runs"] == 2 and d["failed"] == 0
    assert d["regime"][0][0][0] == "quiet" and d["dominant_frequency_hz"][0][0][0] is None
    assert png.exists() and png.stat().st_size > 10_000


@pytest.mark.parametrize("argv, needle", [
    (["--alpha", "0.01:0.5:3"], "--alpha = 0.5 rad is outside the allowed range [-0.1, 0.1]"),
    (["--alpha", "0.01:0.02:x"], "--alpha = '0.01:0.02:x' is not VALUE or MIN:MAX:N"),
    (["--speed", "0:10:3"], "--speed = 0.0 m/s is outside the allowed range (0, 100]"),
    (["--speed", "5:10:0"], "--speed = '5:10:0'"),
    (["--initial-conditions", "V_0.1", "nope"], "--initial-conditions: "),
    (["--jobs", "0"], "--jobs = 0 is outside the allowed range [1, 1024]"),
    (["--duration", "-1"], "--duration = -1.0 s is outside the allowed range (0, 100]"),
    (["--mu0", "0.2:0.4:3"], "--mu0 = '0.2:0.4:3': with --nonlinear only --alpha and --speed are swept"),
    (["--scheduler", "localhost"], "--scheduler = 'localhost' is not a Dask address"),
])
def test_bad_options_are_errors_naming_the_option(argv, needle, capsys):
    rc = main(["map", "--nonlinear", *argv])
    err = capsys.readouterr().err
    assert rc == 2 and needle in err and "Traceback" not in err, err
