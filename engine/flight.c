/* Flight driver: builds the model, integrates the equations of motion from the pad to
 * t_final landing exactly on every output time and table breakpoint, and on the predicted
 * time of every wind level the vehicle climbs through, samples histories and loads, and keeps
 * the partial history and the reason when a flight fails. */
#include "internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Progress is reported at every output sample and, between samples, every this many steps
 * (about a millisecond of computing), so a caller sees it move even when output samples are
 * far apart in wall time. */
#define PROGRESS_STEPS 256

/* Below this altitude under the launch point (after lift-off) the vehicle has crashed. */
#define GROUND_MARGIN_FRACTION 1e-6

/* A wind level predicted within this fraction of the controller's step from the step's start
 * (or from the point the step lands on anyway) is not landed on: a kink that close to either
 * end costs the step nothing, a sliver of a step costs a whole step. */
#define LEVEL_NEAR_FRACTION 1e-3

/* Wind points whose two slopes agree to this fraction are collinear (no kink, not landed on). */
#define LEVEL_SLOPE_REL 1e-9

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

void fa_result_free(fa_result **pp)
{
    if (!pp || !*pp) return;
    fa_result *r = *pp;
    const fa_alloc *a = r->alloc;
    for (int i = 0; i < FA_H_COUNT; i++) fa_free(a, r->hist[i]);
    fa_free(a, r->mode_q);
    fa_free(a, r->mode_qdot);
    fa_free(a, r->slosh);
    fa_free(a, r->slosh_dot);
    fa_free(a, r->bending);
    fa_free(a, r->shear);
    fa_free(a, r->bending_md);
    fa_free(a, r->closure_moment);
    fa_free(a, r->closure_shear);
    fa_free(a, r->closure_axial);
    double **yaw[] = {&r->mode_q_yaw, &r->mode_qdot_yaw, &r->slosh_yaw, &r->slosh_dot_yaw,
                      &r->bending_yaw, &r->shear_yaw, &r->bending_res, &r->shear_res,
                      &r->axial, &r->line_comp, &r->line_tens, &r->margin,
                      &r->env_yaw_max, &r->env_yaw_min, &r->env_res_max, &r->env_axial_max,
                      &r->env_axial_min, &r->env_line_comp, &r->env_line_tens,
                      &r->allow_line_comp, &r->allow_line_tens, &r->allow_moment,
                      &r->bend_dist_yaw};
    for (size_t i = 0; i < sizeof yaw / sizeof yaw[0]; i++) fa_free(a, *yaw[i]);
    fa_free(a, r->env_margins);
    fa_free(a, r->peaks_yaw);
    fa_free(a, r->peaks_res);
    fa_free(a, r->peaks_axial);
    fa_free(a, r->margins);
    fa_free(a, r->verdict.violations);
    fa_free(a, r->slosh_names);
    fa_free(a, r->stations);
    fa_free(a, r->env_station);
    fa_free(a, r->env_max);
    fa_free(a, r->env_min);
    fa_free(a, r->env_at_maxq);
    fa_free(a, r->modes);
    fa_free(a, r->shape_stations);
    fa_free(a, r->shapes);
    fa_free(a, r->slosh_station);
    fa_free(a, r->bend_dist);
    fa_free(a, r->peaks);
    fa_free(a, r->rigid_peaks);
    fa_free(a, r);
    *pp = NULL;
}

static void warn(fa_result *r, const char *path, const char *msg)
{
    if (r->n_warnings >= sizeof r->warnings / sizeof r->warnings[0]) return;
    snprintf(r->warnings[r->n_warnings].path, sizeof r->warnings[0].path, "%s", path);
    snprintf(r->warnings[r->n_warnings].message, sizeof r->warnings[0].message, "%s", msg);
    r->n_warnings++;
}

static int result_alloc(fa_result *r, const eng_model *m, size_t cap)
{
    const fa_alloc *a = r->alloc;
    size_t n = m->n_modes, ns = m->n_slosh, nst = m->spec->n_stations, nn = m->nn;
    r->cap_out = cap;
    for (int i = 0; i < FA_H_COUNT; i++)
        if (!(r->hist[i] = fa_calloc(a, cap, sizeof(double)))) return FA_ENOMEM;
    r->n_modes = n;
    r->n_slosh = ns;
    r->n_stations = nst;
#define ALLOC(field, count)                                                                   \
    if (!(r->field = fa_calloc(a, (count) > 0 ? (count) : 1, sizeof *r->field))) return FA_ENOMEM
    ALLOC(mode_q, n * cap);
    ALLOC(mode_qdot, n * cap);
    ALLOC(slosh, ns * cap);
    ALLOC(slosh_dot, ns * cap);
    ALLOC(slosh_station, ns * cap);
    ALLOC(slosh_names, ns);
    ALLOC(bending, nst * cap);
    ALLOC(shear, nst * cap);
    ALLOC(bending_md, nst * cap);
    ALLOC(closure_moment, cap);
    ALLOC(closure_shear, cap);
    ALLOC(closure_axial, cap);
    ALLOC(mode_q_yaw, n * cap);
    ALLOC(mode_qdot_yaw, n * cap);
    ALLOC(slosh_yaw, ns * cap);
    ALLOC(slosh_dot_yaw, ns * cap);
    ALLOC(bending_yaw, nst * cap);
    ALLOC(shear_yaw, nst * cap);
    ALLOC(bending_res, nst * cap);
    ALLOC(shear_res, nst * cap);
    ALLOC(axial, nst * cap);
    ALLOC(line_comp, nst * cap);
    ALLOC(line_tens, nst * cap);
    ALLOC(margin, nst * cap);
    ALLOC(stations, nst);
    ALLOC(peaks, nst);
    ALLOC(peaks_yaw, nst);
    ALLOC(peaks_res, nst);
    ALLOC(peaks_axial, nst);
    ALLOC(margins, nst);
    ALLOC(env_station, nn);
    ALLOC(env_max, nn);
    ALLOC(env_min, nn);
    ALLOC(env_at_maxq, nn);
    ALLOC(env_yaw_max, nn);
    ALLOC(env_yaw_min, nn);
    ALLOC(env_res_max, nn);
    ALLOC(env_axial_max, nn);
    ALLOC(env_axial_min, nn);
    ALLOC(env_line_comp, nn);
    ALLOC(env_line_tens, nn);
    ALLOC(env_margins, nn);
    ALLOC(allow_line_comp, nn);
    ALLOC(allow_line_tens, nn);
    ALLOC(allow_moment, nn);
    ALLOC(modes, m->nt * n);
    ALLOC(shape_stations, nn);
    ALLOC(shapes, m->nt * n * nn);
    if (m->spec->envelope) ALLOC(bend_dist, cap * nn);
    if (m->spec->envelope) ALLOC(bend_dist_yaw, cap * nn); /* zeros unless yaw is flown */
#undef ALLOC
    r->n_planes = m->lay.n_planes;
    r->n_env = nn;
    r->n_shape_stations = nn;
    r->n_mode_times = m->nt;
    if (nst) memcpy(r->stations, m->spec->stations, nst * sizeof(double));
    memcpy(r->env_station, m->x, nn * sizeof(double));
    memcpy(r->shape_stations, m->x, nn * sizeof(double));
    for (size_t k = 0; k < ns; k++) memcpy(r->slosh_names[k], m->slosh_names[k], 32);
    for (size_t s = 0; s < nn; s++) {
        r->env_max[s] = r->env_yaw_max[s] = r->env_res_max[s] = r->env_axial_max[s] = -INFINITY;
        r->env_min[s] = r->env_yaw_min[s] = r->env_axial_min[s] = INFINITY;
        r->env_line_comp[s] = r->env_line_tens[s] = -INFINITY;
    }
    eng_assess_init(m, r);
    for (size_t j = 0; j < m->nt; j++)
        for (size_t i = 0; i < n; i++) {
            const double *row = m->rows + j * m->rl.len;
            fa_mode_point *p = &r->modes[j * n + i];
            p->time = m->tt[j];
            p->frequency_hz = row[m->rl.omega + i] / (2 * FA_PI);
            p->damping = row[m->rl.zeta + i];
            p->generalized_mass = row[m->rl.gmass + i];
            const double *f = m->modes + (j * n + i) * 2 * nn;
            for (size_t s = 0; s < nn; s++) r->shapes[(j * n + i) * nn + s] = f[2 * s];
        }
    return FA_OK;
}

/* One flight's model, equations of motion, loads scratch and work vectors. */
typedef struct {
    eng_model m;
    eng_eom eom;
    eng_loads_scratch ls;
    double *mb, *sh, *mbmd;   /* [nn] loads at the nodes of one sample, pitch plane */
    double *mby, *shy;        /* [nn] the yaw plane's (zero when it is not flown) */
    double *nx;               /* [nn] axial force */
    eng_node_loads nl;        /* [nn] resultants, line loads, margins */
    unsigned char *keep;      /* [cap_out] samples the angle peaks count */
    size_t *station_node;     /* [n_stations] mesh node of each output station */
    double *y, *dydt, *scale; /* [dim] state, derivative, atol scale per component */
    double *bp;               /* [n_bp] breakpoints: times the steps land on */
    size_t n_bp;
    double *levels;           /* [n_levels] the wind tables' altitudes (both planes), sorted */
    size_t n_levels;
    size_t next_level;        /* the lowest level not yet landed on or climbed through */
    double hd_last, t_last;   /* climb rate at the previous accepted point (for its rate) */
    fa_evolve *ev;
} flight;

static void sample(flight *F, fa_result *r, double t, const double *y, double *dydt)
{
    const eng_model *m = &F->m;
    const fa_layout *L = &m->lay;
    eng_aux aux;
    if (eng_eom_eval(&F->eom, t, y, dydt, &aux) != 0) return;
    size_t k = r->n_out;
    if (k >= r->cap_out) return;
    const size_t cap = r->cap_out, nn = m->nn;
    const eng_aux_plane *P = &aux.p[FA_PLANE_PITCH];
    double **H = r->hist;
    H[FA_H_T][k] = t;
    H[FA_H_ALTITUDE][k] = y[FA_Y_H];
    H[FA_H_RANGE][k] = y[FA_Y_R];
    H[FA_H_VELOCITY][k] = aux.velocity;
    H[FA_H_AIRSPEED][k] = aux.vmw;
    H[FA_H_MACH][k] = aux.mach;
    H[FA_H_Q][k] = aux.q;
    H[FA_H_DENSITY][k] = aux.rho;
    H[FA_H_SOUND][k] = aux.sound;
    H[FA_H_THETA][k] = y[FA_Y_THETA] / FA_DEG;
    H[FA_H_THETA_CMD][k] = P->cmd / FA_DEG;
    H[FA_H_GAMMA][k] = aux.gamma / FA_DEG;
    H[FA_H_ALPHA][k] = P->alpha_r / FA_DEG;
    H[FA_H_ALPHA_WIND][k] = (P->alpha_r - P->alpha) / FA_DEG;
    H[FA_H_ALPHA_RIGID][k] = P->alpha / FA_DEG;
    H[FA_H_DELTA][k] = y[L->delta] / FA_DEG;
    H[FA_H_DELTA_CMD][k] = P->delta_c / FA_DEG;
    H[FA_H_WIND][k] = P->wind;
    H[FA_H_THETADOT][k] = y[FA_Y_THETADOT] / FA_DEG;
    H[FA_H_THRUST][k] = aux.thrust;
    H[FA_H_MASS][k] = aux.mass;
    H[FA_H_XCG][k] = aux.xcg;
    H[FA_H_AXIAL_ACCEL][k] = aux.ax;
    H[FA_H_NORMAL_FORCE][k] = P->normal;
    H[FA_H_VX][k] = y[FA_Y_VX];
    H[FA_H_VY][k] = y[FA_Y_VY];
    /* each plane's modes and slosh; the yaw plane's arrays stay zero when it is not flown */
    double *mq[FA_PLANES] = {r->mode_q, r->mode_q_yaw};
    double *mqd[FA_PLANES] = {r->mode_qdot, r->mode_qdot_yaw};
    double *sl[FA_PLANES] = {r->slosh, r->slosh_yaw};
    double *sld[FA_PLANES] = {r->slosh_dot, r->slosh_dot_yaw};
    for (size_t pl = 0; pl < L->n_planes; pl++) {
        const fa_plane_layout *Q = &L->plane[pl];
        for (size_t i = 0; i < m->n_modes; i++) {
            mq[pl][i * cap + k] = y[Q->q + i];
            mqd[pl][i * cap + k] = y[Q->qdot + i];
        }
        for (size_t i = 0; i < m->n_slosh; i++) {
            sl[pl][i * cap + k] = y[Q->zeta + i];
            sld[pl][i * cap + k] = y[Q->zetadot + i];
        }
    }
    for (size_t i = 0; i < m->n_slosh; i++)
        r->slosh_station[i * cap + k] = aux.row[m->rl.sl_x + i];
    int yaw = L->n_planes > 1;
    double beta = 0, dy = 0, dyc = 0, dyd = 0;
    if (yaw) {
        const fa_plane_layout *Y = &L->plane[FA_PLANE_YAW];
        const eng_aux_plane *A = &aux.p[FA_PLANE_YAW];
        beta = A->alpha_r;
        dy = y[Y->delta];
        dyd = y[Y->deltadot];
        dyc = A->delta_c;
        H[FA_H_CROSSWIND][k] = A->wind;
        H[FA_H_PSI][k] = y[Y->th] / FA_DEG;
        H[FA_H_PSIDOT][k] = y[Y->thd] / FA_DEG;
        H[FA_H_VZ][k] = y[Y->vy];
    }
    H[FA_H_BETA][k] = beta / FA_DEG;
    H[FA_H_DELTA_YAW][k] = dy / FA_DEG;
    H[FA_H_DELTA_YAW_CMD][k] = dyc / FA_DEG;
    H[FA_H_DELTA_TOTAL][k] = hypot(y[L->delta], dy) / FA_DEG;
    double ta = tan(P->alpha_r), tb = tan(beta);
    double at = atan(sqrt(ta * ta + tb * tb)); /* LOADS.md §1 (tb = 0: |alpha|) */
    H[FA_H_ALPHA_TOTAL][k] = at / FA_DEG;
    H[FA_H_Q_ALPHA][k] = aux.q * at / FA_DEG;

    eng_loads_prepare(m, &aux, &F->ls);
    eng_loads_nodes(m, y, &aux, FA_PLANE_PITCH, &F->ls, F->mb, F->sh, F->mbmd);
    if (yaw) eng_loads_nodes(m, y, &aux, FA_PLANE_YAW, &F->ls, F->mby, F->shy, NULL);
    eng_loads_axial(m, &aux, &F->ls, F->nx);
    eng_node_loads_eval(m, r, t, F->mb, F->sh, F->mby, F->shy, F->nx, &F->nl);
    eng_sample_ctl ctl;
    ctl.gimbal = hypot(y[L->delta], dy);
    ctl.gimbal_rate = hypot(y[L->deltadot], dyd);
    ctl.gimbal_plane = fabs(y[L->delta]) >= fabs(dy) ? FA_PLANE_PITCH : FA_PLANE_YAW;
    ctl.rate_plane = fabs(y[L->deltadot]) >= fabs(dyd) ? FA_PLANE_PITCH : FA_PLANE_YAW;
    ctl.alpha_plane = fabs(P->alpha_r) >= fabs(beta) ? FA_PLANE_PITCH : FA_PLANE_YAW;
    ctl.saturated = -1;
    if (m->spec->control_on) {
        if (fabs(P->delta_c) >= m->ap[FA_PLANE_PITCH].delta_max) ctl.saturated = FA_PLANE_PITCH;
        else if (yaw && fabs(dyc) >= m->ap[FA_PLANE_YAW].delta_max) ctl.saturated = FA_PLANE_YAW;
    }
    eng_assess_sample(m, r, k, &F->nl, &ctl);
    for (size_t i = 0; i < r->n_stations; i++) {
        size_t nd = F->station_node[i], c = i * cap + k;
        r->bending[c] = F->mb[nd];
        r->shear[c] = F->sh[nd];
        r->bending_md[c] = F->mbmd[nd];
        r->bending_yaw[c] = F->mby[nd];
        r->shear_yaw[c] = F->shy[nd];
        r->bending_res[c] = F->nl.mres[nd];
        r->shear_res[c] = F->nl.sres[nd];
        r->axial[c] = F->nx[nd];
        r->line_comp[c] = F->nl.lc[nd];
        r->line_tens[c] = F->nl.lt[nd];
        r->margin[c] = F->nl.ms[nd];
    }
    r->closure_moment[k] = F->mb[0];
    r->closure_shear[k] = F->sh[0];
    r->closure_axial[k] = F->nx[0];
    if (r->bend_dist) memcpy(r->bend_dist + k * nn, F->mb, nn * sizeof(double));
    if (r->bend_dist_yaw) memcpy(r->bend_dist_yaw + k * nn, F->mby, nn * sizeof(double));
    for (size_t s = 0; s < nn; s++) {
        if (F->mb[s] > r->env_max[s]) r->env_max[s] = F->mb[s];
        if (F->mb[s] < r->env_min[s]) r->env_min[s] = F->mb[s];
        if (F->mby[s] > r->env_yaw_max[s]) r->env_yaw_max[s] = F->mby[s];
        if (F->mby[s] < r->env_yaw_min[s]) r->env_yaw_min[s] = F->mby[s];
        if (F->nl.mres[s] > r->env_res_max[s]) r->env_res_max[s] = F->nl.mres[s];
        if (F->nx[s] > r->env_axial_max[s]) r->env_axial_max[s] = F->nx[s];
        if (F->nx[s] < r->env_axial_min[s]) r->env_axial_min[s] = F->nx[s];
        if (F->nl.lc[s] > r->env_line_comp[s]) r->env_line_comp[s] = F->nl.lc[s];
        if (F->nl.lt[s] > r->env_line_tens[s]) r->env_line_tens[s] = F->nl.lt[s];
    }
    if (aux.q > r->max_q.value || k == 0) {
        r->max_q.value = aux.q;
        r->max_q.time = t;
        r->max_q.mach = aux.mach;
        r->max_q.altitude = y[FA_Y_H];
        memcpy(r->env_at_maxq, F->mb, nn * sizeof(double));
    }
    r->n_out = k + 1;
}

/* The signed peak of |v| over the samples with keep[k] (NULL: all); zero when none. */
static void peak_abs(const fa_result *r, const double *v, const unsigned char *keep, fa_peak *p)
{
    const double *t = r->hist[FA_H_T];
    *p = (fa_peak){0, 0, 0, 0};
    size_t at = (size_t)-1;
    for (size_t k = 0; k < r->n_out; k++)
        if ((!keep || keep[k]) && fabs(v[k]) > fabs(p->value)) {
            p->value = v[k];
            at = k;
        }
    if (at == (size_t)-1) return;
    p->time = t[at];
    p->mach = r->hist[FA_H_MACH][at];
    p->altitude = r->hist[FA_H_ALTITUDE][at];
}

static void station_peak(const fa_result *r, const double *v, double station,
                         fa_station_peak *pk)
{
    const double *t = r->hist[FA_H_T];
    pk->station = station;
    pk->max = -INFINITY;
    pk->min = INFINITY;
    for (size_t k = 0; k < r->n_out; k++) {
        if (v[k] > pk->max) { pk->max = v[k]; pk->time_of_max = t[k]; }
        if (v[k] < pk->min) { pk->min = v[k]; pk->time_of_min = t[k]; }
    }
    if (r->n_out == 0) pk->max = pk->min = 0;
}

/* keep (n_out bytes) marks the samples the angle peaks count (FA_ALPHA_PEAK_Q_FRACTION). */
static void summarize(fa_result *r, unsigned char *keep)
{
    size_t n = r->n_out, cap = r->cap_out;
    const double *t = r->hist[FA_H_T], *q = r->hist[FA_H_Q];
    double qmax = r->max_q.value;
    for (size_t k = 0; k < n; k++)
        keep[k] = t[k] > 0 && q[k] >= FA_ALPHA_PEAK_Q_FRACTION * qmax;
    peak_abs(r, r->hist[FA_H_ALPHA], keep, &r->max_alpha);
    peak_abs(r, r->hist[FA_H_ALPHA_RIGID], keep, &r->max_alpha_rigid);
    peak_abs(r, r->hist[FA_H_BETA], keep, &r->max_beta);
    peak_abs(r, r->hist[FA_H_ALPHA_TOTAL], keep, &r->max_alpha_total);
    peak_abs(r, r->hist[FA_H_Q_ALPHA], NULL, &r->max_q_alpha);
    peak_abs(r, r->hist[FA_H_DELTA], NULL, &r->max_gimbal);
    peak_abs(r, r->hist[FA_H_DELTA_TOTAL], NULL, &r->max_gimbal_total);
    for (size_t i = 0; i < r->n_stations; i++) {
        double x = r->stations[i];
        station_peak(r, r->bending + i * cap, x, &r->peaks[i]);
        station_peak(r, r->bending_yaw + i * cap, x, &r->peaks_yaw[i]);
        station_peak(r, r->bending_res + i * cap, x, &r->peaks_res[i]);
        station_peak(r, r->axial + i * cap, x, &r->peaks_axial[i]);
    }
    for (size_t i = 0; i < r->n_modes && i < FA_MAX_MODES; i++)
        for (size_t k = 0; k < n; k++)
            r->max_mode_q[i] = fmax(r->max_mode_q[i], fabs(r->mode_q[i * cap + k]));
    for (size_t i = 0; i < r->n_slosh && i < FA_MAX_SLOSH; i++)
        for (size_t k = 0; k < n; k++)
            r->max_slosh[i] = fmax(r->max_slosh[i], fabs(r->slosh[i * cap + k]));
}

static size_t breakpoints(const fa_spec *s, double *bp, size_t cap)
{
    size_t n = 0;
#define ADD(v)                                                                                \
    do {                                                                                      \
        double v_ = (v);                                                                      \
        if (v_ > 0 && v_ < s->t_final && n < cap) bp[n++] = v_;                               \
    } while (0)
    if (!s->frozen)
        for (size_t i = 0; i < s->n_table_times; i++) ADD(s->table_times[i]);
    for (size_t i = 0; i < s->thrust.n; i++) ADD(s->thrust.x[i]);
    for (size_t i = 0; i < s->mass_flow.n; i++) ADD(s->mass_flow.x[i]);
    ADD(s->burnout_time);
    ADD(s->vertical_rise_time);
    if (s->pitch_kind == FA_PITCH_ZERO_LIFT) ADD(s->vertical_rise_time + s->kick_duration);
    else
        for (size_t i = 0; i < s->pitch_table.n; i++) ADD(s->pitch_table.x[i]);
#undef ADD
    qsort(bp, n, sizeof *bp, cmp_double);
    size_t u = 0;
    for (size_t i = 0; i < n; i++)
        if (u == 0 || bp[i] > bp[u - 1]) bp[u++] = bp[i];
    return u;
}

/* Whether table t's slope changes at its point i (held values outside it: slope 0 there),
 * by more than the rounding of collinear points' slopes (LEVEL_SLOPE_REL of the larger). */
static int slope_jumps(const fa_table *t, size_t i)
{
    double left = i > 0 ? (t->y[i] - t->y[i - 1]) / (t->x[i] - t->x[i - 1]) : 0.0;
    double right = i + 1 < t->n ? (t->y[i + 1] - t->y[i]) / (t->x[i + 1] - t->x[i]) : 0.0;
    return fabs(left - right) > LEVEL_SLOPE_REL * fmax(fabs(left), fabs(right));
}

/* The altitudes of the wind tables' points, both planes' merged (each is strictly
 * increasing), into levels; returns their number.  The wind is linear between them, so its
 * slope jumps at each: a step that crosses one loses its order, and the error controller,
 * rejecting and halving, pays for every level many times over.  The steps land on them
 * instead (next_level_time). */
static size_t wind_levels(const fa_spec *s, double *levels)
{
    const fa_table *a = &s->wind, *b = &s->crosswind;
    size_t na = a->n > 1 ? a->n : 0, nb = b->n > 1 ? b->n : 0, i = 0, j = 0, n = 0;
    while (i < na || j < nb) {
        double v = j >= nb || (i < na && a->x[i] <= b->x[j]) ? a->x[i] : b->x[j];
        int kink = 0;
        for (; i < na && a->x[i] <= v; i++) kink |= slope_jumps(a, i);
        for (; j < nb && b->x[j] <= v; j++) kink |= slope_jumps(b, j);
        if (kink) levels[n++] = v;
    }
    return n;
}

/* The time at which the vehicle, climbing from (t, y), reaches the next wind level above it,
 * or INFINITY when none is ahead before t1 (no level above, not climbing, or a level within
 * LEVEL_NEAR_FRACTION of a step from t or from t1).  The altitude is extrapolated to second
 * order with the climb rate the integrator holds at (t, y) and its rate of change since the
 * previous accepted point: a prediction only (the step lands near the level, which is all
 * the order of the step needs); the flight's equations are untouched. */
static double next_level_time(flight *F, double t, const double *y, double t1)
{
    const double *f = fa_evolve_deriv(F->ev);
    const double h = y[FA_Y_H], near = LEVEL_NEAR_FRACTION * fa_evolve_next_dt(F->ev);
    while (F->next_level < F->n_levels && F->levels[F->next_level] <= h) F->next_level++;
    if (!f || !(f[FA_Y_H] > 0)) return INFINITY;
    const double hd = f[FA_Y_H];
    const double hdd = t > F->t_last && isfinite(F->hd_last) ? (hd - F->hd_last) / (t - F->t_last)
                                                             : 0.0;
    F->hd_last = hd;
    F->t_last = t;
    while (F->next_level < F->n_levels) {
        const double dz = F->levels[F->next_level] - h, disc = hd * hd + 2.0 * hdd * dz;
        if (!(disc >= 0)) return INFINITY; /* decelerating: not reached on this arc */
        const double tc = t + 2.0 * dz / (hd + sqrt(disc));
        if (tc - t > near) return tc < t1 - near ? tc : INFINITY;
        F->next_level++; /* at the start of the step already */
    }
    return INFINITY;
}

/* Room for the breakpoints of s (see breakpoints). */
static size_t breakpoints_cap(const fa_spec *s)
{
    return s->n_table_times + s->thrust.n + s->mass_flow.n + s->pitch_table.n + 8;
}

/* The work vectors of a flight on the built model F->m, for cap samples; FA_OK or
 * FA_ENOMEM. */
static int flight_alloc(flight *F, const fa_spec *s, const fa_alloc *a, size_t cap)
{
    const eng_model *m = &F->m;
    size_t dim = m->lay.dim;
    F->y = fa_calloc(a, dim, sizeof *F->y);
    F->dydt = fa_calloc(a, dim, sizeof *F->dydt);
    F->scale = fa_calloc(a, dim, sizeof *F->scale);
    F->bp = fa_calloc(a, breakpoints_cap(s), sizeof *F->bp);
    F->levels = fa_calloc(a, s->wind.n + s->crosswind.n + 1, sizeof *F->levels);
    F->mb = fa_calloc(a, m->nn, sizeof(double));
    F->sh = fa_calloc(a, m->nn, sizeof(double));
    F->mbmd = fa_calloc(a, m->nn, sizeof(double));
    F->mby = fa_calloc(a, m->nn, sizeof(double));
    F->shy = fa_calloc(a, m->nn, sizeof(double));
    F->nx = fa_calloc(a, m->nn, sizeof(double));
    F->keep = fa_calloc(a, cap, 1);
    F->station_node = fa_calloc(a, s->n_stations ? s->n_stations : 1, sizeof(size_t));
    if (!F->y || !F->dydt || !F->scale || !F->bp || !F->levels || !F->mb || !F->sh ||
        !F->mbmd || !F->mby || !F->shy || !F->nx || !F->keep || !F->station_node)
        return FA_ENOMEM;
    if (eng_loads_scratch_alloc(m, &F->ls)) return FA_ENOMEM;
    if (eng_node_loads_alloc(m, &F->nl)) return FA_ENOMEM;
    for (size_t i = 0; i < s->n_stations; i++) {
        size_t best = 0;
        for (size_t k = 1; k < m->nn; k++)
            if (fabs(m->x[k] - s->stations[i]) < fabs(m->x[best] - s->stations[i])) best = k;
        F->station_node[i] = best;
    }
    return FA_OK;
}

static void flight_free(flight *F, const fa_alloc *a)
{
    fa_evolve_free(&F->ev);
    eng_loads_scratch_free(&F->m, &F->ls);
    fa_free(a, F->y);
    fa_free(a, F->dydt);
    fa_free(a, F->scale);
    fa_free(a, F->bp);
    fa_free(a, F->levels);
    fa_free(a, F->mb);
    fa_free(a, F->sh);
    fa_free(a, F->mbmd);
    fa_free(a, F->mby);
    fa_free(a, F->shy);
    fa_free(a, F->nx);
    fa_free(a, F->keep);
    fa_free(a, F->station_node);
    eng_node_loads_free(&F->m, &F->nl);
    eng_model_free(&F->m);
}

/* On the pad, vertical (or the spec's initial state, for tests: of both planes' length, or
 * of the pitch plane's, the yaw plane then at rest). */
static void initial_state(const eng_model *m, const fa_spec *s, double *y)
{
    size_t dim = m->lay.dim;
    y[FA_Y_H] = s->launch_altitude;
    y[FA_Y_THETA] = FA_PI / 2;
    size_t len = s->initial_state_len;
    if (s->initial_state && (len == dim || len == m->lay.pitch_dim))
        memcpy(y, s->initial_state, len * sizeof *y);
}

/* Per-component multipliers of atol: each state weighed by what an error in it does, the
 * same in both planes. */
static void tolerance_scales(const eng_model *m, const fa_spec *s, double *scale)
{
    size_t dim = m->lay.dim;
    for (size_t i = 0; i < dim; i++) scale[i] = 1.0;
    double M0, x0;
    eng_row_totals(m, m->rows, &M0, &x0, NULL);
    fa_atmos a0;
    fa_atmosphere(s->launch_altitude, s->units, &a0);
    double ax0 = eng_thrust(s, 0, a0.pressure, NULL) / M0;
    for (size_t pl = 0; pl < m->lay.n_planes; pl++) {
        const fa_plane_layout *P = &m->lay.plane[pl];
        const fa_autopilot *ap = &m->ap[pl];
        /* filter states are scaled by their steady gains (MODEL.md §11 step 3) */
        scale[P->xf1] = 1.0 / ap->filter_den[0];
        scale[P->xf2] = 1.0 / sqrt(ap->filter_den[0]);
        /* the actuator's rate and acceleration states by its bandwidth: an error of atol in
           the deflection itself weighs as much as atol w_a in its rate and atol w_a^2 in its
           acceleration (the deflection an error there causes over one actuator time
           constant) */
        scale[P->deltadot] = ap->actuator_omega;
        scale[P->deltaddot] = ap->actuator_omega * ap->actuator_omega;
        /* likewise each bending mode's and slosh mass's rate by its frequency (at lift-off; a
           tank's slosh frequency from the lift-off thrust-to-mass ratio) */
        for (size_t i = 0; i < m->n_modes; i++) {
            double w = m->rows[m->rl.omega + i];
            if (w > 0) scale[P->qdot + i] = w;
        }
        for (size_t k = 0; k < m->n_slosh; k++) {
            double w2 = m->rows[m->rl.sl_k + k] * (m->slosh_scaled[k] ? ax0 : 1.0);
            if (w2 > 0) scale[P->zetadot + k] = sqrt(w2);
        }
    }
}

/* The vehicle lifts off: thrust above weight at t = 0 (the first table row); FA_OK or
 * FA_ENOLIFTOFF with err. */
static int liftoff_check(const eng_model *m, const fa_spec *s, fa_error *err)
{
    fa_atmos at;
    fa_atmosphere(s->launch_altitude, s->units, &at);
    double T0 = eng_thrust(s, 0, at.pressure, NULL);
    double M0, x0;
    eng_row_totals(m, m->rows, &M0, &x0, NULL);
    double W0 = M0 * m->g0;
    if (s->thrust_on && s->gravity_on && !s->initial_state && T0 <= W0) {
        fa_error_set(err, FA_ENOLIFTOFF, "thrust", "lift-off thrust %g is below the weight %g",
                     T0, W0);
        return FA_ENOLIFTOFF;
    }
    return FA_OK;
}

/* From the pad to t_final: steps land on every output time and breakpoint, each output time
 * is sampled.  Returns FA_REACHED_END, or the failure (the last accepted point is sampled
 * and r->reason says why). */
static int integrate(flight *F, fa_result *r, const fa_spec *s, size_t n_samples,
                     const fa_run_opts *opts)
{
    fa_ode_system sys = {eng_eom_rhs, F->m.lay.dim, &F->eom};
    double *y = F->y, *dydt = F->dydt;
    double t = 0;
    sample(F, r, t, y, dydt);
    size_t ib = 0;
    unsigned long n_steps = 0;
    int status = FA_OK;
    double h_ground = s->launch_altitude - GROUND_MARGIN_FRACTION * s->length;
    for (size_t k = 1; k < n_samples + 1 && status == FA_OK; k++) {
        double t_out = k < n_samples ? (double)k * s->output_interval : s->t_final;
        if (k == n_samples && t_out <= r->hist[FA_H_T][r->n_out - 1]) break;
        while (status == FA_OK && t < t_out) {
            double t1 = t_out;
            while (ib < F->n_bp && F->bp[ib] <= t) ib++;
            if (ib < F->n_bp && F->bp[ib] < t_out) t1 = F->bp[ib];
            while (status == FA_OK && t < t1) {
                if (opts && opts->cancel &&
                    atomic_load_explicit(opts->cancel, memory_order_relaxed)) {
                    status = FA_CANCELLED;
                    break;
                }
                const double tl = F->n_levels ? next_level_time(F, t, y, t1) : INFINITY;
                status = fa_evolve_step(F->ev, &sys, &t, tl < t1 ? tl : t1, y);
                /* landed on the level's predicted time: climbed through it, whichever side
                   of it the prediction left the vehicle */
                if (status == FA_OK && t == tl) F->next_level++;
                if (opts && opts->progress && ++n_steps % PROGRESS_STEPS == 0)
                    opts->progress(t, s->t_final, opts->progress_ud);
            }
            if (status == FA_OK && y[FA_Y_H] < h_ground && t > 0) status = FA_EGROUND;
        }
        if (status == FA_OK) {
            sample(F, r, t, y, dydt);
            if (opts && opts->progress) opts->progress(t, s->t_final, opts->progress_ud);
        }
    }
    if (status != FA_OK) {
        if (t > r->hist[FA_H_T][r->n_out - 1]) sample(F, r, t, y, dydt);
        snprintf(r->reason, sizeof r->reason, "%s at t = %.6g s (altitude %.6g)",
                 fa_strerror(status), t, y[FA_Y_H]);
        if (opts && opts->progress) opts->progress(t, s->t_final, opts->progress_ud);
        return status;
    }
    return FA_REACHED_END;
}

/* Warnings about the flown flight: above the wind table, calm air, slosh in a coast. */
static void flight_warnings(fa_result *r, const eng_model *m, const fa_spec *s)
{
    r->wind_bottom = s->wind.n ? s->wind.x[0] : NAN;
    r->wind_top = s->wind.n ? s->wind.x[s->wind.n - 1] : NAN;
    if (s->wind.n) {
        /* where and when: the first sample above the top, and below the bottom after it */
        const char *L = s->units == FA_UNITS_SI ? "m" : "ft";
        double top = s->wind.x[s->wind.n - 1], bottom = s->wind.x[0];
        for (size_t k = 0; k < r->n_out; k++)
            if (r->hist[FA_H_ALTITUDE][k] > top) {
                char msg[224];
                snprintf(msg, sizeof msg, "flight went above the top of the wind table (%.6g %s) "
                         "at t = %.4g s (altitude %.6g %s); the top value was held", top, L,
                         r->hist[FA_H_T][k], r->hist[FA_H_ALTITUDE][k], L);
                warn(r, "wind.x", msg);
                break;
            }
        if (r->n_out && r->hist[FA_H_ALTITUDE][0] < bottom) {
            char msg[224];
            snprintf(msg, sizeof msg, "the wind table starts at %.6g %s, above the pad (%.6g %s): "
                     "its lowest value was held below it", bottom, L, r->hist[FA_H_ALTITUDE][0], L);
            warn(r, "wind.x", msg);
        }
    }
    if (!s->wind.n) warn(r, "wind", "no wind given: calm air");
    for (size_t k = 0; k < r->n_out && m->n_slosh; k++)
        if (!(r->hist[FA_H_AXIAL_ACCEL][k] > 0)) {
            int tank = 0;
            for (size_t i = 0; i < m->n_slosh; i++) tank |= m->slosh_scaled[i];
            if (tank) {
                char msg[224];
                snprintf(msg, sizeof msg, "axial acceleration <= 0 from t = %.4g s (coast): the "
                         "tank slosh analogues do not apply there; their coordinates are held",
                         r->hist[FA_H_T][k]);
                warn(r, "tanks", msg);
            }
            break;
        }
}

/* The same flight with every elastic and slosh degree of freedom removed (the slosh liquid
 * then moves with its tank): its station peaks and max q beside the flexible ones, or a
 * warning when it fails. */
static void rigid_comparison(fa_result *r, const fa_spec *s, const fa_alloc *a,
                             const fa_run_opts *opts)
{
    fa_spec rs = *s;
    fa_tank tk[FA_MAX_SLOSH * 4];
    size_t nt = s->n_tanks < sizeof tk / sizeof tk[0] ? s->n_tanks : sizeof tk / sizeof tk[0];
    for (size_t i = 0; i < nt; i++) {
        tk[i] = s->tanks[i];
        tk[i].slosh = 0;
    }
    rs.tanks = tk;
    rs.n_tanks = nt;
    rs.n_slosh_given = 0;
    rs.n_modes = 0;
    rs.modes_given = NULL;
    rs.compare_rigid = 0;
    rs.envelope = 0;
    rs.allowables.given = 0;
    rs.allowables.wind_cover_flight = 0;
    fa_run_opts ro = {a, NULL, NULL, opts ? opts->cancel : NULL};
    fa_result *rr = NULL;
    fa_error rerr;
    int rrc = fa_flight_run(&rs, &ro, &rr, &rerr);
    if (rrc == FA_REACHED_END && rr) {
        r->rigid_peaks = fa_calloc(a, s->n_stations, sizeof *r->rigid_peaks);
        if (r->rigid_peaks) memcpy(r->rigid_peaks, rr->peaks, s->n_stations * sizeof *rr->peaks);
        r->rigid_max_q = rr->max_q;
    } else {
        char msg[224];
        snprintf(msg, sizeof msg, "rigid comparison flight failed: %.190s",
                 rr ? rr->reason : rerr.message);
        warn(r, "compare_rigid", msg);
    }
    fa_result_free(&rr);
}

int fa_vehicle_fly(const fa_vehicle *v, const fa_table *wind, const fa_table *crosswind,
                   const fa_run_opts *opts, fa_result **out, fa_error *err)
{
    fa_error dummy;
    if (!err) err = &dummy;
    memset(err, 0, sizeof *err);
    if (!out || !v) {
        fa_error_set(err, FA_EINVAL, "", "no vehicle or no output pointer");
        return FA_EINVAL;
    }
    *out = NULL;
    const fa_alloc *a = opts && opts->alloc ? opts->alloc : fa_alloc_default();
    fa_spec s = v->spec;
    if (wind) s.wind = *wind;
    if (crosswind) s.crosswind = *crosswind;
    int rc = FA_OK;
    /* the winds given here (the rest, and the spec's own winds, were checked with the vehicle) */
    if ((wind || crosswind) && (rc = fa_spec_check(&s, err))) return rc;

    flight F;
    memset(&F, 0, sizeof F);
    fa_result *r = NULL;
    eng_model_view(&F.m, &v->m, &s, a);
    F.eom.m = &F.m;
    const eng_model *m = &F.m;

    r = fa_calloc(a, 1, sizeof *r);
    if (!r) { rc = FA_ENOMEM; goto nomem; }
    r->alloc = a;
    r->units = s.units;
    r->length = s.length;
    r->diameter = s.diameter;
    r->nose_length = s.nose_length;
    r->gimbal_station = s.gimbal_station;
    size_t n_samples = (size_t)floor(s.t_final / s.output_interval + 1e-9) + 1;
    if ((rc = result_alloc(r, m, n_samples + 2))) goto nomem;
    if ((rc = flight_alloc(&F, &s, a, r->cap_out))) goto nomem;

    initial_state(m, &s, F.y);
    tolerance_scales(m, &s, F.scale);
    fa_ode_opts o = s.ode;
    o.atol_scale = F.scale;
    /* each plane's error norm on its own (dopri5): a yaw plane at rest leaves the step sizes,
       and so every number of the pitch plane, as they are without it */
    o.rms_split = m->lay.n_planes > 1 ? m->lay.pitch_dim : 0;
    const fa_stepper_type *st = fa_stepper_lookup(s.method);
    r->method = fa_stepper_name(st);
    if ((rc = fa_evolve_create(a, st, m->lay.dim, &o, &F.ev))) goto nomem;
    if ((rc = liftoff_check(m, &s, err))) goto fail;

    F.n_bp = breakpoints(&s, F.bp, breakpoints_cap(&s));
    F.n_levels = wind_levels(&s, F.levels);
    F.next_level = 0;
    F.hd_last = NAN;
    int status = integrate(&F, r, &s, n_samples, opts);
    r->status = status;
    r->stats = *fa_evolve_stats(F.ev);
    summarize(r, F.keep);
    if ((rc = eng_assess_finish(m, r, F.station_node))) goto nomem;
    flight_warnings(r, m, &s);
    if (s.compare_rigid && status == FA_REACHED_END && s.n_stations > 0 &&
        (m->n_modes > 0 || m->n_slosh > 0))
        rigid_comparison(r, &s, a, opts);
    rc = status;
    *out = r;
    r = NULL;
    goto done;
nomem:
    if (rc == FA_ENOMEM) fa_error_set(err, rc, "", "out of memory");
fail:
    fa_result_free(&r);
done:
    flight_free(&F, a);
    return rc;
}

int fa_flight_run(const fa_spec *spec, const fa_run_opts *opts, fa_result **out,
                  fa_error *err)
{
    fa_error dummy;
    if (!err) err = &dummy;
    if (out) *out = NULL;
    fa_vehicle *v = NULL;
    int rc = fa_vehicle_create(spec, opts, &v, err);
    if (rc) return rc;
    rc = fa_vehicle_fly(v, NULL, NULL, opts, out, err);
    fa_vehicle_free(&v);
    return rc;
}
