import numpy as np
import pytest

from squeal_model.physics.modal import COLUMNS, ModalBase, default_base
from squeal_model.parameters import ValidationError

HEADER = ",".join(COLUMNS)


def test_default_base_has_37_modes_and_says_it_is_a_reconstruction(base):
    assert base.n_modes == 37
    assert list(base.numbers) == list(range(1, 38))
    assert "RECONSTRUCTION" in base.description
    assert np.all(np.diff(base.frequency_hz) >= 0) and base.frequency_hz.max() <= 6250


def test_csv_round_trip_is_exact(base, tmp_path):
    path = tmp_path / "b.csv"
    base.to_csv(path)
    again = ModalBase.from_csv(path)
    for name in ("numbers", "frequency_hz", "damping_ratio", "modal_mass", "phi"):
        assert np.array_equal(getattr(again, name), getattr(base, name))
    assert again.names == base.names


def test_index_by_name_and_number(base):
    assert base.index("0L2") == base.index(6) == base.index("6") == 5
    with pytest.raises(ValidationError, match="'0L99'"):
        base.index("0L99")


def _load(tmp_path, text):
    p = tmp_path / "m.csv"
    p.write_text(text)
    return ModalBase.from_csv(p)


@pytest.mark.parametrize("text, match", [
    ("", "no header"),
    ("mode,name,frequency_hz\n1,a,100\n", "missing column"),
    (HEADER + ",extra\n1,a,100,0.01,1,0.1,5\n", "unknown column"),
    (HEADER + "\n", "no modes"),
    (HEADER + "\n1,a,-100,0.01,1,0.1\n", "frequency_hz = -100.0"),
    (HEADER + "\n1,a,100,0.01,0,0.1\n", "modal_mass_kg = 0.0"),
    (HEADER + "\n1,a,nan,0.01,1,0.1\n", "frequency_hz = nan"),
    (HEADER + "\n1,a,100,0.01,1,abc\n", "phi = 'abc' is not a number"),
    (HEADER + "\n1,a,100,0.01,1,0.1\n2,a,200,0.01,1,0.1\n", "duplicate mode names: a"),
    (HEADER + "\n1,a,100,0.01,1,0.1\n1,b,200,0.01,1,0.1\n", "duplicate mode numbers: 1"),
    (HEADER + "\n1,a,100,0.01,1,0.1\n2,b,200,0.01\n", "row 3: 4 fields"),
    (HEADER + "\n1,a,100,-0.5,1,0.1\n", "damping_ratio = -0.5"),
])
def test_malformed_files_give_clear_errors(tmp_path, text, match):
    with pytest.raises(ValidationError, match=match):
        _load(tmp_path, text)


def test_all_problems_are_reported_at_once(tmp_path):
    with pytest.raises(ValidationError) as exc:
        _load(tmp_path, HEADER + "\n1,a,-1,0.01,-1,0.1\n")
    assert len(exc.value.problems) == 2


def test_paths_that_are_not_csv_files(tmp_path):
    with pytest.raises(ValidationError, match="does not exist"):
        ModalBase.from_csv(tmp_path / "missing.csv")
    with pytest.raises(ValidationError, match="directory"):
        ModalBase.from_csv(tmp_path)
    (tmp_path / "bin.csv").write_bytes(b"\x00\x01\x02binary")
    with pytest.raises(ValidationError, match="binary"):
        ModalBase.from_csv(tmp_path / "bin.csv")


def test_a_million_rows_is_refused_quickly(tmp_path):
    p = tmp_path / "big.csv"
    with open(p, "w") as fh:
        fh.write(HEADER + "\n")
        fh.writelines(f"{i},m{i},{100 + i},0.01,1,0.1\n" for i in range(1, 1_000_001))
    with pytest.raises(ValidationError, match="at most"):
        ModalBase.from_csv(p)
