/* Prometheus counters: HTTP requests by code, job durations, slow clients closed; the gauges
 * (schedule, store) are handed in by the /metrics route. */
#include "server.h"

#include <stdarg.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Job duration buckets (seconds): short test flights to long detailed-wind runs. */
static const double buckets[] = {0.05, 0.1, 0.25, 0.5, 1, 2.5, 5, 10, 30, 60, 300, 1800};
#define NBUCKETS (sizeof buckets / sizeof buckets[0])

static _Atomic unsigned long http_by_code[600];
static _Atomic unsigned long dur_bucket[NBUCKETS];
static _Atomic unsigned long dur_count;
static _Atomic unsigned long long dur_sum_us;
static _Atomic unsigned long slow_clients;

void srv_metrics_http(unsigned status)
{
    if (status < 600) atomic_fetch_add(&http_by_code[status], 1);
}

void srv_metrics_job_duration(double seconds)
{
    if (!(seconds >= 0)) seconds = 0;
    for (size_t i = 0; i < NBUCKETS; i++)
        if (seconds <= buckets[i]) atomic_fetch_add(&dur_bucket[i], 1);
    atomic_fetch_add(&dur_count, 1);
    atomic_fetch_add(&dur_sum_us, (unsigned long long)(seconds * 1e6));
}

void srv_metrics_slow_client(void) { atomic_fetch_add(&slow_clients, 1); }

typedef struct {
    char *p;
    size_t len, cap;
    int oom;
} buf;

static void put(buf *b, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

static void put(buf *b, const char *fmt, ...)
{
    if (b->oom) return;
    for (int attempt = 0; attempt < 2; attempt++) {
        va_list ap;
        va_start(ap, fmt);
        int n = vsnprintf(b->p + b->len, b->cap - b->len, fmt, ap);
        va_end(ap);
        if (n < 0) { b->oom = 1; return; }
        if ((size_t)n < b->cap - b->len) { b->len += (size_t)n; return; }
        size_t ncap = (b->cap + (size_t)n + 1) * 2;
        char *np = realloc(b->p, ncap);
        if (!np) { b->oom = 1; return; }
        b->p = np;
        b->cap = ncap;
    }
}

char *srv_metrics_text(const srv_sched_stats *stp, unsigned long store_errors,
                       unsigned long long disk_bytes, double uptime, size_t *len)
{
    buf b = {malloc(4096), 0, 4096, 0};
    if (!b.p) return NULL;
    b.p[0] = '\0';
    const srv_sched_stats st = *stp;

    put(&b, "# HELP flexascent_jobs Jobs known to the daemon, by status.\n"
            "# TYPE flexascent_jobs gauge\n");
    for (int s = 0; s < SRV_NSTATUS; s++)
        put(&b, "flexascent_jobs{status=\"%s\"} %zu\n", srv_status_name((srv_status)s),
            st.by_status[s]);
    put(&b, "# HELP flexascent_queue_depth Jobs waiting for a worker.\n"
            "# TYPE flexascent_queue_depth gauge\nflexascent_queue_depth %zu\n", st.queued);
    put(&b, "# HELP flexascent_queue_max Queue capacity (--queue-max).\n"
            "# TYPE flexascent_queue_max gauge\nflexascent_queue_max %zu\n", st.queue_max);
    put(&b, "# HELP flexascent_tasks_pending Figure and conversion tasks waiting.\n"
            "# TYPE flexascent_tasks_pending gauge\nflexascent_tasks_pending %zu\n", st.tasks);
    put(&b, "# HELP flexascent_workers Worker threads.\n"
            "# TYPE flexascent_workers gauge\nflexascent_workers %zu\n", st.workers);
    put(&b, "# HELP flexascent_workers_busy Worker threads flying a job.\n"
            "# TYPE flexascent_workers_busy gauge\nflexascent_workers_busy %zu\n", st.busy);
    put(&b, "# HELP flexascent_task_threads Threads for figures and conversions.\n"
            "# TYPE flexascent_task_threads gauge\nflexascent_task_threads %zu\n",
        st.task_threads);
    put(&b, "# HELP flexascent_tasks_busy Task threads drawing a figure or converting.\n"
            "# TYPE flexascent_tasks_busy gauge\nflexascent_tasks_busy %zu\n", st.tasks_busy);
    put(&b, "# HELP flexascent_store_bytes Bytes of the store's files (databases, WAL).\n"
            "# TYPE flexascent_store_bytes gauge\nflexascent_store_bytes %llu\n", disk_bytes);
    put(&b, "# HELP flexascent_documents_bytes Stored (compressed) specs and results.\n"
            "# TYPE flexascent_documents_bytes gauge\nflexascent_documents_bytes %llu\n",
        st.stored_bytes);
    put(&b, "# HELP flexascent_retention_removed_total Finished jobs removed by retention.\n"
            "# TYPE flexascent_retention_removed_total counter\n"
            "flexascent_retention_removed_total %zu\n", st.removed);
    put(&b, "# HELP flexascent_slow_clients_total Connections closed at --request-timeout.\n"
            "# TYPE flexascent_slow_clients_total counter\nflexascent_slow_clients_total %lu\n",
        atomic_load(&slow_clients));

    put(&b, "# HELP flexascent_job_duration_seconds Wall time of finished flights.\n"
            "# TYPE flexascent_job_duration_seconds histogram\n");
    for (size_t i = 0; i < NBUCKETS; i++)
        put(&b, "flexascent_job_duration_seconds_bucket{le=\"%g\"} %lu\n", buckets[i],
            atomic_load(&dur_bucket[i]));
    unsigned long cnt = atomic_load(&dur_count);
    put(&b, "flexascent_job_duration_seconds_bucket{le=\"+Inf\"} %lu\n", cnt);
    put(&b, "flexascent_job_duration_seconds_sum %.6f\n",
        (double)atomic_load(&dur_sum_us) * 1e-6);
    put(&b, "flexascent_job_duration_seconds_count %lu\n", cnt);

    put(&b, "# HELP flexascent_http_requests_total HTTP requests answered, by status code.\n"
            "# TYPE flexascent_http_requests_total counter\n");
    for (unsigned c = 100; c < 600; c++) {
        unsigned long n = atomic_load(&http_by_code[c]);
        if (n) put(&b, "flexascent_http_requests_total{code=\"%u\"} %lu\n", c, n);
    }
    put(&b, "# HELP flexascent_store_errors_total Failed writes or reads of the job store.\n"
            "# TYPE flexascent_store_errors_total counter\nflexascent_store_errors_total %lu\n",
        store_errors);
    put(&b, "# HELP flexascent_uptime_seconds Seconds since the daemon started.\n"
            "# TYPE flexascent_uptime_seconds gauge\nflexascent_uptime_seconds %.3f\n",
        uptime);
    if (b.oom) { free(b.p); return NULL; }
    if (len) *len = b.len;
    return b.p;
}
