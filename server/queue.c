/* Jobs in memory, the bounded job queue and the worker threads.
 *
 * Every job the daemon knows (from this run or loaded from the store) has a `job` record for
 * the life of the process: status info only, never the result text (that is in the store).
 * Queued jobs wait in a FIFO bounded by --queue-max; figure and conversion tasks wait in a
 * second, short FIFO that workers serve first, so a figure never waits behind queued flights
 * (it may still wait for a running one when every worker is busy).
 *
 * Each worker owns its flight state (the engine allocates per run from the worker's thread),
 * a render context created on its first figure, and a one-entry cache of the last result it
 * read back from the store.
 *
 * Lock: q->mu guards every job field, both FIFOs and the index.  It is never held while
 * calling the store, the engine, the renderer or MHD.
 */
#include "server.h"

#include <malloc.h>
#include <pthread.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

enum { WHY_NONE = 0, WHY_DISMISS = 1, WHY_SHUTDOWN = 2 };

/* How many figure/conversion tasks may wait before 503. */
#define TASKS_MAX 256
/* Seconds between progress writes to the store while a flight runs (API.md: at least every
 * second in the status info, which is read from memory; the store follows at this pace). */
#define STORE_PROGRESS_PERIOD 1.0

typedef struct job {
    srv_job_info info;
    atomic_int cancel;       /* read by the engine every step */
    int cancel_why;
    srv_request *waiter;     /* sync execution: the suspended request */
    struct job *qnext, *qprev;
    int queued;
    double store_progress_at;
    struct job *hnext;
} job;

typedef struct worker {
    srv_queue *q;
    pthread_t thread;
    int started;
    unsigned index;
    job *current;
    render_ctx *render;      /* lazily created on the first figure */
    char cached_id[37];      /* last result read back from the store */
    fa_result *cached;
    api_job *cached_job;
} worker;

struct srv_queue {
    const srv_config *cfg;
    srv_store *store;
    pthread_mutex_t mu;
    pthread_cond_t cv;
    int stopping;

    job **all;               /* creation order */
    size_t n_all, cap_all;
    job **buckets;           /* hash index by id */
    size_t n_buckets;

    job *head, *tail;        /* queued flights */
    size_t n_queued;
    srv_task *task_head, *task_tail;
    size_t n_tasks;

    worker *workers;
    size_t n_workers, busy;
    size_t by_status[SRV_NSTATUS];
};

/* ------------------------------------------------------------------------------------------ */
/* Index                                                                                        */
/* ------------------------------------------------------------------------------------------ */
static size_t hash_id(const char *id)
{
    size_t h = 1469598103934665603ull;
    for (const unsigned char *p = (const unsigned char *)id; *p; p++) {
        h ^= *p;
        h *= 1099511628211ull;
    }
    return h;
}

static job *find(srv_queue *q, const char *id)
{
    if (!q->n_buckets) return NULL;
    for (job *j = q->buckets[hash_id(id) & (q->n_buckets - 1)]; j; j = j->hnext)
        if (strcmp(j->info.id, id) == 0) return j;
    return NULL;
}

static int index_add(srv_queue *q, job *j)
{
    if (q->n_all == q->cap_all) {
        size_t ncap = q->cap_all ? q->cap_all * 2 : 1024;
        job **na = realloc(q->all, ncap * sizeof *na);
        if (!na) return -1;
        q->all = na;
        q->cap_all = ncap;
    }
    if (q->n_all + 1 > q->n_buckets) {
        size_t nb = q->n_buckets ? q->n_buckets * 2 : 1024;
        job **b = calloc(nb, sizeof *b);
        if (!b) return -1;
        for (size_t i = 0; i < q->n_buckets; i++) {
            for (job *e = q->buckets[i], *nx; e; e = nx) {
                nx = e->hnext;
                size_t k = hash_id(e->info.id) & (nb - 1);
                e->hnext = b[k];
                b[k] = e;
            }
        }
        free(q->buckets);
        q->buckets = b;
        q->n_buckets = nb;
    }
    size_t k = hash_id(j->info.id) & (q->n_buckets - 1);
    j->hnext = q->buckets[k];
    q->buckets[k] = j;
    q->all[q->n_all++] = j;
    q->by_status[j->info.status]++;
    return 0;
}

static void set_status(srv_queue *q, job *j, srv_status s)
{
    q->by_status[j->info.status]--;
    j->info.status = s;
    q->by_status[s]++;
}

static void fifo_push(srv_queue *q, job *j)
{
    j->qnext = NULL;
    j->qprev = q->tail;
    if (q->tail) q->tail->qnext = j; else q->head = j;
    q->tail = j;
    j->queued = 1;
    q->n_queued++;
}

static void fifo_remove(srv_queue *q, job *j)
{
    if (!j->queued) return;
    if (j->qprev) j->qprev->qnext = j->qnext; else q->head = j->qnext;
    if (j->qnext) j->qnext->qprev = j->qprev; else q->tail = j->qprev;
    j->qnext = j->qprev = NULL;
    j->queued = 0;
    q->n_queued--;
}

static job *job_new(const char *id, double created)
{
    job *j = calloc(1, sizeof *j);
    if (!j) return NULL;
    snprintf(j->info.id, sizeof j->info.id, "%s", id);
    j->info.status = SRV_ACCEPTED;
    j->info.created = created;
    j->info.updated = created;
    snprintf(j->info.message, sizeof j->info.message, "queued");
    return j;
}

/* ------------------------------------------------------------------------------------------ */
/* Figure cache: LRU bounded in bytes.                                                          */
/* ------------------------------------------------------------------------------------------ */
typedef struct fig {
    char key[128];
    char *png;
    size_t len;
    struct fig *prev, *next;
} fig;

static struct {
    pthread_mutex_t mu;
    fig *head, *tail;
    size_t bytes, budget;
} figcache = {PTHREAD_MUTEX_INITIALIZER, NULL, NULL, 0, 0};

static void fig_unlink(fig *f)
{
    if (f->prev) f->prev->next = f->next; else figcache.head = f->next;
    if (f->next) f->next->prev = f->prev; else figcache.tail = f->prev;
    f->prev = f->next = NULL;
}

static void fig_front(fig *f)
{
    f->prev = NULL;
    f->next = figcache.head;
    if (figcache.head) figcache.head->prev = f; else figcache.tail = f;
    figcache.head = f;
}

int srv_figcache_get(const char *key, char **png, size_t *len)
{
    int ret = -1;
    pthread_mutex_lock(&figcache.mu);
    for (fig *f = figcache.head; f; f = f->next) {
        if (strcmp(f->key, key) == 0) {
            char *copy = malloc(f->len ? f->len : 1);
            if (copy) {
                memcpy(copy, f->png, f->len);
                *png = copy;
                *len = f->len;
                fig_unlink(f);
                fig_front(f);
                ret = 0;
            }
            break;
        }
    }
    pthread_mutex_unlock(&figcache.mu);
    return ret;
}

static void figcache_put(const char *key, const unsigned char *png, size_t len)
{
    if (len > figcache.budget / 4) return; /* one figure never evicts most of the cache */
    fig *f = calloc(1, sizeof *f);
    if (!f) return;
    f->png = malloc(len ? len : 1);
    if (!f->png) { free(f); return; }
    memcpy(f->png, png, len);
    f->len = len;
    snprintf(f->key, sizeof f->key, "%s", key);
    pthread_mutex_lock(&figcache.mu);
    for (fig *e = figcache.head; e; e = e->next) {
        if (strcmp(e->key, key) == 0) { /* a twin rendered meanwhile */
            pthread_mutex_unlock(&figcache.mu);
            free(f->png);
            free(f);
            return;
        }
    }
    fig_front(f);
    figcache.bytes += len;
    while (figcache.bytes > figcache.budget && figcache.tail) {
        fig *old = figcache.tail;
        fig_unlink(old);
        figcache.bytes -= old->len;
        free(old->png);
        free(old);
    }
    pthread_mutex_unlock(&figcache.mu);
}

static void figcache_clear(void)
{
    pthread_mutex_lock(&figcache.mu);
    for (fig *f = figcache.head, *nx; f; f = nx) {
        nx = f->next;
        free(f->png);
        free(f);
    }
    figcache.head = figcache.tail = NULL;
    figcache.bytes = 0;
    pthread_mutex_unlock(&figcache.mu);
}

/* ------------------------------------------------------------------------------------------ */
/* Replies to suspended requests                                                                */
/* ------------------------------------------------------------------------------------------ */
static void problem_job(srv_reply *r, unsigned status, const char *type, const char *title,
                        const char *detail)
{
    srv_reply_problem(r, status, type, title, detail, NULL);
}

static void answer(srv_request *rq) { srv_req_resume(rq); }

static void answer_shutdown(srv_request *rq)
{
    srv_reply *r = srv_req_reply(rq);
    srv_reply_clear(r);
    problem_job(r, 503, "shutting-down", "Service shutting down",
                "the daemon is shutting down; the job stays queued and runs after a restart");
    srv_reply_header(r, "Retry-After", "5");
    answer(rq);
}

/* ------------------------------------------------------------------------------------------ */
/* Workers                                                                                      */
/* ------------------------------------------------------------------------------------------ */
static void on_progress(double t, double t_final, void *ud)
{
    worker *w = ud;
    srv_queue *q = w->q;
    double pct = t_final > 0 ? 100.0 * t / t_final : 0.0;
    if (!(pct >= 0)) pct = 0;
    if (pct > 100) pct = 100;
    double now = srv_now();
    int write = 0;
    char id[37];
    pthread_mutex_lock(&q->mu);
    job *j = w->current;
    if (j && j->info.status == SRV_RUNNING) {
        j->info.progress = pct;
        j->info.updated = now;
        if (now - j->store_progress_at >= STORE_PROGRESS_PERIOD) {
            j->store_progress_at = now;
            write = 1;
            memcpy(id, j->info.id, sizeof id);
        }
    }
    pthread_mutex_unlock(&q->mu);
    if (write) srv_store_progress(q->store, id, pct, now);
}

/* Load (or reuse) the stored result of a job for figures and conversions. */
static int load_result(worker *w, const char *id, srv_reply *r)
{
    if (w->cached && strcmp(w->cached_id, id) == 0) return 0;
    fa_result_free(&w->cached);
    api_job_free(&w->cached_job);
    w->cached_id[0] = '\0';
    char *text = NULL;
    size_t len = 0;
    int got = srv_store_result(w->q->store, id, &text, &len);
    if (got == -2) { /* dismissed (results deleted) since the request was accepted */
        problem_job(r, 410, "job-dismissed", "Job dismissed", "the job's results were deleted");
        return -1;
    }
    if (got != 0) {
        problem_job(r, 503, "store-unavailable", "Job store unavailable", srv_store_error());
        return -1;
    }
    api_issues is;
    api_issues_init(&is);
    fa_result *res = NULL;
    api_job *aj = NULL;
    int rc = api_result_parse(text, len, &res, &aj, &is);
    free(text);
    if (rc != FA_OK || !res) {
        char detail[512];
        snprintf(detail, sizeof detail, "the stored result could not be read back: %s%s%s",
                 fa_strerror(rc), is.n ? ": " : "", is.n ? is.items[0].message : "");
        api_issues_free(&is);
        fa_result_free(&res);
        api_job_free(&aj);
        problem_job(r, 500, "result-unreadable", "Stored result unreadable", detail);
        return -1;
    }
    api_issues_free(&is);
    w->cached = res;
    w->cached_job = aj;
    snprintf(w->cached_id, sizeof w->cached_id, "%s", id);
    return 0;
}

static void run_task(worker *w, srv_task *t)
{
    srv_reply *r = srv_req_reply(t->rq);
    srv_reply_clear(r);
    if (load_result(w, t->job_id, r) != 0) goto done;
    if (t->kind == SRV_TASK_RENDER) {
        fa_error err;
        memset(&err, 0, sizeof err);
        if (!w->render && render_ctx_create(&w->render, &err) != FA_OK) {
            char detail[600];
            snprintf(detail, sizeof detail, "renderer unavailable: %s", err.message);
            problem_job(r, 500, "renderer-unavailable", "Renderer unavailable", detail);
            goto done;
        }
        unsigned char *png = NULL;
        size_t len = 0;
        int rc = render_figure_png(w->render, w->cached, t->figure, &t->params, &png, &len,
                                   &err);
        if (rc == FA_OK && png) {
            figcache_put(t->cache_key, png, len);
            srv_reply_set(r, 200, "image/png", (char *)png, len);
            srv_reply_header(r, "Cache-Control", "private, max-age=3600");
        } else {
            free(png);
            cJSON *arr = cJSON_CreateArray();
            cJSON *e = cJSON_CreateObject();
            cJSON_AddStringToObject(e, "path", err.path[0] ? err.path : "figure");
            cJSON_AddStringToObject(e, "message", err.message[0] ? err.message : fa_strerror(rc));
            cJSON_AddItemToArray(arr, e);
            char *errs = cJSON_PrintUnformatted(arr);
            cJSON_Delete(arr);
            if (rc == FA_EINVAL)
                srv_reply_problem(r, 400, "bad-figure-parameters", "Bad figure parameters",
                                  err.message[0] ? err.message : "the figure cannot be drawn",
                                  errs);
            else
                srv_reply_problem(r, 500, "render-failed", "Rendering failed",
                                  err.message[0] ? err.message : fa_strerror(rc), errs);
            free(errs);
        }
    } else {
        api_issues is;
        api_issues_init(&is);
        char *out;
        if (t->kind == SRV_TASK_CSV)
            out = api_result_csv(w->cached, t->variables, t->stride, &is);
        else
            out = api_result_json_select(w->cached_job, w->cached, t->variables, t->stride, &is);
        if (out) {
            srv_reply_set(r, 200,
                          t->kind == SRV_TASK_CSV ? "text/csv; charset=utf-8" : "application/json",
                          out, strlen(out));
        } else if (is.n) {
            srv_reply_issues(r, 400, "bad-parameters", "Bad result selection", &is);
        } else {
            problem_job(r, 500, "no-memory", "Out of memory", "the result could not be converted");
        }
        api_issues_free(&is);
    }
done:
    answer(t->rq);
    t->rq = NULL;
}

static void log_state(const job *j, const char *extra)
{
    srv_log("job %s %s%s%s", j->info.id, srv_status_name(j->info.status), extra ? " " : "",
            extra ? extra : "");
}

/* Fly job j: its spec is read back from the store and parsed here, on the worker, so a
 * queued job costs no memory beyond its status record (and a restored job runs exactly like
 * a fresh one). */
static void run_flight(worker *w, job *j)
{
    srv_queue *q = w->q;
    api_job *aj = NULL;
    char id[37];
    memcpy(id, j->info.id, sizeof id);
    srv_store_running(q->store, id, j->info.started);

    char failure[512] = "";
    {
        char *text = NULL;
        size_t len = 0;
        if (srv_store_spec(q->store, id, &text, &len) != 0) {
            snprintf(failure, sizeof failure, "%s", srv_store_error());
        } else {
            api_issues is;
            api_issues_init(&is);
            if (api_job_parse(text, len, &aj, &is) != FA_OK)
                snprintf(failure, sizeof failure, "the stored spec is no longer valid: %.100s: %.300s",
                         is.n ? is.items[0].path : "", is.n ? is.items[0].message : "");
            api_issues_free(&is);
        }
        free(text);
    }

    fa_result *res = NULL;
    int rc = FA_EINVAL;
    double t0 = srv_mono(), wall = 0;
    if (aj) {
        fa_run_opts o;
        memset(&o, 0, sizeof o);
        o.progress = on_progress;
        o.progress_ud = w;
        o.cancel = &j->cancel;
        fa_error err;
        memset(&err, 0, sizeof err);
        rc = fa_flight_run(api_job_spec(aj), &o, &res, &err);
        wall = srv_mono() - t0;
        if (res) res->wall_seconds = wall;
        if (rc < 0 && !failure[0]) {
            const char *why = res && res->reason[0] ? res->reason
                              : err.message[0]      ? err.message
                                                    : fa_strerror(rc);
            if (err.path[0] && !(res && res->reason[0]))
                snprintf(failure, sizeof failure, "%.100s: %.390s", err.path, why);
            else
                snprintf(failure, sizeof failure, "%s", why);
        }
    }
    if (res) rc = res->status; /* as the CLI: the result's status decides */
    int cancelled = rc == FA_CANCELLED;

    pthread_mutex_lock(&q->mu);
    int why = j->cancel_why;
    int dismissed = j->info.status == SRV_DISMISSED;
    pthread_mutex_unlock(&q->mu);

    if (dismissed) {
        /* DELETE already set the status (memory and store); the flight's output is dropped */
        srv_log("job %s flight stopped after dismissal (%.3f s)", id, wall);
    } else if (cancelled && why == WHY_SHUTDOWN) {
        srv_store_requeue(q->store, id, srv_now());
        pthread_mutex_lock(&q->mu);
        set_status(q, j, SRV_ACCEPTED);
        j->info.started = 0;
        j->info.progress = 0;
        j->info.updated = srv_now();
        snprintf(j->info.message, sizeof j->info.message, "queued (requeued at shutdown)");
        srv_request *wt = j->waiter;
        j->waiter = NULL;
        log_state(j, "(requeued at shutdown)");
        pthread_mutex_unlock(&q->mu);
        if (wt) answer_shutdown(wt);
    } else if (!failure[0] && (rc == FA_OK || rc == FA_REACHED_END) && res) {
        double tj = srv_mono();
        char *json = api_result_json(aj, res);
        double ts = srv_mono();
        char msg[256];
        snprintf(msg, sizeof msg, "successful in %.3f s, %zu samples%s", wall, res->n_out,
                 res->n_warnings ? ", with warnings" : "");
        int gone = 0;
        double fin = srv_now();
        int st = json ? srv_store_succeed(q->store, id, fin, msg, json, strlen(json), &gone) : -1;
        double te = srv_mono();
        pthread_mutex_lock(&q->mu);
        srv_request *wt = NULL;
        if (j->info.status == SRV_DISMISSED || gone) {
            if (j->info.status != SRV_DISMISSED) set_status(q, j, SRV_DISMISSED);
        } else if (st == 0) {
            set_status(q, j, SRV_SUCCESSFUL);
            j->info.finished = fin;
            j->info.updated = fin;
            j->info.progress = 100;
            snprintf(j->info.message, sizeof j->info.message, "%s", msg);
            char extra[128];
            snprintf(extra, sizeof extra, "(flight %.3f s, result %.3f s, store %.3f s)", wall,
                     ts - tj, te - ts);
            log_state(j, extra);
            wt = j->waiter;
            j->waiter = NULL;
        } else {
            /* The result could not be stored: the store still says accepted/running, so the
             * job runs again after a restart; here it is failed with the reason. */
            set_status(q, j, SRV_FAILED);
            j->info.finished = fin;
            j->info.updated = fin;
            snprintf(j->info.message, sizeof j->info.message, "%s",
                     json ? srv_store_error() : "out of memory writing the result");
            log_state(j, j->info.message);
            wt = j->waiter;
            j->waiter = NULL;
        }
        pthread_mutex_unlock(&q->mu);
        srv_metrics_job_duration(wall);
        if (wt) {
            srv_reply *r = srv_req_reply(wt);
            srv_reply_clear(r);
            if (st == 0 && json) {
                srv_reply_set(r, 200, "application/json", json, strlen(json));
                json = NULL;
            } else {
                problem_job(r, 503, "store-unavailable", "Job store unavailable",
                            json ? srv_store_error() : "out of memory writing the result");
            }
            answer(wt);
        }
        free(json);
    } else {
        double fin = srv_now();
        if (!failure[0]) snprintf(failure, sizeof failure, "%s", fa_strerror(rc));
        /* A flight that failed numerically keeps its partial history (up to the last
         * accepted step) as its result document, like the CLI writes it. */
        int partial = 0;
        if (res && res->n_out > 0 && aj) {
            char *json = api_result_json(aj, res);
            if (json && srv_store_fail_result(q->store, id, fin, failure, json, strlen(json)) == 0)
                partial = 1;
            free(json);
        }
        if (!partial) srv_store_fail(q->store, id, fin, failure);
        pthread_mutex_lock(&q->mu);
        srv_request *wt = NULL;
        if (j->info.status != SRV_DISMISSED) {
            j->info.has_result = partial;
            set_status(q, j, SRV_FAILED);
            j->info.finished = fin;
            j->info.updated = fin;
            snprintf(j->info.message, sizeof j->info.message, "%s", failure);
            log_state(j, failure);
            wt = j->waiter;
            j->waiter = NULL;
        }
        pthread_mutex_unlock(&q->mu);
        srv_metrics_job_duration(wall);
        if (wt) {
            srv_reply *r = srv_req_reply(wt);
            srv_reply_clear(r);
            char detail[700];
            snprintf(detail, sizeof detail, "%s%s", failure,
                     partial ? "; the partial history up to the failure is at /jobs/{id}/results"
                             : "");
            problem_job(r, 422, "flight-failed", "The flight failed", detail);
            answer(wt);
        }
    }
    fa_result_free(&res);
    api_job_free(&aj);
    malloc_trim(0); /* give the flight's arrays back: RSS stays flat across many jobs */
    srv_store_checkpoint(q->store);
}

static void *worker_main(void *arg)
{
    worker *w = arg;
    srv_queue *q = w->q;
    /* Flights are batch work (--worker-nice, Linux: per thread): an MHD thread with a request
     * to answer gets the core at once (nice 19: weight 15 against 1024), so submission latency
     * does not depend on how busy the workers are; idle cores still go to the flights. */
    if (q->cfg->worker_nice &&
        setpriority(PRIO_PROCESS, (id_t)syscall(SYS_gettid), q->cfg->worker_nice) != 0)
        srv_log("worker %u: cannot set nice %d (running at the daemon's priority)", w->index,
                q->cfg->worker_nice);
    pthread_mutex_lock(&q->mu);
    for (;;) {
        while (!q->stopping && !q->task_head && !q->head) pthread_cond_wait(&q->cv, &q->mu);
        if (q->stopping) break;
        if (q->task_head) {
            srv_task *t = q->task_head;
            q->task_head = t->next;
            if (!q->task_head) q->task_tail = NULL;
            q->n_tasks--;
            q->busy++;
            pthread_mutex_unlock(&q->mu);
            run_task(w, t);
            srv_task_free(t);
            pthread_mutex_lock(&q->mu);
            q->busy--;
            continue;
        }
        job *j = q->head;
        fifo_remove(q, j);
        set_status(q, j, SRV_RUNNING);
        j->info.started = srv_now();
        j->info.updated = j->info.started;
        j->info.progress = 0;
        j->store_progress_at = j->info.started;
        snprintf(j->info.message, sizeof j->info.message, "running");
        atomic_store_explicit(&j->cancel, 0, memory_order_relaxed);
        j->cancel_why = WHY_NONE;
        w->current = j;
        q->busy++;
        char extra[32];
        snprintf(extra, sizeof extra, "(worker %u)", w->index);
        log_state(j, extra);
        pthread_mutex_unlock(&q->mu);
        run_flight(w, j);
        pthread_mutex_lock(&q->mu);
        w->current = NULL;
        q->busy--;
    }
    pthread_mutex_unlock(&q->mu);
    fa_result_free(&w->cached);
    api_job_free(&w->cached_job);
    render_ctx_free(&w->render);
    return NULL;
}

/* ------------------------------------------------------------------------------------------ */
/* Public API                                                                                   */
/* ------------------------------------------------------------------------------------------ */
int srv_queue_create(const srv_config *cfg, srv_store *store, srv_queue **out)
{
    srv_queue *q = calloc(1, sizeof *q);
    if (!q) return -1;
    q->cfg = cfg;
    q->store = store;
    pthread_mutex_init(&q->mu, NULL);
    pthread_cond_init(&q->cv, NULL);
    q->n_workers = cfg->workers ? cfg->workers : 1;
    q->workers = calloc(q->n_workers, sizeof *q->workers);
    if (!q->workers) {
        srv_queue_free(&q);
        return -1;
    }
    figcache.budget = cfg->figure_cache_bytes;
    *out = q;
    return 0;
}

typedef struct {
    srv_queue *q;
    size_t requeued;
    char (*running)[37];
    size_t n_running, cap_running;
    int oom;
} restore_ctx;

static int restore_row(const srv_job_row *row, void *ud)
{
    restore_ctx *rc = ud;
    srv_queue *q = rc->q;
    if (!srv_uuid_valid(row->id)) return 0;
    job *j = job_new(row->id, row->created);
    if (!j) { rc->oom = 1; return 1; }
    j->info.started = row->started;
    j->info.finished = row->finished;
    j->info.updated = row->updated;
    j->info.progress = row->progress;
    snprintf(j->info.message, sizeof j->info.message, "%s", row->message);
    snprintf(j->info.name, sizeof j->info.name, "%s", row->name);
    j->info.has_result = row->has_result;
    srv_status st = row->status;
    if (st == SRV_RUNNING) {
        if (rc->n_running == rc->cap_running) {
            size_t nc = rc->cap_running ? rc->cap_running * 2 : 16;
            void *nr = realloc(rc->running, nc * sizeof *rc->running);
            if (!nr) { free(j); rc->oom = 1; return 1; }
            rc->running = nr;
            rc->cap_running = nc;
        }
        memcpy(rc->running[rc->n_running++], row->id, 37);
    }
    if (st == SRV_RUNNING || st == SRV_ACCEPTED) {
        j->info.status = SRV_ACCEPTED;
        j->info.started = 0;
        j->info.progress = 0;
        snprintf(j->info.message, sizeof j->info.message, "queued (restored at start-up)");
    } else {
        j->info.status = st;
    }
    pthread_mutex_lock(&q->mu);
    if (index_add(q, j) != 0) {
        pthread_mutex_unlock(&q->mu);
        free(j);
        rc->oom = 1;
        return 1;
    }
    if (j->info.status == SRV_ACCEPTED) {
        fifo_push(q, j);
        rc->requeued++;
    }
    pthread_mutex_unlock(&q->mu);
    return 0;
}

int srv_queue_restore(srv_queue *q, size_t *requeued)
{
    restore_ctx rc;
    memset(&rc, 0, sizeof rc);
    rc.q = q;
    int ret = srv_store_load(q->store, restore_row, &rc);
    for (size_t i = 0; i < rc.n_running; i++) srv_store_requeue(q->store, rc.running[i], srv_now());
    free(rc.running);
    if (requeued) *requeued = rc.requeued;
    return (ret != 0 || rc.oom) ? -1 : 0;
}

int srv_queue_start(srv_queue *q)
{
    for (size_t i = 0; i < q->n_workers; i++) {
        worker *w = &q->workers[i];
        w->q = q;
        w->index = (unsigned)i;
        if (pthread_create(&w->thread, NULL, worker_main, w) != 0) return -1;
        w->started = 1;
    }
    return 0;
}

void srv_queue_shutdown(srv_queue *q)
{
    pthread_mutex_lock(&q->mu);
    q->stopping = 1;
    for (size_t i = 0; i < q->n_workers; i++) {
        job *j = q->workers[i].current;
        if (j && j->info.status == SRV_RUNNING) {
            j->cancel_why = WHY_SHUTDOWN;
            atomic_store_explicit(&j->cancel, 1, memory_order_release);
        }
    }
    pthread_cond_broadcast(&q->cv);
    pthread_mutex_unlock(&q->mu);
    for (size_t i = 0; i < q->n_workers; i++) {
        if (q->workers[i].started) pthread_join(q->workers[i].thread, NULL);
        q->workers[i].started = 0;
    }
    /* Nobody will serve what is still waiting: answer it (the jobs stay queued). */
    pthread_mutex_lock(&q->mu);
    srv_task *tasks = q->task_head;
    q->task_head = q->task_tail = NULL;
    q->n_tasks = 0;
    size_t n_wait = 0;
    for (job *j = q->head; j; j = j->qnext)
        if (j->waiter) n_wait++;
    srv_request **waiters = n_wait ? calloc(n_wait, sizeof *waiters) : NULL;
    size_t k = 0;
    for (job *j = q->head; j; j = j->qnext) {
        if (j->waiter && waiters) waiters[k++] = j->waiter;
        if (waiters) j->waiter = NULL;
    }
    pthread_mutex_unlock(&q->mu);
    for (size_t i = 0; i < k; i++) answer_shutdown(waiters[i]);
    free(waiters);
    while (tasks) {
        srv_task *nx = tasks->next;
        if (tasks->rq) answer_shutdown(tasks->rq);
        tasks->rq = NULL;
        srv_task_free(tasks);
        tasks = nx;
    }
}

void srv_queue_free(srv_queue **pp)
{
    if (!pp || !*pp) return;
    srv_queue *q = *pp;
    for (size_t i = 0; i < q->n_all; i++) free(q->all[i]);
    free(q->all);
    free(q->buckets);
    free(q->workers);
    pthread_mutex_destroy(&q->mu);
    pthread_cond_destroy(&q->cv);
    figcache_clear();
    free(q);
    *pp = NULL;
}

srv_submit_result srv_queue_submit(srv_queue *q, const char *spec_text, const char *name,
                                   srv_request *waiter, srv_job_info *info)
{
    char id[37];
    if (srv_uuid_v4(id) != 0) return SRV_SUBMIT_NOMEM;
    /* A cheap early refusal before touching the store (rechecked below). */
    pthread_mutex_lock(&q->mu);
    int closed = q->stopping, full = q->n_queued >= q->cfg->queue_max;
    pthread_mutex_unlock(&q->mu);
    if (closed || full) return closed ? SRV_SUBMIT_CLOSED : SRV_SUBMIT_FULL;
    double created = srv_now();
    job *j = job_new(id, created);
    if (!j) return SRV_SUBMIT_NOMEM;
    j->waiter = waiter;
    snprintf(j->info.name, sizeof j->info.name, "%s", name ? name : "");
    if (srv_store_insert(q->store, id, spec_text, j->info.name, created) != 0) {
        free(j);
        return SRV_SUBMIT_STORE;
    }
    pthread_mutex_lock(&q->mu);
    if (index_add(q, j) != 0) {
        pthread_mutex_unlock(&q->mu);
        srv_store_dismiss(q->store, id, srv_now(), "out of memory at submission");
        free(j);
        return SRV_SUBMIT_NOMEM;
    }
    /* Past the early check another submission may have filled the queue; the job is already
     * stored, so it is queued all the same (the bound is exceeded by at most the number of
     * MHD threads). */
    fifo_push(q, j);
    *info = j->info;
    log_state(j, NULL);
    pthread_cond_signal(&q->cv);
    pthread_mutex_unlock(&q->mu);
    return SRV_SUBMIT_OK;
}

int srv_queue_info(srv_queue *q, const char *id, srv_job_info *info)
{
    pthread_mutex_lock(&q->mu);
    job *j = find(q, id);
    if (j) *info = j->info;
    pthread_mutex_unlock(&q->mu);
    return j ? 0 : -1;
}

size_t srv_queue_list(srv_queue *q, unsigned status_mask, size_t limit, srv_job_info **out)
{
    *out = NULL;
    pthread_mutex_lock(&q->mu);
    size_t n = 0;
    for (size_t i = q->n_all; i-- > 0 && n < limit;)
        if (status_mask & (1u << q->all[i]->info.status)) n++;
    srv_job_info *arr = n ? malloc(n * sizeof *arr) : NULL;
    size_t k = 0;
    if (arr)
        for (size_t i = q->n_all; i-- > 0 && k < n;)
            if (status_mask & (1u << q->all[i]->info.status)) arr[k++] = q->all[i]->info;
    pthread_mutex_unlock(&q->mu);
    *out = arr;
    return arr ? k : 0;
}

int srv_queue_dismiss(srv_queue *q, const char *id, srv_job_info *info)
{
    pthread_mutex_lock(&q->mu);
    job *j = find(q, id);
    if (!j) {
        pthread_mutex_unlock(&q->mu);
        return -1;
    }
    srv_status was = j->info.status;
    if (was == SRV_DISMISSED) {
        *info = j->info;
        pthread_mutex_unlock(&q->mu);
        return 0;
    }
    double now = srv_now();
    srv_request *wt = j->waiter;
    j->waiter = NULL;
    const char *msg;
    switch (was) {
    case SRV_ACCEPTED:
        fifo_remove(q, j);
        msg = "dismissed before it ran";
        break;
    case SRV_RUNNING:
        j->cancel_why = WHY_DISMISS;
        atomic_store_explicit(&j->cancel, 1, memory_order_release); /* the engine stops at its next step */
        msg = "dismissed while running";
        break;
    default:
        msg = "dismissed; its results were deleted";
        break;
    }
    set_status(q, j, SRV_DISMISSED);
    j->info.finished = now;
    j->info.updated = now;
    snprintf(j->info.message, sizeof j->info.message, "%s", msg);
    *info = j->info;
    log_state(j, msg);
    pthread_mutex_unlock(&q->mu);
    if (wt) {
        srv_reply *r = srv_req_reply(wt);
        srv_reply_clear(r);
        problem_job(r, 410, "job-dismissed", "Job dismissed",
                    "the job was dismissed (DELETE) before it finished");
        answer(wt);
    }
    return srv_store_dismiss(q->store, id, now, msg) == 0 ? 0 : -2;
}

srv_submit_result srv_queue_task(srv_queue *q, srv_task *t)
{
    pthread_mutex_lock(&q->mu);
    if (q->stopping || q->n_tasks >= TASKS_MAX) {
        int closed = q->stopping;
        pthread_mutex_unlock(&q->mu);
        return closed ? SRV_SUBMIT_CLOSED : SRV_SUBMIT_FULL;
    }
    t->next = NULL;
    if (q->task_tail) q->task_tail->next = t; else q->task_head = t;
    q->task_tail = t;
    q->n_tasks++;
    pthread_cond_signal(&q->cv);
    pthread_mutex_unlock(&q->mu);
    return SRV_SUBMIT_OK;
}

void srv_task_free(srv_task *t)
{
    if (!t) return;
    free(t->variables);
    free(t);
}

void srv_queue_stats_get(srv_queue *q, srv_queue_stats *st)
{
    pthread_mutex_lock(&q->mu);
    st->workers = q->n_workers;
    st->busy = q->busy;
    st->queued = q->n_queued;
    st->tasks = q->n_tasks;
    st->queue_max = q->cfg->queue_max;
    memcpy(st->by_status, q->by_status, sizeof st->by_status);
    pthread_mutex_unlock(&q->mu);
}
