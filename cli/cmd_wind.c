/* `flexascent wind FILE`: reads a sounding with libfawind and prints, as JSON, its QC report
 * and the profile as it would be flown (docs/wind.md "Command line").
 * Exit codes: 0 a usable profile, 1 read but unusable (fewer than 2 levels, or refused by
 * --above refuse), 2 bad usage or an unreadable file. */
#include "cli/cli.h"
#include "wind/wind.h"

#include <cjson/cJSON.h>

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { EXIT_OK = 0, EXIT_UNUSABLE = 1, EXIT_USAGE = 2 };

static const char wind_usage[] =
    "usage: flexascent wind FILE|- [options]\n"
    "  reads a sounding (UWyo TEXT:LIST plain or HTML, NCAR/EOL ESC, SPC/SHARPpy, IGRA v2,\n"
    "  csv) and prints its quality-control report and the profile as flown, as JSON\n"
    "options:\n"
    "  --format auto|csv|uwyo|esc|sharppy|igra   (default auto)\n"
    "  --azimuth DEG          flight azimuth: adds headwind and crosswind\n"
    "  --units SI|US          output units (m, m/s | ft, ft/s); default SI\n"
    "  --station-elevation M  station elevation, m MSL (or with a unit: 1170ft)\n"
    "  --heights msl|agl      csv heights above sea level (default) or above the station\n"
    "  --csv-units SI|US      units of csv columns that do not state theirs (default --units)\n"
    "  --columns HEADER       header for a csv without one, e.g. altitude_m,speed_mps,direction_deg\n"
    "  --date YYYY-MM-DD --hour HH   the sounding of a file holding several (IGRA, ESC, ...)\n"
    "  --month M              with --list: only that month\n"
    "  --index N              the N-th sounding (of those matching)\n"
    "  --list                 list the soundings of the file instead\n"
    "  --gap M                report gaps longer than M metres (default 1000)\n"
    "  --launch-altitude M --max-altitude M   check the profile's bottom and top (m MSL)\n"
    "  --above hold|refuse|nasa   above the top: hold it, refuse, or extend with the NASA\n"
    "                         synthetic profile (with --max-altitude)\n";

#if defined(__GNUC__)
__attribute__((format(printf, 1, 2)))
#endif
static int usage(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fputs("flexascent wind: ", stderr);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputs("\ntry 'flexascent wind --help'\n", stderr);
    return EXIT_USAGE;
}

/* JSON number, or null when not finite. */
static void num(FILE *f, double v)
{
    if (isfinite(v)) fprintf(f, "%.10g", v);
    else fputs("null", f);
}

static void str(FILE *f, const char *s)
{
    fputc('"', f);
    for (; *s; s++) {
        unsigned char c = (unsigned char)*s;
        if (c == '"' || c == '\\') fprintf(f, "\\%c", c);
        else if (c < 0x20) fprintf(f, "\\u%04x", c);
        else fputc(c, f);
    }
    fputc('"', f);
}

/* "YYYY-MM-DDTHH:MMZ" (unknown hour or minute as 00), or null without a date. */
static void time_of(FILE *f, int y, int mo, int d, int h, int mi)
{
    if (y > 0) fprintf(f, "\"%04d-%02d-%02dT%02d:%02dZ\"", y, mo, d, h < 0 ? 0 : h, mi < 0 ? 0 : mi);
    else fputs("null", f);
}

static void array(FILE *f, const char *name, const double *x, size_t n)
{
    fprintf(f, ",\n  \"%s\": [", name);
    for (size_t i = 0; i < n; i++) {
        if (i) fputc(',', f);
        num(f, x[i]);
    }
    fputc(']', f);
}

static void peak(FILE *f, const char *name, wind_peak p, double fv, double fa, int first)
{
    fprintf(f, "%s\"%s\": {\"value\": ", first ? "" : ", ", name);
    num(f, p.value * fv);
    fputs(", \"altitude\": ", f);
    num(f, p.alt * fa);
    fputc('}', f);
}

static const char *elev_source(wind_elev_source s)
{
    static const char *const n[] = {"none", "option", "header", "surface"};
    return (unsigned)s < 4 ? n[s] : "none";
}

/* A length argument: metres, or with a unit suffix "ft"/"m". */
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

static int print_list(FILE *f, const char *buf, size_t len, const wind_read_opts *o)
{
    wind_sounding_info *list = NULL;
    size_t n = 0;
    wind_error err = {0};
    int rc = wind_list(buf, len, o, &list, &n, &err);
    if (rc) {
        fprintf(stderr, "flexascent wind: %s\n", err.message);
        return EXIT_USAGE;
    }
    fprintf(f, "{\"format\": \"%s\", \"soundings\": [",
            wind_format_name(o->format ? o->format : wind_detect(buf, len)));
    for (size_t i = 0; i < n; i++) {
        const wind_sounding_info *s = &list[i];
        fprintf(f, "%s\n  {\"index\": %zu, \"line\": %zu, \"records\": %zu, \"station\": ",
                i ? "," : "", s->index, s->first_line, s->records);
        str(f, s->station);
        fputs(", \"time\": ", f);
        time_of(f, s->year, s->month, s->day, s->hour, s->minute);
        fputc('}', f);
    }
    fputs("\n]}\n", f);
    wind_list_free(&list);
    return EXIT_OK;
}

typedef struct {
    wind_units units;
    double azimuth;             /* NaN: none */
    double launch, max_alt;     /* NaN: not asked */
    int above;                  /* wind_above_policy, -1 none */
} out_opts;

static void print_profile(FILE *f, const wind_profile *p, const out_opts *x,
                          const wind_coverage *cov, int status)
{
    double fa = x->units == WIND_UNITS_US ? 1.0 / WIND_FT : 1.0, fv = fa;
    const wind_qc *q = &p->qc;
    size_t n = p->n;
    fprintf(f, "{\n  \"format\": \"%s\",\n  \"usable\": %s", wind_format_name(p->format),
            status == WIND_OK ? "true" : "false");
    fputs(",\n  \"station\": ", f);
    str(f, p->station);
    fputs(",\n  \"time\": ", f);
    time_of(f, p->year, p->month, p->day, p->hour, p->minute);
    fputs(",\n  \"latitude\": ", f);
    num(f, p->latitude);
    fputs(", \"longitude\": ", f);
    num(f, p->longitude);
    fprintf(f, ",\n  \"first_line\": %zu", p->first_line);
    fprintf(f, ",\n  \"units\": {\"altitude\": \"%s\", \"speed\": \"%s\", \"direction\": \"deg\"}",
            x->units == WIND_UNITS_US ? "ft" : "m", x->units == WIND_UNITS_US ? "ft/s" : "m/s");
    fprintf(f, ",\n  \"file_units\": {\"height\": \"%s\", \"speed\": \"%s\", \"geopotential\": %s, "
            "\"heights\": \"%s\"}", p->height_unit, p->speed_unit, p->geopotential ? "true" : "false",
            p->heights == WIND_HEIGHTS_AGL ? "agl" : "msl");
    fputs(",\n  \"azimuth\": ", f);
    num(f, p->in_plane_only ? NAN : x->azimuth);
    fprintf(f, ",\n  \"in_plane_only\": %s", p->in_plane_only ? "true" : "false");
    fprintf(f, ",\n  \"levels_read\": %zu,\n  \"levels_used\": %zu", q->levels_read, q->levels_used);
    fputs(",\n  \"dropped\": [", f);
    for (size_t i = 0; i < q->n_dropped; i++) {
        char m[256];
        wind_drop_message(p, &q->dropped[i], m, sizeof m);
        fprintf(f, "%s\n    {\"line\": %zu, \"code\": \"%s\", \"reason\": ", i ? "," : "",
                q->dropped[i].line, wind_drop_code(q->dropped[i].reason));
        str(f, m);
        fputc('}', f);
    }
    fputs(q->n_dropped ? "\n  ]" : "]", f);
    fputs(",\n  \"dropped_by_reason\": {", f);
    for (int r = 0, k = 0; r < WIND_DROP_COUNT; r++)
        if (q->dropped_by_reason[r])
            fprintf(f, "%s\"%s\": %zu", k++ ? ", " : "", wind_drop_code((wind_drop_reason)r),
                    q->dropped_by_reason[r]);
    fputc('}', f);
    fputs(",\n  \"gap_threshold\": ", f);
    num(f, q->gap_threshold * fa);
    fputs(",\n  \"gaps\": [", f);
    for (size_t i = 0; i < q->n_gaps; i++) {
        const wind_gap *g = &q->gaps[i];
        fprintf(f, "%s\n    {\"bottom\": ", i ? "," : "");
        num(f, g->bottom * fa);
        fputs(", \"top\": ", f);
        num(f, g->top * fa);
        fputs(", \"size\": ", f);
        num(f, (g->top - g->bottom) * fa);
        fprintf(f, ", \"line_bottom\": %zu, \"line_top\": %zu}", g->line_bottom, g->line_top);
    }
    fputs(q->n_gaps ? "\n  ]" : "]", f);
    fputs(",\n  \"notes\": [", f);
    for (size_t i = 0; i < q->n_notes; i++) {
        fprintf(f, "%s\n    {\"line\": %zu, \"text\": ", i ? "," : "", q->notes[i].line);
        str(f, q->notes[i].text);
        fputc('}', f);
    }
    fputs(q->n_notes ? "\n  ]" : "]", f);
    fprintf(f, ",\n  \"questionable\": %zu, \"unchecked\": %zu", q->n_questionable, q->n_unchecked);
    fputs(",\n  \"bottom\": ", f);
    num(f, n ? p->alt[0] * fa : NAN);
    fputs(", \"top\": ", f);
    num(f, n ? p->alt[n - 1] * fa : NAN);
    fputs(",\n  \"station_elevation\": ", f);
    num(f, p->station_elevation * fa);
    fprintf(f, ", \"station_elevation_source\": \"%s\"", elev_source(p->station_elevation_source));
    if (p->extended_with[0]) {
        fputs(",\n  \"extended_with\": ", f);
        str(f, p->extended_with);
        fputs(", \"extended_from\": ", f);
        num(f, p->extended_from * fa);
    }
    if (cov) {
        fputs(",\n  \"coverage\": {\"launch_altitude\": ", f);
        num(f, cov->launch_altitude * fa);
        fputs(", \"max_altitude\": ", f);
        num(f, cov->max_altitude * fa);
        fputs(", \"held_below\": ", f);
        num(f, cov->held_below * fa);
        fputs(", \"above_top\": ", f);
        num(f, cov->above_top * fa);
        fprintf(f, ", \"above\": \"%s\", \"refused\": %s, \"message\": ", wind_above_name(cov->above),
                cov->refused ? "true" : "false");
        str(f, cov->message);
        fputc('}', f);
    }
    double az = isnan(x->azimuth) ? 0 : x->azimuth;
    int have_plane = p->in_plane_only || !isnan(x->azimuth);
    wind_stats st;
    if (n >= 2 && wind_profile_stats(p, az, &st, NULL) == WIND_OK) {
        fputs(",\n  \"stats\": {", f);
        peak(f, "peak_speed", st.speed, fv, fa, 1);
        if (have_plane) {
            peak(f, "peak_headwind", st.headwind, fv, fa, 0);
            peak(f, "peak_tailwind", st.tailwind, fv, fa, 0);
            peak(f, "peak_crosswind", st.crosswind, fv, fa, 0);
        }
        peak(f, "shear_1km", st.shear_1km, fv, fa, 0);
        peak(f, "shear_100m", st.shear_100m, fv, fa, 0);
        if (have_plane) {
            peak(f, "headwind_shear_1km", st.head_shear_1km, fv, fa, 0);
            peak(f, "headwind_shear_100m", st.head_shear_100m, fv, fa, 0);
        }
        fputc('}', f);
    }
    double *buf = malloc((n ? n : 1) * 3 * sizeof *buf);
    if (buf) {
        double *a = buf, *h = buf + n, *c = buf + 2 * n;
        wind_profile_components(p, az, x->units, a, h, c);
        array(f, "altitude", a, n);
        for (size_t i = 0; i < n; i++) h[i] = p->u[i] * fv;
        array(f, "u", h, n);
        for (size_t i = 0; i < n; i++) h[i] = p->v[i] * fv;
        array(f, "v", h, n);
        for (size_t i = 0; i < n; i++) h[i] = p->speed[i] * fv;
        array(f, "speed", h, n);
        array(f, "direction", p->direction, n);
        if (have_plane) {
            wind_profile_components(p, az, x->units, NULL, h, c);
            array(f, "headwind", h, n);
            array(f, "crosswind", c, n);
        } else fputs(",\n  \"headwind\": null,\n  \"crosswind\": null", f);
        free(buf);
    }
    fputs("\n}\n", f);
}

int cli_wind(int argc, char **argv)
{
    wind_read_opts o;
    wind_read_opts_init(&o);
    out_opts x = {WIND_UNITS_SI, NAN, NAN, NAN, -1};
    const char *path = NULL;
    int list = 0, csv_units_set = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            fputs(wind_usage, stdout);
            return EXIT_OK;
        }
        if (!strcmp(a, "--list")) {
            list = 1;
            continue;
        }
        if (a[0] != '-' || !a[1]) {
            if (path) return usage("one FILE only (got '%s' too)", a);
            path = a;
            continue;
        }
        if (!v) return usage("%s needs a value", a);
        i++;
        double d;
        long k;
        wind_error err;
        if (!strcmp(a, "--format")) {
            if (wind_format_parse(v, &o.format, &err)) return usage("%s", err.message);
        } else if (!strcmp(a, "--azimuth")) {
            if (!parse_number(v, &x.azimuth)) return usage("--azimuth: not a number of degrees: '%s'", v);
        } else if (!strcmp(a, "--units") || !strcmp(a, "--csv-units")) {
            wind_units u;
            if (!strcmp(v, "SI") || !strcmp(v, "si")) u = WIND_UNITS_SI;
            else if (!strcmp(v, "US") || !strcmp(v, "us")) u = WIND_UNITS_US;
            else return usage("units must be SI or US, got '%s'", v);
            if (a[2] == 'u') x.units = u;
            else {
                o.csv_units = u;
                csv_units_set = 1;
            }
        } else if (!strcmp(a, "--station-elevation")) {
            if (!parse_length(v, &o.station_elevation))
                return usage("--station-elevation: not a length (m, or with ft): '%s'", v);
        } else if (!strcmp(a, "--heights")) {
            if (!strcmp(v, "msl")) o.heights = WIND_HEIGHTS_MSL;
            else if (!strcmp(v, "agl")) o.heights = WIND_HEIGHTS_AGL;
            else return usage("--heights must be msl or agl, got '%s'", v);
        } else if (!strcmp(a, "--columns")) {
            o.csv_header = v;
        } else if (!strcmp(a, "--date")) {
            int y, m, dd;
            char tail;
            if (sscanf(v, "%4d-%2d-%2d%c", &y, &m, &dd, &tail) != 3)
                return usage("--date must be YYYY-MM-DD, got '%s'", v);
            o.year = y;
            o.month = m;
            o.day = dd;
        } else if (!strcmp(a, "--hour")) {
            if (!parse_int(v, 0, 23, &k)) return usage("--hour must be 0-23, got '%s'", v);
            o.hour = (int)k;
        } else if (!strcmp(a, "--month")) {
            if (!parse_int(v, 1, 12, &k)) return usage("--month must be 1-12, got '%s'", v);
            o.month = (int)k;
        } else if (!strcmp(a, "--index")) {
            if (!parse_int(v, 1, 100000000, &k)) return usage("--index must be >= 1, got '%s'", v);
            o.index = (size_t)k;
        } else if (!strcmp(a, "--gap")) {
            if (!parse_length(v, &d)) return usage("--gap: not a length: '%s'", v);
            o.gap_threshold = d;
        } else if (!strcmp(a, "--launch-altitude")) {
            if (!parse_length(v, &x.launch)) return usage("--launch-altitude: not a length: '%s'", v);
        } else if (!strcmp(a, "--max-altitude")) {
            if (!parse_length(v, &x.max_alt)) return usage("--max-altitude: not a length: '%s'", v);
        } else if (!strcmp(a, "--above")) {
            if (!strcmp(v, "hold")) x.above = WIND_ABOVE_HOLD;
            else if (!strcmp(v, "refuse")) x.above = WIND_ABOVE_REFUSE;
            else if (!strcmp(v, "nasa")) x.above = WIND_ABOVE_EXTEND;
            else return usage("--above must be hold, refuse or nasa, got '%s'", v);
        } else return usage("unknown option '%s'", a);
    }
    if (!path) return usage("%s", "missing FILE");
    if (!csv_units_set) o.csv_units = x.units;
    if (x.above >= 0 && isnan(x.max_alt)) return usage("%s", "--above needs --max-altitude");
    wind_error err = {0};
    if (wind_read_opts_validate(&o, &err)) return usage("%s", err.message);

    size_t len = 0;
    char *buf = cli_read_all(path, &len);
    if (!buf) return EXIT_USAGE;
    int code;
    if (list) {
        code = print_list(stdout, buf, len, &o);
        free(buf);
        return code;
    }
    wind_profile *p = NULL;
    int rc = wind_read(buf, len, &o, &p, &err);
    free(buf);
    if (rc != WIND_OK && rc != WIND_ETOOFEW) {
        fprintf(stderr, "flexascent wind: %s: %s\n", path, err.message);
        return EXIT_USAGE;
    }
    code = rc == WIND_OK ? EXIT_OK : EXIT_UNUSABLE;
    if (rc == WIND_ETOOFEW) fprintf(stderr, "flexascent wind: %s: %s\n", path, err.message);
    wind_coverage cov, *covp = NULL;
    if (rc == WIND_OK && !isnan(x.max_alt)) {
        wind_coverage_opts co = {isnan(x.launch) ? p->alt[0] : x.launch, x.max_alt,
                                 x.above < 0 ? WIND_ABOVE_HOLD : (wind_above_policy)x.above,
                                 x.above == WIND_ABOVE_EXTEND ? "nasa" : NULL};
        if (isnan(x.launch) && isfinite(p->station_elevation)) co.launch_altitude = p->station_elevation;
        int c = wind_coverage_check(p, &co, &cov, &err);
        if (c == WIND_EINVAL) {
            fprintf(stderr, "flexascent wind: %s\n", err.message);
            wind_profile_free(&p);
            return EXIT_USAGE;
        }
        covp = &cov;
        if (c == WIND_EREFUSED) {
            fprintf(stderr, "flexascent wind: refused: %s\n", cov.message);
            code = EXIT_UNUSABLE;
        } else if (co.above == WIND_ABOVE_EXTEND && cov.above_top > 0) {
            wind_nasa_params np;
            wind_nasa_init(&np);
            np.top = fmax(np.top, x.max_alt);
            wind_profile *ext = NULL, *full = NULL;
            if (wind_nasa_profile(&np, &ext, &err) || wind_profile_extend(p, ext, "nasa", &full, &err)) {
                fprintf(stderr, "flexascent wind: %s\n", err.message);
                wind_profile_free(&ext);
                wind_profile_free(&p);
                return EXIT_USAGE;
            }
            wind_profile_free(&ext);
            wind_profile_free(&p);
            p = full;
        }
    }
    if (isnan(x.azimuth) && !p->in_plane_only)
        fputs("flexascent wind: no --azimuth: headwind and crosswind are not computed\n", stderr);
    print_profile(stdout, p, &x, covp, code == EXIT_OK ? WIND_OK : WIND_ETOOFEW);
    wind_profile_free(&p);
    if (fflush(stdout) != 0) {
        fprintf(stderr, "flexascent wind: error writing the output\n");
        return EXIT_USAGE;
    }
    return code;
}

/* ---- the QC summary of `flexascent run` (a wind read from a file) ---- */

static double jnum(const cJSON *o, const char *k)
{
    const cJSON *it = cJSON_GetObjectItemCaseSensitive(o, k);
    return cJSON_IsNumber(it) ? it->valuedouble : NAN;
}

static const char *jstr(const cJSON *o, const char *k)
{
    const cJSON *it = cJSON_GetObjectItemCaseSensitive(o, k);
    return cJSON_IsString(it) && it->valuestring ? it->valuestring : "";
}

#define QC_LINES 10 /* dropped levels and gaps listed before "and N more" */

int cli_print_wind_qc(FILE *f, const char *qc_json, const char *L)
{
    cJSON *q = cJSON_Parse(qc_json);
    if (!q) return -1;
    const cJSON *dropped = cJSON_GetObjectItemCaseSensitive(q, "dropped");
    const cJSON *gaps = cJSON_GetObjectItemCaseSensitive(q, "gaps");
    int nd = cJSON_GetArraySize(dropped), ng = cJSON_GetArraySize(gaps), i = 0;
    fprintf(f, "wind: %s", jstr(q, "format"));
    if (*jstr(q, "station")) fprintf(f, " \"%s\"", jstr(q, "station"));
    if (*jstr(q, "time")) fprintf(f, " %s", jstr(q, "time"));
    fprintf(f, ": %.0f of %.0f levels used, %d dropped\n", jnum(q, "levels_used"),
            jnum(q, "levels_read"), nd);
    const cJSON *it;
    cJSON_ArrayForEach(it, dropped) {
        if (i++ == QC_LINES) {
            fprintf(f, "  ... and %d more dropped\n", nd - QC_LINES);
            break;
        }
        fprintf(f, "  line %.0f: %s\n", jnum(it, "line"), jstr(it, "reason"));
    }
    i = 0;
    cJSON_ArrayForEach(it, gaps) {
        if (i++ == QC_LINES) {
            fprintf(f, "  ... and %d more gaps\n", ng - QC_LINES);
            break;
        }
        fprintf(f, "  gap %.6g to %.6g %s (lines %.0f-%.0f), interpolated\n", jnum(it, "bottom"),
                jnum(it, "top"), L, jnum(it, "line_bottom"), jnum(it, "line_top"));
    }
    fprintf(f, "  profile %.6g to %.6g %s MSL", jnum(q, "bottom"), jnum(q, "top"), L);
    if (isfinite(jnum(q, "station_elevation")))
        fprintf(f, ", station elevation %.6g %s", jnum(q, "station_elevation"), L);
    if (isfinite(jnum(q, "flight_azimuth")))
        fprintf(f, ", flight azimuth %.6g deg", jnum(q, "flight_azimuth"));
    fputc('\n', f);
    if (jnum(q, "held_below") > 0)
        fprintf(f, "  below its bottom: %.6g %s from the pad, the lowest wind held\n",
                jnum(q, "held_below"), L);
    const cJSON *left = cJSON_GetObjectItemCaseSensitive(q, "left_table");
    if (cJSON_IsObject(left))
        fprintf(f, "  above its top (%s%s%s): the flight left it at t = %.4g s (altitude %.6g %s), "
                "%.6g %s above the top at its highest\n", jstr(q, "above_top"),
                *jstr(q, "extended_with") ? " with " : "", jstr(q, "extended_with"),
                jnum(left, "time"), jnum(left, "altitude"), L, jnum(q, "above_top_length"), L);
    else
        fprintf(f, "  the flight stayed below its top (highest %.6g %s)\n", jnum(q, "max_altitude"),
                L);
    cJSON_Delete(q);
    return 0;
}
