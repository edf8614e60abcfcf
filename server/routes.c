/* Handlers of the job, result, figure and operations endpoints of shared/API.md (OGC API -
 * Processes 1.0 core job model); the execute endpoint is in submit.c.  Handlers run on MHD
 * threads: they read the job index or the store and set the request's outcome, or hand the
 * request to a task thread (CSV and selections, figures) and suspend it.  No status code is
 * written here: every answer is an outcome (present.c). */
#include "server.h"
#include "../campaign/campaign.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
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

/* Serialize o (deleted) as the request's payload. */
static srv_handled reply_json(srv_request *rq, srv_code code, cJSON *o)
{
    char *text = o ? cJSON_PrintUnformatted(o) : NULL;
    cJSON_Delete(o);
    srv_outcome_payload(srv_req_outcome(rq), code, JSON_TYPE, text, text ? strlen(text) : 0);
    return SRV_DONE;
}

static srv_handled fail_issues(srv_request *rq, srv_code code, api_issues *is)
{
    srv_outcome_issues(srv_req_outcome(rq), code, is);
    api_issues_free(is);
    return SRV_DONE;
}

static cJSON *status_info(const srv_job_info *in)
{
    cJSON *o = cJSON_CreateObject();
    char buf[64], href[96];
    cJSON_AddStringToObject(o, "jobID", in->id);
    cJSON_AddStringToObject(o, "processID", in->campaign ? SRV_PROCESS_CAMPAIGN : SRV_PROCESS_ID);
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
    if (in->campaign) {
        cJSON *m = cJSON_AddObjectToObject(o, "members");
        cJSON_AddNumberToObject(m, "done", (double)in->members_done);
        cJSON_AddNumberToObject(m, "total", (double)in->members_total);
    }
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

char *srv_job_info_json(const srv_job_info *in)
{
    cJSON *o = status_info(in);
    char *text = o ? cJSON_PrintUnformatted(o) : NULL;
    cJSON_Delete(o);
    return text;
}

/* The job named by the first path parameter, or a NO_SUCH_JOB outcome. */
static int lookup_job(srv_request *rq, srv_job_info *info)
{
    const char *id = srv_req_param(rq, 0);
    if (!srv_uuid_valid(id) || srv_sched_info(srv_req_ctx(rq)->sched, id, info) != 0) {
        srv_req_fail(rq, SRV_OUT_NO_SUCH_JOB, "no job with ID '%.64s'", id);
        return -1;
    }
    return 0;
}

/* For results and figures: the job must be successful, or a failed flight with its partial
 * history stored (its document says "failed" and why). */
static int require_result(srv_request *rq, const srv_job_info *info)
{
    switch (info->status) {
    case SRV_SUCCESSFUL:
        return 0;
    case SRV_ACCEPTED:
    case SRV_RUNNING:
        srv_req_fail(rq, SRV_OUT_RESULT_NOT_READY,
             "job %s is %s (progress %.0f %%); try again when it is successful", info->id,
             srv_status_name(info->status), floor(info->progress));
        return -1;
    case SRV_DISMISSED:
        srv_req_fail(rq, SRV_OUT_JOB_DISMISSED, "job %s was dismissed", info->id);
        return -1;
    default:
        if (info->has_result) return 0;
        srv_req_fail(rq, info->campaign ? SRV_OUT_CAMPAIGN_FAILED : SRV_OUT_FLIGHT_FAILED,
                     "job %s failed: %s", info->id, info->message);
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
    char *copy = malloc(a->len ? a->len : 1);
    if (copy) memcpy(copy, a->data, a->len);
    srv_outcome_payload(srv_req_outcome(rq), SRV_OUT_OK, a->content_type, copy, a->len);
    srv_req_outcome(rq)->cache_control = "no-cache";
    return SRV_DONE;
}

/* Which representation of GET / the client asked for: f=json or f=html, else the one its
 * Accept prefers -- the UI page only when text/html is strictly preferred to
 * application/json (a browser); JSON to everything else (no Accept, any type, JSON: the OGC
 * clients).  -1 with the outcome set for a bad f. */
static int root_wants_html(srv_request *rq)
{
    const char *f = srv_req_arg(rq, "f");
    if (f) {
        if (strcmp(f, "json") == 0) return 0;
        if (strcmp(f, "html") == 0) return 1;
        api_issues is;
        api_issues_init(&is);
        api_issues_add(&is, "f", "'%.40s' is not a format (json, html)", f);
        fail_issues(rq, SRV_OUT_BAD_PARAMETERS, &is);
        return -1;
    }
    const char *acc = srv_req_header(rq, "Accept");
    return srv_accept_quality(acc, "text/html") > srv_accept_quality(acc, JSON_TYPE);
}

srv_handled srv_route_root(srv_request *rq)
{
    srv_req_header_out(rq, "Vary", "Accept");
    int html = root_wants_html(rq);
    if (html < 0) return SRV_DONE;
    const srv_asset *a = html ? find_asset("/") : NULL;
    if (a) return send_asset(rq, a);
    cJSON *o = cJSON_CreateObject();
    cJSON_AddStringToObject(o, "title", "flexascent");
    cJSON_AddStringToObject(o, "description",
                            "Launch-vehicle pitch-plane response and bending loads in detailed "
                            "wind profiles, as an OGC API - Processes service.");
    cJSON_AddStringToObject(o, "version", FA_VERSION);
    /* absolute links (OWSLib follows service-desc as given): http:// and the Host the guard
     * let through (this daemon's name); relative without a Host */
    const char *host = srv_req_header(rq, "Host");
    char base[SRV_NAME_LEN + 8] = "";
    if (host && *host) snprintf(base, sizeof base, "http://%s", host);
    static const struct {
        const char *path, *rel, *type, *title;
    } landing[] = {
        {"/?f=json", "self", JSON_TYPE, "this document"},
        {"/?f=html", "alternate", "text/html", "the browser UI"},
        {"/api", "service-desc", SRV_OPENAPI_TYPE_31, "the API definition (OpenAPI 3.1)"},
        {"/api?version=3.0", "service-desc", SRV_OPENAPI_TYPE_30,
         "the API definition (OpenAPI 3.0)"},
        {"/conformance", REL_OGC "conformance", JSON_TYPE, "conformance classes"},
        {"/processes", REL_OGC "processes", JSON_TYPE, "the processes"},
        {"/jobs", REL_OGC "job-list", JSON_TYPE, "the jobs"},
        {"/health", "status", JSON_TYPE, "health"},
        {"/metrics", "monitor", "text/plain", "Prometheus metrics"},
    };
    cJSON *links = cJSON_AddArrayToObject(o, "links");
    for (size_t i = 0; i < sizeof landing / sizeof landing[0]; i++) {
        char href[sizeof base + 32];
        snprintf(href, sizeof href, "%s%s", base, landing[i].path);
        add_link(links, href, landing[i].rel, landing[i].type, landing[i].title);
    }
    return reply_json(rq, SRV_OUT_OK, o);
}

/* Copy of text with each occurrence of from replaced by to (malloc'd), NULL on no memory. */
static char *replace_all(const char *text, size_t len, const char *from, const char *to,
                         size_t *out_len)
{
    size_t fl = strlen(from), tl = strlen(to), n = 0;
    for (const char *p = text; (p = strstr(p, from)) != NULL; p += fl) n++;
    size_t cap = len - n * fl + n * tl;
    char *out = malloc(cap + 1), *w = out;
    if (!out) return NULL;
    const char *p = text, *q;
    while ((q = strstr(p, from)) != NULL) {
        memcpy(w, p, (size_t)(q - p));
        w += q - p;
        memcpy(w, to, tl);
        w += tl;
        p = q + fl;
    }
    memcpy(w, p, (size_t)(text + len - p));
    out[cap] = '\0';
    *out_len = cap;
    return out;
}

srv_handled srv_route_api(srv_request *rq)
{
    api_issues is;
    api_issues_init(&is);
    const char *v = srv_req_arg(rq, "version");
    int v30 = v && strcmp(v, "3.0") == 0;
    if (v && !v30 && strcmp(v, "3.1") != 0)
        api_issues_add(&is, "version", "'%.40s' is not an OpenAPI version served here (3.1, 3.0)",
                       v);
    const char *f = srv_req_arg(rq, "f");
    if (f && strcmp(f, "json") != 0)
        api_issues_add(&is, "f", "'%.40s' is not a format (json)", f);
    if (is.n) return fail_issues(rq, SRV_OUT_BAD_PARAMETERS, &is);
    api_issues_free(&is);
    const char *acc = srv_req_header(rq, "Accept");
    /* without ?version, an Accept that prefers the 3.0 media type gets 3.0 */
    if (!v && srv_accept_quality(acc, SRV_OPENAPI_TYPE_30) >
                  srv_accept_quality(acc, SRV_OPENAPI_TYPE_31))
        v30 = 1;
    const char *otype = v30 ? SRV_OPENAPI_TYPE_30 : SRV_OPENAPI_TYPE_31;
    const char *type = f || srv_accept_quality(acc, JSON_TYPE) > srv_accept_quality(acc, otype)
                           ? JSON_TYPE : otype;
    const srv_asset *doc = &srv_openapi_doc[0];
    size_t len = 0;
    char *text = replace_all((const char *)doc->data, doc->len, SRV_OPENAPI_VERSION_MARK,
                             FA_VERSION, &len);
    if (text && v30) {
        /* the same document as OpenAPI 3.0.3: its schemas use only the keywords that both
         * versions read alike (tests/openapi checks it) */
        char *t30 = replace_all(text, len, SRV_OPENAPI_MEMBER, SRV_OPENAPI_MEMBER_30, &len);
        free(text);
        text = t30;
    }
    srv_req_header_out(rq, "Vary", "Accept");
    srv_outcome_payload(srv_req_outcome(rq), SRV_OUT_OK, type, text, len);
    srv_req_outcome(rq)->cache_control = "no-cache";
    return SRV_DONE;
}

srv_handled srv_route_ui(srv_request *rq)
{
    const srv_asset *a = find_asset(srv_req_path(rq));
    if (!a) return srv_req_fail(rq, SRV_OUT_NOT_FOUND, "no such UI file");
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
    return reply_json(rq, SRV_OUT_OK, o);
}

/* ------------------------------------------------------------------------------------------ */
/* Processes                                                                                    */
/* ------------------------------------------------------------------------------------------ */
/* The two processes: id, title, description, the inputs' document. */
static const struct {
    const char *id, *title, *description, *result_title;
} processes[] = {
    {SRV_PROCESS_ID, "Flexible launch-vehicle ascent",
     "Flies a job spec (vehicle, control, trajectory, wind, integration, outputs) and returns "
     "the result document: summary, histories, modes as flown and warnings.",
     "Result document (docs/results.md)"},
    {SRV_PROCESS_CAMPAIGN, "Loads campaign: one vehicle through many winds",
     "Flies a base job spec through many winds (soundings, IGRA station files, turbulence "
     "realisations, design-wind sweeps, profile pairs) at one or more azimuths, and returns "
     "the member table, launch availability, per-station design loads and the design "
     "envelope (docs/campaign.md).",
     "Campaign result document (docs/campaign.md)"},
};
#define N_PROCESSES (sizeof processes / sizeof processes[0])

/* The index of process `id` in processes[], or -1. */
static int process_index(const char *id)
{
    for (size_t i = 0; i < N_PROCESSES; i++)
        if (strcmp(processes[i].id, id) == 0) return (int)i;
    return -1;
}

static cJSON *process_summary(size_t k)
{
    cJSON *o = cJSON_CreateObject();
    char href[96];
    cJSON_AddStringToObject(o, "id", processes[k].id);
    cJSON_AddStringToObject(o, "title", processes[k].title);
    cJSON_AddStringToObject(o, "description", processes[k].description);
    cJSON_AddStringToObject(o, "version", FA_VERSION);
    cJSON *jc = cJSON_AddArrayToObject(o, "jobControlOptions");
    cJSON_AddItemToArray(jc, cJSON_CreateString("sync-execute"));
    cJSON_AddItemToArray(jc, cJSON_CreateString("async-execute"));
    cJSON_AddItemToArray(jc, cJSON_CreateString("dismiss"));
    cJSON *ot = cJSON_AddArrayToObject(o, "outputTransmission");
    cJSON_AddItemToArray(ot, cJSON_CreateString("value"));
    cJSON *links = cJSON_AddArrayToObject(o, "links");
    snprintf(href, sizeof href, "/processes/%s", processes[k].id);
    add_link(links, href, "self", JSON_TYPE, "process description");
    snprintf(href, sizeof href, "/processes/%s/execution", processes[k].id);
    add_link(links, href, REL_OGC "execute", JSON_TYPE, "execute the process");
    return o;
}

srv_handled srv_route_processes(srv_request *rq)
{
    cJSON *o = cJSON_CreateObject();
    cJSON *ps = cJSON_AddArrayToObject(o, "processes");
    for (size_t k = 0; k < N_PROCESSES; k++) cJSON_AddItemToArray(ps, process_summary(k));
    cJSON *links = cJSON_AddArrayToObject(o, "links");
    add_link(links, "/processes", "self", JSON_TYPE, "process list");
    return reply_json(rq, SRV_OUT_OK, o);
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
    {"allowables", "Allowables, criteria and the assessment window (the verdict)", "object", 0},
    {NULL, NULL, NULL, 0},
};

/* The campaign spec's top-level members (docs/campaign.md); a type "A|B" accepts either
 * (a schema anyOf). */
static const struct {
    const char *name, *title, *type;
    int required;
} campaign_members[] = {
    {"name", "Free label, echoed in the result", "string", 0},
    {"base", "The job spec of the vehicle (docs/spec.md); its wind is the base of synthetic "
             "members, its outputs.stations the campaign's stations", "object", 1},
    {"members", "One member source or an array of them: winds, soundings, igra, synthetic, "
                "design, pairs", "object|array", 1},
    {"azimuths", "Flight azimuths (deg) every item is flown at", "array", 0},
    {"seed", "Campaign seed (integer 0 ... 2^53 - 1)", "integer", 0},
    {"outputs", "worst (flights kept of the worst members), flights (member indices whose "
                "flight is kept), bootstrap (resamples)", "object", 0},
    {NULL, NULL, NULL, 0},
};

/* An input's "schema": {"type": T}, or {"anyOf": [{"type": A}, {"type": B}]} for "A|B". */
static void add_type_schema(cJSON *in, const char *type)
{
    cJSON *schema = cJSON_AddObjectToObject(in, "schema");
    const char *bar = strchr(type, '|');
    if (!bar) {
        cJSON_AddStringToObject(schema, "type", type);
        return;
    }
    cJSON *one = cJSON_AddArrayToObject(schema, "anyOf");
    cJSON *a = cJSON_CreateObject(), *b = cJSON_CreateObject();
    char first[16];
    snprintf(first, sizeof first, "%.*s", (int)(bar - type), type);
    cJSON_AddStringToObject(a, "type", first);
    cJSON_AddStringToObject(b, "type", bar + 1);
    cJSON_AddItemToArray(one, a);
    cJSON_AddItemToArray(one, b);
}

srv_handled srv_route_process(srv_request *rq)
{
    int k = process_index(srv_req_param(rq, 0));
    if (k < 0)
        return srv_req_fail(rq, SRV_OUT_NO_SUCH_PROCESS,
                            "no process '%.64s' (the processes are '%s' and '%s')",
                            srv_req_param(rq, 0), SRV_PROCESS_ID, SRV_PROCESS_CAMPAIGN);
    int campaign = strcmp(processes[k].id, SRV_PROCESS_CAMPAIGN) == 0;
    cJSON *o = process_summary((size_t)k);
    cJSON *inputs = cJSON_AddObjectToObject(o, "inputs");
    for (size_t i = 0;; i++) {
        const char *name = campaign ? campaign_members[i].name : spec_members[i].name;
        if (!name) break;
        cJSON *in = cJSON_AddObjectToObject(inputs, name);
        cJSON_AddStringToObject(in, "title",
                                campaign ? campaign_members[i].title : spec_members[i].title);
        cJSON_AddStringToObject(in, "description",
                                campaign ? "See docs/campaign.md." : "See docs/spec.md.");
        cJSON_AddNumberToObject(in, "minOccurs", campaign ? campaign_members[i].required
                                                          : spec_members[i].required);
        cJSON_AddNumberToObject(in, "maxOccurs", 1);
        add_type_schema(in, campaign ? campaign_members[i].type : spec_members[i].type);
    }
    cJSON *outputs = cJSON_AddObjectToObject(o, "outputs");
    cJSON *res = cJSON_AddObjectToObject(outputs, "result");
    cJSON_AddStringToObject(res, "title", processes[k].result_title);
    cJSON *schema = cJSON_AddObjectToObject(res, "schema");
    cJSON_AddStringToObject(schema, "type", "object");
    cJSON_AddStringToObject(schema, "contentMediaType", JSON_TYPE);
    if (campaign) {
        cJSON *table = cJSON_AddObjectToObject(outputs, "members");
        cJSON_AddStringToObject(table, "title", "Member table (results?format=csv)");
        cJSON *ts = cJSON_AddObjectToObject(table, "schema");
        cJSON_AddStringToObject(ts, "type", "string");
        cJSON_AddStringToObject(ts, "contentMediaType", "text/csv");
    }
    /* the example spec is spliced in as text: the daemon never parses JSON (see http.c) */
    char *text = cJSON_PrintUnformatted(o);
    cJSON_Delete(o);
    char *example = campaign ? camp_example_json() : api_example_spec(NULL);
    if (text && example) {
        char *wrap = srv_json_splice(strdup("{}"), "inputs", example);
        text = srv_json_splice(text, "example", wrap);
        free(wrap);
    }
    free(example);
    srv_outcome_payload(srv_req_outcome(rq), SRV_OUT_OK, JSON_TYPE, text, text ? strlen(text) : 0);
    return SRV_DONE;
}

/* ------------------------------------------------------------------------------------------ */
/* Execution                                                                                    */
/* ------------------------------------------------------------------------------------------ */
/* Case-insensitive search (strcasestr is a GNU extension). */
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
    if (is.n) return fail_issues(rq, SRV_OUT_BAD_PARAMETERS, &is);
    api_issues_free(&is);
    srv_job_info *arr = NULL;
    size_t n = srv_sched_list(srv_req_ctx(rq)->sched, mask, limit, &arr);
    cJSON *o = cJSON_CreateObject();
    cJSON *jobs = cJSON_AddArrayToObject(o, "jobs");
    for (size_t i = 0; i < n; i++) cJSON_AddItemToArray(jobs, status_info(&arr[i]));
    free(arr);
    cJSON *links = cJSON_AddArrayToObject(o, "links");
    add_link(links, "/jobs", "self", JSON_TYPE, "job list");
    return reply_json(rq, SRV_OUT_OK, o);
}

srv_handled srv_route_job(srv_request *rq)
{
    srv_job_info info;
    if (lookup_job(rq, &info) != 0) return SRV_DONE;
    return reply_json(rq, SRV_OUT_OK, status_info(&info));
}

srv_handled srv_route_dismiss(srv_request *rq)
{
    srv_job_info info;
    if (lookup_job(rq, &info) != 0) return SRV_DONE;
    srv_code rc = srv_sched_dismiss(srv_req_ctx(rq)->sched, info.id, &info);
    if (rc == SRV_OUT_NO_SUCH_JOB) return srv_req_fail(rq, rc, "no job with ID '%s'", info.id);
    if (rc != SRV_OUT_OK)
        return srv_req_fail(rq, rc, "the job was dismissed but the store could not record it (%.400s); "
                    "it may run again after a restart", srv_store_error());
    return reply_json(rq, SRV_OUT_OK, status_info(&info));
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
    if (info.campaign && vars)
        api_issues_add(&is, "variables", "a campaign result has no histories to select (its "
                       "member table is ?format=csv)");
    if (info.campaign && stride_s && stride != 1)
        api_issues_add(&is, "stride", "a campaign result has no histories to decimate");
    if (is.n) return fail_issues(rq, SRV_OUT_BAD_PARAMETERS, &is);
    api_issues_free(&is);
    if (require_result(rq, &info) != 0) return SRV_DONE;

    if (!csv && !(vars && *vars) && stride == 1) {
        /* The stored document, exactly as written by api_result_json. */
        char *text = NULL;
        size_t len = 0;
        int got = srv_store_result(srv_req_ctx(rq)->store, info.id, &text, &len);
        if (got == -2) return srv_req_fail(rq, SRV_OUT_JOB_DISMISSED, "the job's results were deleted");
        if (got != 0) return srv_req_fail(rq, SRV_OUT_STORE_UNAVAILABLE, "%s", srv_store_error());
        srv_outcome_payload(srv_req_outcome(rq), SRV_OUT_OK, JSON_TYPE, text, len);
        return SRV_DONE;
    }
    srv_task *t = calloc(1, sizeof *t);
    if (!t) return srv_req_fail(rq, SRV_OUT_NO_MEMORY, "no memory for the task");
    t->kind = csv ? SRV_TASK_CSV : SRV_TASK_SELECT;
    t->campaign = info.campaign;
    memcpy(t->job_id, info.id, sizeof t->job_id);
    t->variables = vars && *vars ? strdup(vars) : NULL;
    t->stride = stride;
    return srv_req_to_task(rq, t);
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
    /* a campaign has its own figures */
    const char *const *names = info.campaign ? render_campaign_figure_names : render_figure_names;
    if (fl > 4 && fl - 4 < sizeof name && strcmp(file + fl - 4, ".png") == 0) {
        memcpy(name, file, fl - 4);
        name[fl - 4] = '\0';
        for (const char *const *n = names; *n; n++)
            if (strcmp(*n, name) == 0) known = 1;
    }
    if (!known) {
        char detail[600] = "";
        size_t off = (size_t)snprintf(detail, sizeof detail, "no figure '%.64s'; %s figures are",
                                      file, info.campaign ? "a campaign's" : "a flight's");
        for (const char *const *n = names; *n && off < sizeof detail; n++)
            off += (size_t)snprintf(detail + off, sizeof detail - off, " %s.png", *n);
        return srv_req_fail(rq, SRV_OUT_NO_SUCH_FIGURE, "%s", detail);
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
    if (is.n) return fail_issues(rq, SRV_OUT_BAD_FIGURE_PARAMETERS, &is);
    api_issues_free(&is);
    if (require_result(rq, &info) != 0) return SRV_DONE;

    char key[128];
    snprintf(key, sizeof key, "%s/%s/%d/%d/%.9g/%.9g/%.9g/%d/%.9g", info.id, name, p.width,
             p.height, p.time, p.t0, p.t1, p.normalize, p.exaggeration);
    char *png = NULL;
    size_t len = 0;
    if (srv_figcache_get(srv_req_ctx(rq)->figs, key, &png, &len) == 0) {
        srv_outcome_payload(srv_req_outcome(rq), SRV_OUT_OK, "image/png", png, len);
        srv_req_outcome(rq)->cache_control = "private, max-age=3600";
        return SRV_DONE;
    }
    srv_task *t = calloc(1, sizeof *t);
    if (!t) return srv_req_fail(rq, SRV_OUT_NO_MEMORY, "no memory for the task");
    t->kind = SRV_TASK_RENDER;
    t->campaign = info.campaign;
    memcpy(t->job_id, info.id, sizeof t->job_id);
    snprintf(t->figure, sizeof t->figure, "%s", name);
    t->params = p;
    snprintf(t->cache_key, sizeof t->cache_key, "%s", key);
    return srv_req_to_task(rq, t);
}

/* GET /jobs/ID/members/K/spec: the flight job spec of member K of a campaign, derived from
 * the campaign's stored spec (camp_member_spec_json: the base with that member's wind). */
srv_handled srv_route_member_spec(srv_request *rq)
{
    srv_job_info info;
    if (lookup_job(rq, &info) != 0) return SRV_DONE;
    if (!info.campaign)
        return srv_req_fail(rq, SRV_OUT_NOT_FOUND, "job %s is a flight, not a campaign: it has "
                            "no members", info.id);
    if (info.status == SRV_DISMISSED)
        return srv_req_fail(rq, SRV_OUT_JOB_DISMISSED, "job %s was dismissed", info.id);
    const char *ks = srv_req_param(rq, 1);
    char *end = NULL;
    errno = 0;
    unsigned long long k = strtoull(ks, &end, 10);
    if (!*ks || *end || errno || !isdigit((unsigned char)ks[0]) || k >= info.members_total)
        return srv_req_fail(rq, SRV_OUT_NOT_FOUND, "no member '%.40s' in job %s (members 0 to "
                            "%zu)", ks, info.id, info.members_total ? info.members_total - 1 : 0);
    char *text = NULL;
    size_t len = 0;
    int got = srv_store_spec(srv_req_ctx(rq)->store, info.id, &text, &len);
    if (got == -2) return srv_req_fail(rq, SRV_OUT_JOB_DISMISSED, "the job's spec was deleted");
    if (got != 0) return srv_req_fail(rq, SRV_OUT_STORE_UNAVAILABLE, "%s", srv_store_error());
    api_issues is;
    api_issues_init(&is);
    camp_campaign *c = NULL;
    int rc = camp_parse(text, len, &c, &is);
    free(text);
    api_issues_free(&is);
    if (rc != FA_OK)
        return srv_req_fail(rq, rc == FA_ENOMEM ? SRV_OUT_NO_MEMORY : SRV_OUT_INTERNAL,
                            "the stored campaign could not be read: %s", fa_strerror(rc));
    char *spec = camp_member_spec_json(c, (size_t)k);
    camp_free(&c);
    if (!spec) return srv_req_fail(rq, SRV_OUT_NO_MEMORY, "no memory for the member's spec");
    srv_outcome_payload(srv_req_outcome(rq), SRV_OUT_OK, JSON_TYPE, spec, strlen(spec));
    return SRV_DONE;
}

/* ------------------------------------------------------------------------------------------ */
/* Operations                                                                                   */
/* ------------------------------------------------------------------------------------------ */
srv_handled srv_route_health(srv_request *rq)
{
    const srv_ctx *ctx = srv_req_ctx(rq);
    srv_sched_stats st;
    srv_sched_stats_get(ctx->sched, &st);
    cJSON *o = cJSON_CreateObject();
    cJSON_AddStringToObject(o, "status", "ok");
    cJSON_AddStringToObject(o, "version", FA_VERSION);
    cJSON_AddNumberToObject(o, "workers", (double)st.workers);
    cJSON_AddNumberToObject(o, "busy", (double)st.busy);
    cJSON_AddNumberToObject(o, "task_threads", (double)st.task_threads);
    cJSON_AddNumberToObject(o, "tasks_busy", (double)st.tasks_busy);
    cJSON_AddNumberToObject(o, "queue_depth", (double)st.queued);
    cJSON_AddNumberToObject(o, "queue_max", (double)st.queue_max);
    cJSON_AddNumberToObject(o, "tasks_pending", (double)st.tasks);
    cJSON *jobs = cJSON_AddObjectToObject(o, "jobs");
    for (int s = 0; s < SRV_NSTATUS; s++)
        cJSON_AddNumberToObject(jobs, srv_status_name((srv_status)s), (double)st.by_status[s]);
    cJSON_AddStringToObject(o, "store", srv_store_failing(ctx->store) ? "failing" : "ok");
    cJSON_AddNumberToObject(o, "uptime_seconds", floor((srv_now() - ctx->started) * 1e3) / 1e3);
    return reply_json(rq, SRV_OUT_OK, o);
}

srv_handled srv_route_metrics(srv_request *rq)
{
    const srv_ctx *ctx = srv_req_ctx(rq);
    srv_sched_stats st;
    srv_sched_stats_get(ctx->sched, &st);
    size_t len = 0;
    char *text = srv_metrics_text(&st, srv_store_errors(ctx->store),
                                  srv_store_disk_bytes(ctx->store), srv_now() - ctx->started, &len);
    srv_outcome_payload(srv_req_outcome(rq), SRV_OUT_OK,
                        "text/plain; version=0.0.4; charset=utf-8", text, len);
    return SRV_DONE;
}
