/* Variable descriptors: defaults, range checks and the messages they give (see sq_var.h). */
#include "sq_var.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void sq_vars_set_defaults(const sq_var_info *info, int n, void *vars)
{
    char *base = (char *)vars;
    for (int i = 0; i < n; ++i) {
        char *p = base + info[i].offset;
        if (info[i].type == SQ_REAL) *(double *)p = info[i].start;
        else if (info[i].type == SQ_BOOLEAN) *(int *)p = info[i].start != 0.0;
        else { strncpy(p, info[i].start_string, SQ_STRING_CAPACITY - 1); p[SQ_STRING_CAPACITY - 1] = 0; }
    }
}

/* Shortest decimal that reads back as x, in Python's repr layout: fixed notation with at
 * least one decimal for 1e-4 <= |x| < 1e16, else d.ddde+XX. */
void sq_format_double(double x, char *buf, size_t len)
{
    if (isnan(x)) { snprintf(buf, len, "nan"); return; }
    if (isinf(x)) { snprintf(buf, len, x > 0 ? "inf" : "-inf"); return; }
    if (x == 0.0) { snprintf(buf, len, signbit(x) ? "-0.0" : "0.0"); return; }
    char tmp[40];
    int prec;
    for (prec = 1; prec <= 17; ++prec) {
        snprintf(tmp, sizeof tmp, "%.*e", prec - 1, x);
        if (strtod(tmp, NULL) == x) break;
    }
    /* tmp = [-]d[.ddd]e(+|-)XX */
    char digits[24];
    int nd = 0, neg = tmp[0] == '-';
    const char *s = tmp + neg;
    for (; *s && *s != 'e'; ++s) if (*s >= '0' && *s <= '9') digits[nd++] = *s;
    while (nd > 1 && digits[nd - 1] == '0') --nd;
    digits[nd] = 0;
    int ex = atoi(s + 1);
    char out[64];
    int k = 0;
    if (neg) out[k++] = '-';
    if (ex >= -5 + 1 && ex < 16) {   /* fixed */
        if (ex < 0) {
            out[k++] = '0'; out[k++] = '.';
            for (int i = 0; i < -ex - 1; ++i) out[k++] = '0';
            for (int i = 0; i < nd; ++i) out[k++] = digits[i];
        } else {
            for (int i = 0; i <= ex; ++i) out[k++] = i < nd ? digits[i] : '0';
            out[k++] = '.';
            if (nd > ex + 1) for (int i = ex + 1; i < nd; ++i) out[k++] = digits[i];
            else out[k++] = '0';
        }
        out[k] = 0;
    } else {
        out[k++] = digits[0];
        if (nd > 1) { out[k++] = '.'; for (int i = 1; i < nd; ++i) out[k++] = digits[i]; }
        k += snprintf(out + k, sizeof out - (size_t)k, "e%c%02d", ex < 0 ? '-' : '+', ex < 0 ? -ex : ex);
    }
    snprintf(buf, len, "%s", out);
}

static void fmt_g(double x, char *buf, size_t len)
{
    /* like Python's format(x, "g") for range ends */
    if (isinf(x)) { snprintf(buf, len, x > 0 ? "inf" : "-inf"); return; }
    snprintf(buf, len, "%g", x);
}

int sq_var_check(const sq_var_info *info, double value, const char *prefix, char *msg, size_t msglen)
{
    int bad = !isfinite(value);
    if (!bad && info->has_min) bad = info->lo_open ? value <= info->min : value < info->min;
    if (!bad && info->has_max) bad = info->hi_open ? value >= info->max : value > info->max;
    if (!bad) return 1;
    if (msg && msglen) {
        char v[40], lo[40], hi[40], u[48] = "";
        sq_format_double(value, v, sizeof v);
        if (info->has_min) fmt_g(info->min, lo, sizeof lo); else snprintf(lo, sizeof lo, "-inf");
        if (info->has_max) fmt_g(info->max, hi, sizeof hi); else snprintf(hi, sizeof hi, "inf");
        if (info->unit && info->unit[0]) snprintf(u, sizeof u, " %s", info->unit);
        snprintf(msg, msglen, "%s%s = %s%s is outside the allowed range %c%s, %s%c%s", prefix ? prefix : "",
                 info->name, v, u, (info->lo_open || !info->has_min) ? '(' : '[', lo, hi,
                 (info->hi_open || !info->has_max) ? ')' : ']', u);
    }
    return 0;
}

int sq_var_check_choice(const sq_var_info *info, const char *s, char *msg, size_t msglen)
{
    const char *c = info->choices;
    if (!c || !c[0]) return 1;
    size_t n = strlen(s);
    while (*c) {
        const char *bar = strchr(c, '|');
        size_t len = bar ? (size_t)(bar - c) : strlen(c);
        if (len == n && strncmp(c, s, n) == 0) return 1;
        c += len + (bar ? 1 : 0);
    }
    if (msg && msglen) {
        char allowed[512];
        size_t k = 0;
        for (const char *p = info->choices; *p && k + 3 < sizeof allowed; ++p) {
            if (*p == '|') { allowed[k++] = ','; allowed[k++] = ' '; }
            else allowed[k++] = *p;
        }
        allowed[k] = 0;
        snprintf(msg, msglen, "%s = '%.200s' is not one of %s", info->name, s, allowed);
    }
    return 0;
}
