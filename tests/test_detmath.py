"""The core's own elementary functions (core/common/sq_detmath.h) against mpmath at 40 digits, and the
built binaries against the C library: the core calls no exp, log, pow, sin, cos or sinh of the C
runtime (whose last bits differ between glibc, mingw-w64, Microsoft's and musl's), so that an FMU
steps with the same bits on every host."""
import glob
import math
import os
import subprocess
import sys
import zipfile

import mpmath   # a dev dependency (pyproject.toml)
import numpy as np
import pytest

from squeal_model import _kernel
from tools import require

U = 2.0 ** -53   # the unit roundoff


@pytest.fixture(autouse=True)
def _digits():
    with mpmath.workdps(40):
        yield


def _rel(got, exact):
    """|got - exact| / |exact| in units of U (exact an mpmath number, not 0)."""
    return float(abs(mpmath.mpf(got) - exact) / abs(exact)) / U


def _ulps(got, exact):
    """|got - exact| in units in the last place of the exact value's binade (exact a positive mpmath number)."""
    return float(abs(mpmath.mpf(got) - exact) / float(np.spacing(float(exact))))


@pytest.mark.parametrize("n", [1, 2, 3, 4, 5, 7, 8, 12, 499, 500, 998, 999, 1000, 1024, 65536, 100003])
def test_the_cosine_and_sine_of_the_fft_and_window_are_within_three_units_of_the_exact(n):
    """sq_cos_sin_2pi (the twiddles and the Hann window) for every k of small n and 2000 spread ones of
    large n, and k outside [0, n) (periodic)."""
    ks = list(range(n)) if n <= 1024 else sorted(set(np.linspace(0, n - 1, 2000).astype(int)))
    for k in ks + [-1, -n - 3, n, 3 * n + 1]:
        c, s = _kernel.cos_sin_2pi(k, n)
        a = 2 * mpmath.pi * k / n
        for got, exact in ((c, mpmath.cos(a)), (s, mpmath.sin(a))):
            # relative error <= 3 u: the reduced argument x = (pi/4) m / n carries <= 1.5 u (three roundings),
            # which reaches sin x and cos x at most as 1.5 u relative (x cot x <= 1, x tan x <= 1 for x <= pi/4),
            # and the polynomial with its last product <= 1.5 u; exact zeros (to 40 digits) exactly
            assert abs(mpmath.mpf(got) - exact) <= max(3 * U * abs(exact), 1e-35), (k, n, got)
    with pytest.raises(ValueError, match="n = 0"):
        _kernel.cos_sin_2pi(1, 0)


def test_the_logarithms_are_within_three_units_of_the_exact():
    """sq_log, sq_log2, sq_log10 over 1e-300..1e300, around 1 and the octave boundaries of the reduction:
    within 3 u of the result, or 3 u absolute where the result is near 0 (x near 1: the series' z there is
    exact to 1.5 u relative, the result's absolute error u ln 2 where e ln 2 cancels the series); log2 exact
    at powers of two (sq_expm.c takes ceil(log2(.)) of them)."""
    rng = np.random.default_rng(7)
    xs = list(10.0 ** rng.uniform(-300, 300, 3000)) + list(1.0 + rng.uniform(-0.3, 0.3, 1000))
    xs += [math.sqrt(0.5) * (1 + d) * 2.0 ** e for d in (-1e-16, 0.0, 1e-16) for e in range(-5, 6)] + [1.0, 2.0, 0.5, 10.0]
    for x in xs:
        for got, exact in ((_kernel.log(x), mpmath.log(x)), (_kernel.log10(x), mpmath.log10(x)),
                           (_kernel.log2(x), mpmath.log(x, 2))):
            assert abs(mpmath.mpf(got) - exact) <= 3 * U * max(abs(exact), 1.0), (x, got)
    for e in range(-1074, 1024):
        assert _kernel.log2(2.0 ** e) == e
    for f in (_kernel.log, _kernel.log2, _kernel.log10):
        assert f(1.0) == 0.0 and f(0.0) == -math.inf and math.isnan(f(-1.0)) and f(math.inf) == math.inf


def test_exp_is_within_half_an_ulp_and_a_hundredth_of_the_exact():
    """sq_exp (the friction law's exponential) within 0.51 ulp (units in the last place) of the exact over [-708, 708], at random points,
    at the table's nodes k ln2/128 and midway between them (where the reduced argument is largest); below
    -708, where the results become subnormal, within one unit of their own spacing; and its limits."""
    rng = np.random.default_rng(11)
    xs = list(rng.uniform(-708, 708, 4000)) + list(rng.uniform(-1, 1, 2000)) + list(rng.uniform(-50, 0, 2000))
    nodes = [float(k * mpmath.log(2) / 128) for k in range(-300, 300, 7)]
    xs += nodes + [x + float(mpmath.log(2) / 256) for x in nodes] + [0.0, 1.0, -1.0, 1e-300, -1e-300, 708.0, -708.0]
    worst = max(_ulps(_kernel.exp(x), mpmath.exp(x)) for x in xs)
    assert worst <= 0.51, worst
    for x in rng.uniform(-745.1, -708, 2000):
        exact = mpmath.exp(x)
        spacing = 2.0 ** -1074 if exact < 2.0 ** -1022 else float(np.spacing(float(exact)))
        assert abs(mpmath.mpf(_kernel.exp(x)) - exact) <= spacing, x
    assert _kernel.exp(0.0) == 1.0 and _kernel.exp(-math.inf) == 0.0 and _kernel.exp(math.inf) == math.inf
    assert math.isnan(_kernel.exp(math.nan)) and _kernel.exp(-746.0) == 0.0 and _kernel.exp(709.8) == math.inf
    assert _kernel.exp(709.78) == pytest.approx(math.exp(709.78), rel=4 * U)


def test_the_friction_law_takes_the_cores_exp():
    """In the saturated zone mu = mu0 - (mu0 lambda) e^(-kappa/|s|) exactly as sq_law.h writes it, with
    sq_exp: the law's one exponential is the core's (so a host's libm cannot change the stepping)."""
    mu0, kappa, lam, kf = 0.3, 0.05, 0.2, 156.4
    for s in np.linspace(0.006, 0.05, 200):   # x = kf s / mu_sat >= 3: saturated
        mu, _ = _kernel.friction(s, kf, mu0, kappa, lam)
        assert mu == mu0 - (mu0 * lam) * _kernel.exp(-(kappa * (1.0 / s))), s


def test_pow_powi_cbrt_sinh_sinpi_are_within_their_bounds():
    """sq_pow (e^(y ln x): the logarithm's 3 u times |y ln x| and the product's rounding, about
    (4 |y ln x| + 3 |y| + 1) u), sq_powi (binary powering: each squaring doubles the relative error before it, so
    about (|n| + 2 log2 |n| + 1) u), sq_cbrt
    (1.5 u after its Newton step), sq_sinh (2 u), sq_sinpi (3 u, and exact at the quarter points)."""
    rng = np.random.default_rng(5)
    for x, y in zip(10.0 ** rng.uniform(-10, 10, 2000), rng.uniform(-3, 3, 2000)):
        exact = mpmath.power(x, y)
        assert _rel(_kernel.pow(x, y), exact) <= 4 * abs(float(y * mpmath.log(x))) + 3 * abs(y) + 1, (x, y)
    assert _kernel.pow(10.0, 0.0) == 1.0 and _kernel.pow(0.0, 2.0) == 0.0 and _kernel.pow(0.0, -1.0) == math.inf
    assert math.isnan(_kernel.pow(-2.0, 0.5)) and _kernel.pow(1.0, 7.3) == 1.0 and _kernel.pow(math.inf, -1) == 0.0
    for x, n in zip(rng.uniform(0.05, 20, 2000), rng.integers(-30, 31, 2000)):
        n = int(n)
        bound = abs(n) + 2 * math.log2(abs(n)) + 1 if n else 0
        assert _rel(_kernel.powi(x, n), mpmath.power(x, n)) <= bound, (x, n)
    for x in list(10.0 ** rng.uniform(-300, 300, 3000)) + [1.0, 8.0, 27.0, 1e-320, 5e-324, 1.7e308, sys.float_info.max]:
        for v in (x, -x):
            assert _rel(_kernel.cbrt(v), mpmath.cbrt(abs(v)) * (1 if v > 0 else -1)) <= 1.5, v
    assert _kernel.cbrt(0.0) == 0.0 and _kernel.cbrt(-math.inf) == -math.inf
    for x in list(rng.uniform(-700, 700, 2000)) + list(rng.uniform(-1.5, 1.5, 2000)) + [1e-300, -1e-8, 1.0, -1.0]:
        assert _rel(_kernel.sinh(x), mpmath.sinh(x)) <= 2.0, x
    for x in list(rng.uniform(-10, 10, 3000)) + list(rng.uniform(-0.01, 0.01, 500)):
        exact = mpmath.sinpi(x)
        assert abs(mpmath.mpf(_kernel.sinpi(x)) - exact) <= 3 * U * abs(exact) + 1e-300, x
    assert _kernel.sinpi(0.5) == 1.0 and _kernel.sinpi(-0.5) == -1.0 and _kernel.sinpi(3.0) == 0.0
    assert _kernel.sinpi(2.0 ** 60) == 0.0 and math.isnan(_kernel.sinpi(math.inf))


# the C library's functions whose last bits differ between runtimes; sqrt, fabs, floor, ceil, nearbyint,
# ldexp, frexp, fmod, fmin, fmax are exact (IEEE) and allowed
LIBM = {"exp", "exp2", "exp10", "expm1", "log", "log2", "log10", "log1p", "pow", "sin", "cos", "tan", "sincos",
        "sinh", "cosh", "tanh", "asin", "acos", "atan", "atan2", "cbrt", "hypot", "erf", "erfc", "lgamma", "tgamma"}


def _undefined(nm, path, dynamic=True):
    out = subprocess.run([nm, *(["-D"] if dynamic else []), "--undefined-only", path], check=True,
                         capture_output=True, text=True).stdout
    return {line.split()[-1].split("@")[0] for line in out.splitlines() if line.strip()}


def test_the_kernel_and_the_native_fmus_linux_binaries_import_no_libm_function(fmus, tmp_path):
    """The library's extension and every linux64 / x86_64-linux binary of the native FMUs (and the
    aarch64-linux one, when built) import none of the C library's elementary functions."""
    nm = require("nm")
    found = {_kernel.__file__: _undefined(nm, _kernel.__file__) & LIBM}
    for kind in ("fmi2", "fmi3"):
        with zipfile.ZipFile(fmus[kind]) as z:
            z.extractall(tmp_path / kind)
        for so in glob.glob(str(tmp_path / kind / "binaries" / "*" / "*.so")):
            tool = nm
            if "aarch64" in so:
                tool = require("aarch64-linux-gnu-nm")
            found[so] = _undefined(tool, so) & LIBM
    assert len(found) >= 3
    assert all(not v for v in found.values()), found


def test_the_win64_binary_imports_and_links_no_libm_function(fmus, tmp_path):
    """The win64 DLL links mingw-w64's C library statically and Microsoft's msvcrt.dll dynamically: it
    imports none of the elementary functions from msvcrt.dll (log10 and sinh were), and the core's
    sources compiled by mingw-w64 reference none, so none of libmingwex's is linked in either."""
    gcc = require("x86_64-w64-mingw32-gcc")
    objdump = require("x86_64-w64-mingw32-objdump")
    nm = require("x86_64-w64-mingw32-nm")
    with zipfile.ZipFile(fmus["fmi2"]) as z:
        z.extractall(tmp_path / "fmu")
    dll = tmp_path / "fmu" / "binaries" / "win64" / "CurveSquealWheel.dll"
    assert dll.exists()
    table = subprocess.run([objdump, "-p", str(dll)], check=True, capture_output=True, text=True).stdout
    imported = {line.split()[-1] for line in table.splitlines() if len(line.split()) == 3 and line.split()[1].isdigit()}
    assert "malloc" in imported   # the table was read
    assert not imported & LIBM, imported & LIBM
    src = tmp_path / "fmu" / "sources"
    refs = {}
    for c in sorted(src.glob("sq_*.c")):
        obj = tmp_path / (c.stem + ".o")
        subprocess.run([gcc, "-std=gnu11", "-O2", "-fno-math-errno", "-ffp-contract=off", f"-I{src}", "-c", str(c),
                        "-o", str(obj)], check=True, capture_output=True, text=True)
        refs[c.name] = _undefined(nm, str(obj), dynamic=False) & LIBM
    assert len(refs) > 10 and all(not v for v in refs.values()), refs
    assert os.path.getsize(dll) > 0
