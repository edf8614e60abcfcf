/* Flying a campaign: the members of one shard on N worker threads of this process.
 *
 * Each worker owns its buffers and calls the re-entrant engine; the base job was parsed once
 * and each member's fa_spec is a struct copy of it with the member's wind table.  A member's
 * result is reduced at once to its row (peaks per station, criteria) and folded into the
 * design envelope; the full flight is kept only when it was asked for or while it is among the
 * worst (a bounded set), so memory grows with stations x members, not with histories.  Rows
 * are stored by index, so the document does not depend on which thread flew what. */
#include "internal.h"

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

void camp_run_opts_init(camp_run_opts *o)
{
    memset(o, 0, sizeof *o);
    o->threads = 1;
    o->shard_count = 1;
}

typedef struct {
    size_t row;
    fa_result *r;
} kept;

typedef struct {
    const camp_campaign *c;
    const camp_run_opts *o;
    camp_doc *d;
    atomic_size_t next;
    pthread_mutex_t lock;
    size_t done;
    kept *worst;      /* [c->worst] the worst so far */
    size_t n_worst;
    fa_result **asked; /* [c->n_keep] */
    int failed;        /* FA_ENOMEM or FA_CANCELLED */
    double cpu;
} run_ctx;

static double thread_cpu(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static double monotonic(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* The member's row from its flight (r may be NULL when the engine refused the spec). */
static int fill_row(camp_doc *d, size_t p, const fa_result *r, int status, const fa_error *err)
{
    camp_row *w = &d->rows[p];
    double *pk = d->peak + p * d->n_st, *pt = d->peak_time + p * d->n_st;
    w->status = r ? r->status : status;
    int ok = w->status == FA_OK || w->status == FA_REACHED_END;
    /* GO: the flight succeeded and, with allowables, its verdict is GO */
    w->verdict = -1;
    w->go = ok;
    if (!ok) {
        const char *why = r && r->reason[0] ? r->reason
                          : err && err->message[0] ? err->message
                                                    : fa_strerror(w->status);
        if (!(w->reason = strdup(why))) return FA_ENOMEM;
    }
    w->controlling_station = w->min_margin = NAN;
    w->body_peak = w->body_peak_station = NAN;
    for (size_t s = 0; s < d->n_st; s++) {
        pk[s] = pt[s] = NAN;
        if (d->margin) d->margin[p * d->n_st + s] = NAN;
    }
    w->max_q = w->max_q_time = w->max_qalpha = w->max_qalpha_time = NAN;
    w->max_gimbal = w->max_gimbal_time = NAN;
    if (!r) return FA_OK;
    w->steps = r->stats.steps;
    if (r->n_out == 0) return FA_OK;
    const fa_verdict *v = &r->verdict;
    if (v->assessed) { /* GO needs the verdict too */
        w->verdict = v->go != 0;
        w->go = ok && v->go;
    }
    /* peak resultant |M| per station (hypot of both planes; the pitch plane's alone when the
     * yaw plane is not flown) and, with allowables, the least margin of safety */
    double best = -INFINITY;
    for (size_t s = 0; s < d->n_st && s < r->n_stations; s++) {
        const fa_station_peak *q = &r->peaks_res[s];
        pk[s] = q->max;
        pt[s] = q->time_of_max;
        if (pk[s] > best) {
            best = pk[s];
            w->controlling_station = d->stations[s];
        }
        /* +inf (not loaded) and NaN (no allowable) are both "no margin" here, as in JSON */
        if (d->margin && r->margins && isfinite(r->margins[s].margin))
            d->margin[p * d->n_st + s] = r->margins[s].margin;
    }
    for (size_t k = 0; k < r->n_env && r->env_res_max; k++) {
        double x = r->env_res_max[k];
        if (isfinite(x) && !(x <= w->body_peak)) {
            w->body_peak = x;
            w->body_peak_station = r->env_station[k];
        }
    }
    if (v->assessed && isfinite(v->controlling.margin)) {
        /* with allowables the controlling station is that of the least margin (any node) */
        w->min_margin = v->controlling.margin;
        w->controlling_station = v->controlling.station;
    }
    w->max_q = r->max_q.value;
    w->max_q_time = r->max_q.time;
    const fa_peak *g = isfinite(r->max_gimbal_total.value) ? &r->max_gimbal_total : &r->max_gimbal;
    w->max_gimbal = g->value;
    w->max_gimbal_time = g->time;
    w->max_qalpha = fabs(r->max_q_alpha.value); /* q alpha_t (F/L2 deg) */
    w->max_qalpha_time = r->max_q_alpha.time;
    return FA_OK;
}

/* Under the lock: the member's envelope into the design envelope (ties: the lower index). */
static int fold_envelope(camp_doc *d, const fa_result *r, size_t m)
{
    if (!r->env_max || !r->env_res_max || r->n_env == 0) return FA_OK;
    if (d->n_env == 0) {
        size_t n = r->n_env;
        d->env_station = malloc(n * sizeof *d->env_station);
        d->env_max = malloc(n * sizeof *d->env_max);
        d->env_min = malloc(n * sizeof *d->env_min);
        d->env_imax = malloc(n * sizeof *d->env_imax);
        d->env_imin = malloc(n * sizeof *d->env_imin);
        d->env_res = malloc(n * sizeof *d->env_res);
        d->env_ires = malloc(n * sizeof *d->env_ires);
        if (!d->env_station || !d->env_max || !d->env_min || !d->env_imax || !d->env_imin ||
            !d->env_res || !d->env_ires)
            return FA_ENOMEM;
        for (size_t k = 0; k < n; k++) {
            d->env_station[k] = r->env_station[k];
            d->env_max[k] = d->env_res[k] = -INFINITY;
            d->env_min[k] = INFINITY;
            d->env_imax[k] = d->env_imin[k] = d->env_ires[k] = -1;
        }
        d->n_env = n;
    }
    for (size_t k = 0; k < d->n_env && k < r->n_env; k++) {
        double hi = r->env_max[k], lo = r->env_min[k];
        if (hi > d->env_max[k] || (hi == d->env_max[k] && (long)m < d->env_imax[k])) {
            d->env_max[k] = hi;
            d->env_imax[k] = (long)m;
        }
        if (lo < d->env_min[k] || (lo == d->env_min[k] && (long)m < d->env_imin[k])) {
            d->env_min[k] = lo;
            d->env_imin[k] = (long)m;
        }
        double rs = r->env_res_max[k];
        if (rs > d->env_res[k] || (rs == d->env_res[k] && (long)m < d->env_ires[k])) {
            d->env_res[k] = rs;
            d->env_ires[k] = (long)m;
        }
    }
    return FA_OK;
}

/* The member's flight succeeded (its loads count, whatever its verdict). */
static int row_flown(const camp_row *w) { return w->status == FA_OK || w->status == FA_REACHED_END; }

static int find_keep(const camp_campaign *c, size_t m)
{
    for (size_t i = 0; i < c->n_keep; i++)
        if (c->keep[i] == m) return (int)i;
    return -1;
}

/* Under the lock: keep r if asked or among the worst; returns 1 when r was taken. */
static int consider(run_ctx *x, size_t p, fa_result *r)
{
    const camp_campaign *c = x->c;
    int taken = 0;
    int ka = find_keep(c, x->d->rows[p].index);
    if (ka >= 0) {
        x->asked[ka] = r;
        taken = 1;
    }
    if (c->worst == 0 || !isfinite(camp_row_severity(x->d, p))) return taken;
    if (x->n_worst < c->worst) {
        x->worst[x->n_worst++] = (kept){p, r};
        return 1;
    }
    size_t weakest = 0;
    for (size_t i = 1; i < x->n_worst; i++)
        if (camp_row_worse(x->d, x->worst[weakest].row, x->worst[i].row)) weakest = i;
    if (!camp_row_worse(x->d, p, x->worst[weakest].row)) return taken;
    fa_result *old = x->worst[weakest].r;
    int old_asked = 0;
    for (size_t i = 0; i < c->n_keep; i++) old_asked |= x->asked[i] == old;
    if (!old_asked) fa_result_free(&old);
    x->worst[weakest] = (kept){p, r};
    return 1;
}

/* Member p alone as a document (camp_run_opts.member_done): its row, its envelope and, when
 * with_flight, its flight.  Called under the lock when the flight is one the run keeps (another
 * thread may free it once the lock is released).  malloc'd text, NULL on no memory. */
static char *member_doc(const run_ctx *x, size_t p, const fa_result *r, int with_flight,
                        double cpu, double wall)
{
    const camp_doc *d = x->d;
    camp_doc *u = camp_doc_alloc(1, d->n_st, 0);
    char *text = NULL;
    if (!u || camp_doc_copy_header(u, d) != FA_OK || camp_doc_copy_row(u, 0, d, p) != FA_OK)
        goto done;
    size_t m = d->rows[p].index;
    if (r && row_flown(&d->rows[p]) && fold_envelope(u, r, m) != FA_OK) goto done;
    if (with_flight && r) {
        if (!(u->flights = calloc(1, sizeof *u->flights))) goto done;
        char *doc = api_result_json(NULL, r);
        u->flights[0].json = doc ? camp_json_normalise(doc, strlen(doc)) : NULL;
        free(doc);
        if (!u->flights[0].json) goto done;
        u->flights[0].index = m;
        u->flights[0].asked = find_keep(x->c, m) >= 0;
        u->n_flights = 1;
    }
    u->cpu = cpu;
    u->wall = wall;
    u->threads = 1;
    text = camp_doc_json(u);
done:
    camp_doc_free(&u);
    return text;
}

static void *worker(void *arg)
{
    run_ctx *x = arg;
    const camp_campaign *c = x->c;
    camp_doc *d = x->d;
    double cpu0 = thread_cpu();
    double *buf = NULL; /* head, cross, speed, direction: 4 x cap */
    size_t cap = 0;
    fa_run_opts ro = {NULL, NULL, NULL, x->o->cancel};
    for (;;) {
        size_t p = atomic_fetch_add(&x->next, 1);
        if (p >= d->n_rows) break;
        if (x->o->cancel && atomic_load_explicit(x->o->cancel, memory_order_relaxed)) {
            pthread_mutex_lock(&x->lock);
            x->failed = FA_CANCELLED;
            pthread_mutex_unlock(&x->lock);
            break;
        }
        size_t m = d->rows[p].index;
        camp_wind w;
        camp_item_info info;
        double az;
        int rc = camp_member_wind(c, m, &w, &info, &az);
        if (rc == FA_OK && w.n > cap) {
            double *nb = realloc(buf, 4 * w.n * sizeof *buf);
            if (nb) {
                buf = nb;
                cap = w.n;
            } else {
                rc = FA_ENOMEM;
            }
        }
        fa_result *r = NULL;
        fa_error err;
        memset(&err, 0, sizeof err);
        int st = rc;
        double t0 = monotonic(), c0 = thread_cpu();
        if (rc == FA_OK) {
            double *head = buf, *cross = buf + cap;
            int both = camp_wind_flown(&w, az, buf + 2 * cap, buf + 3 * cap, head, cross);
            fa_spec s = *api_job_spec(c->base);
            s.wind = (fa_table){w.n, w.alt, head};
            /* the crosswind, which the yaw plane flies (none for a headwind table) */
            s.crosswind = both ? (fa_table){w.n, w.alt, cross} : (fa_table){0, NULL, NULL};
            s.compare_rigid = 0;
            st = fa_flight_run(&s, &ro, &r, &err);
            if (r) r->wall_seconds = monotonic() - t0;
        }
        camp_row *row = &d->rows[p];
        row->azimuth = az;
        row->seed = info.seed;
        row->has_seed = info.has_seed;
        row->pair = info.pair;
        row->pair_role = info.pair_role;
        if (rc == FA_OK && w.has_qc) {
            row->has_qc = 1;
            row->qc_read = w.qc_read;
            row->qc_used = w.qc_used;
            row->qc_dropped = w.qc_dropped;
            row->qc_gaps = w.qc_gaps;
        }
        row->name = strdup(info.name);
        row->source = strdup(info.source);
        if (rc == FA_OK && (!row->name || !row->source)) rc = FA_ENOMEM;
        if (rc == FA_OK) rc = fill_row(d, p, r, st, &err);
        camp_wind_release(&w);
        if (r && r->status == FA_CANCELLED) rc = FA_CANCELLED;
        double mcpu = thread_cpu() - c0, mwall = monotonic() - t0;
        pthread_mutex_lock(&x->lock);
        int taken = 0;
        char *piece = NULL;
        if (rc != FA_OK) {
            if (!x->failed) x->failed = rc;
        } else {
            /* every flown member, NO-GO ones included (they are the design's worst) */
            if (row_flown(row) && r) rc = fold_envelope(d, r, m);
            if (rc != FA_OK) x->failed = rc;
            else if (r) taken = consider(x, p, r);
            /* a kept flight is written now: once the lock is released another thread may
             * push it out of the worst and free it */
            if (rc == FA_OK && x->o->member_done && taken &&
                !(piece = member_doc(x, p, r, 1, mcpu, mwall)))
                x->failed = rc = FA_ENOMEM;
        }
        pthread_mutex_unlock(&x->lock);
        if (rc == FA_OK && x->o->member_done) {
            if (!piece && !(piece = member_doc(x, p, r, 0, mcpu, mwall))) rc = FA_ENOMEM;
            else if (x->o->member_done(m, piece, strlen(piece), x->o->member_ud) != 0)
                rc = FA_EINVAL;
        }
        free(piece);
        pthread_mutex_lock(&x->lock);
        if (rc != FA_OK && !x->failed) x->failed = rc;
        x->done++;
        if (x->o->progress) x->o->progress(x->done, d->n_rows, x->o->progress_ud);
        int stop = x->failed != 0;
        pthread_mutex_unlock(&x->lock);
        if (!taken) fa_result_free(&r);
        if (stop) break;
    }
    free(buf);
    double cpu = thread_cpu() - cpu0;
    pthread_mutex_lock(&x->lock);
    x->cpu += cpu;
    pthread_mutex_unlock(&x->lock);
    return NULL;
}

static int cmp_flight(const void *a, const void *b)
{
    size_t x = ((const camp_flight *)a)->index, y = ((const camp_flight *)b)->index;
    return x < y ? -1 : x > y;
}

/* The kept results as normalised documents, sorted by member index. */
static int keep_flights(run_ctx *x)
{
    camp_doc *d = x->d;
    size_t n = x->n_worst + x->c->n_keep;
    d->flights = calloc(n ? n : 1, sizeof *d->flights);
    if (!d->flights) return FA_ENOMEM;
    for (size_t i = 0; i < n; i++) {
        fa_result *r = i < x->n_worst ? x->worst[i].r : x->asked[i - x->n_worst];
        if (!r) continue;
        size_t row = i < x->n_worst ? x->worst[i].row : SIZE_MAX;
        int dup = 0;
        for (size_t j = 0; j < x->n_worst && i >= x->n_worst; j++) dup |= x->worst[j].r == r;
        if (dup) continue; /* asked and among the worst: once, as asked */
        camp_flight *f = &d->flights[d->n_flights];
        f->index = row != SIZE_MAX ? d->rows[row].index : x->c->keep[i - x->n_worst];
        f->asked = find_keep(x->c, f->index) >= 0;
        char *doc = api_result_json(NULL, r);
        f->json = doc ? camp_json_normalise(doc, strlen(doc)) : NULL;
        free(doc);
        if (!f->json) return FA_ENOMEM;
        d->n_flights++;
    }
    qsort(d->flights, d->n_flights, sizeof *d->flights, cmp_flight);
    return FA_OK;
}

int camp_run(const camp_campaign *c, const camp_run_opts *o, camp_doc **out, fa_error *err)
{
    *out = NULL;
    if (o->threads < 1 || o->threads > CAMP_MAX_THREADS) {
        fa_error_set(err, FA_EINVAL, "threads", "must be 1 to %d, got %u", CAMP_MAX_THREADS,
                     o->threads);
        return FA_EINVAL;
    }
    if (o->shard_count < 1 || o->shard_index >= o->shard_count) {
        fa_error_set(err, FA_EINVAL, "shard", "must be K/N with 0 <= K < N, got %u/%u",
                     o->shard_index, o->shard_count);
        return FA_EINVAL;
    }
    const fa_spec *bs = api_job_spec(c->base);
    size_t n = 0; /* the members this run flies: of its shard, not skipped */
    for (size_t m = o->shard_index; m < c->n_members; m += o->shard_count) n += !(o->skip && o->skip[m]);
    camp_doc *d = camp_doc_alloc(n, bs->n_stations, 0);
    if (d && bs->allowables.given && bs->n_stations) { /* margins per station */
        d->margin = calloc(n && bs->n_stations ? n * bs->n_stations : 1, sizeof *d->margin);
        d->has_margins = 1;
        if (!d->margin) camp_doc_free(&d);
    }
    run_ctx x;
    memset(&x, 0, sizeof x);
    x.c = c;
    x.o = o;
    x.d = d;
    x.worst = calloc(c->worst ? c->worst : 1, sizeof *x.worst);
    x.asked = calloc(c->n_keep ? c->n_keep : 1, sizeof *x.asked);
    int rc = FA_ENOMEM;
    pthread_t th[CAMP_MAX_THREADS];
    unsigned started = 0;
    if (!d || !x.worst || !x.asked || pthread_mutex_init(&x.lock, NULL) != 0) goto fail;
    d->name = strdup(c->name);
    if (!d->name) goto fail;
    snprintf(d->hash, sizeof d->hash, "%s", c->hash);
    snprintf(d->spec_hash, sizeof d->spec_hash, "%s", api_job_spec_hash(c->base));
    d->units = bs->units;
    d->seed = c->seed;
    d->n_members = c->n_members;
    d->worst = c->worst;
    d->bootstrap = c->bootstrap;
    d->shard_index = o->shard_index;
    d->shard_count = o->shard_count;
    if (c->n_keep) {
        if (!(d->keep = malloc(c->n_keep * sizeof *d->keep))) goto fail;
        memcpy(d->keep, c->keep, c->n_keep * sizeof *d->keep);
        d->n_keep = c->n_keep;
    }
    if (d->n_st) memcpy(d->stations, bs->stations, d->n_st * sizeof *d->stations);
    const fa_allowables *al = &bs->allowables;
    if (al->given && al->n_moment && d->n_st) { /* the smallest allowable covering a station */
        if (!(d->allow_moment = malloc(d->n_st * sizeof *d->allow_moment))) goto fail;
        for (size_t k = 0; k < d->n_st; k++) {
            double v = NAN, at = d->stations[k];
            for (size_t i = 0; i < al->n_moment; i++)
                if (at >= al->moment[i].x0 && at <= al->moment[i].x1 && !(v <= al->moment[i].value))
                    v = al->moment[i].value;
            d->allow_moment[k] = v / al->factor_of_safety;
        }
    }
    for (size_t m = o->shard_index, p = 0; m < c->n_members; m += o->shard_count)
        if (!(o->skip && o->skip[m])) d->rows[p++].index = m;
    atomic_init(&x.next, 0);
    double t0 = monotonic();
    unsigned nt = o->threads < n ? o->threads : (unsigned)(n ? n : 1);
    for (; started < nt; started++)
        if (pthread_create(&th[started], NULL, worker, &x) != 0) break;
    if (started == 0) worker(&x); /* no thread could start: fly here */
    for (unsigned i = 0; i < started; i++) pthread_join(th[i], NULL);
    d->wall = monotonic() - t0;
    d->cpu = x.cpu;
    d->threads = nt;
    rc = x.failed ? x.failed : keep_flights(&x);
    pthread_mutex_destroy(&x.lock);
fail:
    for (size_t i = 0; i < x.n_worst; i++) {
        int asked = 0;
        for (size_t j = 0; j < c->n_keep; j++) asked |= x.asked[j] == x.worst[i].r;
        if (!asked) fa_result_free(&x.worst[i].r);
    }
    for (size_t j = 0; x.asked && j < c->n_keep; j++) fa_result_free(&x.asked[j]);
    free(x.worst);
    free(x.asked);
    if (rc != FA_OK) {
        camp_doc_free(&d);
        if (rc == FA_ENOMEM) fa_error_set(err, rc, "", "out of memory");
        else if (rc == FA_CANCELLED) fa_error_set(err, rc, "", "cancelled");
        else if (rc == FA_EINVAL) fa_error_set(err, rc, "member", "a finished member could not be kept");
        return rc;
    }
    *out = d;
    return FA_OK;
}
