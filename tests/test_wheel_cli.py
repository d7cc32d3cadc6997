"""The ``wheel`` command: JSON keys, the base it writes, bad options exit 2 naming the option."""
import json
import subprocess
import sys

import pytest


def _run(*args):
    return subprocess.run([sys.executable, "-m", "squeal_model", "wheel", *args], capture_output=True, text=True,
                          timeout=300)


def test_generic_json(tmp_path):
    out = tmp_path / "b.csv"
    r = _run("--generic", "--json", "--harmonics", "0:3", "--fmax", "2500", "--element-size", "0.012", "--out", str(out))
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert d["modes"]
    for m in d["modes"]:
        assert set(m) >= {"name", "n", "circles", "family", "frequency_hz", "modal_mass_kg", "phi"}
        assert m["modal_mass_kg"] == pytest.approx(1.0)
    names = [m["name"] for m in d["modes"]]
    assert {"0L2", "0L3"} <= set(names)
    assert "phi@-0.05" in out.read_text()


@pytest.mark.parametrize("args, option", [
    (["--generic", "--poisson-ratio", "0.7"], "--poisson-ratio"),
    (["--generic", "--harmonics", "2:x"], "--harmonics"),
    (["--generic", "--contact-position", "0.2"], "--contact-position"),
    (["--generic", "--fmax", "nan"], "--fmax"),
    (["--profile", "/nonexistent/profile.csv"], "profile"),
    (["--generic", "--harmonics", "0:1", "--fmax", "1", "--out", "never.csv"], "--fmax = 1.0 Hz: the wheel has no mode"),
])
def test_bad_option_exits_2(args, option):
    r = _run(*args)
    assert r.returncode == 2, (r.returncode, r.stderr)
    assert option in r.stderr and "Traceback" not in r.stderr


def test_contact_position_moves_the_json_phi_not_the_files(tmp_path):
    out0, out1 = tmp_path / "a.csv", tmp_path / "b.csv"
    common = ["--generic", "--json", "--harmonics", "0:2", "--fmax", "600", "--element-size", "0.015"]
    r0 = _run(*common, "--out", str(out0))
    r1 = _run(*common, "--contact-position", "0.02", "--out", str(out1))
    assert r0.returncode == 0 and r1.returncode == 0, r1.stderr
    phi0 = {m["name"]: m["phi"] for m in json.loads(r0.stdout)["modes"]}
    phi1 = {m["name"]: m["phi"] for m in json.loads(r1.stdout)["modes"]}
    assert phi0["0L2"] != phi1["0L2"]
    from squeal_model.wheel import read_base_csv
    b1, ys, table, _ = read_base_csv(out1)
    i = b1.names.index("0L2")
    assert b1.phi[i] == pytest.approx(phi0["0L2"], rel=1e-12)          # phi column: Y = 0
    assert table[list(ys).index(0.02), i] == pytest.approx(phi1["0L2"], rel=1e-12)


def test_a_profile_in_millimetres_is_refused_before_any_meshing(tmp_path, monkeypatch):
    """A section 430 m across (a profile written in mm) took 2 min 40 s of meshing and solving, then
    failed on the size of the tread table; it is now refused at once, naming the vertex."""
    from squeal_model.parameters import ValidationError
    from squeal_model.wheel import modes
    from squeal_model.wheel.cli import add_cli
    f = tmp_path / "mm.csv"
    f.write_text("r,z\n100,-50\n430,-50\n430,50\n100,50\n")
    import argparse
    ap = argparse.ArgumentParser()
    add_cli(ap.add_subparsers())
    args = ap.parse_args(["wheel", "--profile", str(f)])

    def no_meshing(*a, **k):
        raise AssertionError("the FE solve ran")
    monkeypatch.setattr(modes, "wheel_modes", no_meshing)   # the command must refuse before it
    with pytest.raises(ValidationError, match=r"vertex 2 = \(430\.0, -50\.0\) m is 430 m from the axis; "
                                              r"allowed at most 5 m .*a profile in mm\? the wheel command reads "
                                              r"one with --units mm"):
        args.func(args)


RECT = "r,z\n0.1,-0.05\n0.43,-0.05\n0.43,0.05\n0.1,0.05\n"   # a bore edge at r = 0.1 m, tread [-0.05, 0.05] m


def _refused_before_meshing(tmp_path, monkeypatch, text, *options):
    """The wheel command on a profile ``text``: a ValidationError raised before any FE solve."""
    import argparse
    from squeal_model.parameters import ValidationError
    from squeal_model.wheel import modes
    from squeal_model.wheel.cli import add_cli
    f = tmp_path / "p.csv"
    f.write_text(text)
    ap = argparse.ArgumentParser()
    add_cli(ap.add_subparsers())
    args = ap.parse_args(["wheel", "--profile", str(f), *options])

    def no_meshing(*a, **k):
        raise AssertionError("the FE solve ran")
    monkeypatch.setattr(modes, "wheel_modes", no_meshing)
    with pytest.raises(ValidationError) as exc:
        args.func(args)
    return str(exc.value)


@pytest.mark.parametrize("text, options, needle", [
    # issue 27's bad profiles and options: each one message naming it, before the FE solve
    ("r;z\n0.1;-0.05\n0.43;-0.05\n0.43;0.05\n0.1;0.05\n", (), "separated by ';' (line 2: '0.1;-0.05'); the profile is "
                                                            "comma-separated"),
    ("r,z\n0.1,-0.05\n0.43,-0.05\n0.43,-0.05\n0.43,0.05\n0.1,0.05\n", (), "line 4: vertex '0.43,-0.05' repeats line 3"),
    (RECT, ("--tread-step", "1e-9"), "--tread-step = 1e-09 m is outside the allowed range [0.0001, 0.1] m"),
    ("# tread_m: -0.045, 0.045\n" + RECT, ("--tread-step", "0.0001"), "gives 903 positions across the tread"),
    ("r,z\n0.1,0\n0.43,-0.05\n0.43,0.05\n", (), "--bore clamped: the profile's bore is one point (vertex 1, "
                                               "r = 0.1 m)"),
    ("r,z\n100,-50\n430,-50\n430,50\n100,50\n", (), "is 430 m from the axis; allowed at most 5 m"),
    (RECT, ("--tread-step", "0", "--contact-position", "0.01", "--out", "b.csv"), "with --tread-step 0: a base without a phi table is "
                                                                 "valid at Y = 0 only"),
])
def test_a_bad_profile_or_option_is_one_message_before_the_fe_solve(tmp_path, monkeypatch, text, options, needle):
    msg = _refused_before_meshing(tmp_path, monkeypatch, text, *options)
    assert needle in msg, msg
    assert msg.count("\n  - ") == 1 and "np.float64" not in msg


def test_a_profile_in_millimetres_reads_with_units_mm_and_the_table_spans_the_tread(tmp_path):
    """--units mm reads the same section as the file in m (the same modes); the table written spans the
    tread the command accepts, its edges included (a thin tread: its two edges and 0)."""
    mm, m = tmp_path / "mm.csv", tmp_path / "m.csv"
    mm.write_text("# tread_m: -0.0013, 0.0021\nr,z\n100,-50\n430,-50\n430,50\n100,50\n")
    m.write_text("# tread_m: -0.0013, 0.0021\n" + RECT)
    common = ["--harmonics", "0:1", "--fmax", "1500", "--element-size", "0.03", "--no-wheelset-modes"]
    r_mm = _run("--profile", str(mm), "--units", "mm", *common, "--json", "--out", str(tmp_path / "a.csv"))
    r_m = _run("--profile", str(m), *common, "--json")
    assert r_mm.returncode == 0 and r_m.returncode == 0, r_mm.stderr + r_m.stderr
    f_mm = [x["frequency_hz"] for x in json.loads(r_mm.stdout)["modes"]]
    f_m = [x["frequency_hz"] for x in json.loads(r_m.stdout)["modes"]]
    assert f_mm == pytest.approx(f_m, rel=1e-9) and len(f_m) >= 2
    from squeal_model.wheel import read_base_csv
    _, ys, _, _ = read_base_csv(tmp_path / "a.csv")
    assert list(ys) == [-0.0013, 0.0, 0.0021]


def test_no_table_says_so(tmp_path):
    r = _run("--generic", "--harmonics", "0:1", "--fmax", "600", "--element-size", "0.02", "--tread-step", "0",
             "--out", str(tmp_path / "b.csv"))
    assert r.returncode == 0, r.stderr
    assert "no phi@Y table" in r.stdout and "phi@" not in (tmp_path / "b.csv").read_text().split("mode,", 1)[1].split("\n")[0]


def test_damping_per_mode_and_per_harmonic_reaches_the_base_file(tmp_path):
    """Issue 27 item 5: --mode-damping n0=0.01,0L2=0.002: every n = 0 mode at 0.01 but 0L2 (a name wins over
    a harmonic), the n = 1 and n = 2 modes at the family's 1e-4, the wheelset modes at their own 0.8; the file
    says so; an unknown selector is exit 2 naming it and the names there are."""
    out = tmp_path / "b.csv"
    r = _run("--generic", "--harmonics", "0:2", "--fmax", "1500", "--element-size", "0.02",
             "--mode-damping", "n0=0.01,0L2=0.002", "--out", str(out), "--json")
    assert r.returncode == 0, r.stderr
    modes = {m["name"]: m for m in json.loads(r.stdout)["modes"]}
    from squeal_model.wheel import read_base_csv
    base, _, _, _ = read_base_csv(out)
    for i, name in enumerate(base.names):
        want = 0.8 if name.startswith("WS") else 0.002 if name == "0L2" else \
            0.01 if modes[name]["n"] == 0 else 1e-4
        assert base.damping_ratio[i] == want, name
    assert "per mode n0 0.01, 0L2 0.002" in out.read_text()
    bad = _run("--generic", "--harmonics", "0:1", "--fmax", "600", "--element-size", "0.03", "--mode-damping", "9Z9=0.1")
    assert bad.returncode == 2 and "damping of 9Z9: no such mode or harmonic" in bad.stderr
    assert _run("--generic", "--mode-damping", "0L2").returncode == 2
