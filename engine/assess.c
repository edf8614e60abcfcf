/* From the loads to the decision (LOADS.md §3-5): the resultant loads and line loads at every
 * node, the margins of safety against the allowables, the controllability criteria and the
 * verdict.  The allowables are laid on the beam nodes once (eng_assess_init); every output
 * sample updates each node's least margin and the criteria's peaks inside the assessment
 * window (eng_assess_sample); the verdict is assembled after the flight (eng_assess_finish). */
#include "internal.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

static const char *const criterion_names[FA_CRIT_COUNT] = {
#define FA_X_NAME(id, name) name,
    FA_CRITERION_LIST(FA_X_NAME)
#undef FA_X_NAME
};

const char *fa_criterion_name(int criterion)
{
    return criterion >= 0 && criterion < FA_CRIT_COUNT ? criterion_names[criterion] : "";
}

void fa_line_loads(double N, double M, double p, double r, double *nc, double *nt)
{
    double axial = N / (2 * FA_PI * r), bending = fabs(M) / (FA_PI * r * r), hoop = p * r / 2;
    *nc = axial + bending - hoop;
    *nt = bending - axial + hoop;
}

double fa_margin_of_safety(double allowable, double fs, double applied)
{
    if (!(applied > 0)) return INFINITY;
    return allowable / (fs * applied) - 1;
}

/* ---- node loads ------------------------------------------------------------------------- */

int eng_node_loads_alloc(const eng_model *m, eng_node_loads *nl)
{
    memset(nl, 0, sizeof *nl);
    size_t nn = m->nn;
    nl->mres = fa_calloc(m->alloc, nn, sizeof(double));
    nl->sres = fa_calloc(m->alloc, nn, sizeof(double));
    nl->lc = fa_calloc(m->alloc, nn, sizeof(double));
    nl->lt = fa_calloc(m->alloc, nn, sizeof(double));
    nl->ms = fa_calloc(m->alloc, nn, sizeof(double));
    nl->applied = fa_calloc(m->alloc, nn, sizeof(double));
    nl->allowable = fa_calloc(m->alloc, nn, sizeof(double));
    nl->crit = fa_calloc(m->alloc, nn, sizeof(int));
    nl->plane = fa_calloc(m->alloc, nn, sizeof(int));
    if (!nl->mres || !nl->sres || !nl->lc || !nl->lt || !nl->ms || !nl->applied ||
        !nl->allowable || !nl->crit || !nl->plane) {
        eng_node_loads_free(m, nl);
        return FA_ENOMEM;
    }
    return FA_OK;
}

void eng_node_loads_free(const eng_model *m, eng_node_loads *nl)
{
    fa_free(m->alloc, nl->mres);
    fa_free(m->alloc, nl->sres);
    fa_free(m->alloc, nl->lc);
    fa_free(m->alloc, nl->lt);
    fa_free(m->alloc, nl->ms);
    fa_free(m->alloc, nl->applied);
    fa_free(m->alloc, nl->allowable);
    fa_free(m->alloc, nl->crit);
    fa_free(m->alloc, nl->plane);
    memset(nl, 0, sizeof *nl);
}

/* The station range a tank's ullage pressure acts over: bottom to top (its given top, or the
 * top of the liquid at lift-off). */
static void tank_extent(const fa_tank *k, double *x0, double *x1)
{
    *x0 = k->x_bottom;
    *x1 = k->top > 0 ? k->top
                     : k->x_bottom + k->mass0 / (k->density * FA_PI * k->radius * k->radius);
}

/* The least margin at one node of the structural allowables laid there, with its criterion,
 * applied load and allowable. */
static void node_margin(const fa_result *r, size_t s, double fs, double lc, double lt,
                        double mres, double *ms, int *crit, double *applied, double *allowable)
{
    double cand[3] = {r->allow_line_comp[s], r->allow_line_tens[s], r->allow_moment[s]};
    double load[3] = {lc, lt, mres};
    static const int which[3] = {FA_CRIT_LINE_COMPRESSION, FA_CRIT_LINE_TENSION,
                                 FA_CRIT_BENDING};
    *ms = NAN;
    *crit = -1;
    *applied = *allowable = NAN;
    for (int i = 0; i < 3; i++) {
        if (isnan(cand[i])) continue;
        double v = fa_margin_of_safety(cand[i], fs, load[i]);
        if (isnan(*ms) || v < *ms) {
            *ms = v;
            *crit = which[i];
            *applied = load[i];
            *allowable = cand[i];
        }
    }
}

/* The resultant of a load's two plane components.  Not hypot(): loads are far from
 * overflow (1e154) and underflow, where hypot's care costs a tenth of a campaign member's
 * sampling; sqrt(a a + b b) is within an ulp of it, and |a| exactly when b = 0 (a flight
 * without the yaw plane). */
static inline double resultant(double a, double b) { return sqrt(a * a + b * b); }

void eng_node_loads_eval(const eng_model *m, const fa_result *r, double t, const double *mb,
                        const double *sh, const double *mby, const double *shy,
                        const double *nx, eng_node_loads *nl)
{
    const fa_spec *s = m->spec;
    const size_t nn = m->nn;
    double radius = s->diameter / 2, fs = s->allowables.factor_of_safety;
    double pt[FA_MAX_SLOSH * 4], xa[FA_MAX_SLOSH * 4], xb[FA_MAX_SLOSH * 4];
    size_t np = 0;
    for (size_t i = 0; i < s->n_tanks && np < sizeof pt / sizeof pt[0]; i++) {
        const fa_tank *k = &s->tanks[i];
        if (!k->ullage_pressure.n) continue;
        pt[np] = fa_table_eval(&k->ullage_pressure, t, NULL);
        tank_extent(k, &xa[np], &xb[np]);
        np++;
    }
    for (size_t j = 0; j < nn; j++) {
        nl->mres[j] = resultant(mb[j], mby[j]);
        nl->sres[j] = resultant(sh[j], shy[j]);
        nl->plane[j] = fabs(mb[j]) >= fabs(mby[j]) ? FA_PLANE_PITCH : FA_PLANE_YAW;
        double p = 0, x = m->x[j];
        for (size_t i = 0; i < np; i++)
            if (x >= xa[i] && x <= xb[i] && pt[i] > p) p = pt[i];
        fa_line_loads(nx[j], nl->mres[j], p, radius, &nl->lc[j], &nl->lt[j]);
        if (s->allowables.given)
            node_margin(r, j, fs, nl->lc[j], nl->lt[j], nl->mres[j], &nl->ms[j], &nl->crit[j],
                        &nl->applied[j], &nl->allowable[j]);
        else
            nl->ms[j] = NAN;
    }
}

/* ---- assessment ------------------------------------------------------------------------- */

/* The least of the allowables of one kind covering station x (ranges inclusive); NaN none. */
static double least_cover(double x, size_t n, const void *items, size_t size, size_t off_x0,
                          size_t off_x1, size_t off_v)
{
    double best = NAN;
    for (size_t i = 0; i < n; i++) {
        const char *it = (const char *)items + i * size;
        double x0, x1, v;
        memcpy(&x0, it + off_x0, sizeof x0);
        memcpy(&x1, it + off_x1, sizeof x1);
        memcpy(&v, it + off_v, sizeof v);
        if (v > 0 && x >= x0 && x <= x1 && (isnan(best) || v < best)) best = v;
    }
    return best;
}

static void margin_none(fa_margin *g, double station)
{
    *g = (fa_margin){station, NAN, NAN, -1, -1, NAN, NAN};
}

void eng_assess_init(const eng_model *m, fa_result *r)
{
    const fa_allowables *a = &m->spec->allowables;
    fa_verdict *v = &r->verdict;
    memset(v, 0, sizeof *v);
    v->assessed = a->given || a->wind_cover_flight;
    v->factor_of_safety = a->given ? a->factor_of_safety : NAN; /* none applied */
    v->window_t0 = v->window_t1 = NAN;
    v->saturation_time = NAN;
    v->controlling_node = (size_t)-1;
    v->max_gimbal_plane = v->max_gimbal_rate_plane = v->max_q_alpha_plane = FA_PLANE_PITCH;
    v->saturation_plane = -1;
    fa_peak none = {0, NAN, NAN, NAN};
    v->max_gimbal = v->max_gimbal_rate = v->max_q_alpha = none;
    double dmax = m->ap[FA_PLANE_PITCH].delta_max;
    if (m->lay.n_planes > 1) dmax = fmin(dmax, m->ap[FA_PLANE_YAW].delta_max);
    /* in degrees, as the gimbal's histories */
    v->gimbal_allowable = (a->gimbal > 0 ? a->gimbal : dmax) / FA_DEG;
    double rate = m->ap[FA_PLANE_PITCH].delta_rate_max;
    v->gimbal_rate_allowable = (a->gimbal_rate > 0 ? a->gimbal_rate : rate) / FA_DEG;
    v->q_alpha_allowable = a->q_alpha;
    for (size_t j = 0; j < m->nn; j++) {
        double x = m->x[j];
        r->allow_line_comp[j] = least_cover(x, a->n_line, a->line, sizeof *a->line,
                                            offsetof(fa_line_allowable, x0),
                                            offsetof(fa_line_allowable, x1),
                                            offsetof(fa_line_allowable, compression));
        r->allow_line_tens[j] = least_cover(x, a->n_line, a->line, sizeof *a->line,
                                            offsetof(fa_line_allowable, x0),
                                            offsetof(fa_line_allowable, x1),
                                            offsetof(fa_line_allowable, tension));
        r->allow_moment[j] = least_cover(x, a->n_moment, a->moment, sizeof *a->moment,
                                         offsetof(fa_moment_allowable, x0),
                                         offsetof(fa_moment_allowable, x1),
                                         offsetof(fa_moment_allowable, value));
        margin_none(&r->env_margins[j], x);
        if (a->given && !(isnan(r->allow_line_comp[j]) && isnan(r->allow_line_tens[j]) &&
                          isnan(r->allow_moment[j])))
            r->env_margins[j].margin = INFINITY;
    }
    for (size_t i = 0; i < r->n_stations; i++) margin_none(&r->margins[i], r->stations[i]);
}

int eng_assess_in_window(const fa_spec *s, double t, double mach)
{
    const fa_allowables *a = &s->allowables;
    switch (a->window) {
    case FA_WINDOW_TIME: return t >= a->window_lo && t <= a->window_hi;
    case FA_WINDOW_MACH: return mach >= a->window_lo && mach <= a->window_hi;
    default: return 1;
    }
}

static void peak_at(const fa_result *r, size_t k, double value, fa_peak *p)
{
    p->value = value;
    p->time = r->hist[FA_H_T][k];
    p->mach = r->hist[FA_H_MACH][k];
    p->altitude = r->hist[FA_H_ALTITUDE][k];
}

void eng_assess_sample(const eng_model *m, fa_result *r, size_t k, const eng_node_loads *nl,
                      const eng_sample_ctl *c)
{
    const fa_spec *s = m->spec;
    if (!s->allowables.given) return;
    double t = r->hist[FA_H_T][k];
    if (!eng_assess_in_window(s, t, r->hist[FA_H_MACH][k])) return;
    fa_verdict *v = &r->verdict;
    if (isnan(v->window_t0)) v->window_t0 = t;
    v->window_t1 = t;
    for (size_t j = 0; j < m->nn; j++) {
        fa_margin *g = &r->env_margins[j];
        double ms = nl->ms[j];
        if (isnan(ms)) continue; /* no allowable at this node */
        if (!isnan(g->time) && !(ms < g->margin)) continue; /* ties keep the earliest */
        g->margin = ms;
        g->time = t;
        g->plane = nl->plane[j];
        g->criterion = nl->crit[j];
        g->applied = nl->applied[j];
        g->allowable = nl->allowable[j];
    }
    double gimbal = c->gimbal / FA_DEG, gimbal_rate = c->gimbal_rate / FA_DEG;
    if (isnan(v->max_gimbal.time) || gimbal > v->max_gimbal.value) {
        peak_at(r, k, gimbal, &v->max_gimbal);
        v->max_gimbal_plane = c->gimbal_plane;
    }
    if (isnan(v->max_gimbal_rate.time) || gimbal_rate > v->max_gimbal_rate.value) {
        peak_at(r, k, gimbal_rate, &v->max_gimbal_rate);
        v->max_gimbal_rate_plane = c->rate_plane;
    }
    double qa = r->hist[FA_H_Q_ALPHA][k];
    if (isnan(v->max_q_alpha.time) || qa > v->max_q_alpha.value) {
        peak_at(r, k, qa, &v->max_q_alpha);
        v->max_q_alpha_plane = c->alpha_plane;
    }
    if (c->saturated >= 0) {
        if (isnan(v->saturation_time)) {
            v->saturation_time = t;
            v->saturation_plane = c->saturated;
        }
        v->saturation_duration += s->output_interval;
    }
}

/* ---- the verdict ------------------------------------------------------------------------ */

static int add_violation(const eng_model *m, fa_verdict *v, size_t *cap, const fa_violation *x)
{
    if (v->n_violations == *cap) {
        size_t nc = *cap ? 2 * *cap : 8;
        fa_violation *p = fa_realloc(m->alloc, v->violations, nc * sizeof *p);
        if (!p) return FA_ENOMEM;
        v->violations = p;
        *cap = nc;
    }
    v->violations[v->n_violations++] = *x;
    return FA_OK;
}

static fa_violation violation(int criterion, int plane, double time, double applied,
                              double allowable, double margin)
{
    return (fa_violation){criterion, NAN, NAN, NAN, plane, time, applied, allowable, margin};
}

/* The structural violations: one per contiguous run of nodes whose least margin is negative
 * with the same criterion, at the run's worst node. */
static int station_violations(const eng_model *m, const fa_result *r, fa_verdict *v,
                              size_t *cap)
{
    size_t nn = r->n_env;
    for (size_t j = 0; j < nn;) {
        const fa_margin *g = &r->env_margins[j];
        if (!(g->margin < 0)) {
            j++;
            continue;
        }
        size_t a = j, worst = j;
        while (j < nn && r->env_margins[j].margin < 0 &&
               r->env_margins[j].criterion == g->criterion) {
            if (r->env_margins[j].margin < r->env_margins[worst].margin) worst = j;
            j++;
        }
        const fa_margin *w = &r->env_margins[worst];
        fa_violation x = violation(w->criterion, w->plane, w->time, w->applied, w->allowable,
                                   w->margin);
        x.station = w->station;
        x.station_from = r->env_station[a];
        x.station_to = r->env_station[j - 1];
        if (add_violation(m, v, cap, &x)) return FA_ENOMEM;
    }
    return FA_OK;
}

int eng_assess_finish(const eng_model *m, fa_result *r, const size_t *station_node)
{
    const fa_spec *s = m->spec;
    fa_verdict *v = &r->verdict;
    for (size_t i = 0; i < r->n_stations; i++) {
        r->margins[i] = r->env_margins[station_node[i]];
        r->margins[i].station = r->stations[i];
    }
    /* the controlling station: the least margin along the body */
    for (size_t j = 0; j < r->n_env; j++) {
        double ms = r->env_margins[j].margin;
        if (isnan(ms)) continue;
        if (v->controlling_node == (size_t)-1 ||
            ms < r->env_margins[v->controlling_node].margin)
            v->controlling_node = j;
    }
    if (v->controlling_node != (size_t)-1) v->controlling = r->env_margins[v->controlling_node];
    else margin_none(&v->controlling, NAN);
    if (!v->assessed) return FA_OK;

    size_t cap = 0;
    size_t n = r->n_out;
    const double *T = r->hist[FA_H_T];
    double t_end = n ? T[n - 1] : 0;
    fa_violation x;
    /* the flight itself: it failed, or it ended before the time window did */
    int failed = r->status < 0 || r->status == FA_CANCELLED;
    if (failed || (s->allowables.window == FA_WINDOW_TIME && t_end < s->allowables.window_hi)) {
        x = violation(FA_CRIT_FLIGHT, -1, t_end, t_end,
                      failed ? NAN : s->allowables.window_hi, NAN);
        if (add_violation(m, v, &cap, &x)) return FA_ENOMEM;
    }
    /* the wind tables must cover the window (the whole flight with wind_cover_flight): the
     * first sample in it above their top */
    int anywhere = s->allowables.wind_cover_flight;
    double top = -INFINITY;
    if (s->wind.n) top = s->wind.x[s->wind.n - 1];
    if (s->crosswind.n) top = fmax(top, s->crosswind.x[s->crosswind.n - 1]);
    if (isfinite(top))
        for (size_t k = 0; k < n; k++) {
            double h = r->hist[FA_H_ALTITUDE][k];
            if (!(h > top) || (!anywhere && !eng_assess_in_window(s, T[k], r->hist[FA_H_MACH][k])))
                continue;
            x = violation(FA_CRIT_WIND_TABLE, -1, T[k], h, top, top / h - 1);
            if (add_violation(m, v, &cap, &x)) return FA_ENOMEM;
            break;
        }
    if (station_violations(m, r, v, &cap)) return FA_ENOMEM;
    /* controllability: no factor of safety (they are limits, not strengths) */
    if (v->max_gimbal.value > v->gimbal_allowable) {
        x = violation(FA_CRIT_GIMBAL, v->max_gimbal_plane, v->max_gimbal.time,
                      v->max_gimbal.value, v->gimbal_allowable,
                      v->gimbal_allowable / v->max_gimbal.value - 1);
        if (add_violation(m, v, &cap, &x)) return FA_ENOMEM;
    }
    if (isfinite(v->saturation_time)) {
        x = violation(FA_CRIT_SATURATION, v->saturation_plane, v->saturation_time,
                      v->saturation_duration, 0.0, NAN);
        if (add_violation(m, v, &cap, &x)) return FA_ENOMEM;
    }
    if (v->gimbal_rate_allowable > 0 && v->max_gimbal_rate.value > v->gimbal_rate_allowable) {
        x = violation(FA_CRIT_GIMBAL_RATE, v->max_gimbal_rate_plane, v->max_gimbal_rate.time,
                      v->max_gimbal_rate.value, v->gimbal_rate_allowable,
                      v->gimbal_rate_allowable / v->max_gimbal_rate.value - 1);
        if (add_violation(m, v, &cap, &x)) return FA_ENOMEM;
    }
    if (v->q_alpha_allowable > 0 && v->max_q_alpha.value > v->q_alpha_allowable) {
        x = violation(FA_CRIT_Q_ALPHA, v->max_q_alpha_plane, v->max_q_alpha.time,
                      v->max_q_alpha.value, v->q_alpha_allowable,
                      v->q_alpha_allowable / v->max_q_alpha.value - 1);
        if (add_violation(m, v, &cap, &x)) return FA_ENOMEM;
    }
    v->go = v->n_violations == 0;
    return FA_OK;
}
