/* POST /processes/{flight,campaign}/execution: the execute request's body is checked by a strict JSON
 * scanner that also finds the top-level members' value spans, so the job spec ("inputs") is
 * handed to api_job_parse and stored as the very text the client sent (no DOM is built here);
 * the spec is validated, its result document's size estimated and refused above --result-max,
 * and the job is queued (async: 201 with its status info; sync: the request waits suspended
 * for the schedule to deliver the job's end). */
#include "server.h"
#include "../campaign/campaign.h"

#include <ctype.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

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

/* The detail of a refused submission. */
static void submit_failed(srv_outcome *o, srv_code c, const srv_config *cfg)
{
    switch (c) {
    case SRV_OUT_QUEUE_FULL:
        srv_outcome_fail(o, c, "the job queue is full (%zu queued); retry later", cfg->queue_max);
        break;
    case SRV_OUT_STORE_UNAVAILABLE:
        srv_outcome_fail(o, c, "the job could not be stored, so it was not accepted: %.500s",
                         srv_store_error());
        break;
    case SRV_OUT_SHUTTING_DOWN:
        srv_outcome_fail(o, c, "the daemon is shutting down; retry after it restarts");
        break;
    default:
        srv_outcome_fail(o, c, "the job was not accepted");
        break;
    }
}

/* The end of a spec check: 0 when the parser said FA_OK and no rule was broken; otherwise
 * -1 with the outcome set (every issue by its path, or the parser's status).  Frees *is. */
static int check_outcome(srv_request *rq, int rc, api_issues *is)
{
    if (rc == FA_OK && !is->n) {
        api_issues_free(is);
        return 0;
    }
    if (is->n)
        srv_outcome_issues(srv_req_outcome(rq), SRV_OUT_INVALID_SPEC, is);
    else
        srv_outcome_fail(srv_req_outcome(rq), rc == FA_ENOMEM ? SRV_OUT_NO_MEMORY
                                                              : SRV_OUT_INVALID_SPEC,
                         "%s", fa_strerror(rc));
    api_issues_free(is);
    return -1;
}

/* Validate the spec (every issue listed) and check its budget: the result document it would
 * produce must fit --result-max.  0, or -1 with the outcome set. */
static int check_spec(srv_request *rq, const char *spec, size_t len)
{
    const srv_config *cfg = srv_req_ctx(rq)->cfg;
    api_issues is;
    api_issues_init(&is);
    api_job *aj = NULL;
    int rc = api_job_parse(spec, len, &aj, &is);
    if (rc == FA_OK) {
        const char *path = NULL;
        double bound = api_result_size_bound(api_job_spec(aj), len, &path);
        if (bound > (double)cfg->result_max)
            api_issues_add(&is, path,
                           "the result document would be up to %.0f MB, over this service's "
                           "limit of %.0f MB (--result-max): fewer samples (a larger "
                           "integration.output_interval or a shorter t_final), fewer table "
                           "times or fewer modes", bound / 1e6, (double)cfg->result_max / 1e6);
    }
    api_job_free(&aj);
    return check_outcome(rq, rc, &is);
}

/* A campaign: validated by the campaign library's own parser (every bad field by its path),
 * then this service's limits: the member count and the result document's size.  0 and
 * *members, or -1 with the outcome set. */
static int check_campaign(srv_request *rq, const char *spec, size_t len, size_t *members)
{
    const srv_config *cfg = srv_req_ctx(rq)->cfg;
    api_issues is;
    api_issues_init(&is);
    camp_campaign *c = NULL;
    int rc = camp_parse(spec, len, &c, &is);
    if (rc == FA_OK) {
        *members = camp_member_count(c);
        if (*members > SRV_CAMPAIGN_MEMBERS_MAX)
            api_issues_add(&is, "members",
                           "%zu members (items x azimuths) is over this service's limit of %d "
                           "a campaign; split it, or run it with `flexascent campaign --shard`",
                           *members, SRV_CAMPAIGN_MEMBERS_MAX);
        const char *path = NULL;
        double bound = camp_result_size_bound(c, &path);
        if (bound > (double)cfg->result_max)
            api_issues_add(&is, path,
                           "the campaign's result document would be up to %.0f MB, over this "
                           "service's limit of %.0f MB (--result-max): fewer members, fewer "
                           "flights kept (outputs.worst, outputs.flights) or flights with fewer "
                           "samples", bound / 1e6, (double)cfg->result_max / 1e6);
    }
    camp_free(&c);
    return check_outcome(rq, rc, &is);
}

srv_handled srv_route_execute(srv_request *rq)
{
    int campaign = strcmp(srv_req_param(rq, 0), SRV_PROCESS_CAMPAIGN) == 0;
    if (!campaign && strcmp(srv_req_param(rq, 0), SRV_PROCESS_ID) != 0) return srv_route_process(rq);
    const srv_ctx *ctx = srv_req_ctx(rq);
    size_t len;
    const char *body = srv_req_body(rq, &len);
    member m[16];
    size_t nm = 0, err_off = 0;
    int is_object = 0;
    if (len == 0)
        return srv_req_fail(rq, SRV_OUT_BAD_JSON, "the request body is empty; send {\"inputs\": <job spec>} (a campaign spec for the campaign process)");
    if (scan_body(body, len, m, 16, &nm, &is_object, &err_off) != 0) {
        int line, col;
        line_col(body, len, err_off, &line, &col);
        return srv_req_fail(rq, SRV_OUT_BAD_JSON, "the body is not valid JSON (near line %d, column %d)",
                    line, col);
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
        srv_outcome_issues(srv_req_outcome(rq), SRV_OUT_BAD_REQUEST, &is);
        api_issues_free(&is);
        return SRV_DONE;
    }
    api_issues_free(&is);
    /* the spec is a span of the body: it is parsed there and stored from there */
    const char *spec = inputs->val;
    size_t spec_len = inputs->val_len, members = 0;
    if (campaign ? check_campaign(rq, spec, spec_len, &members) != 0
                 : check_spec(rq, spec, spec_len) != 0)
        return SRV_DONE;
    char name[128];
    spec_name(spec, spec_len, name, sizeof name);

    srv_job_info info;
    if (prefer_async(srv_req_header(rq, "Prefer"))) {
        srv_code c = srv_sched_submit(ctx->sched, spec, spec_len, name, campaign, members, NULL,
                                      &info);
        if (c != SRV_OUT_OK) {
            submit_failed(srv_req_outcome(rq), c, ctx->cfg);
            return SRV_DONE;
        }
        char *text = srv_job_info_json(&info);
        srv_outcome_payload(srv_req_outcome(rq), SRV_OUT_CREATED, "application/json", text,
                            text ? strlen(text) : 0);
        char loc[96];
        snprintf(loc, sizeof loc, "/jobs/%s", info.id);
        srv_req_header_out(rq, "Location", loc);
        srv_req_header_out(rq, "Preference-Applied", "respond-async");
        return SRV_DONE;
    }
    /* Synchronous: same queue; the connection waits suspended until the job ends. */
    srv_req_suspend(rq);
    srv_code c = srv_sched_submit(ctx->sched, spec, spec_len, name, campaign, members, rq, &info);
    if (c != SRV_OUT_OK) {
        srv_outcome o;
        srv_outcome_init(&o);
        submit_failed(&o, c, ctx->cfg);
        srv_http_deliver(rq, &o);
    }
    return SRV_SUSPENDED;
}
