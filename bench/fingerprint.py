"""Fingerprints of the project's results, to show a refactoring changed no number (issue 19).

    python bench/fingerprint.py --write bench/fingerprint.json    # record
    python bench/fingerprint.py --check bench/fingerprint.json    # compare: exit 1 on a difference

Each entry is the SHA-256 of the float64 bytes of a result's arrays: the 22 Table 3 cases
through the library (Newmark at 1e-6 s, 2 s: contact velocity and force) and 0L2 with the
Hermite hold at 2.5e-5 s, case 0L2 through the native FMI 2.0 and 3.0 FMUs (the three schemes
set explicitly, so a change of the FMUs' defaults does not count as a change of numbers; the
Hermite run with the monitor's outputs), the monitor's sound-power line weights of the default
base (1000-sample window), and the R = 150 m curve negotiation on a
short route (the wheels' scheme and step set explicitly). Bit-identical before and after,
or the check names what differs.
"""
from __future__ import annotations

import argparse
import hashlib
import json
import sys
import tempfile

import numpy as np


def _h(*arrays) -> str:
    h = hashlib.sha256()
    for a in arrays:
        h.update(np.ascontiguousarray(np.asarray(a, dtype=np.float64)).tobytes())
    return h.hexdigest()


def fingerprints() -> dict:
    from fmpy import simulate_fmu

    from squeal_model import IntegrationSettings, case_names, simulate
    from squeal_model.fmu.build import build_all
    out = {}
    for name in case_names():
        r = simulate(name)
        out[f"library/{name}"] = _h(r.ud, r.F)
    r = simulate("0L2", settings=IntegrationSettings(scheme="hermite", dt=2.5e-5, output_interval=5e-5))
    # the final state without the coupled contact's loop scalars (P_normal and after: the last ones, added after
    # this fingerprint was written; 0 in a lateral run, checked); the state is (Q, V, the loop scalars)
    from squeal_model import _kernel
    fs = r.final_state
    tail = _kernel.N_SCALARS - _kernel.SCALARS.index("P_normal")
    if fs[-tail:].any():
        raise SystemExit(f"the lateral run's coupled-contact scalars are not 0: {fs[-tail:]}")
    out["library/0L2/hermite"] = _h(r.ud, r.F, fs[:-tail])
    # the monitor's sound-power line weights themselves (the levels in dB hide changes below ~1e-13)
    from squeal_model import _kernel, default_base
    from squeal_model.physics.radiation import RadiationParameters
    b = default_base()
    out["monitor/radiation_weights"] = _h(*_kernel.radiation_weights(
        list(b.names), b.frequency_hz, b.damping_ratio, b.modal_mass, b.phi, 1000, 20000.0,
        RadiationParameters().constants))
    with tempfile.TemporaryDirectory() as d:
        fmus = build_all(d, quiet=True, kinds=("fmi2", "fmi3", "bogie"))
        for kind in ("fmi2", "fmi3"):
            for scheme, dt in (("newmark", 1e-6), ("exponential", 1e-5)):
                r = simulate_fmu(str(fmus[kind]), stop_time=0.2, output_interval=5e-5,
                                 start_values={"initial_condition": "0L2", "scheme": scheme, "time_step": dt},
                                 output=["contact_velocity", "contact_force", "contact_velocity_rms"])
                out[f"fmu/{kind}/{scheme}"] = _h(r["contact_velocity"], r["contact_force"], r["contact_velocity_rms"])
            # the co-simulation default, with the monitor's outputs
            mon = ["contact_velocity", "contact_force", "contact_velocity_rms", "squeal_frequency",
                   "sound_power_level", "sound_power_level_a", "energy_balance_residual"]
            r = simulate_fmu(str(fmus[kind]), stop_time=0.2, output_interval=1e-3,
                             start_values={"initial_condition": "0L2", "scheme": "hermite", "time_step": 2.5e-5},
                             output=mon)
            out[f"fmu/{kind}/hermite"] = _h(*[r[k] for k in mon])
        from squeal_model.studies.curve import run_curve
        from squeal_model.physics.curving import Route
        route = Route(tangent_length=5.0, transition_length=5.0, curve_length=10.0, radius=150.0)
        run = run_curve(route, folder=f"{d}/curve", master="fmpy", step=1e-3, scheme="exponential", time_step=1e-5,
                        fmus=(fmus["fmi2"], fmus["bogie"]))
        out["curve/R150"] = _h(run.time, *[run.wheels[w][k] for w in sorted(run.wheels)
                                           for k in ("contact_velocity", "contact_velocity_rms")],
                               run.bogie["angle_of_attack"])
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    g = ap.add_mutually_exclusive_group(required=True)
    g.add_argument("--write", metavar="JSON")
    g.add_argument("--check", metavar="JSON")
    args = ap.parse_args(argv)
    got = fingerprints()
    if args.write:
        with open(args.write, "w") as f:
            json.dump(got, f, indent=1, sort_keys=True)
        print(f"wrote {len(got)} fingerprints to {args.write}")
        return 0
    with open(args.check) as f:
        want = json.load(f)
    bad = [k for k in sorted(set(want) | set(got)) if want.get(k) != got.get(k)]
    for k in bad:
        print(f"differs: {k}")
    print(f"{len(want) - len(bad)} of {len(want)} fingerprints identical")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
