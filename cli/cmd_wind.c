/* `flexascent wind FILE`: reads a sounding with libfawind and prints, as JSON, its QC report
 * and the profile as it would be flown (docs/wind.md "Command line").
 * Exit codes: 0 a usable profile, 1 read but unusable (fewer than 2 levels, or refused by
 * --above refuse), 2 bad usage or an unreadable file. */
#include "cli/cli.h"
#include "api/api.h"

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

#define USAGE_HINT "try 'flexascent wind --help'\n"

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
    fputc('\n', stderr);
    fputs(USAGE_HINT, stderr);
    return EXIT_USAGE;
}

/* One bad option's line (as usage() words it, without the hint). */
static void bad_option(const char *option, const char *message)
{
    if (!strcmp(message, "unknown option"))
        fprintf(stderr, "flexascent wind: unknown option '--%s'\n", option);
    else
        fprintf(stderr, "flexascent wind: --%s: %s\n", option[0] ? option : "options", message);
}

/* Options taking a value: passed to api_wind_report_make by name (dashes as '_'). */
#define MAX_OPTS 32

int cli_wind(int argc, char **argv)
{
    const char *names[MAX_OPTS] = {0}, *values[MAX_OPTS] = {0};
    char keys[MAX_OPTS][32];
    size_t n = 0;
    const char *path = NULL;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            fputs(wind_usage, stdout);
            return EXIT_OK;
        }
        if (a[0] != '-' || !a[1]) {
            if (path) return usage("one FILE only (got '%s' too)", a);
            path = a;
            continue;
        }
        if (a[1] != '-' || strlen(a + 2) >= sizeof keys[0]) return usage("unknown option '%s'", a);
        if (n == MAX_OPTS) return usage("%s", "too many options");
        int flag = !strcmp(a, "--list");
        if (!flag && !v) return usage("%s needs a value", a);
        size_t k = 0;
        for (const char *c = a + 2; *c; c++) keys[n][k++] = *c == '-' ? '_' : *c;
        keys[n][k] = 0;
        names[n] = keys[n];
        values[n++] = flag ? "true" : v;
        if (!flag) i++;
    }
    api_wind_report r;
    if (api_wind_report_make(NULL, 0, names, values, n, &r) == API_WIND_BAD_OPTION) {
        /* every bad option, one line each, then the usage hint */
        for (size_t i = 0; i < r.n_bad && i < API_WIND_BAD_MAX; i++)
            bad_option(r.bad[i].option, r.bad[i].message);
        fputs(USAGE_HINT, stderr);
        return EXIT_USAGE;
    }
    if (!path) return usage("%s", "missing FILE");
    size_t len = 0;
    char *buf = cli_read_all(path, &len);
    if (!buf) return EXIT_USAGE;
    int rc = api_wind_report_make(buf, len, names, values, n, &r);
    free(buf);
    if (rc == API_WIND_BAD_OPTION) {
        fprintf(stderr, "flexascent wind: --%s: %s\n", r.option[0] ? r.option : "options", r.message);
        return EXIT_USAGE;
    }
    if (rc == API_WIND_BAD_FILE || rc == API_WIND_NO_MEMORY) {
        fprintf(stderr, "flexascent wind: %s: %s\n", path, r.message);
        return EXIT_USAGE;
    }
    if (rc == API_WIND_UNUSABLE) fprintf(stderr, "flexascent wind: %s: %s\n", path, r.message);
    if (r.notes[0]) fprintf(stderr, "flexascent wind: %s\n", r.notes);
    fputs(r.json, stdout);
    api_wind_report_free(&r);
    if (fflush(stdout) != 0) {
        fprintf(stderr, "flexascent wind: error writing the output\n");
        return EXIT_USAGE;
    }
    return rc == API_WIND_USABLE ? EXIT_OK : EXIT_UNUSABLE;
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
    /* the list holds the first WIND_QC_MAX_DROPPED; dropped_total counts them all */
    double total = jnum(q, "dropped_total");
    if (!isfinite(total)) total = nd;
    fprintf(f, ": %.0f of %.0f levels used, %.0f dropped\n", jnum(q, "levels_used"),
            jnum(q, "levels_read"), total);
    const cJSON *it;
    cJSON_ArrayForEach(it, dropped) {
        if (i++ == QC_LINES) {
            fprintf(f, "  ... and %.0f more dropped\n", total - QC_LINES);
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
