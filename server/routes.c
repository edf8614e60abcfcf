/* Handlers of every endpoint of shared/API.md (OGC API - Processes 1.0 core job model).
 * Handlers run on MHD threads: they parse, read the job index or the store and reply, or
 * hand the request to a worker (flights, CSV and selections, figures) and suspend it. */
#include "server.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include <cjson/cJSON.h>

#define REL_OGC "http://www.opengis.net/def/rel/ogc/1.0/"
#define JSON_TYPE "application/json"
#define LIST_LIMIT_DEFAULT 100
#define LIST_LIMIT_MAX 10000

/* ------------------------------------------------------------------------------------------ */
/* JSON helpers                                                                                 */
/* ------------------------------------------------------------------------------------------ */
static void add_link(cJSON *links, const char *href, const char *rel, const char *type,
                     const char *title)
{
    cJSON *l = cJSON_CreateObject();
    cJSON_AddStringToObject(l, "href", href);
    cJSON_AddStringToObject(l, "rel", rel);
    if (type) cJSON_AddStringToObject(l, "type", type);
    if (title) cJSON_AddStringToObject(l, "title", title);
    cJSON_AddItemToArray(links, l);
}

/* Serialize o (deleted) into the reply. */
static srv_handled reply_json(srv_request *rq, unsigned status, cJSON *o)
{
    char *text = o ? cJSON_PrintUnformatted(o) : NULL;
    cJSON_Delete(o);
    srv_reply *r = srv_req_reply(rq);
    if (!text) {
        srv_reply_problem(r, 500, "no-memory", "Out of memory", "the reply could not be built",
                          NULL);
        return SRV_DONE;
    }
    srv_reply_set(r, status, JSON_TYPE, text, strlen(text));
    return SRV_DONE;
}

static srv_handled problem(srv_request *rq, unsigned status, const char *type,
                           const char *title, const char *detail)
{
    srv_reply_problem(srv_req_reply(rq), status, type, title, detail, NULL);
    return SRV_DONE;
}

static cJSON *status_info(const srv_job_info *in)
{
    cJSON *o = cJSON_CreateObject();
    char buf[64], href[96];
    cJSON_AddStringToObject(o, "jobID", in->id);
    cJSON_AddStringToObject(o, "processID", SRV_PROCESS_ID);
    cJSON_AddStringToObject(o, "type", "process");
    cJSON_AddStringToObject(o, "status", srv_status_name(in->status));
    if (in->name[0]) cJSON_AddStringToObject(o, "name", in->name);
    cJSON_AddStringToObject(o, "message", in->message);
    srv_rfc3339(in->created, buf, sizeof buf);
    if (buf[0]) cJSON_AddStringToObject(o, "created", buf);
    srv_rfc3339(in->started, buf, sizeof buf);
    if (buf[0]) cJSON_AddStringToObject(o, "started", buf);
    srv_rfc3339(in->finished, buf, sizeof buf);
    if (buf[0]) cJSON_AddStringToObject(o, "finished", buf);
    srv_rfc3339(in->updated, buf, sizeof buf);
    if (buf[0]) cJSON_AddStringToObject(o, "updated", buf);
    double p = floor(in->progress);
    cJSON_AddNumberToObject(o, "progress", p < 0 ? 0 : p > 100 ? 100 : p);
    cJSON *links = cJSON_AddArrayToObject(o, "links");
    snprintf(href, sizeof href, "/jobs/%s", in->id);
    add_link(links, href, "self", JSON_TYPE, "job status");
    if (in->status == SRV_SUCCESSFUL || (in->status == SRV_FAILED && in->has_result)) {
        snprintf(href, sizeof href, "/jobs/%s/results", in->id);
        add_link(links, href, REL_OGC "results", JSON_TYPE,
                 in->status == SRV_SUCCESSFUL ? "job results"
                                              : "partial results up to the failure");
    }
    return o;
}

/* The job named by the first path parameter, or a 404 reply. */
static int lookup_job(srv_request *rq, srv_job_info *info)
{
    const char *id = srv_req_param(rq, 0);
    if (!srv_uuid_valid(id) || srv_queue_info(srv_g.queue, id, info) != 0) {
        char detail[256];
        snprintf(detail, sizeof detail, "no job with ID '%.64s'", id);
        problem(rq, 404, "no-such-job", "No such job", detail);
        return -1;
    }
    return 0;
}

/* For results and figures: the job must be successful, or a failed flight with its partial
 * history stored (its document says "failed" and why). */
static int require_result(srv_request *rq, const srv_job_info *info)
{
    char detail[400];
    switch (info->status) {
    case SRV_SUCCESSFUL:
        return 0;
    case SRV_ACCEPTED:
    case SRV_RUNNING:
        snprintf(detail, sizeof detail, "job %s is %s (progress %.0f %%); try again when it is "
                 "successful", info->id, srv_status_name(info->status), floor(info->progress));
        problem(rq, 404, "result-not-ready", "Result not ready", detail);
        return -1;
    case SRV_DISMISSED:
        snprintf(detail, sizeof detail, "job %s was dismissed", info->id);
        problem(rq, 410, "job-dismissed", "Job dismissed", detail);
        return -1;
    default:
        if (info->has_result) return 0;
        snprintf(detail, sizeof detail, "job %s failed: %s", info->id, info->message);
        problem(rq, 422, "flight-failed", "The flight failed", detail);
        return -1;
    }
}

/* ------------------------------------------------------------------------------------------ */
/* Landing page, UI, conformance                                                                */
/* ------------------------------------------------------------------------------------------ */
static const srv_asset *find_asset(const char *path)
{
    for (const srv_asset *a = srv_ui_assets; a->path; a++)
        if (strcmp(a->path, path) == 0) return a;
    return NULL;
}

static srv_handled send_asset(srv_request *rq, const srv_asset *a)
{
    srv_reply *r = srv_req_reply(rq);
    srv_reply_copy(r, 200, a->content_type, a->data, a->len);
    srv_reply_header(r, "Cache-Control", "no-cache");
    return SRV_DONE;
}

static int wants_json(srv_request *rq)
{
    const char *f = srv_req_arg(rq, "f");
    if (f) return strcmp(f, "json") == 0;
    const char *acc = srv_req_header(rq, "Accept");
    if (!acc) return 0;
    const char *j = strstr(acc, "application/json");
    const char *h = strstr(acc, "text/html");
    return j && (!h || j < h);
}

srv_handled srv_route_root(srv_request *rq)
{
    if (!wants_json(rq)) {
        const srv_asset *a = find_asset("/");
        if (a) {
            srv_handled hd = send_asset(rq, a);
            srv_reply_header(srv_req_reply(rq), "Vary", "Accept");
            return hd;
        }
    }
    cJSON *o = cJSON_CreateObject();
    cJSON_AddStringToObject(o, "title", "flexascent");
    cJSON_AddStringToObject(o, "description",
                            "Launch-vehicle pitch-plane response and bending loads in detailed "
                            "wind profiles, as an OGC API - Processes service.");
    cJSON_AddStringToObject(o, "version", FA_VERSION);
    cJSON *links = cJSON_AddArrayToObject(o, "links");
    add_link(links, "/", "self", JSON_TYPE, "this document");
    add_link(links, "/", "alternate", "text/html", "the browser UI");
    add_link(links, "/conformance", REL_OGC "conformance", JSON_TYPE, "conformance classes");
    add_link(links, "/processes", REL_OGC "processes", JSON_TYPE, "the processes");
    add_link(links, "/jobs", REL_OGC "job-list", JSON_TYPE, "the jobs");
    add_link(links, "/health", "status", JSON_TYPE, "health");
    add_link(links, "/metrics", "monitor", "text/plain", "Prometheus metrics");
    srv_handled hd = reply_json(rq, 200, o);
    srv_reply_header(srv_req_reply(rq), "Vary", "Accept");
    return hd;
}

srv_handled srv_route_ui(srv_request *rq)
{
    const srv_asset *a = find_asset(srv_req_path(rq));
    if (!a) return problem(rq, 404, "not-found", "Not found", "no such UI file");
    return send_asset(rq, a);
}

srv_handled srv_route_conformance(srv_request *rq)
{
    cJSON *o = cJSON_CreateObject();
    cJSON *c = cJSON_AddArrayToObject(o, "conformsTo");
    static const char *const classes[] = {
        "http://www.opengis.net/spec/ogcapi-processes-1/1.0/conf/core",
        "http://www.opengis.net/spec/ogcapi-processes-1/1.0/conf/json",
        "http://www.opengis.net/spec/ogcapi-processes-1/1.0/conf/job-list",
        "http://www.opengis.net/spec/ogcapi-processes-1/1.0/conf/dismiss", NULL};
    for (int i = 0; classes[i]; i++) cJSON_AddItemToArray(c, cJSON_CreateString(classes[i]));
    return reply_json(rq, 200, o);
}

/* ------------------------------------------------------------------------------------------ */
/* Processes                                                                                    */
/* ------------------------------------------------------------------------------------------ */
static cJSON *process_summary(void)
{
    cJSON *o = cJSON_CreateObject();
    cJSON_AddStringToObject(o, "id", SRV_PROCESS_ID);
    cJSON_AddStringToObject(o, "title", "Flexible launch-vehicle ascent");
    cJSON_AddStringToObject(o, "description",
                            "Flies a job spec (vehicle, control, trajectory, wind, integration, "
                            "outputs) and returns the result document: summary, histories, "
                            "modes as flown and warnings.");
    cJSON_AddStringToObject(o, "version", FA_VERSION);
    cJSON *jc = cJSON_AddArrayToObject(o, "jobControlOptions");
    cJSON_AddItemToArray(jc, cJSON_CreateString("sync-execute"));
    cJSON_AddItemToArray(jc, cJSON_CreateString("async-execute"));
    cJSON_AddItemToArray(jc, cJSON_CreateString("dismiss"));
    cJSON *ot = cJSON_AddArrayToObject(o, "outputTransmission");
    cJSON_AddItemToArray(ot, cJSON_CreateString("value"));
    cJSON *links = cJSON_AddArrayToObject(o, "links");
    add_link(links, "/processes/" SRV_PROCESS_ID, "self", JSON_TYPE, "process description");
    add_link(links, "/processes/" SRV_PROCESS_ID "/execution", REL_OGC "execute", JSON_TYPE,
             "execute the process");
    return o;
}

srv_handled srv_route_processes(srv_request *rq)
{
    cJSON *o = cJSON_CreateObject();
    cJSON *ps = cJSON_AddArrayToObject(o, "processes");
    cJSON_AddItemToArray(ps, process_summary());
    cJSON *links = cJSON_AddArrayToObject(o, "links");
    add_link(links, "/processes", "self", JSON_TYPE, "process list");
    return reply_json(rq, 200, o);
}

/* The job spec's top-level members (docs/spec.md) as the process inputs. */
static const struct {
    const char *name, *title, *type;
    int required;
} spec_members[] = {
    {"name", "Free label, echoed in the result", "string", 0},
    {"units", "Unit system: \"US\" (ft, slug, lbf, s; default) or \"SI\" (m, kg, N, s)",
     "string", 0},
    {"vehicle", "Geometry, mass, tanks, structure or given modes, propulsion, aerodynamics",
     "object", 1},
    {"control", "Autopilot gains, filter, integrator, actuator, limits", "object", 1},
    {"trajectory", "Launch altitude, vertical rise, pitch program", "object", 1},
    {"wind", "Wind profile: speed/direction table, headwind table or CSV", "object", 0},
    {"integration", "Method, tolerances, step limits, t_final, output_interval", "object", 0},
    {"outputs", "Body stations for bending moment and shear histories", "object", 0},
    {"model", "Physics switches", "object", 0},
};

srv_handled srv_route_process(srv_request *rq)
{
    if (strcmp(srv_req_param(rq, 0), SRV_PROCESS_ID) != 0) {
        char detail[200];
        snprintf(detail, sizeof detail, "no process '%.64s' (the only one is '%s')",
                 srv_req_param(rq, 0), SRV_PROCESS_ID);
        return problem(rq, 404, "no-such-process", "No such process", detail);
    }
    cJSON *o = process_summary();
    cJSON *inputs = cJSON_AddObjectToObject(o, "inputs");
    for (size_t i = 0; i < sizeof spec_members / sizeof spec_members[0]; i++) {
        cJSON *in = cJSON_AddObjectToObject(inputs, spec_members[i].name);
        cJSON_AddStringToObject(in, "title", spec_members[i].title);
        cJSON_AddStringToObject(in, "description", "See docs/spec.md.");
        cJSON_AddNumberToObject(in, "minOccurs", spec_members[i].required);
        cJSON_AddNumberToObject(in, "maxOccurs", 1);
        cJSON *schema = cJSON_AddObjectToObject(in, "schema");
        cJSON_AddStringToObject(schema, "type", spec_members[i].type);
    }
    cJSON *outputs = cJSON_AddObjectToObject(o, "outputs");
    cJSON *res = cJSON_AddObjectToObject(outputs, "result");
    cJSON_AddStringToObject(res, "title", "Result document (docs/results.md)");
    cJSON *schema = cJSON_AddObjectToObject(res, "schema");
    cJSON_AddStringToObject(schema, "type", "object");
    cJSON_AddStringToObject(schema, "contentMediaType", JSON_TYPE);
    /* the example spec is spliced in as text: the daemon never parses JSON (see http.c) */
    char *text = cJSON_PrintUnformatted(o);
    cJSON_Delete(o);
    char *example = api_example_spec(NULL);
    if (text && example) {
        char *wrap = srv_json_splice(strdup("{}"), "inputs", example);
        text = srv_json_splice(text, "example", wrap);
        free(wrap);
    }
    free(example);
    if (!text) return problem(rq, 500, "no-memory", "Out of memory", "process description");
    srv_reply_set(srv_req_reply(rq), 200, JSON_TYPE, text, strlen(text));
    return SRV_DONE;
}

/* ------------------------------------------------------------------------------------------ */
/* Execution                                                                                    */
/* ------------------------------------------------------------------------------------------ */
/* Case-insensitive search (strcasestr is a GNU extension). */
static const char *find_ci(const char *hay, const char *needle)
{
    size_t n = strlen(needle);
    for (; *hay; hay++)
        if (strncasecmp(hay, needle, n) == 0) return hay;
    return NULL;
}

/* RFC 7240: does the Prefer header hold the respond-async token? */
static int prefer_async(const char *prefer)
{
    if (!prefer) return 0;
    const char *p = prefer;
    while ((p = find_ci(p, "respond-async")) != NULL) {
        int start_ok = p == prefer || p[-1] == ',' || p[-1] == ' ' || p[-1] == ';';
        char e = p[13];
        if (start_ok && (e == '\0' || e == ',' || e == ' ' || e == ';')) return 1;
        p += 13;
    }
    return 0;
}

/* A strict JSON syntax check of the request body that also finds the top-level members'
 * value spans, so the job spec ("inputs") is handed to api_job_parse and stored as the very
 * text the client sent: no DOM is built and no number is converted or printed here (the api
 * layer parses the spec once). */
#define SCAN_DEPTH_MAX 512
typedef struct {
    const char *p, *end, *start;
} scanner;

static void scan_ws(scanner *s)
{
    while (s->p < s->end && (*s->p == ' ' || *s->p == '\t' || *s->p == '\n' || *s->p == '\r'))
        s->p++;
}

static int scan_string(scanner *s)
{
    if (s->p >= s->end || *s->p != '"') return -1;
    s->p++;
    while (s->p < s->end) {
        unsigned char c = (unsigned char)*s->p;
        if (c == '"') { s->p++; return 0; }
        if (c < 0x20) return -1;
        if (c == '\\') {
            if (++s->p >= s->end) return -1;
            c = (unsigned char)*s->p;
            if (c == 'u') {
                for (int i = 1; i <= 4; i++)
                    if (s->p + i >= s->end || !isxdigit((unsigned char)s->p[i])) return -1;
                s->p += 4;
            } else if (!strchr("\"\\/bfnrt", c)) {
                return -1;
            }
        }
        s->p++;
    }
    return -1;
}

static int scan_digits(scanner *s)
{
    const char *b = s->p;
    while (s->p < s->end && *s->p >= '0' && *s->p <= '9') s->p++;
    return s->p > b ? 0 : -1;
}

static int scan_number(scanner *s)
{
    if (s->p < s->end && *s->p == '-') s->p++;
    if (s->p < s->end && *s->p == '0') s->p++;
    else if (scan_digits(s)) return -1;
    if (s->p < s->end && *s->p == '.') {
        s->p++;
        if (scan_digits(s)) return -1;
    }
    if (s->p < s->end && (*s->p == 'e' || *s->p == 'E')) {
        s->p++;
        if (s->p < s->end && (*s->p == '+' || *s->p == '-')) s->p++;
        if (scan_digits(s)) return -1;
    }
    return 0;
}

static int scan_literal(scanner *s, const char *lit)
{
    size_t n = strlen(lit);
    if ((size_t)(s->end - s->p) < n || memcmp(s->p, lit, n) != 0) return -1;
    s->p += n;
    return 0;
}

static int scan_value(scanner *s, int depth)
{
    if (depth > SCAN_DEPTH_MAX) return -1;
    scan_ws(s);
    if (s->p >= s->end) return -1;
    char c = *s->p;
    if (c == '{' || c == '[') {
        char close = c == '{' ? '}' : ']';
        s->p++;
        scan_ws(s);
        if (s->p < s->end && *s->p == close) { s->p++; return 0; }
        for (;;) {
            if (c == '{') {
                scan_ws(s);
                if (scan_string(s)) return -1;
                scan_ws(s);
                if (s->p >= s->end || *s->p != ':') return -1;
                s->p++;
            }
            if (scan_value(s, depth + 1)) return -1;
            scan_ws(s);
            if (s->p >= s->end) return -1;
            if (*s->p == ',') { s->p++; continue; }
            if (*s->p == close) { s->p++; return 0; }
            return -1;
        }
    }
    if (c == '"') return scan_string(s);
    if (c == 't') return scan_literal(s, "true");
    if (c == 'f') return scan_literal(s, "false");
    if (c == 'n') return scan_literal(s, "null");
    if (c == '-' || (c >= '0' && c <= '9')) return scan_number(s);
    return -1;
}

typedef struct {
    const char *key;  /* raw key text (between the quotes) */
    size_t key_len;
    const char *val;  /* raw value text */
    size_t val_len;
} member;

/* Validate body as JSON.  When it is an object, fills up to max members (n gets the count
 * found, possibly more than max).  Returns 0 ok (*is_object set), or -1 with *err_off. */
static int scan_body(const char *body, size_t len, member *m, size_t max, size_t *n,
                     int *is_object, size_t *err_off)
{
    scanner s = {body, body + len, body};
    *n = 0;
    *is_object = 0;
    scan_ws(&s);
    if (s.p < s.end && *s.p == '{') {
        *is_object = 1;
        s.p++;
        scan_ws(&s);
        if (s.p < s.end && *s.p == '}') {
            s.p++;
        } else {
            for (;;) {
                scan_ws(&s);
                const char *k = s.p;
                if (scan_string(&s)) goto bad;
                const char *ke = s.p;
                scan_ws(&s);
                if (s.p >= s.end || *s.p != ':') goto bad;
                s.p++;
                scan_ws(&s);
                const char *v = s.p;
                if (scan_value(&s, 1)) goto bad;
                if (*n < max) {
                    m[*n].key = k + 1;
                    m[*n].key_len = (size_t)(ke - k - 2);
                    m[*n].val = v;
                    m[*n].val_len = (size_t)(s.p - v);
                }
                (*n)++;
                scan_ws(&s);
                if (s.p < s.end && *s.p == ',') { s.p++; continue; }
                if (s.p < s.end && *s.p == '}') { s.p++; break; }
                goto bad;
            }
        }
    } else if (scan_value(&s, 0)) {
        goto bad;
    }
    scan_ws(&s);
    if (s.p != s.end) goto bad;
    return 0;
bad:
    *err_off = (size_t)(s.p - body);
    return -1;
}

static int key_is(const member *m, const char *name)
{
    return strlen(name) == m->key_len && memcmp(m->key, name, m->key_len) == 0;
}

/* The spec's top-level "name" string (the spec is already validated: "name" is a string if
 * present), unescaped for the common escapes; other escapes are kept as written. */
static void spec_name(const char *spec, size_t len, char *out, size_t cap)
{
    member m[16];
    size_t n = 0, off = 0;
    int obj = 0;
    out[0] = '\0';
    if (scan_body(spec, len, m, 16, &n, &obj, &off) != 0 || !obj) return;
    for (size_t i = 0; i < n && i < 16; i++) {
        if (!key_is(&m[i], "name") || m[i].val_len < 2 || m[i].val[0] != '"') continue;
        size_t k = 0;
        for (size_t j = 1; j + 1 < m[i].val_len && k + 1 < cap; j++) {
            char c = m[i].val[j];
            if (c == '\\' && j + 2 < m[i].val_len) {
                char e = m[i].val[++j];
                c = e == 'n' ? ' ' : e == 't' ? ' ' : e; /* \" \\ \/ and friends */
            }
            out[k++] = c;
        }
        out[k] = '\0';
        return;
    }
}

/* Line and column of byte offset off in text (for bad JSON). */
static void line_col(const char *text, size_t len, size_t off, int *line, int *col)
{
    *line = 1;
    *col = 1;
    for (size_t i = 0; i < off && i < len; i++) {
        if (text[i] == '\n') { (*line)++; *col = 1; }
        else (*col)++;
    }
}

static void submit_failed(srv_reply *r, srv_submit_result sr)
{
    switch (sr) {
    case SRV_SUBMIT_FULL: {
        char detail[160];
        snprintf(detail, sizeof detail, "the job queue is full (%zu queued); retry later",
                 srv_g.cfg->queue_max);
        srv_reply_problem(r, 503, "queue-full", "Queue full", detail, NULL);
        srv_reply_header(r, "Retry-After", "2");
        break;
    }
    case SRV_SUBMIT_STORE: {
        char detail[600];
        snprintf(detail, sizeof detail, "the job could not be stored, so it was not accepted: %s",
                 srv_store_error());
        srv_reply_problem(r, 503, "store-unavailable", "Job store unavailable", detail, NULL);
        srv_reply_header(r, "Retry-After", "30");
        break;
    }
    case SRV_SUBMIT_CLOSED:
        srv_reply_problem(r, 503, "shutting-down", "Service shutting down",
                          "the daemon is shutting down; retry after it restarts", NULL);
        srv_reply_header(r, "Retry-After", "5");
        break;
    default:
        srv_reply_problem(r, 500, "no-memory", "Out of memory", "the job was not accepted",
                          NULL);
        break;
    }
}

srv_handled srv_route_execute(srv_request *rq)
{
    if (strcmp(srv_req_param(rq, 0), SRV_PROCESS_ID) != 0) return srv_route_process(rq);
    size_t len;
    const char *body = srv_req_body(rq, &len);
    member m[16];
    size_t nm = 0, err_off = 0;
    int is_object = 0;
    if (len == 0 || scan_body(body, len, m, 16, &nm, &is_object, &err_off) != 0) {
        int line, col;
        line_col(body, len, err_off, &line, &col);
        char detail[200];
        if (len == 0)
            snprintf(detail, sizeof detail, "the request body is empty; send {\"inputs\": <job spec>}");
        else
            snprintf(detail, sizeof detail, "the body is not valid JSON (near line %d, column %d)",
                     line, col);
        return problem(rq, 400, "bad-json", "Bad JSON", detail);
    }
    api_issues is;
    api_issues_init(&is);
    const member *inputs = NULL;
    if (!is_object) {
        api_issues_add(&is, "", "the body must be a JSON object {\"inputs\": <job spec>}");
    } else {
        if (nm > 16) api_issues_add(&is, "", "too many members (%zu) in the execute request", nm);
        for (size_t i = 0; i < nm && i < 16; i++) {
            if (key_is(&m[i], "inputs")) {
                if (inputs) api_issues_add(&is, "inputs", "given twice");
                inputs = &m[i];
            } else if (!key_is(&m[i], "outputs") && !key_is(&m[i], "response") &&
                       !key_is(&m[i], "subscriber")) {
                char path[64];
                snprintf(path, sizeof path, "%.*s", (int)(m[i].key_len > 60 ? 60 : m[i].key_len),
                         m[i].key);
                api_issues_add(&is, path, "unknown member '%s' of the execute request "
                               "(allowed: inputs, outputs, response, subscriber)", path);
            }
        }
        if (!inputs) {
            api_issues_add(&is, "inputs", "required: the job spec");
        } else if (inputs->val[0] != '{') {
            api_issues_add(&is, "inputs", "must be an object (the job spec)");
            inputs = NULL;
        }
    }
    if (is.n) {
        srv_reply_issues(srv_req_reply(rq), 400, "bad-request", "Bad execute request", &is);
        api_issues_free(&is);
        return SRV_DONE;
    }
    char *spec_text = malloc(inputs->val_len + 1);
    if (!spec_text) {
        api_issues_free(&is);
        return problem(rq, 500, "no-memory", "Out of memory", "the request could not be read");
    }
    memcpy(spec_text, inputs->val, inputs->val_len);
    spec_text[inputs->val_len] = '\0';
    /* validate only: the worker parses the stored text again when the job runs */
    int rc = api_job_parse(spec_text, inputs->val_len, NULL, &is);
    if (rc != FA_OK) {
        if (is.n)
            srv_reply_issues(srv_req_reply(rq), 400, "invalid-spec", "Invalid job spec", &is);
        else
            srv_reply_problem(srv_req_reply(rq), rc == FA_ENOMEM ? 500 : 400,
                              rc == FA_ENOMEM ? "no-memory" : "invalid-spec", "Invalid job spec",
                              fa_strerror(rc), NULL);
        api_issues_free(&is);
        free(spec_text);
        return SRV_DONE;
    }
    api_issues_free(&is);
    char name[128];
    spec_name(spec_text, inputs->val_len, name, sizeof name);

    srv_job_info info;
    if (prefer_async(srv_req_header(rq, "Prefer"))) {
        srv_submit_result sr = srv_queue_submit(srv_g.queue, spec_text, name, NULL, &info);
        free(spec_text);
        if (sr != SRV_SUBMIT_OK) {
            submit_failed(srv_req_reply(rq), sr);
            return SRV_DONE;
        }
        char loc[96];
        snprintf(loc, sizeof loc, "/jobs/%s", info.id);
        srv_handled hd = reply_json(rq, 201, status_info(&info));
        srv_reply_header(srv_req_reply(rq), "Location", loc);
        srv_reply_header(srv_req_reply(rq), "Preference-Applied", "respond-async");
        return hd;
    }
    /* Synchronous: same queue; the connection waits suspended until the job ends. */
    srv_req_suspend(rq);
    srv_submit_result sr = srv_queue_submit(srv_g.queue, spec_text, name, rq, &info);
    free(spec_text);
    if (sr != SRV_SUBMIT_OK) {
        submit_failed(srv_req_reply(rq), sr);
        srv_req_resume(rq);
    }
    return SRV_SUSPENDED;
}

/* ------------------------------------------------------------------------------------------ */
/* Jobs                                                                                         */
/* ------------------------------------------------------------------------------------------ */
srv_handled srv_route_jobs(srv_request *rq)
{
    api_issues is;
    api_issues_init(&is);
    size_t limit = LIST_LIMIT_DEFAULT;
    const char *ls = srv_req_arg(rq, "limit");
    if (ls) {
        char *end = NULL;
        errno = 0;
        long v = strtol(ls, &end, 10);
        if (end == ls || *end || errno || v < 1 || v > LIST_LIMIT_MAX)
            api_issues_add(&is, "limit", "'%.40s' is not an integer in 1..%d", ls,
                           LIST_LIMIT_MAX);
        else
            limit = (size_t)v;
    }
    unsigned mask = (1u << SRV_NSTATUS) - 1;
    const char *ss = srv_req_arg(rq, "status");
    if (ss && *ss) {
        mask = 0;
        const char *p = ss;
        while (*p) {
            const char *e = strchr(p, ',');
            size_t n = e ? (size_t)(e - p) : strlen(p);
            int s = srv_status_parse(p, n);
            if (s < 0)
                api_issues_add(&is, "status", "unknown status '%.*s' (accepted, running, "
                               "successful, failed, dismissed)", (int)(n > 40 ? 40 : n), p);
            else
                mask |= 1u << s;
            p += n;
            if (*p == ',') p++;
        }
    }
    if (is.n) {
        srv_reply_issues(srv_req_reply(rq), 400, "bad-parameters", "Bad query parameters", &is);
        api_issues_free(&is);
        return SRV_DONE;
    }
    api_issues_free(&is);
    srv_job_info *arr = NULL;
    size_t n = srv_queue_list(srv_g.queue, mask, limit, &arr);
    cJSON *o = cJSON_CreateObject();
    cJSON *jobs = cJSON_AddArrayToObject(o, "jobs");
    for (size_t i = 0; i < n; i++) cJSON_AddItemToArray(jobs, status_info(&arr[i]));
    free(arr);
    cJSON *links = cJSON_AddArrayToObject(o, "links");
    add_link(links, "/jobs", "self", JSON_TYPE, "job list");
    return reply_json(rq, 200, o);
}

srv_handled srv_route_job(srv_request *rq)
{
    srv_job_info info;
    if (lookup_job(rq, &info) != 0) return SRV_DONE;
    return reply_json(rq, 200, status_info(&info));
}

srv_handled srv_route_dismiss(srv_request *rq)
{
    srv_job_info info;
    if (lookup_job(rq, &info) != 0) return SRV_DONE;
    int rc = srv_queue_dismiss(srv_g.queue, info.id, &info);
    if (rc == -1) return problem(rq, 404, "no-such-job", "No such job", "no such job");
    if (rc == -2) {
        char detail[600];
        snprintf(detail, sizeof detail, "the job was dismissed but the store could not record "
                 "it (%s); it may run again after a restart", srv_store_error());
        return problem(rq, 503, "store-unavailable", "Job store unavailable", detail);
    }
    return reply_json(rq, 200, status_info(&info));
}

/* Parse stride: integer >= 1. */
static int parse_stride(const char *s, size_t *out, api_issues *is)
{
    *out = 1;
    if (!s) return 0;
    char *end = NULL;
    errno = 0;
    long long v = strtoll(s, &end, 10);
    if (end == s || *end || errno || v < 1 || v > 1000000000LL) {
        api_issues_add(is, "stride", "'%.40s' is not an integer >= 1", s);
        return -1;
    }
    *out = (size_t)v;
    return 0;
}

static srv_handled hand_to_worker(srv_request *rq, srv_task *t)
{
    t->rq = rq;
    srv_req_suspend(rq);
    srv_submit_result sr = srv_queue_task(srv_g.queue, t);
    if (sr != SRV_SUBMIT_OK) {
        srv_task_free(t);
        srv_reply *r = srv_req_reply(rq);
        if (sr == SRV_SUBMIT_CLOSED) {
            submit_failed(r, sr);
        } else {
            srv_reply_problem(r, 503, "busy", "Too many pending tasks",
                              "too many figure or conversion requests are waiting; retry later",
                              NULL);
            srv_reply_header(r, "Retry-After", "2");
        }
        srv_req_resume(rq);
    }
    return SRV_SUSPENDED;
}

srv_handled srv_route_results(srv_request *rq)
{
    srv_job_info info;
    if (lookup_job(rq, &info) != 0) return SRV_DONE;
    api_issues is;
    api_issues_init(&is);
    const char *format = srv_req_arg(rq, "format");
    const char *f = srv_req_arg(rq, "f");
    if (!format) format = f;
    int csv = 0;
    if (format && strcmp(format, "csv") == 0) csv = 1;
    else if (format && strcmp(format, "json") != 0)
        api_issues_add(&is, "format", "'%.40s' is not a format (json, csv)", format);
    const char *vars = srv_req_arg(rq, "variables");
    const char *stride_s = srv_req_arg(rq, "stride");
    size_t stride = 1;
    parse_stride(stride_s, &stride, &is);
    if (is.n) {
        srv_reply_issues(srv_req_reply(rq), 400, "bad-parameters", "Bad query parameters", &is);
        api_issues_free(&is);
        return SRV_DONE;
    }
    api_issues_free(&is);
    if (require_result(rq, &info) != 0) return SRV_DONE;

    if (!csv && !(vars && *vars) && stride == 1) {
        /* The stored document, exactly as written by api_result_json. */
        char *text = NULL;
        size_t len = 0;
        int got = srv_store_result(srv_g.store, info.id, &text, &len);
        if (got == -2)
            return problem(rq, 410, "job-dismissed", "Job dismissed",
                           "the job's results were deleted");
        if (got != 0) {
            char detail[600];
            snprintf(detail, sizeof detail, "%s", srv_store_error());
            return problem(rq, 503, "store-unavailable", "Job store unavailable", detail);
        }
        srv_reply_set(srv_req_reply(rq), 200, JSON_TYPE, text, len);
        return SRV_DONE;
    }
    srv_task *t = calloc(1, sizeof *t);
    if (!t) return problem(rq, 500, "no-memory", "Out of memory", "no memory for the task");
    t->kind = csv ? SRV_TASK_CSV : SRV_TASK_SELECT;
    memcpy(t->job_id, info.id, sizeof t->job_id);
    t->variables = vars && *vars ? strdup(vars) : NULL;
    t->stride = stride;
    return hand_to_worker(rq, t);
}

/* Figure parameters: every bad one is listed. */
static void parse_int_param(srv_request *rq, const char *name, int lo, int hi, int *out,
                            api_issues *is)
{
    const char *s = srv_req_arg(rq, name);
    if (!s) return;
    char *end = NULL;
    errno = 0;
    long v = strtol(s, &end, 10);
    if (end == s || *end || errno || v < lo || v > hi)
        api_issues_add(is, name, "'%.40s' is not an integer in %d..%d", s, lo, hi);
    else
        *out = (int)v;
}

static void parse_num_param(srv_request *rq, const char *name, double *out, api_issues *is)
{
    const char *s = srv_req_arg(rq, name);
    if (!s) return;
    char *end = NULL;
    errno = 0;
    double v = strtod(s, &end);
    if (end == s || *end || errno || !isfinite(v))
        api_issues_add(is, name, "'%.40s' is not a finite number", s);
    else
        *out = v;
}

srv_handled srv_route_figure(srv_request *rq)
{
    srv_job_info info;
    if (lookup_job(rq, &info) != 0) return SRV_DONE;
    const char *file = srv_req_param(rq, 1);
    size_t fl = strlen(file);
    char name[32] = "";
    int known = 0;
    if (fl > 4 && fl - 4 < sizeof name && strcmp(file + fl - 4, ".png") == 0) {
        memcpy(name, file, fl - 4);
        name[fl - 4] = '\0';
        for (const char *const *n = render_figure_names; *n; n++)
            if (strcmp(*n, name) == 0) known = 1;
    }
    if (!known) {
        char detail[600] = "";
        size_t off = (size_t)snprintf(detail, sizeof detail, "no figure '%.64s'; figures are",
                                      file);
        for (const char *const *n = render_figure_names; *n && off < sizeof detail; n++)
            off += (size_t)snprintf(detail + off, sizeof detail - off, " %s.png", *n);
        return problem(rq, 404, "no-such-figure", "No such figure", detail);
    }
    render_params p;
    render_params_init(&p);
    api_issues is;
    api_issues_init(&is);
    parse_int_param(rq, "width", 16, 8192, &p.width, &is);
    parse_int_param(rq, "height", 16, 8192, &p.height, &is);
    parse_num_param(rq, "time", &p.time, &is);
    parse_num_param(rq, "t0", &p.t0, &is);
    parse_num_param(rq, "t1", &p.t1, &is);
    parse_num_param(rq, "exaggeration", &p.exaggeration, &is);
    const char *norm = srv_req_arg(rq, "normalize");
    if (norm) {
        if (strcmp(norm, "1") == 0 || strcmp(norm, "true") == 0) p.normalize = 1;
        else if (strcmp(norm, "0") == 0 || strcmp(norm, "false") == 0) p.normalize = 0;
        else api_issues_add(&is, "normalize", "'%.40s' is not a boolean (true, false)", norm);
    }
    if (is.n) {
        srv_reply_issues(srv_req_reply(rq), 400, "bad-figure-parameters",
                         "Bad figure parameters", &is);
        api_issues_free(&is);
        return SRV_DONE;
    }
    api_issues_free(&is);
    if (require_result(rq, &info) != 0) return SRV_DONE;

    char key[128];
    snprintf(key, sizeof key, "%s/%s/%d/%d/%.9g/%.9g/%.9g/%d/%.9g", info.id, name, p.width,
             p.height, p.time, p.t0, p.t1, p.normalize, p.exaggeration);
    char *png = NULL;
    size_t len = 0;
    if (srv_figcache_get(key, &png, &len) == 0) {
        srv_reply_set(srv_req_reply(rq), 200, "image/png", png, len);
        srv_reply_header(srv_req_reply(rq), "Cache-Control", "private, max-age=3600");
        return SRV_DONE;
    }
    srv_task *t = calloc(1, sizeof *t);
    if (!t) return problem(rq, 500, "no-memory", "Out of memory", "no memory for the task");
    t->kind = SRV_TASK_RENDER;
    memcpy(t->job_id, info.id, sizeof t->job_id);
    snprintf(t->figure, sizeof t->figure, "%s", name);
    t->params = p;
    snprintf(t->cache_key, sizeof t->cache_key, "%s", key);
    return hand_to_worker(rq, t);
}

/* ------------------------------------------------------------------------------------------ */
/* Operations                                                                                   */
/* ------------------------------------------------------------------------------------------ */
srv_handled srv_route_health(srv_request *rq)
{
    srv_queue_stats st;
    srv_queue_stats_get(srv_g.queue, &st);
    cJSON *o = cJSON_CreateObject();
    cJSON_AddStringToObject(o, "status", "ok");
    cJSON_AddStringToObject(o, "version", FA_VERSION);
    cJSON_AddNumberToObject(o, "workers", (double)st.workers);
    cJSON_AddNumberToObject(o, "busy", (double)st.busy);
    cJSON_AddNumberToObject(o, "queue_depth", (double)st.queued);
    cJSON_AddNumberToObject(o, "queue_max", (double)st.queue_max);
    cJSON_AddNumberToObject(o, "tasks_pending", (double)st.tasks);
    cJSON *jobs = cJSON_AddObjectToObject(o, "jobs");
    for (int s = 0; s < SRV_NSTATUS; s++)
        cJSON_AddNumberToObject(jobs, srv_status_name((srv_status)s), (double)st.by_status[s]);
    cJSON_AddStringToObject(o, "store", srv_store_failing(srv_g.store) ? "failing" : "ok");
    cJSON_AddNumberToObject(o, "uptime_seconds", floor((srv_now() - srv_g.started) * 1e3) / 1e3);
    return reply_json(rq, 200, o);
}

srv_handled srv_route_metrics(srv_request *rq)
{
    size_t len = 0;
    char *text = srv_metrics_text(&len);
    if (!text) return problem(rq, 500, "no-memory", "Out of memory", "metrics");
    srv_reply_set(srv_req_reply(rq), 200, "text/plain; version=0.0.4; charset=utf-8", text, len);
    return SRV_DONE;
}
