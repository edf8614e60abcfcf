/* fa_result -> result document JSON (docs/results.md) and histories CSV.
 * Numbers are printed with the shortest text that reads back exactly (api_fmt_num), so a
 * result written by the daemon and one written by the CLI compare value for value; non-finite
 * values (the last sample of a failed flight) become null in JSON and an empty cell in CSV. */
#include "internal.h"
#include "spec_job.h"
#include "result_vars.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* ---- variables -------------------------------------------------------------------------- */

const api_var api_vars[API_N_VARS] = {
#define X(id, name, unit) {name, unit, API_V_SCALAR, id},
    FA_HIST_LIST(X)
#undef X
    {"mode_q", "L", API_V_MODE, 0},
    {"mode_qdot", "L/s", API_V_MODE, 1},
    {"mode_q_yaw", "L", API_V_MODE, 2},
    {"mode_qdot_yaw", "L/s", API_V_MODE, 3},
    {"slosh", "L", API_V_SLOSH, 0},
    {"slosh_station", "L", API_V_SLOSH, 1},
    {"slosh_yaw", "L", API_V_SLOSH, 2},
    {"bending_moment", "F*L", API_V_STATION, 0},
    {"shear", "F", API_V_STATION, 1},
    {"bending_moment_md", "F*L", API_V_STATION, 2},
    {"bending_moment_yaw", "F*L", API_V_STATION, 3},
    {"shear_yaw", "F", API_V_STATION, 4},
    {"bending_moment_resultant", "F*L", API_V_STATION, 5},
    {"shear_resultant", "F", API_V_STATION, 6},
    {"axial_force", "F", API_V_STATION, 7},
    {"line_load_compression", "F/L", API_V_STATION, 8},
    {"line_load_tension", "F/L", API_V_STATION, 9},
    {"margin", "1", API_V_STATION, 10},
    {"closure_moment", "F*L", API_V_CLOSURE, 0},
    {"closure_shear", "F", API_V_CLOSURE, 1},
    {"closure_axial", "F", API_V_CLOSURE, 2},
};
const size_t api_n_vars = sizeof api_vars / sizeof api_vars[0];

double **api_var_slot(fa_result *r, const api_var *v)
{
    double **mode[] = {&r->mode_q, &r->mode_qdot, &r->mode_q_yaw, &r->mode_qdot_yaw};
    double **slosh[] = {&r->slosh, &r->slosh_station, &r->slosh_yaw};
    double **station[] = {&r->bending, &r->shear, &r->bending_md, &r->bending_yaw,
                          &r->shear_yaw, &r->bending_res, &r->shear_res, &r->axial,
                          &r->line_comp, &r->line_tens, &r->margin};
    double **closure[] = {&r->closure_moment, &r->closure_shear, &r->closure_axial};
    switch (v->kind) {
    case API_V_SCALAR: return &r->hist[v->id];
    case API_V_MODE: return mode[v->id];
    case API_V_SLOSH: return slosh[v->id];
    case API_V_STATION: return station[v->id];
    default: return closure[v->id];
    }
}

size_t api_var_components(const fa_result *r, const api_var *v)
{
    switch (v->kind) {
    case API_V_MODE: return r->n_modes;
    case API_V_SLOSH: return r->n_slosh;
    case API_V_STATION: return r->n_stations;
    default: return 1;
    }
}

int api_var_is_array(const api_var *v)
{
    return v->kind == API_V_MODE || v->kind == API_V_SLOSH || v->kind == API_V_STATION;
}

const api_var *api_var_find(const char *name, size_t len)
{
    for (size_t i = 0; i < api_n_vars; i++)
        if (strlen(api_vars[i].name) == len && strncmp(api_vars[i].name, name, len) == 0)
            return &api_vars[i];
    return NULL;
}

/* Selection: sel[i] nonzero when api_vars[i] is chosen.  NULL or "" = all.  Unknown names
 * are issues (all of them). Returns 0 on success. */
static int select_vars(const char *variables, unsigned char *sel, api_issues *is)
{
    if (!variables || !*variables) {
        memset(sel, 1, api_n_vars);
        return 0;
    }
    memset(sel, 0, api_n_vars);
    int bad = 0, any = 0;
    const char *s = variables;
    for (;;) {
        const char *e = strchr(s, ',');
        if (!e) e = s + strlen(s);
        const char *a = s, *b = e;
        while (a < b && (*a == ' ' || *a == '\t')) a++;
        while (b > a && (b[-1] == ' ' || b[-1] == '\t')) b--;
        if (b > a) {
            const api_var *v = api_var_find(a, (size_t)(b - a));
            if (v) {
                sel[v - api_vars] = 1;
                any = 1;
            } else {
                api_issues_add(is, "variables", "unknown variable \"%.*s\"", (int)(b - a), a);
                bad = 1;
            }
        }
        if (!*e) break;
        s = e + 1;
    }
    if (!bad && !any) {
        api_issues_add(is, "variables", "no variable named");
        bad = 1;
    }
    return bad ? -1 : 0;
}

/* ---- JSON pieces ------------------------------------------------------------------------ */

static void key(api_sb *b, const char *k)
{
    api_sb_str(b, k);
    api_sb_putc(b, ':');
}

static void kv_num(api_sb *b, const char *k, double v)
{
    key(b, k);
    api_sb_num(b, v);
}

static void nums(api_sb *b, const double *v, size_t n, size_t stride)
{
    api_sb_putc(b, '[');
    for (size_t k = 0; k < n; k += stride) {
        if (k) api_sb_putc(b, ',');
        api_sb_num_exact(b, v[k]);
    }
    api_sb_putc(b, ']');
}

static void peak(api_sb *b, const char *k, const fa_peak *p)
{
    key(b, k);
    api_sb_putc(b, '{');
    kv_num(b, "value", p->value);
    api_sb_putc(b, ',');
    kv_num(b, "time", p->time);
    api_sb_putc(b, ',');
    kv_num(b, "mach", p->mach);
    api_sb_putc(b, ',');
    kv_num(b, "altitude", p->altitude);
    api_sb_putc(b, '}');
}

const char *api_status_name(int status)
{
    if (status == FA_OK || status == FA_REACHED_END) return "successful";
    if (status == FA_CANCELLED) return "cancelled";
    return "failed";
}

static void station_peaks(api_sb *b, const fa_station_peak *pk, size_t n)
{
    api_sb_putc(b, '[');
    for (size_t i = 0; i < n && pk; i++) {
        const fa_station_peak *p = &pk[i];
        if (i) api_sb_putc(b, ',');
        api_sb_putc(b, '{');
        kv_num(b, "station", p->station);
        api_sb_putc(b, ',');
        kv_num(b, "max", p->max);
        api_sb_putc(b, ',');
        kv_num(b, "min", p->min);
        api_sb_putc(b, ',');
        kv_num(b, "time_of_max", p->time_of_max);
        api_sb_putc(b, ',');
        kv_num(b, "time_of_min", p->time_of_min);
        api_sb_putc(b, '}');
    }
    api_sb_putc(b, ']');
}

/* The unit class of a criterion's applied and allowable values (as the engine holds them). */
static const char *crit_unit(int criterion)
{
    switch (criterion) {
    case FA_CRIT_LINE_COMPRESSION:
    case FA_CRIT_LINE_TENSION: return "F/L";
    case FA_CRIT_BENDING: return "F*L";
    case FA_CRIT_GIMBAL: return "deg";
    case FA_CRIT_GIMBAL_RATE: return "deg/s";
    case FA_CRIT_Q_ALPHA: return "F/L2*deg";
    case FA_CRIT_WIND_TABLE: return "L";
    case FA_CRIT_FLIGHT:
    case FA_CRIT_SATURATION: return "s";
    default: return "1";
    }
}

static void kv_str_or_null(api_sb *b, const char *k, const char *v)
{
    key(b, k);
    if (v && *v) api_sb_str(b, v);
    else api_sb_puts(b, "null");
}

/* {"station", "margin", "time", "plane", "criterion", "applied", "allowable", "unit"} */
static void margin_obj(api_sb *b, const fa_margin *g, fa_units u)
{
    api_sb_putc(b, '{');
    kv_num(b, "station", g->station);
    api_sb_putc(b, ',');
    kv_num(b, "margin", g->margin);
    api_sb_putc(b, ',');
    kv_num(b, "time", g->time);
    api_sb_putc(b, ',');
    kv_str_or_null(b, "plane", fa_plane_name(g->plane));
    api_sb_putc(b, ',');
    kv_str_or_null(b, "criterion", fa_criterion_name(g->criterion));
    api_sb_putc(b, ',');
    kv_num(b, "applied", g->applied);
    api_sb_putc(b, ',');
    kv_num(b, "allowable", g->allowable);
    api_sb_putc(b, ',');
    kv_str_or_null(b, "unit", g->criterion >= 0 ? fa_unit_label(crit_unit(g->criterion), u) : NULL);
    api_sb_putc(b, '}');
}

static void verdict(api_sb *b, const fa_result *r)
{
    const fa_verdict *v = &r->verdict;
    fa_units u = r->units;
    key(b, "verdict");
    api_sb_printf(b, "{\"assessed\":%s,\"go\":%s,", v->assessed ? "true" : "false",
                  !v->assessed ? "null" : v->go ? "true" : "false");
    kv_num(b, "factor_of_safety", v->assessed ? v->factor_of_safety : NAN);
    api_sb_puts(b, ",\"window\":{");
    kv_num(b, "t0", v->window_t0);
    api_sb_putc(b, ',');
    kv_num(b, "t1", v->window_t1);
    api_sb_puts(b, "},\"violations\":[");
    for (size_t i = 0; i < v->n_violations; i++) {
        const fa_violation *x = &v->violations[i];
        if (i) api_sb_putc(b, ',');
        api_sb_putc(b, '{');
        kv_str_or_null(b, "criterion", fa_criterion_name(x->criterion));
        api_sb_putc(b, ',');
        kv_num(b, "station", x->station);
        api_sb_putc(b, ',');
        kv_num(b, "station_from", x->station_from);
        api_sb_putc(b, ',');
        kv_num(b, "station_to", x->station_to);
        api_sb_putc(b, ',');
        kv_str_or_null(b, "plane", fa_plane_name(x->plane));
        api_sb_putc(b, ',');
        kv_num(b, "time", x->time);
        api_sb_putc(b, ',');
        kv_num(b, "applied", x->applied);
        api_sb_putc(b, ',');
        kv_num(b, "allowable", x->allowable);
        api_sb_putc(b, ',');
        kv_num(b, "margin", x->margin);
        api_sb_putc(b, ',');
        kv_str_or_null(b, "unit", fa_unit_label(crit_unit(x->criterion), u));
        api_sb_putc(b, '}');
    }
    api_sb_puts(b, "],\"controlling\":");
    margin_obj(b, &v->controlling, u);
    api_sb_puts(b, ",\"gimbal\":{");
    peak(b, "max", &v->max_gimbal);
    api_sb_putc(b, ',');
    kv_str_or_null(b, "plane", fa_plane_name(v->max_gimbal_plane));
    api_sb_putc(b, ',');
    kv_num(b, "allowable", v->gimbal_allowable);
    api_sb_putc(b, ',');
    kv_num(b, "saturation_time", v->saturation_time);
    api_sb_putc(b, ',');
    kv_num(b, "saturation_duration", v->saturation_duration);
    api_sb_putc(b, ',');
    kv_str_or_null(b, "saturation_plane", fa_plane_name(v->saturation_plane));
    api_sb_puts(b, "},\"gimbal_rate\":{");
    peak(b, "max", &v->max_gimbal_rate);
    api_sb_putc(b, ',');
    kv_str_or_null(b, "plane", fa_plane_name(v->max_gimbal_rate_plane));
    api_sb_putc(b, ',');
    kv_num(b, "allowable", v->gimbal_rate_allowable > 0 ? v->gimbal_rate_allowable : NAN);
    api_sb_puts(b, "},\"q_alpha\":{");
    peak(b, "max", &v->max_q_alpha);
    api_sb_putc(b, ',');
    kv_str_or_null(b, "plane", fa_plane_name(v->max_q_alpha_plane));
    api_sb_putc(b, ',');
    kv_num(b, "allowable", v->q_alpha_allowable > 0 ? v->q_alpha_allowable : NAN);
    api_sb_puts(b, "},\"units\":{\"gimbal\":\"deg\",\"gimbal_rate\":\"deg/s\",\"q_alpha\":");
    api_sb_str(b, fa_unit_label("F/L2*deg", u));
    api_sb_puts(b, ",\"time\":\"s\",\"station\":");
    api_sb_str(b, fa_unit_label("L", u));
    api_sb_puts(b, "}}");
}

/* The first sample above altitude top (n_out when none). */
static size_t first_above(const fa_result *r, double top)
{
    size_t k = 0;
    while (k < r->n_out && !(r->hist[FA_H_ALTITUDE][k] > top)) k++;
    return k;
}

/* {value, time, altitude} of history h's largest magnitude, or null without samples. */
static void flown_peak(api_sb *b, const fa_result *r, int h)
{
    size_t best = r->n_out;
    for (size_t k = 0; k < r->n_out; k++)
        if (best == r->n_out || fabs(r->hist[h][k]) > fabs(r->hist[h][best])) best = k;
    if (best == r->n_out) {
        api_sb_puts(b, "null");
        return;
    }
    api_sb_puts(b, "{\"value\":");
    api_sb_num(b, r->hist[h][best]);
    api_sb_puts(b, ",\"time\":");
    api_sb_num(b, r->hist[FA_H_T][best]);
    api_sb_puts(b, ",\"altitude\":");
    api_sb_num(b, r->hist[FA_H_ALTITUDE][best]);
    api_sb_putc(b, '}');
}

/* summary.wind: the profile's own figures (a wind read by libfawind) and the peaks flown. */
static void summary_wind(api_sb *b, const api_job *job, const fa_result *r)
{
    api_sb_puts(b, ",\"wind\":");
    if (!job || !job->wind_stats_json) {
        api_sb_puts(b, "null");
        return;
    }
    api_sb_putc(b, '{');
    api_sb_puts(b, job->wind_stats_json);
    api_sb_puts(b, ",\"headwind_flown\":");
    flown_peak(b, r, FA_H_WIND);
    api_sb_puts(b, ",\"crosswind_flown\":");
    flown_peak(b, r, FA_H_CROSSWIND);
    api_sb_putc(b, '}');
}

/* wind_qc (docs/results.md): the QC of a wind read by libfawind and when the flight left it. */
static void wind_qc(api_sb *b, const api_job *job, const fa_result *r)
{
    if (!job || !job->wind_qc_json) return;
    api_sb_puts(b, ",\"wind_qc\":{");
    api_sb_puts(b, job->wind_qc_json);
    double hmax = -INFINITY;
    for (size_t k = 0; k < r->n_out; k++) hmax = fmax(hmax, r->hist[FA_H_ALTITUDE][k]);
    api_sb_puts(b, ",\"max_altitude\":");
    api_sb_num(b, hmax);
    api_sb_puts(b, ",\"above_top_length\":");
    api_sb_num(b, hmax > job->wind_top ? hmax - job->wind_top : 0.0);
    size_t k = first_above(r, job->wind_top);
    /* above_top "refuse" and the flight left the profile: NO-GO (a wind_table violation) */
    api_sb_printf(b, ",\"refused\":%s",
                  job->spec.allowables.wind_cover_flight && k < r->n_out ? "true" : "false");
    api_sb_puts(b, ",\"left_table\":");
    if (k < r->n_out) {
        api_sb_puts(b, "{\"time\":");
        api_sb_num(b, r->hist[FA_H_T][k]);
        api_sb_puts(b, ",\"altitude\":");
        api_sb_num(b, r->hist[FA_H_ALTITUDE][k]);
        api_sb_putc(b, '}');
    } else {
        api_sb_puts(b, "null");
    }
    api_sb_putc(b, '}');
}

static void summary(api_sb *b, const api_job *job, const fa_result *r)
{
    key(b, "summary");
    api_sb_putc(b, '{');
    peak(b, "max_q", &r->max_q);
    api_sb_putc(b, ',');
    peak(b, "max_alpha", &r->max_alpha);
    api_sb_putc(b, ',');
    peak(b, "max_alpha_rigid", &r->max_alpha_rigid);
    api_sb_putc(b, ',');
    peak(b, "max_gimbal", &r->max_gimbal);
    api_sb_putc(b, ',');
    peak(b, "max_beta", &r->max_beta);
    api_sb_putc(b, ',');
    peak(b, "max_alpha_total", &r->max_alpha_total);
    api_sb_putc(b, ',');
    peak(b, "max_q_alpha", &r->max_q_alpha);
    api_sb_putc(b, ',');
    peak(b, "max_gimbal_total", &r->max_gimbal_total);
    api_sb_printf(b, ",\"planes\":%zu", r->n_planes ? r->n_planes : 1);
    api_sb_puts(b, ",\"wind_table\":");
    if (isfinite(r->wind_bottom) && isfinite(r->wind_top)) {
        api_sb_puts(b, "{\"bottom\":");
        api_sb_num(b, r->wind_bottom);
        api_sb_puts(b, ",\"top\":");
        api_sb_num(b, r->wind_top);
        api_sb_putc(b, '}');
    } else {
        api_sb_puts(b, "null");
    }
    summary_wind(b, job, r);
    api_sb_puts(b, ",\"stations\":");
    station_peaks(b, r->peaks, r->n_stations);
    api_sb_puts(b, ",\"stations_yaw\":");
    station_peaks(b, r->peaks_yaw, r->n_stations);
    api_sb_puts(b, ",\"stations_resultant\":");
    station_peaks(b, r->peaks_res, r->n_stations);
    api_sb_puts(b, ",\"stations_axial\":");
    station_peaks(b, r->peaks_axial, r->n_stations);
    api_sb_puts(b, ",\"margins\":[");
    for (size_t i = 0; i < r->n_stations && r->margins; i++) {
        if (i) api_sb_putc(b, ',');
        margin_obj(b, &r->margins[i], r->units);
    }
    api_sb_puts(b, "],");
    verdict(b, r);
    api_sb_putc(b, ',');
    if (r->rigid_peaks && r->peaks) {
        /* the same flight rigid (no modes, no slosh): how much the elastic response adds */
        api_sb_puts(b, "\"rigid_comparison\":{");
        peak(b, "max_q", &r->rigid_max_q);
        api_sb_puts(b, ",\"stations\":");
        station_peaks(b, r->rigid_peaks, r->n_stations);
        api_sb_puts(b, ",\"peak_ratio\":[");
        for (size_t i = 0; i < r->n_stations; i++) {
            double fl = fmax(fabs(r->peaks[i].max), fabs(r->peaks[i].min));
            double rg = fmax(fabs(r->rigid_peaks[i].max), fabs(r->rigid_peaks[i].min));
            if (i) api_sb_putc(b, ',');
            api_sb_num(b, rg > 0 ? fl / rg : 0.0);
        }
        api_sb_puts(b, "]},");
    }
    size_t nm = r->n_modes < FA_MAX_MODES ? r->n_modes : FA_MAX_MODES;
    size_t ns = r->n_slosh < FA_MAX_SLOSH ? r->n_slosh : FA_MAX_SLOSH;
    key(b, "max_mode_q");
    nums(b, r->max_mode_q, nm, 1);
    api_sb_putc(b, ',');
    key(b, "max_slosh");
    nums(b, r->max_slosh, ns, 1);
    api_sb_puts(b, ",\"solver\":{");
    key(b, "method");
    api_sb_str(b, r->method ? r->method : "");
    api_sb_printf(b, ",\"steps\":%lu,\"rejected_steps\":%lu,\"rhs_evaluations\":%lu,",
                  r->stats.steps, r->stats.rejected_steps, r->stats.rhs_evaluations);
    kv_num(b, "min_dt", r->stats.min_dt_used);
    api_sb_putc(b, ',');
    kv_num(b, "max_dt", r->stats.max_dt_used);
    api_sb_putc(b, ',');
    kv_num(b, "wall_seconds", r->wall_seconds);
    api_sb_puts(b, "},");
    key(b, "samples");
    api_sb_printf(b, "%zu,", r->n_out);
    key(b, "status");
    api_sb_str(b, api_status_name(r->status));
    api_sb_printf(b, ",\"status_code\":%d", r->status);
    if (strcmp(api_status_name(r->status), "successful") != 0) {
        api_sb_putc(b, ',');
        key(b, "reason");
        api_sb_str(b, r->reason[0] ? r->reason : fa_strerror(r->status));
    }
    api_sb_putc(b, '}');
}

static void units(api_sb *b, const fa_result *r, const unsigned char *sel)
{
    key(b, "units");
    api_sb_putc(b, '{');
    int first = 1;
    for (size_t i = 0; i < api_n_vars; i++) {
        if (!sel[i]) continue;
        if (!first) api_sb_putc(b, ',');
        first = 0;
        key(b, api_vars[i].name);
        api_sb_str(b, fa_unit_label(api_vars[i].unit, r->units));
    }
    api_sb_putc(b, '}');
}

static void histories(api_sb *b, const fa_result *r, const unsigned char *sel, size_t stride)
{
    key(b, "histories");
    api_sb_putc(b, '{');
    int first = 1;
    for (size_t i = 0; i < api_n_vars; i++) {
        if (!sel[i]) continue;
        const api_var *v = &api_vars[i];
        const double *base = *api_var_slot((fa_result *)r, v);
        if (!first) api_sb_putc(b, ',');
        first = 0;
        key(b, v->name);
        if (api_var_is_array(v)) {
            size_t nc = api_var_components(r, v);
            api_sb_putc(b, '[');
            for (size_t c = 0; c < nc; c++) {
                if (c) api_sb_putc(b, ',');
                if (base) nums(b, base + c * r->cap_out, r->n_out, stride);
                else api_sb_puts(b, "[]");
            }
            api_sb_putc(b, ']');
        } else if (base) {
            nums(b, base, r->n_out, stride);
        } else {
            api_sb_puts(b, "[]");
        }
    }
    api_sb_putc(b, '}');
}

static void layout(api_sb *b, const fa_result *r)
{
    key(b, "layout");
    api_sb_printf(b, "{\"samples\":%zu,\"modes\":%zu,\"slosh\":%zu,\"stations\":", r->n_out,
                  r->n_modes, r->n_slosh);
    nums(b, r->stations, r->stations ? r->n_stations : 0, 1);
    api_sb_puts(b, ",\"slosh_names\":[");
    for (size_t i = 0; i < r->n_slosh; i++) {
        if (i) api_sb_putc(b, ',');
        char name[33];
        memcpy(name, r->slosh_names ? r->slosh_names[i] : "", r->slosh_names ? 32 : 1);
        name[32] = 0;
        api_sb_str(b, name);
    }
    api_sb_puts(b, "]}");
}

static void modes(api_sb *b, const fa_result *r)
{
    size_t nt = r->modes ? r->n_mode_times : 0, nm = r->n_modes;
    size_t ns = r->shape_stations ? r->n_shape_stations : 0;
    key(b, "modes");
    api_sb_puts(b, "{\"time\":[");
    for (size_t j = 0; j < nt; j++) {
        if (j) api_sb_putc(b, ',');
        api_sb_num(b, nm ? r->modes[j * nm].time : NAN);
    }
    api_sb_putc(b, ']');
    static const char *const what[3] = {"frequency", "damping", "generalized_mass"};
    for (int w = 0; w < 3; w++) {
        api_sb_putc(b, ',');
        key(b, what[w]);
        api_sb_putc(b, '[');
        for (size_t j = 0; j < nt; j++) {
            if (j) api_sb_putc(b, ',');
            api_sb_putc(b, '[');
            for (size_t i = 0; i < nm; i++) {
                const fa_mode_point *p = &r->modes[j * nm + i];
                if (i) api_sb_putc(b, ',');
                api_sb_num(b, w == 0 ? p->frequency_hz : w == 1 ? p->damping
                                                                : p->generalized_mass);
            }
            api_sb_putc(b, ']');
        }
        api_sb_putc(b, ']');
    }
    api_sb_putc(b, ',');
    key(b, "stations");
    nums(b, r->shape_stations, ns, 1);
    api_sb_puts(b, ",\"shapes\":[");
    for (size_t j = 0; j < nt && r->shapes; j++) {
        if (j) api_sb_putc(b, ',');
        api_sb_putc(b, '[');
        for (size_t i = 0; i < nm; i++) {
            if (i) api_sb_putc(b, ',');
            nums(b, r->shapes + (j * nm + i) * ns, ns, 1);
        }
        api_sb_putc(b, ']');
    }
    api_sb_puts(b, "],\"units\":{\"frequency\":\"Hz\",\"damping\":\"1\",\"generalized_mass\":");
    api_sb_str(b, fa_unit_label("M", r->units));
    api_sb_puts(b, ",\"stations\":");
    api_sb_str(b, fa_unit_label("L", r->units));
    api_sb_puts(b, "}}");
}

static void envelope(api_sb *b, const fa_result *r, size_t stride)
{
    size_t n = r->env_station ? r->n_env : 0;
    key(b, "envelope");
    api_sb_putc(b, '{');
    key(b, "station");
    nums(b, r->env_station, n, 1);
    api_sb_putc(b, ',');
    key(b, "max");
    nums(b, r->env_max, r->env_max ? n : 0, 1);
    api_sb_putc(b, ',');
    key(b, "min");
    nums(b, r->env_min, r->env_min ? n : 0, 1);
    api_sb_putc(b, ',');
    key(b, "at_max_q");
    nums(b, r->env_at_maxq, r->env_at_maxq ? n : 0, 1);
    const struct {
        const char *k;
        const double *v;
    } more[] = {
        {"yaw_max", r->env_yaw_max}, {"yaw_min", r->env_yaw_min},
        {"resultant_max", r->env_res_max}, {"axial_max", r->env_axial_max},
        {"axial_min", r->env_axial_min}, {"line_load_compression", r->env_line_comp},
        {"line_load_tension", r->env_line_tens},
        {"allowable_line_compression", r->allow_line_comp},
        {"allowable_line_tension", r->allow_line_tens}, {"allowable_moment", r->allow_moment},
    };
    for (size_t i = 0; i < sizeof more / sizeof more[0]; i++) {
        api_sb_putc(b, ',');
        key(b, more[i].k);
        nums(b, more[i].v, more[i].v ? n : 0, 1);
    }
    /* each node's least margin over the assessment window, when and of what */
    static const char *const mk[] = {"margin", "margin_time", "margin_plane", "margin_criterion"};
    for (int w = 0; w < 4; w++) {
        api_sb_putc(b, ',');
        key(b, mk[w]);
        api_sb_putc(b, '[');
        for (size_t s = 0; s < n && r->env_margins; s++) {
            const fa_margin *g = &r->env_margins[s];
            if (s) api_sb_putc(b, ',');
            if (w == 0) api_sb_num_exact(b, g->margin);
            else if (w == 1) api_sb_num_exact(b, g->time);
            else {
                const char *nm = w == 2 ? fa_plane_name(g->plane) : fa_criterion_name(g->criterion);
                if (*nm) api_sb_str(b, nm);
                else api_sb_puts(b, "null");
            }
        }
        api_sb_putc(b, ']');
    }
    const double *dist[2] = {r->bend_dist, r->bend_dist_yaw};
    static const char *const dk[2] = {"distribution", "distribution_yaw"};
    for (int d = 0; d < 2; d++) {
        if (!dist[d]) continue;
        api_sb_puts(b, ",");
        key(b, dk[d]);
        api_sb_putc(b, '[');
        for (size_t k = 0; k < r->n_out; k += stride) {
            if (k) api_sb_putc(b, ',');
            nums(b, dist[d] + k * r->n_env, n, 1);
        }
        api_sb_putc(b, ']');
    }
    api_sb_puts(b, ",\"units\":{\"station\":");
    api_sb_str(b, fa_unit_label("L", r->units));
    api_sb_puts(b, ",\"moment\":");
    api_sb_str(b, fa_unit_label("F*L", r->units));
    api_sb_puts(b, ",\"force\":");
    api_sb_str(b, fa_unit_label("F", r->units));
    api_sb_puts(b, ",\"line_load\":");
    api_sb_str(b, fa_unit_label("F/L", r->units));
    api_sb_puts(b, "}}");
}

static void geometry(api_sb *b, const fa_result *r)
{
    key(b, "geometry");
    api_sb_putc(b, '{');
    kv_num(b, "length", r->length);
    api_sb_putc(b, ',');
    kv_num(b, "diameter", r->diameter);
    api_sb_putc(b, ',');
    kv_num(b, "nose_length", r->nose_length);
    api_sb_putc(b, ',');
    kv_num(b, "gimbal_station", r->gimbal_station);
    api_sb_putc(b, '}');
}

static void warnings(api_sb *b, const api_job *job, const fa_result *r)
{
    key(b, "warnings");
    api_sb_putc(b, '[');
    size_t n = r->n_warnings;
    if (n > sizeof r->warnings / sizeof r->warnings[0]) n = sizeof r->warnings / sizeof r->warnings[0];
    for (size_t i = 0; i < n; i++) {
        if (i) api_sb_putc(b, ',');
        char path[sizeof r->warnings[0].path + 64];
        api_sb_puts(b, "{\"path\":");
        const char *w = r->warnings[i].path;
        /* a wind read from a file: its tables are the file's, named by the member given */
        if (job && job->wind_src[0] && (!strncmp(w, "wind", 4) || !strncmp(w, "crosswind", 9)))
            api_sb_str(b, job->wind_src);
        else
            api_sb_str(b, api_spec_path(w, path, sizeof path));
        api_sb_puts(b, ",\"message\":");
        api_sb_str(b, r->warnings[i].message);
        api_sb_putc(b, '}');
    }
    api_sb_putc(b, ']');
}

char *api_result_json_select(const api_job *job, const fa_result *r, const char *variables,
                             size_t stride, api_issues *issues)
{
    if (!r) return NULL;
    unsigned char sel[API_N_VARS];
    if (stride < 1) {
        api_issues_add(issues, "stride", "must be >= 1, got %zu", stride);
        return NULL;
    }
    if (select_vars(variables, sel, issues)) return NULL;
    api_sb b;
    api_sb_init(&b);
    api_sb_puts(&b, "{\"format\":\"flexascent-result\",\"version\":");
    api_sb_str(&b, FA_VERSION);
    api_sb_puts(&b, ",\"unit_system\":");
    api_sb_str(&b, api_units_name(r->units));
    api_sb_printf(&b, ",\"stride\":%zu,", stride);
    summary(&b, job, r);
    api_sb_putc(&b, ',');
    units(&b, r, sel);
    api_sb_putc(&b, ',');
    histories(&b, r, sel, stride);
    api_sb_putc(&b, ',');
    layout(&b, r);
    api_sb_putc(&b, ',');
    modes(&b, r);
    api_sb_putc(&b, ',');
    envelope(&b, r, stride);
    api_sb_putc(&b, ',');
    geometry(&b, r);
    api_sb_putc(&b, ',');
    warnings(&b, job, r);
    wind_qc(&b, job, r);
    if (job && api_job_spec_json(job)) {
        api_sb_puts(&b, ",\"spec\":");
        api_sb_puts(&b, api_job_spec_json(job));
        api_sb_puts(&b, ",\"spec_hash\":");
        api_sb_str(&b, api_job_spec_hash(job));
    }
    api_sb_puts(&b, "}\n");
    return api_sb_take(&b);
}

char *api_result_wind_qc(const api_job *job, const fa_result *r)
{
    if (!job || !r || !job->wind_qc_json) return NULL;
    api_sb b;
    api_sb_init(&b);
    wind_qc(&b, job, r);
    char *t = api_sb_take(&b);
    if (t) memmove(t, t + strlen(",\"wind_qc\":"), strlen(t) - strlen(",\"wind_qc\":") + 1);
    return t;
}

char *api_result_json(const api_job *job, const fa_result *r)
{
    return api_result_json_select(job, r, NULL, 1, NULL);
}

char *api_result_csv(const fa_result *r, const char *variables, size_t stride,
                     api_issues *issues)
{
    if (!r) return NULL;
    unsigned char sel[API_N_VARS];
    if (stride < 1) {
        api_issues_add(issues, "stride", "must be >= 1, got %zu", stride);
        return NULL;
    }
    if (select_vars(variables, sel, issues)) return NULL;
    /* columns: (base pointer, label) */
    size_t ncol = 0, cap = 0;
    for (size_t i = 0; i < api_n_vars; i++)
        if (sel[i]) cap += api_var_is_array(&api_vars[i]) ? api_var_components(r, &api_vars[i]) : 1;
    const double **col = calloc(cap ? cap : 1, sizeof *col);
    if (!col) return NULL;
    api_sb b;
    api_sb_init(&b);
    for (size_t i = 0; i < api_n_vars; i++) {
        if (!sel[i]) continue;
        const api_var *v = &api_vars[i];
        const double *base = *api_var_slot((fa_result *)r, v);
        const char *unit = fa_unit_label(v->unit, r->units);
        size_t nc = api_var_is_array(v) ? api_var_components(r, v) : 1;
        for (size_t c = 0; c < nc && base; c++) {
            if (ncol) api_sb_putc(&b, ',');
            if (api_var_is_array(v)) api_sb_printf(&b, "%s[%zu] [%s]", v->name, c, unit);
            else api_sb_printf(&b, "%s [%s]", v->name, unit);
            col[ncol++] = base + c * r->cap_out;
        }
    }
    api_sb_putc(&b, '\n');
    char tmp[40];
    for (size_t k = 0; k < r->n_out; k += stride) {
        for (size_t c = 0; c < ncol; c++) {
            if (c) api_sb_putc(&b, ',');
            double x = col[c][k];
            if (isfinite(x)) api_sb_putn(&b, tmp, (size_t)api_fmt_num(tmp, sizeof tmp, x));
        }
        api_sb_putc(&b, '\n');
    }
    free(col);
    return api_sb_take(&b);
}
