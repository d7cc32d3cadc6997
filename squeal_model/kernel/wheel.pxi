# The bare step loop (Kernel, for the tests' reference) and the co-simulation model (Wheel) with its array views.
# Included by squeal_model/_kernel.pyx (one extension module; the files only divide the text).

cdef class Kernel:
    """The bare step loop on the caller's arrays: coef (SQ_COEF_ROWS, n), Q, V (n), sc (SC_LEN);
    the caller sets the loop scalars of its start state (tests/reference_simulate.py, the slow
    reference of a run's set-up; the library runs on ``Wheel``)."""
    cdef sq_loop L
    cdef sq_normal_loop NL
    cdef object _keep

    def __init__(self, double[:, ::1] coef, double[::1] Q, double[::1] V, double[::1] sc,
                 double Ga, double Gb, double h, str scheme, double mu0, double kappa, double lam):
        if coef.shape[0] != SQ_COEF_ROWS or coef.shape[1] != Q.shape[0] or V.shape[0] != Q.shape[0]:
            raise ValueError(f"coef must be ({SQ_COEF_ROWS}, n) and Q, V of length n")
        if sc.shape[0] != SC_LEN:
            raise ValueError(f"sc must have {SC_LEN} entries")
        import numpy as np
        pk = np.zeros(sq_pack_len(Q.shape[0]))   # the Hermite loop's blocks of coef (sq_step.h)
        cdef double[::1] pkv = pk
        self._keep = [coef, Q, V, sc, None, None, None, pk]
        self.L.n = Q.shape[0]
        self.L.coef = &coef[0, 0]
        self.L.Q = &Q[0]
        self.L.V = &V[0]
        self.L.sc = &sc[0]
        self.L.Ga, self.L.Gb, self.L.h = Ga, Gb, h
        self.L.scheme = SCHEMES[scheme]
        self.L.mu0, self.L.kappa, self.L.lam = mu0, kappa, lam
        self.L.rec_every = 0
        self.L.rec_cap = 0
        self.L.rec = NULL
        self.L.recm = NULL
        self.L.blk_len = 0
        self.L.ring_len = 0
        self.L.ring = NULL
        self.L.simd = sq_simd_choice()   # read at set-up (SQUEAL_SIMD=portable forces the portable path)
        self.L.pk = &pkv[0]
        sq_loop_pack(&self.L)

    def set_normal(self, const double[:, ::1] unit, const double[::1] phi_t, const double[::1] phi_n, double n0,
                   double delta0, double u_st, m=None, c=None, k=None):
        """The coupled normal and lateral contact (sq_normal.h): unit the scheme's block at phi = 1
        (SQ_COEF_ROWS, n), the shapes phi_t, phi_n [m], the held load n0 [N], its Hertz approach delta0 [m]
        and u_st = phi_n Q_st [m]. Steps then take the sq_normal loop."""
        import numpy as np
        cdef int n = self.L.n
        if unit.shape[0] != SQ_COEF_ROWS or unit.shape[1] != n or phi_t.shape[0] != n or phi_n.shape[0] != n:
            raise ValueError(f"unit must be ({SQ_COEF_ROWS}, n) and phi_t, phi_n (n,)")
        u = np.array(unit, dtype=float, order="C")
        pt = np.zeros(n)
        pn = np.zeros(n)
        cdef double[:, ::1] uv = u
        cdef double[::1] ptv = pt
        cdef double[::1] pnv = pn
        self.NL.pt = &ptv[0]
        self.NL.pn = &pnv[0]
        mck = [np.array(a if a is not None else np.ones(n), dtype=float) for a in (m, c, k)]
        cdef double[::1] mv = mck[0], cv = mck[1], kv = mck[2]
        if sq_normal_setup(&self.NL, n, self.L.scheme, &uv[0, 0], &mv[0] if m is not None else NULL,
                           &cv[0] if c is not None else NULL, &kv[0] if k is not None else NULL, &phi_t[0], &phi_n[0],
                           n0, delta0, u_st):
            raise ValueError(f"coupled contact: n0 = {n0!r} N and delta0 = {delta0!r} m must be > 0, the shapes and "
                             f"u_st = {u_st!r} m finite")
        self._keep.append((u, pt, pn, mck))
        self.L.normal = &self.NL

    def normal_load(self):
        """The normal load N [N] of the state now (the coupled contact's Hertz law)."""
        if self.L.normal == NULL:
            raise ValueError("no coupled contact (set_normal)")
        return sq_normal_load(self.L.normal, self.L.Q)

    def set_recording(self, long long rec_every, double[:, ::1] rec, double[:, ::1] recm=None,
                      double[:, ::1] recn=None):
        """Record (u, w, F) every ``rec_every`` steps into rec (3, cap); modal velocities into recm; with
        the coupled contact the normal load N [N] and the normal approach e [m] into recn (2, cap)."""
        if recn is not None:
            if recn.shape[0] != 2 or recn.shape[1] != rec.shape[1]:
                raise ValueError("recn must be (2, cap)")
            self.L.recn = &recn[0, 0]
            self._keep.append(recn)
        else:
            self.L.recn = NULL
        self.L.rec_every = rec_every
        self.L.rec_cap = rec.shape[1]
        self.L.rec = &rec[0, 0]
        self._keep[4] = rec
        if recm is not None:
            if recm.shape[0] != rec.shape[1] or recm.shape[1] != self.L.n:
                raise ValueError("recm must be (cap, n)")
            self.L.recm = &recm[0, 0]
            self._keep[5] = recm
        else:
            self.L.recm = NULL

    @property
    def simd(self):
        """The code path of this kernel's mode loop: "avx2" or "portable"."""
        return sq_simd_name(self.L.simd).decode()

    def move_contact(self, const double[:, ::1] unit, const double[::1] phi, double s0, double inv_v, double load,
                     double f22):
        """The contact point moved to where the mode shapes are phi (sq_loop_move_contact): the
        coefficients (the array given at construction, updated in place), Ga, Gb, w, u and F."""
        cdef double[:, ::1] coef = self._keep[0]
        if unit.shape[0] != SQ_COEF_ROWS or unit.shape[1] != self.L.n or phi.shape[0] != self.L.n:
            raise ValueError("unit must be (12, n) and phi (n,)")
        sq_loop_move_contact(&self.L, &coef[0, 0], &unit[0, 0], &phi[0], s0, inv_v, load, f22)

    @property
    def gains(self):
        """(Ga, Gb) of the loop now."""
        return self.L.Ga, self.L.Gb

    def advance(self, long long nsteps, double s0, double inv_v, double load, double f22, double fref):
        """Advance ``nsteps`` steps at constant inputs; returns the number of steps done."""
        cdef long long done
        with nogil:
            done = sq_advance(&self.L, nsteps, s0, inv_v, load, f22, fref)
        return done


# -- the co-simulation model ----------------------------------------------------------------

cdef void _log_cb(void *env, int level, const char *message) noexcept with gil:
    try:
        (<object>env).append((level, message.decode("utf-8", "replace")))
    except BaseException:
        pass


cdef class _View:
    """A float64 buffer over memory of a Wheel (its loop's arrays), keeping the Wheel alive while
    any array made from it lives (numpy.asarray(view) is writable and shares the memory)."""
    cdef object owner
    cdef double *ptr
    cdef Py_ssize_t shape[2]
    cdef Py_ssize_t strides[2]
    cdef int ndim

    def __getbuffer__(self, Py_buffer *buf, int flags):
        buf.buf = <void *>self.ptr
        buf.obj = self
        buf.len = self.shape[0] * (self.shape[1] if self.ndim == 2 else 1) * sizeof(double)
        buf.readonly = 0
        buf.itemsize = sizeof(double)
        buf.format = "d"
        buf.ndim = self.ndim
        buf.shape = self.shape
        buf.strides = self.strides
        buf.suboffsets = NULL
        buf.internal = NULL

    def __releasebuffer__(self, Py_buffer *buf):
        pass


cdef object _view(object owner, double *ptr, Py_ssize_t rows, Py_ssize_t cols=-1):
    import numpy as np
    cdef _View v = _View.__new__(_View)
    v.owner, v.ptr = owner, ptr
    if cols < 0:
        v.ndim, v.shape[0], v.strides[0] = 1, rows, sizeof(double)
    else:
        v.ndim, v.shape[0], v.shape[1] = 2, rows, cols
        v.strides[0], v.strides[1] = cols * sizeof(double), sizeof(double)
    return np.asarray(v)


cdef struct wheel_owned:
    sq_wheel_data data
    sq_kalker kalker


def variable_table():
    """(name, type, causality) of every variable of the compiled table, in value-reference order."""
    return [(SQ_WHEEL_VARS[i].name.decode(), SQ_WHEEL_VARS[i].type, SQ_WHEEL_VARS[i].causality)
            for i in range(SQ_WHEEL_N_VARS)]


cdef class Wheel:
    """One instance of the C co-simulation model (sq_wheel.h) on data passed from Python:
    the built-in base (numbers, names, f, zeta, m, phi), Kalker's table and the Table 3 cases
    [(name, kind, epsilon, 'mode,mode')]. ``messages``: (level, text) logged by the core."""
    cdef sq_wheel *w
    cdef wheel_owned *own
    cdef object _keep
    cdef object _rec
    cdef bint _pinned
    cdef public list messages
    cdef dict _vr

    def __cinit__(self):
        self.w = NULL
        self.own = NULL

    def __init__(self, numbers, names, f, zeta, m, phi, kalker_table, cases, str label="built-in base",
                 pos=None, table=None, rails=(), phi_normal=None, normal_table=None, double contact_angle=0.0):
        import numpy as np
        self.messages = []
        nums = np.array(numbers, dtype=np.intc)
        arrays = [np.array(a, dtype=float) for a in (f, zeta, m, phi)]
        enc_names = [s.encode() for s in names]
        enc_cases = [(c[0].encode(), int(c[1]), float(c[2]), c[3].encode()) for c in cases]
        cdef int n = len(nums), nc = len(enc_cases), i
        self.own = <wheel_owned *>calloc(1, sizeof(wheel_owned))
        cdef const char **cn = <const char **>malloc(sizeof(char *) * n)
        cdef sq_case *cc = <sq_case *>malloc(sizeof(sq_case) * (nc + 1))
        for i in range(n):
            cn[i] = enc_names[i]
        for i in range(nc):
            cc[i].name = enc_cases[i][0]
            cc[i].kind = enc_cases[i][1]
            cc[i].epsilon = enc_cases[i][2]
            cc[i].modes = enc_cases[i][3]
        self.own.kalker = _kalker_struct(kalker_table)
        cdef int[::1] nv = nums
        cdef double[::1] fv = arrays[0], zv = arrays[1], mv = arrays[2], pv = arrays[3]
        self.own.data.n_modes = n
        self.own.data.number = &nv[0]
        self.own.data.names = cn
        self.own.data.f = &fv[0]
        self.own.data.zeta = &zv[0]
        self.own.data.m = &mv[0]
        self.own.data.phi = &pv[0]
        self.own.data.kalker = &self.own.kalker
        self.own.data.n_cases = nc
        self.own.data.cases = cc
        self.own.data.base_label = "built-in base"
        cdef double[::1] posv, tabv
        self.own.data.n_pos = 0
        self.own.data.pos = NULL
        self.own.data.table = NULL
        tab_arrays = None
        if pos is not None:
            tab_arrays = (np.array(pos, dtype=float), np.array(table, dtype=float).ravel())
            posv, tabv = tab_arrays
            self.own.data.n_pos = posv.shape[0]
            self.own.data.pos = &posv[0]
            self.own.data.table = &tabv[0]
        # the tracks the parameter track names: [(name, lateral, vertical blocks with c, k, a, b, d)]
        # (wheel_model.carried_tracks; vertical None: none)
        cdef int nrl = len(rails), j
        cdef sq_rail_data *rl = <sq_rail_data *>calloc(nrl + 1, sizeof(sq_rail_data))
        cdef double[::1] dv, dvv
        rail_keep = []
        for j in range(nrl):
            name, blk, vblk = rails[j] if len(rails[j]) == 3 else (*rails[j], None)
            desc = np.ascontiguousarray(np.concatenate([blk.c, blk.k, blk.a, blk.b]), dtype=float)
            enc = name.encode()
            dv = desc
            rl[j].name = enc
            rl[j].nr = len(blk.c)
            rl[j].desc = &dv[0]
            rl[j].d = float(blk.d)
            vdesc = None
            if vblk is not None:
                vdesc = np.ascontiguousarray(np.concatenate([vblk.c, vblk.k, vblk.a, vblk.b]), dtype=float)
                dvv = vdesc
                rl[j].nrv = len(vblk.c)
                rl[j].descv = &dvv[0]
                rl[j].dv = float(vblk.d)
            rail_keep.append((enc, desc, vdesc))
        self.own.data.n_rails = nrl
        self.own.data.rails = rl
        # the normal shapes of the coupled contact (sq_wheel.h): phi_normal (n), its table (n x n_pos), the angle
        cdef double[::1] pnv, ntv
        normal_arrays = None
        self.own.data.phi_normal = NULL
        self.own.data.normal_table = NULL
        self.own.data.contact_angle = contact_angle
        if phi_normal is not None:
            normal_arrays = (np.array(phi_normal, dtype=float),
                             None if normal_table is None else np.array(normal_table, dtype=float).ravel())
            if normal_arrays[0].shape[0] != n or (normal_table is not None and pos is not None
                                                  and normal_arrays[1].shape[0] != n * len(pos)):
                raise ValueError("phi_normal must have n_modes entries and normal_table n_modes x n_pos")
            pnv = normal_arrays[0]
            self.own.data.phi_normal = &pnv[0]
            if normal_arrays[1] is not None and pos is not None:
                ntv = normal_arrays[1]
                self.own.data.normal_table = &ntv[0]
        self._keep = (nums, arrays, enc_names, enc_cases, tab_arrays, rail_keep, normal_arrays)
        self.w = sq_wheel_new(&self.own.data, _log_cb, <void *>self.messages)
        if self.w == NULL:
            raise MemoryError
        self._vr = {SQ_WHEEL_VARS[i].name.decode(): i for i in range(SQ_WHEEL_N_VARS)}

    def __dealloc__(self):
        if self.w != NULL:
            sq_wheel_free(self.w)
        if self.own != NULL:
            free(<void *>self.own.data.names)
            free(<void *>self.own.data.cases)
            free(<void *>self.own.data.rails)
            free(self.own)

    cdef char *_addr(self, str name) except NULL:
        i = self._vr[name]
        return <char *>sq_wheel_vars_of(self.w) + SQ_WHEEL_VARS[i].offset

    def get(self, str name):
        i = self._vr[name]
        sq_wheel_prepare_get(self.w, i)   # an output the core evaluates on demand (the monitor's spectrum)
        cdef char *p = self._addr(name)
        t = SQ_WHEEL_VARS[i].type
        if t == 0:
            return (<double *>p)[0]
        if t == 1:
            return bool((<int *>p)[0])
        return p.decode("utf-8", "replace")

    def set(self, str name, value, bint master=True):
        """Set variable ``name``; ``master``: as the FMI wrappers' sets (a modal_base_file's geometry
        then leaves it alone); False: a start value of the model (an FMU built with it has it compiled in)."""
        i = self._vr[name]
        cdef char *p = self._addr(name)
        if master:
            sq_wheel_note_set(self.w, i)
        t = SQ_WHEEL_VARS[i].type
        if t == 0:
            (<double *>p)[0] = float(value)
        elif t == 1:
            (<int *>p)[0] = 1 if value else 0
        else:
            b = str(value).encode("utf-8")
            if len(b) >= SQ_STRING_CAPACITY:
                raise ValueError(f"{name} is {len(b)} bytes long; at most {SQ_STRING_CAPACITY - 1} allowed")
            memcpy(p, <char *>b, len(b))
            p[len(b)] = 0

    def set_inputs(self, double alpha, double speed, double load):
        cdef double *p = <double *>sq_wheel_vars_of(self.w)
        p[0] = alpha
        p[1] = speed
        p[2] = load

    def _unpinned(self):
        if self._pinned:   # loop() handed out views of the run's memory, which a new set-up frees
            raise RuntimeError("this model's loop arrays are in use (loop()); set up a new Wheel instead")

    def reset(self):
        self._unpinned()
        sq_wheel_reset(self.w)

    def init(self, double start_time=0.0):
        self._unpinned()
        return sq_wheel_init(self.w, start_time)

    def step(self, double t, double h):
        """One communication step [t, t + h] (sq_wheel_step), without the GIL (messages take it);
        returns the core's status (0 ok)."""
        cdef int rc
        with nogil:
            rc = sq_wheel_step(self.w, t, h)
        return rc

    def state(self):
        cdef size_t n = sq_wheel_state_size(self.w)
        if n == 0:
            return None
        buf = bytearray(n)
        cdef unsigned char[::1] b = buf
        if sq_wheel_serialize(self.w, &b[0], n) != 0:
            return None
        return bytes(buf)

    def restore(self, const unsigned char[::1] data):
        cdef size_t n = data.shape[0]
        return sq_wheel_deserialize(self.w, &data[0] if n else NULL, n)

    @property
    def last_error(self):
        return sq_wheel_last_error(self.w).decode("utf-8", "replace")

    @property
    def time(self):
        return sq_wheel_time(self.w)

    @property
    def n_modes(self):
        return sq_wheel_n_modes(self.w)

    @property
    def static_displacement(self):
        return sq_wheel_static_displacement(self.w)

    def set_recording(self, long long every, double[:, ::1] rec, double[:, ::1] recm=None):
        """Record (u, w, F) every ``every`` internal steps into rec (3, cap) and the modal velocities
        into recm (cap, n) from now on (sq_wheel_set_recording; after init). The arrays are kept
        referenced here while the model records."""
        if rec.shape[0] != 3:
            raise ValueError("rec must be (3, cap)")
        cdef long long cap = rec.shape[1]
        cdef double *pm = NULL
        if recm is not None:
            if recm.shape[0] != cap or recm.shape[1] != sq_wheel_n_modes(self.w):
                raise ValueError("recm must be (cap, n_modes)")
            pm = &recm[0, 0] if cap else NULL
        if sq_wheel_set_recording(self.w, every, cap, &rec[0, 0] if cap else NULL, pm) != 0:
            raise ValueError(self.last_error)
        self._rec = (rec, recm)

    def set_normal_recording(self, double[:, ::1] recn):
        """With normal_contact, after set_recording: the normal load N [N] and the normal approach's change e [m]
        of each recorded step into recn (2, cap) (sq_wheel_set_normal_recording)."""
        if recn.shape[0] != 2 or self._rec is None or recn.shape[1] != self._rec[0].shape[1]:
            raise ValueError("recn must be (2, cap) of the recording set")
        if sq_wheel_set_normal_recording(self.w, &recn[0, 0] if recn.shape[1] else NULL) != 0:
            raise ValueError(self.last_error)
        self._rec = self._rec + (recn,)

    def set_modal_state(self, const double[::1] Q, const double[::1] V):
        """Replace the modal state by Q, V (absolute) between steps (sq_wheel_set_modal_state: the
        loop scalars follow, the power balance restarts)."""
        cdef int n = sq_wheel_n_modes(self.w)
        if Q.shape[0] != n or V.shape[0] != n or n == 0:
            raise ValueError(f"Q and V must have n_modes = {n} entries (after init)")
        if sq_wheel_set_modal_state(self.w, &Q[0], &V[0]) != 0:
            raise ValueError(self.last_error)

    def set_loop_state(self, const double[::1] Q, const double[::1] V, const double[::1] sc):
        """Restore a loop state (Q, V, the SC_LEN loop scalars) between steps
        (sq_wheel_set_loop_state: the force is re-evaluated at the next step's inputs)."""
        cdef int n = sq_wheel_n_modes(self.w)
        if Q.shape[0] != n or V.shape[0] != n or sc.shape[0] != SC_LEN or n == 0:
            raise ValueError(f"Q and V must have n_modes = {n} entries and sc {SC_LEN} (after init)")
        if sq_wheel_set_loop_state(self.w, &Q[0], &V[0], &sc[0]) != 0:
            raise ValueError(self.last_error)

    def set_rail(self, blocks=None, direction="lateral"):
        """The rail under the contact from the next init on (sq_wheel_set_rail; ``direction`` "vertical":
        sq_wheel_set_rail_vertical, the coupled contact's vertical blocks): ``blocks`` a
        track.blocks.RailBlocks (c [1/s], k [1/s^2], a, b, d), or None for the rigid rail."""
        import numpy as np
        cdef int nr = 0
        cdef double[::1] c, k, a, b
        cdef double d = 0.0
        if direction not in ("lateral", "vertical"):
            raise ValueError(f"direction = {direction!r}: allowed 'lateral', 'vertical'")
        vert = direction == "vertical"
        if blocks is None:
            if vert:
                rc = sq_wheel_set_rail_vertical(self.w, 0, NULL, NULL, NULL, NULL, 0.0)
            else:
                rc = sq_wheel_set_rail(self.w, 0, NULL, NULL, NULL, NULL, 0.0)
        else:
            c = np.ascontiguousarray(blocks.c, float); k = np.ascontiguousarray(blocks.k, float)
            a = np.ascontiguousarray(blocks.a, float); b = np.ascontiguousarray(blocks.b, float)
            nr = c.shape[0]
            if not (k.shape[0] == nr and a.shape[0] == nr and b.shape[0] == nr and nr > 0):
                raise ValueError("the rail's c, k, a, b must have the same length, at least 1")
            d = float(blocks.d)
            if vert:
                rc = sq_wheel_set_rail_vertical(self.w, nr, &c[0], &k[0], &a[0], &b[0], d)
            else:
                rc = sq_wheel_set_rail(self.w, nr, &c[0], &k[0], &a[0], &b[0], d)
        if rc != 0:
            raise ValueError(self.last_error)

    def rail_state(self):
        """(q, v) of the rail's blocks now (empty on a rigid rail or before init)."""
        import numpy as np
        cdef int nr = sq_wheel_rail_state(self.w, NULL, NULL)
        q = np.zeros(nr); v = np.zeros(nr)
        cdef double[::1] qv = q, vv = v
        if nr:
            sq_wheel_rail_state(self.w, &qv[0], &vv[0])
        return q, v

    def set_rail_state(self, const double[::1] q, const double[::1] v):
        """Replace the rail's block states by q, v between steps (sq_wheel_set_rail_state: the loop scalars
        follow, the power balance restarts); ValueError on the rigid rail or for a wrong length."""
        cdef int nr = sq_wheel_rail_state(self.w, NULL, NULL)
        if nr == 0:
            raise ValueError("rail state: the run is on the rigid rail (no rail states)")
        if q.shape[0] != nr or v.shape[0] != nr:
            raise ValueError(f"rail state: q and v must have the rail's {nr} blocks' entries")
        if sq_wheel_set_rail_state(self.w, &q[0], &v[0]) != 0:
            raise ValueError(self.last_error)

    def move_contact(self, double y):
        """Move the contact point to y [m] now (sq_wheel_move_contact); ValueError naming the range."""
        if sq_wheel_move_contact(self.w, y) != 0:
            raise ValueError(self.last_error)

    def loop(self):
        """The loop as a dict: writable views Q, V, q_ref (n), sc (SC_LEN), coef (SQ_COEF_ROWS, n) of
        the model's memory (they keep it alive; init and reset are refused from now on), and Ga, Gb,
        f22_ref [N], n_ref [N], v_min [m/s], simd ("avx2" or "portable") now (sq_wheel_loop)."""
        cdef sq_wheel_loop_view lv
        if sq_wheel_loop(self.w, &lv) != 0:
            raise ValueError(self.last_error)
        self._pinned = True
        return {"Q": _view(self, lv.Q, lv.n), "V": _view(self, lv.V, lv.n), "q_ref": _view(self, lv.q_ref, lv.n),
                "sc": _view(self, lv.sc, SC_LEN), "coef": _view(self, lv.coef, SQ_COEF_ROWS, lv.n),
                "Ga": lv.Ga, "Gb": lv.Gb, "f22_ref": lv.f22_ref, "n_ref": lv.n_ref, "v_min": lv.v_min,
                "simd": sq_simd_name(lv.simd).decode()}

    def balance(self):
        """(E [J], E0 [J], round-off floor [J], F_ref [N]) of the power balance now (sq_wheel_balance)."""
        cdef double e = 0.0, e0 = 0.0, floor = 0.0, f_ref = 0.0
        sq_wheel_balance(self.w, &e, &e0, &floor, &f_ref)
        return e, e0, floor, f_ref

    def scalars(self):
        import numpy as np
        cdef const double *s = sq_wheel_scalars(self.w)
        return np.array([s[i] for i in range(SC_LEN)])

    def modal_state(self):
        """(Q, V) copies [modal coordinates, modal velocities]."""
        import numpy as np
        cdef int n = sq_wheel_n_modes(self.w), i
        cdef const double *q = sq_wheel_modal_state(self.w, 0)
        cdef const double *v = sq_wheel_modal_state(self.w, 1)
        return np.array([q[i] for i in range(n)]), np.array([v[i] for i in range(n)])

    def window(self):
        """Block means of u_dot over the monitor window, oldest first [m/s]."""
        import numpy as np
        out = np.zeros(200000)
        cdef double[::1] o = out
        cdef int n = sq_wheel_window(self.w, &o[0], o.shape[0])
        return out[:n].copy()
