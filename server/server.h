/* flexascentd: the HTTP job service (OGC API - Processes 1.0 core job model).
 *
 * One file per concept; data flows down this list, never back up:
 *   main.c      flags, signals, start-up and the shutdown order
 *   http.c      libmicrohttpd set-up, the static route table, per-request state, bodies
 *   guard.c     who may ask: Host, Origin (CORS), Content-Type, the bearer token
 *   conns.c     slow clients: the deadline for a whole request (a reaper thread)
 *   routes.c    the handlers of the job, result, figure and operations endpoints
 *   submit.c    POST /processes/flight/execution (the body's JSON scanner, the budgets)
 *   present.c   outcomes -> HTTP: the one table of status codes and problem types, replies
 *   schedule.c  the job index, the bounded queues, the worker threads, status, retention
 *   execute.c   one flight, figure or conversion in, a neutral outcome out (no HTTP)
 *   figcache.c  the PNG cache (an object of the daemon context)
 *   store.c     the SQLite (WAL) job store under --data; codec.c compression of documents
 *   metrics.c   Prometheus counters; log.c one line per event; uuid.c job IDs;
 *   status.c    the names of the job states; ui_assets.c the static browser UI
 *   openapi.c   the OpenAPI document (server/openapi.json, embedded); negotiate.c Accept
 *
 * Threads: MHD's polling threads do I/O only (parse, store, reply); simulations, CSV
 * conversion and figure rendering run on the schedule's worker threads.  A request that needs a
 * worker suspends its connection; the worker's outcome is handed back through the deliver
 * function given to the schedule (http.c's srv_http_deliver), which presents it and resumes
 * the connection.
 *
 * Locks, outer to inner: the schedule's mutex is never held while calling the store, the
 * engine, the renderer or MHD; the store's mutexes are leaves.
 */
#ifndef FLEXASCENT_SERVER_H
#define FLEXASCENT_SERVER_H

#include <stdarg.h>
#include <stdatomic.h>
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
#define SRV_PROCESS_CAMPAIGN "campaign"

/* ---------------------------------------------------------------------------------------- */
/* Limits and defaults: their one home (docs/server.md lists them with the flags).            */
/* ---------------------------------------------------------------------------------------- */
#define SRV_BODY_MAX_DEFAULT ((size_t)16 << 20)       /* 16 MiB: API.md */
#define SRV_QUEUE_MAX_DEFAULT 1000
#define SRV_HTTP_THREADS_DEFAULT 4
#define SRV_MAX_CONNECTIONS_DEFAULT 1000
/* Connections one client address may hold: a browser opens 6, the test suites 50 at once. */
#define SRV_PER_IP_CONNECTIONS_DEFAULT 128
#define SRV_IDLE_TIMEOUT_DEFAULT 60                   /* seconds without a byte */
/* Seconds for a whole request (line, headers, body) to arrive: 16 MiB at 0.5 MiB/s. */
#define SRV_REQUEST_TIMEOUT_DEFAULT 30
#define SRV_FIGURE_CACHE_DEFAULT ((size_t)32 << 20)
#define SRV_WORKER_NICE_DEFAULT 19
/* Threads for figures and conversions (a browser asks for several figures at once). */
#define SRV_TASK_THREADS_DEFAULT 2
/* The largest result document a job may produce, estimated from its spec at submission
 * (api_result_size_bound).  SQLite stores a value of at most 1e9 bytes (SQLITE_MAX_LENGTH),
 * and a document is built, compressed and served whole in memory: half of that limit keeps
 * the storable ones a worker or a reader holds at a few hundred MB.  (140,000 samples of the
 * example with its envelope, ~380 MB, still fly.) */
#define SRV_RESULT_MAX_DEFAULT ((size_t)512 << 20)
/* Wall-clock seconds one flight may run before it is stopped (failed, history kept). */
#define SRV_JOB_TIME_MAX_DEFAULT 600.0
/* Retention: finished jobs kept (0 = no limit); age and bytes are off by default. */
#define SRV_RETAIN_JOBS_DEFAULT 10000
/* Members (items x azimuths) of one campaign job: a campaign is one job of one worker, its
 * members' rows and the statistics are built in memory (about 2 KB a member); larger studies
 * run with `flexascent campaign --shard` on a cluster (docs/campaign.md). */
#define SRV_CAMPAIGN_MEMBERS_MAX 100000
/* Query parameters in one request (the most any endpoint takes is 8). */
#define SRV_QUERY_ARGS_MAX 32
/* Names given by --allow-host and origins given by --allow-origin. */
#define SRV_NAMES_MAX 16
#define SRV_NAME_LEN 256

/* ---------------------------------------------------------------------------------------- */
/* Configuration (main.c fills it from the flags; defaults in srv_config_init).              */
/* ---------------------------------------------------------------------------------------- */
typedef struct {
    char host[SRV_NAME_LEN];   /* listen address (numeric or a name) */
    unsigned port;
    unsigned workers;          /* worker threads (default: srv_cpus_usable()) */
    unsigned task_threads;     /* threads for figures and conversions */
    unsigned http_threads;     /* MHD thread-pool size */
    char data_dir[1024];       /* SQLite store lives here */
    size_t queue_max;          /* queued (not yet running) jobs before 503 */
    size_t body_max;           /* request body limit in bytes */
    unsigned max_connections;  /* MHD connection limit */
    unsigned per_ip_connections; /* connections per client address (0: no limit) */
    unsigned conn_timeout;     /* idle seconds before MHD closes a connection */
    unsigned request_timeout;  /* seconds for a whole request to arrive (0: off) */
    char *token;               /* bearer token (malloc'd) or NULL: no auth */
    long store_max_pages;      /* testing: PRAGMA max_page_count (0 = unlimited) */
    size_t figure_cache_bytes; /* PNG cache budget */
    int worker_nice;           /* nice of the worker threads while they fly (relative) */
    size_t result_max;         /* estimated result document bytes above which a spec is refused */
    double job_time_max;       /* wall seconds per flight (0: no limit) */
    size_t retain_jobs;        /* finished jobs kept (0: no limit) */
    double retain_age;         /* seconds a finished job is kept (0: no limit) */
    unsigned long long retain_bytes; /* stored bytes of finished jobs kept (0: no limit) */
    char allow_hosts[SRV_NAMES_MAX][SRV_NAME_LEN];     /* --allow-host */
    size_t n_allow_hosts;
    char allow_origins[SRV_NAMES_MAX][SRV_NAME_LEN];   /* --allow-origin */
    size_t n_allow_origins;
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
/* The CLOCK_REALTIME time `seconds` from now, for pthread_cond_timedwait. */
struct timespec;
void srv_deadline(struct timespec *ts, double seconds);
/* RFC 3339 UTC with milliseconds into buf (>= 32 bytes); t <= 0 gives "". */
void srv_rfc3339(double t, char *buf, size_t len);

/* uuid.c: random version-4 UUID (getrandom), lower case; 0 or -1.  srv_uuid_valid: 1 when s
 * is a canonical UUID of 36 characters. */
int srv_uuid_v4(char out[37]);
int srv_uuid_valid(const char *s);

/* ---------------------------------------------------------------------------------------- */
/* status.c: job states                                                                       */
/* ---------------------------------------------------------------------------------------- */
typedef enum {
    SRV_ACCEPTED = 0, SRV_RUNNING, SRV_SUCCESSFUL, SRV_FAILED, SRV_DISMISSED, SRV_NSTATUS
} srv_status;
const char *srv_status_name(srv_status s);
int srv_status_parse(const char *name, size_t len); /* -1 when unknown */
/* 1 for the states a job never leaves by itself (successful, failed, dismissed). */
int srv_status_final(srv_status s);
/* Copy src into dst of cap bytes as well-formed UTF-8: cut at a character boundary when it
 * does not fit, a byte that is not UTF-8 becomes '?' (status infos are JSON: half a
 * character would make every listing invalid). */
void srv_copy_text(char *dst, size_t cap, const char *src);

/* ---------------------------------------------------------------------------------------- */
/* Outcomes: what a route, a worker or the HTTP layer concluded, without HTTP.  present.c     */
/* maps each to its status code, problem type and title through this one list.               */
/*   X(NAME, HTTP status, problem slug (NULL: not a problem), title, Retry-After seconds)    */
/* ---------------------------------------------------------------------------------------- */
#define SRV_OUTCOME_LIST(X)                                                                     \
    X(OK, 200, NULL, "OK", 0)                                                                   \
    X(CREATED, 201, NULL, "Created", 0)                                                         \
    X(NO_CONTENT, 204, NULL, "No content", 0)                                                   \
    X(BAD_JSON, 400, "bad-json", "Bad JSON", 0)                                                 \
    X(BAD_REQUEST, 400, "bad-request", "Bad execute request", 0)                                \
    X(INVALID_SPEC, 400, "invalid-spec", "Invalid job spec", 0)                                 \
    X(BAD_PARAMETERS, 400, "bad-parameters", "Bad query parameters", 0)                         \
    X(BAD_FIGURE_PARAMETERS, 400, "bad-figure-parameters", "Bad figure parameters", 0)          \
    X(BAD_SOUNDING, 400, "bad-sounding", "Sounding file not readable", 0)                       \
    X(UNAUTHORIZED, 401, "unauthorized", "Unauthorized", 0)                                     \
    X(FORBIDDEN_ORIGIN, 403, "forbidden-origin", "Cross-origin request refused", 0)             \
    X(NO_SUCH_JOB, 404, "no-such-job", "No such job", 0)                                        \
    X(NO_SUCH_PROCESS, 404, "no-such-process", "No such process", 0)                            \
    X(NO_SUCH_FIGURE, 404, "no-such-figure", "No such figure", 0)                               \
    X(NOT_FOUND, 404, "not-found", "Not found", 0)                                              \
    X(RESULT_NOT_READY, 404, "result-not-ready", "Result not ready", 0)                         \
    X(METHOD_NOT_ALLOWED, 405, "method-not-allowed", "Method not allowed", 0)                   \
    X(JOB_DISMISSED, 410, "job-dismissed", "Job dismissed", 0)                                  \
    X(BODY_TOO_LARGE, 413, "body-too-large", "Request body too large", 0)                       \
    X(UNSUPPORTED_MEDIA_TYPE, 415, "unsupported-media-type", "Unsupported media type", 0)       \
    X(MISDIRECTED, 421, "misdirected-request", "Host not served here", 0)                       \
    X(FLIGHT_FAILED, 422, "flight-failed", "The flight failed", 0)                              \
    X(CAMPAIGN_FAILED, 422, "campaign-failed", "The campaign failed", 0)                        \
    X(QUERY_TOO_LARGE, 431, "query-too-large", "Too many query parameters", 0)                  \
    X(NO_MEMORY, 500, "no-memory", "Out of memory", 0)                                          \
    X(RESULT_UNREADABLE, 500, "result-unreadable", "Stored result unreadable", 0)               \
    X(RENDERER_UNAVAILABLE, 500, "renderer-unavailable", "Renderer unavailable", 0)             \
    X(RENDER_FAILED, 500, "render-failed", "Rendering failed", 0)                               \
    X(INTERNAL, 500, "internal", "Internal error", 0)                                           \
    X(QUEUE_FULL, 503, "queue-full", "Queue full", 2)                                           \
    X(BUSY, 503, "busy", "Too many pending tasks", 2)                                           \
    X(STORE_UNAVAILABLE, 503, "store-unavailable", "Job store unavailable", 30)                 \
    X(SHUTTING_DOWN, 503, "shutting-down", "Service shutting down", 5)

typedef enum {
#define SRV_OUTCOME_ENUM(name, status, slug, title, retry) SRV_OUT_##name,
    SRV_OUTCOME_LIST(SRV_OUTCOME_ENUM)
#undef SRV_OUTCOME_ENUM
    SRV_NOUTCOMES
} srv_code;

/* An outcome: a code, and either a payload (OK, CREATED) or the detail of a problem. */
typedef struct {
    srv_code code;
    char *body;                 /* payload (malloc'd, owned) or NULL */
    size_t len;
    const char *content_type;   /* static string, for the payload */
    const char *cache_control;  /* static string or NULL (default: no-store) */
    char *errors;               /* JSON array [{"path","message"}] (malloc'd, owned) or NULL */
    char detail[704];
} srv_outcome;

void srv_outcome_init(srv_outcome *o);
void srv_outcome_clear(srv_outcome *o); /* frees body and errors; back to init */
/* A problem outcome with a printf detail (replaces whatever o held). */
void srv_outcome_fail(srv_outcome *o, srv_code code, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
void srv_outcome_vfail(srv_outcome *o, srv_code code, const char *fmt, va_list ap)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 0)))
#endif
    ;
/* A problem outcome listing every issue in errors[] (the detail names the first or counts). */
void srv_outcome_issues(srv_outcome *o, srv_code code, const api_issues *is);
/* A payload outcome: takes body (malloc'd; NULL becomes NO_MEMORY). */
void srv_outcome_payload(srv_outcome *o, srv_code code, const char *content_type, char *body,
                         size_t len);

/* ---------------------------------------------------------------------------------------- */
/* Replies (present.c): what http.c sends.                                                    */
/* ---------------------------------------------------------------------------------------- */
typedef struct {
    unsigned status;
    char *body;               /* malloc'd (owned) */
    size_t len;
    const char *content_type; /* static string */
    size_t n_headers;
    char headers[8][2][SRV_NAME_LEN]; /* extra headers: name, value */
} srv_reply;

void srv_reply_clear(srv_reply *r);
void srv_reply_header(srv_reply *r, const char *name, const char *value);
/* The reply for outcome o (consumed: o is cleared): its status from the outcome table, the
 * payload, or an RFC 7807 problem {type, title, status, detail[, errors]} with Retry-After
 * where the table gives one.  r keeps the headers it already has. */
void srv_present(srv_reply *r, srv_outcome *o);
/* Status code and problem slug of an outcome (for logs and tests of the table). */
unsigned srv_code_status(srv_code c);
/* Add member name = json (serialized JSON, borrowed) to the serialized object obj (malloc'd,
 * consumed); returns the new text (malloc'd) or NULL on no memory. */
char *srv_json_splice(char *obj, const char *name, const char *json);

/* ---------------------------------------------------------------------------------------- */
/* metrics.c: counters (no other server file is read: gauges are handed in).                 */
/* ---------------------------------------------------------------------------------------- */
typedef struct {
    size_t workers, task_threads, busy, tasks_busy, queued, tasks, queue_max;
    size_t by_status[SRV_NSTATUS];
    unsigned long long stored_bytes; /* documents of the jobs the daemon knows */
    size_t removed;                  /* jobs removed by the retention policy */
} srv_sched_stats;

void srv_metrics_http(unsigned status);
void srv_metrics_job_duration(double seconds);
void srv_metrics_slow_client(void);
/* Prometheus text exposition (malloc'd, free()); NULL on no memory.  store_errors and
 * disk_bytes come from the store, st from the schedule. */
char *srv_metrics_text(const srv_sched_stats *st, unsigned long store_errors,
                       unsigned long long disk_bytes, double uptime, size_t *len);

/* ---------------------------------------------------------------------------------------- */
/* codec.c: stored documents are compressed (zstd; docs/server.md "Disk" has the measurement) */
/* ---------------------------------------------------------------------------------------- */
enum { SRV_CODEC_PLAIN = 0, SRV_CODEC_ZSTD = 1 };
/* Compress len bytes: *out (malloc'd) of *out_len bytes; returns the codec used, or -1 on
 * no memory. */
int srv_codec_pack(const void *data, size_t len, void **out, size_t *out_len);
/* Decompress a stored document into a NUL-terminated text (malloc'd) of *text_len bytes;
 * 0, or -1 (corrupt, unknown codec, larger than max_len, no memory) with why in err. */
int srv_codec_unpack(int codec, const void *data, size_t len, size_t max_len, char **text,
                     size_t *text_len, char *err, size_t errlen);

/* ---------------------------------------------------------------------------------------- */
/* store.c: SQLite under --data: jobs.db (jobs, specs) and results.db, WAL.  Every function  */
/* is thread-safe and returns 0 on success, -1 on failure with the message in               */
/* srv_store_error().                                                                         */
/* ---------------------------------------------------------------------------------------- */
typedef struct srv_store srv_store;

/* A job row as loaded at start-up (strings borrowed for the callback's duration). */
typedef struct {
    const char *id, *message, *name;
    srv_status status;
    double created, started, finished, updated, progress;
    int has_result;           /* a result document is stored */
    unsigned long long bytes; /* stored bytes of its spec and result */
    int campaign;             /* process "campaign" (else "flight") */
    size_t members_done, members_total, members_stored; /* campaigns */
} srv_job_row;

/* Open (creating or upgrading when needed) dir/jobs.db and dir/results.db; dir is created
 * (0700) when missing and locked (flock on dir/lock, held until close: one daemon per data
 * directory).  max_pages > 0 caps each database (testing the disk-full path). */
int srv_store_open(const char *dir, long max_pages, srv_store **out, char *err, size_t errlen);
/* Checkpoints and truncates the write-ahead logs, then closes. */
void srv_store_close(srv_store **pp);
/* Copy the write-ahead logs into the database files.  truncate = 0: passive (never waits for
 * a reader or a writer; run by the housekeeper after every job); 1: also empties the log files
 * (waits up to 100 ms for writers; run when the daemon is idle).  Returns 0, or -1 (busy, I/O
 * error). */
int srv_store_checkpoint(srv_store *s, int truncate);
/* Last error of this thread's call, or "" (thread-local copy). */
const char *srv_store_error(void);
/* 1 when the last write failed (for /health); cleared by the next good write. */
int srv_store_failing(const srv_store *s);
unsigned long srv_store_errors(const srv_store *s); /* failed reads and writes so far */
/* Bytes of the store's files (databases and write-ahead logs). */
unsigned long long srv_store_disk_bytes(const srv_store *s);

/* A new accepted job and its spec (compressed), in one transaction; *bytes gets the stored
 * size. */
int srv_store_insert(srv_store *s, const char *id, const char *spec, size_t spec_len,
                     const char *name, const char *process, size_t members_total,
                     double created, unsigned long long *bytes);
/* Status updates: narrow UPDATEs of the jobs row (the spec is written once, at insert). */
int srv_store_running(srv_store *s, const char *id, double started);  /* accepted -> running */
int srv_store_progress(srv_store *s, const char *id, double progress, double updated);
/* Campaigns: progress and members done (a narrow UPDATE of the jobs row); each finished
 * member's one-member document (compressed) in results.db, replacing a row of the same member
 * (INSERT OR REPLACE: a member flown again after a restart); the stored members in index order
 * (fn gets each text, borrowed; a nonzero return stops: 1); the stored members deleted (done
 * by finish, fail, dismiss and remove too). */
int srv_store_members_progress(srv_store *s, const char *id, size_t done, double progress,
                               double updated);
int srv_store_member_put(srv_store *s, const char *id, size_t member, const char *doc,
                         size_t len);
int srv_store_members(srv_store *s, const char *id,
                      int (*fn)(size_t member, const char *doc, size_t len, void *ud), void *ud);
int srv_store_members_clear(srv_store *s, const char *id);
/* running -> successful (keep = 1) or failed with the result document (compressed) stored
 * first; the spec is deleted with the status change (the document echoes the spec as run).
 * *gone = 1 when the job was no longer accepted/running (dismissed meanwhile): the document is
 * removed again.  *bytes gets the stored size of the document. */
int srv_store_finish(srv_store *s, const char *id, srv_status status, double finished,
                     const char *message, const char *doc, size_t doc_len, int *gone,
                     unsigned long long *bytes);
/* running -> failed without a document (the spec is deleted). */
int srv_store_fail(srv_store *s, const char *id, double finished, const char *message);
/* Any status -> dismissed; its spec and result are deleted in the same transactions. */
int srv_store_dismiss(srv_store *s, const char *id, double finished, const char *message);
/* running -> accepted (shutdown or a failed start: it will run again). */
int srv_store_requeue(srv_store *s, const char *id, double updated);
/* Remove a finished job entirely (retention). */
int srv_store_remove(srv_store *s, const char *id);
/* Give the pages freed by removals back to the file system (incremental vacuum). */
void srv_store_compact(srv_store *s);
/* The result document of a job (malloc'd, NUL-terminated, free()); -2 when there is none,
 * -1 on a store error. */
int srv_store_result(srv_store *s, const char *id, char **text, size_t *len);
/* Spec text (malloc'd) of a job; -2 when there is none (finished), -1 store error. */
int srv_store_spec(srv_store *s, const char *id, char **text, size_t *len);
/* Calls fn for every job, oldest first; stops at a nonzero return. */
int srv_store_load(srv_store *s, int (*fn)(const srv_job_row *row, void *ud), void *ud);

/* ---------------------------------------------------------------------------------------- */
/* figcache.c: PNGs by key, least recently used out first, bounded in bytes.                 */
/* ---------------------------------------------------------------------------------------- */
typedef struct srv_figcache srv_figcache;
int srv_figcache_create(size_t budget, srv_figcache **out);
void srv_figcache_free(srv_figcache **pp);
/* Copy out on a hit (0, *png malloc'd), -1 on a miss. */
int srv_figcache_get(srv_figcache *c, const char *key, char **png, size_t *len);
/* Keep a copy (a figure over a quarter of the budget is not kept). */
void srv_figcache_put(srv_figcache *c, const char *key, const unsigned char *png, size_t len);
/* Drop every figure of one job (its results were deleted). */
void srv_figcache_forget(srv_figcache *c, const char *job_id);

/* ---------------------------------------------------------------------------------------- */
/* execute.c: the work of a worker, without HTTP.                                             */
/* ---------------------------------------------------------------------------------------- */
typedef struct srv_exec srv_exec;   /* one per worker: its renderer and last result read */

/* Work other than a flight, run on a task thread.  SRV_TASK_CALL runs call(waiter), which
 * delivers to the waiter itself (a request handler moved off the MHD threads). */
typedef enum { SRV_TASK_RENDER = 0, SRV_TASK_CSV, SRV_TASK_SELECT, SRV_TASK_CALL } srv_task_kind;
typedef struct srv_task {
    srv_task_kind kind;
    char job_id[37];
    char figure[32];
    render_params params;
    char *variables;          /* malloc'd or NULL */
    size_t stride;
    char cache_key[160];      /* figures: the PNG cache key */
    int campaign;             /* the job is a campaign: its document is a campaign result */
    void *waiter;             /* the suspended request to deliver the outcome to */
    void (*call)(void *waiter); /* SRV_TASK_CALL: the work */
    struct srv_task *next;
} srv_task;
void srv_task_free(srv_task *t);

/* How a flight ended, for the schedule to record. */
typedef enum { SRV_FLIGHT_SUCCESSFUL = 0, SRV_FLIGHT_FAILED, SRV_FLIGHT_CANCELLED } srv_flight_end;
typedef struct {
    srv_flight_end end;
    char *document;           /* result document (malloc'd) or NULL: nothing to keep */
    size_t len;
    char message[512];        /* status message: "successful in ...", or why it failed */
    double wall;              /* seconds of flight; and of writing the document */
    double write;
} srv_flight;

/* Why the schedule cancels a flight (written before the cancel flag). */
enum { SRV_WHY_NONE = 0, SRV_WHY_DISMISS, SRV_WHY_SHUTDOWN, SRV_WHY_TIMEOUT };

int srv_exec_create(srv_store *store, srv_figcache *figs, srv_exec **out);
void srv_exec_free(srv_exec **pp);
/* Fly job id from its stored spec.  cancel is the flag the engine polls; a cancelled flight
 * gets its document only when keep_if_cancelled() says so (a flight stopped at the run-time
 * limit keeps its history; a dismissed one does not). */
void srv_exec_flight(srv_exec *x, const char *id, const atomic_int *cancel,
                     fa_progress_fn progress, void *progress_ud,
                     int (*keep_if_cancelled)(void *ud), void *keep_ud, srv_flight *out);
void srv_flight_clear(srv_flight *f);
/* Fly campaign job id from its stored spec on `threads` threads: only the members not stored
 * yet (a restart resumes), each stored as it finishes; then the result document assembled from
 * the stored members (camp_assemble: identical to an uninterrupted run).  progress(done, total)
 * counts the stored members (called as each finishes).  A cancelled campaign ends
 * SRV_FLIGHT_CANCELLED without a document, its members stored so far kept (a shutdown resumes
 * from them). */
void srv_exec_campaign(srv_exec *x, const char *id, unsigned threads, const atomic_int *cancel,
                       void (*progress)(size_t done, size_t total, void *ud), void *progress_ud,
                       srv_flight *out);
/* Run a figure or conversion task into *out. */
void srv_exec_task(srv_exec *x, const srv_task *t, srv_outcome *out);

/* ---------------------------------------------------------------------------------------- */
/* schedule.c: jobs in memory, the bounded queues, the workers, retention.                    */
/* ---------------------------------------------------------------------------------------- */

/* A snapshot of a job's status info (copied under the schedule's lock). */
typedef struct {
    char id[37];
    srv_status status;
    double created, started, finished, updated, progress;
    char message[256];
    char name[128];  /* the spec's "name" (may be empty) */
    int has_result;  /* a result document is stored: successful, or a failed flight's partial
                        history up to the failure */
    int campaign;    /* process "campaign" (else "flight") */
    size_t members_done, members_total; /* campaigns: members flown (stored) and all */
} srv_job_info;

typedef struct srv_sched srv_sched;
/* Hands an outcome to a suspended request (from a worker or the shutdown path): presents it
 * and resumes the connection; o is consumed. */
typedef void (*srv_deliver_fn)(void *waiter, srv_outcome *o);

int srv_sched_create(const srv_config *cfg, srv_store *store, srv_figcache *figs,
                     srv_deliver_fn deliver, srv_sched **out);
/* Load the store's jobs: finished ones into the index, accepted/running ones re-queued. */
int srv_sched_restore(srv_sched *q, size_t *requeued);
/* Start the workers and the housekeeper (run-time limit, retention by age, idle checkpoint). */
int srv_sched_start(srv_sched *q);
/* Shutdown: refuse new work, cancel running flights (they go back to accepted in the store),
 * join the threads, then answer every still-waiting request with SHUTTING_DOWN. */
void srv_sched_shutdown(srv_sched *q);
void srv_sched_free(srv_sched **pp);

/* Create a job for a validated spec: spec_text (the "inputs" text as sent) is stored, and the
 * worker parses it again when the job runs.  waiter: a suspended request answered when the
 * job ends (sync execution) or NULL.  Returns OK (info filled), QUEUE_FULL, STORE_UNAVAILABLE
 * (detail in srv_store_error()), NO_MEMORY or SHUTTING_DOWN. */
srv_code srv_sched_submit(srv_sched *q, const char *spec_text, size_t spec_len,
                          const char *name, int campaign, size_t members_total, void *waiter,
                          srv_job_info *info);
/* 0 and info filled, or -1 for an unknown job. */
int srv_sched_info(srv_sched *q, const char *id, srv_job_info *info);
/* Newest first, filtered by a status bit mask (bit i = srv_status i); returns the count. */
size_t srv_sched_list(srv_sched *q, unsigned status_mask, size_t limit, srv_job_info **out);
/* Dismiss: queued -> removed, running -> cancelled, finished -> results deleted.  Returns OK
 * with info updated, NO_SUCH_JOB, or STORE_UNAVAILABLE. */
srv_code srv_sched_dismiss(srv_sched *q, const char *id, srv_job_info *info);
/* Hand a task to the workers: OK (the task is theirs), BUSY (the task lane is full) or
 * SHUTTING_DOWN (the task stays the caller's). */
srv_code srv_sched_task(srv_sched *q, srv_task *task);
void srv_sched_stats_get(srv_sched *q, srv_sched_stats *st);

/* ---------------------------------------------------------------------------------------- */
/* conns.c: the deadline for a whole request.  A connection gets request_timeout seconds     */
/* from its accept (or from the end of its previous request) until its request is complete;  */
/* a reaper thread shuts down the socket of one that is late (slow or trickling clients).    */
/* ---------------------------------------------------------------------------------------- */
typedef struct srv_conns srv_conns;
int srv_conns_create(unsigned request_timeout, srv_conns **out);
void srv_conns_free(srv_conns **pp);       /* stops the reaper */
/* From MHD's connection callbacks: *slot is the connection's socket context. */
void srv_conns_opened(srv_conns *c, int fd, void **slot);
void srv_conns_closed(srv_conns *c, void **slot);
/* The request on this connection is complete (exempt), or answered (the next one's clock
 * starts). */
void srv_conns_received(srv_conns *c, void *slot);
void srv_conns_answered(srv_conns *c, void *slot);

/* ---------------------------------------------------------------------------------------- */
/* HTTP request state (http.c); who may ask (guard.c); handlers (routes.c, submit.c).         */
/* ---------------------------------------------------------------------------------------- */
typedef struct srv_request srv_request;

/* The daemon context every handler reads (borrowed; lives until MHD stops). */
typedef struct {
    const srv_config *cfg;
    srv_store *store;
    srv_sched *sched;
    srv_figcache *figs;
    double started;           /* srv_now() at start */
} srv_ctx;

typedef enum { SRV_DONE = 0, SRV_SUSPENDED = 1 } srv_handled;
typedef srv_handled (*srv_handler)(srv_request *rq);

typedef struct {
    const char *method;   /* "GET", "POST", "DELETE" */
    const char *path;     /* '*' matches one path segment */
    srv_handler handler;
    size_t body_max;      /* 0: no body; SIZE_MAX: --body-max */
    int open;             /* 1: no token needed (health, UI) */
    const char *body_type; /* the Content-Type a body must have (NULL: no body) */
    int offload;          /* 1: the handler runs on a task thread, not on the MHD thread */
} srv_route;

/* Request accessors (http.c). */
const srv_ctx *srv_req_ctx(const srv_request *rq);
const char *srv_req_param(const srv_request *rq, int i); /* i-th '*' segment */
const char *srv_req_arg(const srv_request *rq, const char *name);  /* query argument */
const char *srv_req_header(const srv_request *rq, const char *name);
const char *srv_req_body(const srv_request *rq, size_t *len);
/* Calls fn for every query argument, in order (at most SRV_QUERY_ARGS_MAX: admit() refuses
 * more); value is NULL for an argument without '='. */
void srv_req_args(const srv_request *rq, void (*fn)(void *cls, const char *name, const char *value),
                  void *cls);
const char *srv_req_path(const srv_request *rq);
const char *srv_req_method(const srv_request *rq);
/* The request's outcome (filled by the handler; presented by http.c when it returns DONE). */
srv_outcome *srv_req_outcome(srv_request *rq);
/* Set the request's outcome to a problem (srv_outcome_fail); returns SRV_DONE. */
srv_handled srv_req_fail(srv_request *rq, srv_code code, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
/* Extra reply header (Location, Allow, Vary, ...). */
void srv_req_header_out(srv_request *rq, const char *name, const char *value);
/* Suspend the connection (call from a handler, before handing rq to a worker as a waiter). */
void srv_req_suspend(srv_request *rq);
/* Suspend rq and queue t (owned) on a task thread, which delivers the outcome to rq; when the
 * task queue is full or the daemon stops, rq gets that refusal (503) at once. */
srv_handled srv_req_to_task(srv_request *rq, srv_task *t);

/* The deliver function of the schedule (srv_deliver_fn): waiter is a suspended srv_request. */
void srv_http_deliver(void *waiter, srv_outcome *o);

typedef struct srv_http srv_http;
int srv_http_start(const srv_ctx *ctx, srv_http **out);
/* Stop accepting new connections (keeps the existing ones). */
void srv_http_quiesce(srv_http *h);
/* Requests that were suspended (waiting for a worker) and are not completed yet: shutdown
 * waits for their replies to leave. */
size_t srv_http_suspended(const srv_http *h);
void srv_http_stop(srv_http **pp);

/* guard.c: the checks before a route runs.  Each returns OK or the refusal's code with
 * detail filled (Host and Origin must name this daemon; POST bodies must be JSON; the
 * token).  srv_guard_cors adds the CORS headers for an allowed cross-origin request. */
srv_code srv_guard_host(const srv_config *cfg, const char *host, char *detail, size_t len);
srv_code srv_guard_origin(const srv_config *cfg, const char *origin, const char *host,
                          int *cross_allowed, char *detail, size_t len);
srv_code srv_guard_type(const char *want, const char *content_type, char *detail, size_t len);
int srv_guard_token(const char *authorization, const char *want);

/* A job's status info document (OGC statusInfo plus "name"), malloc'd; NULL on no memory. */
char *srv_job_info_json(const srv_job_info *in);

/* Routes used by the table in http.c. */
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
srv_handled srv_route_member_spec(srv_request *rq);
srv_handled srv_route_health(srv_request *rq);
srv_handled srv_route_metrics(srv_request *rq);
srv_handled srv_route_api(srv_request *rq);
srv_handled srv_route_winds_qc(srv_request *rq); /* winds.c */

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

/* openapi.c: the OpenAPI 3.1 document of every route (server/openapi.json, embedded at build
 * time like the UI; GET /api serves it).  Its "openapi" member is written exactly as
 * SRV_OPENAPI_MEMBER, and its info.version as SRV_OPENAPI_VERSION_MARK, which GET /api
 * replaces by FA_VERSION. */
extern const srv_asset srv_openapi_doc[1];
#define SRV_OPENAPI_MEMBER "\"openapi\": \"3.1.0\""
#define SRV_OPENAPI_MEMBER_30 "\"openapi\": \"3.0.3\""
#define SRV_OPENAPI_VERSION_MARK "@FA_VERSION@"
#define SRV_OPENAPI_TYPE_31 "application/vnd.oai.openapi+json;version=3.1"
#define SRV_OPENAPI_TYPE_30 "application/vnd.oai.openapi+json;version=3.0"

/* negotiate.c: the quality (0..1) that the Accept field value accept gives the media type
 * type ("text/html", or with parameters "application/vnd.oai.openapi+json;version=3.0"):
 * the q of the most specific matching range (type/subtype with parameters the type carries
 * too, then type/subtype, then the type with any subtype, then any type; RFC 9110 12.5.1),
 * 0 when none matches.  A range with a malformed q is ignored.  accept NULL or empty (no
 * preference): 1. */
double srv_accept_quality(const char *accept, const char *type);

#ifdef __cplusplus
}
#endif
#endif
