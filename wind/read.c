/* Reading: options, format detection, the sounding list of a file, selection by date and
 * hour (or position), and the per-sounding parse through the builder of wind/qc.c. */
#include "wind/internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void wind_read_opts_init(wind_read_opts *o)
{
    memset(o, 0, sizeof *o);
    o->format = WIND_FORMAT_AUTO;
    o->heights = WIND_HEIGHTS_MSL;
    o->station_elevation = NAN;
    o->csv_units = WIND_UNITS_SI;
    o->max_speed = WIND_MAX_SPEED;
    o->gap_threshold = WIND_GAP_THRESHOLD;
    o->hour = -1;
}

/* Sets err to "FIELD: RULE" and returns WIND_EINVAL from the enclosing function. */

int wind_read_opts_validate(const wind_read_opts *o, wind_error *err)
{
    if ((unsigned)o->format > WIND_FORMAT_IGRA) WL_REFUSE("format", "unknown format %d", (int)o->format);
    if (o->heights != WIND_HEIGHTS_MSL && o->heights != WIND_HEIGHTS_AGL)
        WL_REFUSE("heights", "must be msl or agl");
    if (o->csv_units != WIND_UNITS_SI && o->csv_units != WIND_UNITS_US)
        WL_REFUSE("csv_units", "must be SI or US");
    if (!(o->max_speed > 0) || !isfinite(o->max_speed))
        WL_REFUSE("max_speed", "must be > 0 m/s, got %g", o->max_speed);
    if (!(o->gap_threshold > 0) || !isfinite(o->gap_threshold))
        WL_REFUSE("gap_threshold", "must be > 0 m, got %g", o->gap_threshold);
    if (!isnan(o->station_elevation) &&
        !(o->station_elevation >= -500 && o->station_elevation <= 9000))
        WL_REFUSE("station_elevation", "must be within -500 .. 9000 m, got %g", o->station_elevation);
    if (o->heights == WIND_HEIGHTS_AGL && isnan(o->station_elevation))
        WL_REFUSE("station_elevation", "heights above ground need the station's elevation");
    if (o->heights == WIND_HEIGHTS_AGL && o->format != WIND_FORMAT_CSV &&
        o->format != WIND_FORMAT_AUTO)
        WL_REFUSE("heights", "%s heights are above mean sea level by the format; above ground "
               "applies to csv only", wind_format_name(o->format));
    if (o->year != 0 && (o->year < 1800 || o->year > 9999))
        WL_REFUSE("year", "must be 1800-9999 (0: any), got %d", o->year);
    if (o->month < 0 || o->month > 12) WL_REFUSE("month", "must be 1-12 (0: any), got %d", o->month);
    if (o->day < 0 || o->day > 31) WL_REFUSE("day", "must be 1-31 (0: any), got %d", o->day);
    if (o->hour < -1 || o->hour > 23) WL_REFUSE("hour", "must be 0-23 (-1: any), got %d", o->hour);
    return WIND_OK;
}

/* ---- detection ------------------------------------------------------------------------- */

static int digits(const char *p, int n)
{
    for (int i = 0; i < n; i++)
        if (p[i] < '0' || p[i] > '9') return 0;
    return 1;
}

/* "#" ID(2-12) YEAR(14-17) MONTH(19-20) DAY(22-23) HOUR(25-26): an IGRA header record. */
static int igra_header(const char *b, const char *e)
{
    return e - b >= 26 && b[0] == '#' && b[12] == ' ' && digits(b + 13, 4) && b[17] == ' ' &&
           digits(b + 18, 2) && b[20] == ' ' && digits(b + 21, 2) && b[23] == ' ' &&
           digits(b + 24, 2);
}

/* The UWyo column line: PRES and HGHT and SKNT as words. */
static int uwyo_columns(const char *b, const char *e)
{
    return wl_find(b, e, "PRES") && wl_find(b, e, "HGHT") && wl_find(b, e, "SKNT") &&
           wl_find(b, e, "DRCT");
}

wind_format wind_detect(const char *buf, size_t len)
{
    const char *e = buf + len;
    if (len >= 3 && memcmp(buf, "\xEF\xBB\xBF", 3) == 0) buf += 3;
    wl_cursor c;
    wl_line l;
    wl_cursor_init(&c, buf, e, 1);
    int first = 1;
    for (int k = 0; k < 400 && wl_next(&c, &l); k++) {
        if (wl_blank(l.b, l.e)) continue;
        if (first && igra_header(l.b, l.e)) return WIND_FORMAT_IGRA;
        first = 0;
        const char *s = wl_skip_space(l.b, l.e);
        if (wl_starts(s, l.e, "Data Type:")) return WIND_FORMAT_ESC;
        if (wl_starts(s, l.e, "%TITLE%") || wl_starts(s, l.e, "%RAW%")) return WIND_FORMAT_SHARPPY;
        if (uwyo_columns(l.b, l.e)) return WIND_FORMAT_UWYO;
    }
    return WIND_FORMAT_CSV;
}

/* ---- soundings ------------------------------------------------------------------------- */

static const wl_format_ops *ops_for(wind_format f)
{
    switch (f) {
    case WIND_FORMAT_CSV: return &wl_csv_ops;
    case WIND_FORMAT_UWYO: return &wl_uwyo_ops;
    case WIND_FORMAT_ESC: return &wl_esc_ops;
    case WIND_FORMAT_SHARPPY: return &wl_sharppy_ops;
    case WIND_FORMAT_IGRA: return &wl_igra_ops;
    default: return NULL;
    }
}

static int matches(const wl_sounding *s, const wind_read_opts *o)
{
    return (o->year == 0 || s->year == o->year) && (o->month == 0 || s->month == o->month) &&
           (o->day == 0 || s->day == o->day) && (o->hour < 0 || s->hour == o->hour);
}

/* The format's soundings passing the filters: *list holds them all, *sel[0..*nsel) the
 * indices of those that match. */
static int scan(const char *buf, size_t len, const wind_read_opts *o, const wl_format_ops **ops,
                wl_sounding **list, size_t *n, size_t **sel, size_t *nsel, wind_error *err)
{
    *list = NULL;
    *sel = NULL;
    *n = *nsel = 0;
    int rc = wind_read_opts_validate(o, err);
    if (rc) return rc;
    if (!buf) {
        wl_set_error(err, WIND_EINVAL, 0, "no text");
        return WIND_EINVAL;
    }
    wind_format f = o->format == WIND_FORMAT_AUTO ? wind_detect(buf, len) : o->format;
    if (o->heights == WIND_HEIGHTS_AGL && f != WIND_FORMAT_CSV) {
        wl_set_error(err, WIND_EINVAL, 0, "heights: %s heights are above mean sea level by the "
                     "format; above ground applies to csv only", wind_format_name(f));
        return WIND_EINVAL;
    }
    *ops = ops_for(f);
    rc = (*ops)->scan(buf, len, list, n, err);
    if (rc) {
        free(*list);
        *list = NULL;
        *n = 0;
        return rc;
    }
    *sel = malloc((*n ? *n : 1) * sizeof **sel);
    if (!*sel) {
        free(*list);
        *list = NULL;
        wl_set_error(err, WIND_ENOMEM, 0, "out of memory");
        return WIND_ENOMEM;
    }
    for (size_t i = 0; i < *n; i++)
        if (matches(&(*list)[i], o)) (*sel)[(*nsel)++] = i;
    return WIND_OK;
}

static size_t describe(const wl_sounding *s, char *buf, size_t size)
{
    int k;
    if (s->year > 0)
        k = snprintf(buf, size, "%04d-%02d-%02d %02dZ (line %zu)", s->year, s->month, s->day,
                     s->hour, s->first_line);
    else k = snprintf(buf, size, "undated (line %zu)", s->first_line);
    return k < 0 ? 0 : (size_t)k < size ? (size_t)k : size - 1;
}

static void list_some(const wl_sounding *list, const size_t *idx, size_t n, char *buf, size_t size)
{
    size_t off = 0;
    buf[0] = 0;
    for (size_t i = 0; i < n && i < 6 && off + 2 < size; i++) {
        if (i) off += (size_t)snprintf(buf + off, size - off, ", ");
        if (off < size) off += describe(&list[idx ? idx[i] : i], buf + off, size - off);
    }
    if (n > 6 && off < size) snprintf(buf + off, size - off, ", ... (%zu in all)", n);
}

int wind_list(const char *buf, size_t len, const wind_read_opts *o, wind_sounding_info **out,
              size_t *n, wind_error *err)
{
    *out = NULL;
    *n = 0;
    const wl_format_ops *ops;
    wl_sounding *list;
    size_t nl, *sel, ns;
    int rc = scan(buf, len, o, &ops, &list, &nl, &sel, &ns, err);
    if (rc) return rc;
    *out = calloc(ns ? ns : 1, sizeof **out);
    if (!*out) rc = WIND_ENOMEM;
    for (size_t i = 0; *out && i < ns; i++) {
        const wl_sounding *s = &list[sel[i]];
        wind_sounding_info *x = &(*out)[i];
        x->index = sel[i] + 1;
        WL_COPY_DATE(x, s);
        x->first_line = s->first_line;
        x->records = s->records;
        memcpy(x->station, s->station, sizeof x->station);
    }
    if (*out) *n = ns;
    free(list);
    free(sel);
    if (rc) wl_set_error(err, rc, 0, "out of memory");
    return rc;
}

void wind_list_free(wind_sounding_info **pp)
{
    if (!pp) return;
    free(*pp);
    *pp = NULL;
}

/* Parses sounding s into a new profile. */
static int parse_one(const char *buf, size_t len, const wl_format_ops *ops, const wl_sounding *s,
                     const wind_read_opts *o, wind_profile **out, wind_error *err)
{
    *out = NULL;
    wind_profile *p = NULL;
    int rc = wind_profile_new(0, &p, err);
    if (rc) return rc;
    p->format = ops->format;
    p->heights = o->heights;
    p->first_line = s->first_line;
    WL_COPY_DATE(p, s);
    p->latitude = s->latitude;
    p->longitude = s->longitude;
    memcpy(p->station, s->station, sizeof p->station);
    if (isfinite(s->elevation)) {
        p->station_elevation = s->elevation;
        p->station_elevation_source = WIND_ELEV_HEADER;
    }
    p->qc.levels_read = p->qc.levels_used = 0;
    size_t cap = s->records < WIND_MAX_LEVELS ? s->records : WIND_MAX_LEVELS;
    wl_build b;
    if (wl_build_init(&b, p, cap, o) != WIND_OK) {
        rc = WIND_ENOMEM;
        goto fail;
    }
    rc = ops->parse(buf, len, s, &b, err);
    if (rc == WIND_ETOOMANY)
        wl_set_error(err, rc, 0, "the sounding at line %zu has more than %d data records",
                     s->first_line, WIND_MAX_LEVELS);
    if (rc) {
        wl_build_release(&b);
        goto fail;
    }
    rc = wl_finish(&b, err);
    if (rc == WIND_OK || rc == WIND_ETOOFEW) {
        *out = p;
        return rc;
    }
fail:
    if (rc == WIND_ENOMEM) wl_set_error(err, rc, 0, "out of memory reading the sounding at line %zu",
                                        s->first_line);
    wind_profile_free(&p);
    return rc;
}

int wind_read(const char *buf, size_t len, const wind_read_opts *o, wind_profile **out,
              wind_error *err)
{
    *out = NULL;
    const wl_format_ops *ops;
    wl_sounding *list;
    size_t nl, *sel, ns;
    int rc = scan(buf, len, o, &ops, &list, &nl, &sel, &ns, err);
    if (rc) return rc;
    char some[240];
    if (nl == 0) {
        rc = WIND_ESYNTAX;
        wl_set_error(err, rc, 0, "no sounding found in the %s text", wind_format_name(ops->format));
    } else if (ns == 0) {
        list_some(list, NULL, nl, some, sizeof some);
        rc = WIND_ENOTFOUND;
        wl_set_error(err, rc, 0, "no sounding matches the date and hour asked; the file holds %s",
                     some);
    } else if (o->index > ns) {
        rc = WIND_ENOTFOUND;
        wl_set_error(err, rc, 0, "index: %zu soundings match, asked for number %zu", ns, o->index);
    } else if (o->index == 0 && ns > 1) {
        list_some(list, sel, ns, some, sizeof some);
        rc = WIND_EAMBIGUOUS;
        wl_set_error(err, rc, 0, "the file holds %zu soundings (%s): select one by date and hour "
                     "(or index)", ns, some);
    } else {
        rc = parse_one(buf, len, ops, &list[sel[o->index ? o->index - 1 : 0]], o, out, err);
    }
    free(list);
    free(sel);
    return rc;
}

struct wind_reader {
    const char *buf;
    size_t len;
    wind_read_opts o;
    const wl_format_ops *ops;
    wl_sounding *list;
    size_t *sel, nsel, next;
};

int wind_reader_open(const char *buf, size_t len, const wind_read_opts *o, wind_reader **out,
                     wind_error *err)
{
    *out = NULL;
    wind_reader *r = calloc(1, sizeof *r);
    if (!r) {
        wl_set_error(err, WIND_ENOMEM, 0, "out of memory");
        return WIND_ENOMEM;
    }
    size_t nl;
    int rc = scan(buf, len, o, &r->ops, &r->list, &nl, &r->sel, &r->nsel, err);
    if (rc) {
        free(r);
        return rc;
    }
    r->buf = buf;
    r->len = len;
    r->o = *o;
    *out = r;
    return WIND_OK;
}

int wind_reader_next(wind_reader *r, wind_profile **out, wind_error *err)
{
    *out = NULL;
    if (r->next >= r->nsel) return WIND_END;
    const wl_sounding *s = &r->list[r->sel[r->next++]];
    return parse_one(r->buf, r->len, r->ops, s, &r->o, out, err);
}

size_t wind_reader_count(const wind_reader *r) { return r ? r->nsel : 0; }

void wind_reader_free(wind_reader **pp)
{
    if (!pp || !*pp) return;
    free((*pp)->list);
    free((*pp)->sel);
    free(*pp);
    *pp = NULL;
}
