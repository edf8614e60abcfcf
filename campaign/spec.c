/* Campaign JSON (docs/campaign.md) -> camp_campaign, every problem named by its JSON path.
 * The base job spec is parsed once by the api layer (its problems are reported under
 * "base."); each member's engine spec is later a copy of it with the member's wind. */
#include "internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const camp_source_type *const source_types[] = {
    &camp_source_winds, &camp_source_soundings, &camp_source_igra, &camp_source_synthetic,
    &camp_source_design, &camp_source_pairs, NULL};
#define KINDS "winds, soundings, igra, synthetic, design, pairs"

void camp_free(camp_campaign **pp)
{
    if (!pp || !*pp) return;
    camp_campaign *c = *pp;
    for (size_t i = 0; i < c->n_src; i++)
        if (c->src[i].type) c->src[i].type->free(c->src[i].state);
    camp_wind_release(&c->base_wind);
    api_job_free(&c->base);
    free(c->name);
    free(c->az);
    free(c->keep);
    free(c);
    *pp = NULL;
}

size_t camp_member_count(const camp_campaign *c) { return c ? c->n_members : 0; }
const api_job *camp_base(const camp_campaign *c) { return c ? c->base : NULL; }

static void parse_base(camp_ctx *x, const cJSON *root, camp_campaign *c)
{
    const cJSON *b = cJSON_GetObjectItemCaseSensitive(root, "base");
    size_t m = camp_push(x, "base");
    if (!b) {
        camp_issue(x, "required member missing (the job spec of the vehicle, docs/spec.md)");
    } else if (!cJSON_IsObject(b)) {
        camp_issue(x, "must be a job spec object, got %s", camp_tname(b));
    } else {
        api_sb sb;
        api_sb_init(&sb);
        api_sb_cjson(&sb, b);
        api_issues sub;
        api_issues_init(&sub);
        int rc = sb.oom ? FA_ENOMEM : api_job_parse(sb.p, sb.n, &c->base, &sub);
        api_sb_free(&sb);
        for (size_t i = 0; i < sub.n; i++) {
            size_t mi = sub.items[i].path[0] ? camp_push(x, sub.items[i].path) : x->plen;
            camp_issue(x, "%s", sub.items[i].message);
            camp_pop(x, mi);
        }
        api_issues_free(&sub);
        if (rc == FA_ENOMEM) x->oom = 1;
        if (rc == FA_OK) {
            x->units = api_job_spec(c->base)->units;
            /* the base wind as the job spec read it (any of its forms: tables, csv, a
             * sounding file, an extension above its top), back in east/north components */
            const cJSON *w = cJSON_GetObjectItemCaseSensitive(b, "wind");
            const cJSON *fa = w ? cJSON_GetObjectItemCaseSensitive(w, "flight_azimuth") : NULL;
            if (cJSON_IsNumber(fa)) {
                c->base_azimuth = fa->valuedouble;
                c->base_has_azimuth = 1;
            }
            if (camp_wind_from_spec(api_job_spec(c->base), c->base_azimuth, &c->base_wind) !=
                FA_OK)
                x->oom = 1;
        }
    }
    camp_pop(x, m);
}

static void parse_azimuths(camp_ctx *x, const cJSON *root, camp_campaign *c)
{
    const cJSON *a = cJSON_GetObjectItemCaseSensitive(root, "azimuths");
    if (!a) {
        /* default: the base wind's flight azimuth (0 when it has none) */
        if ((c->az = malloc(sizeof *c->az))) {
            c->az[0] = c->base_azimuth;
            c->n_az = 1;
        } else {
            x->oom = 1;
        }
        return;
    }
    size_t m = camp_push(x, "azimuths");
    size_t n = cJSON_IsArray(a) ? (size_t)cJSON_GetArraySize(a) : 0;
    if (!cJSON_IsArray(a) || n < 1 || n > CAMP_MAX_AZIMUTHS) {
        camp_issue(x, "must be an array of 1 to %d flight azimuths (deg), got %s",
                   CAMP_MAX_AZIMUTHS, cJSON_IsArray(a) ? "an empty array" : camp_tname(a));
    } else if (!(c->az = malloc(n * sizeof *c->az))) {
        x->oom = 1;
    } else {
        int ok = 1;
        size_t i = 0;
        for (const cJSON *e = a->child; e; e = e->next, i++) {
            size_t mi = camp_pushi(x, i);
            if (!cJSON_IsNumber(e) || !isfinite(e->valuedouble)) {
                camp_issue(x, "must be a finite number (deg), got %s", camp_tname(e));
                ok = 0;
            } else {
                c->az[i] = e->valuedouble;
                for (size_t j = 0; j < i; j++)
                    if (c->az[j] == c->az[i]) {
                        camp_issue(x, "duplicate azimuth %.17g (also at index %zu)", c->az[i], j);
                        ok = 0;
                        break;
                    }
            }
            camp_pop(x, mi);
        }
        if (ok) c->n_az = n;
    }
    camp_pop(x, m);
}

static void parse_source(camp_ctx *x, const cJSON *e, camp_campaign *c)
{
    if (!cJSON_IsObject(e) || !e->child || e->child->next) {
        camp_issue(x, "must be an object with one member naming its kind (" KINDS "), got %s",
                   !cJSON_IsObject(e) ? camp_tname(e) : e->child ? "several" : "an empty object");
        return;
    }
    const camp_source_type *t = NULL;
    for (size_t i = 0; source_types[i] && !t; i++)
        if (strcmp(source_types[i]->kind, e->child->string) == 0) t = source_types[i];
    size_t m = camp_push(x, e->child->string);
    if (!t) {
        camp_issue(x, "unknown member kind (known: " KINDS ")");
    } else {
        camp_source *s = &c->src[c->n_src++];
        s->type = t;
        snprintf(s->path, sizeof s->path, "%.*s", (int)sizeof s->path - 1, x->path);
        if (t->parse(x, e->child, c, &s->state) && s->state) s->n_items = t->count(s->state);
        if (t == &camp_source_pairs) c->has_pairs = 1;
    }
    camp_pop(x, m);
}

static void parse_members(camp_ctx *x, const cJSON *root, camp_campaign *c)
{
    const cJSON *mem = cJSON_GetObjectItemCaseSensitive(root, "members");
    size_t m = camp_push(x, "members");
    if (!mem) {
        camp_issue(x, "required member missing");
    } else if (cJSON_IsObject(mem)) {
        parse_source(x, mem, c); /* a single source may stand alone */
    } else if (!cJSON_IsArray(mem) || cJSON_GetArraySize(mem) < 1 ||
               cJSON_GetArraySize(mem) > CAMP_MAX_SOURCES) {
        camp_issue(x, "must be a member source or an array of 1 to %d of them, got %s",
                   CAMP_MAX_SOURCES, camp_tname(mem));
    } else {
        size_t i = 0;
        for (const cJSON *e = mem->child; e; e = e->next, i++) {
            size_t mi = camp_pushi(x, i);
            parse_source(x, e, c);
            camp_pop(x, mi);
        }
    }
    camp_pop(x, m);
    double total = 0;
    for (size_t i = 0; i < c->n_src; i++) {
        c->src[i].first_item = c->n_items;
        c->n_items += c->src[i].n_items;
    }
    total = (double)c->n_items * (double)(c->n_az ? c->n_az : 1);
    if (total > CAMP_MAX_MEMBERS) {
        m = camp_push(x, "members");
        camp_issue(x, "gives %.0f members (items x azimuths), at most %d", total,
                   CAMP_MAX_MEMBERS);
        camp_pop(x, m);
    } else {
        c->n_members = c->n_items * c->n_az;
    }
}

/* A wind without direction flown at several azimuths would be the same flight each time. */
static void check_directions(camp_ctx *x, camp_campaign *c)
{
    if (c->n_az < 2) return;
    for (size_t s = 0; s < c->n_src; s++) {
        const camp_source *src = &c->src[s];
        if (!src->state || src->type == &camp_source_synthetic) continue;
        if (src->type == &camp_source_design && src->n_items) {
            camp_ctx at = *x;
            at.plen = 0;
            camp_push(&at, src->path);
            camp_issue(&at, "design winds are relative to the flight: fly them at one azimuth, "
                            "not %zu", c->n_az);
            x->n_issues = at.n_issues;
            continue;
        }
        for (size_t i = 0; i < src->n_items; i++) {
            camp_wind w;
            camp_item_info info;
            memset(&info, 0, sizeof info);
            snprintf(info.source, sizeof info.source, "%s", src->path);
            if (src->type->item(src->state, c, i, &w, &info) != FA_OK) continue;
            if (!camp_wind_directional(&w)) {
                camp_ctx at = *x; /* the item's own path */
                at.plen = 0;
                camp_push(&at, w.relative ? src->path : info.source);
                if (w.relative)
                    camp_issue(&at, "design winds are relative to the flight: fly them at one "
                                    "azimuth, not %zu", c->n_az);
                else
                    camp_issue(&at, "a headwind table has no direction: give speed and "
                                    "direction to fly it at the %zu azimuths", c->n_az);
                x->n_issues = at.n_issues;
                camp_wind_release(&w);
                if (w.relative || src->type == &camp_source_design) break;
            }
            camp_wind_release(&w);
        }
    }
}

/* The full equations fly the pitch plane only (docs/spec.md "model"): members whose wind has a
 * crosswind need model.pitch_only, as a job spec with a crosswind does. */
static void check_planes(camp_ctx *x, camp_campaign *c)
{
    if (!c->base) return;
    const fa_spec *s = api_job_spec(c->base);
    if (s->equations != FA_EQ_FULL || s->pitch_only) return;
    for (size_t k = 0; k < c->n_src; k++) {
        const camp_source *src = &c->src[k];
        int directional = src->type == &camp_source_synthetic || src->type == &camp_source_design ||
                          src->type == &camp_source_igra || src->type == &camp_source_soundings;
        for (size_t i = 0; !directional && src->state && i < src->n_items; i++) {
            camp_wind w;
            camp_item_info info;
            memset(&info, 0, sizeof info);
            if (src->type->item(src->state, c, i, &w, &info) == FA_OK)
                directional = w.speed || w.u;
            camp_wind_release(&w);
        }
        if (directional && src->n_items) {
            size_t m = camp_push(x, "base.model.equations");
            camp_issue(x, "the full equations fly the pitch plane only, and the winds of %s have "
                          "a crosswind: set model.pitch_only to fly them in the pitch plane",
                       src->path);
            camp_pop(x, m);
            return;
        }
    }
}

static int cmp_size(const void *a, const void *b)
{
    size_t x = *(const size_t *)a, y = *(const size_t *)b;
    return x < y ? -1 : x > y;
}

static void parse_outputs(camp_ctx *x, const cJSON *root, camp_campaign *c)
{
    static const char *const keys[] = {"worst", "flights", "bootstrap", NULL};
    const cJSON *o = cJSON_GetObjectItemCaseSensitive(root, "outputs");
    size_t m = camp_push(x, "outputs");
    double worst = CAMP_DEFAULT_WORST, boot = CAMP_DEFAULT_BOOTSTRAP;
    if (o && !cJSON_IsObject(o)) {
        camp_issue(x, "must be an object, got %s", camp_tname(o));
        o = NULL;
    }
    if (o) camp_check_keys(x, o, keys);
    camp_number(x, o, "worst", 0, CAMP_DEFAULT_WORST, 0, CAMP_MAX_WORST, 1, &worst);
    camp_number(x, o, "bootstrap", 0, CAMP_DEFAULT_BOOTSTRAP, 0, CAMP_MAX_BOOTSTRAP, 1, &boot);
    c->worst = (size_t)worst;
    c->bootstrap = (size_t)boot;
    const cJSON *f = o ? cJSON_GetObjectItemCaseSensitive(o, "flights") : NULL;
    if (f) {
        size_t mf = camp_push(x, "flights");
        size_t n = cJSON_IsArray(f) ? (size_t)cJSON_GetArraySize(f) : 0;
        if (!cJSON_IsArray(f) || n > CAMP_MAX_KEEP) {
            camp_issue(x, "must be an array of at most %d member indices, got %s", CAMP_MAX_KEEP,
                       camp_tname(f));
        } else if (n && !(c->keep = malloc(n * sizeof *c->keep))) {
            x->oom = 1;
        } else {
            size_t i = 0;
            for (const cJSON *e = f->child; e; e = e->next, i++) {
                size_t mi = camp_pushi(x, i);
                double v = cJSON_IsNumber(e) ? e->valuedouble : -1;
                if (!(v >= 0 && v == floor(v) && v < (double)c->n_members))
                    camp_issue(x, "must be a member index 0..%zu, got %s%.17g",
                               c->n_members ? c->n_members - 1 : 0,
                               cJSON_IsNumber(e) ? "" : camp_tname(e),
                               cJSON_IsNumber(e) ? v : 0.0);
                else
                    c->keep[c->n_keep++] = (size_t)v;
                camp_pop(x, mi);
            }
            qsort(c->keep, c->n_keep, sizeof *c->keep, cmp_size);
            size_t k = 0; /* repeated indices: kept once */
            for (i = 0; i < c->n_keep; i++)
                if (!k || c->keep[k - 1] != c->keep[i]) c->keep[k++] = c->keep[i];
            c->n_keep = k;
        }
        camp_pop(x, mf);
    }
    camp_pop(x, m);
}

int camp_parse(const char *json, size_t len, camp_campaign **out, api_issues *issues)
{
    static const char *const keys[] = {"name", "base", "members", "azimuths", "seed", "outputs",
                                       NULL};
    *out = NULL;
    api_issues local;
    api_issues_init(&local);
    api_issues *is = issues ? issues : &local;
    size_t n0 = is->n;
    cJSON *root = api_json_parse(json, len, is);
    if (!root) {
        api_issues_free(&local);
        return FA_ESPEC;
    }
    camp_campaign *c = calloc(1, sizeof *c);
    if (!c) {
        cJSON_Delete(root);
        api_issues_free(&local);
        return FA_ENOMEM;
    }
    camp_ctx x;
    memset(&x, 0, sizeof x);
    x.is = is;
    if (!cJSON_IsObject(root)) {
        camp_issue(&x, "the campaign must be a JSON object, got %s", camp_tname(root));
    } else {
        camp_check_keys(&x, root, keys);
        const cJSON *nm = cJSON_GetObjectItemCaseSensitive(root, "name");
        if (nm && (!cJSON_IsString(nm) || !nm->valuestring)) {
            size_t m = camp_push(&x, "name");
            camp_issue(&x, "must be a string, got %s", camp_tname(nm));
            camp_pop(&x, m);
        }
        c->name = strdup(nm && cJSON_IsString(nm) && nm->valuestring ? nm->valuestring : "");
        if (!c->name) x.oom = 1;
        double seed = 0;
        camp_number(&x, root, "seed", 0, 0, 0, 9007199254740991.0, 1, &seed);
        c->seed = (uint64_t)seed;
        parse_base(&x, root, c);
        parse_azimuths(&x, root, c);
        parse_members(&x, root, c);
        check_directions(&x, c);
        check_planes(&x, c);
        parse_outputs(&x, root, c);
        if (c->n_members == 0 && x.n_issues == 0) {
            size_t m = camp_push(&x, "members");
            camp_issue(&x, "gives no member");
            camp_pop(&x, m);
        }
        api_sb sb;
        api_sb_init(&sb);
        api_sb_cjson(&sb, root);
        if (sb.oom) x.oom = 1;
        else api_sha256_hex(sb.p, sb.n, c->hash);
        api_sb_free(&sb);
    }
    cJSON_Delete(root);
    int rc = x.oom ? FA_ENOMEM : is->n > n0 ? FA_ESPEC : FA_OK;
    api_issues_free(&local);
    if (rc != FA_OK) {
        camp_free(&c);
        return rc;
    }
    *out = c;
    return FA_OK;
}

int camp_member_wind(const camp_campaign *c, size_t m, camp_wind *w, camp_item_info *info,
                     double *azimuth_deg)
{
    if (m >= c->n_members) return FA_EINVAL;
    size_t item = m / c->n_az, s = 0;
    while (s + 1 < c->n_src && item >= c->src[s + 1].first_item) s++;
    memset(info, 0, sizeof *info);
    info->pair = -1;
    snprintf(info->source, sizeof info->source, "%s", c->src[s].path);
    *azimuth_deg = c->az[m % c->n_az];
    int rc = c->src[s].type->item(c->src[s].state, c, item - c->src[s].first_item, w, info);
    if (info->pair >= 0) {
        /* pairs are numbered through the campaign: (item of the first profile) x azimuths
         * + azimuth index identifies a pair flown at one azimuth */
        info->pair = (long)(((item - (size_t)info->pair_role) * c->n_az) + m % c->n_az);
    }
    return rc;
}

char *camp_member_spec_json(const camp_campaign *c, size_t index)
{
    if (!c || index >= c->n_members) return NULL;
    camp_wind w;
    camp_item_info info;
    double az;
    if (camp_member_wind(c, index, &w, &info, &az) != FA_OK) return NULL;
    const char *base = api_job_spec_json(c->base);
    cJSON *root = base ? cJSON_Parse(base) : NULL;
    double *buf = malloc((w.n ? 4 * w.n : 1) * sizeof *buf);
    char *out = NULL;
    if (root && buf) {
        double *head = buf, *cross = buf + w.n, *speed = buf + 2 * w.n, *dir = buf + 3 * w.n;
        int both = camp_wind_flown(&w, az, speed, dir, head, cross);
        cJSON *wind = cJSON_CreateObject();
        cJSON *outputs = cJSON_GetObjectItemCaseSensitive(root, "outputs");
        int ok = wind && cJSON_AddItemToObject(wind, "altitude",
                                               cJSON_CreateDoubleArray(w.alt, (int)w.n));
        if (ok && both) /* as flown: speed and direction, the flight azimuth (0: relative) */
            ok = cJSON_AddItemToObject(wind, "speed", cJSON_CreateDoubleArray(speed, (int)w.n)) &&
                 cJSON_AddItemToObject(wind, "direction", cJSON_CreateDoubleArray(dir, (int)w.n)) &&
                 cJSON_AddNumberToObject(wind, "flight_azimuth", w.relative ? 0 : az);
        else if (ok)
            ok = cJSON_AddItemToObject(wind, "headwind", cJSON_CreateDoubleArray(head, (int)w.n));
        if (ok) {
            cJSON_DeleteItemFromObjectCaseSensitive(root, "wind");
            cJSON_AddItemToObject(root, "wind", wind);
            wind = NULL;
            if (outputs) cJSON_ReplaceItemInObjectCaseSensitive(outputs, "compare_rigid",
                                                                cJSON_CreateFalse());
            api_sb b;
            api_sb_init(&b);
            api_sb_cjson(&b, root);
            out = api_sb_take(&b);
        }
        cJSON_Delete(wind);
    }
    cJSON_Delete(root);
    free(buf);
    camp_wind_release(&w);
    return out;
}

/* The widest number the writers print and its comma (as api_result_size_bound counts). */
#define CAMP_NUMBER_BYTES 25.0
/* A member row's names, labels and fixed members: below this. */
#define CAMP_ROW_FIXED_BYTES 1024.0

double camp_result_size_bound(const camp_campaign *c, const char **path)
{
    const fa_spec *bs = api_job_spec(c->base);
    double n_st = (double)bs->n_stations, n = (double)c->n_members;
    /* a row: peak, time and margin per station; the statistics: the exceedance curve (value
     * and probability) of the peak and of the margin per station */
    double rows = n * (CAMP_ROW_FIXED_BYTES + n_st * (3 + 4) * CAMP_NUMBER_BYTES);
    double flight = api_result_size_bound(bs, 0, NULL);
    double worst = (double)c->worst * flight, asked = (double)c->n_keep * flight;
    /* the envelope along the body and the statistics' fixed parts */
    double fixed = 65536.0 + 8.0 * (double)(bs->n_elements + 1) * CAMP_NUMBER_BYTES;
    if (path)
        *path = rows >= worst && rows >= asked ? "members"
                : worst >= asked               ? "outputs.worst"
                                               : "outputs.flights";
    return rows + worst + asked + fixed;
}

/* The example flight's spec with the example campaign's integrator (CAMP_EXAMPLE_METHOD). */
static char *example_base(void)
{
    char *text = api_example_spec(NULL);
    cJSON *root = text ? cJSON_Parse(text) : NULL;
    free(text);
    cJSON *in = cJSON_GetObjectItemCaseSensitive(root, "integration");
    char *out = NULL;
    if (in && cJSON_ReplaceItemInObjectCaseSensitive(in, "method",
                                                     cJSON_CreateString(CAMP_EXAMPLE_METHOD)))
        out = cJSON_Print(root);
    cJSON_Delete(root);
    return out;
}

char *camp_example_json(void)
{
    char *base = example_base();
    if (!base) return NULL;
    api_sb b;
    api_sb_init(&b);
    api_sb_puts(&b, "{\"name\": \"example: 20 turbulence realisations at two azimuths\",\n"
                    " \"seed\": 1,\n \"azimuths\": [90, 100],\n"
                    " \"members\": {\"synthetic\": {\"count\": 20, \"seed\": 1}},\n"
                    " \"outputs\": {\"worst\": 3, \"bootstrap\": 1000},\n"
                    " \"base\": ");
    api_sb_puts(&b, base);
    api_sb_puts(&b, "}\n");
    free(base);
    return api_sb_take(&b);
}
