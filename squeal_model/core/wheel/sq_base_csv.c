/* The modal-base CSV reader, the one implementation (the library's ModalBase.from_csv calls it
 * through the kernel; the FMU's modal_base_file reads with it). Format and checks in sq_base.h:
 *
 *     mode,name,frequency_hz,damping_ratio,modal_mass_kg,phi[,phi_normal][,radiation_area_m2][,phi@Y_1,...,phi@Y_k]
 *
 * one row per mode; phi@Y columns (k >= 2, Y in m, strictly increasing from left to right)
 * give phi at lateral contact position Y; phi_normal is the shape along the contact normal at y = 0. Problems name the file, the row (data rows counted
 * from the header, "row N") or the file line ("line L") and the column. The file's own checks (size,
 * NUL bytes, UTF-8) are sq_base_file.c's.
 */
#include "sq_base.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sq_var.h"

#define add sq_base_problem_
#define MAX_FIELDS (SQ_MAX_POSITIONS + 64)
#define EXPECTED "mode,name,frequency_hz,damping_ratio,modal_mass_kg,phi"

static const char *COLUMNS[6] = {"mode", "name", "frequency_hz", "damping_ratio", "modal_mass_kg", "phi"};
const char *const SQ_BASE_GEO_KEYS[SQ_BASE_N_GEO] = {"wheel_radius_m", "wheel_mass_kg", "hub_radius_m"};
const char *const SQ_BASE_GEO_PARAMS[SQ_BASE_N_GEO] = {"wheel_radius", "wheel_mass", "hub_radius"};

static char *strip(char *s)
{
    while (*s && isspace((unsigned char)*s)) ++s;
    char *e = s + strlen(s);
    while (e > s && isspace((unsigned char)e[-1])) *--e = 0;
    return s;
}

/* Split a CSV line into at most maxf fields (double quotes allowed, "" inside quotes). */
static int split(char *line, char **fields, int maxf)
{
    int nf = 0;
    char *p = line;
    for (;;) {
        char *out = p, *start = p;
        if (nf < maxf) fields[nf] = start;
        int quoted = 0;
        while (*p && (quoted || *p != ',')) {
            if (*p == '"') {
                if (quoted && p[1] == '"') { *out++ = '"'; p += 2; continue; }
                quoted = !quoted; ++p; continue;
            }
            *out++ = *p++;
        }
        int end = *p == 0;
        *out = 0;
        ++nf;
        if (end) break;
        ++p;
    }
    return nf;
}

static int parse_number(const char *cell, double *out)
{
    if (!*cell) return -1;
    for (const char *c = cell; *c; ++c) if (*c == 'x' || *c == 'X') return -1;
    char *end;
    errno = 0;
    double v = strtod(cell, &end);
    if (*end) return -1;
    *out = v;
    return 0;
}

/* The optional per-mode columns, by name, with their allowed ranges. */
static const struct { const char *name; double lo, hi; const char *range; } OPTIONAL_COLS[] = {
    {"phi_normal", -1e3, 1e3, "[-1e3, 1e3]"}, {"radiation_area_m2", 0.0, 1e6, "[0, 1e6] m^2"}};
#define N_OPT 2

typedef struct { int number; char name[SQ_NAME_LEN]; double f, z, m, phi, opt[N_OPT]; int order; } row_t;

static int cmp_rows(const void *a, const void *b)
{
    const row_t *x = a, *y = b;
    if (x->f < y->f) return -1;
    if (x->f > y->f) return 1;
    if (isnan(x->f) != isnan(y->f)) return isnan(x->f) ? 1 : -1;
    return x->order - y->order;
}

/* A header cell "<prefix>Y" (prefix "phi@", or "phi_normal@" for the normal component's table at
 * the phi@Y positions): 1 and *y when Y is a finite number, 0 when the cell is not of that form, -1
 * when it is but Y is not a finite number. */
static int table_header(const char *h, const char *prefix, double *y)
{
    size_t n = strlen(prefix);
    if (strncmp(h, prefix, n) != 0) return 0;
    double v;
    if (parse_number(h + n, &v) || !isfinite(v)) return -1;
    *y = v;
    return 1;
}

typedef struct { int n; int col[SQ_MAX_POSITIONS]; double pos[SQ_MAX_POSITIONS]; } normal_cols;

typedef char col_name[48];

static void parse_header(char **fields, int nh, int *col, int *tcol, double *tpos, col_name *tname, int *ntab,
                         int *ocol, normal_cols *nt, const char *source, int line, char *err, size_t errlen, int *count)
{
    char missing[256] = "", extra[512] = "";
    char v[40], u[40];
    *ntab = 0;
    for (int i = 0; i < nh && i < MAX_FIELDS; ++i) {
        char *h = strip(fields[i]);
        int known = 0;
        for (int c = 0; c < 6; ++c)
            if (strcmp(h, COLUMNS[c]) == 0) { if (col[c] < 0) col[c] = i; known = 1; }
        for (int o = 0; o < N_OPT; ++o)
            if (strcmp(h, OPTIONAL_COLS[o].name) == 0) { if (ocol[o] < 0) ocol[o] = i; known = 1; }
        double yn = 0.0;
        int tn = known ? 0 : table_header(h, "phi_normal@", &yn);
        if (tn < 0) {
            add(err, errlen, count, "%s line %d, column %d '%.60s': '%.60s' is not a lateral contact position in m "
                "(expected phi_normal@Y with Y a finite number)", source, line, i + 1, h, h + 11);
            known = 1;
        } else if (tn > 0) {
            known = 1;
            if (nt->n < SQ_MAX_POSITIONS) { nt->col[nt->n] = i; nt->pos[nt->n++] = yn; }
        }
        double y = 0.0;
        int t = known ? 0 : table_header(h, "phi@", &y);
        if (t < 0) {
            add(err, errlen, count, "%s line %d, column %d '%.60s': '%.60s' is not a lateral contact position in m "
                "(expected phi@Y with Y a finite number, e.g. phi@-0.02)", source, line, i + 1, h, h + 4);
            known = 1;
        } else if (t > 0) {
            known = 1;
            if (*ntab >= SQ_MAX_POSITIONS) {
                add(err, errlen, count, "%s line %d: more than %d phi@Y columns; at most %d allowed", source, line,
                    SQ_MAX_POSITIONS, SQ_MAX_POSITIONS);
                break;
            }
            if (*ntab && !(y > tpos[*ntab - 1])) {
                sq_format_double(y, v, sizeof v);
                sq_format_double(tpos[*ntab - 1], u, sizeof u);
                add(err, errlen, count, "%s line %d, column %d '%.60s': position %s m is not greater than the previous "
                    "column's %s m; the phi@Y columns must be in strictly increasing Y", source, line, i + 1, h, v, u);
            }
            tcol[*ntab] = i;
            snprintf(tname[*ntab], sizeof tname[0], "%s", h);
            tpos[(*ntab)++] = y;
        }
        if (!known && strlen(extra) + strlen(h) + 3 < sizeof extra)
            snprintf(extra + strlen(extra), sizeof extra - strlen(extra), "%s%s", extra[0] ? ", " : "", h);
    }
    for (int c = 0; c < 6; ++c)
        if (col[c] < 0)
            snprintf(missing + strlen(missing), sizeof missing - strlen(missing), "%s%s", missing[0] ? ", " : "",
                     COLUMNS[c]);
    if (missing[0]) add(err, errlen, count, "%s: missing column(s) %s; expected " EXPECTED, source, missing);
    if (extra[0])
        add(err, errlen, count, "%s: unknown column(s) %s; expected " EXPECTED " and optional phi_normal, radiation_area_m2, phi@Y and phi_normal@Y columns", source,
            extra);
    if (*ntab == 1)
        add(err, errlen, count, "%s line %d: one phi@Y column (%s); a phi table needs at least two positions", source,
            line, strip(fields[tcol[0]]));
    if (nt->n) {   /* the normal table: at the phi@Y positions, in their order, beside a phi_normal column */
        int same = nt->n == *ntab;
        for (int j = 0; same && j < nt->n; ++j) same = nt->pos[j] == tpos[j];
        if (!same)
            add(err, errlen, count, "%s line %d: the %d phi_normal@Y columns are not at the %d phi@Y positions, in "
                "their order; the normal table needs the phi table's positions", source, line, nt->n, *ntab);
        if (ocol[0] < 0)
            add(err, errlen, count, "%s line %d: phi_normal@Y columns without a phi_normal column", source, line);
    }
}

/* A '# key: value' comment line (without the '#'): a geometry key's number into geo (the first of each). */
static void geometry_line(const char *line, double *geo, const char *source, int fileline, char *err, size_t errlen,
                          int *count)
{
    for (int g = 0; g < SQ_BASE_N_GEO; ++g) {
        size_t n = strlen(SQ_BASE_GEO_KEYS[g]);
        if (strncmp(line, SQ_BASE_GEO_KEYS[g], n) != 0) continue;
        const char *p = line + n;
        while (*p == ' ' || *p == '\t') ++p;
        if (*p != ':' || !isnan(geo[g])) return;
        char cell[128];
        snprintf(cell, sizeof cell, "%s", p + 1);
        char *c = strip(cell);
        double v;
        if (parse_number(c, &v) || !isfinite(v)) {
            add(err, errlen, count, "%s line %d: # %s: '%.60s' is not a number", source, fileline, SQ_BASE_GEO_KEYS[g],
                c);
            return;
        }
        geo[g] = v;
        return;
    }
}

int sq_base_from_csv_text(sq_base *b, const char *text, size_t len, const char *source, char *err, size_t errlen)
{
    int count = 0;
    memset(b, 0, sizeof *b);
    char *buf = malloc(len + 1);
    row_t *rows = malloc(sizeof(row_t) * (SQ_MAX_MODES + 1));
    char **fields = malloc(sizeof(char *) * MAX_FIELDS);
    int *tcol = malloc(sizeof(int) * SQ_MAX_POSITIONS);
    col_name *tname = malloc(sizeof(col_name) * SQ_MAX_POSITIONS);
    double *tpos = malloc(sizeof(double) * SQ_MAX_POSITIONS), *tab = NULL;
    if (!buf || !rows || !fields || !tcol || !tpos || !tname) {
        free(buf); free(rows); free(fields); free(tcol); free(tpos); free(tname);
        add(err, errlen, &count, "%s: out of memory", source);
        return -1;
    }
    memcpy(buf, text, len);
    buf[len] = 0;
    char *p = buf;
    if ((unsigned char)p[0] == 0xEF && (unsigned char)p[1] == 0xBB && (unsigned char)p[2] == 0xBF) p += 3;
    int col[6] = {-1, -1, -1, -1, -1, -1}, nh = 0, have_header = 0, nrows = 0, lineno = 1, too_many = 0;
    int fileline = 0, ntab = 0, ocol[N_OPT] = {-1, -1};
    normal_cols *nt = calloc(1, sizeof(normal_cols));
    double *ntb = NULL;   /* the normal table's values, rows in file order */
    if (!nt) {
        free(buf); free(rows); free(fields); free(tcol); free(tpos); free(tname);
        add(err, errlen, &count, "%s: out of memory", source);
        return -1;
    }
    double geo[SQ_BASE_N_GEO];
    for (int g = 0; g < SQ_BASE_N_GEO; ++g) geo[g] = NAN;
    char unstable[4096] = "";   /* the '# unstable_modes:' line's text */
    int have_unstable = 0, have_angle = 0;
    double angle = 0.0;        /* the '# contact_angle_rad:' line's */
    while (p && *p) {
        char *nl = strpbrk(p, "\r\n");
        char *next = NULL;
        if (nl) { next = nl + 1; if (*nl == '\r' && *next == '\n') ++next; *nl = 0; }
        char *line = strip(p);
        p = next;
        ++fileline;
        if (*line == '#') {
            char *c = strip(line + 1);
            if (!have_unstable && strncmp(c, "unstable_modes", 14) == 0) {   /* the first such line */
                char *v = c + 14;
                while (*v == ' ' || *v == '\t') ++v;
                if (*v == ':') {
                    snprintf(unstable, sizeof unstable, "%s", strip(v + 1));
                    have_unstable = 1;
                }
            }
            geometry_line(c, geo, source, fileline, err, errlen, &count);
            if (!have_angle && strncmp(c, "contact_angle_rad", 17) == 0) {   /* the first such line */
                char *v = c + 17;
                while (*v == ' ' || *v == '\t') ++v;
                if (*v == ':') {
                    char cell[128];
                    snprintf(cell, sizeof cell, "%s", v + 1);
                    char *cs = strip(cell);
                    if (parse_number(cs, &angle) || !(fabs(angle) < 1.5707963267948966))
                        add(err, errlen, &count, "%s line %d: # contact_angle_rad: '%.60s' is not a number in (-pi/2, "
                            "pi/2)", source, fileline, cs);
                    have_angle = 1;
                }
            }
            continue;
        }
        if (!*line) continue;
        if (!have_header) {
            have_header = 1;
            nh = split(line, fields, MAX_FIELDS);
            parse_header(fields, nh, col, tcol, tpos, tname, &ntab, ocol, nt, source, fileline, err, errlen, &count);
            if (count) break;
            if (ntab) {
                tab = malloc(sizeof(double) * (size_t)ntab * (SQ_MAX_MODES + 1));
                if (!tab) { add(err, errlen, &count, "%s: out of memory", source); break; }
            }
            if (nt->n) {
                ntb = malloc(sizeof(double) * (size_t)nt->n * (SQ_MAX_MODES + 1));
                if (!ntb) { add(err, errlen, &count, "%s: out of memory", source); break; }
            }
            continue;
        }
        ++lineno;
        if (nrows >= SQ_MAX_MODES) { too_many = 1; break; }
        int nf = split(line, fields, MAX_FIELDS);
        if (nf != nh) {
            add(err, errlen, &count, "%s row %d: %d fields, expected %d", source, lineno, nf, nh);
            continue;
        }
        row_t *r = &rows[nrows];
        r->order = nrows;
        double vals[6] = {0};
        for (int c = 0; c < 6; ++c) {
            char *cell = strip(fields[col[c]]);
            if (c == 1) { snprintf(r->name, SQ_NAME_LEN, "%s", cell); continue; }
            double v;
            if (parse_number(cell, &v) || (c == 0 && (v != floor(v) || !isfinite(v) || fabs(v) > 2e9))) {
                add(err, errlen, &count, "%s row %d: %s = '%.60s' is not %s", source, lineno, COLUMNS[c], cell,
                    c == 0 ? "an integer" : "a number");
                v = c == 0 ? 0.0 : NAN;
            }
            vals[c] = v;
        }
        for (int j = 0; j < ntab; ++j) {
            char *cell = strip(fields[tcol[j]]);
            double v = NAN;
            if (!*cell)
                add(err, errlen, &count, "%s line %d (row %d), column %d '%s': missing value; every phi@Y column "
                    "needs a value for every mode", source, fileline, lineno, tcol[j] + 1, tname[j]);
            else if (parse_number(cell, &v))
                add(err, errlen, &count, "%s line %d (row %d), column %d '%s': '%.60s' is not a number", source,
                    fileline, lineno, tcol[j] + 1, tname[j], cell);
            else if (!(isfinite(v) && fabs(v) <= 1e3))
                add(err, errlen, &count, "%s line %d (row %d), column %d '%s': %.60s is outside the allowed range "
                    "[-1e3, 1e3]", source, fileline, lineno, tcol[j] + 1, tname[j], cell);
            tab[(size_t)nrows * ntab + j] = v;
        }
        for (int j = 0; j < nt->n; ++j) {
            char *cell = strip(fields[nt->col[j]]);
            double v = NAN;
            if (parse_number(cell, &v) || !(isfinite(v) && fabs(v) <= 1e3))
                add(err, errlen, &count, "%s line %d (row %d), column %d: phi_normal@ value '%.60s' is not a number in "
                    "[-1e3, 1e3]", source, fileline, lineno, nt->col[j] + 1, cell);
            ntb[(size_t)nrows * nt->n + j] = v;
        }
        for (int o = 0; o < N_OPT; ++o) {
            r->opt[o] = 0.0;
            if (ocol[o] < 0) continue;
            char *cell = strip(fields[ocol[o]]);
            double v = NAN;
            if (parse_number(cell, &v))
                add(err, errlen, &count, "%s row %d: %s = '%.60s' is not a number", source, lineno,
                    OPTIONAL_COLS[o].name, cell);
            else if (!(isfinite(v) && v >= OPTIONAL_COLS[o].lo && v <= OPTIONAL_COLS[o].hi))
                add(err, errlen, &count, "%s row %d: %s = %.60s is outside the allowed range %s", source, lineno,
                    OPTIONAL_COLS[o].name, cell, OPTIONAL_COLS[o].range);
            r->opt[o] = v;
        }
        r->number = (int)vals[0];
        r->f = vals[2]; r->z = vals[3]; r->m = vals[4]; r->phi = vals[5];
        if (!r->name[0]) snprintf(r->name, SQ_NAME_LEN, "mode%d", r->number);
        ++nrows;
    }
    free(buf); free(fields); free(tcol); free(tname);
    if (too_many) {
        free(rows); free(tab); free(tpos); free(nt); free(ntb);
        err[0] = 0; count = 0;
        add(err, errlen, &count, "%s: more than %d modes; at most %d allowed", source, SQ_MAX_MODES, SQ_MAX_MODES);
        return -1;
    }
    if (!have_header) {
        add(err, errlen, &count, "%s: no header and no data rows; expected columns " EXPECTED, source);
    } else if (!count && !nrows) {
        add(err, errlen, &count, "%s: the file has a header but no modes", source);
    }
    if (count) { free(rows); free(tab); free(tpos); free(nt); free(ntb); return -1; }
    qsort(rows, (size_t)nrows, sizeof(row_t), cmp_rows);
    double *stab = ntab ? malloc(sizeof(double) * (size_t)ntab * (size_t)nrows) : NULL;
    double *snt = nt->n ? malloc(sizeof(double) * (size_t)nt->n * (size_t)nrows) : NULL;
    if ((ntab && !stab) || (nt->n && !snt) || sq_base_alloc(b, nrows)) {
        free(rows); free(tab); free(tpos); free(stab); free(snt); free(nt); free(ntb);
        add(err, errlen, &count, "%s: out of memory", source);
        return -1;
    }
    if ((ocol[0] >= 0 && !(b->phi_normal = malloc(sizeof(double) * (size_t)nrows)))
        || (ocol[1] >= 0 && !(b->radiation_area = malloc(sizeof(double) * (size_t)nrows)))) {
        sq_base_free(b);
        free(rows); free(tab); free(tpos); free(stab); free(snt); free(nt); free(ntb);
        add(err, errlen, &count, "%s: out of memory", source);
        return -1;
    }
    for (int i = 0; i < nrows; ++i) {
        if (b->phi_normal) b->phi_normal[i] = rows[i].opt[0];
        if (b->radiation_area) b->radiation_area[i] = rows[i].opt[1];
        b->number[i] = rows[i].number;
        memcpy(b->name[i], rows[i].name, SQ_NAME_LEN);
        b->f[i] = rows[i].f; b->zeta[i] = rows[i].z; b->m[i] = rows[i].m; b->phi[i] = rows[i].phi;
        for (int j = 0; j < ntab; ++j) stab[(size_t)i * ntab + j] = tab[(size_t)rows[i].order * ntab + j];
        for (int j = 0; j < nt->n; ++j) snt[(size_t)i * nt->n + j] = ntb[(size_t)rows[i].order * nt->n + j];
    }
    free(rows); free(tab); free(ntb); free(nt);
    memcpy(b->geo, geo, sizeof geo);
    b->contact_angle = angle;
    if (have_unstable && unstable[0]) {
        size_t n = strlen(unstable);
        b->unstable = malloc(n + 1);
        if (b->unstable) memcpy(b->unstable, unstable, n + 1);
    }
    int rc = sq_base_finish_(b, err, errlen);
    if (!rc && ntab) {
        rc = sq_base_set_table(b, ntab, tpos, stab, err, errlen);
        if (rc) sq_base_free(b);
    }
    if (!rc && snt) { b->normal_table = snt; snt = NULL; }   /* n x n_pos, beside b->table */
    free(stab); free(tpos); free(snt);
    return rc;
}
