/* The QC report of a sounding file: what `flexascent wind FILE` prints and POST /winds/qc
 * returns (docs/wind.md "Command line"), one code path for both.  Options come as name/value
 * text pairs (the CLI's --long-options without the dashes, the daemon's query arguments), are
 * parsed here with one rule each, and the document is written with libfawind's reader, QC,
 * coverage check, extension and statistics. */
#include "internal.h"

#include "wind/wind.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

typedef struct {
    wind_read_opts o;
    int csv_units_set, list;
    wind_units units;
    double azimuth;         /* NaN: none */
    double launch, max_alt; /* NaN: not asked */
    int above;              /* wind_above_policy, -1 none */
} report_opts;

#if defined(__GNUC__)
__attribute__((format(printf, 4, 5)))
#endif
static int fail(api_wind_report *r, int status, const char *option, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(r->message, sizeof r->message, fmt, ap);
    va_end(ap);
    snprintf(r->option, sizeof r->option, "%s", option ? option : "");
    r->status = status;
    if (status == API_WIND_BAD_OPTION) { /* every bad option kept (up to API_WIND_BAD_MAX) */
        if (r->n_bad < API_WIND_BAD_MAX) {
            api_wind_bad *b = &r->bad[r->n_bad];
            snprintf(b->option, sizeof b->option, "%s", r->option);
            snprintf(b->message, sizeof b->message, "%s", r->message);
        }
        r->n_bad++;
    }
    return status;
}

/* A length: metres, or with a unit suffix "ft"/"m". */
static int parse_length(const char *s, double *out)
{
    char *end;
    double v = strtod(s, &end);
    if (end == s || !isfinite(v)) return 0;
    if (!strcmp(end, "ft")) v *= WIND_FT;
    else if (*end && strcmp(end, "m")) return 0;
    *out = v;
    return 1;
}

static int parse_number(const char *s, double *out)
{
    char *end;
    double v = strtod(s, &end);
    if (end == s || *end || !isfinite(v)) return 0;
    *out = v;
    return 1;
}

static int parse_int(const char *s, long lo, long hi, long *out)
{
    char *end;
    long v = strtol(s, &end, 10);
    if (end == s || *end || v < lo || v > hi) return 0;
    *out = v;
    return 1;
}

/* One option into x; API_WIND_BAD_OPTION naming it on a bad value or an unknown name. */
static int set_option(report_opts *x, const char *a, const char *v, api_wind_report *r)
{
    double d;
    long k;
    wind_error err;
    wind_read_opts *o = &x->o;
    if (!strcmp(a, "list")) {
        if (!strcmp(v, "true") || !strcmp(v, "1")) x->list = 1;
        else if (!strcmp(v, "false") || !strcmp(v, "0")) x->list = 0;
        else return fail(r, API_WIND_BAD_OPTION, a, "must be true or false, got '%s'", v);
    } else if (!strcmp(a, "format")) {
        if (wind_format_parse(v, &o->format, &err))
            return fail(r, API_WIND_BAD_OPTION, a, "%s", err.message);
    } else if (!strcmp(a, "azimuth")) {
        if (!parse_number(v, &x->azimuth))
            return fail(r, API_WIND_BAD_OPTION, a, "not a number of degrees: '%s'", v);
    } else if (!strcmp(a, "units") || !strcmp(a, "csv_units")) {
        wind_units u;
        if (!strcasecmp(v, "SI")) u = WIND_UNITS_SI;
        else if (!strcasecmp(v, "US")) u = WIND_UNITS_US;
        else return fail(r, API_WIND_BAD_OPTION, a, "units must be SI or US, got '%s'", v);
        if (a[0] == 'u') x->units = u;
        else {
            o->csv_units = u;
            x->csv_units_set = 1;
        }
    } else if (!strcmp(a, "station_elevation")) {
        if (!parse_length(v, &o->station_elevation))
            return fail(r, API_WIND_BAD_OPTION, a, "not a length (m, or with ft): '%s'", v);
    } else if (!strcmp(a, "heights")) {
        if (!strcmp(v, "msl")) o->heights = WIND_HEIGHTS_MSL;
        else if (!strcmp(v, "agl")) o->heights = WIND_HEIGHTS_AGL;
        else return fail(r, API_WIND_BAD_OPTION, a, "must be msl or agl, got '%s'", v);
    } else if (!strcmp(a, "columns")) {
        o->csv_header = v;
    } else if (!strcmp(a, "date")) {
        int y, m, dd;
        char tail;
        if (sscanf(v, "%4d-%2d-%2d%c", &y, &m, &dd, &tail) != 3)
            return fail(r, API_WIND_BAD_OPTION, a, "must be YYYY-MM-DD, got '%s'", v);
        o->year = y;
        o->month = m;
        o->day = dd;
    } else if (!strcmp(a, "hour")) {
        if (!parse_int(v, 0, 23, &k)) return fail(r, API_WIND_BAD_OPTION, a, "must be 0-23, got '%s'", v);
        o->hour = (int)k;
    } else if (!strcmp(a, "month")) {
        if (!parse_int(v, 1, 12, &k)) return fail(r, API_WIND_BAD_OPTION, a, "must be 1-12, got '%s'", v);
        o->month = (int)k;
    } else if (!strcmp(a, "index")) {
        if (!parse_int(v, 1, WIND_MAX_LEVELS, &k))
            return fail(r, API_WIND_BAD_OPTION, a, "must be 1-%d, got '%s'", WIND_MAX_LEVELS, v);
        o->index = (size_t)k;
    } else if (!strcmp(a, "gap")) {
        if (!parse_length(v, &d)) return fail(r, API_WIND_BAD_OPTION, a, "not a length: '%s'", v);
        o->gap_threshold = d;
    } else if (!strcmp(a, "launch_altitude")) {
        if (!parse_length(v, &x->launch))
            return fail(r, API_WIND_BAD_OPTION, a, "not a length: '%s'", v);
    } else if (!strcmp(a, "max_altitude")) {
        if (!parse_length(v, &x->max_alt))
            return fail(r, API_WIND_BAD_OPTION, a, "not a length: '%s'", v);
    } else if (!strcmp(a, "above")) {
        if (!strcmp(v, "hold")) x->above = WIND_ABOVE_HOLD;
        else if (!strcmp(v, "refuse")) x->above = WIND_ABOVE_REFUSE;
        else if (!strcmp(v, "nasa")) x->above = WIND_ABOVE_EXTEND;
        else return fail(r, API_WIND_BAD_OPTION, a, "must be hold, refuse or nasa, got '%s'", v);
    } else {
        return fail(r, API_WIND_BAD_OPTION, a, "unknown option");
    }
    return API_WIND_USABLE;
}

/* ---- the document ------------------------------------------------------------------------ */

/* JSON number (10 significant digits: the files carry at most 6), or null when not finite. */
static void num(api_sb *b, double v)
{
    if (isfinite(v)) api_sb_printf(b, "%.10g", v);
    else api_sb_puts(b, "null");
}

/* "YYYY-MM-DDTHH:MMZ" (unknown hour or minute as 00), or null without a date. */
static void time_of(api_sb *b, int y, int mo, int d, int h, int mi)
{
    if (y > 0) api_sb_printf(b, "\"%04d-%02d-%02dT%02d:%02dZ\"", y, mo, d, h < 0 ? 0 : h, mi < 0 ? 0 : mi);
    else api_sb_puts(b, "null");
}

static void array(api_sb *b, const char *name, const double *x, size_t n)
{
    api_sb_printf(b, ",\n  \"%s\": [", name);
    for (size_t i = 0; i < n; i++) {
        if (i) api_sb_putc(b, ',');
        num(b, x[i]);
    }
    api_sb_putc(b, ']');
}

static void peak(api_sb *b, const char *name, wind_peak p, double fv, double fa, int first)
{
    api_sb_printf(b, "%s\"%s\": {\"value\": ", first ? "" : ", ", name);
    num(b, p.value * fv);
    api_sb_puts(b, ", \"altitude\": ");
    num(b, p.alt * fa);
    api_sb_putc(b, '}');
}

static const char *elev_source(wind_elev_source s)
{
    static const char *const n[] = {"none", "option", "header", "surface"};
    return (unsigned)s < 4 ? n[s] : "none";
}

static void write_list(api_sb *b, const char *buf, size_t len, const wind_read_opts *o,
                       const wind_sounding_info *list, size_t n)
{
    api_sb_printf(b, "{\"format\": \"%s\", \"soundings\": [",
                  wind_format_name(o->format ? o->format : wind_detect(buf, len)));
    for (size_t i = 0; i < n; i++) {
        const wind_sounding_info *s = &list[i];
        api_sb_printf(b, "%s\n  {\"index\": %zu, \"line\": %zu, \"records\": %zu, \"station\": ",
                      i ? "," : "", s->index, s->first_line, s->records);
        api_sb_str(b, s->station);
        api_sb_puts(b, ", \"time\": ");
        time_of(b, s->year, s->month, s->day, s->hour, s->minute);
        api_sb_putc(b, '}');
    }
    api_sb_puts(b, "\n]}\n");
}

static void write_profile(api_sb *b, const wind_profile *p, const report_opts *x,
                          const wind_coverage *cov, int usable)
{
    double fa = x->units == WIND_UNITS_US ? 1.0 / WIND_FT : 1.0, fv = fa;
    const wind_qc *q = &p->qc;
    size_t n = p->n;
    api_sb_printf(b, "{\n  \"format\": \"%s\",\n  \"usable\": %s", wind_format_name(p->format),
                  usable ? "true" : "false");
    api_sb_puts(b, ",\n  \"station\": ");
    api_sb_str(b, p->station);
    api_sb_puts(b, ",\n  \"time\": ");
    time_of(b, p->year, p->month, p->day, p->hour, p->minute);
    api_sb_puts(b, ",\n  \"latitude\": ");
    num(b, p->latitude);
    api_sb_puts(b, ", \"longitude\": ");
    num(b, p->longitude);
    api_sb_printf(b, ",\n  \"first_line\": %zu", p->first_line);
    api_sb_printf(b, ",\n  \"units\": {\"altitude\": \"%s\", \"speed\": \"%s\", \"direction\": \"deg\"}",
                  x->units == WIND_UNITS_US ? "ft" : "m", x->units == WIND_UNITS_US ? "ft/s" : "m/s");
    api_sb_puts(b, ",\n  \"file_units\": {\"height\": ");
    api_sb_str(b, p->height_unit);
    api_sb_puts(b, ", \"speed\": ");
    api_sb_str(b, p->speed_unit);
    api_sb_printf(b, ", \"geopotential\": %s, \"heights\": \"%s\"}", p->geopotential ? "true" : "false",
                  p->heights == WIND_HEIGHTS_AGL ? "agl" : "msl");
    api_sb_puts(b, ",\n  \"azimuth\": ");
    num(b, p->in_plane_only ? NAN : x->azimuth);
    api_sb_printf(b, ",\n  \"in_plane_only\": %s", p->in_plane_only ? "true" : "false");
    api_sb_printf(b, ",\n  \"levels_read\": %zu,\n  \"levels_used\": %zu", q->levels_read, q->levels_used);
    api_sb_puts(b, ",\n  \"dropped\": [");
    for (size_t i = 0; i < q->n_dropped; i++) {
        char m[320];
        wind_drop_message(p, &q->dropped[i], m, sizeof m);
        api_sb_printf(b, "%s\n    {\"line\": %zu, \"code\": \"%s\", \"reason\": ", i ? "," : "",
                      q->dropped[i].line, wind_drop_code(q->dropped[i].reason));
        api_sb_str(b, m);
        api_sb_putc(b, '}');
    }
    api_sb_puts(b, q->n_dropped ? "\n  ]" : "]");
    api_sb_printf(b, ",\n  \"dropped_total\": %zu, \"dropped_truncated\": %s", q->dropped_total,
                  q->dropped_total > q->n_dropped ? "true" : "false");
    api_sb_puts(b, ",\n  \"dropped_by_reason\": {");
    for (int r = 0, k = 0; r < WIND_DROP_COUNT; r++)
        if (q->dropped_by_reason[r])
            api_sb_printf(b, "%s\"%s\": %zu", k++ ? ", " : "", wind_drop_code((wind_drop_reason)r),
                          q->dropped_by_reason[r]);
    api_sb_putc(b, '}');
    api_sb_puts(b, ",\n  \"gap_threshold\": ");
    num(b, q->gap_threshold * fa);
    api_sb_puts(b, ",\n  \"gaps\": [");
    for (size_t i = 0; i < q->n_gaps; i++) {
        const wind_gap *g = &q->gaps[i];
        api_sb_printf(b, "%s\n    {\"bottom\": ", i ? "," : "");
        num(b, g->bottom * fa);
        api_sb_puts(b, ", \"top\": ");
        num(b, g->top * fa);
        api_sb_puts(b, ", \"size\": ");
        num(b, (g->top - g->bottom) * fa);
        api_sb_printf(b, ", \"line_bottom\": %zu, \"line_top\": %zu}", g->line_bottom, g->line_top);
    }
    api_sb_puts(b, q->n_gaps ? "\n  ]" : "]");
    api_sb_puts(b, ",\n  \"notes\": [");
    for (size_t i = 0; i < q->n_notes; i++) {
        api_sb_printf(b, "%s\n    {\"line\": %zu, \"text\": ", i ? "," : "", q->notes[i].line);
        api_sb_str(b, q->notes[i].text);
        api_sb_putc(b, '}');
    }
    api_sb_puts(b, q->n_notes ? "\n  ]" : "]");
    api_sb_printf(b, ",\n  \"questionable\": %zu, \"unchecked\": %zu", q->n_questionable, q->n_unchecked);
    api_sb_puts(b, ",\n  \"bottom\": ");
    num(b, n ? p->alt[0] * fa : NAN);
    api_sb_puts(b, ", \"top\": ");
    num(b, n ? p->alt[n - 1] * fa : NAN);
    api_sb_puts(b, ",\n  \"station_elevation\": ");
    num(b, p->station_elevation * fa);
    api_sb_printf(b, ", \"station_elevation_source\": \"%s\"", elev_source(p->station_elevation_source));
    if (p->extended_with[0]) {
        api_sb_puts(b, ",\n  \"extended_with\": ");
        api_sb_str(b, p->extended_with);
        api_sb_puts(b, ", \"extended_from\": ");
        num(b, p->extended_from * fa);
    }
    if (cov) {
        api_sb_puts(b, ",\n  \"coverage\": {\"launch_altitude\": ");
        num(b, cov->launch_altitude * fa);
        api_sb_puts(b, ", \"max_altitude\": ");
        num(b, cov->max_altitude * fa);
        api_sb_puts(b, ", \"held_below\": ");
        num(b, cov->held_below * fa);
        api_sb_puts(b, ", \"above_top\": ");
        num(b, cov->above_top * fa);
        api_sb_printf(b, ", \"above\": \"%s\", \"refused\": %s, \"message\": ", wind_above_name(cov->above),
                      cov->refused ? "true" : "false");
        api_sb_str(b, cov->message);
        api_sb_putc(b, '}');
    }
    double az = isnan(x->azimuth) ? 0 : x->azimuth;
    int have_plane = p->in_plane_only || !isnan(x->azimuth);
    wind_stats st;
    if (n >= 2 && wind_profile_stats(p, az, &st, NULL) == WIND_OK) {
        api_sb_puts(b, ",\n  \"stats\": {");
        peak(b, "peak_speed", st.speed, fv, fa, 1);
        if (have_plane) {
            peak(b, "peak_headwind", st.headwind, fv, fa, 0);
            peak(b, "peak_tailwind", st.tailwind, fv, fa, 0);
            peak(b, "peak_crosswind", st.crosswind, fv, fa, 0);
        }
        peak(b, "shear_1km", st.shear_1km, fv, fa, 0);
        peak(b, "shear_100m", st.shear_100m, fv, fa, 0);
        if (have_plane) {
            peak(b, "headwind_shear_1km", st.head_shear_1km, fv, fa, 0);
            peak(b, "headwind_shear_100m", st.head_shear_100m, fv, fa, 0);
        }
        api_sb_putc(b, '}');
    }
    double *buf = malloc((n ? n : 1) * 3 * sizeof *buf);
    if (!buf) {
        b->oom = 1;
        return;
    }
    double *a = buf, *h = buf + n, *c = buf + 2 * n;
    wind_profile_components(p, az, x->units, a, h, c);
    array(b, "altitude", a, n);
    for (size_t i = 0; i < n; i++) h[i] = p->u[i] * fv;
    array(b, "u", h, n);
    for (size_t i = 0; i < n; i++) h[i] = p->v[i] * fv;
    array(b, "v", h, n);
    for (size_t i = 0; i < n; i++) h[i] = p->speed[i] * fv;
    array(b, "speed", h, n);
    array(b, "direction", p->direction, n);
    if (have_plane) {
        wind_profile_components(p, az, x->units, NULL, h, c);
        array(b, "headwind", h, n);
        array(b, "crosswind", c, n);
    } else {
        api_sb_puts(b, ",\n  \"headwind\": null,\n  \"crosswind\": null");
    }
    free(buf);
    api_sb_puts(b, "\n}\n");
}

static void note(api_wind_report *r, const char *text)
{
    size_t k = strlen(r->notes);
    snprintf(r->notes + k, sizeof r->notes - k, "%s%s", k ? "\n" : "", text);
}

/* The document into r->json: the read, the coverage check and the extension. */
static int make(const char *buf, size_t len, const report_opts *x, api_wind_report *r)
{
    wind_error err = {0};
    api_sb b;
    api_sb_init(&b);
    if (x->list) {
        wind_sounding_info *list = NULL;
        size_t n = 0;
        int rc = wind_list(buf, len, &x->o, &list, &n, &err);
        if (rc == WIND_ENOMEM) return fail(r, API_WIND_NO_MEMORY, NULL, "%s", err.message);
        if (rc) return fail(r, API_WIND_BAD_FILE, NULL, "%s", err.message);
        write_list(&b, buf, len, &x->o, list, n);
        wind_list_free(&list);
        r->json = api_sb_take(&b);
        return r->json ? API_WIND_USABLE : fail(r, API_WIND_NO_MEMORY, NULL, "out of memory");
    }
    wind_profile *p = NULL;
    int rc = wind_read(buf, len, &x->o, &p, &err);
    if (rc == WIND_ENOMEM) return fail(r, API_WIND_NO_MEMORY, NULL, "%s", err.message);
    if (rc != WIND_OK && rc != WIND_ETOOFEW) {
        if (err.line && !strstr(err.message, "line"))
            return fail(r, API_WIND_BAD_FILE, NULL, "line %zu: %s", err.line, err.message);
        return fail(r, API_WIND_BAD_FILE, NULL, "%s", err.message);
    }
    int status = API_WIND_USABLE;
    if (rc == WIND_ETOOFEW) {
        status = API_WIND_UNUSABLE;
        snprintf(r->message, sizeof r->message, "%s", err.message);
    }
    wind_coverage cov, *covp = NULL;
    if (rc == WIND_OK && !isnan(x->max_alt)) {
        wind_coverage_opts co = {isnan(x->launch) ? p->alt[0] : x->launch, x->max_alt,
                                 x->above < 0 ? WIND_ABOVE_HOLD : (wind_above_policy)x->above,
                                 x->above == WIND_ABOVE_EXTEND ? "nasa" : NULL};
        if (isnan(x->launch) && isfinite(p->station_elevation)) co.launch_altitude = p->station_elevation;
        int c = wind_coverage_check(p, &co, &cov, &err);
        if (c == WIND_EINVAL) {
            wind_profile_free(&p);
            return fail(r, API_WIND_BAD_OPTION, "max_altitude", "%s", err.message);
        }
        covp = &cov;
        if (c == WIND_EREFUSED) {
            status = API_WIND_UNUSABLE;
            snprintf(r->message, sizeof r->message, "refused: %s", cov.message);
        } else if (co.above == WIND_ABOVE_EXTEND && cov.above_top > 0) {
            wind_nasa_params np;
            wind_nasa_init(&np);
            np.top = fmax(np.top, x->max_alt);
            wind_profile *ext = NULL, *full = NULL;
            if (wind_nasa_profile(&np, &ext, &err) || wind_profile_extend(p, ext, "nasa", &full, &err)) {
                wind_profile_free(&ext);
                wind_profile_free(&p);
                return fail(r, API_WIND_BAD_OPTION, "above", "%s", err.message);
            }
            wind_profile_free(&ext);
            wind_profile_free(&p);
            p = full;
        }
    }
    if (isnan(x->azimuth) && !p->in_plane_only)
        note(r, "no azimuth: headwind and crosswind are not computed");
    write_profile(&b, p, x, covp, status == API_WIND_USABLE);
    wind_profile_free(&p);
    r->json = api_sb_take(&b);
    if (!r->json) return fail(r, API_WIND_NO_MEMORY, NULL, "out of memory");
    r->status = status;
    return status;
}

int api_wind_report_make(const char *buf, size_t len, const char *const *names,
                         const char *const *values, size_t n, api_wind_report *r)
{
    if (!r) return API_WIND_BAD_OPTION;
    memset(r, 0, sizeof *r);
    report_opts x = {.units = WIND_UNITS_SI, .azimuth = NAN, .launch = NAN, .max_alt = NAN,
                     .above = -1};
    wind_read_opts_init(&x.o);
    /* every option is read, each bad one kept (the caller names them all) */
    for (size_t i = 0; i < n; i++)
        set_option(&x, names[i], values[i] ? values[i] : "", r);
    if (!x.csv_units_set) x.o.csv_units = x.units;
    if (x.above >= 0 && isnan(x.max_alt))
        fail(r, API_WIND_BAD_OPTION, "above", "needs max_altitude (the flight's highest)");
    if (r->n_bad) { /* the first in option and message */
        snprintf(r->option, sizeof r->option, "%s", r->bad[0].option);
        snprintf(r->message, sizeof r->message, "%s", r->bad[0].message);
        return r->status = API_WIND_BAD_OPTION;
    }
    wind_error err = {0};
    if (wind_read_opts_validate(&x.o, &err)) {
        /* the library names its field first ("station_elevation: ..."): the option's name,
         * but for the fields set through another option */
        static const char *const alias[][2] = {{"year", "date"}, {"day", "date"},
                                              {"gap_threshold", "gap"}};
        char field[32] = "";
        const char *colon = strchr(err.message, ':');
        if (colon && (size_t)(colon - err.message) < sizeof field)
            memcpy(field, err.message, (size_t)(colon - err.message));
        for (size_t i = 0; i < sizeof alias / sizeof alias[0]; i++)
            if (!strcmp(field, alias[i][0])) snprintf(field, sizeof field, "%s", alias[i][1]);
        return fail(r, API_WIND_BAD_OPTION, field, "%s", err.message);
    }
    if (!buf) return fail(r, API_WIND_BAD_FILE, NULL, "no file");
    return make(buf, len, &x, r);
}

void api_wind_report_free(api_wind_report *r)
{
    if (!r) return;
    free(r->json);
    r->json = NULL;
}
