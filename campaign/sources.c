/* Member sources: each kind of "members" entry is a small generator of wind profiles
 * (internal.h camp_source_type).  Kinds: explicit winds, synthetic turbulence realisations on
 * the base wind, profile pairs. */
#include "internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* o.name: an optional string of at most CAMP_NAME_MAX - 1 characters; else def. */
static void name_member(camp_ctx *x, const cJSON *o, const char *def, char out[CAMP_NAME_MAX])
{
    const cJSON *n = cJSON_GetObjectItemCaseSensitive(o, "name");
    snprintf(out, CAMP_NAME_MAX, "%s", def);
    if (!n) return;
    size_t m = camp_push(x, "name");
    if (!cJSON_IsString(n) || !n->valuestring)
        camp_issue(x, "must be a string, got %s", camp_tname(n));
    else if (strlen(n->valuestring) >= CAMP_NAME_MAX)
        camp_issue(x, "must have at most %d characters, got %zu", CAMP_NAME_MAX - 1,
                   strlen(n->valuestring));
    else
        snprintf(out, CAMP_NAME_MAX, "%s", n->valuestring);
    camp_pop(x, m);
}

static const cJSON *array_of(camp_ctx *x, const cJSON *v, size_t *n)
{
    if (!cJSON_IsArray(v) || cJSON_GetArraySize(v) < 1) {
        camp_issue(x, "must be a non-empty array, got %s",
                   cJSON_IsArray(v) ? "an empty array" : camp_tname(v));
        return NULL;
    }
    *n = (size_t)cJSON_GetArraySize(v);
    return v;
}

static void borrow(camp_wind *w, const camp_wind *from)
{
    *w = *from;
    w->owned = 0;
}

/* ---- explicit winds: [{"name", "wind"}] -------------------------------------------------- */
typedef struct {
    size_t n;
    char (*names)[CAMP_NAME_MAX];
    camp_wind *winds;
} winds_state;

static void winds_free(void *sp)
{
    winds_state *s = sp;
    if (!s) return;
    for (size_t i = 0; i < s->n; i++) camp_wind_release(&s->winds[i]);
    free(s->winds);
    free(s->names);
    free(s);
}

static int winds_parse(camp_ctx *x, const cJSON *v, const camp_campaign *c, void **state)
{
    static const char *const keys[] = {"name", "wind", NULL};
    (void)c;
    size_t n = 0;
    if (!array_of(x, v, &n)) return 0;
    winds_state *s = calloc(1, sizeof *s);
    if (s) {
        s->winds = calloc(n, sizeof *s->winds);
        s->names = calloc(n, sizeof *s->names);
    }
    if (!s || !s->winds || !s->names) {
        x->oom = 1;
        winds_free(s);
        return 0;
    }
    s->n = n;
    int ok = 1;
    size_t i = 0;
    for (const cJSON *e = v->child; e; e = e->next, i++) {
        size_t m = camp_pushi(x, i);
        char def[CAMP_NAME_MAX];
        snprintf(def, sizeof def, "wind%zu", i + 1);
        if (!cJSON_IsObject(e)) {
            camp_issue(x, "must be an object {\"name\", \"wind\"}, got %s", camp_tname(e));
            ok = 0;
        } else {
            camp_check_keys(x, e, keys);
            name_member(x, e, def, s->names[i]);
            const cJSON *w = cJSON_GetObjectItemCaseSensitive(e, "wind");
            size_t mw = camp_push(x, "wind");
            if (!w) {
                camp_issue(x, "required member missing");
                ok = 0;
            } else {
                ok &= camp_wind_parse(x, w, NULL, NULL, &s->winds[i]);
            }
            camp_pop(x, mw);
        }
        camp_pop(x, m);
    }
    *state = s;
    return ok;
}

static size_t winds_count(const void *s) { return ((const winds_state *)s)->n; }

static int winds_item(const void *sp, const camp_campaign *c, size_t i, camp_wind *w,
                      camp_item_info *info)
{
    const winds_state *s = sp;
    (void)c;
    borrow(w, &s->winds[i]);
    snprintf(info->name, sizeof info->name, "%s", s->names[i]);
    size_t k = strlen(info->source);
    snprintf(info->source + k, sizeof info->source - k, "[%zu]", i);
    return FA_OK;
}

const camp_source_type camp_source_winds = {"winds", winds_parse, winds_count, winds_item,
                                            winds_free};

/* ---- profile pairs: [{"name", "first", "second", "hours"}] -------------------------------- */
static int pairs_parse(camp_ctx *x, const cJSON *v, const camp_campaign *c, void **state)
{
    static const char *const keys[] = {"name", "first", "second", "hours", NULL};
    static const char *const roles[2] = {"first", "second"};
    (void)c;
    size_t n = 0;
    if (!array_of(x, v, &n)) return 0;
    winds_state *s = calloc(1, sizeof *s);
    if (s) {
        s->winds = calloc(2 * n, sizeof *s->winds);
        s->names = calloc(n, sizeof *s->names);
    }
    if (!s || !s->winds || !s->names) {
        x->oom = 1;
        winds_free(s);
        return 0;
    }
    s->n = 2 * n;
    int ok = 1;
    size_t i = 0;
    for (const cJSON *e = v->child; e; e = e->next, i++) {
        size_t m = camp_pushi(x, i);
        char def[CAMP_NAME_MAX];
        snprintf(def, sizeof def, "pair%zu", i + 1);
        if (!cJSON_IsObject(e)) {
            camp_issue(x, "must be an object {\"name\", \"first\", \"second\", \"hours\"}, got %s",
                       camp_tname(e));
            ok = 0;
        } else {
            camp_check_keys(x, e, keys);
            name_member(x, e, def, s->names[i]);
            double hours;
            ok &= camp_number(x, e, "hours", 0, 0, 0, 1e6, 0, &hours);
            for (int r = 0; r < 2; r++) {
                const cJSON *w = cJSON_GetObjectItemCaseSensitive(e, roles[r]);
                size_t mw = camp_push(x, roles[r]);
                if (!w) {
                    camp_issue(x, "required member missing (the %s profile of the pair)",
                               r ? "later" : "earlier");
                    ok = 0;
                } else {
                    ok &= camp_wind_parse(x, w, NULL, NULL, &s->winds[2 * i + (size_t)r]);
                }
                camp_pop(x, mw);
            }
        }
        camp_pop(x, m);
    }
    *state = s;
    return ok;
}

static int pairs_item(const void *sp, const camp_campaign *c, size_t i, camp_wind *w,
                      camp_item_info *info)
{
    const winds_state *s = sp;
    (void)c;
    borrow(w, &s->winds[i]);
    const char *role = i % 2 ? "second" : "first";
    snprintf(info->name, sizeof info->name, "%.50s.%s", s->names[i / 2], role);
    size_t k = strlen(info->source);
    snprintf(info->source + k, sizeof info->source - k, "[%zu].%s", i / 2, role);
    info->pair_role = (int)(i % 2);
    info->pair = (long)(i / 2); /* numbered within the source; the campaign adds an offset */
    return FA_OK;
}

const camp_source_type camp_source_pairs = {"pairs", pairs_parse, winds_count, pairs_item,
                                            winds_free};

/* ---- synthetic: turbulence realisations on the base wind ---------------------------------- */
typedef struct {
    size_t count;
    uint64_t seed;
    char name[CAMP_NAME_MAX];
    camp_turb turb;
    size_t n;            /* levels of the generated profile */
    double z0, dz, launch;
    double *alt;         /* [n] */
    double *base_head;   /* [n] the base's headwind form interpolated, or NULL */
    double *base_u, *base_v; /* [n] the base's directional wind interpolated, or NULL */
} synth_state;

static void synth_free(void *sp)
{
    synth_state *s = sp;
    if (!s) return;
    free(s->alt);
    free(s->base_head);
    free(s->base_u);
    free(s->base_v);
    free(s);
}

/* The base wind on the generated levels: linear in (u, v), as the engine interpolates. */
static int base_on_levels(synth_state *s, const camp_wind *b)
{
    if (b->n == 0) return 1;
    size_t hint = 0;
    fa_table t = {b->n, b->alt, NULL};
    if (b->head) {
        if (!(s->base_head = malloc(s->n * sizeof *s->base_head))) return 0;
        t.y = b->head;
        for (size_t j = 0; j < s->n; j++) s->base_head[j] = fa_table_eval(&t, s->alt[j], &hint);
    }
    if (b->speed) {
        double *bu = malloc(b->n * sizeof *bu), *bv = malloc(b->n * sizeof *bv);
        s->base_u = malloc(s->n * sizeof *s->base_u);
        s->base_v = malloc(s->n * sizeof *s->base_v);
        int ok = bu && bv && s->base_u && s->base_v;
        if (ok) {
            for (size_t i = 0; i < b->n; i++) {
                bu[i] = -b->speed[i] * sin(b->dir[i]);
                bv[i] = -b->speed[i] * cos(b->dir[i]);
            }
            fa_table tu = {b->n, b->alt, bu}, tv = {b->n, b->alt, bv};
            size_t h2 = 0;
            hint = 0;
            for (size_t j = 0; j < s->n; j++) {
                s->base_u[j] = fa_table_eval(&tu, s->alt[j], &hint);
                s->base_v[j] = fa_table_eval(&tv, s->alt[j], &h2);
            }
        }
        free(bu);
        free(bv);
        if (!ok) return 0;
    }
    return 1;
}

static int synth_parse(camp_ctx *x, const cJSON *v, const camp_campaign *c, void **state)
{
    static const char *const keys[] = {"count", "seed", "name", "model", "poe", "sigma",
                                       "scale_length", "top", "spacing", "components", NULL};
    if (!cJSON_IsObject(v)) {
        camp_issue(x, "must be an object {\"count\", \"seed\", ...}, got %s", camp_tname(v));
        return 0;
    }
    synth_state *s = calloc(1, sizeof *s);
    if (!s) {
        x->oom = 1;
        return 0;
    }
    *state = s;
    camp_check_keys(x, v, keys);
    double ft = x->units == FA_UNITS_SI ? FA_FT : 1, m_len = ft / FA_FT; /* spec length per ft, per m */
    double count = 0, seed = 0, comps = CAMP_TURB_COMPONENTS, L = 0;
    int ok = camp_number(x, v, "count", 1, 0, 1, CAMP_MAX_SYNTHETIC, 1, &count);
    ok &= camp_number(x, v, "seed", 0, 0, 0, 9007199254740991.0, 1, &seed);
    name_member(x, v, "synthetic", s->name);
    camp_turb *t = &s->turb;
    t->model = CAMP_DRYDEN;
    const cJSON *mo = cJSON_GetObjectItemCaseSensitive(v, "model");
    if (mo) {
        size_t m = camp_push(x, "model");
        if (cJSON_IsString(mo) && strcmp(mo->valuestring, "dryden") == 0) t->model = CAMP_DRYDEN;
        else if (cJSON_IsString(mo) && strcmp(mo->valuestring, "von_karman") == 0)
            t->model = CAMP_VON_KARMAN;
        else {
            camp_issue(x, "must be \"dryden\" or \"von_karman\"");
            ok = 0;
        }
        camp_pop(x, m);
    }
    t->poe = CAMP_TURB_DEFAULT_POE;
    if (cJSON_HasObjectItem(v, "poe") && cJSON_HasObjectItem(v, "sigma")) {
        size_t m = camp_push(x, "sigma");
        camp_issue(x, "give \"poe\" (the MIL-F-8785C sigma table) or a constant \"sigma\", not both");
        camp_pop(x, m);
        ok = 0;
    }
    if (cJSON_HasObjectItem(v, "poe")) {
        ok &= camp_number(x, v, "poe", 1, 0, -INFINITY, INFINITY, 0, &t->poe);
        static const double rows[] = {1e-2, 1e-3, 1e-4, 1e-5, 1e-6};
        int known = 0;
        for (size_t i = 0; i < 5; i++) known |= t->poe == rows[i];
        if (cJSON_IsNumber(cJSON_GetObjectItemCaseSensitive(v, "poe")) && !known) {
            size_t m = camp_push(x, "poe");
            camp_issue(x, "must be one of 1e-2, 1e-3, 1e-4, 1e-5, 1e-6 (rows of the sigma "
                          "table), got %g", t->poe);
            camp_pop(x, m);
            ok = 0;
        }
    }
    ok &= camp_number(x, v, "sigma", 0, 0, 0, 1e4, 0, &t->sigma);
    if (cJSON_HasObjectItem(v, "sigma") && ok && !(t->sigma > 0)) {
        size_t m = camp_push(x, "sigma");
        camp_issue(x, "must be > 0, got %g", t->sigma);
        camp_pop(x, m);
        ok = 0;
    }
    ok &= camp_number(x, v, "scale_length", 0, 0, 0, 1e9, 0, &L);
    if (ok && cJSON_HasObjectItem(v, "scale_length") && !(L > 0)) {
        size_t m = camp_push(x, "scale_length");
        camp_issue(x, "must be > 0, got %g", L);
        camp_pop(x, m);
        ok = 0;
    }
    t->scale_length = L > 0 ? L
                            : (t->model == CAMP_DRYDEN ? CAMP_DRYDEN_L_FT : CAMP_VON_KARMAN_L_FT) * ft;
    ok &= camp_number(x, v, "top", 0, CAMP_TURB_TOP_M * m_len, 0, 1e9, 0, &t->top);
    ok &= camp_number(x, v, "spacing", 0, CAMP_TURB_SPACING_M * m_len, 0, 1e9, 0, &t->spacing);
    ok &= camp_number(x, v, "components", 0, CAMP_TURB_COMPONENTS, 2, CAMP_TURB_MAX_COMPONENTS, 1,
                      &comps);
    if (ok && (!(t->spacing > 0) || !(t->top > t->spacing))) {
        size_t m = camp_push(x, "spacing");
        camp_issue(x, "must be > 0 and below top (%g), got %g", t->top, t->spacing);
        camp_pop(x, m);
        ok = 0;
    }
    s->count = (size_t)count;
    s->seed = (uint64_t)seed;
    t->n_comp = (size_t)comps;
    if (!ok || !c->base) return ok; /* the levels need a valid base */
    if (camp_turb_init(t, x->units) != FA_OK) {
        camp_issue(x, "the turbulence settings are inconsistent");
        return 0;
    }
    const fa_spec *bs = api_job_spec(c->base);
    const camp_wind *b = &c->base_wind;
    s->launch = bs->launch_altitude;
    s->z0 = b->n && b->alt[0] < s->launch ? b->alt[0] : s->launch;
    double ztop = s->launch + t->top;
    if (b->n && b->alt[b->n - 1] > ztop) ztop = b->alt[b->n - 1];
    double nl = ceil((ztop - s->z0) / t->spacing) + 1;
    if (nl > API_MAX_WIND_LEVELS) {
        size_t m = camp_push(x, "spacing");
        camp_issue(x, "gives %.0f levels from %g to %g, at most %d", nl, s->z0, ztop,
                   API_MAX_WIND_LEVELS);
        camp_pop(x, m);
        return 0;
    }
    s->n = (size_t)nl;
    s->dz = t->spacing;
    s->alt = malloc(s->n * sizeof *s->alt);
    if (!s->alt) {
        x->oom = 1;
        return 0;
    }
    for (size_t j = 0; j < s->n; j++) s->alt[j] = s->z0 + (double)j * s->dz;
    if (!base_on_levels(s, b)) {
        x->oom = 1;
        return 0;
    }
    return 1;
}

static size_t synth_count(const void *s) { return ((const synth_state *)s)->count; }

static int synth_item(const void *sp, const camp_campaign *c, size_t i, camp_wind *w,
                      camp_item_info *info)
{
    const synth_state *s = sp;
    memset(w, 0, sizeof *w);
    w->owned = 1;
    w->n = s->n;
    w->alt = malloc(s->n * sizeof *w->alt);
    w->u = malloc(s->n * sizeof *w->u);
    w->v = malloc(s->n * sizeof *w->v);
    if (s->base_head) w->head = malloc(s->n * sizeof *w->head);
    if (!w->alt || !w->u || !w->v || (s->base_head && !w->head)) {
        camp_wind_release(w);
        return FA_ENOMEM;
    }
    info->seed = camp_seed_mix(camp_seed_mix(c->seed, s->seed), (uint64_t)i);
    info->has_seed = 1;
    memcpy(w->alt, s->alt, s->n * sizeof *w->alt);
    camp_turb_field(&s->turb, info->seed, s->z0, s->n, s->dz, s->launch, w->u, w->v);
    for (size_t j = 0; j < s->n; j++) {
        if (s->base_u) {
            w->u[j] += s->base_u[j];
            w->v[j] += s->base_v[j];
        }
        if (w->head) w->head[j] = s->base_head[j];
    }
    snprintf(info->name, sizeof info->name, "%.40s-%zu", s->name, i);
    size_t k = strlen(info->source);
    snprintf(info->source + k, sizeof info->source - k, "[%zu]", i);
    return FA_OK;
}

const camp_source_type camp_source_synthetic = {"synthetic", synth_parse, synth_count,
                                                synth_item, synth_free};
