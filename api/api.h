/* flexascent api: JSON job specs in, JSON/CSV results out (cJSON).
 * Data flow: spec JSON --api_job_parse--> api_job (owns an fa_spec and its arrays)
 *            api_job --api_job_run (fa_flight_run)--> fa_result
 *            fa_result --api_result_json / api_result_csv--> text.
 * Schema: docs/spec.md (job spec) and docs/results.md (result document).
 *
 * Threads: every function may be called from any thread on objects no other thread is
 * changing; a parsed api_job is read-only and may be read by several threads at once.  The
 * two functions that read JSON text (api_job_parse, api_result_parse) parse under one
 * process-wide mutex: cJSON 1.7.15 writes a global error position on every parse, so all
 * JSON parses of the process run one at a time (the parse itself; validation, the echo and
 * everything else run in parallel).  No function keeps global state otherwise.
 */
#ifndef FLEXASCENT_API_H
#define FLEXASCENT_API_H

#include <stddef.h>
#include "../engine/flexascent.h"

#ifdef __cplusplus
extern "C" {
#endif

/* One validation problem: JSON path (e.g. "vehicle.tanks[1].radius") and a message that
 * names the value and the rule. */
typedef struct {
    char path[160];
    char message[320];
} api_issue;

typedef struct {
    size_t n, cap;
    api_issue *items;   /* owned; free with api_issues_free */
} api_issues;

void api_issues_init(api_issues *is);
void api_issues_free(api_issues *is);
void api_issues_add(api_issues *is, const char *path, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

typedef struct api_job api_job;

/* Parse and validate a job spec.  Every problem found is appended to issues (all of them, not
 * only the first).  Returns FA_OK and *out on success; FA_ESPEC (issues non-empty) on a bad
 * spec; FA_ENOMEM.  *out is NULL on failure.  Free with api_job_free.  out may be NULL to
 * validate only (then the spec-as-run text and its hash are not produced: cheaper). */
int api_job_parse(const char *json, size_t len, api_job **out, api_issues *issues);
void api_job_free(api_job **pp);

/* The engine spec (borrowed from the job; valid until api_job_free). */
const fa_spec *api_job_spec(const api_job *job);
/* The spec as run, defaults filled in, as compact JSON (borrowed). */
const char *api_job_spec_json(const api_job *job);
/* Hex SHA-256 of the canonical spec-as-run JSON (borrowed, 64 chars). */
const char *api_job_spec_hash(const api_job *job);

/* Fly the job's spec (fa_flight_run) and name the failing field, if any, by its JSON path in
 * err->path (err may be NULL).  Ownership and return value as fa_flight_run; FA_EINVAL when
 * job or out is NULL. */
int api_job_run(const api_job *job, const fa_run_opts *opts, fa_result **out, fa_error *err);

/* The JSON path (docs/spec.md) of a field the engine names in its own terms (fa_error.path,
 * fa_result warnings: an fa_spec member such as "ode.rtol" or "tanks[1]"), written to buf
 * (cap bytes) and returned; a name it does not know, JSON paths included, is copied as it
 * is. */
const char *api_spec_path(const char *field, char *buf, size_t cap);

/* Result document (docs/results.md).  Returns a malloc'd NUL-terminated string (free()) or
 * NULL on no memory.  job may be NULL (then "spec" is omitted). */
char *api_result_json(const api_job *job, const fa_result *r);
/* The result's wind_qc object (docs/results.md) as JSON text (malloc'd, free()), or NULL when
 * the job's wind was not read from a file (wind.sounding, wind.csv) or on no memory. */
char *api_result_wind_qc(const api_job *job, const fa_result *r);

/* The QC report of a sounding file (docs/wind.md "Command line"): the JSON document that
 * `flexascent wind FILE` prints and POST /winds/qc returns, one code path for both.  buf: the
 * file's text (len bytes, need not be NUL-terminated).  Options: n name/value pairs, the CLI's
 * long options without the dashes, '-' as '_' (format, azimuth, units, csv_units,
 * station_elevation, heights, columns, date, hour, month, index, gap, launch_altitude,
 * max_altitude, above, list = true for the listing of the file's soundings).
 * Returns and sets r->status: API_WIND_USABLE (r->json: the document), API_WIND_UNUSABLE
 * (r->json with "usable": false; r->message says why: fewer than 2 levels, or refused above
 * its top), API_WIND_BAD_OPTION (r->option names it, r->message the rule), API_WIND_BAD_FILE
 * (unreadable: r->message names the line and rule), API_WIND_NO_MEMORY.  r->notes: lines
 * worth telling the user that are not failures ("no azimuth: ...").  Free r->json with
 * api_wind_report_free. */
enum { API_WIND_USABLE = 0, API_WIND_UNUSABLE, API_WIND_BAD_OPTION, API_WIND_BAD_FILE,
       API_WIND_NO_MEMORY };
/* Bad options a report keeps (API_WIND_BAD_OPTION: every bad one up to this many, named). */
#define API_WIND_BAD_MAX 16
typedef struct {
    char option[32];
    char message[400];
} api_wind_bad;
typedef struct {
    char *json;
    int status;
    char option[32];    /* the first bad option (status API_WIND_BAD_OPTION) */
    char message[400];
    char notes[200];
    size_t n_bad;       /* every bad option (status API_WIND_BAD_OPTION, also one found after
                           the options were read): bad[0 .. min(n_bad, API_WIND_BAD_MAX) - 1] */
    api_wind_bad bad[API_WIND_BAD_MAX];
} api_wind_report;
int api_wind_report_make(const char *buf, size_t len, const char *const *names,
                         const char *const *values, size_t n, api_wind_report *r);
void api_wind_report_free(api_wind_report *r);

/* Run a parsed job (api_job_run), the one rule shared by `flexascent run` and the daemon:
 * the run is successful when the flight reached t_final; a successful run, and a run that
 * failed numerically, get their result document (a failed flight's history up to its last
 * accepted step); a cancelled run gets one only from api_run_document.  A flight that could
 * not start (no lift-off, a model that cannot be built) has no result and no document.
 * Returns the run's fa_status (FA_ENOMEM when the document could not be written: run->document
 * NULL).  Free with api_run_free; job must outlive the call. */
typedef struct {
    fa_result *result;   /* owned; NULL when the flight never started */
    char *document;      /* result document (malloc'd) or NULL */
    int successful;      /* status FA_OK or FA_REACHED_END */
    int status;          /* fa_status of the run (the result's status when there is one) */
    char reason[512];    /* why it failed or could not start ("path: message"); "" otherwise */
    char path[128];      /* the JSON path of the field that stopped it from starting, or "" */
    double wall_seconds; /* also stored in result->wall_seconds */
} api_run;
int api_run_flight(const api_job *job, const fa_run_opts *opts, api_run *out);
/* The document of a run that has a result but none yet (a cancelled one): written on
 * request.  Returns the run's status, or FA_ENOMEM. */
int api_run_document(const api_job *job, api_run *run);
void api_run_free(api_run *run);

/* An upper bound, in bytes, of the result document spec s produces (spec_bytes: the length of
 * the spec's text, which the document echoes), from the counts the spec fixes: samples
 * (t_final / output_interval), histories (modes, tanks, stations), table times and beam nodes.
 * *path (may be NULL) names the member that sets most of it. */
double api_result_size_bound(const fa_spec *s, size_t spec_bytes, const char **path);

/* CSV of the histories: header row "name [unit]", one row per sample.  variables: comma
 * list of history names (NULL or "" = all); stride >= 1.  On an unknown variable returns NULL
 * and adds an issue naming it.  malloc'd (free()). */
char *api_result_csv(const fa_result *r, const char *variables, size_t stride,
                     api_issues *issues);

/* Select and decimate the JSON result's histories (for ?variables=&stride=): same rules. */
char *api_result_json_select(const api_job *job, const fa_result *r, const char *variables,
                             size_t stride, api_issues *issues);

/* Built-in example specs.  name NULL or "paper" = the paper's representative vehicle with
 * bending and slosh; "rigid" = the same, rigid body only.  Returns a malloc'd JSON text or
 * NULL for an unknown name.  api_example_names lists them (NULL-terminated). */
char *api_example_spec(const char *name);
extern const char *const api_example_names[];

/* Read a result document back (for plotting) into an fa_result (free with fa_result_free)
 * and, when present, the spec echo into *job_out (may be NULL).  Returns FA_OK or FA_ESPEC
 * with issues. */
int api_result_parse(const char *json, size_t len, fa_result **out, api_job **job_out,
                     api_issues *issues);

/* Length of the well-formed UTF-8 sequence at p (n >= 1 bytes left), or 0: overlong forms,
 * surrogates (U+D800..U+DFFF) and code points past U+10FFFF are not UTF-8 (RFC 3629). */
size_t api_utf8_seq(const unsigned char *p, size_t n);

/* Issues as a JSON array [{"path":..,"message":..}] (malloc'd). */
char *api_issues_json(const api_issues *is);

#ifdef __cplusplus
}
#endif
#endif
