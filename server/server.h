/* flexascentd: the HTTP job service (OGC API - Processes 1.0 core job model).
 *
 * One file per concept:
 *   main.c    flags, signals, start-up and the shutdown order
 *   http.c    libmicrohttpd set-up, the static route table, per-request state, bodies, replies
 *   routes.c  the handlers of every endpoint of shared/API.md
 *   queue.c   the in-memory job index, the bounded job queue and the worker threads
 *   store.c   the SQLite (WAL) job store under --data
 *   metrics.c Prometheus counters; log.c one line per event; uuid.c random v4 job IDs
 *   ui_assets.c the static browser UI (owned by the UI engineer)
 *
 * Threads: MHD's polling threads do I/O only (parse, store, reply); simulations, CSV
 * conversion and figure rendering run on the queue's worker threads.  A request that needs a
 * worker suspends its connection; the worker fills the reply and resumes it.
 *
 * Locks, outer to inner: store mutex (store.c) may be taken while holding nothing else;
 * the queue mutex (queue.c) is never held while calling the store or MHD.
 */
#ifndef FLEXASCENT_SERVER_H
#define FLEXASCENT_SERVER_H

#include <stddef.h>
#include <stdint.h>

#include "../api/api.h"
#include "../engine/flexascent.h"
#include "../render/render.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SRV_NAME "flexascentd"
#define SRV_PROCESS_ID "flight"
#define SRV_BODY_MAX_DEFAULT ((size_t)16 << 20) /* 16 MiB: API.md */

/* ---------------------------------------------------------------------------------------- */
/* Configuration (main.c fills it from the flags; defaults in srv_config_init).              */
/* ---------------------------------------------------------------------------------------- */
typedef struct {
    char host[256];            /* listen address (numeric or a name) */
    unsigned port;
    unsigned workers;          /* worker threads (default: srv_cpus_usable()) */
    unsigned http_threads;     /* MHD thread-pool size */
    char data_dir[1024];       /* SQLite store lives here */
    size_t queue_max;          /* queued (not yet running) jobs before 503 */
    size_t body_max;           /* request body limit in bytes */
    unsigned max_connections;  /* MHD connection limit */
    unsigned conn_timeout;     /* idle seconds before MHD closes a connection */
    char *token;               /* bearer token (malloc'd) or NULL: no auth */
    long store_max_pages;      /* testing: PRAGMA max_page_count (0 = unlimited) */
    size_t figure_cache_bytes; /* PNG cache budget */
    int worker_nice;           /* nice of the worker threads relative to the MHD threads */
} srv_config;

void srv_config_init(srv_config *c);

/* ---------------------------------------------------------------------------------------- */
/* cpus.c: the CPUs this process may use (the default of --workers)                          */
/* ---------------------------------------------------------------------------------------- */
/* The CPUs of the affinity mask (sched_getaffinity), lowered to the cgroup CPU bandwidth
 * limit rounded up (v2 cpu.max, v1 cpu.cfs_quota_us / cpu.cfs_period_us).  At least 1. */
unsigned srv_cpus_usable(void);
/* CPUS lowered to the cgroup CPU bandwidth limit of the process, read from ROOT/proc/self/cgroup
 * and the hierarchies under ROOT/sys/fs/cgroup (ROOT "" for the real ones; a directory of
 * fixtures in tests).  The tightest limit along the cgroup's path up to the root counts;
 * unreadable files mean no limit.  At least 1. */
unsigned srv_cpus_limit(const char *root, unsigned cpus);

/* ---------------------------------------------------------------------------------------- */
/* log.c: one line per event on stderr: "2026-01-01T00:00:00.000Z flexascentd: ..."         */
/* ---------------------------------------------------------------------------------------- */
void srv_log(const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 1, 2)))
#endif
    ;
/* Wall-clock seconds since the epoch; monotonic seconds (for durations). */
double srv_now(void);
double srv_mono(void);
/* RFC 3339 UTC with milliseconds into buf (>= 32 bytes); t <= 0 gives "". */
void srv_rfc3339(double t, char *buf, size_t len);

/* ---------------------------------------------------------------------------------------- */
/* uuid.c                                                                                     */
/* ---------------------------------------------------------------------------------------- */
/* Random version-4 UUID (getrandom) in lower-case canonical form; 0 or -1 on failure. */
int srv_uuid_v4(char out[37]);
/* 1 when s is a canonical lower- or upper-case UUID of 36 characters. */
int srv_uuid_valid(const char *s);

/* ---------------------------------------------------------------------------------------- */
/* metrics.c                                                                                  */
/* ---------------------------------------------------------------------------------------- */
void srv_metrics_http(unsigned status);
void srv_metrics_job_duration(double seconds);
void srv_metrics_store_error(void);
/* Prometheus text exposition (malloc'd, free()); NULL on no memory. */
char *srv_metrics_text(size_t *len);

/* ---------------------------------------------------------------------------------------- */
/* store.c: SQLite under --data (jobs.db, WAL).  Every function is thread-safe (one mutex)   */
/* and returns 0 on success, -1 on failure with the message in srv_store_error().            */
/* ---------------------------------------------------------------------------------------- */
typedef struct srv_store srv_store;

typedef enum {
    SRV_ACCEPTED = 0, SRV_RUNNING, SRV_SUCCESSFUL, SRV_FAILED, SRV_DISMISSED, SRV_NSTATUS
} srv_status;
const char *srv_status_name(srv_status s);
int srv_status_parse(const char *name, size_t len); /* -1 when unknown */

/* A job row as loaded at start-up (strings borrowed for the callback's duration). */
typedef struct {
    const char *id, *spec, *message, *name;
    srv_status status;
    double created, started, finished, updated, progress;
    int has_result; /* a result document is stored (successful, or a failed flight's partial
                       history) */
} srv_job_row;

/* Open (creating when needed) dir/jobs.db; dir is created (0700) when missing and locked
 * (flock on dir/lock, held until close: one daemon per data directory).  max_pages > 0 caps
 * the database (testing the disk-full path).  err gets a message on failure. */
int srv_store_open(const char *dir, long max_pages, srv_store **out, char *err, size_t errlen);
void srv_store_close(srv_store **pp);
/* Copy the write-ahead logs back into the database files (passive: never blocks a writer);
 * called by the workers between jobs, so no request thread pays for it. */
void srv_store_checkpoint(srv_store *s);
/* Last error of this thread's call, or "" (thread-local copy). */
const char *srv_store_error(void);
/* 1 when the last write failed (for /health); cleared by the next good write. */
int srv_store_failing(const srv_store *s);

int srv_store_insert(srv_store *s, const char *id, const char *spec, const char *name,
                     double created);
/* accepted -> running. */
int srv_store_running(srv_store *s, const char *id, double started);
int srv_store_progress(srv_store *s, const char *id, double progress, double updated);
/* running -> successful with the result, in one transaction.  *gone = 1 when the job was no
 * longer accepted/running (dismissed meanwhile): nothing is written. */
int srv_store_succeed(srv_store *s, const char *id, double finished, const char *message,
                      const char *result, size_t result_len, int *gone);
int srv_store_fail(srv_store *s, const char *id, double finished, const char *message);
/* running -> failed with the flight's partial result document, in one transaction. */
int srv_store_fail_result(srv_store *s, const char *id, double finished, const char *message,
                          const char *result, size_t result_len);
/* Any status -> dismissed; its result (if any) is deleted in the same transaction. */
int srv_store_dismiss(srv_store *s, const char *id, double finished, const char *message);
/* running -> accepted (shutdown or a failed start: it will run again). */
int srv_store_requeue(srv_store *s, const char *id, double updated);
/* The result text of a job (malloc'd, free()); *text NULL and -2 when there is none (not
 * finished, dismissed), -1 on a store error. */
int srv_store_result(srv_store *s, const char *id, char **text, size_t *len);
/* Spec text (malloc'd) of a job; -2 unknown job, -1 store error. */
int srv_store_spec(srv_store *s, const char *id, char **text, size_t *len);
/* Calls fn for every job, oldest first; stops at a nonzero return. */
int srv_store_load(srv_store *s, int (*fn)(const srv_job_row *row, void *ud), void *ud);

/* ---------------------------------------------------------------------------------------- */
/* HTTP request state and replies (http.c); handlers (routes.c).                              */
/* ---------------------------------------------------------------------------------------- */
typedef struct srv_request srv_request;

/* A reply prepared by a handler or a worker; sent by http.c. */
typedef struct {
    unsigned status;
    char *body;               /* malloc'd (owned) */
    size_t len;
    const char *content_type; /* static string */
    size_t n_headers;
    char headers[4][2][160];  /* extra headers: name, value */
} srv_reply;

void srv_reply_clear(srv_reply *r);
/* Take ownership of body (malloc'd).  Returns 0, or -1 when body is NULL (no memory: the reply
 * becomes a 500). */
int srv_reply_set(srv_reply *r, unsigned status, const char *content_type, char *body,
                  size_t len);
int srv_reply_copy(srv_reply *r, unsigned status, const char *content_type, const void *data,
                   size_t len);
void srv_reply_header(srv_reply *r, const char *name, const char *value);
/* RFC 7807 problem: type is a slug ("result-not-ready") or a full URI; errors_json is a JSON
 * array text (borrowed) or NULL.  extra (may be NULL) is a JSON object text whose members are
 * merged in (e.g. {"jobID": ...}). */
void srv_reply_problem(srv_reply *r, unsigned status, const char *type, const char *title,
                       const char *detail, const char *errors_json);
/* Add member name = json (serialized JSON, borrowed) to the serialized object obj (malloc'd,
 * consumed); returns the new text (malloc'd) or NULL on no memory. */
char *srv_json_splice(char *obj, const char *name, const char *json);
/* Spec issues -> 400 problem with errors[]. */
void srv_reply_issues(srv_reply *r, unsigned status, const char *type, const char *title,
                      const api_issues *is);

typedef enum { SRV_DONE = 0, SRV_SUSPENDED = 1 } srv_handled;
typedef srv_handled (*srv_handler)(srv_request *rq);

typedef struct {
    const char *method;   /* "GET", "POST", "DELETE" */
    const char *path;     /* '*' matches one path segment */
    srv_handler handler;
    size_t body_max;      /* 0: no body; SIZE_MAX: --body-max */
    int open;             /* 1: no token needed (health, UI) */
} srv_route;

/* Request accessors (http.c). */
const char *srv_req_param(const srv_request *rq, int i); /* i-th '*' segment */
const char *srv_req_arg(const srv_request *rq, const char *name);  /* query argument */
const char *srv_req_header(const srv_request *rq, const char *name);
const char *srv_req_body(const srv_request *rq, size_t *len);
const char *srv_req_path(const srv_request *rq);
srv_reply *srv_req_reply(srv_request *rq);
/* Suspend the connection (call from a handler before handing rq to a worker). */
void srv_req_suspend(srv_request *rq);
/* From any thread: the reply is ready; resume the suspended connection.  rq must not be
 * touched afterwards by the caller. */
void srv_req_resume(srv_request *rq);

/* The daemon context shared by every handler. */
typedef struct srv_queue srv_queue;
typedef struct {
    const srv_config *cfg;
    srv_store *store;
    srv_queue *queue;
    double started;       /* srv_now() at start */
} srv_ctx;
extern srv_ctx srv_g;     /* the one daemon context (set by main before MHD starts) */

typedef struct srv_http srv_http;
int srv_http_start(const srv_config *cfg, srv_http **out);
/* Stop accepting new connections (keeps the existing ones). */
void srv_http_quiesce(srv_http *h);
/* Requests that were suspended (waiting for a worker) and are not completed yet: shutdown
 * waits for their replies to leave. */
size_t srv_http_suspended(const srv_http *h);
void srv_http_stop(srv_http **pp);

/* Routes (routes.c) used by the table in http.c. */
srv_handled srv_route_root(srv_request *rq);
srv_handled srv_route_ui(srv_request *rq);
srv_handled srv_route_conformance(srv_request *rq);
srv_handled srv_route_processes(srv_request *rq);
srv_handled srv_route_process(srv_request *rq);
srv_handled srv_route_execute(srv_request *rq);
srv_handled srv_route_jobs(srv_request *rq);
srv_handled srv_route_job(srv_request *rq);
srv_handled srv_route_dismiss(srv_request *rq);
srv_handled srv_route_results(srv_request *rq);
srv_handled srv_route_figure(srv_request *rq);
srv_handled srv_route_health(srv_request *rq);
srv_handled srv_route_metrics(srv_request *rq);

/* ---------------------------------------------------------------------------------------- */
/* queue.c: jobs in memory, the bounded queue and the workers.                               */
/* ---------------------------------------------------------------------------------------- */

/* A snapshot of a job's status info (copied under the queue lock). */
typedef struct {
    char id[37];
    srv_status status;
    double created, started, finished, updated, progress;
    char message[256];
    char name[128];  /* the spec's "name" (may be empty) */
    int has_result;  /* a result document is stored: successful, or a failed flight's partial
                        history up to the failure */
} srv_job_info;

/* Work other than a flight, run on a worker ahead of queued flights. */
typedef enum { SRV_TASK_RENDER = 0, SRV_TASK_CSV, SRV_TASK_SELECT } srv_task_kind;
typedef struct srv_task {
    srv_task_kind kind;
    char job_id[37];
    char figure[32];
    render_params params;
    char *variables;          /* malloc'd or NULL */
    size_t stride;
    char cache_key[128];      /* figures: the PNG cache key */
    srv_request *rq;          /* suspended request to fill and resume */
    struct srv_task *next;
} srv_task;

int srv_queue_create(const srv_config *cfg, srv_store *store, srv_queue **out);
/* Load the store's jobs: finished ones into the index, accepted/running ones re-queued. */
int srv_queue_restore(srv_queue *q, size_t *requeued);
int srv_queue_start(srv_queue *q);
/* Shutdown: refuse new work, cancel running flights (they go back to accepted in the store),
 * join the workers, then answer every still-suspended request with 503. */
void srv_queue_shutdown(srv_queue *q);
void srv_queue_free(srv_queue **pp);

typedef enum {
    SRV_SUBMIT_OK = 0, SRV_SUBMIT_FULL, SRV_SUBMIT_STORE, SRV_SUBMIT_NOMEM, SRV_SUBMIT_CLOSED
} srv_submit_result;
/* Create a job for a validated spec: spec_text (the "inputs" text as sent) is stored, and the
 * worker parses it again when the job runs.  waiter: a suspended request answered when the
 * job ends (sync execution) or NULL.  info receives the new job's status info. */
srv_submit_result srv_queue_submit(srv_queue *q, const char *spec_text, const char *name,
                                   srv_request *waiter,
                                   srv_job_info *info);
/* 0 and info filled, or -1 for an unknown job. */
int srv_queue_info(srv_queue *q, const char *id, srv_job_info *info);
/* Newest first, filtered by a status bit mask (bit i = srv_status i); returns the count. */
size_t srv_queue_list(srv_queue *q, unsigned status_mask, size_t limit, srv_job_info **out);
/* Dismiss: queued -> removed, running -> cancelled, finished -> results deleted.  Returns 0
 * with info updated, -1 unknown job, -2 store failure. */
int srv_queue_dismiss(srv_queue *q, const char *id, srv_job_info *info);
/* Hand a task to the workers; SRV_SUBMIT_FULL when the task lane is full. */
srv_submit_result srv_queue_task(srv_queue *q, srv_task *task);
void srv_task_free(srv_task *t);

typedef struct {
    size_t workers, busy, queued, tasks, queue_max;
    size_t by_status[SRV_NSTATUS];
} srv_queue_stats;
void srv_queue_stats_get(srv_queue *q, srv_queue_stats *st);

/* Figure PNG cache (queue.c): copy out on hit (0), -1 on miss. */
int srv_figcache_get(const char *key, char **png, size_t *len);

/* ---------------------------------------------------------------------------------------- */
/* ui_assets.c: static files of the browser UI.  path "/" is the page for GET /.             */
/* ---------------------------------------------------------------------------------------- */
typedef struct {
    const char *path;          /* "/", "/ui/app.js", ... */
    const char *content_type;
    const unsigned char *data;
    size_t len;
} srv_asset;
extern const srv_asset srv_ui_assets[]; /* terminated by an entry with path NULL */

#ifdef __cplusplus
}
#endif
#endif
