"""Continuation of the 0L2 cycle in the angle of attack (squeal_model.hb.continuation)."""
import json
import subprocess
import sys

import numpy as np
import pytest

from squeal_model import ModelParameters, ValidationError, default_base
from squeal_model.hb.continuation import continue_cycle, hopf_crossing
from squeal_model.hb.study import hb_cycle
from squeal_model.shooting import orbit

BASE = default_base()


@pytest.fixture(scope="module")
def branch():
    start = hb_cycle("0L2", BASE, ModelParameters().replace(angle_of_attack=0.0095))
    return continue_cycle(start, "angle_of_attack", 0.005, 0.0125, max_points=80)


def test_branch_passes_through_the_0L2_cycle_at_11_mrad(branch):
    v, a, f = branch.values, branch.peak_to_peak, branch.frequency_hz
    up = np.flatnonzero(np.diff(v) > 0)
    j = [i for i in up if v[i] <= 0.011 <= v[i + 1]]
    assert j, "the branch does not cross alpha = 11 mrad"
    i = j[0]
    s = (0.011 - v[i]) / (v[i + 1] - v[i])
    pp, fr = a[i] + s * (a[i + 1] - a[i]), f[i] + s * (f[i + 1] - f[i])
    o = orbit("0L2", BASE, ModelParameters(), guess="mode")            # shooting, independent
    assert abs(pp / o.peak_to_peak_velocity - 1) < 3e-3
    assert abs(fr - o.frequency_hz) < 0.2
    assert branch.stable.all()                                           # no bifurcation on this stretch
    assert not [b for b in branch.bifurcations if b["kind"] in ("fold", "neimark_sacker", "period_doubling")]


def test_hopf_point_equals_the_stability_crossing(branch):
    hopf = [b for b in branch.bifurcations if b["kind"] == "hopf"]
    assert len(hopf) == 1
    xc = hopf_crossing(BASE, ModelParameters(), "angle_of_attack", BASE.index("0L2"), 0.0055, 0.0065)
    assert abs(hopf[0]["value"] / xc - 1) < 1e-4
    assert abs(hopf[0]["frequency_hz"] - 386.38) < 0.05


def test_bad_ranges_are_validation_errors():
    c = hb_cycle("0L2", BASE, ModelParameters(), stability=False)
    with pytest.raises(ValidationError, match=r"speed.*\[0, 100\]"):
        continue_cycle(c, "speed", 1.0, 500.0)
    with pytest.raises(ValidationError, match="outside the range"):
        continue_cycle(c, "angle_of_attack", 0.02, 0.03)
    with pytest.raises(ValidationError, match="not one of"):
        continue_cycle(c, "kappa_x", 0.0, 1.0)


def test_cli_hb_json_and_errors():
    out = subprocess.run([sys.executable, "-m", "squeal_model", "hb", "0L2", "--json"], capture_output=True,
                         text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    d = json.loads(out.stdout)
    assert set(d) >= {"peak_to_peak_velocity", "frequency_hz", "harmonics", "residual", "stable", "floquet_max"}
    assert d["stable"] is True and abs(d["frequency_hz"] - 386.3) < 0.1
    bad = subprocess.run([sys.executable, "-m", "squeal_model", "bifurcation", "0L2", "--parameter", "speed",
                          "--range", "0:200"], capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2 and "Traceback" not in bad.stderr and "speed" in bad.stderr
