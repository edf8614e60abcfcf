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

/* Issues as a JSON array [{"path":..,"message":..}] (malloc'd). */
char *api_issues_json(const api_issues *is);

#ifdef __cplusplus
}
#endif
#endif
