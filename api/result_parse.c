/* Result document JSON -> fa_result (for plotting a saved result).  The inverse of
 * result_write.c: every array is a separate fa_calloc block on the default allocator so
 * fa_result_free releases it; cap_out = n_out. */
#include "internal.h"
#include "result_vars.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
    api_issues *is;
    int bad, oom;
    const fa_alloc *a;
} R;

static double num(const cJSON *it)
{
    return cJSON_IsNumber(it) ? it->valuedouble : NAN; /* null (non-finite) -> NaN */
}

static double get_num(const cJSON *o, const char *k)
{
    return num(cJSON_GetObjectItemCaseSensitive(o, k));
}

static size_t count(const cJSON *arr)
{
    size_t n = 0;
    for (const cJSON *c = arr ? arr->child : NULL; c; c = c->next) n++;
    return n;
}

static double *alloc(R *x, size_t n)
{
    double *p = fa_calloc(x->a, n ? n : 1, sizeof *p);
    if (!p) x->oom = 1;
    return p;
}

/* Numbers of arr into out[0..n) (null -> NaN); an issue at path when not an array of n. */
static int fill(R *x, const cJSON *arr, double *out, size_t n, const char *path)
{
    if (!cJSON_IsArray(arr) || count(arr) != n) {
        api_issues_add(x->is, path, "must be an array of %zu numbers%s", n,
                       cJSON_IsArray(arr) ? "" : " (missing or not an array)");
        x->bad = 1;
        return 0;
    }
    size_t i = 0;
    for (const cJSON *c = arr->child; c; c = c->next, i++) {
        if (!cJSON_IsNumber(c) && !cJSON_IsNull(c)) {
            api_issues_add(x->is, path, "entry %zu is not a number", i);
            x->bad = 1;
            return 0;
        }
        out[i] = num(c);
    }
    return 1;
}

static void peak(const cJSON *s, const char *k, fa_peak *p)
{
    const cJSON *o = cJSON_GetObjectItemCaseSensitive(s, k);
    p->value = get_num(o, "value");
    p->time = get_num(o, "time");
    p->mach = get_num(o, "mach");
    p->altitude = get_num(o, "altitude");
}

static int plane_of(const cJSON *it)
{
    if (!cJSON_IsString(it)) return -1;
    for (int p = 0; p < FA_PLANES; p++)
        if (strcmp(it->valuestring, fa_plane_name(p)) == 0) return p;
    return -1;
}

static int criterion_of(const cJSON *it)
{
    if (!cJSON_IsString(it)) return -1;
    for (int c = 0; c < FA_CRIT_COUNT; c++)
        if (strcmp(it->valuestring, fa_criterion_name(c)) == 0) return c;
    return -1;
}

static void read_margin(const cJSON *o, fa_margin *g)
{
    g->station = get_num(o, "station");
    g->margin = get_num(o, "margin");
    g->time = get_num(o, "time");
    g->plane = plane_of(cJSON_GetObjectItemCaseSensitive(o, "plane"));
    g->criterion = criterion_of(cJSON_GetObjectItemCaseSensitive(o, "criterion"));
    g->applied = get_num(o, "applied");
    g->allowable = get_num(o, "allowable");
}

static double num_or_zero(double v) { return isnan(v) ? 0.0 : v; }

static void margin_none_read(fa_margin *g)
{
    *g = (fa_margin){NAN, NAN, NAN, -1, -1, NAN, NAN};
}

static void read_verdict(R *x, const cJSON *o, fa_result *r)
{
    fa_verdict *v = &r->verdict;
    memset(v, 0, sizeof *v);
    v->controlling_node = (size_t)-1;
    v->saturation_plane = -1;
    if (!cJSON_IsObject(o)) {
        margin_none_read(&v->controlling);
        return;
    }
    v->assessed = cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(o, "assessed"));
    v->go = cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(o, "go"));
    v->factor_of_safety = get_num(o, "factor_of_safety");
    const cJSON *w = cJSON_GetObjectItemCaseSensitive(o, "window");
    v->window_t0 = get_num(w, "t0");
    v->window_t1 = get_num(w, "t1");
    const cJSON *vs = cJSON_GetObjectItemCaseSensitive(o, "violations");
    size_t n = count(vs);
    v->violations = fa_calloc(x->a, n ? n : 1, sizeof *v->violations);
    if (!v->violations) { x->oom = 1; return; }
    for (const cJSON *c = vs ? vs->child : NULL; c; c = c->next) {
        fa_violation *e = &v->violations[v->n_violations++];
        e->criterion = criterion_of(cJSON_GetObjectItemCaseSensitive(c, "criterion"));
        e->station = get_num(c, "station");
        e->station_from = get_num(c, "station_from");
        e->station_to = get_num(c, "station_to");
        e->plane = plane_of(cJSON_GetObjectItemCaseSensitive(c, "plane"));
        e->time = get_num(c, "time");
        e->applied = get_num(c, "applied");
        e->allowable = get_num(c, "allowable");
        e->margin = get_num(c, "margin");
    }
    read_margin(cJSON_GetObjectItemCaseSensitive(o, "controlling"), &v->controlling);
    const cJSON *g = cJSON_GetObjectItemCaseSensitive(o, "gimbal");
    peak(g, "max", &v->max_gimbal);
    v->max_gimbal_plane = plane_of(cJSON_GetObjectItemCaseSensitive(g, "plane"));
    v->gimbal_allowable = get_num(g, "allowable");
    v->saturation_time = get_num(g, "saturation_time");
    v->saturation_duration = get_num(g, "saturation_duration");
    v->saturation_plane = plane_of(cJSON_GetObjectItemCaseSensitive(g, "saturation_plane"));
    const cJSON *gr = cJSON_GetObjectItemCaseSensitive(o, "gimbal_rate");
    peak(gr, "max", &v->max_gimbal_rate);
    v->max_gimbal_rate_plane = plane_of(cJSON_GetObjectItemCaseSensitive(gr, "plane"));
    v->gimbal_rate_allowable = num_or_zero(get_num(gr, "allowable"));
    const cJSON *qa = cJSON_GetObjectItemCaseSensitive(o, "q_alpha");
    peak(qa, "max", &v->max_q_alpha);
    v->max_q_alpha_plane = plane_of(cJSON_GetObjectItemCaseSensitive(qa, "plane"));
    v->q_alpha_allowable = num_or_zero(get_num(qa, "allowable"));
}

static void read_summary(R *x, const cJSON *s, fa_result *r)
{
    peak(s, "max_q", &r->max_q);
    peak(s, "max_alpha", &r->max_alpha);
    peak(s, "max_alpha_rigid", &r->max_alpha_rigid);
    peak(s, "max_gimbal", &r->max_gimbal);
    peak(s, "max_beta", &r->max_beta);
    peak(s, "max_alpha_total", &r->max_alpha_total);
    peak(s, "max_q_alpha", &r->max_q_alpha);
    peak(s, "max_gimbal_total", &r->max_gimbal_total);
    double planes = get_num(s, "planes");
    r->n_planes = planes == 2 ? 2 : 1;
    const cJSON *wt = cJSON_GetObjectItemCaseSensitive(s, "wind_table");
    r->wind_bottom = get_num(wt, "bottom"); /* NaN when null or absent */
    r->wind_top = get_num(wt, "top");
    read_verdict(x, cJSON_GetObjectItemCaseSensitive(s, "verdict"), r);
    const cJSON *mq = cJSON_GetObjectItemCaseSensitive(s, "max_mode_q");
    const cJSON *ms = cJSON_GetObjectItemCaseSensitive(s, "max_slosh");
    size_t i = 0;
    for (const cJSON *c = mq ? mq->child : NULL; c && i < FA_MAX_MODES; c = c->next)
        r->max_mode_q[i++] = num(c);
    i = 0;
    for (const cJSON *c = ms ? ms->child : NULL; c && i < FA_MAX_SLOSH; c = c->next)
        r->max_slosh[i++] = num(c);
    const cJSON *sol = cJSON_GetObjectItemCaseSensitive(s, "solver");
    const cJSON *m = cJSON_GetObjectItemCaseSensitive(sol, "method");
    r->method = cJSON_IsString(m) ? fa_stepper_name(fa_stepper_lookup(m->valuestring)) : NULL;
    double v;
    if (isfinite(v = get_num(sol, "steps")) && v >= 0) r->stats.steps = (unsigned long)v;
    if (isfinite(v = get_num(sol, "rejected_steps")) && v >= 0)
        r->stats.rejected_steps = (unsigned long)v;
    if (isfinite(v = get_num(sol, "rhs_evaluations")) && v >= 0)
        r->stats.rhs_evaluations = (unsigned long)v;
    r->stats.min_dt_used = get_num(sol, "min_dt");
    r->stats.max_dt_used = get_num(sol, "max_dt");
    r->wall_seconds = get_num(sol, "wall_seconds");
    const cJSON *st = cJSON_GetObjectItemCaseSensitive(s, "status");
    const cJSON *code = cJSON_GetObjectItemCaseSensitive(s, "status_code");
    if (cJSON_IsNumber(code)) r->status = (int)code->valuedouble;
    else if (cJSON_IsString(st) && strcmp(st->valuestring, "cancelled") == 0) r->status = FA_CANCELLED;
    else if (cJSON_IsString(st) && strcmp(st->valuestring, "failed") == 0) r->status = FA_ERHS;
    else r->status = FA_REACHED_END;
    const cJSON *why = cJSON_GetObjectItemCaseSensitive(s, "reason");
    if (cJSON_IsString(why)) snprintf(r->reason, sizeof r->reason, "%s", why->valuestring);
    (void)x;
}

static void read_peaks(const cJSON *arr, fa_station_peak *pk, size_t n)
{
    size_t i = 0;
    for (const cJSON *c = arr ? arr->child : NULL; c && i < n; c = c->next, i++) {
        fa_station_peak *p = &pk[i];
        p->station = get_num(c, "station");
        p->max = get_num(c, "max");
        p->min = get_num(c, "min");
        p->time_of_max = get_num(c, "time_of_max");
        p->time_of_min = get_num(c, "time_of_min");
    }
}

/* Stations and peaks: layout.stations gives n_stations; summary.stations the peaks. */
static void read_layout(R *x, const cJSON *doc, fa_result *r)
{
    const cJSON *lay = cJSON_GetObjectItemCaseSensitive(doc, "layout");
    const cJSON *hist = cJSON_GetObjectItemCaseSensitive(doc, "histories");
    const cJSON *st = cJSON_GetObjectItemCaseSensitive(lay, "stations");
    r->n_stations = count(st);
    r->stations = alloc(x, r->n_stations);
    if (r->stations && r->n_stations) fill(x, st, r->stations, r->n_stations, "layout.stations");
    /* modes and tanks: from the layout, else from the per-mode histories */
    const cJSON *nm = cJSON_GetObjectItemCaseSensitive(lay, "modes");
    const cJSON *ns = cJSON_GetObjectItemCaseSensitive(lay, "slosh");
    r->n_modes = cJSON_IsNumber(nm) ? (size_t)nm->valuedouble
                                    : count(cJSON_GetObjectItemCaseSensitive(hist, "mode_q"));
    r->n_slosh = cJSON_IsNumber(ns) ? (size_t)ns->valuedouble
                                    : count(cJSON_GetObjectItemCaseSensitive(hist, "slosh"));
    if (r->n_modes > FA_MAX_MODES || r->n_slosh > FA_MAX_SLOSH) {
        api_issues_add(x->is, "layout", "implausible number of modes or slosh masses");
        x->bad = 1;
        r->n_modes = r->n_slosh = 0;
    }
    r->slosh_names = fa_calloc(x->a, r->n_slosh ? r->n_slosh : 1, sizeof *r->slosh_names);
    if (!r->slosh_names) x->oom = 1;
    const cJSON *names = cJSON_GetObjectItemCaseSensitive(lay, "slosh_names");
    size_t i = 0;
    for (const cJSON *c = names ? names->child : NULL; c && i < r->n_slosh && r->slosh_names;
         c = c->next, i++)
        if (cJSON_IsString(c)) snprintf(r->slosh_names[i], 32, "%s", c->valuestring);

    const cJSON *sum = cJSON_GetObjectItemCaseSensitive(doc, "summary");
    size_t nst = r->n_stations ? r->n_stations : 1;
    r->peaks = fa_calloc(x->a, nst, sizeof *r->peaks);
    r->peaks_yaw = fa_calloc(x->a, nst, sizeof *r->peaks);
    r->peaks_res = fa_calloc(x->a, nst, sizeof *r->peaks);
    r->peaks_axial = fa_calloc(x->a, nst, sizeof *r->peaks);
    r->margins = fa_calloc(x->a, nst, sizeof *r->margins);
    if (!r->peaks || !r->peaks_yaw || !r->peaks_res || !r->peaks_axial || !r->margins) {
        x->oom = 1;
        return;
    }
    read_peaks(cJSON_GetObjectItemCaseSensitive(sum, "stations"), r->peaks, r->n_stations);
    read_peaks(cJSON_GetObjectItemCaseSensitive(sum, "stations_yaw"), r->peaks_yaw,
               r->n_stations);
    read_peaks(cJSON_GetObjectItemCaseSensitive(sum, "stations_resultant"), r->peaks_res,
               r->n_stations);
    read_peaks(cJSON_GetObjectItemCaseSensitive(sum, "stations_axial"), r->peaks_axial,
               r->n_stations);
    const cJSON *mg = cJSON_GetObjectItemCaseSensitive(sum, "margins");
    size_t im = 0;
    for (i = 0; i < r->n_stations; i++) margin_none_read(&r->margins[i]);
    for (const cJSON *c = mg ? mg->child : NULL; c && im < r->n_stations; c = c->next, im++)
        read_margin(c, &r->margins[im]);
    const cJSON *rc = cJSON_GetObjectItemCaseSensitive(sum, "rigid_comparison");
    if (cJSON_IsObject(rc)) {
        r->rigid_peaks = fa_calloc(x->a, r->n_stations ? r->n_stations : 1, sizeof *r->peaks);
        if (!r->rigid_peaks) { x->oom = 1; return; }
        read_peaks(cJSON_GetObjectItemCaseSensitive(rc, "stations"), r->rigid_peaks,
                   r->n_stations);
        peak(rc, "max_q", &r->rigid_max_q);
    }
}

static void read_histories(R *x, const cJSON *h, fa_result *r)
{
    char path[96];
    for (size_t i = 0; i < api_n_vars && !x->oom; i++) {
        const api_var *v = &api_vars[i];
        const cJSON *it = cJSON_GetObjectItemCaseSensitive(h, v->name);
        double **slot = api_var_slot(r, v);
        size_t nc = api_var_is_array(v) ? api_var_components(r, v) : 1;
        *slot = alloc(x, nc * r->n_out);
        if (!*slot || !it) continue; /* a selected document may omit variables: zeros */
        snprintf(path, sizeof path, "histories.%s", v->name);
        if (!api_var_is_array(v)) {
            fill(x, it, *slot, r->n_out, path);
            continue;
        }
        if (!cJSON_IsArray(it) || count(it) != nc) {
            api_issues_add(x->is, path, "must be an array of %zu histories", nc);
            x->bad = 1;
            continue;
        }
        size_t c = 0;
        for (const cJSON *e = it->child; e; e = e->next, c++) {
            snprintf(path, sizeof path, "histories.%s[%zu]", v->name, c);
            fill(x, e, *slot + c * r->n_out, r->n_out, path);
        }
    }
}

static void read_modes(R *x, const cJSON *doc, fa_result *r)
{
    const cJSON *m = cJSON_GetObjectItemCaseSensitive(doc, "modes");
    const cJSON *t = cJSON_GetObjectItemCaseSensitive(m, "time");
    const cJSON *st = cJSON_GetObjectItemCaseSensitive(m, "stations");
    size_t nt = count(t), nm = r->n_modes, ns = count(st);
    r->n_mode_times = nt;
    r->n_shape_stations = ns;
    r->modes = fa_calloc(x->a, nt * nm + 1, sizeof *r->modes);
    r->shape_stations = alloc(x, ns);
    r->shapes = alloc(x, nt * nm * ns);
    if (!r->modes || !r->shape_stations || !r->shapes) { x->oom = 1; return; }
    if (ns) fill(x, st, r->shape_stations, ns, "modes.stations");
    static const char *const what[3] = {"frequency", "damping", "generalized_mass"};
    size_t j = 0;
    for (const cJSON *c = t ? t->child : NULL; c; c = c->next, j++)
        for (size_t i = 0; i < nm; i++) r->modes[j * nm + i].time = num(c);
    double *row = alloc(x, nm);
    if (!row) return;
    for (int w = 0; w < 3; w++) {
        const cJSON *a = cJSON_GetObjectItemCaseSensitive(m, what[w]);
        j = 0;
        for (const cJSON *c = a ? a->child : NULL; c && j < nt; c = c->next, j++) {
            char path[64];
            snprintf(path, sizeof path, "modes.%s[%zu]", what[w], j);
            if (!fill(x, c, row, nm, path)) break;
            for (size_t i = 0; i < nm; i++) {
                fa_mode_point *p = &r->modes[j * nm + i];
                if (w == 0) p->frequency_hz = row[i];
                else if (w == 1) p->damping = row[i];
                else p->generalized_mass = row[i];
            }
        }
    }
    fa_free(x->a, row);
    const cJSON *sh = cJSON_GetObjectItemCaseSensitive(m, "shapes");
    j = 0;
    for (const cJSON *c = sh ? sh->child : NULL; c && j < nt; c = c->next, j++) {
        size_t i = 0;
        for (const cJSON *e = c->child; e && i < nm; e = e->next, i++) {
            char path[64];
            snprintf(path, sizeof path, "modes.shapes[%zu][%zu]", j, i);
            fill(x, e, r->shapes + (j * nm + i) * ns, ns, path);
        }
    }
}

/* envelope.margin (non-empty) and its time, plane and criterion into r->env_margins. */
static void read_node_margins(R *x, const cJSON *e, const cJSON *am, fa_result *r, size_t n)
{
    r->env_margins = fa_calloc(x->a, n, sizeof *r->env_margins);
    double *mt = alloc(x, n), *mm = alloc(x, n);
    if (r->env_margins && mt && mm) {
        const cJSON *at = cJSON_GetObjectItemCaseSensitive(e, "margin_time");
        const cJSON *ap = cJSON_GetObjectItemCaseSensitive(e, "margin_plane");
        const cJSON *ac = cJSON_GetObjectItemCaseSensitive(e, "margin_criterion");
        for (size_t s = 0; s < n; s++) mm[s] = mt[s] = NAN;
        fill(x, am, mm, n, "envelope.margin");
        if (count(at)) fill(x, at, mt, n, "envelope.margin_time");
        for (size_t s = 0; s < n; s++)
            r->env_margins[s] = (fa_margin){r->env_station[s], mm[s], mt[s],
                                            plane_of(cJSON_GetArrayItem(ap, (int)s)),
                                            criterion_of(cJSON_GetArrayItem(ac, (int)s)), NAN,
                                            NAN};
    } else {
        x->oom = 1;
    }
    fa_free(x->a, mt);
    fa_free(x->a, mm);
}

static void read_envelope(R *x, const cJSON *doc, fa_result *r)
{
    const cJSON *e = cJSON_GetObjectItemCaseSensitive(doc, "envelope");
    const cJSON *st = cJSON_GetObjectItemCaseSensitive(e, "station");
    size_t n = count(st);
    r->n_env = n;
    r->env_station = alloc(x, n);
    r->env_max = alloc(x, n);
    r->env_min = alloc(x, n);
    r->env_at_maxq = alloc(x, n);
    if (!r->env_station || !r->env_max || !r->env_min || !r->env_at_maxq || !n) return;
    fill(x, st, r->env_station, n, "envelope.station");
    fill(x, cJSON_GetObjectItemCaseSensitive(e, "max"), r->env_max, n, "envelope.max");
    fill(x, cJSON_GetObjectItemCaseSensitive(e, "min"), r->env_min, n, "envelope.min");
    fill(x, cJSON_GetObjectItemCaseSensitive(e, "at_max_q"), r->env_at_maxq, n,
         "envelope.at_max_q");
    /* the loads of both planes along the body; absent (an older document): not drawn */
    const struct {
        const char *k;
        double **v;
    } more[] = {
        {"yaw_max", &r->env_yaw_max}, {"yaw_min", &r->env_yaw_min},
        {"resultant_max", &r->env_res_max}, {"axial_max", &r->env_axial_max},
        {"axial_min", &r->env_axial_min}, {"line_load_compression", &r->env_line_comp},
        {"line_load_tension", &r->env_line_tens},
        {"allowable_line_compression", &r->allow_line_comp},
        {"allowable_line_tension", &r->allow_line_tens}, {"allowable_moment", &r->allow_moment},
    };
    for (size_t i = 0; i < sizeof more / sizeof more[0]; i++) {
        const cJSON *a = cJSON_GetObjectItemCaseSensitive(e, more[i].k);
        if (!count(a)) continue; /* absent, or written empty (no data) */
        char path[64];
        snprintf(path, sizeof path, "envelope.%s", more[i].k);
        if (!(*more[i].v = alloc(x, n))) return;
        fill(x, a, *more[i].v, n, path);
    }
    const cJSON *am = cJSON_GetObjectItemCaseSensitive(e, "margin");
    if (count(am)) read_node_margins(x, e, am, r, n);
    static const char *const dk[2] = {"distribution", "distribution_yaw"};
    double **dist[2] = {&r->bend_dist, &r->bend_dist_yaw};
    for (int w = 0; w < 2; w++) {
        const cJSON *d = cJSON_GetObjectItemCaseSensitive(e, dk[w]);
        if (!cJSON_IsArray(d)) continue;
        char path[64];
        if (count(d) != r->n_out) {
            snprintf(path, sizeof path, "envelope.%s", dk[w]);
            api_issues_add(x->is, path, "has %zu samples, expected %zu", count(d), r->n_out);
            x->bad = 1;
            return;
        }
        *dist[w] = alloc(x, r->n_out * n);
        size_t k = 0;
        for (const cJSON *c = d->child; c && *dist[w]; c = c->next, k++) {
            snprintf(path, sizeof path, "envelope.%s[%zu]", dk[w], k);
            if (!fill(x, c, *dist[w] + k * n, n, path)) break;
        }
    }
}

int api_result_parse(const char *json, size_t len, fa_result **out, api_job **job_out,
                     api_issues *issues)
{
    if (out) *out = NULL;
    if (job_out) *job_out = NULL;
    api_issues local;
    api_issues_init(&local);
    R x = {issues ? issues : &local, 0, 0, fa_alloc_default()};
    cJSON *doc = api_json_parse(json, len, x.is);
    if (!doc) {
        api_issues_free(&local);
        return FA_ESPEC;
    }
    fa_result *r = NULL;
    int rc = FA_OK;
    const cJSON *hist = cJSON_GetObjectItemCaseSensitive(doc, "histories");
    const cJSON *t = cJSON_GetObjectItemCaseSensitive(hist, "t");
    if (!cJSON_IsObject(doc) || !cJSON_IsArray(t)) {
        api_issues_add(x.is, cJSON_IsObject(hist) ? "histories.t" : "histories",
                       "not a flexascent result document (needs histories.t)");
        rc = FA_ESPEC;
        goto done;
    }
    r = fa_calloc(x.a, 1, sizeof *r);
    if (!r) { rc = FA_ENOMEM; goto done; }
    r->alloc = x.a;
    const cJSON *us = cJSON_GetObjectItemCaseSensitive(doc, "unit_system");
    r->units = cJSON_IsString(us) && strcmp(us->valuestring, "SI") == 0 ? FA_UNITS_SI
                                                                         : FA_UNITS_US;
    r->n_out = r->cap_out = count(t);
    read_summary(&x, cJSON_GetObjectItemCaseSensitive(doc, "summary"), r);
    /* wind_qc.gaps: the interpolated stretches the wind figure marks */
    const cJSON *qc = cJSON_GetObjectItemCaseSensitive(doc, "wind_qc");
    const cJSON *gaps = cJSON_GetObjectItemCaseSensitive(qc, "gaps");
    for (const cJSON *g = cJSON_IsArray(gaps) ? gaps->child : NULL;
         g && r->n_wind_gaps < FA_WIND_GAPS_MAX; g = g->next) {
        double gb = get_num(g, "bottom"), gt = get_num(g, "top");
        if (!(isfinite(gb) && isfinite(gt) && gt > gb)) continue;
        r->wind_gaps[r->n_wind_gaps][0] = gb;
        r->wind_gaps[r->n_wind_gaps++][1] = gt;
    }
    read_layout(&x, doc, r);
    if (!x.oom) read_histories(&x, hist, r);
    if (!x.oom) read_modes(&x, doc, r);
    if (!x.oom) read_envelope(&x, doc, r);
    const cJSON *g = cJSON_GetObjectItemCaseSensitive(doc, "geometry");
    r->length = get_num(g, "length");
    r->diameter = get_num(g, "diameter");
    r->nose_length = get_num(g, "nose_length");
    r->gimbal_station = get_num(g, "gimbal_station");
    const cJSON *w = cJSON_GetObjectItemCaseSensitive(doc, "warnings");
    for (const cJSON *c = w ? w->child : NULL; c; c = c->next) {
        if (r->n_warnings >= sizeof r->warnings / sizeof r->warnings[0]) break;
        const cJSON *p = cJSON_GetObjectItemCaseSensitive(c, "path");
        const cJSON *m = cJSON_GetObjectItemCaseSensitive(c, "message");
        snprintf(r->warnings[r->n_warnings].path, sizeof r->warnings[0].path, "%s",
                 cJSON_IsString(p) ? p->valuestring : "");
        snprintf(r->warnings[r->n_warnings].message, sizeof r->warnings[0].message, "%s",
                 cJSON_IsString(m) ? m->valuestring : "");
        r->n_warnings++;
    }
    if (x.oom) { rc = FA_ENOMEM; goto done; }
    if (x.bad) { rc = FA_ESPEC; goto done; }
    const cJSON *spec = cJSON_GetObjectItemCaseSensitive(doc, "spec");
    if (job_out && spec) {
        api_sb b;
        api_sb_init(&b);
        api_sb_cjson(&b, spec);
        char *text = api_sb_take(&b);
        if (!text) { rc = FA_ENOMEM; goto done; }
        api_issues sub;
        api_issues_init(&sub);
        rc = api_job_parse(text, strlen(text), job_out, &sub);
        for (size_t i = 0; i < sub.n; i++) {
            char path[sizeof sub.items[i].path + 8];
            snprintf(path, sizeof path, "spec%s%s", sub.items[i].path[0] ? "." : "",
                     sub.items[i].path);
            api_issues_add(x.is, path, "%s", sub.items[i].message);
        }
        api_issues_free(&sub);
        free(text);
    }
done:
    cJSON_Delete(doc);
    api_issues_free(&local);
    if (rc != FA_OK) {
        fa_result_free(&r);
        return rc;
    }
    if (out) *out = r;
    else fa_result_free(&r);
    return FA_OK;
}
