/* IGRA v2 station file (NOAA Integrated Global Radiosonde Archive, "IGRA v2.2 Format
 * Description: Sounding Data"): every sounding of the station's record, each a header
 * record then NUMLEV data records, all in fixed columns (1-based, inclusive):
 *   header: '#' 1, ID 2-12, YEAR 14-17, MONTH 19-20, DAY 22-23, HOUR 25-26 (99 missing),
 *           RELTIME 28-31 (HHMM, 9999 missing), NUMLEV 33-36, P_SRC 38-45, NP_SRC 47-54,
 *           LAT 56-62 (deg x 10^4), LON 64-71;
 *   data:   LVLTYP1 1, LVLTYP2 2 (1 = surface), ETIME 4-8, PRESS 10-15 (Pa), PFLAG 16,
 *           GPH 17-21 (geopotential m MSL), ZFLAG 22, TEMP 23-27, TFLAG 28, RH 29-33,
 *           DPDP 35-39, WDIR 41-45 (deg), WSPD 47-51 (0.1 m/s).
 * -9999 missing, -8888 removed by NOAA's quality assurance.  Fields are cut by column, never
 * by whitespace: "-9999" and flag letters run into their neighbours. */
#include "wind/internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define IGRA_MISSING (-9999L)
#define IGRA_REMOVED (-8888L)

/* Field at 1-based inclusive columns [c0, c1] of line [b, e), clipped to the line. */
static void field(const char *b, const char *e, int c0, int c1, const char **fb, const char **fe)
{
    size_t w = (size_t)(e - b);
    size_t x0 = (size_t)(c0 - 1), x1 = (size_t)c1;
    if (x0 > w) x0 = w;
    if (x1 > w) x1 = w;
    *fb = b + x0;
    *fe = b + x1;
}

/* Integer field: 1 read, 0 blank, -1 unreadable. */
static int int_field(const char *b, const char *e, int c0, int c1, long *v)
{
    const char *fb, *fe;
    field(b, e, c0, c1, &fb, &fe);
    if (wl_blank(fb, fe)) return 0;
    return wl_int(fb, fe, v) ? 1 : -1;
}

static int is_header(const char *b, const char *e) { return e > b && b[0] == '#'; }

static int igra_scan(const char *buf, size_t len, wl_sounding **list, size_t *n, wind_error *err)
{
    size_t cap = 0;
    wl_cursor c;
    wl_line l;
    wl_cursor_init(&c, buf, buf + len, 1);
    wl_sounding *cur = NULL;
    while (wl_next(&c, &l)) {
        if (!is_header(l.b, l.e)) {
            if (cur && !wl_blank(l.b, l.e)) cur->records++;
            else if (!cur && !wl_blank(l.b, l.e)) {
                wl_set_error(err, WIND_ESYNTAX, l.no, "line %zu: a data record before the first "
                             "IGRA header record", l.no);
                return WIND_ESYNTAX;
            }
            continue;
        }
        if (cur) cur->end = cur->data_end = (size_t)(l.b - buf);
        if (!(cur = wl_push_sounding(list, n, &cap))) {
            wl_set_error(err, WIND_ENOMEM, 0, "out of memory");
            return WIND_ENOMEM;
        }
        cur->begin = (size_t)(l.b - buf);
        cur->first_line = l.no;
        cur->data_begin = (size_t)(c.p - buf);
        cur->data_line = c.no;
        cur->end = cur->data_end = len;
        long y, mo, d, h, rt, lat, lon;
        const char *fb, *fe;
        field(l.b, l.e, 2, 12, &fb, &fe);
        wl_copy(cur->station, sizeof cur->station, fb, wl_trim_end(fb, fe));
        if (int_field(l.b, l.e, 14, 17, &y) != 1 || int_field(l.b, l.e, 19, 20, &mo) != 1 ||
            int_field(l.b, l.e, 22, 23, &d) != 1 || int_field(l.b, l.e, 25, 26, &h) != 1 ||
            y < 1800 || mo < 1 || mo > 12 || d < 1 || d > 31 || (h > 23 && h != 99)) {
            wl_set_error(err, WIND_ESYNTAX, l.no, "line %zu: not an IGRA header record (YEAR "
                         "14-17, MONTH 19-20, DAY 22-23, HOUR 25-26)", l.no);
            return WIND_ESYNTAX;
        }
        cur->year = (int)y;
        cur->month = (int)mo;
        cur->day = (int)d;
        cur->hour = h == 99 ? -1 : (int)h;
        if (int_field(l.b, l.e, 28, 31, &rt) == 1 && rt != 9999 && rt >= 0 && rt % 100 < 60 &&
            rt / 100 < 24) {
            cur->minute = (int)(rt % 100);
            if (h == 99) cur->hour = (int)(rt / 100);
        }
        if (int_field(l.b, l.e, 56, 62, &lat) == 1 && lat != -99999) cur->latitude = lat / 1e4;
        if (int_field(l.b, l.e, 64, 71, &lon) == 1 && lon != -999999) cur->longitude = lon / 1e4;
        cur->columns = cur->begin; /* the header record, for NUMLEV */
        cur->columns_line = l.no;
    }
    return WIND_OK;
}

static int igra_parse(const char *buf, size_t len, const wl_sounding *s, wl_build *b,
                      wind_error *err)
{
    (void)len;
    (void)err;
    wind_profile *p = b->p;
    strcpy(p->height_unit, "m");
    strcpy(p->speed_unit, "m/s");
    p->geopotential = 1;
    long numlev;
    wl_cursor c;
    wl_line l;
    wl_cursor_init(&c, buf + s->columns, buf + s->data_begin, s->columns_line);
    wl_next(&c, &l);
    if (int_field(l.b, l.e, 33, 36, &numlev) == 1 && (size_t)numlev != s->records) {
        int rc = wl_note(p, l.no, "the header says NUMLEV %ld; %zu data records follow it",
                         numlev, s->records);
        if (rc) return rc;
    }
    static const struct {
        const char *name;
        int c0, c1;
    } cols[3] = {{"GPH", 17, 21}, {"WDIR", 41, 45}, {"WSPD", 47, 51}};
    wl_cursor_init(&c, buf + s->data_begin, buf + s->data_end, s->data_line);
    while (wl_next(&c, &l)) {
        if (wl_blank(l.b, l.e)) continue;
        long v[3], lt2 = 0;
        int rc = WIND_OK, k;
        for (k = 0; k < 3; k++) {
            int r = int_field(l.b, l.e, cols[k].c0, cols[k].c1, &v[k]);
            if (r == 1 && v[k] != IGRA_MISSING && v[k] != IGRA_REMOVED) continue;
            if (r == 0 || (r == 1 && v[k] == IGRA_MISSING))
                rc = wl_drop(b, l.no, WIND_DROP_MISSING, cols[k].name, r == 0 ? NAN : -9999.0, 0,
                             NULL, NULL);
            else if (r == 1)
                rc = wl_drop(b, l.no, WIND_DROP_QC_BAD, cols[k].name, -8888.0, 0, NULL, NULL);
            else {
                const char *fb, *fe;
                field(l.b, l.e, cols[k].c0, cols[k].c1, &fb, &fe);
                fb = wl_skip_space(fb, fe);
                rc = wl_drop(b, l.no, WIND_DROP_SYNTAX, cols[k].name, NAN, 0, fb, fe);
            }
            break;
        }
        if (k < 3) {
            if (rc) return rc;
            /* a surface record tells the station elevation even without a wind */
            if (k > 0 && int_field(l.b, l.e, 2, 2, &lt2) == 1 && lt2 == 1 &&
                p->station_elevation_source == WIND_ELEV_NONE) {
                p->station_elevation = (double)v[0];
                p->station_elevation_source = WIND_ELEV_SURFACE;
            }
            continue;
        }
        if (int_field(l.b, l.e, 2, 2, &lt2) == 1 && lt2 == 1 &&
            p->station_elevation_source == WIND_ELEV_NONE) {
            p->station_elevation = (double)v[0];
            p->station_elevation_source = WIND_ELEV_SURFACE;
        }
        const char *zf, *ze;
        field(l.b, l.e, 22, 22, &zf, &ze);
        int qc = (zf == ze || *zf == ' ') ? WL_QC_UNCHECKED : WL_QC_GOOD;
        double gph = (double)v[0];
        rc = wl_level_polar(b, l.no, gph, wind_geometric_height(gph), (double)v[2] / 10.0,
                            (double)v[1], 1.0, qc);
        if (rc) return rc;
    }
    return WIND_OK;
}

const wl_format_ops wl_igra_ops = {WIND_FORMAT_IGRA, igra_scan, igra_parse};
