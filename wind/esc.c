/* NCAR/EOL Sounding Composite (ESC, "CLASS", .cls): per sounding, header lines "Name: value"
 * starting with "Data Type:", the column names, the units, a dashed rule, then
 * whitespace-separated records.  Alt is geometric metres MSL, Ucmp/Vcmp m/s.  Missing:
 * 9999.0 (Ucmp, Vcmp), 999.0 (spd, dir), 99999.0 (Alt).  QC codes (Qu, Qv): 1 good, 2 maybe,
 * 3 bad, 4 estimated, 9 missing, 99 unchecked.  Several soundings may be concatenated. */
#include "wind/internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define ESC_MISSING_UV 9999.0
#define ESC_MISSING_ALT 99999.0

/* The value after "Name:" on line [b, e), or NULL. */
static const char *value_of(const char *b, const char *e, const char *name)
{
    if (!wl_starts(b, e, name)) return NULL;
    return wl_skip_space(b + strlen(name), e);
}

/* Comma-separated fields of [b, e) into f (trimmed); returns the count (<= max). */
static size_t commas(const char *b, const char *e, const char **fb, const char **fe, size_t max)
{
    size_t n = 0;
    while (n < max) {
        const char *c = memchr(b, ',', (size_t)(e - b));
        const char *x = c ? c : e;
        fb[n] = wl_skip_space(b, x);
        fe[n] = wl_trim_end(fb[n], x);
        n++;
        if (!c) break;
        b = c + 1;
    }
    return n;
}

/* "2011, 05, 22, 11:00:00" into s. */
static void parse_time(const char *b, const char *e, wl_sounding *s)
{
    const char *fb[4], *fe[4];
    if (commas(b, e, fb, fe, 4) < 4) return;
    long y, m, d, h, mi = 0;
    const char *colon = memchr(fb[3], ':', (size_t)(fe[3] - fb[3]));
    if (!wl_int(fb[0], fe[0], &y) || !wl_int(fb[1], fe[1], &m) || !wl_int(fb[2], fe[2], &d) ||
        !colon || !wl_int(fb[3], colon, &h))
        return;
    const char *c2 = memchr(colon + 1, ':', (size_t)(fe[3] - colon - 1));
    wl_int(colon + 1, c2 ? c2 : fe[3], &mi);
    if (y < 1800 || m < 1 || m > 12 || d < 1 || d > 31 || h < 0 || h > 23) return;
    s->year = (int)y;
    s->month = (int)m;
    s->day = (int)d;
    s->hour = (int)h;
    s->minute = (int)mi;
}

/* "097 26.22'W, 35 10.86'N, -97.437, 35.181, 357.0" (or "lon, lat, alt") into s. */
static void parse_location(const char *b, const char *e, wl_sounding *s)
{
    const char *fb[5], *fe[5];
    size_t n = commas(b, e, fb, fe, 5);
    double v;
    if (n >= 3 && wl_number(fb[n - 1], fe[n - 1], &v)) s->elevation = v;
    if (n >= 3 && wl_number(fb[n - 3], fe[n - 3], &v)) s->longitude = v;
    if (n >= 3 && wl_number(fb[n - 2], fe[n - 2], &v)) s->latitude = v;
}

static int esc_scan(const char *buf, size_t len, wl_sounding **list, size_t *n, wind_error *err)
{
    size_t cap = 0;
    wl_cursor c;
    wl_line l;
    wl_cursor_init(&c, buf, buf + len, 1);
    wl_sounding *cur = NULL;
    int in_header = 0, nominal = 0;
    size_t prev_off[2] = {0, 0}, prev_no[2] = {0, 0}; /* the two lines before this one */
    while (wl_next(&c, &l)) {
        const char *v;
        if (wl_starts(l.b, l.e, "Data Type:")) {
            if (cur) cur->end = (size_t)(l.b - buf);
            if (!(cur = wl_push_sounding(list, n, &cap))) {
                wl_set_error(err, WIND_ENOMEM, 0, "out of memory");
                return WIND_ENOMEM;
            }
            cur->begin = (size_t)(l.b - buf);
            cur->first_line = l.no;
            cur->end = len;
            in_header = 1;
            nominal = 0;
        } else if (cur && in_header) {
            if ((v = value_of(l.b, l.e, "Release Site Type/Site ID:")))
                wl_copy(cur->station, sizeof cur->station, v, wl_trim_end(v, l.e));
            else if ((v = value_of(l.b, l.e, "Release Location (lon,lat,alt):")))
                parse_location(v, l.e, cur);
            else if ((v = value_of(l.b, l.e, "Nominal Release Time (y,m,d,h,m,s):"))) {
                parse_time(v, l.e, cur);
                nominal = cur->year > 0;
            } else if (!nominal && (v = value_of(l.b, l.e, "UTC Release Time (y,m,d,h,m,s):")))
                parse_time(v, l.e, cur);
            else if (wl_dashes(l.b, l.e)) {
                in_header = 0;
                cur->columns = prev_off[0]; /* names, units, rule */
                cur->columns_line = prev_no[0];
                cur->data_begin = (size_t)(c.p - buf);
                cur->data_line = c.no;
            }
        } else if (cur && !wl_blank(l.b, l.e)) cur->records++;
        prev_off[0] = prev_off[1];
        prev_no[0] = prev_no[1];
        prev_off[1] = (size_t)(l.b - buf);
        prev_no[1] = l.no;
    }
    for (size_t i = 0; i < *n; i++) {
        wl_sounding *s = &(*list)[i];
        if (s->data_line == 0) {
            wl_set_error(err, WIND_ESYNTAX, s->first_line, "line %zu: the ESC header that starts "
                         "here has no dashed rule before its records", s->first_line);
            return WIND_ESYNTAX;
        }
        s->data_end = s->end;
    }
    return WIND_OK;
}

enum { C_UCMP, C_VCMP, C_ALT, C_QU, C_QV, C_N };
static const char *const col_names[C_N] = {"Ucmp", "Vcmp", "Alt", "Qu", "Qv"};

static int esc_parse(const char *buf, size_t len, const wl_sounding *s, wl_build *b,
                     wind_error *err)
{
    (void)len;
    wind_profile *p = b->p;
    strcpy(p->height_unit, "m");
    strcpy(p->speed_unit, "m/s");
    int idx[C_N];
    for (int k = 0; k < C_N; k++) idx[k] = -1;
    wl_cursor c;
    wl_line l;
    wl_cursor_init(&c, buf + s->columns, buf + s->data_begin, s->columns_line);
    wl_next(&c, &l);
    const char *q = l.b, *tb, *te;
    int ncols = 0;
    while (wl_token(&q, l.e, &tb, &te)) {
        for (int k = 0; k < C_N; k++)
            if (idx[k] < 0 && wl_ieq(tb, te, col_names[k])) idx[k] = ncols;
        ncols++;
    }
    for (int k = 0; k < C_ALT + 1; k++)
        if (idx[k] < 0) {
            wl_set_error(err, WIND_ESYNTAX, l.no, "line %zu: the ESC column line has no %s column",
                         l.no, col_names[k]);
            return WIND_ESYNTAX;
        }
    int last = 0;
    for (int k = 0; k < C_N; k++)
        if (idx[k] > last) last = idx[k];

    wl_cursor_init(&c, buf + s->data_begin, buf + s->data_end, s->data_line);
    const char *fb[C_N], *fe[C_N];
    while (wl_next(&c, &l)) {
        if (wl_blank(l.b, l.e)) continue;
        int col = 0, rc = WIND_OK;
        q = l.b;
        for (int k = 0; k < C_N; k++) fb[k] = NULL;
        while (col <= last && wl_token(&q, l.e, &tb, &te)) {
            for (int k = 0; k < C_N; k++)
                if (idx[k] == col) {
                    fb[k] = tb;
                    fe[k] = te;
                }
            col++;
        }
        double v[C_N];
        int bad = -1;
        for (int k = 0; k < C_N && bad < 0; k++) {
            if (idx[k] < 0) continue;
            if (!fb[k] || !wl_number(fb[k], fe[k], &v[k])) bad = k;
        }
        if (bad >= 0) {
            if (!fb[bad]) {
                char t[64];
                snprintf(t, sizeof t, "%d values, %d columns", col, ncols);
                rc = wl_drop(b, l.no, WIND_DROP_SYNTAX, "row", NAN, 0, t, t + strlen(t));
            } else rc = wl_drop(b, l.no, WIND_DROP_SYNTAX, col_names[bad], NAN, 0, fb[bad], fe[bad]);
            if (rc) return rc;
            continue;
        }
        int qc = WL_QC_GOOD;
        const char *why = NULL;
        wind_drop_reason reason = WIND_DROP_MISSING;
        double what = NAN;
        if (v[C_ALT] == ESC_MISSING_ALT) why = "Alt", what = v[C_ALT];
        else if (v[C_UCMP] == ESC_MISSING_UV) why = "Ucmp", what = v[C_UCMP];
        else if (v[C_VCMP] == ESC_MISSING_UV) why = "Vcmp", what = v[C_VCMP];
        for (int k = C_QU; !why && k <= C_QV; k++) {
            if (idx[k] < 0) continue;
            double f = v[k];
            if (f == 3) why = col_names[k], what = f, reason = WIND_DROP_QC_BAD;
            else if (f == 9) why = col_names[k], what = f;
            else if (f == 99) qc = qc > WL_QC_UNCHECKED ? qc : WL_QC_UNCHECKED;
            else if (f != 1 && qc == WL_QC_GOOD) qc = WL_QC_QUESTIONABLE; /* 2, 4, unknown */
        }
        if (why) rc = wl_drop(b, l.no, reason, why, what, 0, NULL, NULL);
        else rc = wl_level_uv(b, l.no, v[C_ALT], v[C_ALT], v[C_UCMP], v[C_VCMP], 1.0, qc);
        if (rc) return rc;
    }
    return WIND_OK;
}

const wl_format_ops wl_esc_ops = {WIND_FORMAT_ESC, esc_scan, esc_parse};
