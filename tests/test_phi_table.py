"""The modal-base CSV reader (the core's, core/sq_base_csv.c) with the phi@Y table over the
tread: the C reader against the slow Python reference (tests/naive_modal.py), malformed tables
refused naming file, line, column and problem, phi(y) against numpy's np.interp, to_csv
round trips, out-of-range positions an error naming the range."""
import numpy as np
import pytest

from naive_modal import read_csv_text
from squeal_model import ModalBase, ValidationError, default_base
from squeal_model.physics.modal import COLUMNS

HEADER = ",".join(COLUMNS)
POSITIONS = (-0.03, -0.01, 0.0, 0.02, 0.035)


def table_base(positions=POSITIONS) -> ModalBase:
    """The default base with a synthetic phi table: phi_i(y) = phi_i (1 + a_i y + b_i y^2),
    a_i, b_i of either sign and mode-dependent (phi@0 = phi)."""
    b = default_base()
    i = np.arange(b.n_modes)
    a = 20.0 * np.sin(1.3 * i + 0.4)
    c = 300.0 * np.cos(0.7 * i)
    y = np.asarray(positions)
    tab = b.phi[:, None] * (1.0 + a[:, None] * y[None, :] + c[:, None] * y[None, :] ** 2)
    return ModalBase(numbers=b.numbers, names=b.names, frequency_hz=b.frequency_hz, damping_ratio=b.damping_ratio,
                     modal_mass=b.modal_mass, phi=b.phi, description="synthetic phi table\ncontact_angle_rad: -0.0145",
                     phi_table_positions=y, phi_table=tab)


def _write(tmp_path, text, name="m.csv"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_the_c_reader_and_the_python_reference_read_the_same_base_and_table(tmp_path):
    # shuffled rows, quoted names, comments, a column order of its own: the reader sorts by frequency
    text = ("# source: a test\n# contact_angle_rad: 0.02\n"
            "phi@-0.01,name,mode,phi,frequency_hz,phi@0.0,damping_ratio,phi@0.025,modal_mass_kg\n"
            "0.11,\"b, quoted\",2,0.12,300.5,0.12,0.001,0.15,1.0\n"
            "-0.02,a,1,0.03,120.25,0.03,0.01,0.04,2.5\n"
            "\n# a comment in between\n"
            "1e-3,,7,2e-3,250,2e-3,0.0,3e-3,0.5\n")
    path = _write(tmp_path, text)
    got = ModalBase.from_csv(path)
    ref = read_csv_text(text)
    assert got.names == tuple(ref["name"]) == ("a", "mode7", "b, quoted")
    assert list(got.numbers) == ref["mode"]
    for mine, theirs in (("frequency_hz", "frequency_hz"), ("damping_ratio", "damping_ratio"),
                         ("modal_mass", "modal_mass_kg"), ("phi", "phi")):
        assert np.array_equal(getattr(got, mine), ref[theirs]), mine
    assert np.array_equal(got.phi_table_positions, ref["positions"])
    assert np.array_equal(got.phi_table, ref["table"])
    assert got.contact_angle == 0.02 and "source: a test" in got.description


def test_table_round_trip_through_to_csv_is_exact(tmp_path):
    b = table_base()
    path = tmp_path / "t.csv"
    b.to_csv(path)
    again = ModalBase.from_csv(path)
    assert np.array_equal(again.phi_table, b.phi_table) and np.array_equal(again.phi_table_positions,
                                                                           b.phi_table_positions)
    assert np.array_equal(again.phi, b.phi) and again.names == b.names
    ref = read_csv_text(path.read_text())
    assert np.array_equal(np.array(ref["table"]), b.phi_table)
    assert again.contact_angle == -0.0145


def test_phi_between_the_nodes_is_the_linear_interpolation():
    b = table_base()
    rng = np.random.default_rng(3)
    ys = np.concatenate([rng.uniform(POSITIONS[0], POSITIONS[-1], 40), POSITIONS])
    for y in ys:
        got = b.phi_at(y)
        want = np.array([np.interp(y, POSITIONS, row) for row in b.phi_table])
        assert np.allclose(got, want, rtol=1e-14, atol=1e-17), y
    for j, y in enumerate(POSITIONS):   # at a node: the node's value exactly
        assert np.array_equal(b.phi_at(y), b.phi_table[:, j])
    mid = b.at_contact_position(0.01)   # halfway between 0 and 0.02
    assert not mid.has_phi_table
    assert np.allclose(mid.phi, 0.5 * (b.phi_table[:, 2] + b.phi_table[:, 3]), rtol=1e-15)


@pytest.mark.parametrize("y", [-0.0300001, 0.036, np.inf, np.nan])
def test_positions_outside_the_table_name_the_range(y):
    with pytest.raises(ValidationError, match=r"contact_position = .* is outside the range \[-0\.03, 0\.035\] m"):
        table_base().phi_at(y)


def test_a_base_without_a_table_is_valid_at_0_only():
    from dataclasses import replace
    b = replace(default_base(), phi_table_positions=None, phi_table=None)   # the shipped base has one now
    assert b.at_contact_position(0.0) is b
    with pytest.raises(ValidationError, match=r"contact_position = 0\.01 m is outside the range \[0, 0\] m.*no phi@Y"):
        b.at_contact_position(0.01)


ROW = "1,a,100,0.01,1,0.1"


@pytest.mark.parametrize("text, needles", [
    (HEADER + ",phi@abc,phi@0.01\n" + ROW + ",0.1,0.2\n", ["m.csv line 1, column 7 'phi@abc'", "'abc' is not a lateral"]),
    (HEADER + ",phi@0.02,phi@0.01\n" + ROW + ",0.1,0.2\n",
     ["m.csv line 1, column 8 'phi@0.01'", "not greater than the previous column's 0.02 m", "strictly increasing"]),
    (HEADER + ",phi@0.01,phi@0.01\n" + ROW + ",0.1,0.2\n", ["column 8 'phi@0.01'", "strictly increasing"]),
    (HEADER + ",phi@0.01\n" + ROW + ",0.1\n", ["m.csv line 1: one phi@Y column (phi@0.01)", "at least two"]),
    (HEADER + ",phi@inf,phi@1\n" + ROW + ",0.1,0.2\n", ["column 7 'phi@inf'", "not a lateral contact position"]),
    ("# c\n" + HEADER + ",phi@0,phi@0.01\n" + ROW + ",0.1,\n",
     ["m.csv line 3 (row 2), column 8 'phi@0.01': missing value"]),
    (HEADER + ",phi@0,phi@0.01\n" + ROW + ",nan,0.2\n",
     ["m.csv line 2 (row 2), column 7 'phi@0': nan is outside the allowed range [-1e3, 1e3]"]),
    (HEADER + ",phi@0,phi@0.01\n" + ROW + ",0.1,x1\n", ["line 2 (row 2), column 8 'phi@0.01': 'x1' is not a number"]),
    (HEADER + ",phi@0,phi@0.01\n" + ROW + ",0.1,2e3\n", ["column 8 'phi@0.01': 2e3 is outside the allowed range"]),
    (HEADER + ",phi@0,phi@2\n" + ROW + ",0.1,0.2\n", ["phi table position 2 = 2.0 m is outside the allowed range"]),
    (HEADER + ",phi_at_0\n" + ROW + ",0.1\n", ["unknown column(s) phi_at_0"]),
])
def test_malformed_tables_are_refused_naming_file_line_column_and_problem(tmp_path, text, needles):
    path = _write(tmp_path, text)
    with pytest.raises(ValidationError) as exc:
        ModalBase.from_csv(path)
    msg = str(exc.value)
    for needle in needles:
        assert needle in msg, msg


def test_all_table_problems_are_reported_at_once(tmp_path):
    text = HEADER + ",phi@0,phi@0.01\n" + ROW + ",,0.2\n2,b,200,0.01,1,0.1,0.1,inf\n"
    with pytest.raises(ValidationError) as exc:
        ModalBase.from_csv(_write(tmp_path, text))
    assert len(exc.value.problems) == 2 and "missing value" in exc.value.problems[0]


def test_the_constructor_checks_the_table_with_the_same_code():
    b = table_base()
    bad = b.phi_table.copy()
    bad[3, 1] = np.nan
    with pytest.raises(ValidationError, match=r"mode 4 \(.*\): phi@-0\.01 = nan is outside the allowed range"):
        ModalBase(numbers=b.numbers, names=b.names, frequency_hz=b.frequency_hz, damping_ratio=b.damping_ratio,
                  modal_mass=b.modal_mass, phi=b.phi, phi_table_positions=POSITIONS, phi_table=bad)
    with pytest.raises(ValidationError, match="not greater than the previous"):
        ModalBase(numbers=b.numbers, names=b.names, frequency_hz=b.frequency_hz, damping_ratio=b.damping_ratio,
                  modal_mass=b.modal_mass, phi=b.phi, phi_table_positions=POSITIONS[::-1], phi_table=b.phi_table)
    with pytest.raises(ValidationError, match="shape"):
        ModalBase(numbers=b.numbers, names=b.names, frequency_hz=b.frequency_hz, damping_ratio=b.damping_ratio,
                  modal_mass=b.modal_mass, phi=b.phi, phi_table_positions=POSITIONS, phi_table=b.phi_table[:, :3])


def test_select_keeps_the_table():
    b = table_base().select(["0L2", "0L3"])
    assert b.phi_table.shape == (2, len(POSITIONS))
    assert np.array_equal(b.phi_at(0.02), table_base().phi_at(0.02)[[table_base().index("0L2"),
                                                                      table_base().index("0L3")]])
