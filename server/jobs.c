/* The job index of the schedule (see jobs.h). */
#include "jobs.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef srv_jobrec job;

static size_t hash_id(const char *id)
{
    size_t h = 1469598103934665603ull;
    for (const unsigned char *p = (const unsigned char *)id; *p; p++) {
        h ^= *p;
        h *= 1099511628211ull;
    }
    return h;
}

job *srv_jobs_find(srv_jobs *x, const char *id)
{
    if (!x->n_buckets) return NULL;
    for (job *j = x->buckets[hash_id(id) & (x->n_buckets - 1)]; j; j = j->hnext)
        if (strcmp(j->info.id, id) == 0) return j;
    return NULL;
}

int srv_jobs_add(srv_jobs *x, job *j)
{
    if (x->n_all == x->cap_all) {
        size_t ncap = x->cap_all ? x->cap_all * 2 : 1024;
        job **na = realloc(x->all, ncap * sizeof *na);
        if (!na) return -1;
        x->all = na;
        x->cap_all = ncap;
    }
    if (x->n_all + 1 > x->n_buckets) {
        size_t nb = x->n_buckets ? x->n_buckets * 2 : 1024;
        job **b = calloc(nb, sizeof *b);
        if (!b) return -1;
        for (size_t i = 0; i < x->n_buckets; i++) {
            for (job *e = x->buckets[i], *nx; e; e = nx) {
                nx = e->hnext;
                size_t k = hash_id(e->info.id) & (nb - 1);
                e->hnext = b[k];
                b[k] = e;
            }
        }
        free(x->buckets);
        x->buckets = b;
        x->n_buckets = nb;
    }
    size_t k = hash_id(j->info.id) & (x->n_buckets - 1);
    j->hnext = x->buckets[k];
    x->buckets[k] = j;
    x->all[x->n_all++] = j;
    x->by_status[j->info.status]++;
    x->stored_bytes += j->bytes;
    return 0;
}

void srv_jobs_del(srv_jobs *x, job *j)
{
    job **pp = &x->buckets[hash_id(j->info.id) & (x->n_buckets - 1)];
    while (*pp && *pp != j) pp = &(*pp)->hnext;
    if (*pp) *pp = j->hnext;
    for (size_t i = x->n_all; i-- > 0;)
        if (x->all[i] == j) {
            memmove(x->all + i, x->all + i + 1, (x->n_all - i - 1) * sizeof *x->all);
            x->n_all--;
            break;
        }
    x->by_status[j->info.status]--;
    x->stored_bytes -= j->bytes;
}

void srv_jobs_enqueue(srv_jobs *x, job *j)
{
    j->qnext = NULL;
    j->qprev = x->tail;
    if (x->tail) x->tail->qnext = j; else x->head = j;
    x->tail = j;
    j->queued = 1;
    x->n_queued++;
}

void srv_jobs_dequeue(srv_jobs *x, job *j)
{
    if (!j->queued) return;
    if (j->qprev) j->qprev->qnext = j->qnext; else x->head = j->qnext;
    if (j->qnext) j->qnext->qprev = j->qprev; else x->tail = j->qprev;
    j->qnext = j->qprev = NULL;
    j->queued = 0;
    x->n_queued--;
}

static void finished_remove(srv_jobs *x, job *j)
{
    if (!j->in_finished) return;
    if (j->fprev) j->fprev->fnext = j->fnext; else x->fin_head = j->fnext;
    if (j->fnext) j->fnext->fprev = j->fprev; else x->fin_tail = j->fprev;
    j->fnext = j->fprev = NULL;
    j->in_finished = 0;
    x->n_finished--;
    x->fin_bytes -= j->bytes;
}

/* (Re)append j as the newest finished job. */
void srv_jobs_finished(srv_jobs *x, job *j)
{
    finished_remove(x, j);
    j->fnext = NULL;
    j->fprev = x->fin_tail;
    if (x->fin_tail) x->fin_tail->fnext = j; else x->fin_head = j;
    x->fin_tail = j;
    j->in_finished = 1;
    x->n_finished++;
    x->fin_bytes += j->bytes;
}

void srv_jobs_set_bytes(srv_jobs *x, job *j, unsigned long long bytes)
{
    x->stored_bytes += bytes - j->bytes;
    if (j->in_finished) x->fin_bytes += bytes - j->bytes;
    j->bytes = bytes;
}

/* Status change; a final state puts the job at the end of the finished list. */
void srv_jobs_set_status(srv_jobs *x, job *j, srv_status s)
{
    x->by_status[j->info.status]--;
    j->info.status = s;
    x->by_status[s]++;
    if (srv_status_final(s)) srv_jobs_finished(x, j);
    else finished_remove(x, j);
}

job *srv_jobs_record(const char *id, double created)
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

job *srv_jobs_victims(srv_jobs *x, const srv_config *c, double now)
{
    job *victims = NULL;
    for (job *j = x->fin_head, *nx; j; j = nx) {
        nx = j->fnext;
        int over = (c->retain_jobs && x->n_finished > c->retain_jobs) ||
                   (c->retain_age > 0 && now - j->info.finished > c->retain_age) ||
                   (c->retain_bytes && x->fin_bytes > c->retain_bytes);
        if (!over) break;
        if (j->flying) continue; /* dismissed while running: its worker still holds it */
        finished_remove(x, j);
        srv_jobs_del(x, j);
        j->hnext = victims;
        victims = j;
        x->removed++;
    }
    return victims;
}

typedef struct {
    srv_jobs *x;
    size_t requeued;
    char (*running)[37];
    size_t n_running, cap_running;
    job **done;
    size_t n_done, cap_done;
    int oom;
} restore_ctx;

static int grow(void **arr, size_t *cap, size_t n, size_t size)
{
    if (n < *cap) return 0;
    size_t nc = *cap ? *cap * 2 : 64;
    void *na = realloc(*arr, nc * size);
    if (!na) return -1;
    *arr = na;
    *cap = nc;
    return 0;
}

static int restore_row(const srv_job_row *row, void *ud)
{
    restore_ctx *rc = ud;
    srv_jobs *x = rc->x;
    if (!srv_uuid_valid(row->id)) return 0;
    job *j = srv_jobs_record(row->id, row->created);
    if (!j) { rc->oom = 1; return 1; }
    j->info.started = row->started;
    j->info.finished = row->finished;
    j->info.updated = row->updated;
    j->info.progress = row->progress;
    j->bytes = row->bytes;
    srv_copy_text(j->info.message, sizeof j->info.message, row->message);
    srv_copy_text(j->info.name, sizeof j->info.name, row->name);
    j->info.has_result = row->has_result;
    j->info.campaign = row->campaign;
    j->info.members_total = row->members_total;
    j->info.members_done = row->members_done;
    srv_status st = row->status;
    if (st == SRV_RUNNING) {
        if (grow((void **)&rc->running, &rc->cap_running, rc->n_running, sizeof *rc->running)) {
            free(j);
            rc->oom = 1;
            return 1;
        }
        memcpy(rc->running[rc->n_running++], row->id, 37);
    }
    if (st == SRV_RUNNING || st == SRV_ACCEPTED) {
        j->info.status = SRV_ACCEPTED;
        j->info.started = 0;
        j->info.progress = 0;
        /* a campaign resumes from its stored members */
        j->info.members_done = row->members_stored;
        if (row->campaign && row->members_total)
            j->info.progress = 100.0 * (double)row->members_stored / (double)row->members_total;
        snprintf(j->info.message, sizeof j->info.message, "queued (restored at start-up)");
    } else {
        j->info.status = st;
        if (grow((void **)&rc->done, &rc->cap_done, rc->n_done, sizeof *rc->done)) {
            free(j);
            rc->oom = 1;
            return 1;
        }
        rc->done[rc->n_done++] = j;
    }
    if (srv_jobs_add(x, j) != 0) {
        if (srv_status_final(j->info.status)) rc->n_done--;
        free(j);
        rc->oom = 1;
        return 1;
    }
    if (j->info.status == SRV_ACCEPTED) {
        srv_jobs_enqueue(x, j);
        rc->requeued++;
    }
    return 0;
}

static int by_finished(const void *a, const void *b)
{
    const job *x = *(job *const *)a, *y = *(job *const *)b;
    return x->info.finished < y->info.finished ? -1 : x->info.finished > y->info.finished;
}

int srv_jobs_restore(srv_jobs *x, srv_store *store, size_t *requeued)
{
    restore_ctx rc;
    memset(&rc, 0, sizeof rc);
    rc.x = x;
    int ret = srv_store_load(store, restore_row, &rc);
    for (size_t i = 0; i < rc.n_running; i++) srv_store_requeue(store, rc.running[i], srv_now());
    /* the finished list in the order the jobs finished, for retention */
    qsort(rc.done, rc.n_done, sizeof *rc.done, by_finished);
    for (size_t i = 0; i < rc.n_done; i++) srv_jobs_finished(x, rc.done[i]);
    free(rc.done);
    free(rc.running);
    if (requeued) *requeued = rc.requeued;
    return (ret != 0 || rc.oom) ? -1 : 0;
}


void srv_jobs_free(srv_jobs *x)
{
    for (size_t i = 0; i < x->n_all; i++) free(x->all[i]);
    free(x->all);
    free(x->buckets);
    memset(x, 0, sizeof *x);
}
