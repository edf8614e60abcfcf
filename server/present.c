/* Outcomes -> HTTP: the one table (SRV_OUTCOME_LIST in server.h) that gives every outcome its
 * status code, problem type and title, and the replies built from it.  Nothing else in the
 * daemon writes a status code. */
#include "server.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include <cjson/cJSON.h>

typedef struct {
    unsigned status;
    const char *slug;   /* NULL: a payload, not a problem */
    const char *title;
    unsigned retry_after;
} code_row;

static const code_row table[SRV_NOUTCOMES] = {
#define SRV_OUTCOME_ROW(name, st, slug, title, retry) [SRV_OUT_##name] = {st, slug, title, retry},
    SRV_OUTCOME_LIST(SRV_OUTCOME_ROW)
#undef SRV_OUTCOME_ROW
};

static const code_row *row_of(srv_code c)
{
    return (c >= 0 && c < SRV_NOUTCOMES) ? &table[c] : &table[SRV_OUT_INTERNAL];
}

unsigned srv_code_status(srv_code c) { return row_of(c)->status; }

/* ------------------------------------------------------------------------------------------ */
/* Outcomes                                                                                     */
/* ------------------------------------------------------------------------------------------ */
void srv_outcome_init(srv_outcome *o)
{
    memset(o, 0, sizeof *o);
    o->code = SRV_OUT_INTERNAL;
}

void srv_outcome_clear(srv_outcome *o)
{
    free(o->body);
    free(o->errors);
    srv_outcome_init(o);
}

void srv_outcome_vfail(srv_outcome *o, srv_code code, const char *fmt, va_list ap)
{
    srv_outcome_clear(o);
    o->code = code;
    vsnprintf(o->detail, sizeof o->detail, fmt, ap);
}

void srv_outcome_fail(srv_outcome *o, srv_code code, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    srv_outcome_vfail(o, code, fmt, ap);
    va_end(ap);
}

void srv_outcome_issues(srv_outcome *o, srv_code code, const api_issues *is)
{
    if (is->n == 1)
        srv_outcome_fail(o, code, "%s: %s", is->items[0].path, is->items[0].message);
    else
        srv_outcome_fail(o, code, "%zu problems found (listed in errors)", is->n);
    o->errors = api_issues_json(is);
}

void srv_outcome_payload(srv_outcome *o, srv_code code, const char *content_type, char *body,
                         size_t len)
{
    srv_outcome_clear(o);
    if (!body) {
        srv_outcome_fail(o, SRV_OUT_NO_MEMORY, "the answer could not be built");
        return;
    }
    o->code = code;
    o->content_type = content_type;
    o->body = body;
    o->len = len;
}

/* ------------------------------------------------------------------------------------------ */
/* Replies                                                                                      */
/* ------------------------------------------------------------------------------------------ */
void srv_reply_clear(srv_reply *r)
{
    free(r->body);
    memset(r, 0, sizeof *r);
}

void srv_reply_header(srv_reply *r, const char *name, const char *value)
{
    for (size_t i = 0; i < r->n_headers; i++) /* one value per name: the last one given */
        if (strcasecmp(r->headers[i][0], name) == 0) {
            snprintf(r->headers[i][1], sizeof r->headers[i][1], "%s", value);
            return;
        }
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
    for (int i = 0; ogc[i]; i++) {
        if (strcmp(slug, ogc[i]) == 0) {
            snprintf(out, len, "http://www.opengis.net/def/exceptions/ogcapi-processes-1/1.0/%s",
                     slug);
            return;
        }
    }
    snprintf(out, len, "/problems/%s", slug);
}

/* Append member name: json before the closing brace of the object obj (malloc'd, consumed):
 * splices already-serialized JSON without parsing it again (the daemon never parses JSON
 * itself: the api layer owns parsing). */
char *srv_json_splice(char *obj, const char *name, const char *json)
{
    if (!obj || !json) return obj;
    size_t lo = strlen(obj), ln = strlen(name), lj = strlen(json);
    if (lo < 2 || obj[lo - 1] != '}') return obj;
    char *out = malloc(lo + ln + lj + 8);
    if (!out) {
        free(obj);
        return NULL;
    }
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

static void set_body(srv_reply *r, unsigned status, const char *type, char *body, size_t len)
{
    free(r->body);
    r->status = status;
    r->content_type = type;
    r->body = body;
    r->len = len;
}

static void present_problem(srv_reply *r, const code_row *row, const srv_outcome *o)
{
    char t[200];
    problem_type(row->slug, t, sizeof t);
    cJSON *obj = cJSON_CreateObject();
    cJSON_AddStringToObject(obj, "type", t);
    cJSON_AddStringToObject(obj, "title", row->title);
    cJSON_AddNumberToObject(obj, "status", row->status);
    /* the detail and errors may quote what the client sent: well-formed UTF-8 only */
    char detail[sizeof o->detail];
    srv_copy_text(detail, sizeof detail, o->detail);
    cJSON_AddStringToObject(obj, "detail", detail);
    char *text = cJSON_PrintUnformatted(obj);
    cJSON_Delete(obj);
    if (text && o->errors) {
        size_t n = strlen(o->errors) + 1;
        char *errors = malloc(n);
        if (errors) srv_copy_text(errors, n, o->errors);
        text = errors ? srv_json_splice(text, "errors", errors) : (free(text), NULL);
        free(errors);
    }
    if (!text) {
        static const char fallback[] = "{\"type\":\"/problems/no-memory\",\"title\":\"Out of "
                                       "memory\",\"status\":500}";
        char *copy = malloc(sizeof fallback);
        if (copy) memcpy(copy, fallback, sizeof fallback);
        set_body(r, 500, "application/problem+json", copy, copy ? sizeof fallback - 1 : 0);
        return;
    }
    set_body(r, row->status, "application/problem+json", text, strlen(text));
    if (row->retry_after) {
        char ra[16];
        snprintf(ra, sizeof ra, "%u", row->retry_after);
        srv_reply_header(r, "Retry-After", ra);
    }
}

void srv_present(srv_reply *r, srv_outcome *o)
{
    const code_row *row = row_of(o->code);
    if (row->slug) {
        present_problem(r, row, o);
    } else {
        set_body(r, row->status, o->content_type, o->body, o->len);
        o->body = NULL;
        if (o->cache_control) srv_reply_header(r, "Cache-Control", o->cache_control);
    }
    srv_outcome_clear(o);
}
