/* HTTP: libmicrohttpd set-up, the static route table, per-request state, bodies, replies.
 *
 * MHD runs its internal polling threads (a thread pool, epoll); they do I/O only.  For each
 * request: the URI callback sees the request line first (too many query parameters are cut
 * off there, before MHD stores them, and refused with 431); the access handler is called
 * (1) with the headers: Host, Origin, the route, the token, Content-Type and Content-Length
 * are checked (guard.c) and a refusal is answered at once; (2) with each piece of the body:
 * it is accumulated up to the route's limit, past which a little more is read and dropped so
 * the client can read its 413, and then the connection is closed; (3) once more with the body
 * complete: the route's handler runs.  A handler that needs a worker suspends the connection;
 * the worker's outcome comes back through srv_http_deliver, which presents it and resumes
 * the connection, and MHD calls the handler a last time to send the reply.  The request state
 * lives in *req_cls and is freed in the completed callback, which also writes the request's
 * log line and counts it in the metrics.  Every connection is registered with conns.c, which
 * closes one whose request does not arrive whole within --request-timeout.
 */
#include "server.h"

#include <malloc.h>
#include <netdb.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/socket.h>
#include <unistd.h>

#include <microhttpd.h>

/* A body past the limit is read and dropped up to this many extra bytes so the client can
 * read its 413 (MHD cannot answer before the upload ends); past it the connection is closed. */
#define DISCARD_MAX ((size_t)1 << 20)
/* A request whose body was at least this large gives its memory back when it completes. */
#define TRIM_AFTER_BYTES ((size_t)1 << 20)
/* Per-connection memory of MHD (request line and headers). */
#define MHD_POOL_BYTES ((size_t)64 << 10)
#define JSON_BODY "application/json"

/* ------------------------------------------------------------------------------------------ */
/* Route table                                                                                  */
/* ------------------------------------------------------------------------------------------ */
#define BODY_CFG SIZE_MAX /* the --body-max limit */

static const srv_route routes[] = {
    {.method = "GET", .path = "/", .handler = srv_route_root, .open = 1},
    {.method = "GET", .path = "/ui/**", .handler = srv_route_ui, .open = 1},
    {.method = "GET", .path = "/api", .handler = srv_route_api, .open = 1},
    {.method = "GET", .path = "/health", .handler = srv_route_health, .open = 1},
    {.method = "GET", .path = "/metrics", .handler = srv_route_metrics},
    {.method = "GET", .path = "/conformance", .handler = srv_route_conformance},
    {.method = "GET", .path = "/processes", .handler = srv_route_processes},
    {.method = "GET", .path = "/processes/*", .handler = srv_route_process},
    {.method = "POST", .path = "/processes/*/execution", .handler = srv_route_execute,
     .body_max = BODY_CFG, .body_type = JSON_BODY, .offload = 1},
    {.method = "GET", .path = "/jobs", .handler = srv_route_jobs},
    {.method = "GET", .path = "/jobs/*", .handler = srv_route_job},
    {.method = "DELETE", .path = "/jobs/*", .handler = srv_route_dismiss},
    {.method = "GET", .path = "/jobs/*/results", .handler = srv_route_results},
    {.method = "GET", .path = "/jobs/*/figures/*", .handler = srv_route_figure},
    {.method = "POST", .path = "/winds/qc", .handler = srv_route_winds_qc, .body_max = BODY_CFG,
     .body_type = "text/plain", .offload = 1},
    {.method = "GET", .path = "/jobs/*/members/*/spec", .handler = srv_route_member_spec},
};
#define N_ROUTES (sizeof routes / sizeof routes[0])

enum { PH_NEW = 0, PH_BODY, PH_WAIT, PH_SENT };

#define MAX_PARAMS 2

struct srv_request {
    srv_http *http;
    struct MHD_Connection *conn;
    void *slot;              /* the connection's deadline entry (conns.c) */
    const srv_route *route;
    char method[16];
    char path[512];
    char params[MAX_PARAMS][160];
    size_t query_args;       /* > SRV_QUERY_ARGS_MAX: refused (the query was cut off) */
    char *body;
    size_t body_len, body_cap, body_limit, discarded;
    int too_big;
    int cors;                /* an allowed cross-origin request: CORS headers on the reply */
    char origin[SRV_NAME_LEN];
    int phase;
    int was_suspended;       /* counted in srv_http.suspended until completed */
    _Atomic int ready;       /* set by srv_http_deliver before it resumes the connection */
    srv_outcome outcome;
    srv_reply reply;
    unsigned sent_status;
    size_t sent_bytes, body_seen;
    double t0;
};

struct srv_http {
    struct MHD_Daemon *d;
    const srv_ctx *ctx;
    srv_conns *conns;
    _Atomic size_t suspended; /* requests suspended at some point and not yet completed */
};

/* ------------------------------------------------------------------------------------------ */
/* Request accessors                                                                            */
/* ------------------------------------------------------------------------------------------ */
const srv_ctx *srv_req_ctx(const srv_request *rq) { return rq->http->ctx; }

const char *srv_req_param(const srv_request *rq, int i)
{
    return (i >= 0 && i < MAX_PARAMS) ? rq->params[i] : "";
}

const char *srv_req_arg(const srv_request *rq, const char *name)
{
    return MHD_lookup_connection_value(rq->conn, MHD_GET_ARGUMENT_KIND, name);
}

typedef struct {
    void (*fn)(void *cls, const char *name, const char *value);
    void *cls;
} args_walk;

static enum MHD_Result on_arg(void *cls, enum MHD_ValueKind kind, const char *key, const char *value)
{
    (void)kind;
    args_walk *w = cls;
    w->fn(w->cls, key, value);
    return MHD_YES;
}

void srv_req_args(const srv_request *rq, void (*fn)(void *cls, const char *name, const char *value),
                  void *cls)
{
    args_walk w = {fn, cls};
    MHD_get_connection_values(rq->conn, MHD_GET_ARGUMENT_KIND, on_arg, &w);
}

const char *srv_req_header(const srv_request *rq, const char *name)
{
    return MHD_lookup_connection_value(rq->conn, MHD_HEADER_KIND, name);
}

const char *srv_req_body(const srv_request *rq, size_t *len)
{
    if (len) *len = rq->body_len;
    return rq->body ? rq->body : "";
}

const char *srv_req_path(const srv_request *rq) { return rq->path; }
const char *srv_req_method(const srv_request *rq) { return rq->method; }
srv_outcome *srv_req_outcome(srv_request *rq) { return &rq->outcome; }

srv_handled srv_req_fail(srv_request *rq, srv_code code, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    srv_outcome_vfail(&rq->outcome, code, fmt, ap);
    va_end(ap);
    return SRV_DONE;
}

void srv_req_header_out(srv_request *rq, const char *name, const char *value)
{
    srv_reply_header(&rq->reply, name, value);
}

void srv_req_suspend(srv_request *rq)
{
    if (rq->phase == PH_WAIT && !atomic_load(&rq->ready)) return; /* suspended already */
    rq->phase = PH_WAIT;
    atomic_store(&rq->ready, 0);
    if (!rq->was_suspended) atomic_fetch_add(&rq->http->suspended, 1);
    rq->was_suspended = 1;
    MHD_suspend_connection(rq->conn);
}

srv_handled srv_req_to_task(srv_request *rq, srv_task *t)
{
    t->waiter = rq;
    srv_req_suspend(rq);
    srv_code c = srv_sched_task(rq->http->ctx->sched, t);
    if (c != SRV_OUT_OK) {
        srv_task_free(t);
        srv_outcome o;
        srv_outcome_init(&o);
        srv_outcome_fail(&o, c, c == SRV_OUT_BUSY
                                    ? "too many requests (submissions, figures, conversions) "
                                      "are waiting for a task thread; retry later"
                                    : "the daemon is shutting down; retry after it restarts");
        srv_http_deliver(rq, &o);
    }
    return SRV_SUSPENDED;
}

void srv_http_deliver(void *waiter, srv_outcome *o)
{
    srv_request *rq = waiter;
    srv_present(&rq->reply, o);
    atomic_store(&rq->ready, 1);
    MHD_resume_connection(rq->conn);
}

/* ------------------------------------------------------------------------------------------ */
/* Routing                                                                                      */
/* ------------------------------------------------------------------------------------------ */
/* Match path against pattern; '*' is one segment, a final '**' the rest.  Captures into rq. */
static int match(const char *pattern, const char *path, srv_request *rq)
{
    int np = 0;
    const char *p = pattern, *s = path;
    while (*p && *s) {
        if (p[0] == '*' && p[1] == '*') {
            if (rq && np < MAX_PARAMS) snprintf(rq->params[np], sizeof rq->params[np], "%s", s);
            return 1;
        }
        if (*p == '*') {
            const char *e = strchr(s, '/');
            size_t n = e ? (size_t)(e - s) : strlen(s);
            if (n == 0 || n >= sizeof rq->params[0]) return 0;
            if (rq && np < MAX_PARAMS) {
                memcpy(rq->params[np], s, n);
                rq->params[np][n] = '\0';
            }
            np++;
            s += n;
            p++;
            continue;
        }
        if (*p != *s) return 0;
        p++;
        s++;
    }
    return *p == '\0' && *s == '\0';
}

static int same_method(const char *route_method, const char *method)
{
    if (strcmp(route_method, method) == 0) return 1;
    return strcmp(method, "HEAD") == 0 && strcmp(route_method, "GET") == 0;
}

/* Find the route of rq; on failure the outcome (404/405) is set and allow lists the methods
 * of the path. */
static int find_route(srv_request *rq, char *allow, size_t allow_len)
{
    int path_known = 0;
    allow[0] = '\0';
    for (size_t i = 0; i < N_ROUTES; i++) {
        if (!match(routes[i].path, rq->path, NULL)) continue;
        path_known = 1;
        if (same_method(routes[i].method, rq->method)) {
            match(routes[i].path, rq->path, rq);
            rq->route = &routes[i];
            return 0;
        }
        if (!strstr(allow, routes[i].method)) {
            size_t l = strlen(allow);
            snprintf(allow + l, allow_len - l, "%s%s%s", l ? ", " : "", routes[i].method,
                     strcmp(routes[i].method, "GET") == 0 ? ", HEAD" : "");
        }
    }
    if (path_known)
        srv_outcome_fail(&rq->outcome, SRV_OUT_METHOD_NOT_ALLOWED,
                         "%s is not allowed here; allowed: %s", rq->method, allow);
    else
        srv_outcome_fail(&rq->outcome, SRV_OUT_NOT_FOUND, "no such resource");
    return path_known ? -2 : -1;
}

/* The checks on the headers, in order; 0 when the route may run, -1 with rq->outcome set. */
static int admit(srv_request *rq)
{
    const srv_config *cfg = rq->http->ctx->cfg;
    char *detail = rq->outcome.detail;
    size_t dl = sizeof rq->outcome.detail;
    srv_code c;
    if (rq->query_args > SRV_QUERY_ARGS_MAX) {
        srv_outcome_fail(&rq->outcome, SRV_OUT_QUERY_TOO_LARGE,
                         "%zu query parameters; at most %d are read", rq->query_args,
                         SRV_QUERY_ARGS_MAX);
        return -1;
    }
    const char *host = srv_req_header(rq, "Host");
    if ((c = srv_guard_host(cfg, host, detail, dl)) != SRV_OUT_OK) {
        rq->outcome.code = c;
        return -1;
    }
    const char *origin = srv_req_header(rq, "Origin");
    if ((c = srv_guard_origin(cfg, origin, host, &rq->cors, detail, dl)) != SRV_OUT_OK) {
        rq->outcome.code = c;
        return -1;
    }
    if (rq->cors) snprintf(rq->origin, sizeof rq->origin, "%s", origin);
    char allow[80];
    int found = find_route(rq, allow, sizeof allow);
    if (found != 0) {
        if (found == -2 && rq->cors && strcmp(rq->method, "OPTIONS") == 0) {
            /* a CORS preflight of an allowed origin */
            srv_outcome_clear(&rq->outcome);
            rq->outcome.code = SRV_OUT_NO_CONTENT;
            srv_reply_header(&rq->reply, "Access-Control-Allow-Methods", allow);
            srv_reply_header(&rq->reply, "Access-Control-Allow-Headers",
                             "Authorization, Content-Type, Prefer, Accept");
            srv_reply_header(&rq->reply, "Access-Control-Max-Age", "600");
        } else if (found == -2) {
            srv_reply_header(&rq->reply, "Allow", allow);
        }
        return -1;
    }
    if (cfg->token && !rq->route->open &&
        !srv_guard_token(srv_req_header(rq, "Authorization"), cfg->token)) {
        srv_outcome_fail(&rq->outcome, SRV_OUT_UNAUTHORIZED,
                         "a valid 'Authorization: Bearer <token>' header is required");
        srv_reply_header(&rq->reply, "WWW-Authenticate", "Bearer realm=\"" SRV_NAME "\"");
        return -1;
    }
    if ((c = srv_guard_type(rq->route->body_type, srv_req_header(rq, "Content-Type"), detail,
                            dl)) != SRV_OUT_OK) {
        rq->outcome.code = c;
        return -1;
    }
    rq->body_limit = rq->route->body_max == BODY_CFG ? cfg->body_max : rq->route->body_max;
    const char *cl = srv_req_header(rq, "Content-Length");
    if (cl) {
        char *end = NULL;
        unsigned long long n = strtoull(cl, &end, 10);
        if (end == cl || n > rq->body_limit) {
            srv_outcome_fail(&rq->outcome, SRV_OUT_BODY_TOO_LARGE,
                             "the request body may have at most %zu bytes%s", rq->body_limit,
                             rq->body_limit ? "" : " (this resource takes no body)");
            return -1;
        }
    }
    return 0;
}

/* ------------------------------------------------------------------------------------------ */
/* MHD callbacks                                                                                */
/* ------------------------------------------------------------------------------------------ */
static enum MHD_Result send_reply(srv_request *rq)
{
    srv_reply *r = &rq->reply;
    if (!r->status) srv_present(r, &rq->outcome);
    if (rq->cors) {
        srv_reply_header(r, "Access-Control-Allow-Origin", rq->origin);
        srv_reply_header(r, "Access-Control-Expose-Headers", "Location, Retry-After, "
                                                             "Preference-Applied");
        srv_reply_header(r, "Vary", "Origin");
    }
    struct MHD_Response *resp =
        MHD_create_response_from_buffer(r->len, r->body, MHD_RESPMEM_MUST_FREE);
    if (!resp) return MHD_NO;
    r->body = NULL; /* owned by the response now */
    if (r->content_type) MHD_add_response_header(resp, "Content-Type", r->content_type);
    MHD_add_response_header(resp, "X-Content-Type-Options", "nosniff");
    int has_cache = 0;
    for (size_t i = 0; i < r->n_headers; i++) {
        MHD_add_response_header(resp, r->headers[i][0], r->headers[i][1]);
        if (strcasecmp(r->headers[i][0], "Cache-Control") == 0) has_cache = 1;
    }
    if (!has_cache) MHD_add_response_header(resp, "Cache-Control", "no-store");
    rq->sent_status = r->status;
    rq->sent_bytes = r->len;
    rq->phase = PH_SENT;
    srv_conns_received(rq->http->conns, rq->slot);
    enum MHD_Result ret = MHD_queue_response(rq->conn, r->status, resp);
    MHD_destroy_response(resp);
    return ret;
}

static srv_request *request_new(srv_http *h, struct MHD_Connection *conn)
{
    srv_request *rq = calloc(1, sizeof *rq);
    if (!rq) return NULL;
    rq->http = h;
    rq->conn = conn;
    rq->t0 = srv_mono();
    srv_outcome_init(&rq->outcome);
    const union MHD_ConnectionInfo *ci =
        MHD_get_connection_info(conn, MHD_CONNECTION_INFO_SOCKET_CONTEXT);
    rq->slot = ci ? ci->socket_context : NULL;
    return rq;
}

/* The request line, before MHD parses the query: a query of more than SRV_QUERY_ARGS_MAX
 * parameters is cut off here (MHD keeps each parameter in the connection's memory pool, and
 * when that runs out it cannot send its own error), and refused with 431 by admit().  The
 * URI given is MHD's own writable copy of the request line, and MHD locates the query before
 * calling this function: ending the string right after '?' leaves it an empty query. */
static void *on_uri(void *cls, const char *uri, struct MHD_Connection *conn)
{
    srv_request *rq = request_new(cls, conn);
    if (!rq || !uri) return rq;
    char *q = strchr(uri, '?');
    if (!q) return rq;
    size_t n = 1;
    for (const char *p = q + 1; *p; p++) n += *p == '&';
    rq->query_args = n;
    if (n > SRV_QUERY_ARGS_MAX) q[1] = '\0';
    return rq;
}

static void on_connection(void *cls, struct MHD_Connection *conn, void **socket_ctx,
                          enum MHD_ConnectionNotificationCode toe)
{
    srv_http *h = cls;
    if (toe == MHD_CONNECTION_NOTIFY_STARTED) {
        const union MHD_ConnectionInfo *ci =
            MHD_get_connection_info(conn, MHD_CONNECTION_INFO_CONNECTION_FD);
        if (ci) srv_conns_opened(h->conns, ci->connect_fd, socket_ctx);
    } else {
        srv_conns_closed(h->conns, socket_ctx);
    }
}

/* Accumulate a piece of the body; MHD_NO closes the connection. */
static enum MHD_Result take_body(srv_request *rq, const char *data, size_t n)
{
    rq->body_seen += n;
    if (rq->too_big || rq->body_len + n > rq->body_limit) {
        if (!rq->too_big) {
            rq->too_big = 1;
            free(rq->body);
            rq->body = NULL;
            rq->body_len = rq->body_cap = 0;
        }
        rq->discarded += n;
        if (rq->discarded <= DISCARD_MAX) return MHD_YES;
        srv_log("http %s %s: body over %zu bytes; connection closed", rq->method, rq->path,
                rq->body_limit);
        return MHD_NO;
    }
    if (rq->body_len + n + 1 > rq->body_cap) {
        size_t cap = rq->body_cap ? rq->body_cap : 4096;
        while (cap < rq->body_len + n + 1) cap *= 2;
        if (cap > rq->body_limit + 1) cap = rq->body_limit + 1;
        char *nb = realloc(rq->body, cap);
        if (!nb) return MHD_NO;
        rq->body = nb;
        rq->body_cap = cap;
    }
    memcpy(rq->body + rq->body_len, data, n);
    rq->body_len += n;
    rq->body[rq->body_len] = '\0';
    return MHD_YES;
}

/* A handler with a large body to parse (an execute request: up to --body-max of JSON to check,
 * validate and store) runs on a task thread.  On the MHD thread it would hold every other
 * connection that thread serves (their bodies unread, their deadlines running) for as long as
 * the parse takes, which on a loaded machine is many seconds.  MHD leaves a suspended
 * connection's request (headers, arguments) untouched until it is resumed, so the handler
 * reads them from the task thread; the body is ours. */
static void run_offloaded(void *waiter)
{
    srv_request *rq = waiter;
    if (rq->route->handler(rq) == SRV_DONE) srv_http_deliver(rq, &rq->outcome);
    /* SRV_SUSPENDED: the handler handed the request on (a synchronous job's end delivers) */
}

static enum MHD_Result offload(srv_request *rq)
{
    srv_task *t = calloc(1, sizeof *t);
    if (!t) {
        srv_outcome_fail(&rq->outcome, SRV_OUT_NO_MEMORY, "no memory for the request");
        return send_reply(rq);
    }
    t->kind = SRV_TASK_CALL;
    t->call = run_offloaded;
    srv_req_to_task(rq, t);
    return MHD_YES;
}

static enum MHD_Result on_request(void *cls, struct MHD_Connection *conn, const char *url,
                                  const char *method, const char *version,
                                  const char *upload_data, size_t *upload_data_size,
                                  void **req_cls)
{
    srv_request *rq = *req_cls;
    if (!rq) { /* no URI callback ran (cannot happen with it installed) */
        rq = request_new(cls, conn);
        if (!rq) return MHD_NO;
        *req_cls = rq;
    }
    if (rq->phase == PH_NEW) { /* headers only */
        snprintf(rq->method, sizeof rq->method, "%s", method);
        snprintf(rq->path, sizeof rq->path, "%s", url);
        if (admit(rq) != 0) return send_reply(rq); /* the body (if any) is dropped */
        rq->phase = PH_BODY;
        return MHD_YES;
    }
    if (rq->phase == PH_BODY) {
        if (*upload_data_size) {
            size_t n = *upload_data_size;
            *upload_data_size = 0;
            return take_body(rq, upload_data, n);
        }
        srv_conns_received(rq->http->conns, rq->slot);
        if (rq->too_big) {
            srv_outcome_fail(&rq->outcome, SRV_OUT_BODY_TOO_LARGE,
                             "the request body may have at most %zu bytes", rq->body_limit);
            return send_reply(rq);
        }
        if (rq->route->offload) return offload(rq);
        srv_handled hd = rq->route->handler(rq);
        if (hd == SRV_SUSPENDED) return MHD_YES;
        return send_reply(rq);
    }
    if (rq->phase == PH_WAIT) {
        if (!atomic_load(&rq->ready)) return MHD_YES; /* spurious call */
        return send_reply(rq);
    }
    return MHD_YES;
}

static void on_completed(void *cls, struct MHD_Connection *conn, void **req_cls,
                         enum MHD_RequestTerminationCode toe)
{
    srv_http *h = cls;
    srv_request *rq = *req_cls;
    if (!rq) return;
    *req_cls = NULL;
    double ms = (srv_mono() - rq->t0) * 1e3;
    if (rq->was_suspended) atomic_fetch_sub(&h->suspended, 1);
    if (rq->phase == PH_SENT) {
        srv_metrics_http(rq->sent_status);
        srv_log("http %s %s %u %zu %.2fms%s", rq->method, rq->path, rq->sent_status,
                rq->sent_bytes, ms, toe == MHD_REQUEST_TERMINATED_COMPLETED_OK ? "" : " (aborted)");
    } else {
        srv_log("http %s %s - 0 %.2fms (closed by the client, on a timeout or by libmicrohttpd)",
                rq->method[0] ? rq->method : "?", rq->path, ms);
    }
    srv_conns_answered(h->conns, rq->slot);
    int trim = rq->body_cap >= TRIM_AFTER_BYTES || rq->body_seen >= TRIM_AFTER_BYTES;
    free(rq->body);
    srv_outcome_clear(&rq->outcome);
    srv_reply_clear(&rq->reply);
    free(rq);
    if (trim) malloc_trim(0); /* a big body's pages go back at once: RSS stays flat */
}

#if defined(__GNUC__)
__attribute__((format(printf, 2, 0)))
#endif
static void on_mhd_log(void *cls, const char *fmt, va_list ap)
{
    char msg[512];
    vsnprintf(msg, sizeof msg, fmt, ap);
    size_t n = strlen(msg);
    while (n && (msg[n - 1] == '\n' || msg[n - 1] == '\r')) msg[--n] = '\0';
    srv_log("mhd: %s", msg);
}

int srv_http_start(const srv_ctx *ctx, srv_http **out)
{
    *out = NULL;
    const srv_config *cfg = ctx->cfg;
    srv_http *h = calloc(1, sizeof *h);
    if (!h) return -1;
    h->ctx = ctx;
    if (srv_conns_create(cfg->request_timeout, &h->conns) != 0) {
        free(h);
        return -1;
    }
    struct addrinfo hints, *ai = NULL;
    memset(&hints, 0, sizeof hints);
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_STREAM;
    hints.ai_flags = AI_NUMERICSERV | AI_PASSIVE;
    char port[16];
    snprintf(port, sizeof port, "%u", cfg->port);
    int gai = getaddrinfo(cfg->host[0] ? cfg->host : NULL, port, &hints, &ai);
    if (gai != 0 || !ai) {
        srv_log("cannot resolve listen address %s: %s", cfg->host, gai_strerror(gai));
        srv_http_stop(&h);
        return -1;
    }
    struct sockaddr_storage addr;
    memset(&addr, 0, sizeof addr);
    memcpy(&addr, ai->ai_addr, ai->ai_addrlen);
    int v6 = ai->ai_family == AF_INET6;
    freeaddrinfo(ai);

    unsigned flags = MHD_USE_AUTO_INTERNAL_THREAD | MHD_ALLOW_SUSPEND_RESUME | MHD_USE_ERROR_LOG;
    if (v6) flags |= MHD_USE_IPv6;
    h->d = MHD_start_daemon(
        flags, (uint16_t)cfg->port, NULL, NULL, on_request, h,
        MHD_OPTION_EXTERNAL_LOGGER, on_mhd_log, NULL, /* first, so it sees every message */
        MHD_OPTION_SOCK_ADDR, (struct sockaddr *)&addr,
        MHD_OPTION_THREAD_POOL_SIZE, (unsigned int)cfg->http_threads,
        MHD_OPTION_CONNECTION_LIMIT, (unsigned int)cfg->max_connections,
        MHD_OPTION_PER_IP_CONNECTION_LIMIT, (unsigned int)cfg->per_ip_connections,
        MHD_OPTION_CONNECTION_TIMEOUT, (unsigned int)cfg->conn_timeout,
        MHD_OPTION_CONNECTION_MEMORY_LIMIT, MHD_POOL_BYTES,
        MHD_OPTION_LISTEN_BACKLOG_SIZE, (unsigned int)512,
        MHD_OPTION_URI_LOG_CALLBACK, on_uri, h,
        MHD_OPTION_NOTIFY_CONNECTION, on_connection, h,
        MHD_OPTION_NOTIFY_COMPLETED, on_completed, h,
        MHD_OPTION_END);
    if (!h->d) {
        srv_log("cannot listen on %s:%u (address in use or not available?)", cfg->host,
                cfg->port);
        srv_http_stop(&h);
        return -1;
    }
    *out = h;
    return 0;
}

void srv_http_quiesce(srv_http *h)
{
    if (!h || !h->d) return;
    MHD_socket fd = MHD_quiesce_daemon(h->d);
    if (fd != MHD_INVALID_SOCKET) close(fd);
}

size_t srv_http_suspended(const srv_http *h) { return h ? atomic_load(&h->suspended) : 0; }

void srv_http_stop(srv_http **pp)
{
    if (!pp || !*pp) return;
    if ((*pp)->d) MHD_stop_daemon((*pp)->d);
    srv_conns_free(&(*pp)->conns);
    free(*pp);
    *pp = NULL;
}
