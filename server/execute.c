/* The work of a worker, without HTTP: a flight (spec from the store, run by api_run_flight, the
 * rule shared with the CLI), a figure or a CSV/JSON conversion (from the stored result), each
 * ending in a neutral outcome that the schedule records and present.c turns into a reply.
 *
 * Each worker owns one srv_exec: a render context created on its first figure (one GL context
 * and FreeType library per thread), and the last result read back from the store, so a page
 * of figures of one job parses its document once.
 */
#include "server.h"
#include "../campaign/campaign.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

struct srv_exec {
    srv_store *store;
    srv_figcache *figs;
    render_ctx *render;
    char cached_id[37];
    fa_result *cached;
    api_job *cached_job;
    camp_doc *cached_camp;   /* a campaign's result (cached_id names its job) */
};

int srv_exec_create(srv_store *store, srv_figcache *figs, srv_exec **out)
{
    srv_exec *x = calloc(1, sizeof *x);
    if (!x) return -1;
    x->store = store;
    x->figs = figs;
    *out = x;
    return 0;
}

void srv_exec_free(srv_exec **pp)
{
    if (!pp || !*pp) return;
    srv_exec *x = *pp;
    fa_result_free(&x->cached);
    api_job_free(&x->cached_job);
    camp_doc_free(&x->cached_camp);
    render_ctx_free(&x->render);
    free(x);
    *pp = NULL;
}

void srv_task_free(srv_task *t)
{
    if (!t) return;
    free(t->variables);
    free(t);
}

void srv_flight_clear(srv_flight *f)
{
    free(f->document);
    memset(f, 0, sizeof *f);
}

/* ------------------------------------------------------------------------------------------ */
/* Flights                                                                                      */
/* ------------------------------------------------------------------------------------------ */
void srv_exec_flight(srv_exec *x, const char *id, const atomic_int *cancel,
                     fa_progress_fn progress, void *progress_ud,
                     int (*keep_if_cancelled)(void *ud), void *keep_ud, srv_flight *out)
{
    memset(out, 0, sizeof *out);
    out->end = SRV_FLIGHT_FAILED;
    char *text = NULL;
    size_t len = 0;
    api_job *aj = NULL;
    if (srv_store_spec(x->store, id, &text, &len) != 0) {
        snprintf(out->message, sizeof out->message, "%s", srv_store_error());
        return;
    }
    api_issues is;
    api_issues_init(&is);
    int prc = api_job_parse(text, len, &aj, &is);
    free(text);
    if (prc != FA_OK) {
        snprintf(out->message, sizeof out->message,
                 "the stored spec is no longer valid: %.100s: %.300s", is.n ? is.items[0].path : "",
                 is.n ? is.items[0].message : fa_strerror(prc));
        api_issues_free(&is);
        return;
    }
    api_issues_free(&is);

    fa_run_opts o;
    memset(&o, 0, sizeof o);
    o.progress = progress;
    o.progress_ud = progress_ud;
    o.cancel = cancel;
    api_run run;
    double t0 = srv_mono();
    int rc = api_run_flight(aj, &o, &run);
    out->wall = run.wall_seconds;
    if (run.status == FA_CANCELLED) {
        out->end = SRV_FLIGHT_CANCELLED;
        if (keep_if_cancelled && keep_if_cancelled(keep_ud)) rc = api_run_document(aj, &run);
        snprintf(out->message, sizeof out->message, "%s", run.reason);
    } else if (run.successful) {
        out->end = SRV_FLIGHT_SUCCESSFUL;
        snprintf(out->message, sizeof out->message, "successful in %.3f s, %zu samples%s",
                 run.wall_seconds, run.result->n_out, run.result->n_warnings ? ", with warnings" : "");
    } else {
        snprintf(out->message, sizeof out->message, "%s", run.reason);
    }
    if (rc == FA_ENOMEM && run.result && !run.document) {
        out->end = SRV_FLIGHT_FAILED;
        snprintf(out->message, sizeof out->message, "out of memory writing the result");
    }
    out->document = run.document;
    out->len = run.document ? strlen(run.document) : 0;
    run.document = NULL;
    out->write = srv_mono() - t0 - run.wall_seconds;
    api_run_free(&run);
    api_job_free(&aj);
}

/* ------------------------------------------------------------------------------------------ */
/* Campaigns                                                                                    */
/* ------------------------------------------------------------------------------------------ */
typedef struct {
    srv_store *store;
    const char *id;
    const atomic_int *cancel;
    size_t n_members;
    unsigned char *stored;   /* [n_members]: the member's row is in the store */
    size_t n_stored;
    camp_doc **docs;         /* read back for the result */
    size_t n_docs;
    int bad;                 /* a stored member could not be read back */
    char why[300];
    void (*progress)(size_t, size_t, void *);
    void *progress_ud;
} camp_job;

static int note_stored(size_t member, const char *doc, size_t len, void *ud)
{
    (void)doc;
    (void)len;
    camp_job *cj = ud;
    if (member < cj->n_members && !cj->stored[member]) {
        cj->stored[member] = 1;
        cj->n_stored++;
    }
    return 0;
}

static int read_stored(size_t member, const char *doc, size_t len, void *ud)
{
    camp_job *cj = ud;
    api_issues is;
    api_issues_init(&is);
    camp_doc *d = NULL;
    if (camp_doc_parse(doc, len, &d, &is) != FA_OK) {
        snprintf(cj->why, sizeof cj->why, "stored member %zu could not be read back: %.200s",
                 member, is.n ? is.items[0].message : "no memory");
        cj->bad = 1;
    } else {
        cj->docs[cj->n_docs++] = d;
    }
    api_issues_free(&is);
    return cj->bad || cj->n_docs >= cj->n_members;
}

/* As each member finishes: store it (a dismissed campaign stores nothing more). */
static int member_done(size_t index, const char *doc, size_t len, void *ud)
{
    camp_job *cj = ud;
    if (cj->cancel && atomic_load_explicit(cj->cancel, memory_order_acquire)) return 0;
    if (srv_store_member_put(cj->store, cj->id, index, doc, len) != 0) {
        snprintf(cj->why, sizeof cj->why, "%s", srv_store_error());
        return -1;
    }
    return 0;
}

static void on_members(size_t done, size_t total, void *ud)
{
    (void)total;
    camp_job *cj = ud;
    if (cj->progress) cj->progress(cj->n_stored + done, cj->n_members, cj->progress_ud);
}

void srv_exec_campaign(srv_exec *x, const char *id, unsigned threads, const atomic_int *cancel,
                       void (*progress)(size_t done, size_t total, void *ud), void *progress_ud,
                       srv_flight *out)
{
    memset(out, 0, sizeof *out);
    out->end = SRV_FLIGHT_FAILED;
    char *text = NULL;
    size_t len = 0;
    camp_campaign *c = NULL;
    camp_doc *run = NULL, *whole = NULL;
    camp_job cj;
    memset(&cj, 0, sizeof cj);
    if (srv_store_spec(x->store, id, &text, &len) != 0) {
        snprintf(out->message, sizeof out->message, "%s", srv_store_error());
        return;
    }
    api_issues is;
    api_issues_init(&is);
    int prc = camp_parse(text, len, &c, &is);
    free(text);
    if (prc != FA_OK) {
        snprintf(out->message, sizeof out->message,
                 "the stored campaign is no longer valid: %.100s: %.300s",
                 is.n ? is.items[0].path : "", is.n ? is.items[0].message : fa_strerror(prc));
        api_issues_free(&is);
        return;
    }
    api_issues_free(&is);
    double t0 = srv_mono();
    cj.store = x->store;
    cj.id = id;
    cj.cancel = cancel;
    cj.n_members = camp_member_count(c);
    cj.progress = progress;
    cj.progress_ud = progress_ud;
    cj.stored = calloc(cj.n_members ? cj.n_members : 1, 1);
    if (!cj.stored) {
        snprintf(out->message, sizeof out->message, "out of memory");
        goto done;
    }
    /* the members stored before a restart are not flown again */
    if (srv_store_members(x->store, id, note_stored, &cj) < 0) {
        snprintf(out->message, sizeof out->message, "%s", srv_store_error());
        goto done;
    }
    if (cj.n_stored) srv_log("job %s: %zu of %zu members already stored", id, cj.n_stored,
                             cj.n_members);
    if (progress) progress(cj.n_stored, cj.n_members, progress_ud);
    camp_run_opts o;
    camp_run_opts_init(&o);
    o.threads = threads < 1 ? 1 : threads > CAMP_MAX_THREADS ? CAMP_MAX_THREADS : threads;
    o.cancel = cancel;
    o.skip = cj.stored;
    o.member_done = member_done;
    o.member_ud = &cj;
    o.progress = on_members;
    o.progress_ud = &cj;
    fa_error err;
    memset(&err, 0, sizeof err);
    int rc = camp_run(c, &o, &run, &err);
    size_t flown = camp_doc_rows(run);
    camp_doc_free(&run); /* the result is assembled from the store: every member, once */
    if (rc == FA_CANCELLED) {
        out->end = SRV_FLIGHT_CANCELLED;
        snprintf(out->message, sizeof out->message, "cancelled");
        goto done;
    }
    if (rc != FA_OK) {
        snprintf(out->message, sizeof out->message, "%s",
                 cj.why[0] ? cj.why : err.message[0] ? err.message : fa_strerror(rc));
        goto done;
    }
    cj.docs = calloc(cj.n_members ? cj.n_members : 1, sizeof *cj.docs);
    if (!cj.docs) {
        snprintf(out->message, sizeof out->message, "out of memory");
        goto done;
    }
    if (srv_store_members(x->store, id, read_stored, &cj) < 0 || cj.bad) {
        snprintf(out->message, sizeof out->message, "%s", cj.bad ? cj.why : srv_store_error());
        goto done;
    }
    api_issues_init(&is);
    rc = camp_assemble((const camp_doc *const *)cj.docs, cj.n_docs, &whole, &is);
    if (rc != FA_OK) {
        snprintf(out->message, sizeof out->message, "the stored members do not make the "
                 "campaign: %.300s", is.n ? is.items[0].message : fa_strerror(rc));
        api_issues_free(&is);
        goto done;
    }
    api_issues_free(&is);
    out->wall = srv_mono() - t0;
    camp_doc_set_timing(whole, out->wall, o.threads);
    double t1 = srv_mono();
    out->document = camp_doc_json(whole);
    if (!out->document) {
        snprintf(out->message, sizeof out->message, "out of memory writing the result");
        goto done;
    }
    out->len = strlen(out->document);
    out->write = srv_mono() - t1;
    out->end = SRV_FLIGHT_SUCCESSFUL;
    snprintf(out->message, sizeof out->message, "successful in %.3f s, %zu members (%zu flown "
             "now, %zu stored before)", out->wall, cj.n_members, flown, cj.n_stored);
done:
    for (size_t i = 0; i < cj.n_docs; i++) camp_doc_free(&cj.docs[i]);
    free(cj.docs);
    free(cj.stored);
    camp_doc_free(&whole);
    camp_free(&c);
}

/* ------------------------------------------------------------------------------------------ */
/* Tasks                                                                                        */
/* ------------------------------------------------------------------------------------------ */
/* Load (or reuse) the stored result of a job for figures and conversions. */
static int load_result(srv_exec *x, const char *id, int campaign, srv_outcome *out)
{
    if ((campaign ? (void *)x->cached_camp : (void *)x->cached) && strcmp(x->cached_id, id) == 0)
        return 0;
    fa_result_free(&x->cached);
    api_job_free(&x->cached_job);
    camp_doc_free(&x->cached_camp);
    x->cached_id[0] = '\0';
    char *text = NULL;
    size_t len = 0;
    int got = srv_store_result(x->store, id, &text, &len);
    if (got == -2) { /* dismissed or removed since the request was accepted */
        srv_outcome_fail(out, SRV_OUT_JOB_DISMISSED, "the job's results were deleted");
        return -1;
    }
    if (got != 0) {
        srv_outcome_fail(out, SRV_OUT_STORE_UNAVAILABLE, "%s", srv_store_error());
        return -1;
    }
    api_issues is;
    api_issues_init(&is);
    if (campaign) {
        int crc = camp_doc_parse(text, len, &x->cached_camp, &is);
        free(text);
        if (crc != FA_OK) {
            srv_outcome_fail(out, SRV_OUT_RESULT_UNREADABLE,
                             "the stored campaign result could not be read back: %s%s%.300s",
                             fa_strerror(crc), is.n ? ": " : "", is.n ? is.items[0].message : "");
            api_issues_free(&is);
            return -1;
        }
        api_issues_free(&is);
        snprintf(x->cached_id, sizeof x->cached_id, "%s", id);
        return 0;
    }
    fa_result *res = NULL;
    api_job *aj = NULL;
    int rc = api_result_parse(text, len, &res, &aj, &is);
    free(text);
    if (rc != FA_OK || !res) {
        srv_outcome_fail(out, SRV_OUT_RESULT_UNREADABLE,
                         "the stored result could not be read back: %s%s%.300s", fa_strerror(rc),
                         is.n ? ": " : "", is.n ? is.items[0].message : "");
        api_issues_free(&is);
        fa_result_free(&res);
        api_job_free(&aj);
        return -1;
    }
    api_issues_free(&is);
    x->cached = res;
    x->cached_job = aj;
    snprintf(x->cached_id, sizeof x->cached_id, "%s", id);
    return 0;
}

static void render_task(srv_exec *x, const srv_task *t, srv_outcome *out)
{
    fa_error err;
    memset(&err, 0, sizeof err);
    if (!x->render && render_ctx_create(&x->render, &err) != FA_OK) {
        srv_outcome_fail(out, SRV_OUT_RENDERER_UNAVAILABLE, "renderer unavailable: %s",
                         err.message);
        return;
    }
    unsigned char *png = NULL;
    size_t len = 0;
    int rc;
    if (t->campaign) {
        render_campaign rc_data;
        rc = camp_doc_plot(x->cached_camp, &rc_data);
        if (rc == FA_OK)
            rc = render_campaign_png(x->render, &rc_data, t->figure, &t->params, &png, &len, &err);
        else
            fa_error_set(&err, rc, "render", "out of memory");
        camp_plot_free(&rc_data);
    } else {
        rc = render_figure_png(x->render, x->cached, t->figure, &t->params, &png, &len, &err);
    }
    if (rc == FA_OK && png) {
        srv_figcache_put(x->figs, t->cache_key, png, len);
        srv_outcome_payload(out, SRV_OUT_OK, "image/png", (char *)png, len);
        out->cache_control = "private, max-age=3600";
        return;
    }
    free(png);
    const char *why = err.message[0] ? err.message : fa_strerror(rc);
    srv_outcome_fail(out, rc == FA_EINVAL ? SRV_OUT_BAD_FIGURE_PARAMETERS : SRV_OUT_RENDER_FAILED,
                     "%s", rc == FA_EINVAL && !err.message[0] ? "the figure cannot be drawn" : why);
    api_issues is;
    api_issues_init(&is);
    api_issues_add(&is, err.path[0] ? err.path : "figure", "%s", why);
    out->errors = api_issues_json(&is);
    api_issues_free(&is);
}

void srv_exec_task(srv_exec *x, const srv_task *t, srv_outcome *out)
{
    srv_outcome_init(out);
    if (load_result(x, t->job_id, t->campaign, out) != 0) return;
    if (t->kind == SRV_TASK_RENDER) {
        render_task(x, t, out);
        return;
    }
    if (t->campaign) { /* the member table (selections are refused at the route) */
        char *csv = camp_doc_csv(x->cached_camp);
        if (csv) srv_outcome_payload(out, SRV_OUT_OK, "text/csv; charset=utf-8", csv, strlen(csv));
        else srv_outcome_fail(out, SRV_OUT_NO_MEMORY, "the member table could not be written");
        return;
    }
    api_issues is;
    api_issues_init(&is);
    char *text = t->kind == SRV_TASK_CSV
                     ? api_result_csv(x->cached, t->variables, t->stride, &is)
                     : api_result_json_select(x->cached_job, x->cached, t->variables, t->stride, &is);
    if (text)
        srv_outcome_payload(out, SRV_OUT_OK,
                            t->kind == SRV_TASK_CSV ? "text/csv; charset=utf-8" : "application/json",
                            text, strlen(text));
    else if (is.n)
        srv_outcome_issues(out, SRV_OUT_BAD_PARAMETERS, &is);
    else
        srv_outcome_fail(out, SRV_OUT_NO_MEMORY, "the result could not be converted");
    api_issues_free(&is);
}
