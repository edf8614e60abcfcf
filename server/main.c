/* flexascentd: flags, signals, start-up and the shutdown order.
 *
 * Start: parse flags; block SIGTERM/SIGINT/SIGHUP (before any thread exists, so every thread
 * inherits the mask and only main's sigwait sees them); open the store (which takes the data
 * directory's lock); restore its jobs into the schedule; start the workers; start MHD.
 * Stop (first SIGTERM/SIGINT): stop accepting; cancel running flights and put them back to
 * "accepted" in the store; join the workers; answer still-suspended requests; stop MHD; close
 * the store (a truncating checkpoint: the logs are small); exit 0.  The whole sequence is
 * bounded by the engine's cancel latency (one step or one beam solve).
 */
#include "server.h"

#include <errno.h>
#include <getopt.h>
#include <malloc.h>
#include <pthread.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <microhttpd.h>
#include <sqlite3.h>

/* Allocations this large are mmapped (see main). */
#define MMAP_THRESHOLD (256 * 1024)
/* How long shutdown waits for replies to suspended requests to leave before stopping MHD. */
#define DRAIN_SECONDS 0.5

void srv_config_init(srv_config *c)
{
    memset(c, 0, sizeof *c);
    snprintf(c->host, sizeof c->host, "127.0.0.1");
    c->port = 8080;
    c->workers = srv_cpus_usable();
    c->task_threads = SRV_TASK_THREADS_DEFAULT;
    c->http_threads = SRV_HTTP_THREADS_DEFAULT;
    snprintf(c->data_dir, sizeof c->data_dir, "./var");
    c->queue_max = SRV_QUEUE_MAX_DEFAULT;
    c->body_max = SRV_BODY_MAX_DEFAULT;
    c->max_connections = SRV_MAX_CONNECTIONS_DEFAULT;
    c->per_ip_connections = SRV_PER_IP_CONNECTIONS_DEFAULT;
    c->conn_timeout = SRV_IDLE_TIMEOUT_DEFAULT;
    c->request_timeout = SRV_REQUEST_TIMEOUT_DEFAULT;
    c->figure_cache_bytes = SRV_FIGURE_CACHE_DEFAULT;
    c->worker_nice = SRV_WORKER_NICE_DEFAULT;
    c->result_max = SRV_RESULT_MAX_DEFAULT;
    c->job_time_max = SRV_JOB_TIME_MAX_DEFAULT;
    c->retain_jobs = SRV_RETAIN_JOBS_DEFAULT;
}

static void usage(FILE *f)
{
    fprintf(f,
            "usage: " SRV_NAME " [options]\n"
            "The flexascent HTTP job service (OGC API - Processes; see shared/API.md).\n"
            "\n"
            "  --listen HOST:PORT   address to listen on (default 127.0.0.1:8080; [::1]:8080)\n"
            "  --workers N          worker threads flying jobs (default: cores)\n"
            "  --task-threads N     threads checking submissions, drawing figures and converting\n"
            "                       results (default 2)\n"
            "  --data DIR           job store directory (default ./var)\n"
            "  --queue-max N        queued jobs before POST answers 503 (default 1000)\n"
            "  --token-file FILE    require 'Authorization: Bearer <token>' (the file's first\n"
            "                       line) on everything but /health and the UI\n"
            "  --body-max BYTES     request body limit (default 16777216 = 16 MiB)\n"
            "  --http-threads N     HTTP polling threads (default 4)\n"
            "  --max-connections N  simultaneous connections (default 1000)\n"
            "  --per-ip-connections N  connections one client address may hold (default 128;\n"
            "                       0: no limit)\n"
            "  --timeout SECONDS    idle connection timeout (default 60)\n"
            "  --request-timeout S  a whole request must arrive within S seconds (default 30;\n"
            "                       0: off)\n"
            "  --allow-host NAME    also answer requests whose Host is NAME (repeatable; the\n"
            "                       listen address, loopback names and numeric addresses are\n"
            "                       always answered)\n"
            "  --allow-origin URL   accept cross-origin requests from this origin, with CORS\n"
            "                       headers (repeatable; e.g. http://localhost:3000)\n"
            "  --result-max BYTES   refuse specs whose result document would be larger\n"
            "                       (default 512M; suffixes K, M, G)\n"
            "  --job-time-max S     stop a flight after S seconds of wall time (default 600;\n"
            "                       0: no limit); it fails with its history so far\n"
            "  --retain-jobs N      keep at most N finished jobs, removing the oldest first\n"
            "                       (default 10000; 0: no limit)\n"
            "  --retain-age T       remove finished jobs older than T (s, m, h or d suffix;\n"
            "                       default: no limit)\n"
            "  --retain-bytes B     keep the stored documents of finished jobs under B bytes\n"
            "                       (K, M, G suffixes; default: no limit)\n"
            "  --figure-cache MB    PNG cache budget (default 32)\n"
            "  --worker-nice N      nice of the flight workers above the daemon's, 0..19\n"
            "                       (default 19: requests and figures are answered first,\n"
            "                       flights use the rest of the CPU)\n"
            "  --store-max-pages N  testing: cap the SQLite database at N pages\n"
            "  --help, --version\n"
            "\n"
            "Logs one line per request and per job state change to stderr.\n"
            "SIGTERM/SIGINT: stop accepting, requeue running jobs, exit 0.\n");
}

static int parse_uint(const char *s, unsigned long long lo, unsigned long long hi,
                      unsigned long long *out)
{
    if (!s || !*s) return -1;
    char *end = NULL;
    errno = 0;
    unsigned long long v = strtoull(s, &end, 10);
    if (*end || errno || s[0] == '-' || v < lo || v > hi) return -1;
    *out = v;
    return 0;
}

/* BYTES with an optional K, M or G suffix (powers of 1024). */
static int parse_size(const char *s, unsigned long long lo, unsigned long long hi,
                      unsigned long long *out)
{
    char num[32];
    size_t n = strlen(s);
    if (n == 0 || n >= sizeof num) return -1;
    memcpy(num, s, n + 1);
    unsigned shift = 0;
    switch (num[n - 1]) {
    case 'K': case 'k': shift = 10; break;
    case 'M': case 'm': shift = 20; break;
    case 'G': case 'g': shift = 30; break;
    default: break;
    }
    if (shift) num[n - 1] = '\0';
    unsigned long long v;
    if (parse_uint(num, 0, hi >> shift, &v) != 0) return -1;
    v <<= shift;
    if (v < lo || v > hi) return -1;
    *out = v;
    return 0;
}

/* Seconds with an optional s, m, h or d suffix; at most a year. */
static int parse_duration(const char *s, double *out)
{
    char *end = NULL;
    errno = 0;
    double v = strtod(s, &end);
    if (end == s || errno || !(v >= 0)) return -1;
    double unit = 1;
    if (*end == 'm') unit = 60, end++;
    else if (*end == 'h') unit = 3600, end++;
    else if (*end == 'd') unit = 86400, end++;
    else if (*end == 's') end++;
    if (*end || v * unit > 366 * 86400.0) return -1;
    *out = v * unit;
    return 0;
}

/* A --allow-host name (no scheme, port or slash) or --allow-origin (scheme://host[:port]). */
static int add_name(char (*list)[SRV_NAME_LEN], size_t *n, const char *s, int origin)
{
    size_t len = strlen(s);
    if (*n >= SRV_NAMES_MAX || len == 0 || len >= SRV_NAME_LEN) return -1;
    if (origin) {
        const char *rest = strncmp(s, "http://", 7) == 0 ? s + 7 : strncmp(s, "https://", 8) == 0 ? s + 8 : NULL;
        if (!rest || !*rest || strchr(rest, '/')) return -1;
    } else if (strpbrk(s, "/:@ ")) {
        return -1;
    }
    snprintf(list[(*n)++], SRV_NAME_LEN, "%s", s);
    return 0;
}

static int parse_listen(const char *s, srv_config *c)
{
    const char *colon;
    if (s[0] == '[') {
        const char *rb = strchr(s, ']');
        if (!rb || rb[1] != ':') return -1;
        size_t n = (size_t)(rb - s - 1);
        if (n == 0 || n >= sizeof c->host) return -1;
        memcpy(c->host, s + 1, n);
        c->host[n] = '\0';
        colon = rb + 1;
    } else {
        colon = strrchr(s, ':');
        if (!colon) return -1;
        size_t n = (size_t)(colon - s);
        if (n >= sizeof c->host) return -1;
        memcpy(c->host, s, n);
        c->host[n] = '\0';
    }
    unsigned long long port;
    if (parse_uint(colon + 1, 1, 65535, &port) != 0) return -1;
    c->port = (unsigned)port;
    return 0;
}

static char *read_token(const char *path)
{
    FILE *f = fopen(path, "r");
    if (!f) {
        fprintf(stderr, SRV_NAME ": cannot read --token-file %s: %s\n", path, strerror(errno));
        return NULL;
    }
    char buf[1024];
    char *line = fgets(buf, sizeof buf, f);
    fclose(f);
    if (!line) buf[0] = '\0';
    size_t n = strlen(buf);
    while (n && (buf[n - 1] == '\n' || buf[n - 1] == '\r' || buf[n - 1] == ' ' ||
                 buf[n - 1] == '\t'))
        buf[--n] = '\0';
    if (n == 0) {
        fprintf(stderr, SRV_NAME ": --token-file %s: the token is empty\n", path);
        return NULL;
    }
    return strdup(buf);
}

static void on_panic(void *cls, const char *file, unsigned int line, const char *reason)
{
    srv_log("FATAL libmicrohttpd panic at %s:%u: %s", file ? file : "?", line,
            reason ? reason : "(no reason)");
    _exit(70); /* EX_SOFTWARE; the store (WAL) is consistent after any stop */
}

int main(int argc, char **argv)
{
    render_global_init(); /* before any thread: render's process-wide setup (LP_NUM_THREADS) */
    srv_config cfg;
    srv_config_init(&cfg);
    enum { O_LISTEN = 1000, O_WORKERS, O_DATA, O_QMAX, O_TOKEN, O_BODY, O_HTHREADS, O_MAXCONN,
           O_TIMEOUT, O_FIGCACHE, O_MAXPAGES, O_NICE, O_TASKS, O_PERIP, O_REQTIMEOUT,
           O_ALLOWHOST, O_ALLOWORIGIN, O_RESULTMAX, O_JOBTIME, O_RETJOBS, O_RETAGE, O_RETBYTES,
           O_HELP, O_VERSION };
    static const struct option opts[] = {
        {"listen", required_argument, NULL, O_LISTEN},
        {"workers", required_argument, NULL, O_WORKERS},
        {"data", required_argument, NULL, O_DATA},
        {"queue-max", required_argument, NULL, O_QMAX},
        {"token-file", required_argument, NULL, O_TOKEN},
        {"body-max", required_argument, NULL, O_BODY},
        {"http-threads", required_argument, NULL, O_HTHREADS},
        {"max-connections", required_argument, NULL, O_MAXCONN},
        {"timeout", required_argument, NULL, O_TIMEOUT},
        {"figure-cache", required_argument, NULL, O_FIGCACHE},
        {"store-max-pages", required_argument, NULL, O_MAXPAGES},
        {"worker-nice", required_argument, NULL, O_NICE},
        {"task-threads", required_argument, NULL, O_TASKS},
        {"per-ip-connections", required_argument, NULL, O_PERIP},
        {"request-timeout", required_argument, NULL, O_REQTIMEOUT},
        {"allow-host", required_argument, NULL, O_ALLOWHOST},
        {"allow-origin", required_argument, NULL, O_ALLOWORIGIN},
        {"result-max", required_argument, NULL, O_RESULTMAX},
        {"job-time-max", required_argument, NULL, O_JOBTIME},
        {"retain-jobs", required_argument, NULL, O_RETJOBS},
        {"retain-age", required_argument, NULL, O_RETAGE},
        {"retain-bytes", required_argument, NULL, O_RETBYTES},
        {"help", no_argument, NULL, O_HELP},
        {"version", no_argument, NULL, O_VERSION},
        {NULL, 0, NULL, 0},
    };
    int c;
    unsigned long long v;
    while ((c = getopt_long(argc, argv, "h", opts, NULL)) != -1) {
        int bad = 0;
        switch (c) {
        case O_LISTEN: bad = parse_listen(optarg, &cfg); break;
        case O_WORKERS:
            bad = parse_uint(optarg, 1, 1024, &v);
            cfg.workers = (unsigned)v;
            break;
        case O_DATA:
            bad = !*optarg || strlen(optarg) >= sizeof cfg.data_dir;
            if (!bad) snprintf(cfg.data_dir, sizeof cfg.data_dir, "%s", optarg);
            break;
        case O_QMAX:
            bad = parse_uint(optarg, 1, 100000000, &v);
            cfg.queue_max = (size_t)v;
            break;
        case O_TOKEN:
            free(cfg.token);
            cfg.token = read_token(optarg);
            if (!cfg.token) return 2;
            break;
        case O_BODY:
            bad = parse_uint(optarg, 1024, (unsigned long long)1 << 32, &v);
            cfg.body_max = (size_t)v;
            break;
        case O_HTHREADS:
            bad = parse_uint(optarg, 1, 256, &v);
            cfg.http_threads = (unsigned)v;
            break;
        case O_MAXCONN:
            bad = parse_uint(optarg, 4, 100000, &v);
            cfg.max_connections = (unsigned)v;
            break;
        case O_TIMEOUT:
            bad = parse_uint(optarg, 1, 86400, &v);
            cfg.conn_timeout = (unsigned)v;
            break;
        case O_FIGCACHE:
            bad = parse_uint(optarg, 0, 65536, &v);
            cfg.figure_cache_bytes = (size_t)v << 20;
            break;
        case O_MAXPAGES:
            bad = parse_uint(optarg, 1, 1ull << 31, &v);
            cfg.store_max_pages = (long)v;
            break;
        case O_NICE:
            bad = parse_uint(optarg, 0, 19, &v);
            cfg.worker_nice = (int)v;
            break;
        case O_TASKS:
            bad = parse_uint(optarg, 1, 256, &v);
            cfg.task_threads = (unsigned)v;
            break;
        case O_PERIP:
            bad = parse_uint(optarg, 0, 100000, &v);
            cfg.per_ip_connections = (unsigned)v;
            break;
        case O_REQTIMEOUT:
            bad = parse_uint(optarg, 0, 86400, &v);
            cfg.request_timeout = (unsigned)v;
            break;
        case O_ALLOWHOST:
            bad = add_name(cfg.allow_hosts, &cfg.n_allow_hosts, optarg, 0);
            break;
        case O_ALLOWORIGIN:
            bad = add_name(cfg.allow_origins, &cfg.n_allow_origins, optarg, 1);
            break;
        case O_RESULTMAX:
            bad = parse_size(optarg, 1024, (unsigned long long)1 << 40, &v);
            cfg.result_max = (size_t)v;
            break;
        case O_JOBTIME: {
            double d;
            bad = parse_duration(optarg, &d);
            cfg.job_time_max = d;
            break;
        }
        case O_RETJOBS:
            bad = parse_uint(optarg, 0, 1000000000, &v);
            cfg.retain_jobs = (size_t)v;
            break;
        case O_RETAGE: {
            double d;
            bad = parse_duration(optarg, &d);
            cfg.retain_age = d;
            break;
        }
        case O_RETBYTES:
            bad = parse_size(optarg, 0, (unsigned long long)1 << 50, &v);
            cfg.retain_bytes = v;
            break;
        case 'h':
        case O_HELP: usage(stdout); return 0;
        case O_VERSION:
            printf(SRV_NAME " %s (libmicrohttpd %s, SQLite %s)\n", FA_VERSION,
                   MHD_get_version(), sqlite3_libversion());
            return 0;
        default: usage(stderr); return 2;
        }
        if (bad) {
            fprintf(stderr, SRV_NAME ": bad value for --%s: '%s'\n", opts[c - O_LISTEN].name,
                    optarg);
            return 2;
        }
    }
    if (optind < argc) {
        fprintf(stderr, SRV_NAME ": unexpected argument '%s'\n", argv[optind]);
        usage(stderr);
        return 2;
    }

    /* Memory: every allocation of at least MMAP_THRESHOLD (request bodies, specs, result
     * documents, their compressed copies) gets pages of its own, given back when it is freed.
     * Left to itself glibc raises the threshold to the largest block freed so far (up to 32
     * MiB), after which 11 MB bodies came from the heap arenas and stayed there: RSS ratcheted
     * up with every round of large submissions. */
    mallopt(M_MMAP_THRESHOLD, MMAP_THRESHOLD);

    /* Signals: blocked before any thread exists; only sigwait below receives them. */
    sigset_t sigs;
    sigemptyset(&sigs);
    sigaddset(&sigs, SIGTERM);
    sigaddset(&sigs, SIGINT);
    sigaddset(&sigs, SIGHUP);
    pthread_sigmask(SIG_BLOCK, &sigs, NULL);
    signal(SIGPIPE, SIG_IGN);
    MHD_set_panic_func(on_panic, NULL);

    umask(077); /* the store holds every user's specs and results */
    srv_ctx ctx;
    memset(&ctx, 0, sizeof ctx);
    ctx.cfg = &cfg;
    ctx.started = srv_now();
    char err[1200];
    if (srv_store_open(cfg.data_dir, cfg.store_max_pages, &ctx.store, err, sizeof err) != 0) {
        srv_log("cannot open the job store in %s: %s", cfg.data_dir, err);
        return 1;
    }
    if (srv_figcache_create(cfg.figure_cache_bytes, &ctx.figs) != 0 ||
        srv_sched_create(&cfg, ctx.store, ctx.figs, srv_http_deliver, &ctx.sched) != 0) {
        srv_log("out of memory");
        return 1;
    }
    size_t requeued = 0;
    if (srv_sched_restore(ctx.sched, &requeued) != 0) {
        srv_log("cannot load the jobs of %s: %s", cfg.data_dir, srv_store_error());
        return 1;
    }
    if (srv_sched_start(ctx.sched) != 0) {
        srv_log("cannot start the worker threads");
        return 1;
    }
    srv_http *http = NULL;
    if (srv_http_start(&ctx, &http) != 0) {
        srv_sched_shutdown(ctx.sched);
        srv_sched_free(&ctx.sched);
        srv_store_close(&ctx.store);
        srv_figcache_free(&ctx.figs);
        return 1;
    }
    srv_log("listening on %s%s%s:%u; %u workers, %u task threads, queue max %zu, data %s%s; "
            "%zu jobs requeued",
            strchr(cfg.host, ':') ? "[" : "", cfg.host, strchr(cfg.host, ':') ? "]" : "",
            cfg.port, cfg.workers, cfg.task_threads, cfg.queue_max, cfg.data_dir,
            cfg.token ? ", token required" : "", requeued);

    int sig = 0;
    for (;;) {
        if (sigwait(&sigs, &sig) != 0) continue;
        if (sig == SIGHUP) {
            srv_log("SIGHUP ignored (restart to change the configuration)");
            continue;
        }
        break;
    }
    double t0 = srv_mono();
    srv_log("%s: shutting down", sig == SIGTERM ? "SIGTERM" : "SIGINT");
    srv_http_quiesce(http);                 /* 1. stop accepting */
    srv_sched_shutdown(ctx.sched);          /* 2-3. requeue running jobs, join workers */
    for (int i = 0; i < 100 && srv_http_suspended(http) > 0 &&
                    srv_mono() - t0 < DRAIN_SECONDS; i++)
        usleep(5000);                       /* let the 503s to waiting clients go out */
    srv_http_stop(&http);                   /* 4. stop MHD */
    srv_sched_free(&ctx.sched);
    srv_store_close(&ctx.store);            /* 5. close the store (checkpoints the WAL) */
    srv_figcache_free(&ctx.figs);
    srv_log("stopped in %.3f s", srv_mono() - t0);
    free(cfg.token);
    return 0;
}
