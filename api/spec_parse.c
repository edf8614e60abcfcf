/* The job spec parser's entry: the job object and the document's top level (name, units,
 * then each section in schema order).  How the parser works: api/spec_parse.h. */
#include "spec_parse.h"

#include <stdlib.h>
#include <string.h>
/* ---- the job: an fa_spec and everything it borrows ------------------------------------- */
void *aps_job_adopt(api_job *j, void *mem)
{
    if (!mem) return NULL;
    blk *b = malloc(sizeof *b);
    if (!b) { free(mem); return NULL; }
    b->mem = mem;
    b->next = j->blocks;
    j->blocks = b;
    return mem;
}

void api_job_free(api_job **pp)
{
    if (!pp || !*pp) return;
    api_job *j = *pp;
    for (blk *b = j->blocks, *nx; b; b = nx) {
        nx = b->next;
        free(b->mem);
        free(b);
    }
    free(j->spec_json);
    free(j);
    *pp = NULL;
}

const fa_spec *api_job_spec(const api_job *job) { return job ? &job->spec : NULL; }
const char *api_job_spec_json(const api_job *job) { return job ? job->spec_json : NULL; }
const char *api_job_spec_hash(const api_job *job) { return job ? job->hash : NULL; }


/* ---- the document ---------------------------------------------------------------------- */
int api_job_parse(const char *json, size_t len, api_job **out, api_issues *issues)
{
    static const char *const keys[] = {"name", "units", "vehicle", "control", "trajectory",
                                       "wind", "integration", "outputs", "model", NULL};
    static const char *const units[] = {"US", "SI", NULL};
    if (out) *out = NULL;
    api_issues local;
    api_issues_init(&local);
    api_issues *is = issues ? issues : &local;
    size_t n0 = is->n;

    cJSON *root = api_json_parse(json, len, is);
    if (!root) {
        api_issues_free(&local);
        return FA_ESPEC;
    }
    api_job *job = calloc(1, sizeof *job);
    /* validation only (out == NULL): no spec-as-run echo is built */
    cJSON *echo = out ? cJSON_CreateObject() : NULL;
    if (!job || (out && !echo)) {
        free(job);
        cJSON_Delete(echo);
        cJSON_Delete(root);
        api_issues_free(&local);
        return FA_ENOMEM;
    }
    aps_ctx p;
    memset(&p, 0, sizeof p);
    p.job = job;
    p.is = is;
    p.length = NAN;
    fa_spec *s = &job->spec;
    fa_spec_init(s);

    if (!cJSON_IsObject(root)) {
        aps_issue(&p, "the job spec must be a JSON object, got %s", aps_tname(root));
    } else {
        aps_check_keys(&p, root, keys);
        char name[256];
        aps_str_member(&p, root, echo, "name", "", name, sizeof name);
        int u = s->units == FA_UNITS_SI;
        if (aps_enum_member(&p, root, echo, "units", units, u, &u))
            s->units = u ? FA_UNITS_SI : FA_UNITS_US;
        p.units = s->units;
        aps_parse_vehicle(&p, root, echo, s);
        aps_parse_control(&p, root, echo, s);
        aps_parse_trajectory(&p, root, echo, s);
        aps_parse_wind(&p, root, echo, s);
        aps_parse_integration(&p, root, echo, s);
        aps_parse_outputs(&p, root, echo, s);
        aps_parse_model(&p, root, echo, s);
    }

    int rc = FA_OK;
    if (!p.oom && p.n_issues == 0 && !p.capped) {
        fa_error err;
        memset(&err, 0, sizeof err);
        if (fa_spec_check(s, &err) != FA_OK)
            api_issues_add(is, err.path, "%s", err.message[0] ? err.message
                                                              : fa_strerror(err.status));
    }
    if (p.oom) rc = FA_ENOMEM;
    else if (is->n > n0) rc = FA_ESPEC;
    if (rc == FA_OK && out) { /* out == NULL: validation only, no echo text or hash */
        api_sb b;
        api_sb_init(&b);
        api_sb_cjson(&b, echo);
        job->spec_json = api_sb_take(&b);
        if (!job->spec_json) rc = FA_ENOMEM;
        else api_sha256_hex(job->spec_json, strlen(job->spec_json), job->hash);
    }
    cJSON_Delete(echo);
    cJSON_Delete(root);
    api_issues_free(&local);
    if (rc != FA_OK) {
        api_job_free(&job);
        return rc;
    }
    if (out) *out = job;
    else api_job_free(&job);
    return FA_OK;
}
