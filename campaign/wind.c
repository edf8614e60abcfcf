/* Wind profiles of campaign members: the job spec's wind object (docs/spec.md "wind") read
 * with its direction kept, so that one profile can be flown at several azimuths. */
#include "internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define CAMP_ARRAY_ISSUES 10 /* problems listed per array, as in the job spec */

void camp_wind_release(camp_wind *w)
{
    if (!w) return;
    if (w->owned) {
        free(w->alt);
        free(w->head);
        free(w->speed);
        free(w->dir);
        free(w->u);
        free(w->v);
    }
    memset(w, 0, sizeof *w);
}

int camp_wind_directional(const camp_wind *w) { return (w->speed || w->u) && !w->relative; }

int camp_wind_flown(const camp_wind *w, double az_deg, double *speed, double *dir_deg,
                    double *head, double *cross)
{
    if (!w->speed && !w->u) { /* a headwind table: in-plane only, no crosswind */
        memcpy(head, w->head, w->n * sizeof *head);
        return 0;
    }
    double a = w->relative ? 0 : az_deg * FA_DEG, ca = cos(a), sa = sin(a);
    for (size_t i = 0; i < w->n; i++) {
        double sp, dd;
        if (w->speed) { /* as given: speed and direction in degrees */
            sp = w->speed[i];
            dd = w->dir[i];
        } else if (!w->head) { /* components: their speed and meteorological direction */
            sp = hypot(w->u[i], w->v[i]);
            dd = atan2(-w->u[i], -w->v[i]) / FA_DEG;
            if (dd < 0) dd += 360;
        } else { /* a headwind table plus components: both, relative to the azimuth */
            double h = w->head[i] - w->v[i] * ca - w->u[i] * sa, c = -w->u[i] * ca + w->v[i] * sa;
            sp = hypot(h, c);
            dd = (w->relative ? 0 : az_deg) + atan2(c, h) / FA_DEG;
        }
        speed[i] = sp;
        dir_deg[i] = dd;
        /* exactly the job spec's W cos(dir - A), W sin(dir - A) (api/spec_wind.c) */
        double az = (w->relative ? 0 : az_deg) * FA_DEG;
        head[i] = sp * cos(dd * FA_DEG - az);
        if (cross) cross[i] = sp * sin(dd * FA_DEG - az);
    }
    return 1;
}

/* o[key]: an array of 2..API_MAX_WIND_LEVELS finite numbers (>= 0 when nonneg, strictly
 * increasing when incr), times scale, into a malloc'd *out. */
static int levels(camp_ctx *x, const cJSON *o, const char *key, int nonneg, int incr,
                  double scale, double **out, size_t *n)
{
    const cJSON *a = cJSON_GetObjectItemCaseSensitive(o, key);
    size_t m = camp_push(x, key);
    int ok = 0;
    if (!a) camp_issue(x, "required member missing");
    else if (!cJSON_IsArray(a)) camp_issue(x, "must be an array of numbers, got %s", camp_tname(a));
    else {
        size_t k = (size_t)cJSON_GetArraySize(a);
        if (k < 2 || k > API_MAX_WIND_LEVELS)
            camp_issue(x, "must have 2 to %d levels, got %zu", API_MAX_WIND_LEVELS, k);
        else if (!(*out = malloc(k * sizeof **out))) x->oom = 1;
        else {
            size_t i = 0, bad = 0;
            double prev = -INFINITY;
            for (const cJSON *c = a->child; c; c = c->next, i++) {
                const char *why = NULL;
                double v = cJSON_IsNumber(c) ? c->valuedouble : NAN;
                if (!cJSON_IsNumber(c)) why = "must be a number";
                else if (!isfinite(v)) why = "must be finite";
                else if (nonneg && v < 0) why = "must be >= 0";
                else if (incr && !(v > prev)) why = "must be strictly increasing";
                if (why && bad++ < CAMP_ARRAY_ISSUES) {
                    size_t mi = camp_pushi(x, i);
                    if (!cJSON_IsNumber(c)) camp_issue(x, "%s, got %s", why, camp_tname(c));
                    else if (incr && isfinite(v) && !(v > prev))
                        camp_issue(x, "must be strictly increasing: %.17g follows %.17g", v, prev);
                    else camp_issue(x, "%s, got %.17g", why, v);
                    camp_pop(x, mi);
                }
                if (isfinite(v)) prev = v;
                (*out)[i] = v * scale;
            }
            if (bad > CAMP_ARRAY_ISSUES)
                camp_issue(x, "%zu more problems in this array are not listed",
                           bad - CAMP_ARRAY_ISSUES);
            *n = k;
            ok = bad == 0;
            if (!ok) {
                free(*out);
                *out = NULL;
            }
        }
    }
    camp_pop(x, m);
    return ok;
}

static int same_len(camp_ctx *x, const char *key, size_t n, size_t nref)
{
    if (n == nref) return 1;
    size_t m = camp_push(x, key);
    camp_issue(x, "has %zu values but altitude has %zu (parallel arrays must have the same length)",
               n, nref);
    camp_pop(x, m);
    return 0;
}

int camp_wind_from_profile(const wind_profile *p, fa_units units, camp_wind *out)
{
    double len = units == FA_UNITS_SI ? 1 : 1 / FA_FT; /* spec length (and speed) per m */
    memset(out, 0, sizeof *out);
    out->owned = 1;
    out->n = p->n;
    out->alt = malloc(p->n * sizeof *out->alt);
    if (p->in_plane_only) out->head = malloc(p->n * sizeof *out->head);
    else {
        out->u = malloc(p->n * sizeof *out->u);
        out->v = malloc(p->n * sizeof *out->v);
    }
    if (!out->alt || (p->in_plane_only ? !out->head : !out->u || !out->v)) {
        camp_wind_release(out);
        return FA_ENOMEM;
    }
    if (p->format != WIND_FORMAT_SYNTHETIC) {
        out->has_qc = 1;
        out->qc_read = p->qc.levels_read;
        out->qc_used = p->qc.levels_used;
        out->qc_dropped = p->qc.dropped_total;
        out->qc_gaps = p->qc.n_gaps;
    }
    for (size_t i = 0; i < p->n; i++) {
        out->alt[i] = p->alt[i] * len;
        if (p->in_plane_only) {
            out->head[i] = -p->v[i] * len; /* stored as a wind from 0 deg (wind.h) */
        } else {
            out->u[i] = p->u[i] * len;
            out->v[i] = p->v[i] * len;
        }
    }
    return FA_OK;
}

int camp_wind_from_spec(const fa_spec *sp, double az_deg, camp_wind *out)
{
    memset(out, 0, sizeof *out);
    out->owned = 1;
    size_t n = sp->wind.n;
    if (n == 0) return FA_OK; /* calm */
    int both = sp->crosswind.n == n;
    out->n = n;
    out->alt = malloc(n * sizeof *out->alt);
    if (both) {
        out->u = malloc(n * sizeof *out->u);
        out->v = malloc(n * sizeof *out->v);
    } else {
        out->head = malloc(n * sizeof *out->head);
    }
    if (!out->alt || (both ? !out->u || !out->v : !out->head)) {
        camp_wind_release(out);
        return FA_ENOMEM;
    }
    double a = az_deg * FA_DEG, ca = cos(a), sa = sin(a);
    for (size_t i = 0; i < n; i++) {
        out->alt[i] = sp->wind.x[i];
        double h = sp->wind.y[i];
        if (!both) {
            out->head[i] = h;
            continue;
        }
        /* head = -v cos A - u sin A, cross = -u cos A + v sin A, inverted */
        double cr = sp->crosswind.y[i];
        out->u[i] = -(h * sa + cr * ca);
        out->v[i] = -(h * ca - cr * sa);
    }
    return FA_OK;
}

/* A member wind in a file form (a sounding or csv text, docs/spec.md "wind") read by the job
 * spec parser itself, on a copy of the base spec: the same formats, options and quality
 * control as `flexascent run`.  Its problems are reported at the member's path. */
static int wind_via_job(camp_ctx *x, const cJSON *w, const camp_campaign *c, camp_wind *out)
{
    if (!c || !c->base) return 0; /* the base is broken: already reported */
    cJSON *root = cJSON_Parse(api_job_spec_json(c->base));
    cJSON *wind = cJSON_Duplicate(w, 1);
    int rc = FA_ENOMEM, tries = 0;
    api_issues sub;
    api_issues_init(&sub);
    api_job *job = NULL;
    if (root && wind) {
        cJSON_DeleteItemFromObjectCaseSensitive(root, "wind");
        cJSON_AddItemToObject(root, "wind", wind);
        /* components at azimuth 0 (the campaign's azimuths apply); a headwind-only csv takes
         * no azimuth: then read again without it */
        cJSON_AddNumberToObject(wind, "flight_azimuth", 0);
        for (; tries < 2; tries++) {
            char *text = cJSON_PrintUnformatted(root);
            if (!text) break;
            api_issues_free(&sub);
            api_issues_init(&sub);
            rc = api_job_parse(text, strlen(text), &job, &sub);
            free(text);
            if (rc != FA_ESPEC || sub.n != 1 || strcmp(sub.items[0].path, "wind.flight_azimuth"))
                break;
            cJSON_DeleteItemFromObjectCaseSensitive(wind, "flight_azimuth");
        }
    }
    int ok = 0;
    if (rc == FA_OK) {
        ok = camp_wind_from_spec(api_job_spec(job), 0, out) == FA_OK;
        if (!ok) x->oom = 1;
    } else if (rc == FA_ENOMEM) {
        x->oom = 1;
    } else {
        for (size_t i = 0; i < sub.n; i++) { /* "wind.sounding" -> "<member path>.sounding" */
            const char *pth = sub.items[i].path;
            size_t m = x->plen;
            if (!strncmp(pth, "wind", 4) && (pth[4] == '.' || pth[4] == 0))
                m = pth[4] ? camp_push(x, pth + 5) : x->plen;
            else
                m = camp_push(x, pth[0] ? pth : "base");
            camp_issue(x, "%s", sub.items[i].message);
            camp_pop(x, m);
        }
    }
    api_issues_free(&sub);
    api_job_free(&job);
    cJSON_Delete(root);
    return ok;
}

int camp_wind_sounding(camp_ctx *x, const cJSON *text, const wind_read_opts *ro,
                       camp_wind *out, wind_profile **keep)
{
    if (!cJSON_IsString(text) || !text->valuestring) {
        camp_issue(x, "must be the text of a sounding file, got %s", camp_tname(text));
        return 0;
    }
    wind_profile *p = NULL;
    wind_error e;
    memset(&e, 0, sizeof e);
    int rc = wind_read(text->valuestring, strlen(text->valuestring), ro, &p, &e);
    if (rc != WIND_OK) {
        if (e.line) camp_issue(x, "line %zu: %s", e.line, e.message[0] ? e.message : wind_strerror(rc));
        else camp_issue(x, "%s", e.message[0] ? e.message : wind_strerror(rc));
        if (rc == WIND_ENOMEM) x->oom = 1;
        wind_profile_free(&p);
        return 0;
    }
    if (camp_wind_from_profile(p, x->units, out) != FA_OK) x->oom = 1;
    if (keep && !x->oom) *keep = p;
    else wind_profile_free(&p);
    return !x->oom;
}

int camp_wind_parse(camp_ctx *x, const cJSON *w, const camp_campaign *c, camp_wind *out)
{
    static const char *const keys[] = {"altitude", "headwind", "speed", "direction", NULL};
    memset(out, 0, sizeof *out);
    out->owned = 1;
    if (!cJSON_IsObject(w)) {
        camp_issue(x, "must be a wind object (docs/spec.md \"wind\"), got %s", camp_tname(w));
        return 0;
    }
    if (cJSON_HasObjectItem(w, "flight_azimuth")) {
        size_t m = camp_push(x, "flight_azimuth");
        camp_issue(x, "not used in a campaign member: the campaign's \"azimuths\" apply");
        camp_pop(x, m);
        return 0;
    }
    if (cJSON_HasObjectItem(w, "sounding") || cJSON_HasObjectItem(w, "csv"))
        return wind_via_job(x, w, c, out); /* a file's text: the job spec's own reader */
    camp_check_keys(x, w, keys);
    int f_head = cJSON_HasObjectItem(w, "headwind");
    int f_polar = cJSON_HasObjectItem(w, "speed") || cJSON_HasObjectItem(w, "direction");
    if (f_head + f_polar != 1) {
        camp_issue(x, f_head + f_polar == 0
                          ? "needs \"altitude\" with \"headwind\" or with \"speed\" and "
                            "\"direction\", or \"csv\", or \"sounding\""
                          : "give one form only: \"headwind\", \"speed\" + \"direction\", \"csv\" or "
                            "\"sounding\"");
        return 0;
    }
    size_t na = 0, n1 = 0, n2 = 0;
    int ok = levels(x, w, "altitude", 0, 1, 1, &out->alt, &na);
    if (f_head) {
        int okh = levels(x, w, "headwind", 0, 0, 1, &out->head, &n1);
        ok &= okh && (!out->alt || same_len(x, "headwind", n1, na));
    } else {
        int oks = levels(x, w, "speed", 1, 0, 1, &out->speed, &n1);
        int okd = levels(x, w, "direction", 0, 0, 1, &out->dir, &n2);
        ok &= oks && okd;
        if (oks && out->alt) ok &= same_len(x, "speed", n1, na);
        if (okd && out->alt) ok &= same_len(x, "direction", n2, na);
    }
    out->n = na;
    if (!ok || x->oom) {
        camp_wind_release(out);
        return 0;
    }
    return 1;
}
