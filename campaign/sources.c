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
    if (out != def) snprintf(out, CAMP_NAME_MAX, "%s", def);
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
    if (cJSON_IsObject(v) && (cJSON_GetObjectItemCaseSensitive(v, "directory") ||
                              cJSON_GetObjectItemCaseSensitive(v, "files"))) {
        /* the command line reads them into texts before the campaign is parsed */
        camp_issue(x, "a directory or a list of files is read by `flexascent campaign` "
                      "only; give the files' texts here ([{\"name\", \"text\"}, ...])");
        return NULL;
    }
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
                ok &= camp_wind_parse(x, w, c, &s->winds[i]);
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
                    ok &= camp_wind_parse(x, w, c, &s->winds[2 * i + (size_t)r]);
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

/* ---- soundings: sounding files in any format of the wind library ------------------------- */
/* Default name of a sounding: its station and nominal time as the file gives them. */
static void sounding_name(const wind_profile *p, size_t i, char out[CAMP_NAME_MAX])
{
    if (p->station[0] && p->year > 0 && p->year < 10000) {
        char t[96];
        snprintf(t, sizeof t, "%.24s %04d-%02d-%02d %02dZ", p->station, p->year,
                 (p->month % 100 + 100) % 100, (p->day % 100 + 100) % 100,
                 (p->hour % 100 + 100) % 100);
        snprintf(out, CAMP_NAME_MAX, "%.*s", CAMP_NAME_MAX - 1, t);
    } else
        snprintf(out, CAMP_NAME_MAX, "sounding%zu", i + 1);
}

static int soundings_parse(camp_ctx *x, const cJSON *v, const camp_campaign *c, void **state)
{
    static const char *const keys[] = {"name", "text", "format", "index", NULL};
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
    *state = s;
    int ok = 1;
    size_t i = 0;
    for (const cJSON *e = v->child; e; e = e->next, i++) {
        size_t m = camp_pushi(x, i);
        const cJSON *text = cJSON_IsString(e) ? e : cJSON_GetObjectItemCaseSensitive(e, "text");
        wind_read_opts ro;
        wind_read_opts_init(&ro);
        if (cJSON_IsObject(e)) {
            camp_check_keys(x, e, keys);
            const cJSON *f = cJSON_GetObjectItemCaseSensitive(e, "format");
            if (f) {
                size_t mf = camp_push(x, "format");
                wind_error we;
                if (!cJSON_IsString(f) || wind_format_parse(f->valuestring, &ro.format, &we)) {
                    camp_issue(x, "must be auto, csv, uwyo, esc, sharppy or igra");
                    ok = 0;
                }
                camp_pop(x, mf);
            }
            double idx = 0;
            ok &= camp_number(x, e, "index", 0, 0, 1, 1e9, 1, &idx);
            ro.index = (size_t)idx;
        } else if (!cJSON_IsString(e)) {
            camp_issue(x, "must be a sounding's text or {\"name\", \"text\", \"format\", \"index\"}, "
                          "got %s", camp_tname(e));
            ok = 0;
            camp_pop(x, m);
            continue;
        }
        size_t mt = cJSON_IsObject(e) ? camp_push(x, "text") : x->plen;
        wind_profile *p = NULL;
        if (!text) {
            camp_issue(x, "required member missing");
            ok = 0;
        } else if (camp_wind_sounding(x, text, &ro, &s->winds[i], &p)) {
            sounding_name(p, i, s->names[i]);
            wind_profile_free(&p);
        } else {
            ok = 0;
        }
        camp_pop(x, mt);
        if (cJSON_IsObject(e)) name_member(x, e, s->names[i], s->names[i]);
        camp_pop(x, m);
    }
    return ok;
}

const camp_source_type camp_source_soundings = {"soundings", soundings_parse, winds_count,
                                                winds_item, winds_free};

/* ---- igra: every sounding of an IGRA v2 station file, filtered by year, month, hour -------- */
static int igra_parse(camp_ctx *x, const cJSON *v, const camp_campaign *c, void **state)
{
    static const char *const keys[] = {"text", "year", "month", "hour", NULL};
    (void)c;
    if (!cJSON_IsObject(v)) {
        camp_issue(x, "must be an object {\"text\", \"year\", \"month\", \"hour\"}, got %s",
                   camp_tname(v));
        return 0;
    }
    camp_check_keys(x, v, keys);
    wind_read_opts ro;
    wind_read_opts_init(&ro);
    ro.format = WIND_FORMAT_IGRA;
    double year = 0, month = 0, hour = -1;
    int ok = camp_number(x, v, "year", 0, 0, 0, 9999, 1, &year);
    ok &= camp_number(x, v, "month", 0, 0, 0, 12, 1, &month);
    ok &= camp_number(x, v, "hour", 0, -1, -1, 23, 1, &hour);
    ro.year = (int)year;
    ro.month = (int)month;
    ro.hour = (int)hour;
    const cJSON *text = cJSON_GetObjectItemCaseSensitive(v, "text");
    size_t m = camp_push(x, "text");
    if (!cJSON_IsString(text) || !text->valuestring) {
        camp_issue(x, text ? "must be the text of an IGRA v2 station file, got %s"
                   : cJSON_GetObjectItemCaseSensitive(v, "file")
                       ? "required member missing%s (a \"file\" is read by `flexascent "
                         "campaign` only: give its text here)"
                       : "required member missing%s", text ? camp_tname(text) : "");
        ok = 0;
    }
    camp_pop(x, m);
    if (!ok) return 0;
    wind_reader *rd = NULL;
    wind_error e;
    memset(&e, 0, sizeof e);
    m = camp_push(x, "text");
    int rc = wind_reader_open(text->valuestring, strlen(text->valuestring), &ro, &rd, &e);
    size_t cap = rc == WIND_OK ? wind_reader_count(rd) : 0;
    if (rc == WIND_OK && cap == 0)
        camp_issue(x, "no sounding of the file matches year %d, month %d, hour %d (0 and -1: any)",
                   ro.year, ro.month, ro.hour);
    else if (rc != WIND_OK)
        camp_issue(x, "%s%s", e.message[0] ? "" : wind_strerror(rc), e.message);
    winds_state *s = cap ? calloc(1, sizeof *s) : NULL;
    if (s) {
        s->winds = calloc(cap, sizeof *s->winds);
        s->names = calloc(cap, sizeof *s->names);
    }
    if (cap && (!s || !s->winds || !s->names)) x->oom = 1;
    *state = s;
    /* soundings with fewer than 2 usable wind levels are skipped (WIND_ETOOFEW) */
    while (s && s->winds && s->names && !x->oom && s->n < cap) {
        wind_profile *p = NULL;
        rc = wind_reader_next(rd, &p, &e);
        if (rc == WIND_OK) {
            if (camp_wind_from_profile(p, x->units, &s->winds[s->n]) != FA_OK) x->oom = 1;
            else sounding_name(p, s->n, s->names[s->n]), s->n++;
        } else if (rc != WIND_ETOOFEW) {
            if (rc != WIND_END) camp_issue(x, "%s", e.message[0] ? e.message : wind_strerror(rc));
            wind_profile_free(&p);
            break;
        }
        wind_profile_free(&p);
    }
    if (s && s->n == 0 && cap)
        camp_issue(x, "none of the %zu matching soundings has 2 usable wind levels", cap);
    camp_pop(x, m);
    wind_reader_free(&rd);
    return s && s->n > 0 && !x->oom && x->is->n == 0 ? 1 : s && s->n > 0;
}

const camp_source_type camp_source_igra = {"igra", igra_parse, winds_count, winds_item,
                                           winds_free};

/* ---- design: NASA synthetic profile x gust wavelength x direction (WINDS.md §4) ------------ */
typedef struct {
    wind_nasa_params base;      /* SI; ref_altitude, gust_wavelength, direction per case */
    size_t n_alt, n_len, n_dir;
    double *alt, *len, *dir;    /* spec units (altitudes, wavelengths) and deg */
    double to_m;                /* m per spec length */
    char name[CAMP_NAME_MAX];
} design_state;

static void design_free(void *sp)
{
    design_state *s = sp;
    if (!s) return;
    free(s->alt);
    free(s->len);
    free(s->dir);
    free(s);
}

/* o[key]: 1..CAMP_MAX_DESIGN finite numbers (> 0 when pos), or def when absent. */
static int design_list(camp_ctx *x, const cJSON *o, const char *key, int pos, const double *def,
                       size_t ndef, double **out, size_t *n)
{
    const cJSON *a = cJSON_GetObjectItemCaseSensitive(o, key);
    size_t m = camp_push(x, key);
    int ok = 1;
    size_t k = a ? (size_t)cJSON_GetArraySize(a) : ndef;
    if (a && (!cJSON_IsArray(a) || k < 1 || k > CAMP_MAX_DESIGN)) {
        camp_issue(x, "must be an array of 1 to %d numbers, got %s", CAMP_MAX_DESIGN,
                   camp_tname(a));
        camp_pop(x, m);
        return 0;
    }
    if (!(*out = malloc((k ? k : 1) * sizeof **out))) {
        x->oom = 1;
        camp_pop(x, m);
        return 0;
    }
    *n = k;
    size_t i = 0;
    for (const cJSON *c = a ? a->child : NULL; c; c = c->next, i++) {
        size_t mi = camp_pushi(x, i);
        if (!cJSON_IsNumber(c) || !isfinite(c->valuedouble) || (pos && !(c->valuedouble > 0))) {
            camp_issue(x, "must be a finite number%s", pos ? " > 0" : "");
            ok = 0;
        } else {
            (*out)[i] = c->valuedouble;
        }
        camp_pop(x, mi);
    }
    if (!a) memcpy(*out, def, ndef * sizeof *def);
    camp_pop(x, m);
    return ok;
}

static int design_parse(camp_ctx *x, const cJSON *v, const camp_campaign *c, void **state)
{
    static const char *const keys[] = {"name", "ref_altitudes", "wavelengths", "directions",
                                       "ref_speed", "gust_amplitude", "shear_1km", NULL};
    static const double dirs[4] = {0, 180, 90, 270}; /* head-, tail-, crosswind from each side */
    (void)c;
    if (!cJSON_IsObject(v)) {
        camp_issue(x, "must be an object {\"ref_altitudes\", \"wavelengths\", \"directions\", ...}, "
                      "got %s", camp_tname(v));
        return 0;
    }
    design_state *s = calloc(1, sizeof *s);
    if (!s) {
        x->oom = 1;
        return 0;
    }
    *state = s;
    camp_check_keys(x, v, keys);
    name_member(x, v, "design", s->name);
    s->to_m = x->units == FA_UNITS_SI ? 1 : FA_FT;
    wind_nasa_init(&s->base);
    double alt_def[7], len_def[4] = {60, 100, 200, 300};
    for (int i = 0; i < 7; i++) alt_def[i] = (9000.0 + 1000.0 * i) / s->to_m; /* 9..15 km */
    for (int i = 0; i < 4; i++) len_def[i] /= s->to_m;
    int ok = design_list(x, v, "ref_altitudes", 1, alt_def, 7, &s->alt, &s->n_alt);
    ok &= design_list(x, v, "wavelengths", 1, len_def, 4, &s->len, &s->n_len);
    ok &= design_list(x, v, "directions", 0, dirs, 4, &s->dir, &s->n_dir);
    double spd = s->to_m; /* m/s per spec speed */
    double rs = s->base.ref_speed / spd, ga = s->base.gust_amplitude / spd,
           sh = s->base.shear_1km / spd;
    ok &= camp_number(x, v, "ref_speed", 0, rs, 0, 1e4, 0, &rs);
    ok &= camp_number(x, v, "gust_amplitude", 0, ga, -1e4, 1e4, 0, &ga);
    ok &= camp_number(x, v, "shear_1km", 0, sh, 0, 1e4, 0, &sh);
    s->base.ref_speed = rs * spd;
    s->base.gust_amplitude = ga * spd;
    s->base.shear_1km = sh * spd;
    double cases = (double)s->n_alt * (double)s->n_len * (double)s->n_dir;
    if (ok && cases > CAMP_MAX_DESIGN) {
        camp_issue(x, "gives %.0f cases, at most %d", cases, CAMP_MAX_DESIGN);
        ok = 0;
    }
    for (size_t i = 0; ok && i < s->n_alt; i++) { /* every case valid, or the first bad named */
        wind_nasa_params p = s->base;
        p.ref_altitude = s->alt[i] * s->to_m;
        p.gust_wavelength = s->len[0] * s->to_m;
        wind_error e;
        if (wind_nasa_validate(&p, &e) != WIND_OK) {
            size_t m = camp_push(x, "ref_altitudes");
            camp_pushi(x, i);
            camp_issue(x, "%s", e.message);
            camp_pop(x, m);
            ok = 0;
        }
    }
    return ok;
}

static size_t design_count(const void *sp)
{
    const design_state *s = sp;
    return s->n_alt * s->n_len * s->n_dir;
}

static int design_item(const void *sp, const camp_campaign *c, size_t i, camp_wind *w,
                       camp_item_info *info)
{
    const design_state *s = sp;
    size_t id = i % s->n_dir, il = (i / s->n_dir) % s->n_len, ia = i / (s->n_dir * s->n_len);
    wind_nasa_params p = s->base;
    p.ref_altitude = s->alt[ia] * s->to_m;
    p.gust_wavelength = s->len[il] * s->to_m;
    p.direction = s->dir[id]; /* relative to the flight: 0 = headwind */
    wind_profile *prof = NULL;
    wind_error e;
    int rc = wind_nasa_profile(&p, &prof, &e);
    if (rc != WIND_OK) return rc == WIND_ENOMEM ? FA_ENOMEM : FA_EINVAL;
    rc = camp_wind_from_profile(prof, api_job_spec(c->base)->units, w);
    wind_profile_free(&prof);
    w->relative = 1;
    snprintf(info->name, sizeof info->name, "%.20s H%g L%g D%g", s->name, s->alt[ia],
             s->len[il], s->dir[id]);
    size_t k = strlen(info->source);
    snprintf(info->source + k, sizeof info->source - k, "[%zu]", i);
    return rc;
}

const camp_source_type camp_source_design = {"design", design_parse, design_count, design_item,
                                             design_free};

/* ---- synthetic: turbulence realisations of the wind library on the base wind ---------------- */
typedef struct {
    size_t count;
    uint64_t seed;
    char name[CAMP_NAME_MAX];
    wind_turb_params turb;   /* SI; the seed is set per item */
    double *base_u, *base_v; /* the base's directional wind at its levels (spec units), or NULL */
} synth_state;

static void synth_free(void *sp)
{
    synth_state *s = sp;
    if (!s) return;
    free(s->base_u);
    free(s->base_v);
    free(s);
}

static int synth_parse(camp_ctx *x, const cJSON *v, const camp_campaign *c, void **state)
{
    static const char *const keys[] = {"count", "seed", "name", "model", "poe", "sigma",
                                       "scale_length", "top", "spacing", NULL};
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
    double to_m = x->units == FA_UNITS_SI ? 1 : FA_FT; /* m per spec length */
    double count = 0, seed = 0;
    int ok = camp_number(x, v, "count", 1, 0, 1, CAMP_MAX_SYNTHETIC, 1, &count);
    ok &= camp_number(x, v, "seed", 0, 0, 0, 9007199254740991.0, 1, &seed);
    name_member(x, v, "synthetic", s->name);
    wind_turb_params *t = &s->turb;
    wind_turb_init(t);
    const cJSON *mo = cJSON_GetObjectItemCaseSensitive(v, "model");
    if (mo) {
        size_t m = camp_push(x, "model");
        if (cJSON_IsString(mo) && strcmp(mo->valuestring, "dryden") == 0) t->model = WIND_TURB_DRYDEN;
        else if (cJSON_IsString(mo) && strcmp(mo->valuestring, "von_karman") == 0)
            t->model = WIND_TURB_VON_KARMAN;
        else {
            camp_issue(x, "must be \"dryden\" or \"von_karman\"");
            ok = 0;
        }
        camp_pop(x, m);
    }
    if (cJSON_HasObjectItem(v, "poe") && cJSON_HasObjectItem(v, "sigma")) {
        size_t m = camp_push(x, "sigma");
        camp_issue(x, "give \"poe\" (the MIL-F-8785C sigma table) or a constant \"sigma\", not both");
        camp_pop(x, m);
        ok = 0;
    }
    double sigma = 0, L = 0, top = CAMP_TURB_TOP_M / to_m, dz = CAMP_TURB_SPACING_M / to_m;
    ok &= camp_number(x, v, "poe", 0, t->poe, 1e-6, 1e-2, 0, &t->poe);
    ok &= camp_number(x, v, "sigma", 0, 0, 0, 1e4, 0, &sigma);
    ok &= camp_number(x, v, "scale_length", 0, 0, 0, 1e9, 0, &L);
    ok &= camp_number(x, v, "top", 0, top, 0, 1e9, 0, &top);
    ok &= camp_number(x, v, "spacing", 0, dz, 0, 1e9, 0, &dz);
    static const char *const pos[] = {"sigma", "scale_length", "spacing", "top"};
    const double vals[] = {sigma, L, dz, top};
    for (int i = 0; i < 4; i++)
        if (ok && cJSON_HasObjectItem(v, pos[i]) && !(vals[i] > 0)) {
            size_t m = camp_push(x, pos[i]);
            camp_issue(x, "must be > 0, got %g", vals[i]);
            camp_pop(x, m);
            ok = 0;
        }
    s->count = (size_t)count;
    s->seed = (uint64_t)seed;
    t->sigma = sigma * to_m;
    t->scale_length = L * to_m;
    /* defaults exactly in metres (a US spec's ft value times 0.3048 is off by an ulp) */
    t->step = cJSON_HasObjectItem(v, "spacing") ? dz * to_m : CAMP_TURB_SPACING_M;
    double top_m = cJSON_HasObjectItem(v, "top") ? top * to_m : CAMP_TURB_TOP_M;
    if (!ok || !c->base) return ok; /* the field's extent needs a valid base */
    const fa_spec *bs = api_job_spec(c->base);
    const camp_wind *b = &c->base_wind;
    double z0 = b->n && b->alt[0] < bs->launch_altitude ? b->alt[0] : bs->launch_altitude;
    t->bottom = z0 * to_m;
    t->top = bs->launch_altitude * to_m + top_m;
    if (b->n && b->alt[b->n - 1] * to_m > t->top) t->top = b->alt[b->n - 1] * to_m;
    wind_error e;
    if (wind_turb_validate(t, &e) != WIND_OK) {
        camp_issue(x, "%s", e.message);
        return 0;
    }
    if (b->speed || b->u) { /* the base's (u, v): interpolated linearly */
        s->base_u = malloc(b->n * sizeof *s->base_u);
        s->base_v = malloc(b->n * sizeof *s->base_v);
        if (!s->base_u || !s->base_v) {
            x->oom = 1;
            return 0;
        }
        for (size_t i = 0; i < b->n; i++) {
            s->base_u[i] = b->u ? b->u[i] : -b->speed[i] * sin(b->dir[i] * FA_DEG);
            s->base_v[i] = b->u ? b->v[i] : -b->speed[i] * cos(b->dir[i] * FA_DEG);
        }
    }
    return 1;
}

static size_t synth_count(const void *s) { return ((const synth_state *)s)->count; }

static int synth_item(const void *sp, const camp_campaign *c, size_t i, camp_wind *w,
                      camp_item_info *info)
{
    const synth_state *s = sp;
    info->seed = camp_seed_mix(camp_seed_mix(c->seed, s->seed), (uint64_t)i);
    info->has_seed = 1;
    wind_turb_params t = s->turb;
    t.seed = info->seed;
    wind_profile *prof = NULL;
    wind_error e;
    int rc = wind_turbulence(&t, &prof, &e);
    if (rc != WIND_OK) return rc == WIND_ENOMEM ? FA_ENOMEM : FA_EINVAL;
    fa_units u = api_job_spec(c->base)->units;
    rc = camp_wind_from_profile(prof, u, w);
    wind_profile_free(&prof);
    const camp_wind *b = &c->base_wind;
    if (rc == FA_OK && b->head && !(w->head = malloc(w->n * sizeof *w->head))) rc = FA_ENOMEM;
    if (rc != FA_OK) {
        camp_wind_release(w);
        return rc;
    }
    /* the base wind on the field's levels, linear in (u, v) as the engine interpolates */
    size_t h1 = 0, h2 = 0, h3 = 0;
    fa_table th = {b->n, b->alt, b->head}, tu = {b->n, b->alt, s->base_u},
             tv = {b->n, b->alt, s->base_v};
    for (size_t j = 0; j < w->n && b->n; j++) {
        if (b->head) w->head[j] = fa_table_eval(&th, w->alt[j], &h1);
        if (s->base_u) {
            w->u[j] += fa_table_eval(&tu, w->alt[j], &h2);
            w->v[j] += fa_table_eval(&tv, w->alt[j], &h3);
        }
    }
    snprintf(info->name, sizeof info->name, "%.40s-%zu", s->name, i);
    size_t k = strlen(info->source);
    snprintf(info->source + k, sizeof info->source - k, "[%zu]", i);
    return FA_OK;
}

const camp_source_type camp_source_synthetic = {"synthetic", synth_parse, synth_count,
                                                synth_item, synth_free};
