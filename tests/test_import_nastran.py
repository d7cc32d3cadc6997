"""Nastran punch files (modal_import/nastran.py): the CalculiX cantilever's modes written as a
Nastran SOL 103 would punch them (mm-t-s, mass-normalized in model units, or with an .f06's
generalized masses; GRID cards in small, large and free field, through an INCLUDE) read back to
the base the .frd gives; Nastran's number formats; malformed files refused naming the line."""
import math
from pathlib import Path

import numpy as np
import pytest

from squeal_model import ModalBase, ValidationError
from squeal_model.cli import main
from squeal_model.modal_import import DampingModel, read_frd, read_nastran, to_modal_base
from squeal_model.modal_import.nastran import nastran_real

FRD = Path(__file__).parent / "data" / "beam_modes.frd"
CONTACT = dict(contact_point=(0.0, 0.01, 1.0), lateral=(0, 0, -1), direction=(0, 1, 0),
               damping=DampingModel.parse("0.001"))


@pytest.fixture(scope="module")
def beam():
    ms = read_frd(FRD)
    return ms, to_modal_base(ms, **CONTACT).base


def _e(x):
    return f"{x:18.6E}"


def write_punch(path, ms, scale, gmass=None, extra_block=True):
    """The punch records of ``ms``'s modes with shapes * scale (per mode), 72 + 8 columns."""
    recs = []
    if extra_block:   # an output the reader must skip: SPC forces of the same run
        recs += ["$TITLE   = CANTILEVER", "$SUBTITLE= SOL 103", "$LABEL   =", "$SPCF", "$REAL OUTPUT",
                 "$SUBCASE ID =           1", "$EIGENVALUE =  1.0000000E+00  MODE =     1",
                 f"{int(ms.node_ids[0]):10d}       G{_e(1.0)}{_e(2.0)}{_e(3.0)}",
                 f"-CONT-            {_e(0.0)}{_e(0.0)}{_e(0.0)}"]
    for j, num in enumerate(ms.numbers):
        lam = (2 * math.pi * ms.frequency_hz[j]) ** 2
        recs += ["$TITLE   = CANTILEVER", "$SUBTITLE= SOL 103", "$LABEL   =", "$EIGENVECTOR", "$REAL OUTPUT",
                 "$SUBCASE ID =           1", f"$EIGENVALUE = {lam:14.7E}  MODE = {int(num):5d}"]
        for n, s in zip(ms.node_ids, ms.shapes[j] * scale[j]):
            recs.append(f"{int(n):10d}       G{_e(s[0])}{_e(s[1])}{_e(s[2])}")
            recs.append(f"-CONT-            {_e(0.0)}{_e(0.0)}{_e(0.0)}")
    path.write_text("".join(f"{r:<72s}{k + 1:8d}\n" for k, r in enumerate(recs)))
    return path


def _small(x):
    t = f"{x:.4f}" if x != 0 else "0."
    return t.replace("e", "") if len(t) <= 8 else f"{x:.2E}".replace("E", "")


def write_bdf(path, ms, length, form="small"):
    """GRID cards of ``ms``'s nodes in model units (coordinates / length), through an INCLUDE."""
    inc = path.with_name(path.stem + "_grids.bdf")
    lines = ["$ grids of the cantilever"]
    for n, x in zip(ms.node_ids, ms.coordinates / length):
        if form == "small":
            lines.append("GRID    " + f"{int(n):<8d}" + " " * 8 + "".join(f"{_small(v):<8s}" for v in x))
        elif form == "large":
            lines.append("GRID*   " + f"{int(n):<16d}" + " " * 16 + "".join(f"{v:<16.9E}" for v in x[:2]) + "*G")
            lines.append("*G      " + f"{x[2]:<16.9E}" + f"{0:<16d}")
        else:
            lines.append(f"GRID,{int(n)},,{float(x[0])!r},{float(x[1])!r},{float(x[2])!r}")
    inc.write_text("\n".join(lines) + "\n")
    path.write_text(f"SOL 103\nCEND\nBEGIN BULK\nPARAM,POST,-1\nINCLUDE '{inc.name}'\nENDDATA\n")
    return path


def write_f06(path, ms, gm):
    rows = ["1    CANTILEVER                                   PAGE     7", "",
            "                                              R E A L   E I G E N V A L U E S",
            "   MODE    EXTRACTION      EIGENVALUE            RADIANS             CYCLES            GENERALIZED"
            "         GENERALIZED", "    NO.       ORDER                                                       "
            "MASS              STIFFNESS"]
    for j, (num, f) in enumerate(zip(ms.numbers, ms.frequency_hz)):
        w = 2 * math.pi * f
        rows.append(f"{int(num):9d}{j + 1:9d}{w * w:20.6E}{w:20.6E}{f:20.6E}{gm[j]:20.6E}{gm[j] * w * w:20.6E}")
    rows.append("1    CANTILEVER                                   PAGE     8")
    path.write_text("\n".join(rows) + "\n")
    return path


def test_nastran_numbers():
    for text, x in (("1.5", 1.5), ("1.5E-3", 1.5e-3), ("1.5D-3", 1.5e-3), ("1.5-3", 1.5e-3), (".5+2", 50.0),
                    ("-.5+2", -50.0), ("7.", 7.0), ("12", 12.0), ("-1.2E+02", -120.0), (" 3.25 ", 3.25)):
        assert nastran_real(text) == x, text
    for bad in ("abc", "1.5e", "--1", "1..2", "", "1.5E+"):
        with pytest.raises(ValueError):
            nastran_real(bad)


@pytest.mark.parametrize("form", ["small", "large", "free"])
def test_a_mass_normalized_mm_t_s_punch_reads_back_to_the_frd_base(beam, tmp_path, form):
    ms, ref = beam
    # mass-normalized in t mm^2: the SI mass-normalized shapes (1 kg m^2) times sqrt(1e3)
    pch = write_punch(tmp_path / "beam.pch", ms, np.full(ms.n_modes, 1e3 / math.sqrt(1e3)))
    write_bdf(tmp_path / "beam.bdf", ms, 1e-3, form)
    got = read_nastran(pch, units="mm-t-s")
    assert got.kind == "Nastran punch" and list(got.numbers) == list(ms.numbers)
    assert any("mass-normalized" in n for n in got.notes)
    res = to_modal_base(got, **CONTACT)
    assert res.contact_distance < 1e-9
    assert np.allclose(res.base.frequency_hz, ref.frequency_hz, rtol=2e-7)   # E14.7 eigenvalues
    assert np.allclose(res.base.phi, ref.phi, rtol=2e-6, atol=1e-9 * np.max(np.abs(ref.phi)))   # E18.6 shapes


def test_generalized_masses_of_an_f06_give_the_same_base(beam, tmp_path):
    ms, ref = beam
    gm = np.linspace(0.5, 4.0, ms.n_modes)        # NORM=MAX-like shapes: generalized masses other than 1
    pch = write_punch(tmp_path / "b.pch", ms, np.sqrt(gm), extra_block=False)   # s^T M s = gm
    write_bdf(tmp_path / "b.bdf", ms, 1.0)
    got = read_nastran(pch, f06=write_f06(tmp_path / "b.f06", ms, gm))
    assert np.allclose(got.modal_mass, gm, rtol=1e-6)
    res = to_modal_base(got, **CONTACT)
    assert np.allclose(res.base.phi, ref.phi, rtol=2e-6, atol=1e-9 * np.max(np.abs(ref.phi)))
    kept = to_modal_base(got, normalize=False, **CONTACT).base   # the file's masses kept
    assert np.allclose(kept.modal_mass, gm, rtol=1e-6)


def _good(tmp_path, ms):
    pch = write_punch(tmp_path / "g.pch", ms, np.ones(ms.n_modes), extra_block=False)
    write_bdf(tmp_path / "g.bdf", ms, 1.0)
    return pch


@pytest.mark.parametrize("mutate,needles", [
    (lambda t: t.replace("$REAL OUTPUT", "$REAL-IMAGINARY OUTPUT", 1), ["line 5", "real-imaginary output"]),
    (lambda t: "\n".join(ln for k, ln in enumerate(t.splitlines()) if k != 8) + "\n", ["line 9", "(line 8) has no -CONT-"]),
    (lambda t: "\n".join(t.splitlines()[:-1]) + "\n", ["no -CONT- record", "truncated"]),
    (lambda t: t.replace("$EIGENVECTOR", "$DISPLACEMENTS"), ["no $EIGENVECTOR blocks"]),
    (lambda t: t.replace("$EIGENVALUE", "$EIGENVALUX", 1), ["without its $EIGENVALUE header"]),
    (lambda t: t.replace("E-0", "X-0", 1), ["cannot read the record", "X-0"]),
    (lambda t: "garbage\n" + t, ["line 1", "not a punch file"]),
])
def test_malformed_punch_files_are_refused_naming_the_line(beam, tmp_path, mutate, needles):
    pch = _good(tmp_path, beam[0])
    pch.write_text(mutate(pch.read_text()))
    with pytest.raises(ValidationError) as e:
        read_nastran(pch, bdf=tmp_path / "g.bdf")
    assert all(n in str(e.value) for n in needles), str(e.value)


def test_bulk_data_problems_are_refused(beam, tmp_path):
    ms = beam[0]
    pch = _good(tmp_path, ms)
    grids = tmp_path / "g_grids.bdf"
    text = grids.read_text()
    first = text.splitlines()[1]
    for bad, needle in ((first[:16] + "       5" + first[24:], "CP = 5"),
                        (first + "       3", "CD = 3"),
                        ("", "have no GRID card"),
                        (first + "\n" + first, "defined twice")):
        grids.write_text(text.replace(first, bad, 1))
        with pytest.raises(ValidationError) as e:
            read_nastran(pch)
        assert needle in str(e.value) and ("g_grids.bdf" in str(e.value) or not bad), str(e.value)
    grids.write_text(text)
    with pytest.raises(ValidationError, match="units = 'inch'"):
        read_nastran(pch, units="inch")
    (tmp_path / "g.bdf").unlink()
    with pytest.raises(ValidationError, match="no bulk data beside it"):
        read_nastran(pch)


def test_import_modes_cli_reads_a_nastran_punch(beam, tmp_path, capsys):
    ms, ref = beam
    pch = write_punch(tmp_path / "beam.pch", ms, np.full(ms.n_modes, math.sqrt(1e3)))
    write_bdf(tmp_path / "beam.bdf", ms, 1e-3)
    out = tmp_path / "beam.csv"
    rc = main(["import-modes", str(pch), "--nastran", "--units", "mm-t-s", "--contact-point", "0,0.01,1",
               "--lateral", "0,0,-1", "--direction", "0,1,0", "--damping", "0.001", "--out", str(out)])
    text = capsys.readouterr().out
    assert rc == 0 and "Nastran punch" in text, text
    assert np.allclose(ModalBase.from_csv(out).phi, ref.phi, rtol=2e-6, atol=1e-9 * np.max(np.abs(ref.phi)))
    rc = main(["import-modes", str(tmp_path / "none.pch"), "--nastran", "--contact-node", "1", "--out", str(out)])
    err = capsys.readouterr().err
    assert rc == 2 and "none.pch: does not exist" in err and "Traceback" not in err
