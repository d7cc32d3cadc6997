"""The exponential (first-order-hold) step coefficients in C: squeal_model/core/sq_expm.{h,c}.

The two C files are compiled here into a temporary shared library (gcc) and called through
ctypes, independently of the package build.  Checked:
  * sq_expm4 against scipy.linalg.expm on random and stiff 4x4 matrices (1-norms 1e-6 .. 1e3),
    against exact exponentials (diagonal, nilpotent) and, when mpmath is installed, against a
    60-digit exponential;
  * the coefficient block against the slow reference of naive_expm.py (scipy.linalg.expm of the
    augmented matrix, one mode at a time) for undamped, lightly damped, critically damped
    (xi = 1 exactly), overdamped (xi = 8, 10) and rigid (k = 0) modes, h = 1e-7 .. 1e-4 s;
  * the analytic limit: the E block of an undamped mode keeps the exact phase, the Newmark map
    shows its (omega h)^2 / 12 frequency error; both schemes agree to O(h^2);
  * bad input returns -1 and writes nothing.

Error measure for the coefficients ("relative to the largest entry of its column block"): the
entries are grouped by the column of the augmented exponential they come from, per mode:
(E11, E21), (E12, E22), (Gamma0_q, Gamma0_v), (Gamma1_q, Gamma1_v), Phi (E11, E21) for row 8
and Phi (E12, E22) for row 9; each entry's error is divided by the largest |entry| of its group.
Per-entry relative errors of the small entries (Gamma_q ~ (omega h)^2 Gamma_v) are larger,
~1e-12, in scipy and here alike: that is the normwise conditioning of the exponential.

Known scipy defect (scipy 1.17, float64): in the [13/13] Pade branch its U carries an extra
2^(-6s) A^6 (the last dgemm accumulates into the buffer that still holds A^6), an error of up
to ~1e-11 relative on random 4x4 matrices of norm 1e3 and ~4e-14 on the augmented matrices
here.  The C code uses the published U; the sq_expm4 comparison with scipy therefore allows
1e-13 * max(1, ||A||_1), and the comparison with the 60-digit exponential is the tight one.
"""
import ctypes
import math
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from tools import require
import scipy.linalg

from naive_expm import augmented_matrix, exponential_coefficients_reference, newmark_step_matrices

CORE = Path(__file__).resolve().parents[1] / "squeal_model" / "core"
SOURCES = [CORE / "common" / "sq_expm.c", CORE / "common" / "sq_detmath.c"]   # the core's exp, log2, pow, sinh
HEADER = CORE / "common" / "sq_expm.h"
WARN = ["-std=c99", "-O2", "-Wall", "-Wextra", "-pedantic"]
_P = ctypes.POINTER(ctypes.c_double)


@pytest.fixture(scope="module")
def lib(tmp_path_factory):
    gcc = shutil.which("gcc")
    assert gcc, "gcc is needed (the package itself is compiled with it): cannot compile squeal_model/core/sq_expm.c"
    ext = ".dll" if sys.platform == "win32" else ".so"
    out = tmp_path_factory.mktemp("sq_expm") / ("libsq_expm" + ext)
    cmd = [gcc, "-O2", "-shared", "-fPIC", "-std=c99", *map(str, SOURCES), "-o", str(out), "-lm"]
    res = subprocess.run(cmd, capture_output=True, text=True)
    assert res.returncode == 0, f"{' '.join(cmd)} failed:\n{res.stderr}"
    so = ctypes.CDLL(str(out))
    so.sq_expm4.argtypes = [_P, _P]
    so.sq_expm4.restype = ctypes.c_int
    so.sq_exponential_coefficients.argtypes = [ctypes.c_int, _P, _P, _P, _P, ctypes.c_double,
                                               _P, _P, _P]
    so.sq_exponential_coefficients.restype = ctypes.c_int
    return so


def _ptr(a):
    return a.ctypes.data_as(_P) if a is not None else None


def c_expm4(lib, a):
    a = np.ascontiguousarray(a, dtype=float).reshape(4, 4)
    out = np.empty((4, 4))
    rc = lib.sq_expm4(_ptr(a), _ptr(out))
    return rc, out


def c_coefficients(lib, m, c, k, phi, h, n=None, coef=None):
    m, c, k, phi = (np.ascontiguousarray(np.atleast_1d(a), dtype=float) for a in (m, c, k, phi))
    n = m.size if n is None else n
    if coef is None:
        coef = np.full((12, max(m.size, 1)), -7.0)
    Ga, Gb = ctypes.c_double(-7.0), ctypes.c_double(-7.0)
    rc = lib.sq_exponential_coefficients(n, _ptr(m), _ptr(c), _ptr(k), _ptr(phi), h, _ptr(coef),
                                         ctypes.byref(Ga), ctypes.byref(Gb))
    return rc, coef, Ga.value, Gb.value


def block_error(coef, ref, phi):
    """Largest error of coef against ref, each entry relative to the largest |entry| of its
    column block (see the module doc); rows 10 and 11 must be exact copies."""
    assert np.array_equal(coef[10:], ref[10:])
    worst = 0.0
    for a, b in [(0, 2), (1, 3), (4, 6), (5, 7)]:
        scale = np.maximum(np.abs(ref[a]), np.abs(ref[b]))
        worst = max(worst, float(np.max(np.abs(coef[[a, b]] - ref[[a, b]]) / scale)))
    for row, (a, b) in [(8, (0, 2)), (9, (1, 3))]:
        scale = np.abs(phi) * np.maximum(np.abs(ref[a]), np.abs(ref[b]))
        worst = max(worst, float(np.max(np.abs(coef[row] - ref[row]) / scale)))
    return worst


def modal_set(xi, fs=(10.0, 100.0, 500.0, 1000.0, 2000.0, 4000.0, 6300.0)):
    fs = np.asarray(fs, dtype=float)
    w = 2 * np.pi * fs
    m = np.array([1.0, 0.5, 2.0, 1.0, 0.7, 1.3, 1.0, 0.05, 20.0])[: fs.size]
    k = w * w * m
    c = 2.0 * xi * w * m
    phi = np.linspace(-0.1, 0.12, fs.size)
    return m, c, k, phi


# ---------------------------------------------------------------- build hygiene

@pytest.mark.parametrize("compiler", ["gcc", "x86_64-w64-mingw32-gcc"])
def test_compiles_warning_free(compiler, tmp_path):
    cc = require(compiler)
    for src in SOURCES:
        cmd = [cc, *WARN, "-c", str(src), "-o", str(tmp_path / (src.stem + ".o"))]
        res = subprocess.run(cmd, capture_output=True, text=True)
        assert res.returncode == 0 and res.stderr.strip() == "", res.stderr
    assert HEADER.exists()


# ---------------------------------------------------------------- sq_expm4

def _random_matrices(seed, count, stiff):
    rng = np.random.default_rng(seed)
    norms = np.logspace(-6, 3, count)
    out = []
    for nrm in norms:
        if stiff:   # real negative spectrum spread over 1 .. 1e4, non-normal
            Q = rng.standard_normal((4, 4)) + 2 * np.eye(4)
            lam = -np.logspace(0, rng.uniform(1, 4), 4)
            A = Q @ np.diag(lam) @ np.linalg.inv(Q)
        else:
            A = rng.standard_normal((4, 4))
        out.append(A * (nrm / np.abs(A).sum(axis=0).max()))
    return out


@pytest.mark.parametrize("stiff", [False, True], ids=["random", "stiff"])
def test_expm4_matches_scipy(lib, stiff):
    worst = 0.0
    for A in _random_matrices(11 + stiff, 60, stiff):
        rc, X = c_expm4(lib, A)
        assert rc == 0
        S = scipy.linalg.expm(A)
        err = np.abs(X - S).max() / np.abs(S).max()
        tol = 1e-13 * max(1.0, np.abs(A).sum(axis=0).max())
        assert err <= tol, (A, err)
        worst = max(worst, err / tol)
    print(f"sq_expm4 vs scipy ({'stiff' if stiff else 'random'}): worst err/tol {worst:.2e}")


def test_expm4_small_norms_match_scipy_to_roundoff(lib):
    """Below ||A|| ~ 1 scipy takes the degree 3..9 branches (no defect): both agree to a few
    units of round-off (measured: <= 2.3e-16 relative)."""
    for A in _random_matrices(5, 40, False)[:24]:          # norms 1e-6 .. ~0.1
        rc, X = c_expm4(lib, A)
        S = scipy.linalg.expm(A)
        assert rc == 0 and np.abs(X - S).max() <= 2e-15 * np.abs(S).max()


def test_expm4_against_high_precision(lib):
    import mpmath
    mpmath.mp.dps = 60
    worst_c = worst_s = 0.0
    for stiff in (False, True):
        for A in _random_matrices(21 + stiff, 30, stiff):
            T = np.array(mpmath.expm(mpmath.matrix(A.tolist())).tolist(), dtype=float)
            rc, X = c_expm4(lib, A)
            assert rc == 0
            scale = np.abs(T).max()
            worst_c = max(worst_c, np.abs(X - T).max() / scale)
            worst_s = max(worst_s, np.abs(scipy.linalg.expm(A) - T).max() / scale)
    print(f"sq_expm4 vs 60 digits: {worst_c:.2e} (scipy: {worst_s:.2e})")
    assert worst_c <= 1e-12


def test_expm4_exact_cases(lib):
    # diagonal (and zero) matrices: exp of the diagonal
    d = np.array([-3.0, 0.0, 1e-9, 2.5])
    rc, X = c_expm4(lib, np.diag(d))
    assert rc == 0 and np.array_equal(X, np.diag(np.exp(d)))
    rc, X = c_expm4(lib, np.zeros((4, 4)))
    assert rc == 0 and np.array_equal(X, np.eye(4))
    # nilpotent: the series stops at N^3 / 6
    rng = np.random.default_rng(3)
    for scale in (1e-4, 1.0, 30.0):
        N = np.triu(rng.standard_normal((4, 4)), 1) * scale
        exact = np.eye(4) + N + N @ N / 2 + N @ N @ N / 6
        for M, E in ((N, exact), (N.T, exact.T)):
            rc, X = c_expm4(lib, M)
            assert rc == 0
            assert np.abs(X - E).max() <= 1e-15 * np.abs(E).max()
            assert np.all(X[np.abs(E) == 0] == 0)                # exact zeros kept
    # exp(A) exp(-A) = I and exp(A)^2 = exp(2A)
    A = _random_matrices(8, 10, False)[7]
    _, X = c_expm4(lib, A)
    _, Y = c_expm4(lib, -A)
    _, Z = c_expm4(lib, 2 * A)
    size = np.abs(X).sum(axis=1).max() * np.abs(Y).sum(axis=0).max()
    assert np.abs(X @ Y - np.eye(4)).max() <= 1e-14 * size
    assert np.abs(X @ X - Z).max() <= 1e-14 * np.abs(Z).max()


def test_expm4_in_place(lib):
    A = np.ascontiguousarray(_random_matrices(9, 10, False)[8])
    _, X = c_expm4(lib, A)
    B = A.copy()
    assert lib.sq_expm4(_ptr(B), _ptr(B)) == 0
    assert np.array_equal(B, X)


# ---------------------------------------------------------------- coefficients

CASES = {"undamped": 0.0, "light 1e-3": 1e-3, "light 0.02": 0.02, "xi 0.5": 0.5,
         "critical": 1.0, "overdamped 2": 2.0, "overdamped 8": 8.0, "overdamped 10": 10.0}


@pytest.mark.parametrize("h", [1e-7, 1e-6, 1e-5, 1e-4])
@pytest.mark.parametrize("case", list(CASES))
def test_coefficients_match_reference(lib, case, h):
    m, c, k, phi = modal_set(CASES[case])
    rc, coef, Ga, Gb = c_coefficients(lib, m, c, k, phi, h)
    assert rc == 0
    ref, Ga_ref, Gb_ref = exponential_coefficients_reference(m, c, k, phi, h)
    err = block_error(coef, ref, phi)
    print(f"{case:14s} h={h:.0e}: max block-relative error vs scipy {err:.2e}")
    assert err <= 1e-13
    assert abs(Ga - Ga_ref) <= 1e-13 * np.sum(np.abs(ref[6] * phi))
    assert abs(Gb - Gb_ref) <= 1e-13 * np.sum(np.abs(ref[7] * phi))
    assert Gb >= 0.0


@pytest.mark.parametrize("xi", [0.0, 0.02, 1.0, 8.0])
def test_augmented_identity_by_quadrature(lib, xi):
    """expm([[A h, b h, 0], [0, 0, 1], [0, 0, 0]]) = [[E, Gamma_a, Gamma_b], [0, 1, 1], [0, 0, 1]],
    checked with Gamma_a, Gamma_b as integrals (adaptive quadrature of expm(A s) b) and the
    first-order-hold weights Gamma0 = (1/h) int e^{As} s ds b, Gamma1 = (1/h) int e^{As} (h-s) ds b."""
    from scipy.integrate import quad_vec
    omega, m, h = 2 * np.pi * 3000.0, 0.8, 4e-5
    k, c = omega * omega * m, 2 * xi * omega * m
    A = np.array([[0.0, 1.0], [-k / m, -c / m]])
    b = np.array([0.0, 1.0 / m])
    rc, X = c_expm4(lib, augmented_matrix(m, c, k, h))
    assert rc == 0
    assert np.array_equal(X[2:], [[0.0, 0.0, 1.0, 1.0], [0.0, 0.0, 0.0, 1.0]])
    g = lambda s: scipy.linalg.expm(A * s) @ b                     # noqa: E731
    quad = dict(epsabs=0.0, epsrel=1e-13)
    gamma_a = quad_vec(g, 0.0, h, **quad)[0]
    gamma_b = quad_vec(lambda t: g(h - t) * t / h, 0.0, h, **quad)[0]
    gamma0 = quad_vec(lambda s: g(s) * s / h, 0.0, h, **quad)[0]
    scale = np.array([omega, 1.0])                                 # compare in (omega q, v)
    tol = 1e-11 * np.abs(gamma_a * scale).max()
    assert np.abs((X[:2, 0:2] - scipy.linalg.expm(A * h)) * scale[:, None]).max() <= 1e-13 * omega
    assert np.abs((X[:2, 2] - gamma_a) * scale).max() <= tol
    assert np.abs((X[:2, 3] - gamma_b) * scale).max() <= tol
    rc, coef, _, _ = c_coefficients(lib, m, c, k, 1.0, h)
    assert np.abs((coef[[4, 6], 0] - gamma0) * scale).max() <= tol
    assert np.abs((coef[[5, 7], 0] - gamma_b) * scale).max() <= tol


def test_critical_damping_is_not_special(lib):
    """xi = 1 exactly and xi = 1 +- 1e-9 give coefficients that differ by O(1e-9), no jump
    (closed-form formulas divide by the root difference there)."""
    w, h = 2 * np.pi * 2000.0, 1e-5
    rows = []
    for xi in (1.0 - 1e-9, 1.0, 1.0 + 1e-9):
        rc, coef, _, _ = c_coefficients(lib, 1.0, 2 * xi * w, w * w, 0.1, h)
        assert rc == 0
        rows.append(coef[:10, 0])
    below, at, above = np.array(rows)
    assert np.all(np.abs(above - below) <= 1e-7 * np.abs(at))
    assert np.all(np.abs(at - 0.5 * (below + above)) <= 1e-13 * np.abs(at))


def test_coefficients_random_modes_in_one_call(lib):
    """300 modes in one call (layout (12, n)), random frequency, damping, step, mass."""
    rng = np.random.default_rng(2024)
    n = 300
    f = 10 ** rng.uniform(1, math.log10(6300), n)
    xi = 10 ** rng.uniform(-4, 1, n)
    xi[::7], xi[3::7] = 1.0, 0.0
    m = 10 ** rng.uniform(-2, 2, n)
    w = 2 * np.pi * f
    k, c, phi = w * w * m, 2 * xi * w * m, rng.uniform(-0.2, 0.2, n)
    for h in (1e-7, 3e-6, 1e-4):
        rc, coef, Ga, Gb = c_coefficients(lib, m, c, k, phi, h)
        assert rc == 0
        ref, Ga_ref, Gb_ref = exponential_coefficients_reference(m, c, k, phi, h)
        assert block_error(coef, ref, phi) <= 1e-13
        assert abs(Gb - Gb_ref) <= 1e-13 * Gb_ref
        assert abs(Ga - Ga_ref) <= 1e-13 * np.sum(np.abs(ref[6] * phi))
        assert np.all(coef[7] * phi >= 0.0)      # Gamma1_v >= 0 for every mode


def test_rigid_modes(lib):
    """k = 0 (the augmented matrix is then upper triangular)."""
    m = np.array([1.0, 2.0, 0.5, 1.0])
    c = np.array([0.0, 1e-3, 10.0, 1e4])
    k = np.zeros(4)
    phi = np.array([0.1, -0.05, 0.2, 0.01])
    for h in (1e-7, 1e-5, 1e-4):
        rc, coef, _, _ = c_coefficients(lib, m, c, k, phi, h)
        assert rc == 0
        ref, _, _ = exponential_coefficients_reference(m, c, k, phi, h)
        assert np.array_equal(coef[2], np.zeros(4)) and np.array_equal(coef[0], np.ones(4))
        # free mass: E12 = h, E22 = 1, Gamma0_q = h^2/(3m), Gamma1_q = h^2/(6m), Gamma_v = h/(2m)
        np.testing.assert_allclose(coef[[1, 3], 0], [h, 1.0], rtol=1e-15)
        np.testing.assert_allclose(coef[4:8, 0] / phi[0],
                                   [h * h / 3, h * h / 6, h / 2, h / 2], rtol=1e-15)
        # damped free mass: E22 = exp(-c h / m), E12 = -expm1(-c h / m) m / c
        g = c[1:] / m[1:]
        np.testing.assert_allclose(coef[3, 1:], np.exp(-g * h), rtol=1e-15)
        np.testing.assert_allclose(coef[1, 1:], -np.expm1(-g * h) / g, rtol=1e-15)
        nz = ref != 0
        assert np.all(np.abs(coef - ref)[nz] <= 1e-12 * np.abs(ref)[nz])


def test_coefficients_against_high_precision(lib):
    import mpmath
    mpmath.mp.dps = 50

    def expm_mp(M):
        return np.array(mpmath.expm(mpmath.matrix(M.tolist())).tolist(), dtype=float)

    worst_c = worst_s = 0.0
    for xi in (0.0, 1e-3, 1.0, 8.0, 10.0):
        m, c, k, phi = modal_set(xi)
        for h in (1e-7, 1e-5, 1e-4):
            rc, coef, _, _ = c_coefficients(lib, m, c, k, phi, h)
            truth, _, _ = exponential_coefficients_reference(m, c, k, phi, h, expm=expm_mp)
            ref, _, _ = exponential_coefficients_reference(m, c, k, phi, h)
            worst_c = max(worst_c, block_error(coef, truth, phi))
            worst_s = max(worst_s, block_error(ref, truth, phi))
    print(f"coefficients vs 50 digits: {worst_c:.2e} (scipy: {worst_s:.2e})")
    assert worst_c <= 5e-14


# ---------------------------------------------------------------- analytic limit, Newmark

def _phase_after(step, omega, n_steps):
    """Accumulated rotation angle of z = q - i v / omega under x -> step @ x, from (1, 0)."""
    x = np.array([1.0, 0.0])
    z_prev = complex(1.0, 0.0)
    total = 0.0
    for _ in range(n_steps):
        x = step @ x
        z = complex(x[0], -x[1] / omega)
        total += math.atan2((z / z_prev).imag, (z / z_prev).real)
        z_prev = z
    return total, abs(z_prev)


def test_undamped_phase_exact_and_newmark_period_error(lib):
    h, omega, n_steps = 1e-4, 2 * np.pi * 500.0, 10000
    rc, coef, _, _ = c_coefficients(lib, 1.0, 0.0, omega * omega, 0.0, h)
    assert rc == 0
    E = coef[:4, 0].reshape(2, 2)
    phase, amp = _phase_after(E, omega, n_steps)
    exact = omega * n_steps * h
    assert abs(phase - exact) <= 1e-9 * exact
    assert abs(amp - 1.0) <= 1e-10

    P, _ = newmark_step_matrices(1.0, 0.0, omega * omega, h)
    phase_nm, amp_nm = _phase_after(P, omega, n_steps)
    rel_freq_err = phase_nm / exact - 1.0
    predicted = (omega * h) ** 2 / 12
    print(f"exponential phase error {abs(phase / exact - 1):.1e}; Newmark relative frequency error "
          f"{rel_freq_err:.5e}, -(omega h)^2/12 = {-predicted:.5e}")
    assert rel_freq_err < 0                                   # Newmark lengthens the period
    assert abs(-rel_freq_err - predicted) <= 0.05 * predicted
    assert abs(amp_nm - 1.0) <= 1e-10                         # trapezoidal rule: no decay


@pytest.mark.parametrize("xi", [0.0, 0.02, 1.0, 8.0])
def test_newmark_agrees_to_second_order(lib, xi):
    """Per step, as omega h -> 0: E - P -> -(hA)^3/12 and Gamma0,1 - B -> +-(h^2/12) A b, the
    relations of section 3 of the sq_expm.c comment, to O(omega h) relative, measured in the
    scaled state (omega q, v) so that both components count alike."""
    omega, m = 2 * np.pi * 500.0, 1.3
    k, c = omega * omega * m, 2 * xi * omega * m
    A = np.array([[0.0, 1.0], [-k / m, -c / m]])
    b = np.array([0.0, 1.0 / m])
    for wh in (1e-2, 2e-3):
        h = wh / omega
        rc, coef, _, _ = c_coefficients(lib, m, c, k, 1.0, h)
        assert rc == 0
        E = coef[:4, 0].reshape(2, 2)
        g0, g1 = coef[[4, 6], 0], coef[[5, 7], 0]
        P, B = newmark_step_matrices(m, c, k, h)
        S = np.diag([omega, 1.0])
        Si = np.diag([1.0 / omega, 1.0])
        hA3 = -S @ np.linalg.matrix_power(h * A, 3) @ Si / 12
        dA = S @ (h * h * (A @ b) / 12)
        tol = 2 * wh * (1 + 2 * xi) ** 2
        dev_E = np.abs(S @ (E - P) @ Si - hA3).max() / np.abs(hA3).max()
        dev_0 = np.abs(S @ (g0 - B) - dA).max() / np.abs(dA).max()
        dev_1 = np.abs(S @ (g1 - B) + dA).max() / np.abs(dA).max()
        print(f"xi={xi} omega h={wh:g}: relative deviations from the leading terms "
              f"E {dev_E:.1e}, Gamma0 {dev_0:.1e}, Gamma1 {dev_1:.1e}")
        assert max(dev_E, dev_0, dev_1) <= tol


def test_forced_response_difference_is_second_order(lib):
    """A mode driven by a smooth force: exponential-FOH and Newmark final states differ by
    O(h^2) (ratio ~4 per halving of h)."""
    omega, xi, m = 2 * np.pi * 500.0, 0.02, 1.0
    k, c = omega * omega * m, 2 * xi * omega * m
    Omega, T = 2 * np.pi * 300.0, 0.01

    def run(n_steps):
        h = T / n_steps
        rc, coef, _, _ = c_coefficients(lib, m, c, k, 1.0, h)
        assert rc == 0
        E = coef[:4, 0].reshape(2, 2)
        g0, g1 = coef[[4, 6], 0], coef[[5, 7], 0]
        P, B = newmark_step_matrices(m, c, k, h)
        x = y = np.zeros(2)
        for i in range(n_steps):
            f0, f1 = math.cos(Omega * i * h), math.cos(Omega * (i + 1) * h)
            x = E @ x + g0 * f0 + g1 * f1
            y = P @ y + B * (f0 + f1)
        scale = np.array([omega, 1.0])
        return np.abs((x - y) * scale).max()

    d = [run(n) for n in (200, 400, 800)]
    for coarse, fine in zip(d, d[1:]):
        assert 3.5 <= coarse / fine <= 4.5, d


# ---------------------------------------------------------------- bad input

def test_bad_input_returns_minus_one(lib):
    m, c, k, phi = modal_set(0.02, fs=(100.0, 500.0, 1000.0))
    good = dict(m=m, c=c, k=k, phi=phi)
    assert c_coefficients(lib, m, c, k, phi, 1e-6)[0] == 0

    def check(rc_coef, what):
        rc, coef, Ga, Gb = rc_coef
        assert rc == -1, what
        assert np.all(coef == -7.0) and Ga == -7.0 and Gb == -7.0, f"{what}: something was written"

    for h in (0.0, -1e-6, float("nan"), float("inf")):
        check(c_coefficients(lib, m, c, k, phi, h), f"h = {h}")
    for name in good:
        for bad in (float("nan"), float("inf"), -float("inf")):
            args = {key: val.copy() for key, val in good.items()}
            args[name][1] = bad
            check(c_coefficients(lib, h=1e-6, **args), f"{name}[1] = {bad}")
    for name, bad in (("m", 0.0), ("m", -1.0), ("k", -1.0), ("c", -1e-12)):
        args = {key: val.copy() for key, val in good.items()}
        args[name][2] = bad
        check(c_coefficients(lib, h=1e-6, **args), f"{name}[2] = {bad}")
    check(c_coefficients(lib, m, c, k, phi, 1e-6, n=-1), "n = -1")

    # NULL pointers
    Ga, Gb = ctypes.c_double(), ctypes.c_double()
    coef = np.zeros((12, 3))
    assert lib.sq_exponential_coefficients(3, None, _ptr(c), _ptr(k), _ptr(phi), 1e-6, _ptr(coef),
                                           ctypes.byref(Ga), ctypes.byref(Gb)) == -1
    assert lib.sq_exponential_coefficients(3, _ptr(m), _ptr(c), _ptr(k), _ptr(phi), 1e-6, None,
                                           ctypes.byref(Ga), ctypes.byref(Gb)) == -1
    assert lib.sq_exponential_coefficients(3, _ptr(m), _ptr(c), _ptr(k), _ptr(phi), 1e-6,
                                           _ptr(coef), None, ctypes.byref(Gb)) == -1
    # n = 0: nothing to do, sums are zero
    assert lib.sq_exponential_coefficients(0, None, None, None, None, 1e-6, None,
                                           ctypes.byref(Ga), ctypes.byref(Gb)) == 0
    assert Ga.value == 0.0 and Gb.value == 0.0


def test_expm4_bad_input(lib):
    for bad in (float("nan"), float("inf"), -float("inf")):
        A = np.eye(4)
        A[1, 2] = bad
        rc, X = c_expm4(lib, A)
        assert rc == -1 and np.all(np.isnan(X))
    # a finite input whose exponential overflows is reported too
    rc, _ = c_expm4(lib, np.diag([1000.0, 0.0, 0.0, 0.0]))
    assert rc == -1
    rc, _ = c_expm4(lib, 800.0 * np.ones((4, 4)))
    assert rc == -1
