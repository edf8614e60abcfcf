/* The campaign document: member rows, the design envelope, the kept flights; written as JSON
 * (docs/campaign.md), read back, and merged from shards.  Every number is written in the
 * shortest text that reads back to the same double, so a document read back and written
 * again is the same bytes, and a merged document equals the one-process document. */
#include "internal.h"

#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

camp_doc *camp_doc_alloc(size_t n_rows, size_t n_st, size_t n_env)
{
    camp_doc *d = calloc(1, sizeof *d);
    if (!d) return NULL;
    d->n_rows = n_rows;
    d->n_st = n_st;
    d->shard_count = 1;
    d->rows = calloc(n_rows ? n_rows : 1, sizeof *d->rows);
    d->stations = calloc(n_st ? n_st : 1, sizeof *d->stations);
    size_t cells = n_rows && n_st ? n_rows * n_st : 1;
    d->peak = calloc(cells, sizeof *d->peak);
    d->peak_time = calloc(cells, sizeof *d->peak_time);
    if (n_env) {
        d->n_env = n_env;
        d->env_station = calloc(n_env, sizeof *d->env_station);
        d->env_max = calloc(n_env, sizeof *d->env_max);
        d->env_min = calloc(n_env, sizeof *d->env_min);
        d->env_imax = calloc(n_env, sizeof *d->env_imax);
        d->env_imin = calloc(n_env, sizeof *d->env_imin);
        d->env_res = calloc(n_env, sizeof *d->env_res);
        d->env_ires = calloc(n_env, sizeof *d->env_ires);
    }
    if (!d->rows || !d->stations || !d->peak || !d->peak_time ||
        (n_env && (!d->env_station || !d->env_max || !d->env_min || !d->env_imax ||
                   !d->env_imin || !d->env_res || !d->env_ires))) {
        camp_doc_free(&d);
        return NULL;
    }
    for (size_t i = 0; i < n_rows; i++) {
        d->rows[i].pair = -1;
        d->rows[i].controlling_station = d->rows[i].min_margin = NAN;
    }
    return d;
}

void camp_doc_free(camp_doc **pp)
{
    if (!pp || !*pp) return;
    camp_doc *d = *pp;
    for (size_t i = 0; d->rows && i < d->n_rows; i++) {
        free(d->rows[i].name);
        free(d->rows[i].source);
        free(d->rows[i].reason);
    }
    for (size_t i = 0; i < d->n_flights; i++) free(d->flights[i].json);
    free(d->flights);
    free(d->rows);
    free(d->peak);
    free(d->peak_time);
    free(d->margin);
    free(d->stations);
    free(d->allow_moment);
    free(d->env_station);
    free(d->env_max);
    free(d->env_min);
    free(d->env_imax);
    free(d->env_imin);
    free(d->env_res);
    free(d->env_ires);
    free(d->keep);
    free(d->name);
    free(d);
    *pp = NULL;
}

size_t camp_doc_rows(const camp_doc *d) { return d ? d->n_rows : 0; }
size_t camp_doc_members(const camp_doc *d) { return d ? d->n_members : 0; }

char *camp_json_normalise(const char *text, size_t len)
{
    cJSON *t = cJSON_ParseWithLengthOpts(text, len, NULL, 0);
    if (!t) return NULL;
    api_sb b;
    api_sb_init(&b);
    api_sb_cjson(&b, t);
    cJSON_Delete(t);
    return api_sb_take(&b);
}

/* ---- writing ------------------------------------------------------------------------------- */
static void key(api_sb *b, const char *k)
{
    api_sb_str(b, k);
    api_sb_putc(b, ':');
}

static void num_array(api_sb *b, const double *v, size_t n, size_t stride)
{
    api_sb_putc(b, '[');
    for (size_t i = 0; i < n; i++) {
        if (i) api_sb_putc(b, ',');
        api_sb_num(b, v[i * stride]);
    }
    api_sb_putc(b, ']');
}

static void value_time(api_sb *b, const char *k, double v, double t)
{
    api_sb_putc(b, ',');
    key(b, k);
    api_sb_puts(b, "{\"value\":");
    api_sb_num(b, v);
    api_sb_puts(b, ",\"time\":");
    api_sb_num(b, t);
    api_sb_putc(b, '}');
}

static const char *status_name(int st)
{
    return st == FA_OK || st == FA_REACHED_END ? "successful"
           : st == FA_CANCELLED               ? "cancelled"
                                              : "failed";
}

static void write_row(api_sb *b, const camp_doc *d, size_t r)
{
    const camp_row *w = &d->rows[r];
    api_sb_printf(b, "{\"index\":%zu,\"name\":", w->index);
    api_sb_str(b, w->name ? w->name : "");
    api_sb_puts(b, ",\"source\":");
    api_sb_str(b, w->source ? w->source : "");
    api_sb_puts(b, ",\"azimuth\":");
    api_sb_num(b, w->azimuth);
    if (w->has_seed) api_sb_printf(b, ",\"seed\":\"%016" PRIx64 "\"", w->seed);
    if (w->pair >= 0)
        api_sb_printf(b, ",\"pair\":%ld,\"pair_role\":\"%s\"", w->pair,
                      w->pair_role ? "second" : "first");
    if (w->has_qc)
        api_sb_printf(b, ",\"qc\":{\"levels_read\":%zu,\"levels_used\":%zu,\"dropped\":%zu,"
                         "\"gaps\":%zu}", w->qc_read, w->qc_used, w->qc_dropped, w->qc_gaps);
    api_sb_printf(b, ",\"status\":\"%s\",\"status_code\":%d", status_name(w->status), w->status);
    if (w->reason) {
        api_sb_puts(b, ",\"reason\":");
        api_sb_str(b, w->reason);
    }
    api_sb_printf(b, ",\"go\":%s,\"verdict\":%s", w->go ? "true" : "false",
                  w->verdict < 0 ? "null" : w->verdict ? "\"GO\"" : "\"NO-GO\"");
    api_sb_puts(b, ",\"peak_moment\":");
    num_array(b, d->peak + r * d->n_st, d->n_st, 1);
    api_sb_puts(b, ",\"peak_time\":");
    num_array(b, d->peak_time + r * d->n_st, d->n_st, 1);
    if (d->margin) {
        api_sb_puts(b, ",\"min_margin\":");
        num_array(b, d->margin + r * d->n_st, d->n_st, 1);
    }
    api_sb_puts(b, ",\"controlling_station\":");
    api_sb_num(b, w->controlling_station);
    if (d->has_margins) {
        api_sb_puts(b, ",\"min_margin_flight\":");
        api_sb_num(b, w->min_margin);
    }
    api_sb_puts(b, ",\"body_peak\":{\"value\":");
    api_sb_num(b, w->body_peak);
    api_sb_puts(b, ",\"station\":");
    api_sb_num(b, w->body_peak_station);
    api_sb_putc(b, '}');
    value_time(b, "max_q", w->max_q, w->max_q_time);
    value_time(b, "max_q_alpha", w->max_qalpha, w->max_qalpha_time);
    value_time(b, "max_gimbal", w->max_gimbal, w->max_gimbal_time);
    api_sb_printf(b, ",\"steps\":%lu}", w->steps);
}

static void long_array(api_sb *b, const long *v, size_t n)
{
    api_sb_putc(b, '[');
    for (size_t i = 0; i < n; i++) {
        if (i) api_sb_putc(b, ',');
        if (v[i] < 0) api_sb_puts(b, "null");
        else api_sb_printf(b, "%ld", v[i]);
    }
    api_sb_putc(b, ']');
}

char *camp_doc_json(const camp_doc *d)
{
    api_sb b;
    api_sb_init(&b);
    api_sb_puts(&b, "{\"format\":\"flexascent-campaign\",\"version\":\"" FA_VERSION "\",\"name\":");
    api_sb_str(&b, d->name ? d->name : "");
    api_sb_printf(&b, ",\"campaign_hash\":\"%s\",\"spec_hash\":\"%s\",\"unit_system\":", d->hash,
                  d->spec_hash);
    api_sb_str(&b, api_units_name(d->units));
    api_sb_puts(&b, ",\"units\":{\"station\":");
    api_sb_str(&b, fa_unit_label("L", d->units));
    api_sb_puts(&b, ",\"moment\":");
    api_sb_str(&b, fa_unit_label("F*L", d->units));
    api_sb_puts(&b, ",\"dynamic_pressure\":");
    api_sb_str(&b, fa_unit_label("F/L2", d->units));
    api_sb_puts(&b, ",\"q_alpha\":");
    api_sb_printf(&b, "\"%s*deg\"", fa_unit_label("F/L2", d->units));
    api_sb_puts(&b, ",\"angle\":\"deg\",\"time\":\"s\"}");
    api_sb_printf(&b, ",\"settings\":{\"seed\":%" PRIu64 ",\"members\":%zu,\"worst\":%zu,"
                      "\"bootstrap\":%zu,\"flights\":[",
                  d->seed, d->n_members, d->worst, d->bootstrap);
    for (size_t i = 0; i < d->n_keep; i++) api_sb_printf(&b, "%s%zu", i ? "," : "", d->keep[i]);
    api_sb_puts(&b, "]}");
    if (d->shard_count > 1)
        api_sb_printf(&b, ",\"shard\":{\"index\":%u,\"count\":%u}", d->shard_index,
                      d->shard_count);
    api_sb_puts(&b, ",\"stations\":");
    num_array(&b, d->stations, d->n_st, 1);
    if (d->allow_moment) {
        api_sb_puts(&b, ",\"allowable_moment\":");
        num_array(&b, d->allow_moment, d->n_st, 1);
    }
    api_sb_puts(&b, ",\"members\":[");
    for (size_t r = 0; r < d->n_rows; r++) {
        if (r) api_sb_putc(&b, ',');
        write_row(&b, d, r);
    }
    api_sb_putc(&b, ']');
    if (d->n_env) {
        api_sb_puts(&b, ",\"envelope\":{\"station\":");
        num_array(&b, d->env_station, d->n_env, 1);
        api_sb_puts(&b, ",\"max\":");
        num_array(&b, d->env_max, d->n_env, 1);
        api_sb_puts(&b, ",\"min\":");
        num_array(&b, d->env_min, d->n_env, 1);
        api_sb_puts(&b, ",\"member_of_max\":");
        long_array(&b, d->env_imax, d->n_env);
        api_sb_puts(&b, ",\"member_of_min\":");
        long_array(&b, d->env_imin, d->n_env);
        api_sb_puts(&b, ",\"resultant\":");
        num_array(&b, d->env_res, d->n_env, 1);
        api_sb_puts(&b, ",\"member_of_resultant\":");
        long_array(&b, d->env_ires, d->n_env);
        api_sb_putc(&b, '}');
    }
    if (d->n_rows == d->n_members) {
        api_sb_puts(&b, ",\"statistics\":");
        camp_stats_write(&b, d);
    }
    api_sb_puts(&b, ",\"flights\":[");
    for (size_t i = 0; i < d->n_flights; i++) {
        const camp_flight *f = &d->flights[i];
        size_t r = 0;
        while (r < d->n_rows && d->rows[r].index != f->index) r++;
        api_sb_printf(&b, "%s{\"index\":%zu,\"name\":", i ? "," : "", f->index);
        api_sb_str(&b, r < d->n_rows && d->rows[r].name ? d->rows[r].name : "");
        api_sb_printf(&b, ",\"kept\":\"%s\",\"result\":", f->asked ? "requested" : "worst");
        api_sb_puts(&b, f->json);
        api_sb_putc(&b, '}');
    }
    api_sb_puts(&b, "]");
    /* timing: the only members that differ between runs of the same campaign */
    double per = d->n_rows ? d->cpu / (double)d->n_rows : 0;
    api_sb_puts(&b, ",\"timing\":{\"wall_seconds\":");
    api_sb_num(&b, d->wall);
    api_sb_puts(&b, ",\"cpu_seconds\":");
    api_sb_num(&b, d->cpu);
    api_sb_printf(&b, ",\"threads\":%u,\"cpu_ms_per_member\":", d->threads);
    api_sb_num(&b, 1e3 * per);
    api_sb_puts(&b, ",\"members_per_second\":");
    api_sb_num(&b, d->wall > 0 ? (double)d->n_rows / d->wall : 0);
    api_sb_puts(&b, "}}\n");
    return api_sb_take(&b);
}

/* ---- reading ------------------------------------------------------------------------------- */
typedef struct {
    api_issues *is;
    int bad; /* a member missing or of the wrong type (an issue says which) */
    int oom;
} rd;

static const cJSON *need(rd *x, const cJSON *o, const char *k, int type, const char *path)
{
    const cJSON *it = cJSON_GetObjectItemCaseSensitive(o, k);
    if (!it || !(it->type & type)) {
        if (!x->bad++) api_issues_add(x->is, path, "missing or of the wrong type: %s", k);
        return NULL;
    }
    return it;
}

static double num_or_nan(const cJSON *it) { return cJSON_IsNumber(it) ? it->valuedouble : NAN; }

static char *dup_str(rd *x, const cJSON *it)
{
    char *s = strdup(cJSON_IsString(it) && it->valuestring ? it->valuestring : "");
    if (!s) x->oom = 1;
    return s;
}

static void read_array(const cJSON *a, double *out, size_t n, size_t stride)
{
    size_t i = 0;
    for (const cJSON *c = a ? a->child : NULL; c && i < n; c = c->next, i++)
        out[i * stride] = num_or_nan(c);
}

static void value_time_in(const cJSON *o, const char *k, double *v, double *t)
{
    const cJSON *it = cJSON_GetObjectItemCaseSensitive(o, k);
    *v = num_or_nan(cJSON_GetObjectItemCaseSensitive(it, "value"));
    if (t) *t = num_or_nan(cJSON_GetObjectItemCaseSensitive(it, "time"));
}

static void read_row(rd *x, const cJSON *o, camp_doc *d, size_t r, char *path)
{
    camp_row *w = &d->rows[r];
    const cJSON *idx = need(x, o, "index", cJSON_Number, path);
    w->index = idx ? (size_t)idx->valuedouble : 0;
    w->name = dup_str(x, cJSON_GetObjectItemCaseSensitive(o, "name"));
    w->source = dup_str(x, cJSON_GetObjectItemCaseSensitive(o, "source"));
    w->azimuth = num_or_nan(cJSON_GetObjectItemCaseSensitive(o, "azimuth"));
    const cJSON *s = cJSON_GetObjectItemCaseSensitive(o, "seed");
    if (cJSON_IsString(s)) {
        w->has_seed = 1;
        w->seed = strtoull(s->valuestring, NULL, 16);
    }
    const cJSON *pr = cJSON_GetObjectItemCaseSensitive(o, "pair");
    w->pair = cJSON_IsNumber(pr) ? (long)pr->valuedouble : -1;
    const cJSON *qc = cJSON_GetObjectItemCaseSensitive(o, "qc");
    if (cJSON_IsObject(qc)) {
        w->has_qc = 1;
        w->qc_read = (size_t)num_or_nan(cJSON_GetObjectItemCaseSensitive(qc, "levels_read"));
        w->qc_used = (size_t)num_or_nan(cJSON_GetObjectItemCaseSensitive(qc, "levels_used"));
        w->qc_dropped = (size_t)num_or_nan(cJSON_GetObjectItemCaseSensitive(qc, "dropped"));
        w->qc_gaps = (size_t)num_or_nan(cJSON_GetObjectItemCaseSensitive(qc, "gaps"));
    }
    const cJSON *role = cJSON_GetObjectItemCaseSensitive(o, "pair_role");
    w->pair_role = cJSON_IsString(role) && strcmp(role->valuestring, "second") == 0;
    const cJSON *sc = need(x, o, "status_code", cJSON_Number, path);
    w->status = sc ? (int)sc->valuedouble : FA_EINVAL;
    const cJSON *re = cJSON_GetObjectItemCaseSensitive(o, "reason");
    if (re) w->reason = dup_str(x, re);
    w->go = cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(o, "go"));
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, "verdict");
    w->verdict = cJSON_IsString(v) ? strcmp(v->valuestring, "GO") == 0 : -1;
    read_array(cJSON_GetObjectItemCaseSensitive(o, "peak_moment"), d->peak + r * d->n_st,
               d->n_st, 1);
    read_array(cJSON_GetObjectItemCaseSensitive(o, "peak_time"), d->peak_time + r * d->n_st,
               d->n_st, 1);
    if (d->margin)
        read_array(cJSON_GetObjectItemCaseSensitive(o, "min_margin"), d->margin + r * d->n_st,
                   d->n_st, 1);
    w->controlling_station = num_or_nan(cJSON_GetObjectItemCaseSensitive(o, "controlling_station"));
    w->min_margin = num_or_nan(cJSON_GetObjectItemCaseSensitive(o, "min_margin_flight"));
    const cJSON *bp = cJSON_GetObjectItemCaseSensitive(o, "body_peak");
    w->body_peak = num_or_nan(cJSON_GetObjectItemCaseSensitive(bp, "value"));
    w->body_peak_station = num_or_nan(cJSON_GetObjectItemCaseSensitive(bp, "station"));
    value_time_in(o, "max_q", &w->max_q, &w->max_q_time);
    value_time_in(o, "max_q_alpha", &w->max_qalpha, &w->max_qalpha_time);
    value_time_in(o, "max_gimbal", &w->max_gimbal, &w->max_gimbal_time);
    const cJSON *st = cJSON_GetObjectItemCaseSensitive(o, "steps");
    w->steps = cJSON_IsNumber(st) ? (unsigned long)st->valuedouble : 0;
}

static void read_longs(const cJSON *a, long *out, size_t n)
{
    size_t i = 0;
    for (const cJSON *c = a ? a->child : NULL; c && i < n; c = c->next, i++)
        out[i] = cJSON_IsNumber(c) ? (long)c->valuedouble : -1;
}

int camp_doc_parse(const char *json, size_t len, camp_doc **out, api_issues *issues)
{
    *out = NULL;
    rd x = {issues, 0, 0};
    cJSON *root = api_json_parse(json, len, issues);
    if (!root) return FA_ESPEC;
    camp_doc *d = NULL;
    const cJSON *fmt = cJSON_GetObjectItemCaseSensitive(root, "format");
    if (!cJSON_IsString(fmt) || strcmp(fmt->valuestring, "flexascent-campaign") != 0) {
        api_issues_add(issues, "format", "not a campaign result (format \"flexascent-campaign\")");
        cJSON_Delete(root);
        return FA_ESPEC;
    }
    const cJSON *set = need(&x, root, "settings", cJSON_Object, "");
    const cJSON *st = need(&x, root, "stations", cJSON_Array, "");
    const cJSON *mem = need(&x, root, "members", cJSON_Array, "");
    const cJSON *env = cJSON_GetObjectItemCaseSensitive(root, "envelope");
    const cJSON *ch = need(&x, root, "campaign_hash", cJSON_String, "");
    const cJSON *sh = need(&x, root, "spec_hash", cJSON_String, "");
    const cJSON *us = need(&x, root, "unit_system", cJSON_String, "");
    if (x.bad) goto done;
    size_t nst = (size_t)cJSON_GetArraySize(st), nr = (size_t)cJSON_GetArraySize(mem);
    size_t ne = env ? (size_t)cJSON_GetArraySize(cJSON_GetObjectItemCaseSensitive(env, "station"))
                    : 0;
    d = camp_doc_alloc(nr, nst, ne);
    if (!d) {
        x.oom = 1;
        goto done;
    }
    d->name = dup_str(&x, cJSON_GetObjectItemCaseSensitive(root, "name"));
    snprintf(d->hash, sizeof d->hash, "%s", ch->valuestring);
    snprintf(d->spec_hash, sizeof d->spec_hash, "%s", sh->valuestring);
    d->units = strcmp(us->valuestring, "SI") == 0 ? FA_UNITS_SI : FA_UNITS_US;
    d->seed = (uint64_t)num_or_nan(cJSON_GetObjectItemCaseSensitive(set, "seed"));
    d->n_members = (size_t)num_or_nan(cJSON_GetObjectItemCaseSensitive(set, "members"));
    d->worst = (size_t)num_or_nan(cJSON_GetObjectItemCaseSensitive(set, "worst"));
    d->bootstrap = (size_t)num_or_nan(cJSON_GetObjectItemCaseSensitive(set, "bootstrap"));
    const cJSON *fl = cJSON_GetObjectItemCaseSensitive(set, "flights");
    size_t nk = (size_t)cJSON_GetArraySize(fl);
    if (nk) {
        if (!(d->keep = malloc(nk * sizeof *d->keep))) x.oom = 1;
        for (const cJSON *c = fl->child; c && d->keep; c = c->next)
            d->keep[d->n_keep++] = (size_t)num_or_nan(c);
    }
    const cJSON *shard = cJSON_GetObjectItemCaseSensitive(root, "shard");
    if (shard) {
        d->shard_index = (unsigned)num_or_nan(cJSON_GetObjectItemCaseSensitive(shard, "index"));
        d->shard_count = (unsigned)num_or_nan(cJSON_GetObjectItemCaseSensitive(shard, "count"));
    }
    read_array(st, d->stations, nst, 1);
    const cJSON *am = cJSON_GetObjectItemCaseSensitive(root, "allowable_moment");
    if (cJSON_IsArray(am) && nst) {
        if (!(d->allow_moment = malloc(nst * sizeof *d->allow_moment))) x.oom = 1;
        else read_array(am, d->allow_moment, nst, 1);
    }
    const cJSON *r0 = mem->child ? mem->child : NULL;
    if (r0 && cJSON_GetObjectItemCaseSensitive(r0, "min_margin") && nr && nst &&
        !(d->margin = calloc(nr * nst, sizeof *d->margin)))
        x.oom = 1;
    d->has_margins = d->margin != NULL;
    size_t r = 0;
    char path[48];
    for (const cJSON *c = mem->child; c && !x.bad && !x.oom; c = c->next, r++) {
        snprintf(path, sizeof path, "members[%zu]", r);
        read_row(&x, c, d, r, path);
    }
    if (ne) {
        read_array(cJSON_GetObjectItemCaseSensitive(env, "station"), d->env_station, ne, 1);
        read_array(cJSON_GetObjectItemCaseSensitive(env, "max"), d->env_max, ne, 1);
        read_array(cJSON_GetObjectItemCaseSensitive(env, "min"), d->env_min, ne, 1);
        read_longs(cJSON_GetObjectItemCaseSensitive(env, "member_of_max"), d->env_imax, ne);
        read_longs(cJSON_GetObjectItemCaseSensitive(env, "member_of_min"), d->env_imin, ne);
        read_array(cJSON_GetObjectItemCaseSensitive(env, "resultant"), d->env_res, ne, 1);
        read_longs(cJSON_GetObjectItemCaseSensitive(env, "member_of_resultant"), d->env_ires, ne);
    }
    const cJSON *fls = cJSON_GetObjectItemCaseSensitive(root, "flights");
    size_t nf = (size_t)cJSON_GetArraySize(fls);
    if (nf && !(d->flights = calloc(nf, sizeof *d->flights))) x.oom = 1;
    for (const cJSON *c = fls ? fls->child : NULL; c && d->flights && !x.bad && !x.oom;
         c = c->next) {
        camp_flight *f = &d->flights[d->n_flights];
        f->index = (size_t)num_or_nan(cJSON_GetObjectItemCaseSensitive(c, "index"));
        const cJSON *k = cJSON_GetObjectItemCaseSensitive(c, "kept");
        f->asked = cJSON_IsString(k) && strcmp(k->valuestring, "requested") == 0;
        api_sb b;
        api_sb_init(&b);
        api_sb_cjson(&b, cJSON_GetObjectItemCaseSensitive(c, "result"));
        f->json = api_sb_take(&b);
        if (!f->json) x.oom = 1;
        else d->n_flights++;
    }
    const cJSON *tm = cJSON_GetObjectItemCaseSensitive(root, "timing");
    d->wall = num_or_nan(cJSON_GetObjectItemCaseSensitive(tm, "wall_seconds"));
    d->cpu = num_or_nan(cJSON_GetObjectItemCaseSensitive(tm, "cpu_seconds"));
    d->threads = (unsigned)num_or_nan(cJSON_GetObjectItemCaseSensitive(tm, "threads"));
done:
    cJSON_Delete(root);
    if (x.bad || x.oom) {
        camp_doc_free(&d);
        return x.oom ? FA_ENOMEM : FA_ESPEC;
    }
    *out = d;
    return FA_OK;
}

/* ---- merging ------------------------------------------------------------------------------- */
int camp_doc_copy_row(camp_doc *to, size_t r, const camp_doc *from, size_t q)
{
    camp_row *w = &to->rows[r];
    const camp_row *src = &from->rows[q];
    *w = *src;
    w->name = strdup(src->name ? src->name : "");
    w->source = strdup(src->source ? src->source : "");
    w->reason = src->reason ? strdup(src->reason) : NULL;
    memcpy(to->peak + r * to->n_st, from->peak + q * from->n_st, to->n_st * sizeof *to->peak);
    memcpy(to->peak_time + r * to->n_st, from->peak_time + q * from->n_st,
           to->n_st * sizeof *to->peak_time);
    if (to->margin && from->margin)
        memcpy(to->margin + r * to->n_st, from->margin + q * from->n_st,
               to->n_st * sizeof *to->margin);
    return w->name && w->source && (w->reason || !src->reason) ? FA_OK : FA_ENOMEM;
}

int camp_doc_copy_header(camp_doc *d, const camp_doc *a)
{
    d->name = strdup(a->name ? a->name : "");
    if (!d->name) return FA_ENOMEM;
    memcpy(d->hash, a->hash, sizeof d->hash);
    memcpy(d->spec_hash, a->spec_hash, sizeof d->spec_hash);
    d->units = a->units;
    d->seed = a->seed;
    d->n_members = a->n_members;
    d->worst = a->worst;
    d->bootstrap = a->bootstrap;
    if (a->n_st) memcpy(d->stations, a->stations, a->n_st * sizeof *d->stations);
    if (a->allow_moment && a->n_st) {
        if (!(d->allow_moment = malloc(a->n_st * sizeof *d->allow_moment))) return FA_ENOMEM;
        memcpy(d->allow_moment, a->allow_moment, a->n_st * sizeof *d->allow_moment);
    }
    if (a->n_keep) {
        if (!(d->keep = malloc(a->n_keep * sizeof *d->keep))) return FA_ENOMEM;
        memcpy(d->keep, a->keep, a->n_keep * sizeof *d->keep);
        d->n_keep = a->n_keep;
    }
    if (a->margin && !(d->margin = calloc(d->n_rows && a->n_st ? d->n_rows * a->n_st : 1,
                                          sizeof *d->margin)))
        return FA_ENOMEM;
    d->has_margins = a->has_margins;
    return FA_OK;
}

void camp_doc_set_timing(camp_doc *d, double wall_seconds, unsigned threads)
{
    if (!d) return;
    d->wall = wall_seconds;
    d->threads = threads;
}

static int cmp_flight(const void *a, const void *b)
{
    size_t x = ((const camp_flight *)a)->index, y = ((const camp_flight *)b)->index;
    return x < y ? -1 : x > y;
}

static int combine(const camp_doc *const *shards, size_t n, int as_shards, camp_doc **out,
                   api_issues *is);

int camp_merge(const camp_doc *const *shards, size_t n, camp_doc **out, api_issues *is)
{
    return combine(shards, n, 1, out, is);
}

int camp_assemble(const camp_doc *const *docs, size_t n, camp_doc **out, api_issues *is)
{
    return combine(docs, n, 0, out, is);
}

/* Shards (as_shards: each a shard K/N of the same N, each once) or any documents of one
 * campaign that hold every member once, into one document. */
static int combine(const camp_doc *const *shards, size_t n, int as_shards, camp_doc **out,
                   api_issues *is)
{
    *out = NULL;
    if (n == 0) {
        api_issues_add(is, "", "no shard to merge");
        return FA_ESPEC;
    }
    const camp_doc *a = shards[0];
    size_t total = 0, n0 = is->n;
    for (size_t i = 0; i < n; i++) {
        const camp_doc *s = shards[i];
        char p[32];
        snprintf(p, sizeof p, "shards[%zu]", i);
        if (strcmp(s->hash, a->hash) || strcmp(s->spec_hash, a->spec_hash))
            api_issues_add(is, p, "comes from another campaign (campaign_hash %.12s..., the "
                                  "first shard has %.12s...)", s->hash, a->hash);
        else if ((as_shards && s->shard_count != a->shard_count) || s->n_st != a->n_st ||
                 s->n_members != a->n_members)
            api_issues_add(is, p, "is shard %u/%u of %zu members; the first is %u/%u of %zu",
                           s->shard_index, s->shard_count, s->n_members, a->shard_index,
                           a->shard_count, a->n_members);
        for (size_t j = 0; as_shards && j < i; j++)
            if (shards[j]->shard_index == s->shard_index && shards[j]->shard_count == s->shard_count)
                api_issues_add(is, p, "shard %u/%u given twice (also shards[%zu])",
                               s->shard_index, s->shard_count, j);
        total += s->n_rows;
    }
    if (as_shards && is->n == n0 && n != a->shard_count)
        api_issues_add(is, "", "%zu shard(s) given, the campaign was run in %u", n,
                       a->shard_count);
    if (is->n == n0 && total != a->n_members)
        api_issues_add(is, "", "the shards hold %zu members, the campaign has %zu", total,
                       a->n_members);
    if (is->n > n0) return FA_ESPEC;
    size_t ne = 0;
    for (size_t i = 0; i < n; i++)
        if (shards[i]->n_env) ne = shards[i]->n_env;
    camp_doc *d = camp_doc_alloc(total, a->n_st, ne);
    if (!d) return FA_ENOMEM;
    int rc = FA_ENOMEM;
    if (camp_doc_copy_header(d, a) != FA_OK) goto fail;
    /* rows by index: member m sits at position m; each must come exactly once */
    unsigned char *seen = calloc(total ? total : 1, 1);
    if (!seen) goto fail;
    for (size_t i = 0; i < n; i++)
        for (size_t q = 0; q < shards[i]->n_rows; q++) {
            size_t m = shards[i]->rows[q].index;
            if (m >= total || seen[m]) {
                api_issues_add(is, "", "member %zu is %s", m,
                               m >= total ? "outside the campaign" : "in two shards");
                continue;
            }
            seen[m] = 1;
            if (camp_doc_copy_row(d, m, shards[i], q) != FA_OK) {
                free(seen);
                goto fail;
            }
        }
    free(seen);
    if (is->n > n0) {
        rc = FA_ESPEC;
        goto fail;
    }
    for (size_t k = 0; k < ne; k++) {
        d->env_max[k] = d->env_res[k] = -INFINITY;
        d->env_min[k] = INFINITY;
        d->env_imax[k] = d->env_imin[k] = d->env_ires[k] = -1;
    }
    for (size_t i = 0; i < n; i++) {
        const camp_doc *s = shards[i];
        for (size_t k = 0; k < s->n_env && k < ne; k++) {
            d->env_station[k] = s->env_station[k];
            if (s->env_imax[k] >= 0 &&
                (s->env_max[k] > d->env_max[k] ||
                 (s->env_max[k] == d->env_max[k] && s->env_imax[k] < d->env_imax[k]))) {
                d->env_max[k] = s->env_max[k];
                d->env_imax[k] = s->env_imax[k];
            }
            if (s->env_imin[k] >= 0 &&
                (s->env_min[k] < d->env_min[k] ||
                 (s->env_min[k] == d->env_min[k] && s->env_imin[k] < d->env_imin[k]))) {
                d->env_min[k] = s->env_min[k];
                d->env_imin[k] = s->env_imin[k];
            }
            if (s->env_ires[k] >= 0 &&
                (s->env_res[k] > d->env_res[k] ||
                 (s->env_res[k] == d->env_res[k] && s->env_ires[k] < d->env_ires[k]))) {
                d->env_res[k] = s->env_res[k];
                d->env_ires[k] = s->env_ires[k];
            }
        }
    }
    /* flights: the requested ones and the worst of the whole campaign (each shard kept its
     * own worst, which include every member of the global worst) */
    size_t *worst = calloc(d->worst ? d->worst : 1, sizeof *worst);
    size_t nf = 0;
    for (size_t i = 0; i < n; i++) nf += shards[i]->n_flights;
    d->flights = calloc(nf ? nf : 1, sizeof *d->flights);
    if (!worst || !d->flights) {
        free(worst);
        goto fail;
    }
    size_t nw = camp_worst_rows(d, d->worst, worst);
    for (size_t i = 0; i < n; i++)
        for (size_t j = 0; j < shards[i]->n_flights; j++) {
            const camp_flight *f = &shards[i]->flights[j];
            int want = f->asked;
            for (size_t k = 0; k < nw && !want; k++) want = d->rows[worst[k]].index == f->index;
            if (!want) continue;
            camp_flight *g = &d->flights[d->n_flights];
            *g = *f;
            if (!(g->json = strdup(f->json))) {
                free(worst);
                goto fail;
            }
            d->n_flights++;
        }
    free(worst);
    qsort(d->flights, d->n_flights, sizeof *d->flights, cmp_flight);
    for (size_t i = 0; i < n; i++) {
        d->wall = fmax(d->wall, shards[i]->wall);
        d->cpu += shards[i]->cpu;
        d->threads += shards[i]->threads;
    }
    if (!as_shards) d->threads = 1; /* camp_doc_set_timing says how they were flown */
    *out = d;
    return FA_OK;
fail:
    camp_doc_free(&d);
    return rc;
}

/* ---- the member table as CSV --------------------------------------------------------------- */
static void csv_num(api_sb *b, double v)
{
    api_sb_putc(b, ',');
    if (isfinite(v)) api_sb_num(b, v);
}

/* A CSV field (RFC 4180): quoted when it holds a comma, a quote or a line break. */
static void csv_str(api_sb *b, const char *s)
{
    api_sb_putc(b, ',');
    if (!s) return;
    if (!strpbrk(s, ",\"\r\n")) {
        api_sb_puts(b, s);
        return;
    }
    api_sb_putc(b, '"');
    for (; *s; s++) {
        if (*s == '"') api_sb_putc(b, '"');
        api_sb_putc(b, *s);
    }
    api_sb_putc(b, '"');
}

char *camp_doc_csv(const camp_doc *d)
{
    api_sb b;
    api_sb_init(&b);
    const char *L = fa_unit_label("L", d->units), *M = fa_unit_label("F*L", d->units);
    const char *Q = fa_unit_label("F/L2", d->units);
    api_sb_printf(&b, "index,name,source,azimuth [deg],seed,pair,pair_role,status,reason,go,"
                      "verdict,controlling_station [%s],min_margin_flight,body_peak [%s],"
                      "body_peak_station [%s],max_q [%s],max_q_time [s],max_q_alpha [%s*deg],"
                      "max_q_alpha_time [s],max_gimbal [deg],max_gimbal_time [s],steps",
                  L, M, L, Q, Q);
    for (size_t k = 0; k < d->n_st; k++) {
        api_sb_puts(&b, ",peak_moment@");
        api_sb_num(&b, d->stations[k]);
        api_sb_printf(&b, " [%s]", M);
    }
    for (size_t k = 0; k < d->n_st; k++) {
        api_sb_puts(&b, ",peak_time@");
        api_sb_num(&b, d->stations[k]);
        api_sb_puts(&b, " [s]");
    }
    for (size_t k = 0; d->margin && k < d->n_st; k++) {
        api_sb_puts(&b, ",min_margin@");
        api_sb_num(&b, d->stations[k]);
    }
    api_sb_putc(&b, '\n');
    for (size_t r = 0; r < d->n_rows; r++) {
        const camp_row *w = &d->rows[r];
        api_sb_printf(&b, "%zu", w->index);
        csv_str(&b, w->name);
        csv_str(&b, w->source);
        csv_num(&b, w->azimuth);
        if (w->has_seed) api_sb_printf(&b, ",%016" PRIx64, w->seed);
        else api_sb_putc(&b, ',');
        if (w->pair >= 0) api_sb_printf(&b, ",%ld,%s", w->pair, w->pair_role ? "second" : "first");
        else api_sb_puts(&b, ",,");
        csv_str(&b, status_name(w->status));
        csv_str(&b, w->reason);
        api_sb_puts(&b, w->go ? ",true" : ",false");
        csv_str(&b, w->verdict < 0 ? NULL : w->verdict ? "GO" : "NO-GO");
        csv_num(&b, w->controlling_station);
        csv_num(&b, w->min_margin);
        csv_num(&b, w->body_peak);
        csv_num(&b, w->body_peak_station);
        csv_num(&b, w->max_q);
        csv_num(&b, w->max_q_time);
        csv_num(&b, w->max_qalpha);
        csv_num(&b, w->max_qalpha_time);
        csv_num(&b, w->max_gimbal);
        csv_num(&b, w->max_gimbal_time);
        api_sb_printf(&b, ",%lu", w->steps);
        for (size_t k = 0; k < d->n_st; k++) csv_num(&b, d->peak[r * d->n_st + k]);
        for (size_t k = 0; k < d->n_st; k++) csv_num(&b, d->peak_time[r * d->n_st + k]);
        for (size_t k = 0; d->margin && k < d->n_st; k++) csv_num(&b, d->margin[r * d->n_st + k]);
        api_sb_putc(&b, '\n');
    }
    return api_sb_take(&b);
}
