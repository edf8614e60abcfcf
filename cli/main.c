/* flexascent: the engine from the command line (shared/API.md "Programs").
 *   flexascent example [NAME]
 *   flexascent run SPEC.json|- [-o RESULT.json] [--csv FILE] [--wind FILE --azimuth DEG ...]
 *   flexascent validate SPEC.json|-
 *   flexascent plot RESULT.json --figure NAME -o FILE.png [--width W --height H --time T]
 *   flexascent wind FILE [--format F] [--azimuth DEG] [--units US|SI] ...   (cli/cmd_wind.c)
 * Exit codes: 0 success (GO, or no allowables), 1 the flight failed (reason printed), 2 bad
 * usage or bad spec, 3 the verdict is NO-GO (LOADS.md §5). */
#include "api/api.h"
#include "cli/cli.h"
#include "engine/flexascent.h"

#include <cjson/cJSON.h>
#include <math.h>
#include <signal.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

enum { EXIT_OK = 0, EXIT_FLIGHT = 1, EXIT_USAGE = 2, EXIT_NOGO = 3 };

static const char usage_text[] =
    "usage: flexascent COMMAND [ARGS]\n"
    "\n"
    "Launch-vehicle response and bending loads in detailed wind profiles.\n"
    "\n"
    "commands:\n"
    "  example [NAME]                     print a complete, runnable job spec (JSON);\n"
    "                                     NAME: paper (default), rigid\n"
    "  run SPEC.json|- [-o RESULT.json] [--csv FILE]\n"
    "                                     fly the spec; write the result document to\n"
    "                                     RESULT.json (default: stdout) and the histories\n"
    "                                     as CSV to FILE\n"
    "      --wind FILE [--format F] --azimuth DEG [--station-elevation X] [--heights msl|agl]\n"
    "      [--date YYYY-MM-DD --hour HH]\n"
    "                                     fly the spec through a sounding file (any format\n"
    "                                     of 'flexascent wind') in place of its wind; X in\n"
    "                                     the spec's length unit; the QC goes to stderr\n"
    "  validate SPEC.json|-               list every problem in the spec (path: message)\n"
    "  plot RESULT.json --figure NAME -o FILE.png [--width W --height H --time T]\n"
    "                                     render a figure of a result\n"
    "  wind FILE [--format F] [--azimuth DEG] [--units US|SI] ...\n"
    "                                     a sounding's QC and profile as JSON (wind --help)\n"
    "  campaign CAMPAIGN.json [-j N] [--shard K/N] [-o OUT.json] | campaign merge ...\n"
    "                                     one vehicle through many winds (docs/campaign.md)\n"
    "  --help, --version\n"
    "\n"
    "exit status: 0 success (verdict GO, or no allowables), 1 the flight failed, 2 bad\n"
    "usage or bad spec, 3 verdict NO-GO (a violation of the spec's allowables)\n"
    "docs: docs/spec.md (job spec), docs/results.md (result document)\n";

static int usage(const char *msg)
{
    if (msg) fprintf(stderr, "flexascent: %s\n", msg);
    fputs("try 'flexascent --help'\n", stderr);
    return EXIT_USAGE;
}

static void print_issues(FILE *f, const api_issues *is)
{
    for (size_t i = 0; i < is->n; i++) {
        if (is->items[i].path[0]) fprintf(f, "%s: %s\n", is->items[i].path, is->items[i].message);
        else fprintf(f, "%s\n", is->items[i].message);
    }
}

/* The wind member `flexascent run --wind FILE ...` puts in place of the spec's. */
typedef struct {
    const char *file, *format, *heights, *date;
    const char *azimuth, *station_elevation, *hour;
} wind_args;

/* A number option's value into the member key of o; 0 (reported) when it is not a number. */
static int add_number(cJSON *o, const char *key, const char *opt, const char *text)
{
    char *end;
    double v = strtod(text, &end);
    if (end == text || *end || !isfinite(v)) {
        fprintf(stderr, "flexascent: %s needs a number, got '%s'\n", opt, text);
        return 0;
    }
    return cJSON_AddNumberToObject(o, key, v) != NULL;
}

/* The spec text with its wind replaced by w's file (malloc'd), or NULL (reported).  A spec
 * that is not JSON is returned as it is, for the parser to report. */
static char *with_wind_file(char *text, const wind_args *w)
{
    cJSON *root = cJSON_Parse(text);
    if (!cJSON_IsObject(root)) {
        cJSON_Delete(root);
        return text;
    }
    size_t len = 0;
    char *snd = cli_read_all(w->file, &len), *out = NULL;
    cJSON *o = cJSON_CreateObject();
    int ok = snd && o;
    if (ok && strlen(snd) != len) {
        fprintf(stderr, "flexascent: --wind %s: the file holds a NUL byte (not a text file)\n",
                w->file);
        ok = 0;
    }
    if (ok) ok = cJSON_AddStringToObject(o, "sounding", snd) != NULL;
    if (ok && w->format) ok = cJSON_AddStringToObject(o, "format", w->format) != NULL;
    if (ok && w->heights) ok = cJSON_AddStringToObject(o, "heights", w->heights) != NULL;
    if (ok && w->azimuth) ok = add_number(o, "flight_azimuth", "--azimuth", w->azimuth);
    if (ok && w->station_elevation)
        ok = add_number(o, "station_elevation", "--station-elevation", w->station_elevation);
    if (ok && (w->date || w->hour)) {
        cJSON *sel = cJSON_AddObjectToObject(o, "select");
        ok = sel != NULL;
        if (ok && w->date) ok = cJSON_AddStringToObject(sel, "date", w->date) != NULL;
        if (ok && w->hour) ok = add_number(sel, "hour", "--hour", w->hour);
    }
    if (ok) {
        cJSON_DeleteItemFromObjectCaseSensitive(root, "wind");
        ok = cJSON_AddItemToObject(root, "wind", o);
        if (ok) o = NULL;
    }
    if (ok) out = cJSON_PrintUnformatted(root);
    cJSON_Delete(o);
    cJSON_Delete(root);
    free(snd);
    free(text);
    return out;
}

/* Parse a spec file (its wind replaced by w's file when w->file); prints the problems to
 * `report`.  Returns FA_OK, FA_ESPEC, FA_ENOMEM or FA_EINVAL (unreadable file). */
static int load_spec(const char *path, const wind_args *w, api_job **job, FILE *report)
{
    size_t len = 0;
    char *text = cli_read_all(path, &len);
    if (!text) return FA_EINVAL;
    if (w && w->file) {
        text = with_wind_file(text, w);
        if (!text) return FA_EINVAL;
        len = strlen(text);
    }
    api_issues is;
    api_issues_init(&is);
    int rc = api_job_parse(text, len, job, &is);
    free(text);
    if (rc == FA_ENOMEM) fprintf(stderr, "flexascent: out of memory\n");
    print_issues(report, &is);
    api_issues_free(&is);
    return rc;
}

static int cmd_example(int argc, char **argv)
{
    if (argc > 2) return usage("example takes at most one NAME");
    const char *name = argc == 2 ? argv[1] : NULL;
    char *s = api_example_spec(name);
    if (!s) {
        fprintf(stderr, "flexascent: unknown example '%s' (known:", name ? name : "");
        for (size_t i = 0; api_example_names[i]; i++) fprintf(stderr, " %s", api_example_names[i]);
        fprintf(stderr, ")\n");
        return EXIT_USAGE;
    }
    size_t n = strlen(s);
    int rc = fwrite(s, 1, n, stdout) == n ? EXIT_OK : EXIT_FLIGHT;
    if (n && s[n - 1] != '\n') putchar('\n');
    free(s);
    return rc;
}

static int cmd_validate(int argc, char **argv)
{
    if (argc != 2) return usage("validate takes one SPEC.json (or - for stdin)");
    api_job *job = NULL;
    /* the problems are validate's report: stdout */
    int rc = load_spec(argv[1], NULL, &job, stdout);
    api_job_free(&job);
    if (rc == FA_OK) {
        puts("ok");
        return EXIT_OK;
    }
    return EXIT_USAGE;
}

typedef struct {
    double last;
    int shown;
} progress_state;

static void progress(double t, double t_final, void *ud)
{
    progress_state *p = ud;
    /* at most every 0.5 % of the flight: a terminal, not a log */
    if (t < t_final && t - p->last < 0.005 * t_final && p->shown) return;
    p->last = t;
    p->shown = 1;
    fprintf(stderr, "\r  t = %7.2f / %.2f s  (%3.0f%%)", t, t_final,
            t_final > 0 ? 100.0 * t / t_final : 100.0);
    fflush(stderr);
}

static atomic_int cancel_flag; /* lock-free: safe to store from the signal handler */
static void on_sigint(int sig)
{
    (void)sig;
    atomic_store_explicit(&cancel_flag, 1, memory_order_relaxed);
}

/* The wind_args slot of a `run` option taking a value, or 0. */
static int wind_option(const char *opt, wind_args *w, const char ***slot)
{
    static const struct {
        const char *name;
        size_t off;
    } opts[] = {{"--wind", offsetof(wind_args, file)},
                {"--format", offsetof(wind_args, format)},
                {"--azimuth", offsetof(wind_args, azimuth)},
                {"--station-elevation", offsetof(wind_args, station_elevation)},
                {"--heights", offsetof(wind_args, heights)},
                {"--date", offsetof(wind_args, date)},
                {"--hour", offsetof(wind_args, hour)}};
    for (size_t i = 0; i < sizeof opts / sizeof opts[0]; i++)
        if (!strcmp(opt, opts[i].name)) {
            *slot = (const char **)((char *)w + opts[i].off);
            return 1;
        }
    return 0;
}

static int cmd_run(int argc, char **argv)
{
    const char *spec_path = NULL, *out_path = NULL, *csv_path = NULL, **slot = NULL;
    wind_args wa = {0};
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "-o") == 0 || strcmp(argv[i], "--output") == 0) {
            if (++i >= argc) return usage("-o needs a file name");
            out_path = argv[i];
        } else if (strcmp(argv[i], "--csv") == 0) {
            if (++i >= argc) return usage("--csv needs a file name");
            csv_path = argv[i];
        } else if (wind_option(argv[i], &wa, &slot)) {
            if (++i >= argc) {
                fprintf(stderr, "flexascent: %s needs a value\n", argv[i - 1]);
                return usage(NULL);
            }
            *slot = argv[i];
        } else if (argv[i][0] == '-' && argv[i][1]) {
            fprintf(stderr, "flexascent: unknown option '%s'\n", argv[i]);
            return usage(NULL);
        } else if (!spec_path) {
            spec_path = argv[i];
        } else {
            return usage("run takes one SPEC.json");
        }
    }
    if (!spec_path) return usage("run needs SPEC.json (or - for stdin)");
    if (!wa.file && (wa.format || wa.azimuth || wa.station_elevation || wa.heights || wa.date ||
                     wa.hour))
        return usage("--format, --azimuth, --station-elevation, --heights, --date and --hour "
                     "go with --wind FILE");

    api_job *job = NULL;
    int rc = load_spec(spec_path, &wa, &job, stderr);
    if (rc != FA_OK) return rc == FA_ESPEC || rc == FA_EINVAL ? EXIT_USAGE : EXIT_FLIGHT;

    progress_state ps = {0, 0};
    int tty = isatty(STDERR_FILENO);
    fa_run_opts opts = {NULL, tty ? progress : NULL, &ps, &cancel_flag};
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_sigint;
    sigaction(SIGINT, &sa, NULL);

    /* the daemon's workers run jobs through the same function: one rule for success and for
     * what a failed (or, here, interrupted) flight keeps */
    api_run run;
    int st = api_run_flight(job, &opts, &run);
    if (tty && ps.shown) fputc('\n', stderr);
    if (!run.result) {
        fprintf(stderr, "%s%s\n", run.path[0] ? "" : "flexascent: ", run.reason);
        api_run_free(&run);
        api_job_free(&job);
        return st == FA_ESPEC || st == FA_EINVAL ? EXIT_USAGE : EXIT_FLIGHT;
    }
    int code = run.successful ? EXIT_OK : EXIT_FLIGHT;
    /* interrupted (SIGINT): the history so far is written all the same */
    if (api_run_document(job, &run) == FA_ENOMEM || !run.document) {
        fprintf(stderr, "flexascent: out of memory writing the result\n");
        code = EXIT_FLIGHT;
    } else if (cli_write_text(out_path ? out_path : "-", run.document)) {
        code = EXIT_FLIGHT;
    }
    const fa_result *r = run.result;
    char *qc = api_result_wind_qc(job, r);
    if (qc) cli_print_wind_qc(stderr, qc, r->units == FA_UNITS_SI ? "m" : "ft");
    /* the engine's warnings (a file's wind: its QC summary above already says them) */
    for (size_t i = 0; i < r->n_warnings && i < sizeof r->warnings / sizeof r->warnings[0]; i++) {
        if (qc && (!strncmp(r->warnings[i].path, "wind", 4) ||
                   !strncmp(r->warnings[i].path, "crosswind", 9)))
            continue;
        char path[sizeof r->warnings[0].path + 64];
        fprintf(stderr, "warning: %s: %s\n", api_spec_path(r->warnings[i].path, path, sizeof path),
                r->warnings[i].message);
    }
    free(qc);
    if (csv_path) {
        api_issues is;
        api_issues_init(&is);
        char *csv = api_result_csv(run.result, NULL, 1, &is);
        if (!csv || cli_write_text(csv_path, csv)) code = EXIT_FLIGHT;
        print_issues(stderr, &is);
        api_issues_free(&is);
        free(csv);
    }
    if (!run.successful)
        fprintf(stderr, "flexascent: flight %s: %s\n",
                run.status == FA_CANCELLED ? "cancelled" : "failed", run.reason);
    /* the verdict on stderr; NO-GO has its own status, unless the flight failed */
    if (run.result->verdict.assessed && cli_print_verdict(stderr, run.result) && code == EXIT_OK)
        code = EXIT_NOGO;
    api_run_free(&run);
    api_job_free(&job);
    return code;
}

int main(int argc, char **argv)
{
    if (argc < 2) return usage("missing COMMAND");
    const char *cmd = argv[1];
    if (!strcmp(cmd, "--help") || !strcmp(cmd, "-h") || !strcmp(cmd, "help")) {
        fputs(usage_text, stdout);
        return EXIT_OK;
    }
    if (!strcmp(cmd, "--version")) {
        printf("flexascent %s\n", FA_VERSION);
        return EXIT_OK;
    }
    for (int i = 2; i < argc; i++)
        if (!strcmp(argv[i], "--help") && strcmp(cmd, "plot") != 0 && strcmp(cmd, "wind") != 0 &&
            strcmp(cmd, "campaign") != 0) {
            fputs(usage_text, stdout);
            return EXIT_OK;
        }
    if (!strcmp(cmd, "example")) return cmd_example(argc - 1, argv + 1);
    if (!strcmp(cmd, "run")) return cmd_run(argc - 1, argv + 1);
    if (!strcmp(cmd, "validate")) return cmd_validate(argc - 1, argv + 1);
    if (!strcmp(cmd, "plot")) return cli_plot(argc - 1, argv + 1);
    if (!strcmp(cmd, "wind")) return cli_wind(argc - 1, argv + 1);
    if (!strcmp(cmd, "campaign")) return cli_campaign(argc - 1, argv + 1);
    fprintf(stderr, "flexascent: unknown command '%s'\n", cmd);
    return usage(NULL);
}
