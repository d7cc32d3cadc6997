"""Sweep: study construction, per-run classification against direct library runs and the
paper's families, process pool == serial == Dask, resume after interruption, CLI."""
import argparse
import csv
import math
import os

import numpy as np
import pytest

from squeal_model import (IntegrationSettings, InitialCondition, ModelParameters, ValidationError, analyse,
                          default_base, simulate)
from squeal_model.studies import sweep
from squeal_model.physics.radiation import sound_power
from squeal_model.studies.sweep import COLUMNS, grid_study, random_study, read_table, run_study

SHORT = IntegrationSettings(duration=0.3)


def same_tables(a, b):
    assert len(a) == len(b)
    for c, _ in COLUMNS:
        if c != "wall_seconds":
            assert [str(x) for x in a[c]] == [str(x) for x in b[c]], c


def small_study(duration=0.3):
    return grid_study(kinds=("velocity", "modal"), epsilons=(0.1, 1.0), modes=("0L2", "0L4"),
                      settings=IntegrationSettings(duration=duration))


def test_grid_multiplies_modes_only_for_modal_runs():
    st = small_study()
    kinds = [r.kind for r in st.runs]
    assert kinds.count("velocity") == 2 and kinds.count("modal") == 4
    assert {r.modes for r in st.runs if r.kind == "velocity"} == {""}
    assert [r.index for r in st.runs] == list(range(6))
    assert len({st.run_id(r) for r in st.runs}) == 6
    full = grid_study(kinds=("modal",), modes=("all_unstable",))
    assert full.runs[0].modes.split("+") == ["0L0", "0L2", "0L3", "0L4", "mode16", "0L5", "0L6", "mode26", "0L7",
                                             "0L8"]
    # run ids depend on the settings, so a changed study does not reuse old rows
    other = small_study(duration=0.4)
    assert st.run_id(st.runs[0]) != other.run_id(other.runs[0])


def test_random_study_is_reproducible_and_within_bounds():
    kw = dict(kinds=("velocity", "modal"), epsilon_range=(0.01, 2.0), log_epsilon=True, modes=("0L2", "0L4+0L7"),
              speed_range=(5.0, 10.0), angle_of_attack_range=(0.005, 0.015))
    a, b = random_study(200, seed=3, **kw), random_study(200, seed=3, **kw)
    assert a.runs == b.runs
    eps = np.array([r.epsilon for r in a.runs])
    assert eps.min() >= 0.01 and eps.max() <= 2.0
    # log-uniform: about half the draws below the geometric mean sqrt(0.01 * 2) = 0.141
    assert 0.35 < np.mean(eps < math.sqrt(0.02)) < 0.65
    assert all(5.0 <= r.speed <= 10.0 and 0.005 <= r.angle_of_attack <= 0.015 for r in a.runs)
    assert all(r.normal_load == 51e3 for r in a.runs)
    assert {r.modes for r in a.runs if r.kind == "modal"} == {"0L2", "0L4+0L7"}
    assert random_study(200, seed=4, **kw).runs != a.runs


def test_a_row_matches_a_direct_library_run():
    st = grid_study(kinds=("modal",), epsilons=(0.1,), modes=("0L4",), settings=IntegrationSettings(duration=0.6))
    row = sweep.execute_run(st.runs[0], st.config())
    res = simulate(InitialCondition("modal", 0.1, ("0L4",)), default_base(), ModelParameters(),
                   IntegrationSettings(duration=0.6))
    lc = analyse(res)
    assert row["status"] == "ok" and row["regime"] == lc.regime == "periodic"
    assert row["family"] == "P-0L4"
    assert row["f0_hz"] == pytest.approx(lc.fundamentals_hz[0], rel=1e-12)
    assert abs(row["f0_hz"] - 1853.9) < 2.0                # the paper's 0L4 cycle
    assert row["peak_to_peak_velocity"] == pytest.approx(lc.peak_to_peak_velocity, rel=1e-12)
    assert row["lwa_dba"] == pytest.approx(sound_power(res, window=0.6).level_dba, abs=1e-9)
    assert row["lwa_2000"] == pytest.approx(row["lwa_dba"], abs=0.1)  # 1854 Hz lies in the 2 kHz band


def test_paper_families_at_full_duration():
    """V_0.1 -> the periodic 386 Hz cycle; V_1.0 -> the quasi-periodic (0L2, 0L7, 0L8) cycle."""
    st = grid_study(kinds=("velocity",), epsilons=(0.1, 1.0), settings=IntegrationSettings(duration=2.0))
    t = run_study(st, workers=2)
    assert list(t["family"]) == ["P-0L2", "QP-0L2+0L7+0L8"]
    assert list(t["settled"]) == [True, True]
    assert t["peak_to_peak_velocity"][0] == pytest.approx(0.117, abs=0.003)
    assert t["peak_to_peak_velocity"][1] == pytest.approx(0.205, abs=0.003)
    np.testing.assert_allclose([t["f0_hz"][1], t["f1_hz"][1], t["f2_hz"][1]], [384.9, 4763.2, 5792.8], atol=1.5)
    assert t["lwa_dba"][1] > t["lwa_dba"][0]  # the high-energy cycle is louder


def test_process_pool_equals_serial_and_dask_cluster(tmp_path):
    import distributed
    st = small_study()
    pool = run_study(st, tmp_path / "pool.csv", workers=2)
    serial = run_study(st, workers=1)
    same_tables(pool, serial)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cl:
        dask_table = run_study(st, tmp_path / "dask.csv", scheduler=cl.scheduler_address)
    same_tables(pool, dask_table)
    same_tables(read_table(tmp_path / "pool.csv"), read_table(tmp_path / "dask.csv"))
    assert set(pool["status"]) == {"ok"}


def test_interrupted_study_resumes_without_recomputing(tmp_path, monkeypatch):
    st = small_study()
    out = tmp_path / "s.csv"
    calls = []
    real = sweep.execute_run

    def counting(spec, cfg):
        calls.append(spec.index)
        return real(spec, cfg)
    monkeypatch.setattr(sweep, "execute_run", counting)

    def stop_after_two(done, total, elapsed, eta, rate):
        assert total == 6 and eta >= 0
        if done == 2:
            raise KeyboardInterrupt
    with pytest.raises(KeyboardInterrupt):
        run_study(st, out, workers=1, progress=stop_after_two)
    assert len(read_table(out)) == 2
    with open(out, "a") as fh:  # a row cut short by the interruption
        fh.write("deadbeef,3,velo")
    seen = []
    table = run_study(st, out, workers=1, progress=lambda *a: seen.append(a))
    assert sorted(calls) == list(range(6)) and len(calls) == 6   # nothing computed twice
    assert [s[0] for s in seen] == [3, 4, 5, 6]
    same_tables(table, run_study(st, workers=1))
    same_tables(table, read_table(out))
    with open(out) as fh:
        assert sum(1 for _ in csv.reader(fh)) == 7      # header + 6 rows, the cut row dropped
    calls.clear()
    run_study(st, out, workers=1)       # complete: nothing to do
    assert calls == []


def test_foreign_rows_are_refused_unless_overwrite(tmp_path):
    out = tmp_path / "s.csv"
    run_study(grid_study(epsilons=(0.1,), settings=SHORT), out, workers=1)
    other = grid_study(epsilons=(0.2,), settings=SHORT)
    with pytest.raises(ValidationError, match="another study"):
        run_study(other, out, workers=1)
    t = run_study(other, out, workers=1, overwrite=True)
    assert list(t["epsilon"]) == [0.2]


def test_parquet_output(tmp_path, monkeypatch):
    st = grid_study(epsilons=(0.1, 0.2), settings=SHORT)
    import pyarrow  # noqa: F401 - a declared dev dependency
    t = run_study(st, tmp_path / "s.parquet", workers=1)
    same_tables(t, read_table(tmp_path / "s.parquet"))
    assert not os.path.exists(tmp_path / "s.parquet.partial.csv")
    import sys
    monkeypatch.setitem(sys.modules, "pyarrow", None)   # as if pyarrow were not installed
    with pytest.raises(ValidationError, match="pyarrow"):
        run_study(st, tmp_path / "t.parquet", workers=1)


@pytest.mark.parametrize("kw,name", [(dict(kinds=("impulse",)), "kind"), (dict(epsilons=(500.0,)), "epsilon"),
                                     (dict(speeds=(-1.0,)), "speed"), (dict(kinds=("modal",), modes=("0L99",)), "0L99"),
                                     (dict(normal_loads=(0.0,)), "normal_load"),
                                     (dict(friction={"mu": 0.3}), "mu")])
def test_bad_study_input_names_the_parameter(kw, name):
    with pytest.raises(ValidationError, match=name):
        grid_study(**kw)


def test_bad_execution_input():
    st = grid_study(settings=SHORT)
    with pytest.raises(ValidationError, match="workers"):
        run_study(st, workers=0)
    with pytest.raises(ValidationError, match="scheduler"):
        run_study(st, scheduler="localhost")
    with pytest.raises(ValidationError, match="epsilon range"):
        random_study(3, epsilon_range=(-1.0, 1.0), log_epsilon=True)


def test_cli_writes_table_and_basin_map(tmp_path, capsys):
    import matplotlib  # noqa: F401 - a declared dev dependency
    ap = argparse.ArgumentParser()
    from squeal_model.studies import sweep_cli
    sweep_cli.add_cli(ap.add_subparsers(dest="command"))
    out = tmp_path / "cli.csv"
    args = ap.parse_args(["sweep", "--kind", "velocity", "displacement", "--epsilon", "0.1", "0.5", "--duration",
                          "0.3", "--workers", "2", "--out", str(out)])
    args.func(args)
    assert (tmp_path / "cli_basin.png").stat().st_size > 1000
    with open(out) as fh:
        rows = list(csv.DictReader(fh))
    assert [(r["kind"], float(r["epsilon"])) for r in rows] == [("velocity", 0.1), ("velocity", 0.5),
                                                                 ("displacement", 0.1), ("displacement", 0.5)]
    assert "4/4" in capsys.readouterr().err  # the progress bar (tqdm) reached the end
    bad = ap.parse_args(["sweep", "--epsilon", "1000", "--out", str(tmp_path / "x.csv")])
    with pytest.raises(ValidationError, match="epsilon"):
        bad.func(bad)
    bad = ap.parse_args(["sweep", "--out", str(tmp_path / "x.txt")])
    with pytest.raises(ValidationError, match="out"):
        bad.func(bad)


def test_a_sweep_over_the_contact_position_is_the_librarys_run_at_each(tmp_path):
    """``sweep --contact-position``: each row is the library's run with phi at that position (the
    shipped base's table), and a position outside the table is refused before any run."""
    st = grid_study(kinds=("velocity",), epsilons=(0.1,), contact_positions=(-0.04, 0.0, 0.02), settings=SHORT)
    assert [r.contact_position for r in st.runs] == [-0.04, 0.0, 0.02]
    assert st.run_id(st.runs[1]) == grid_study(kinds=("velocity",), epsilons=(0.1,), settings=SHORT).run_id(
        grid_study(kinds=("velocity",), epsilons=(0.1,), settings=SHORT).runs[0])   # earlier studies' ids hold
    table = run_study(st, tmp_path / "cp.csv", workers=1)
    for r, y in zip(range(3), (-0.04, 0.0, 0.02)):
        assert table["contact_position"][r] == y
        res = simulate(InitialCondition("velocity", 0.1), default_base(),
                       ModelParameters().replace(speed=30 / 3.6, contact_position=y), SHORT)
        assert table["peak_to_peak_velocity"][r] == analyse(res).peak_to_peak_velocity
    assert len(set(table["peak_to_peak_velocity"].tolist())) == 3
    with pytest.raises(ValidationError, match=r"contact_position = 0.5 m is outside the range \[-0.05, 0.03\] m"):
        grid_study(contact_positions=(0.5,))
