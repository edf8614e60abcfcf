/* Running a parsed job: the one place that says what a run produced and what is kept of it,
 * shared by `flexascent run` and the daemon's workers. */
#include "api.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double mono(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int api_run_flight(const api_job *job, const fa_run_opts *opts, api_run *out)
{
    memset(out, 0, sizeof *out);
    fa_error err;
    memset(&err, 0, sizeof err);
    double t0 = mono();
    int rc = api_job_run(job, opts, &out->result, &err); /* err.path: a JSON path */
    out->wall_seconds = mono() - t0;
    fa_result *r = out->result;
    if (!r) {
        /* the flight never started (no lift-off, a model that cannot be built, no memory) */
        out->status = rc;
        snprintf(out->path, sizeof out->path, "%s", err.path);
        if (err.path[0])
            snprintf(out->reason, sizeof out->reason, "%.120s: %.380s", err.path,
                     err.message[0] ? err.message : fa_strerror(rc));
        else
            snprintf(out->reason, sizeof out->reason, "%s",
                     err.message[0] ? err.message : fa_strerror(rc));
        return rc;
    }
    r->wall_seconds = out->wall_seconds;
    out->status = r->status; /* the result's status decides, not the return value */
    out->successful = r->status == FA_OK || r->status == FA_REACHED_END;
    if (!out->successful)
        snprintf(out->reason, sizeof out->reason, "%s",
                 r->reason[0] ? r->reason : fa_strerror(r->status));
    /* Successful, or failed numerically: the document holds the history up to the last
     * accepted step (the engine keeps at least the sample at t = 0).  A cancelled run has one
     * only when the caller asks (api_run_document). */
    if (r->status != FA_CANCELLED) return api_run_document(job, out);
    return out->status;
}

int api_run_document(const api_job *job, api_run *run)
{
    if (!run->result) return run->status;
    if (!run->document) run->document = api_result_json(job, run->result);
    if (!run->document) return FA_ENOMEM;
    return run->status;
}

void api_run_free(api_run *run)
{
    if (!run) return;
    fa_result_free(&run->result);
    free(run->document);
    memset(run, 0, sizeof *run);
}
