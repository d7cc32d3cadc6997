# The core's elementary functions (core/common/sq_detmath.h), for the tests against mpmath: the core
# calls these, never the C library's exp, log, pow, sin, cos or sinh, so that its numbers have the
# same bits with every C runtime. Dimensionless in, dimensionless out.


def cos_sin_2pi(long long k, long long n):
    """(cos, sin) of 2 pi k / n [-] as the core's FFT and Hann window take them (sq_cos_sin_2pi)."""
    if n < 1:
        raise ValueError(f"n = {n}; allowed: n >= 1")
    cdef double c = 0.0, s = 0.0
    sq_cos_sin_2pi(k, n, &c, &s)
    return c, s


def log(double x):
    """ln x [-] as the core takes it (sq_log: the same bits on every platform)."""
    return sq_log(x)


def log2(double x):
    """log2 x [-] as the core takes it (sq_log2, exact at powers of two)."""
    return sq_log2(x)


def log10(double x):
    """log10 x [-] as the core takes it (sq_log10)."""
    return sq_log10(x)


def exp(double x):
    """e^x [-] as the core takes it (sq_exp: the friction law's exponential)."""
    return sq_exp(x)


def pow(double x, double y):
    """x^y [-] for x >= 0 as the core takes it (sq_pow = e^(y ln x))."""
    return sq_pow(x, y)


def powi(double x, int n):
    """x^n [-], n an integer, as the core takes it (sq_powi, binary powering)."""
    return sq_powi(x, n)


def cbrt(double x):
    """The real cube root of x [-] as the core takes it (sq_cbrt: the Hertz contact's semi-axes)."""
    return sq_cbrt(x)


def sinh(double x):
    """sinh x [-] as the core takes it (sq_sinh)."""
    return sq_sinh(x)


def sinpi(double x):
    """sin(pi x) [-] as the core takes it (sq_sinpi: the block mean's response)."""
    return sq_sinpi(x)
