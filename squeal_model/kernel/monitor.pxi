# The modal base (CSV reader, checks, phi table), the initial states, the FFT, the peak and the radiation weights.
# Included by squeal_model/_kernel.pyx (one extension module; the files only divide the text).

# -- the modal base: the CSV reader, the checks, the phi table (sq_base.h) ---------------------

cdef object _copy(const double *p, size_t n):
    import numpy as np
    out = np.empty(n)
    cdef double[::1] o = out
    if n:
        memcpy(&o[0], p, n * sizeof(double))
    return out


cdef dict _base_dict(sq_base *b):
    import numpy as np
    cdef int n = b.n, i, npos = b.n_pos
    d = {"numbers": np.array([b.number[i] for i in range(n)], dtype=int),
         "names": [(<bytes>b.name[i]).decode("utf-8", "replace") for i in range(n)],
         "frequency_hz": _copy(b.f, n), "damping_ratio": _copy(b.zeta, n), "modal_mass": _copy(b.m, n),
         "phi": _copy(b.phi, n), "phi_table_positions": None, "phi_table": None,
         "phi_normal": _copy(b.phi_normal, n) if b.phi_normal != NULL else None, "phi_normal_table": None,
         "radiation_area": _copy(b.radiation_area, n) if b.radiation_area != NULL else None}
    if npos >= 2:
        d["phi_table_positions"] = _copy(b.pos, npos)
        d["phi_table"] = _copy(b.table, <size_t>n * npos).reshape(n, npos)
        if b.normal_table != NULL:
            d["phi_normal_table"] = _copy(b.normal_table, <size_t>n * npos).reshape(n, npos)
    return d


def _problems(char *err):
    return [ln for ln in err.decode("utf-8", "replace").split("\n") if ln]


def base_from_csv_file(str path):
    """The base of a CSV file as a dict of arrays (sq_base_csv.c); raises ValueError(problems)."""
    cdef sq_base b
    cdef char *err = <char *>calloc(16384, 1)
    enc = path.encode("utf-8", "surrogateescape")
    try:
        if sq_base_from_csv_file(&b, enc, err, 16384) != 0:
            raise ValueError(_problems(err))
        d = _base_dict(&b)
        sq_base_free(&b)
        return d
    finally:
        free(err)


def base_from_csv_text(str text, str source):
    """The base of CSV text (sq_base_csv.c); raises ValueError(problems)."""
    cdef sq_base b
    cdef char *err = <char *>calloc(16384, 1)
    data = text.encode("utf-8", "surrogateescape")
    src = source.encode("utf-8", "surrogateescape")
    try:
        if sq_base_from_csv_text(&b, data, len(data), src, err, 16384) != 0:
            raise ValueError(_problems(err))
        d = _base_dict(&b)
        sq_base_free(&b)
        return d
    finally:
        free(err)


cdef int _base_from(sq_base *b, numbers, names, f, zeta, m, phi, pos, table, char *err, size_t errlen) except -2:
    """sq_base_from_arrays (+ sq_base_set_table); 0 or -1 with the problems in err."""
    import numpy as np
    cdef int n = len(numbers), i
    nums = np.array(numbers, dtype=np.intc)
    arrs = [np.array(a, dtype=float) for a in (f, zeta, m, phi)]
    enc = [str(s).encode("utf-8", "replace")[:63] for s in names]
    cdef const char **cn = <const char **>malloc(sizeof(char *) * max(n, 1))
    cdef int[::1] nv
    cdef double[::1] fv, zv, mv, pv, posv, tabv
    cdef int rc
    try:
        for i in range(n):
            cn[i] = enc[i]
        if n == 0:
            return sq_base_from_arrays(b, 0, NULL, NULL, NULL, NULL, NULL, NULL, err, errlen)
        nv, fv, zv, mv, pv = nums, arrs[0], arrs[1], arrs[2], arrs[3]
        rc = sq_base_from_arrays(b, n, &nv[0], cn, &fv[0], &zv[0], &mv[0], &pv[0], err, errlen)
        if rc == 0 and pos is not None:
            posv = np.array(pos, dtype=float)
            tabv = np.array(table, dtype=float).ravel()
            rc = sq_base_set_table(b, posv.shape[0], &posv[0], &tabv[0], err, errlen)
            if rc != 0:
                sq_base_free(b)
        return rc
    finally:
        free(cn)


def base_problems(numbers, names, f, zeta, m, phi, pos=None, table=None):
    """Every problem of a base given as arrays (the core's checks, sq_base.h); [] when valid."""
    cdef sq_base b
    cdef char *err = <char *>calloc(16384, 1)
    try:
        if _base_from(&b, numbers, names, f, zeta, m, phi, pos, table, err, 16384) != 0:
            return _problems(err)
        sq_base_free(&b)
        return []
    finally:
        free(err)


def phi_at(const double[::1] pos, const double[:, ::1] table, double y, str name="contact_position"):
    """phi (n,) at contact position y [m] of the table (sq_base_phi_at); raises ValueError naming
    ``name``, y and the range when y is outside."""
    import numpy as np
    cdef sq_base b
    cdef int n = table.shape[0]
    cdef char msg[1024]
    out = np.zeros(n)
    cdef double[::1] o = out
    b.n = n
    b.n_pos = pos.shape[0]
    b.pos = <double *>&pos[0]
    b.table = <double *>&table[0, 0]
    b.phi = NULL
    if pos.shape[0] < 2 or table.shape[1] != pos.shape[0]:
        raise ValueError("the phi table needs at least two positions and one column per position")
    enc = name.encode()
    if not sq_base_check_position(&b, y, enc, msg, 1024):
        raise ValueError(msg.decode("utf-8", "replace"))
    sq_base_phi_at(&b, y, &o[0])
    return out


cdef sq_kalker _kalker_struct(table):
    """table: {case index: (g array, nus (3,), c22 (ng, 3)[, c11, c23 (ng, 3)])}."""
    cdef sq_kalker t
    memset(&t, 0, sizeof(t))
    cdef int cs, i, j
    for cs in range(2):
        gs, nus, c22 = table[cs][:3]
        more = table[cs][3:]
        t.ng[cs] = len(gs)
        for i in range(len(gs)):
            t.g[cs][i] = gs[i]
            for j in range(3):
                t.c22[cs][i][j] = c22[i][j]
                if more:
                    t.c11[cs][i][j] = more[0][i][j]
                    t.c23[cs][i][j] = more[1][i][j]
        for j in range(3):
            t.nu[j] = nus[j]
    return t


def creep_stiffness(table, double wheel_radius, double rail_radius, double youngs_modulus,
                    double poisson_ratio, double normal_load):
    """(f22 [N], a [m], b [m], C22 [-]) of the C core; None for bad input."""
    cdef sq_kalker t = _kalker_struct(table)
    cdef double f22, a, b, c22
    if sq_creep_stiffness(&t, wheel_radius, rail_radius, youngs_modulus, poisson_ratio, normal_load,
                          &f22, &a, &b, &c22) != 0:
        return None
    return f22, a, b, c22


def hertz_normal(double wheel_radius, double rail_radius, double youngs_modulus, double poisson_ratio,
                 double normal_load):
    """(delta0 [m], k_n [N/m]) of the C core's Hertz normal contact; None for bad input."""
    cdef double delta, k_n
    if sq_hertz_normal(wheel_radius, rail_radius, youngs_modulus, poisson_ratio, normal_load, &delta, &k_n) != 0:
        return None
    return delta, k_n


def initial_state(str kind, double epsilon, double ud0, const double[::1] phi, const double[::1] m, const double[::1] q_st,
                  sel):
    """(q0, v0) of sq_initial_state; raises ValueError with the core's message."""
    import numpy as np
    cdef int n = phi.shape[0]
    cdef sq_base b
    cdef char err[1024]
    err[0] = 0
    cdef int *numbers = <int *>malloc(sizeof(int) * n)
    cdef int *isel = <int *>malloc(sizeof(int) * (len(sel) + 1))
    ones = np.ones(n)
    cdef double[::1] f = ones
    cdef double[::1] z = np.zeros(n)
    q0, v0 = np.zeros(n), np.zeros(n)
    cdef double[::1] qv = q0, vv = v0
    cdef int rc, i
    try:
        for i in range(n):
            numbers[i] = i + 1
        for i in range(len(sel)):
            isel[i] = sel[i]
        if sq_base_from_arrays(&b, n, numbers, NULL, &f[0], &z[0], &m[0], &phi[0], err, 1024) != 0:
            raise ValueError(err.decode("utf-8", "replace"))
        rc = sq_initial_state(&b, IC_KINDS[kind], epsilon, ud0, &q_st[0], isel, len(sel), &qv[0], &vv[0],
                              err, 1024)
        sq_base_free(&b)
        if rc != 0:
            raise ValueError(err.decode("utf-8", "replace"))
    finally:
        free(numbers)
        free(isel)
    return q0, v0


def power_spectrum(const double[::1] x, mean=None, const double[::1] window=None):
    """|X_k|^2, k = 0..n/2, of the core's FFT (sq_fft.h) of x, or with ``mean`` and ``window`` of
    (x - mean) * window formed inside the transform (sq_fft_power_windowed)."""
    import numpy as np
    cdef int n = x.shape[0]
    if window is not None and window.shape[0] != n:
        raise ValueError(f"window has {window.shape[0]} samples, x {n}")
    out = np.zeros(n // 2 + 1)
    cdef double[::1] o = out
    cdef sq_fft p
    if sq_fft_init(&p, n) != 0:
        raise MemoryError
    if window is None:
        sq_fft_power(&p, &x[0], &o[0])
    else:
        sq_fft_power_windowed(&p, &x[0], float(mean or 0.0), &window[0], &o[0])
    sq_fft_free(&p)
    return out


def peak_frequency(const double[::1] power, double df, double f_min=50.0):
    return sq_peak_frequency(&power[0], power.shape[0], df, f_min)


RADIATION_BANDS_X = (SQ_RADIATION_BAND_X_LO, SQ_RADIATION_BAND_X_HI)


cdef sq_radiation_params _rp(tuple constants):
    """(rho0 [kg/m^3], c0 [m/s], M_w [kg], a [m], S [m^2], band x_lo, band x_hi) -> the C struct."""
    cdef sq_radiation_params rp
    rp.rho0, rp.c0, rp.wheel_mass, rp.radius, rp.area = constants[0], constants[1], constants[2], constants[3], \
        constants[4]
    rp.band_x_lo, rp.band_x_hi = constants[5], constants[6]
    return rp


def radiation_weights(names, const double[::1] f, const double[::1] zeta, const double[::1] m, const double[::1] phi,
                      int n, double fs, tuple constants, area=None):
    """(wz, wa) line weights of the monitor's sound power (sq_monitor.h); constants as in _rp; area: the
    base's radiation_area per mode (None: none)."""
    import numpy as np
    cdef int nm = f.shape[0]
    enc = [s.encode() for s in names]
    cdef const char **cn = <const char **>malloc(sizeof(char *) * nm)
    wz, wa = np.zeros(n // 2 + 1), np.zeros(n // 2 + 1)
    cdef double[::1] a = wz, b = wa
    cdef sq_radiation_params rp = _rp(constants)
    cdef const double[::1] ar
    cdef const double *ap = NULL
    if area is not None:
        ar = np.ascontiguousarray(area, dtype=float)
        if ar.shape[0] != nm:
            free(cn)
            raise ValueError("area needs one value per mode")
        ap = &ar[0]
    for i in range(nm):
        cn[i] = enc[i]
    rc = sq_radiation_weights(nm, cn, &f[0], &zeta[0], &m[0], &phi[0], ap, &rp, n, fs, &a[0], &b[0])
    free(cn)
    if rc != 0:
        raise ValueError("bad radiation weights input")
    return wz, wa


def mode_family(str name):
    """(kind 0 axial, 1 radial, 2 circumferential, 3 rigid; nodal diameters) of a mode name."""
    cdef int kind = 0, nd = 0
    enc = name.encode()
    sq_mode_family(enc, &kind, &nd)
    return kind, nd


def a_weighting_db(const double[::1] f, double[::1] out):
    cdef Py_ssize_t i
    with nogil:
        for i in range(f.shape[0]):
            out[i] = sq_a_weighting_db(f[i])


def radiation_efficiency(const double[::1] f, int kind, int nd, double c0, double radius, double[::1] out):
    cdef Py_ssize_t i
    with nogil:
        for i in range(f.shape[0]):
            out[i] = sq_radiation_efficiency(kind, nd, f[i], c0, radius)


def surface_share(int kind, double mass, double phi, double wheel_mass):
    return sq_radiation_surface_share(kind, mass, phi, wheel_mass)


def mode_share(int kind, int nd, double freq_hz, double mass, double phi, double area, tuple constants):
    """The monitor's g_i (sq_radiation_mode_share): from the base's radiation_area (area >= 0) or the default."""
    cdef sq_radiation_params rp = _rp(constants)
    return sq_radiation_mode_share(kind, nd, freq_hz, mass, phi, area, &rp)


def radiation_share(const int[::1] kind, const int[::1] nd, const double[::1] g, const double[::1] fr,
                    const double[::1] zeta, const double[::1] m, const double[::1] phi, tuple constants,
                    const double[::1] f, double[:, ::1] num, double[::1] y2):
    """num[k, i] = sigma_i g_i |H_i|^2 and y2[k] = |Y|^2 at the frequencies f[k] (sq_radiation_share)."""
    cdef sq_radiation_params rp = _rp(constants)
    cdef Py_ssize_t k
    cdef int nm = fr.shape[0]
    with nogil:
        for k in range(f.shape[0]):
            y2[k] = sq_radiation_share(nm, &kind[0], &nd[0], &g[0], &fr[0], &zeta[0], &m[0], &phi[0], &rp, f[k],
                                       &num[k, 0])



cdef extern from "sq_contact.h":
    int sq_kalker_c22(const sq_kalker *t, double a_over_b, double nu, double *c22)


cdef extern from "sq_contact.h":
    int sq_kalker_coefficients(const sq_kalker *t, double a_over_b, double nu, double *c)

cdef extern from "sq_creep.h":
    int sq_creep_forces(double f11, double f22, double f23, double xi, double eta, double phi, double normal_load,
                        double mu0, double kappa, double lam, double *fx, double *fy)


def kalker_coefficients(table, double a_over_b, double nu):
    """(C11, C22, C23) [-] of the core; None outside the table."""
    cdef sq_kalker t = _kalker_struct(table)
    cdef double c[3]
    if sq_kalker_coefficients(&t, a_over_b, nu, c) != 0:
        return None
    return c[0], c[1], c[2]


def creep_forces(double f11, double f22, double f23, double xi, double eta, double phi, double normal_load,
                 double mu0, double kappa, double lam):
    """(Fx, Fy) [N] of the core's combined law (sq_creep.h); None for bad input."""
    cdef double fx, fy
    if sq_creep_forces(f11, f22, f23, xi, eta, phi, normal_load, mu0, kappa, lam, &fx, &fy) != 0:
        return None
    return fx, fy


def kalker_c22(table, double a_over_b, double nu):
    """C22 [-] of the core; None outside the table."""
    cdef sq_kalker t = _kalker_struct(table)
    cdef double c22
    if sq_kalker_c22(&t, a_over_b, nu, &c22) != 0:
        return None
    return c22
