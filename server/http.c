/* HTTP: libmicrohttpd set-up, the static route table, per-request state, bodies, replies.
 *
 * MHD runs its internal polling threads (a thread pool, epoll where available); they do I/O
 * only.  For each request the access handler is called (1) with the headers: the route, the
 * token and Content-Length are checked and an error is answered at once; (2) with each piece
 * of the body: it is accumulated up to the route's limit, past which the rest is counted and
 * dropped (chunked bodies: 413 once the upload ends); (3) once more with the body complete:
 * the route's handler runs.  A handler that needs a worker suspends the connection; the worker
 * fills rq->reply and resumes it, and MHD calls the handler a last time to send the reply.
 * The request state lives in *req_cls and is freed in the completed callback, which also
 * writes the request's log line and counts it in the metrics.
 */
#include "server.h"

#include <arpa/inet.h>
#include <netdb.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cjson/cJSON.h>
#include <microhttpd.h>

srv_ctx srv_g;

/* A chunked body past the limit is read and dropped up to this many extra bytes so the client
 * can read its 413; past it the connection is closed. */
#define DISCARD_MAX ((size_t)64 << 20)

/* ------------------------------------------------------------------------------------------ */
/* Route table                                                                                  */
/* ------------------------------------------------------------------------------------------ */
#define BODY_CFG SIZE_MAX /* the --body-max limit */

static const srv_route routes[] = {
    {.method = "GET", .path = "/", .handler = srv_route_root, .open = 1},
    {.method = "GET", .path = "/ui/**", .handler = srv_route_ui, .open = 1},
    {.method = "GET", .path = "/health", .handler = srv_route_health, .open = 1},
    {.method = "GET", .path = "/metrics", .handler = srv_route_metrics},
    {.method = "GET", .path = "/conformance", .handler = srv_route_conformance},
    {.method = "GET", .path = "/processes", .handler = srv_route_processes},
    {.method = "GET", .path = "/processes/*", .handler = srv_route_process},
    {.method = "POST", .path = "/processes/*/execution", .handler = srv_route_execute,
     .body_max = BODY_CFG},
    {.method = "GET", .path = "/jobs", .handler = srv_route_jobs},
    {.method = "GET", .path = "/jobs/*", .handler = srv_route_job},
    {.method = "DELETE", .path = "/jobs/*", .handler = srv_route_dismiss},
    {.method = "GET", .path = "/jobs/*/results", .handler = srv_route_results},
    {.method = "GET", .path = "/jobs/*/figures/*", .handler = srv_route_figure},
};
#define N_ROUTES (sizeof routes / sizeof routes[0])

enum { PH_BODY = 1, PH_WAIT, PH_SENT };

#define MAX_PARAMS 2

struct srv_request {
    srv_http *http;
    struct MHD_Connection *conn;
    const srv_route *route;
    char method[16];
    char path[512];
    char params[MAX_PARAMS][160];
    char *body;
    size_t body_len, body_cap, body_limit, discarded;
    int too_big;
    int phase;
    int was_suspended;       /* counted in srv_http.suspended until completed */
    _Atomic int ready;       /* set by the worker before it resumes the connection */
    srv_reply reply;
    unsigned sent_status;
    size_t sent_bytes;
    double t0;
};

struct srv_http {
    struct MHD_Daemon *d;
    const srv_config *cfg;
    _Atomic size_t suspended; /* requests suspended at some point and not yet completed */
};

/* ------------------------------------------------------------------------------------------ */
/* Replies                                                                                      */
/* ------------------------------------------------------------------------------------------ */
void srv_reply_clear(srv_reply *r)
{
    free(r->body);
    memset(r, 0, sizeof *r);
}

int srv_reply_set(srv_reply *r, unsigned status, const char *content_type, char *body,
                  size_t len)
{
    free(r->body);
    r->body = NULL;
    r->len = 0;
    if (!body && len) {
        r->status = 500;
        r->content_type = "text/plain; charset=utf-8";
        return -1;
    }
    r->status = status;
    r->content_type = content_type;
    r->body = body;
    r->len = len;
    return 0;
}

int srv_reply_copy(srv_reply *r, unsigned status, const char *content_type, const void *data,
                   size_t len)
{
    char *b = malloc(len ? len : 1);
    if (b && len) memcpy(b, data, len);
    return srv_reply_set(r, status, content_type, b, len);
}

void srv_reply_header(srv_reply *r, const char *name, const char *value)
{
    if (r->n_headers >= sizeof r->headers / sizeof r->headers[0]) return;
    snprintf(r->headers[r->n_headers][0], sizeof r->headers[0][0], "%s", name);
    snprintf(r->headers[r->n_headers][1], sizeof r->headers[0][1], "%s", value);
    r->n_headers++;
}

/* OGC API - Processes exception types where the standard defines one; ours otherwise. */
static void problem_type(const char *slug, char *out, size_t len)
{
    static const char *const ogc[] = {"result-not-ready", "no-such-job", "no-such-process",
                                      NULL};
    if (strchr(slug, ':')) {
        snprintf(out, len, "%s", slug);
        return;
    }
    for (int i = 0; ogc[i]; i++) {
        if (strcmp(slug, ogc[i]) == 0) {
            snprintf(out, len, "http://www.opengis.net/def/exceptions/ogcapi-processes-1/1.0/%s",
                     slug);
            return;
        }
    }
    snprintf(out, len, "/problems/%s", slug);
}

/* Append text before the closing brace of the JSON object in obj (malloc'd, consumed):
 * splices already-serialized JSON without parsing it again (cJSON's parser writes a global
 * error position, so the daemon never parses JSON itself: the api layer owns parsing). */
char *srv_json_splice(char *obj, const char *name, const char *json)
{
    if (!obj || !json) return obj;
    size_t lo = strlen(obj), ln = strlen(name), lj = strlen(json);
    if (lo < 2 || obj[lo - 1] != '}') return obj;
    char *out = malloc(lo + ln + lj + 8);
    if (!out) { free(obj); return NULL; }
    int empty = lo == 2; /* "{}" */
    memcpy(out, obj, lo - 1);
    size_t k = lo - 1;
    if (!empty) out[k++] = ',';
    out[k++] = '"';
    memcpy(out + k, name, ln);
    k += ln;
    out[k++] = '"';
    out[k++] = ':';
    memcpy(out + k, json, lj);
    k += lj;
    out[k++] = '}';
    out[k] = '\0';
    free(obj);
    return out;
}

void srv_reply_problem(srv_reply *r, unsigned status, const char *type, const char *title,
                       const char *detail, const char *errors_json)
{
    char t[200];
    problem_type(type, t, sizeof t);
    cJSON *o = cJSON_CreateObject();
    cJSON_AddStringToObject(o, "type", t);
    cJSON_AddStringToObject(o, "title", title);
    cJSON_AddNumberToObject(o, "status", status);
    cJSON_AddStringToObject(o, "detail", detail ? detail : "");
    char *text = cJSON_PrintUnformatted(o);
    cJSON_Delete(o);
    if (text && errors_json) text = srv_json_splice(text, "errors", errors_json);
    if (!text) {
        static const char fallback[] = "{\"type\":\"/problems/no-memory\",\"title\":\"Out of "
                                       "memory\",\"status\":500}";
        srv_reply_copy(r, 500, "application/problem+json", fallback, sizeof fallback - 1);
        return;
    }
    srv_reply_set(r, status, "application/problem+json", text, strlen(text));
}

void srv_reply_issues(srv_reply *r, unsigned status, const char *type, const char *title,
                      const api_issues *is)
{
    char *errs = api_issues_json(is);
    char detail[600];
    if (is->n == 1)
        snprintf(detail, sizeof detail, "%s: %s", is->items[0].path, is->items[0].message);
    else
        snprintf(detail, sizeof detail, "%zu problems found (listed in errors)", is->n);
    srv_reply_problem(r, status, type, title, detail, errs);
    free(errs);
}

/* ------------------------------------------------------------------------------------------ */
/* Request accessors                                                                            */
/* ------------------------------------------------------------------------------------------ */
const char *srv_req_param(const srv_request *rq, int i)
{
    return (i >= 0 && i < MAX_PARAMS) ? rq->params[i] : "";
}

const char *srv_req_arg(const srv_request *rq, const char *name)
{
    return MHD_lookup_connection_value(rq->conn, MHD_GET_ARGUMENT_KIND, name);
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
srv_reply *srv_req_reply(srv_request *rq) { return &rq->reply; }

void srv_req_suspend(srv_request *rq)
{
    rq->phase = PH_WAIT;
    atomic_store(&rq->ready, 0);
    if (!rq->was_suspended) atomic_fetch_add(&rq->http->suspended, 1);
    rq->was_suspended = 1;
    MHD_suspend_connection(rq->conn);
}

void srv_req_resume(srv_request *rq)
{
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
            if (!*s) return 0;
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

/* Constant-time comparison of the bearer token: the time depends on the lengths only. */
static int token_ok(const char *given, const char *want)
{
    if (!given) return 0;
    if (strncasecmp(given, "Bearer ", 7) != 0) return 0;
    given += 7;
    while (*given == ' ') given++;
    size_t lg = strlen(given), lw = strlen(want);
    size_t n = lg > lw ? lg : lw;
    volatile unsigned char diff = (unsigned char)(lg != lw);
    for (size_t i = 0; i < n; i++) {
        unsigned char a = i < lg ? (unsigned char)given[i] : 0;
        unsigned char b = i < lw ? (unsigned char)want[i] : 0;
        diff |= (unsigned char)(a ^ b);
    }
    return diff == 0;
}

/* ------------------------------------------------------------------------------------------ */
/* MHD callbacks                                                                                */
/* ------------------------------------------------------------------------------------------ */
static enum MHD_Result send_reply(srv_request *rq)
{
    srv_reply *r = &rq->reply;
    if (!r->status) srv_reply_problem(r, 500, "no-reply", "Internal error", "no reply", NULL);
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
    enum MHD_Result ret = MHD_queue_response(rq->conn, r->status, resp);
    MHD_destroy_response(resp);
    return ret;
}

static void route_request(srv_request *rq)
{
    const srv_config *cfg = rq->http->cfg;
    int path_known = 0;
    char allow[64] = "";
    for (size_t i = 0; i < N_ROUTES; i++) {
        if (!match(routes[i].path, rq->path, NULL)) continue;
        path_known = 1;
        if (same_method(routes[i].method, rq->method)) {
            match(routes[i].path, rq->path, rq);
            rq->route = &routes[i];
            break;
        }
        if (!strstr(allow, routes[i].method)) {
            size_t l = strlen(allow);
            snprintf(allow + l, sizeof allow - l, "%s%s", l ? ", " : "", routes[i].method);
            if (strcmp(routes[i].method, "GET") == 0) {
                l = strlen(allow);
                snprintf(allow + l, sizeof allow - l, ", HEAD");
            }
        }
    }
    if (!rq->route) {
        if (path_known) {
            char detail[128];
            snprintf(detail, sizeof detail, "%s is not allowed here; allowed: %s", rq->method,
                     allow);
            srv_reply_problem(&rq->reply, 405, "method-not-allowed", "Method not allowed",
                              detail, NULL);
            srv_reply_header(&rq->reply, "Allow", allow);
        } else {
            srv_reply_problem(&rq->reply, 404, "not-found", "Not found",
                              "no such resource", NULL);
        }
        return;
    }
    if (cfg->token && !rq->route->open &&
        !token_ok(srv_req_header(rq, "Authorization"), cfg->token)) {
        srv_reply_problem(&rq->reply, 401, "unauthorized", "Unauthorized",
                          "a valid 'Authorization: Bearer <token>' header is required", NULL);
        srv_reply_header(&rq->reply, "WWW-Authenticate", "Bearer realm=\"" SRV_NAME "\"");
        return;
    }
    rq->body_limit = rq->route->body_max == BODY_CFG ? cfg->body_max : rq->route->body_max;
    const char *cl = srv_req_header(rq, "Content-Length");
    if (cl) {
        char *end = NULL;
        unsigned long long n = strtoull(cl, &end, 10);
        if (end == cl || (n > rq->body_limit)) {
            char detail[160];
            snprintf(detail, sizeof detail, "the request body may have at most %zu bytes%s",
                     rq->body_limit, rq->body_limit ? "" : " (this resource takes no body)");
            srv_reply_problem(&rq->reply, 413, "body-too-large", "Request body too large",
                              detail, NULL);
        }
    }
}

static enum MHD_Result on_request(void *cls, struct MHD_Connection *conn, const char *url,
                                  const char *method, const char *version,
                                  const char *upload_data, size_t *upload_data_size,
                                  void **req_cls)
{
    srv_http *h = cls;
    srv_request *rq = *req_cls;
    if (!rq) { /* headers only */
        rq = calloc(1, sizeof *rq);
        if (!rq) return MHD_NO;
        rq->http = h;
        rq->conn = conn;
        rq->t0 = srv_mono();
        snprintf(rq->method, sizeof rq->method, "%s", method);
        snprintf(rq->path, sizeof rq->path, "%s", url);
        *req_cls = rq;
        route_request(rq);
        if (rq->reply.status) return send_reply(rq); /* the body (if any) is dropped */
        rq->phase = PH_BODY;
        return MHD_YES;
    }
    if (rq->phase == PH_BODY) {
        if (*upload_data_size) {
            size_t n = *upload_data_size;
            *upload_data_size = 0;
            if (rq->too_big || rq->body_len + n > rq->body_limit) {
                if (!rq->too_big) {
                    rq->too_big = 1;
                    free(rq->body);
                    rq->body = NULL;
                    rq->body_len = rq->body_cap = 0;
                }
                rq->discarded += n;
                return rq->discarded > DISCARD_MAX ? MHD_NO : MHD_YES;
            }
            if (rq->body_len + n + 1 > rq->body_cap) {
                size_t cap = rq->body_cap ? rq->body_cap : 4096;
                while (cap < rq->body_len + n + 1) cap *= 2;
                char *nb = realloc(rq->body, cap);
                if (!nb) return MHD_NO;
                rq->body = nb;
                rq->body_cap = cap;
            }
            memcpy(rq->body + rq->body_len, upload_data, n);
            rq->body_len += n;
            rq->body[rq->body_len] = '\0';
            return MHD_YES;
        }
        if (rq->too_big) {
            char detail[160];
            snprintf(detail, sizeof detail, "the request body may have at most %zu bytes",
                     rq->body_limit);
            srv_reply_problem(&rq->reply, 413, "body-too-large", "Request body too large",
                              detail, NULL);
            return send_reply(rq);
        }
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
        srv_log("http %s %s - 0 %.2fms (closed by the client or on timeout)", rq->method,
                rq->path, ms);
    }
    free(rq->body);
    srv_reply_clear(&rq->reply);
    free(rq);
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

int srv_http_start(const srv_config *cfg, srv_http **out)
{
    *out = NULL;
    srv_http *h = calloc(1, sizeof *h);
    if (!h) return -1;
    h->cfg = cfg;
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
        free(h);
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
        MHD_OPTION_CONNECTION_TIMEOUT, (unsigned int)cfg->conn_timeout,
        MHD_OPTION_LISTEN_BACKLOG_SIZE, (unsigned int)512,
        MHD_OPTION_NOTIFY_COMPLETED, on_completed, h,
        MHD_OPTION_END);
    if (!h->d) {
        srv_log("cannot listen on %s:%u (address in use or not available?)", cfg->host,
                cfg->port);
        free(h);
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
    free(*pp);
    *pp = NULL;
}
