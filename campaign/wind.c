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
        out->qc_dropped = p->qc.n_dropped;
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

/* Read options of a sounding object: format, index (the n-th sounding of the file). */
static int sounding_opts(camp_ctx *x, const cJSON *o, wind_read_opts *ro)
{
    wind_read_opts_init(ro);
    int ok = 1;
    const cJSON *f = cJSON_GetObjectItemCaseSensitive(o, "format");
    if (f) {
        size_t m = camp_push(x, "format");
        wind_error e;
        if (!cJSON_IsString(f) || wind_format_parse(f->valuestring, &ro->format, &e) != WIND_OK) {
            camp_issue(x, "must be auto, csv, uwyo, esc, sharppy or igra, got %s%s",
                       cJSON_IsString(f) ? f->valuestring : "", cJSON_IsString(f) ? "" : camp_tname(f));
            ok = 0;
        }
        camp_pop(x, m);
    }
    double idx = 0;
    ok &= camp_number(x, o, "index", 0, 0, 1, 1e9, 1, &idx);
    ro->index = (size_t)idx;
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

static int parse_csv(camp_ctx *x, const cJSON *c, camp_wind *out)
{
    size_t m = camp_push(x, "csv");
    int ok = 0;
    if (!cJSON_IsString(c) || !c->valuestring) {
        camp_issue(x, "must be a string (CSV text with a header row), got %s", camp_tname(c));
    } else {
        size_t before = x->is->n;
        size_t n = 0;
        double *alt = NULL, *head = NULL, *speed = NULL, *dir = NULL;
        int rc = api_wind_csv(c->valuestring, x->units, x->path, x->is, &n, &alt, &head, &speed,
                              &dir);
        x->n_issues += x->is->n - before;
        if (rc == FA_ENOMEM) x->oom = 1;
        if (rc == FA_OK) {
            out->n = n;
            out->alt = alt;
            out->head = head;
            out->speed = speed;
            out->dir = dir;
            ok = 1;
        } else {
            free(alt);
            free(head);
            free(speed);
            free(dir);
        }
    }
    camp_pop(x, m);
    return ok;
}

int camp_wind_parse(camp_ctx *x, const cJSON *w, double *azimuth, int *has_azimuth,
                    camp_wind *out)
{
    static const char *const keys[] = {"altitude", "headwind", "speed", "direction",
                                       "flight_azimuth", "csv", NULL};
    static const char *const skeys[] = {"sounding", "format", "index", NULL};
    memset(out, 0, sizeof *out);
    out->owned = 1;
    if (!cJSON_IsObject(w)) {
        camp_issue(x, "must be a wind object (docs/spec.md \"wind\"), got %s", camp_tname(w));
        return 0;
    }
    if (!azimuth && cJSON_HasObjectItem(w, "sounding")) {
        /* a sounding file's text in any format the wind library reads (WINDS.md §2) */
        camp_check_keys(x, w, skeys);
        wind_read_opts ro;
        if (!sounding_opts(x, w, &ro)) return 0;
        size_t m = camp_push(x, "sounding");
        int ok = camp_wind_sounding(x, cJSON_GetObjectItemCaseSensitive(w, "sounding"), &ro, out,
                                    NULL);
        camp_pop(x, m);
        return ok;
    }
    camp_check_keys(x, w, keys);
    int f_csv = cJSON_HasObjectItem(w, "csv");
    int f_head = cJSON_HasObjectItem(w, "headwind");
    int f_polar = cJSON_HasObjectItem(w, "speed") || cJSON_HasObjectItem(w, "direction");
    if (f_csv + f_head + f_polar != 1) {
        camp_issue(x, f_csv + f_head + f_polar == 0
                          ? "needs \"altitude\" with \"headwind\" or with \"speed\" and "
                            "\"direction\", or \"csv\", or (in a member) \"sounding\""
                          : "give one form only: \"headwind\", \"speed\" + \"direction\", or \"csv\"");
        return 0;
    }
    int ok = 1;
    if (cJSON_HasObjectItem(w, "flight_azimuth")) {
        size_t m = camp_push(x, "flight_azimuth");
        if (!azimuth) {
            camp_issue(x, "not used in a campaign member: the campaign's \"azimuths\" apply");
            ok = 0;
        } else if (f_head) {
            camp_issue(x, "used only with speed and direction (headwind is already in-plane)");
            ok = 0;
        }
        camp_pop(x, m);
        if (ok && azimuth) {
            ok = camp_number(x, w, "flight_azimuth", 1, 0, -INFINITY, INFINITY, 0, azimuth);
            if (ok && has_azimuth) *has_azimuth = 1;
        }
    }
    if (f_csv) {
        if (cJSON_HasObjectItem(w, "altitude")) {
            size_t m = camp_push(x, "altitude");
            camp_issue(x, "not allowed with \"csv\" (the altitudes are a csv column)");
            camp_pop(x, m);
            ok = 0;
        }
        ok &= parse_csv(x, cJSON_GetObjectItemCaseSensitive(w, "csv"), out);
    } else {
        size_t na = 0, n1 = 0, n2 = 0;
        ok &= levels(x, w, "altitude", 0, 1, 1, &out->alt, &na);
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
    }
    if (!ok || x->oom) {
        camp_wind_release(out);
        return 0;
    }
    return 1;
}
