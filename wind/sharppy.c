/* SPC / SHARPpy text sounding: %TITLE%, a title line ("BNA   140728/0000"), the column line
 * (LEVEL HGHT TEMP DWPT WDIR WSPD), %RAW%, comma-separated rows (hPa, geopotential m MSL,
 * °C, °C, deg, knots), %END%.  Missing: -9999.  Several may follow one another. */
#include "wind/internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define SPC_MISSING (-9999.0)

/* "BNA   140728/0000": station and date (yymmdd/hhmm). */
static void parse_title(const char *b, const char *e, wl_sounding *s)
{
    const char *p = b, *tb, *te;
    if (!wl_token(&p, e, &tb, &te)) return;
    wl_copy(s->station, sizeof s->station, tb, te);
    if (!wl_token(&p, e, &tb, &te) || te - tb != 11 || tb[6] != '/') return;
    long d, t;
    if (!wl_int(tb, tb + 6, &d) || !wl_int(tb + 7, te, &t)) return;
    int yy = (int)(d / 10000), mm = (int)(d / 100 % 100), dd = (int)(d % 100);
    int hh = (int)(t / 100), mi = (int)(t % 100);
    if (mm < 1 || mm > 12 || dd < 1 || dd > 31 || hh > 23 || mi > 59) return;
    s->year = yy < 70 ? 2000 + yy : 1900 + yy;
    s->month = mm;
    s->day = dd;
    s->hour = hh;
    s->minute = mi;
}

/* Starts a sounding at line l (closing the current one). */
static wl_sounding *start(const char *buf, const wl_line *l, wl_sounding *cur, wl_sounding **list,
                          size_t *n, size_t *cap)
{
    if (cur && !cur->data_end) cur->data_end = cur->end = (size_t)(l->b - buf);
    wl_sounding *s = wl_push_sounding(list, n, cap);
    if (!s) return NULL;
    s->begin = (size_t)(l->b - buf);
    s->first_line = l->no;
    return s;
}

static int spc_scan(const char *buf, size_t len, wl_sounding **list, size_t *n, wind_error *err)
{
    size_t cap = 0;
    wl_cursor c;
    wl_line l;
    wl_cursor_init(&c, buf, buf + len, 1);
    wl_sounding *cur = NULL;
    int want_title = 0, in_raw = 0;
    while (wl_next(&c, &l)) {
        const char *s = wl_skip_space(l.b, l.e);
        if (wl_starts(s, l.e, "%TITLE%")) {
            if (!(cur = start(buf, &l, cur, list, n, &cap))) goto nomem;
            want_title = 1;
            in_raw = 0;
        } else if (wl_starts(s, l.e, "%RAW%")) {
            if ((!cur || cur->data_line) && !(cur = start(buf, &l, cur, list, n, &cap))) goto nomem;
            want_title = 0;
            in_raw = 1;
            cur->data_begin = (size_t)(c.p - buf);
            cur->data_line = c.no;
        } else if (!cur) {
            continue;
        } else if (wl_starts(s, l.e, "%END%")) {
            if (in_raw) cur->data_end = cur->end = (size_t)(l.b - buf);
            in_raw = 0;
        } else if (in_raw) {
            if (!wl_blank(l.b, l.e)) cur->records++;
        } else if (want_title && !wl_blank(l.b, l.e)) {
            parse_title(l.b, l.e, cur);
            want_title = 0;
        } else if (wl_find(l.b, l.e, "HGHT") && wl_find(l.b, l.e, "WSPD")) {
            cur->columns = (size_t)(l.b - buf);
            cur->columns_line = l.no;
        }
    }
    for (size_t i = 0; i < *n; i++) {
        wl_sounding *s = &(*list)[i];
        if (!s->data_line) {
            wl_set_error(err, WIND_ESYNTAX, s->first_line, "line %zu: the sounding that starts "
                         "here has no %%RAW%% line", s->first_line);
            return WIND_ESYNTAX;
        }
        if (!s->data_end) s->data_end = s->end = len;
    }
    return WIND_OK;
nomem:
    wl_set_error(err, WIND_ENOMEM, 0, "out of memory");
    return WIND_ENOMEM;
}

enum { C_HGHT, C_TEMP, C_WDIR, C_WSPD, C_N };
static const char *const col_names[C_N] = {"HGHT", "TEMP", "WDIR", "WSPD"};

static int spc_parse(const char *buf, size_t len, const wl_sounding *s, wl_build *b,
                     wind_error *err)
{
    (void)len;
    (void)err;
    wind_profile *p = b->p;
    strcpy(p->height_unit, "m");
    strcpy(p->speed_unit, "kt");
    p->geopotential = 1;
    int idx[C_N] = {1, 2, 4, 5}; /* LEVEL HGHT TEMP DWPT WDIR WSPD unless the column line says */
    if (s->columns_line) {
        wl_cursor c;
        wl_line l;
        wl_cursor_init(&c, buf + s->columns, buf + s->data_begin, s->columns_line);
        wl_next(&c, &l);
        const char *q = l.b, *tb, *te;
        int j = 0, found[C_N] = {0, 0, 0, 0};
        while (wl_token(&q, l.e, &tb, &te)) {
            for (int k = 0; k < C_N; k++)
                if (wl_ieq(tb, te, col_names[k])) {
                    idx[k] = j;
                    found[k] = 1;
                }
            j++;
        }
        if (!found[C_HGHT] || !found[C_WDIR] || !found[C_WSPD]) {
            wl_set_error(err, WIND_ESYNTAX, l.no, "line %zu: the column line needs HGHT, WDIR and "
                         "WSPD", l.no);
            return WIND_ESYNTAX;
        }
    }
    int surface_known = isfinite(p->station_elevation);
    wl_cursor c;
    wl_line l;
    wl_cursor_init(&c, buf + s->data_begin, buf + s->data_end, s->data_line);
    enum { MAXF = 16 };
    while (wl_next(&c, &l)) {
        if (wl_blank(l.b, l.e)) continue;
        const char *fb[MAXF], *fe[MAXF], *x = l.b;
        int nf = 0;
        for (;;) {
            const char *cm = memchr(x, ',', (size_t)(l.e - x));
            const char *y = cm ? cm : l.e;
            if (nf < MAXF) {
                fb[nf] = x;
                fe[nf] = y;
            }
            nf++;
            if (!cm) break;
            x = cm + 1;
        }
        double v[C_N];
        int have[C_N], rc = WIND_OK, bad = -1;
        for (int k = 0; k < C_N; k++) {
            have[k] = 0;
            if (idx[k] >= nf || idx[k] >= MAXF) {
                if (k != C_TEMP && bad < 0) bad = k;
                continue;
            }
            if (!wl_number(fb[idx[k]], fe[idx[k]], &v[k])) {
                if (k != C_TEMP && bad < 0) bad = k;
                continue;
            }
            have[k] = v[k] != SPC_MISSING;
        }
        if (bad >= 0) {
            if (idx[bad] >= nf || idx[bad] >= MAXF) {
                char t[64];
                snprintf(t, sizeof t, "%d values", nf);
                rc = wl_drop(b, l.no, WIND_DROP_SYNTAX, "row", NAN, 0, t, t + strlen(t));
            } else {
                const char *tb = wl_skip_space(fb[idx[bad]], fe[idx[bad]]);
                rc = wl_drop(b, l.no, WIND_DROP_SYNTAX, col_names[bad], NAN, 0, tb,
                             wl_trim_end(tb, fe[idx[bad]]));
            }
        } else if (!have[C_HGHT]) {
            rc = wl_drop(b, l.no, WIND_DROP_MISSING, "HGHT", SPC_MISSING, 0, NULL, NULL);
        } else {
            if (!surface_known && have[C_TEMP]) {
                p->station_elevation = v[C_HGHT];
                p->station_elevation_source = WIND_ELEV_SURFACE;
                surface_known = 1;
            }
            if (!have[C_WDIR]) rc = wl_drop(b, l.no, WIND_DROP_MISSING, "WDIR", SPC_MISSING, 0, NULL, NULL);
            else if (!have[C_WSPD])
                rc = wl_drop(b, l.no, WIND_DROP_MISSING, "WSPD", SPC_MISSING, 0, NULL, NULL);
            else
                rc = wl_level_polar(b, l.no, v[C_HGHT], wind_geometric_height(v[C_HGHT]),
                                    v[C_WSPD] * WIND_KT, v[C_WDIR], WIND_KT, WL_QC_GOOD);
        }
        if (rc) return rc;
    }
    return WIND_OK;
}

const wl_format_ops wl_sharppy_ops = {WIND_FORMAT_SHARPPY, spc_scan, spc_parse};
