/* University of Wyoming TEXT:LIST, plain or the HTML page: title "72357 OUN Norman
 * Observations at 12Z 22 May 2011", a dashed rule, the column names (PRES HGHT TEMP DWPT
 * RELH MIXR DRCT SKNT THTA THTE THTV), units, a rule, then rows in fixed columns (7
 * characters; each column ends where its right-aligned name ends), blank where missing.
 * HGHT is geopotential metres MSL, SKNT knots.  The HTML page follows each table with a
 * station block (Station elevation/latitude/longitude).  A page may hold several tables. */
#include "wind/internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* [b, e) with leading "<...>" tags skipped. */
static const char *skip_tags(const char *b, const char *e)
{
    for (;;) {
        const char *s = wl_skip_space(b, e);
        if (s < e && *s == '<') {
            const char *g = memchr(s, '>', (size_t)(e - s));
            if (!g) return s;
            b = g + 1;
        } else return b;
    }
}

/* Copies [b, e) without tags into buf. */
static void strip_tags(const char *b, const char *e, char *buf, size_t size)
{
    size_t k = 0;
    int intag = 0;
    for (const char *p = b; p < e && k + 1 < size; p++) {
        if (*p == '<') intag = 1;
        else if (*p == '>') intag = 0;
        else if (!intag) buf[k++] = *p;
    }
    buf[k] = 0;
}

static int is_columns(const char *b, const char *e)
{
    return wl_find(b, e, "PRES") && wl_find(b, e, "HGHT") && wl_find(b, e, "DRCT") &&
           wl_find(b, e, "SKNT");
}

static int is_data(const char *b, const char *e)
{
    const char *s = wl_skip_space(b, e);
    return s < e && ((*s >= '0' && *s <= '9') || *s == '-' || *s == '.');
}

/* "... Observations at 12Z 22 May 2011": station and date into s. */
static void parse_title(const char *t, wl_sounding *s)
{
    const char *e = t + strlen(t);
    const char *obs = wl_find(t, e, "Observations at");
    if (!obs) return;
    wl_copy(s->station, sizeof s->station, wl_skip_space(t, obs), wl_trim_end(t, obs));
    const char *p = obs + strlen("Observations at"), *tb, *te;
    long hour = -1, day = -1, year = -1;
    int month = 0;
    if (wl_token(&p, e, &tb, &te) && te > tb && (te[-1] == 'Z' || te[-1] == 'z'))
        wl_int(tb, te - 1, &hour);
    if (wl_token(&p, e, &tb, &te)) wl_int(tb, te, &day);
    if (wl_token(&p, e, &tb, &te)) month = wl_month(tb, te);
    if (wl_token(&p, e, &tb, &te)) wl_int(tb, te, &year);
    if (hour >= 0 && hour <= 23 && day >= 1 && day <= 31 && month && year > 1800) {
        s->hour = (int)hour;
        s->minute = 0;
        s->day = (int)day;
        s->month = month;
        s->year = (int)year;
    }
}

/* "Station elevation: 357.0" and friends (tags allowed around) into s. */
static void station_line(const char *b, const char *e, wl_sounding *s)
{
    static const char *const keys[3] = {"Station elevation:", "Station latitude:",
                                        "Station longitude:"};
    for (int k = 0; k < 3; k++) {
        const char *f = wl_find(b, e, keys[k]);
        if (!f) continue;
        const char *vb = f + strlen(keys[k]), *ve = vb;
        vb = wl_skip_space(vb, e);
        ve = vb;
        while (ve < e && *ve != '<' && *ve != ' ') ve++;
        double v;
        if (!wl_number(vb, ve, &v)) continue;
        if (k == 0) s->elevation = v;
        else if (k == 1) s->latitude = v;
        else s->longitude = v;
    }
}

static int uwyo_scan(const char *buf, size_t len, wl_sounding **list, size_t *n, wind_error *err)
{
    size_t cap = 0;
    wl_cursor c;
    wl_line l;
    wl_cursor_init(&c, buf, buf + len, 1);
    char title[256] = "";
    size_t title_off = 0, title_line = 0;
    int have_title = 0;
    wl_sounding *cur = NULL;
    while (wl_next(&c, &l)) {
        if (wl_find(l.b, l.e, "Observations at")) {
            strip_tags(l.b, l.e, title, sizeof title);
            title_off = (size_t)(l.b - buf);
            title_line = l.no;
            have_title = 1;
            if (cur) cur->end = title_off;
            cur = NULL;
            continue;
        }
        if (is_columns(l.b, l.e)) {
            if (cur) cur->end = (size_t)(l.b - buf);
            if (!(cur = wl_push_sounding(list, n, &cap))) goto nomem;
            cur->begin = have_title ? title_off : (size_t)(l.b - buf);
            cur->first_line = have_title ? title_line : l.no;
            cur->columns = (size_t)(l.b - buf);
            cur->columns_line = l.no;
            if (have_title) parse_title(title, cur);
            have_title = 0;
            /* units, rule, then the rows */
            wl_cursor save = c;
            wl_line u;
            int skipped = 0;
            while (skipped < 2 && wl_next(&c, &u)) {
                const char *s = skip_tags(u.b, u.e);
                if (is_data(s, u.e) && !wl_dashes(s, u.e)) {
                    c = save; /* no units/rule lines: rows start here */
                    break;
                }
                save = c;
                skipped++;
            }
            cur->data_begin = (size_t)(c.p - buf);
            cur->data_line = c.no;
            wl_line d;
            wl_cursor before = c;
            while (wl_next(&c, &d)) {
                if (!is_data(d.b, d.e) || wl_dashes(d.b, d.e)) {
                    c = before;
                    break;
                }
                cur->records++;
                before = c;
            }
            cur->data_end = (size_t)(c.p - buf);
            cur->end = len;
            continue;
        }
        if (cur) station_line(l.b, l.e, cur);
    }
    return WIND_OK;
nomem:
    wl_set_error(err, WIND_ENOMEM, 0, "out of memory");
    return WIND_ENOMEM;
}

enum { C_HGHT, C_TEMP, C_DRCT, C_SKNT, C_N };
static const char *const col_names[C_N] = {"HGHT", "TEMP", "DRCT", "SKNT"};

static int uwyo_parse(const char *buf, size_t len, const wl_sounding *s, wl_build *b,
                      wind_error *err)
{
    wind_profile *p = b->p;
    strcpy(p->height_unit, "m");
    strcpy(p->speed_unit, "kt");
    p->geopotential = 1;
    /* column spans from the name line: column k is (end of name k-1, end of name k] */
    wl_cursor c;
    wl_line l;
    wl_cursor_init(&c, buf + s->columns, buf + len, s->columns_line);
    wl_next(&c, &l);
    const char *base = skip_tags(l.b, l.e), *q = base, *tb, *te;
    size_t prev_end = 0, span_b[C_N], span_e[C_N];
    int found[C_N] = {0, 0, 0, 0};
    while (wl_token(&q, l.e, &tb, &te)) {
        for (int k = 0; k < C_N; k++)
            if (wl_ieq(tb, te, col_names[k])) {
                span_b[k] = prev_end;
                span_e[k] = (size_t)(te - base);
                found[k] = 1;
            }
        prev_end = (size_t)(te - base);
    }
    for (int k = 0; k < C_N; k++)
        if (!found[k] && k != C_TEMP) {
            wl_set_error(err, WIND_ESYNTAX, l.no, "line %zu: the column line has no %s", l.no,
                         col_names[k]);
            return WIND_ESYNTAX;
        }
    int surface_known = isfinite(p->station_elevation);
    wl_cursor_init(&c, buf + s->data_begin, buf + s->data_end, s->data_line);
    while (wl_next(&c, &l)) {
        double v[C_N];
        int have[C_N], rc = WIND_OK;
        size_t w = (size_t)(l.e - l.b);
        int unreadable = -1;
        for (int k = 0; k < C_N; k++) {
            have[k] = 0;
            if (!found[k] || span_b[k] >= w) continue;
            const char *fb = l.b + span_b[k], *fe = l.b + (span_e[k] < w ? span_e[k] : w);
            if (wl_blank(fb, fe)) continue;
            if (!wl_number(fb, fe, &v[k])) {
                if (unreadable < 0 && k != C_TEMP) unreadable = k;
                continue;
            }
            have[k] = 1;
        }
        if (unreadable >= 0) {
            const char *fb = l.b + span_b[unreadable];
            const char *fe = l.b + (span_e[unreadable] < w ? span_e[unreadable] : w);
            fb = wl_skip_space(fb, fe);
            rc = wl_drop(b, l.no, WIND_DROP_SYNTAX, col_names[unreadable], NAN, 0, fb, fe);
        } else if (!have[C_HGHT]) {
            rc = wl_drop(b, l.no, WIND_DROP_MISSING, "HGHT", NAN, 0, NULL, NULL);
        } else {
            if (!surface_known && have[C_TEMP]) { /* the first row with a temperature */
                p->station_elevation = v[C_HGHT];
                p->station_elevation_source = WIND_ELEV_SURFACE;
                surface_known = 1;
            }
            if (!have[C_DRCT] || !have[C_SKNT])
                rc = wl_drop(b, l.no, WIND_DROP_MISSING,
                             !have[C_DRCT] && !have[C_SKNT] ? "DRCT/SKNT"
                             : !have[C_DRCT]                ? "DRCT"
                                                            : "SKNT",
                             NAN, 0, NULL, NULL);
            else
                rc = wl_level_polar(b, l.no, v[C_HGHT], wind_geometric_height(v[C_HGHT]),
                                    v[C_SKNT] * WIND_KT, v[C_DRCT], WIND_KT, WL_QC_GOOD);
        }
        if (rc) return rc;
    }
    return WIND_OK;
}

const wl_format_ops wl_uwyo_ops = {WIND_FORMAT_UWYO, uwyo_scan, uwyo_parse};
