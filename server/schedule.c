/* Jobs in memory, the bounded queues, the worker threads, status and retention.
 *
 * Every job the daemon knows (from this run or loaded from the store) has a `job` record until
 * the retention policy removes it: status info only, never the spec or the result text (those
 * are in the store).  Queued flights wait in a FIFO bounded by --queue-max and run on the
 * --workers flight threads, niced (--worker-nice) below the daemon's own priority.  Figure and
 * conversion tasks wait in a second, short FIFO served by their own --task-threads at the
 * daemon's priority: a client waiting for a figure never waits behind a flight, nor for a
 * niced thread to get the CPU on a busy machine.
 *
 * The housekeeper thread (at the daemon's priority) stops flights at the run-time limit,
 * confirms running jobs' status every second, applies the retention policy (oldest finished
 * first; never a queued or running job), checkpoints the write-ahead logs after every job and
 * empties them when the daemon is idle.
 *
 * Lock: q->mu guards every job field, both FIFOs, the index and the finished list.  It is never
 * held while calling the store, the engine, the renderer or the deliver function.
 */
#include "jobs.h"

#include <errno.h>
#include <malloc.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

/* How many figure/conversion tasks may wait before BUSY. */
#define TASKS_MAX 256
/* Seconds between progress writes to the store while a flight runs (API.md: at least every
 * second in the status info, which is read from memory; the store follows at this pace). */
#define STORE_PROGRESS_PERIOD 1.0
/* The housekeeper's period (the run-time limit is enforced to within it). */
#define KEEPER_PERIOD 0.25
/* Seconds of idleness before the write-ahead logs are emptied. */
#define IDLE_TRUNCATE_AFTER 1.0

typedef srv_jobrec job;

typedef struct worker {
    srv_sched *q;
    pthread_t thread;
    int started;
    unsigned index;
    int tasks;                  /* 1: a task thread, 0: a flight worker */
    job *current;
    srv_exec *exec;
} worker;

struct srv_sched {
    const srv_config *cfg;
    srv_store *store;
    srv_figcache *figs;
    srv_deliver_fn deliver;
    pthread_mutex_t mu;
    pthread_cond_t cv, tcv, kcv; /* flights, tasks, housekeeper */
    int stopping;

    srv_jobs jobs;              /* the index, the queue of flights, the finished list */
    srv_task *task_head, *task_tail;
    size_t n_tasks;

    worker *workers;            /* flight workers, then task threads */
    size_t n_workers, n_taskers, busy, tasks_busy;
    pthread_t keeper;
    int keeper_started;
    int dirty;                  /* written since the last truncating checkpoint */
    int ckpt;                   /* a job ended since the last passive checkpoint */
    double last_busy;
    int base_nice;
};

static void log_state(const job *j, const char *extra)
{
    srv_log("job %s %s%s%s", j->info.id, srv_status_name(j->info.status), extra ? " " : "",
            extra ? extra : "");
}

static void deliver(srv_sched *q, void *waiter, srv_outcome *o)
{
    if (waiter) q->deliver(waiter, o);
    else srv_outcome_clear(o);
}

static void deliver_shutdown(srv_sched *q, void *waiter)
{
    srv_outcome o;
    srv_outcome_init(&o);
    srv_outcome_fail(&o, SRV_OUT_SHUTTING_DOWN,
                     "the daemon is shutting down; the job stays queued and runs after a restart");
    deliver(q, waiter, &o);
}

/* ------------------------------------------------------------------------------------------ */
/* Flights                                                                                      */
/* ------------------------------------------------------------------------------------------ */
static void on_progress(double t, double t_final, void *ud)
{
    worker *w = ud;
    srv_sched *q = w->q;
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

/* A campaign's members: the status info follows every member; the store at most every
 * STORE_PROGRESS_PERIOD (the members themselves are stored as they finish); the run-time
 * limit counts from the last member that finished. */
static void on_members(size_t done, size_t total, void *ud)
{
    worker *w = ud;
    srv_sched *q = w->q;
    double now = srv_now(), pct = total ? 100.0 * (double)done / (double)total : 100.0;
    int write = 0;
    char id[37];
    pthread_mutex_lock(&q->mu);
    job *j = w->current;
    if (j && j->info.status == SRV_RUNNING) {
        j->info.members_done = done;
        j->info.members_total = total;
        j->info.progress = pct;
        j->info.updated = now;
        j->run_started = srv_mono();
        if (now - j->store_progress_at >= STORE_PROGRESS_PERIOD || done == total) {
            j->store_progress_at = now;
            write = 1;
            memcpy(id, j->info.id, sizeof id);
        }
    }
    pthread_mutex_unlock(&q->mu);
    if (write) srv_store_members_progress(q->store, id, done, pct, now);
}

/* A flight stopped at the run-time limit keeps its history (it is failed with a reason); one
 * stopped by DELETE or shutdown does not. */
static int keep_if_timed_out(void *ud)
{
    worker *w = ud;
    pthread_mutex_lock(&w->q->mu);
    int keep = w->current && w->current->cancel_why == SRV_WHY_TIMEOUT;
    pthread_mutex_unlock(&w->q->mu);
    return keep;
}

/* Record the flight's end (memory and store) and answer its waiter. */
static void record_flight(worker *w, job *j, srv_flight *f)
{
    srv_sched *q = w->q;
    char id[37];
    memcpy(id, j->info.id, sizeof id);
    pthread_mutex_lock(&q->mu);
    int why = j->cancel_why;
    int dismissed = j->info.status == SRV_DISMISSED;
    pthread_mutex_unlock(&q->mu);
    srv_outcome o;
    srv_outcome_init(&o);

    if (dismissed) { /* DELETE already set the status (memory and store) and answered */
        srv_log("job %s flight stopped after dismissal (%.3f s)", id, f->wall);
        /* a campaign member that finished while DELETE cleared its members */
        if (j->info.campaign) srv_store_members_clear(q->store, id);
        return;
    }
    if (f->end == SRV_FLIGHT_CANCELLED && why == SRV_WHY_SHUTDOWN) {
        srv_store_requeue(q->store, id, srv_now());
        pthread_mutex_lock(&q->mu);
        srv_jobs_set_status(&q->jobs, j, SRV_ACCEPTED);
        j->info.started = 0;
        j->info.progress = 0;
        j->info.updated = srv_now();
        snprintf(j->info.message, sizeof j->info.message, "queued (requeued at shutdown)");
        void *wt = j->waiter;
        j->waiter = NULL;
        log_state(j, "(requeued at shutdown)");
        pthread_mutex_unlock(&q->mu);
        if (wt) deliver_shutdown(q, wt);
        return;
    }
    if (f->end == SRV_FLIGHT_CANCELLED && j->info.campaign) /* the run-time limit */
        snprintf(f->message, sizeof f->message,
                 "stopped at the run-time limit: no member finished in %g s (--job-time-max)",
                 q->cfg->job_time_max);
    else if (f->end == SRV_FLIGHT_CANCELLED)
        snprintf(f->message, sizeof f->message,
                 "stopped at the run-time limit of %g s (--job-time-max) after %.3f s", 
                 q->cfg->job_time_max, f->wall);
    srv_status st = f->end == SRV_FLIGHT_SUCCESSFUL ? SRV_SUCCESSFUL : SRV_FAILED;
    double fin = srv_now();
    int gone = 0, stored;
    unsigned long long bytes = 0;
    if (f->document)
        stored = srv_store_finish(q->store, id, st, fin, f->message, f->document, f->len, &gone,
                                  &bytes);
    else if (st == SRV_SUCCESSFUL) /* no memory for the document */
        stored = -1;
    else
        stored = srv_store_fail(q->store, id, fin, f->message);
    pthread_mutex_lock(&q->mu);
    void *wt = NULL;
    int campaign = 0;
    if (j->info.status == SRV_DISMISSED || gone) {
        if (j->info.status != SRV_DISMISSED) srv_jobs_set_status(&q->jobs, j, SRV_DISMISSED);
    } else {
        if (stored != 0) {
            /* The store still says accepted/running: the job runs again after a restart; here
             * it is failed with the reason. */
            st = SRV_FAILED;
            snprintf(f->message, sizeof f->message, "%s",
                     f->document ? srv_store_error() : "out of memory writing the result");
        }
        j->info.has_result = stored == 0 && f->document != NULL;
        /* a campaign keeps its spec (its members' job specs): it counts with the result */
        srv_jobs_set_bytes(&q->jobs, j, stored != 0 ? j->bytes : j->info.campaign ? bytes + j->bytes : bytes);
        srv_jobs_set_status(&q->jobs, j, st);
        j->info.finished = fin;
        j->info.updated = fin;
        if (st == SRV_SUCCESSFUL) j->info.progress = 100;
        srv_copy_text(j->info.message, sizeof j->info.message, f->message);
        if (st == SRV_SUCCESSFUL && j->info.campaign) j->info.members_done = j->info.members_total;
        char extra[160];
        snprintf(extra, sizeof extra, "(%s %.3f s, result %.3f s)",
                 j->info.campaign ? "campaign" : "flight", f->wall, f->write);
        log_state(j, st == SRV_SUCCESSFUL ? extra : f->message);
        wt = j->waiter;
        j->waiter = NULL;
        campaign = j->info.campaign;
    }
    q->dirty = 1;
    pthread_mutex_unlock(&q->mu);
    srv_metrics_job_duration(f->wall);
    if (!wt) return;
    if (stored != 0)
        srv_outcome_fail(&o, SRV_OUT_STORE_UNAVAILABLE, "%s", f->message);
    else if (st == SRV_SUCCESSFUL) {
        srv_outcome_payload(&o, SRV_OUT_OK, "application/json", f->document, f->len);
        f->document = NULL;
    } else
        srv_outcome_fail(&o, campaign ? SRV_OUT_CAMPAIGN_FAILED : SRV_OUT_FLIGHT_FAILED, "%s%s",
                         f->message,
                         f->document ? "; the partial history up to the failure is at "
                                       "/jobs/{id}/results"
                                     : "");
    deliver(q, wt, &o);
}

static void run_flight(worker *w, job *j)
{
    srv_sched *q = w->q;
    char id[37];
    memcpy(id, j->info.id, sizeof id);
    srv_store_running(q->store, id, j->info.started);
    srv_flight f;
    if (j->info.campaign) /* one worker, the flights' threads (niced like it: inherited) */
        srv_exec_campaign(w->exec, id, (unsigned)q->n_workers, &j->cancel, on_members, w, &f);
    else
        srv_exec_flight(w->exec, id, &j->cancel, on_progress, w, keep_if_timed_out, w, &f);
    record_flight(w, j, &f);
    srv_flight_clear(&f);
}

/* Nice of this thread: base + delta (Linux: per thread), at most 19. */
static void set_nice(worker *w, int delta)
{
    if (!delta) return;
    int want = w->q->base_nice + delta;
    if (want > 19) want = 19;
    if (setpriority(PRIO_PROCESS, (id_t)syscall(SYS_gettid), want) != 0)
        srv_log("worker %u: cannot set nice %d (running at the daemon's priority)", w->index,
                want);
}

static void *flight_main(void *arg)
{
    worker *w = arg;
    srv_sched *q = w->q;
    /* Flights are batch work: an MHD thread with a request to answer or a task thread with a
     * figure to draw gets the core first (nice +19: weight 15 against 1024), so answers do not
     * wait for flights; idle cores still go to the flights. */
    set_nice(w, q->cfg->worker_nice);
    pthread_mutex_lock(&q->mu);
    for (;;) {
        while (!q->stopping && !q->jobs.head) pthread_cond_wait(&q->cv, &q->mu);
        if (q->stopping) break;
        job *j = q->jobs.head;
        srv_jobs_dequeue(&q->jobs, j);
        srv_jobs_set_status(&q->jobs, j, SRV_RUNNING);
        j->info.started = srv_now();
        j->info.updated = j->info.started;
        j->info.progress = 0;
        j->store_progress_at = j->info.started;
        j->run_started = srv_mono();
        snprintf(j->info.message, sizeof j->info.message, "running");
        atomic_store_explicit(&j->cancel, 0, memory_order_relaxed);
        j->cancel_why = SRV_WHY_NONE;
        w->current = j;
        j->flying = 1;
        q->busy++;
        char extra[32];
        snprintf(extra, sizeof extra, "(worker %u)", w->index);
        log_state(j, extra);
        pthread_mutex_unlock(&q->mu);
        run_flight(w, j);
        pthread_mutex_lock(&q->mu);
        w->current = NULL;
        j->flying = 0;
        q->busy--;
        q->last_busy = srv_mono();
        q->ckpt = 1; /* the housekeeper checkpoints, at the daemon's priority */
        pthread_cond_signal(&q->kcv);
        pthread_mutex_unlock(&q->mu);
        malloc_trim(0); /* give the flight's arrays back: RSS stays flat across many jobs */
        pthread_mutex_lock(&q->mu);
    }
    pthread_mutex_unlock(&q->mu);
    return NULL;
}

static void *task_main(void *arg)
{
    worker *w = arg;
    srv_sched *q = w->q;
    pthread_mutex_lock(&q->mu);
    for (;;) {
        while (!q->stopping && !q->task_head) pthread_cond_wait(&q->tcv, &q->mu);
        if (q->stopping) break;
        srv_task *t = q->task_head;
        q->task_head = t->next;
        if (!q->task_head) q->task_tail = NULL;
        q->n_tasks--;
        q->tasks_busy++;
        pthread_mutex_unlock(&q->mu);
        if (t->kind == SRV_TASK_CALL) {
            t->call(t->waiter);
        } else {
            srv_outcome o;
            srv_exec_task(w->exec, t, &o);
            deliver(q, t->waiter, &o);
        }
        srv_task_free(t);
        pthread_mutex_lock(&q->mu);
        q->tasks_busy--;
        q->last_busy = srv_mono();
    }
    pthread_mutex_unlock(&q->mu);
    return NULL;
}

/* ------------------------------------------------------------------------------------------ */
/* Housekeeping: run-time limit, retention, idle checkpoints                                    */
/* ------------------------------------------------------------------------------------------ */
static void remove_victims(srv_sched *q, job *victims)
{
    size_t n = 0;
    for (job *j = victims, *nx; j; j = nx) {
        nx = j->hnext;
        if (srv_store_remove(q->store, j->info.id) != 0)
            srv_log("job %s: retention could not remove it from the store: %s", j->info.id,
                    srv_store_error());
        srv_figcache_forget(q->figs, j->info.id);
        free(j);
        n++;
    }
    srv_store_compact(q->store);
    srv_log("retention: removed %zu finished job%s", n, n == 1 ? "" : "s");
}

static void *keeper_main(void *arg)
{
    srv_sched *q = arg;
    pthread_mutex_lock(&q->mu);
    while (!q->stopping) {
        struct timespec ts;
        srv_deadline(&ts, KEEPER_PERIOD);
        pthread_cond_timedwait(&q->kcv, &q->mu, &ts);
        if (q->stopping) break;
        double mono = srv_mono(), now = srv_now();
        for (size_t i = 0; i < q->n_workers; i++) {
            job *j = q->workers[i].current;
            if (!j || j->info.status != SRV_RUNNING) continue;
            /* the status info of a running job is confirmed at least every second, also while
             * its (niced) worker waits for the CPU on a busy machine */
            if (now - j->info.updated > 1.0 - KEEPER_PERIOD) j->info.updated = now;
            if (q->cfg->job_time_max > 0 && j->cancel_why == SRV_WHY_NONE &&
                mono - j->run_started > q->cfg->job_time_max) {
                j->cancel_why = SRV_WHY_TIMEOUT;
                atomic_store_explicit(&j->cancel, 1, memory_order_release);
                srv_log("job %s: run-time limit of %g s reached; stopping it", j->info.id,
                        q->cfg->job_time_max);
            }
        }
        job *victims = srv_jobs_victims(&q->jobs, q->cfg, srv_now());
        int idle = q->busy == 0 && q->tasks_busy == 0 && q->jobs.n_queued == 0 && q->n_tasks == 0 &&
                   mono - q->last_busy > IDLE_TRUNCATE_AFTER;
        int truncate = idle && q->dirty, passive = q->ckpt && !truncate;
        if (truncate) q->dirty = 0;
        q->ckpt = 0;
        pthread_mutex_unlock(&q->mu);
        if (victims) remove_victims(q, victims);
        if (passive) srv_store_checkpoint(q->store, 0);
        if (truncate && srv_store_checkpoint(q->store, 1) != 0) {
            pthread_mutex_lock(&q->mu);
            q->dirty = 1; /* busy: try again at the next period */
            pthread_mutex_unlock(&q->mu);
        }
        pthread_mutex_lock(&q->mu);
        if (victims) q->dirty = 1;
    }
    pthread_mutex_unlock(&q->mu);
    return NULL;
}

/* ------------------------------------------------------------------------------------------ */
/* Life cycle                                                                                   */
/* ------------------------------------------------------------------------------------------ */
int srv_sched_create(const srv_config *cfg, srv_store *store, srv_figcache *figs,
                     srv_deliver_fn deliver_fn, srv_sched **out)
{
    srv_sched *q = calloc(1, sizeof *q);
    if (!q) return -1;
    q->cfg = cfg;
    q->store = store;
    q->figs = figs;
    q->deliver = deliver_fn;
    pthread_mutex_init(&q->mu, NULL);
    pthread_cond_init(&q->cv, NULL);
    pthread_cond_init(&q->tcv, NULL);
    pthread_cond_init(&q->kcv, NULL);
    errno = 0;
    int nice_now = getpriority(PRIO_PROCESS, 0);
    q->base_nice = errno ? 0 : nice_now;
    q->n_workers = cfg->workers ? cfg->workers : 1;
    q->n_taskers = cfg->task_threads ? cfg->task_threads : 1;
    q->workers = calloc(q->n_workers + q->n_taskers, sizeof *q->workers);
    if (!q->workers) {
        srv_sched_free(&q);
        return -1;
    }
    for (size_t i = 0; i < q->n_workers + q->n_taskers; i++) {
        worker *w = &q->workers[i];
        w->q = q;
        w->tasks = i >= q->n_workers;
        w->index = (unsigned)(w->tasks ? i - q->n_workers : i);
        if (srv_exec_create(store, figs, &w->exec) != 0) {
            srv_sched_free(&q);
            return -1;
        }
    }
    *out = q;
    return 0;
}

int srv_sched_restore(srv_sched *q, size_t *requeued)
{
    return srv_jobs_restore(&q->jobs, q->store, requeued);
}

int srv_sched_start(srv_sched *q)
{
    for (size_t i = 0; i < q->n_workers + q->n_taskers; i++) {
        worker *w = &q->workers[i];
        if (pthread_create(&w->thread, NULL, w->tasks ? task_main : flight_main, w) != 0) return -1;
        w->started = 1;
    }
    if (pthread_create(&q->keeper, NULL, keeper_main, q) != 0) return -1;
    q->keeper_started = 1;
    return 0;
}

void srv_sched_shutdown(srv_sched *q)
{
    pthread_mutex_lock(&q->mu);
    q->stopping = 1;
    for (size_t i = 0; i < q->n_workers; i++) {
        job *j = q->workers[i].current;
        if (j && j->info.status == SRV_RUNNING) {
            j->cancel_why = SRV_WHY_SHUTDOWN;
            atomic_store_explicit(&j->cancel, 1, memory_order_release);
        }
    }
    pthread_cond_broadcast(&q->cv);
    pthread_cond_broadcast(&q->tcv);
    pthread_cond_broadcast(&q->kcv);
    pthread_mutex_unlock(&q->mu);
    for (size_t i = 0; i < q->n_workers + q->n_taskers; i++) {
        if (q->workers[i].started) pthread_join(q->workers[i].thread, NULL);
        q->workers[i].started = 0;
    }
    if (q->keeper_started) pthread_join(q->keeper, NULL);
    q->keeper_started = 0;
    /* Nobody will serve what is still waiting: answer it (the jobs stay queued). */
    pthread_mutex_lock(&q->mu);
    srv_task *tasks = q->task_head;
    q->task_head = q->task_tail = NULL;
    q->n_tasks = 0;
    size_t n_wait = 0, k = 0;
    for (job *j = q->jobs.head; j; j = j->qnext) n_wait += j->waiter != NULL;
    void **waiters = n_wait ? calloc(n_wait, sizeof *waiters) : NULL;
    for (job *j = q->jobs.head; j && waiters; j = j->qnext) {
        if (j->waiter) waiters[k++] = j->waiter;
        j->waiter = NULL;
    }
    pthread_mutex_unlock(&q->mu);
    for (size_t i = 0; i < k; i++) deliver_shutdown(q, waiters[i]);
    free(waiters);
    while (tasks) {
        srv_task *nx = tasks->next;
        deliver_shutdown(q, tasks->waiter);
        srv_task_free(tasks);
        tasks = nx;
    }
}

void srv_sched_free(srv_sched **pp)
{
    if (!pp || !*pp) return;
    srv_sched *q = *pp;
    srv_jobs_free(&q->jobs);
    for (size_t i = 0; q->workers && i < q->n_workers + q->n_taskers; i++)
        srv_exec_free(&q->workers[i].exec);
    free(q->workers);
    pthread_mutex_destroy(&q->mu);
    pthread_cond_destroy(&q->cv);
    pthread_cond_destroy(&q->tcv);
    pthread_cond_destroy(&q->kcv);
    free(q);
    *pp = NULL;
}

/* ------------------------------------------------------------------------------------------ */
/* Requests                                                                                     */
/* ------------------------------------------------------------------------------------------ */
srv_code srv_sched_submit(srv_sched *q, const char *spec_text, size_t spec_len,
                          const char *name, int campaign, size_t members_total, void *waiter,
                          srv_job_info *info)
{
    char id[37];
    if (srv_uuid_v4(id) != 0) return SRV_OUT_NO_MEMORY;
    /* A cheap early refusal before touching the store (rechecked below). */
    pthread_mutex_lock(&q->mu);
    int closed = q->stopping, full = q->jobs.n_queued >= q->cfg->queue_max;
    pthread_mutex_unlock(&q->mu);
    if (closed || full) return closed ? SRV_OUT_SHUTTING_DOWN : SRV_OUT_QUEUE_FULL;
    double created = srv_now();
    job *j = srv_jobs_record(id, created);
    if (!j) return SRV_OUT_NO_MEMORY;
    j->waiter = waiter;
    srv_copy_text(j->info.name, sizeof j->info.name, name ? name : "");
    j->info.campaign = campaign;
    j->info.members_total = members_total;
    if (srv_store_insert(q->store, id, spec_text, spec_len, j->info.name,
                         campaign ? SRV_PROCESS_CAMPAIGN : SRV_PROCESS_ID, members_total,
                         created, &j->bytes) != 0) {
        free(j);
        return SRV_OUT_STORE_UNAVAILABLE;
    }
    pthread_mutex_lock(&q->mu);
    if (srv_jobs_add(&q->jobs, j) != 0) {
        pthread_mutex_unlock(&q->mu);
        srv_store_remove(q->store, id);
        free(j);
        return SRV_OUT_NO_MEMORY;
    }
    /* Past the early check another submission may have filled the queue; the job is already
     * stored, so it is queued all the same (the bound is exceeded by at most the number of
     * MHD threads). */
    srv_jobs_enqueue(&q->jobs, j);
    *info = j->info;
    q->dirty = 1;
    log_state(j, NULL);
    pthread_cond_signal(&q->cv);
    pthread_mutex_unlock(&q->mu);
    return SRV_OUT_OK;
}

int srv_sched_info(srv_sched *q, const char *id, srv_job_info *info)
{
    pthread_mutex_lock(&q->mu);
    job *j = srv_jobs_find(&q->jobs, id);
    if (j) *info = j->info;
    pthread_mutex_unlock(&q->mu);
    return j ? 0 : -1;
}

size_t srv_sched_list(srv_sched *q, unsigned status_mask, size_t limit, srv_job_info **out)
{
    *out = NULL;
    pthread_mutex_lock(&q->mu);
    size_t n = 0;
    for (size_t i = q->jobs.n_all; i-- > 0 && n < limit;)
        if (status_mask & (1u << q->jobs.all[i]->info.status)) n++;
    srv_job_info *arr = n ? malloc(n * sizeof *arr) : NULL;
    size_t k = 0;
    if (arr)
        for (size_t i = q->jobs.n_all; i-- > 0 && k < n;)
            if (status_mask & (1u << q->jobs.all[i]->info.status)) arr[k++] = q->jobs.all[i]->info;
    pthread_mutex_unlock(&q->mu);
    *out = arr;
    return arr ? k : 0;
}

srv_code srv_sched_dismiss(srv_sched *q, const char *id, srv_job_info *info)
{
    pthread_mutex_lock(&q->mu);
    job *j = srv_jobs_find(&q->jobs, id);
    if (!j) {
        pthread_mutex_unlock(&q->mu);
        return SRV_OUT_NO_SUCH_JOB;
    }
    srv_status was = j->info.status;
    if (was == SRV_DISMISSED) {
        *info = j->info;
        pthread_mutex_unlock(&q->mu);
        return SRV_OUT_OK;
    }
    double now = srv_now();
    void *wt = j->waiter;
    j->waiter = NULL;
    const char *msg;
    switch (was) {
    case SRV_ACCEPTED:
        srv_jobs_dequeue(&q->jobs, j);
        msg = "dismissed before it ran";
        break;
    case SRV_RUNNING:
        j->cancel_why = SRV_WHY_DISMISS;
        atomic_store_explicit(&j->cancel, 1, memory_order_release); /* stops within a step */
        msg = "dismissed while running";
        break;
    default:
        msg = "dismissed; its results were deleted";
        break;
    }
    srv_jobs_set_bytes(&q->jobs, j, 0);
    srv_jobs_set_status(&q->jobs, j, SRV_DISMISSED);
    j->info.has_result = 0;
    j->info.finished = now;
    j->info.updated = now;
    srv_copy_text(j->info.message, sizeof j->info.message, msg);
    *info = j->info;
    q->dirty = 1;
    log_state(j, msg);
    pthread_mutex_unlock(&q->mu);
    srv_figcache_forget(q->figs, id);
    if (wt) {
        srv_outcome o;
        srv_outcome_init(&o);
        srv_outcome_fail(&o, SRV_OUT_JOB_DISMISSED,
                         "the job was dismissed (DELETE) before it finished");
        deliver(q, wt, &o);
    }
    return srv_store_dismiss(q->store, id, now, msg) == 0 ? SRV_OUT_OK : SRV_OUT_STORE_UNAVAILABLE;
}

srv_code srv_sched_task(srv_sched *q, srv_task *t)
{
    pthread_mutex_lock(&q->mu);
    if (q->stopping || q->n_tasks >= TASKS_MAX) {
        int closed = q->stopping;
        pthread_mutex_unlock(&q->mu);
        return closed ? SRV_OUT_SHUTTING_DOWN : SRV_OUT_BUSY;
    }
    t->next = NULL;
    if (q->task_tail) q->task_tail->next = t; else q->task_head = t;
    q->task_tail = t;
    q->n_tasks++;
    pthread_cond_signal(&q->tcv);
    pthread_mutex_unlock(&q->mu);
    return SRV_OUT_OK;
}

void srv_sched_stats_get(srv_sched *q, srv_sched_stats *st)
{
    pthread_mutex_lock(&q->mu);
    st->workers = q->n_workers;
    st->task_threads = q->n_taskers;
    st->busy = q->busy;
    st->tasks_busy = q->tasks_busy;
    st->queued = q->jobs.n_queued;
    st->tasks = q->n_tasks;
    st->queue_max = q->cfg->queue_max;
    memcpy(st->by_status, q->jobs.by_status, sizeof st->by_status);
    st->stored_bytes = q->jobs.stored_bytes;
    st->removed = q->jobs.removed;
    pthread_mutex_unlock(&q->mu);
}
