/* Flight driver: builds the model, integrates the equations of motion from the pad to
 * t_final landing exactly on every output time and table breakpoint, samples histories and
 * loads, and keeps the partial history and the reason when a flight fails. */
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
    ALLOC(stations, nst);
    ALLOC(peaks, nst);
    ALLOC(env_station, nn);
    ALLOC(env_max, nn);
    ALLOC(env_min, nn);
    ALLOC(env_at_maxq, nn);
    ALLOC(modes, m->nt * n);
    ALLOC(shape_stations, nn);
    ALLOC(shapes, m->nt * n * nn);
    if (m->spec->envelope) ALLOC(bend_dist, cap * nn);
#undef ALLOC
    r->n_env = nn;
    r->n_shape_stations = nn;
    r->n_mode_times = m->nt;
    if (nst) memcpy(r->stations, m->spec->stations, nst * sizeof(double));
    memcpy(r->env_station, m->x, nn * sizeof(double));
    memcpy(r->shape_stations, m->x, nn * sizeof(double));
    for (size_t k = 0; k < ns; k++) memcpy(r->slosh_names[k], m->slosh_names[k], 32);
    for (size_t s = 0; s < nn; s++) {
        r->env_max[s] = -INFINITY;
        r->env_min[s] = INFINITY;
    }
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
    double *mb, *sh, *mbmd;   /* [nn] loads at the nodes of one sample */
    size_t *station_node;     /* [n_stations] mesh node of each output station */
    double *y, *dydt, *scale; /* [dim] state, derivative, atol scale per component */
    double *bp;               /* [n_bp] breakpoints: times the steps land on */
    size_t n_bp;
    fa_evolve *ev;
} flight;

static void sample(flight *F, fa_result *r, double t, const double *y, double *dydt)
{
    const eng_model *m = &F->m;
    eng_aux aux;
    if (eng_eom_eval(&F->eom, t, y, dydt, &aux) != 0) return;
    size_t k = r->n_out;
    if (k >= r->cap_out) return;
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
    H[FA_H_THETA_CMD][k] = aux.theta_c / FA_DEG;
    H[FA_H_GAMMA][k] = aux.gamma / FA_DEG;
    H[FA_H_ALPHA][k] = aux.alpha_r / FA_DEG;
    H[FA_H_ALPHA_WIND][k] = aux.alpha_w / FA_DEG;
    H[FA_H_ALPHA_RIGID][k] = aux.alpha / FA_DEG;
    H[FA_H_DELTA][k] = y[m->lay.delta] / FA_DEG;
    H[FA_H_DELTA_CMD][k] = aux.delta_c / FA_DEG;
    H[FA_H_WIND][k] = aux.wind;
    H[FA_H_THETADOT][k] = y[FA_Y_THETADOT] / FA_DEG;
    H[FA_H_THRUST][k] = aux.thrust;
    H[FA_H_MASS][k] = aux.mass;
    H[FA_H_XCG][k] = aux.xcg;
    H[FA_H_AXIAL_ACCEL][k] = aux.ax;
    H[FA_H_NORMAL_FORCE][k] = aux.normal;
    H[FA_H_VX][k] = y[FA_Y_VX];
    H[FA_H_VY][k] = y[FA_Y_VY];
    for (size_t i = 0; i < m->n_modes; i++) {
        r->mode_q[i * r->cap_out + k] = y[m->lay.q + i];
        r->mode_qdot[i * r->cap_out + k] = y[m->lay.qdot + i];
    }
    for (size_t i = 0; i < m->n_slosh; i++) {
        r->slosh[i * r->cap_out + k] = y[m->lay.zeta + i];
        r->slosh_dot[i * r->cap_out + k] = y[m->lay.zetadot + i];
        r->slosh_station[i * r->cap_out + k] = aux.row[m->rl.sl_x + i];
    }
    eng_loads_nodes(m, y, &aux, &F->ls, F->mb, F->sh, F->mbmd);
    for (size_t i = 0; i < r->n_stations; i++) {
        size_t nd = F->station_node[i];
        r->bending[i * r->cap_out + k] = F->mb[nd];
        r->shear[i * r->cap_out + k] = F->sh[nd];
        r->bending_md[i * r->cap_out + k] = F->mbmd[nd];
    }
    r->closure_moment[k] = F->mb[0];
    r->closure_shear[k] = F->sh[0];
    if (r->bend_dist) memcpy(r->bend_dist + k * m->nn, F->mb, m->nn * sizeof(double));
    for (size_t s = 0; s < m->nn; s++) {
        if (F->mb[s] > r->env_max[s]) r->env_max[s] = F->mb[s];
        if (F->mb[s] < r->env_min[s]) r->env_min[s] = F->mb[s];
    }
    if (aux.q > r->max_q.value || k == 0) {
        r->max_q.value = aux.q;
        r->max_q.time = t;
        r->max_q.mach = aux.mach;
        r->max_q.altitude = y[FA_Y_H];
        memcpy(r->env_at_maxq, F->mb, m->nn * sizeof(double));
    }
    r->n_out = k + 1;
}

static void peak_abs(const double *v, const double *t, size_t n, fa_peak *p)
{
    p->value = 0;
    for (size_t k = 0; k < n; k++)
        if (fabs(v[k]) > fabs(p->value)) {
            p->value = v[k];
            p->time = t[k];
        }
}

static void summarize(fa_result *r)
{
    const double *t = r->hist[FA_H_T];
    size_t n = r->n_out;
    /* angle of attack and gimbal peaks after lift-off transients: whole flight, signed */
    peak_abs(r->hist[FA_H_ALPHA], t, n, &r->max_alpha);
    peak_abs(r->hist[FA_H_ALPHA_RIGID], t, n, &r->max_alpha_rigid);
    peak_abs(r->hist[FA_H_DELTA], t, n, &r->max_gimbal);
    fa_peak *pk3[3] = {&r->max_alpha, &r->max_alpha_rigid, &r->max_gimbal};
    for (int i = 0; i < 3; i++)
        for (size_t k = 0; k < n; k++)
            if (t[k] == pk3[i]->time) {
                pk3[i]->mach = r->hist[FA_H_MACH][k];
                pk3[i]->altitude = r->hist[FA_H_ALTITUDE][k];
            }
    for (size_t i = 0; i < r->n_stations; i++) {
        fa_station_peak *pk = &r->peaks[i];
        pk->station = r->stations[i];
        pk->max = -INFINITY;
        pk->min = INFINITY;
        for (size_t k = 0; k < n; k++) {
            double v = r->bending[i * r->cap_out + k];
            if (v > pk->max) { pk->max = v; pk->time_of_max = t[k]; }
            if (v < pk->min) { pk->min = v; pk->time_of_min = t[k]; }
        }
        if (n == 0) pk->max = pk->min = 0;
    }
    for (size_t i = 0; i < r->n_modes && i < FA_MAX_MODES; i++)
        for (size_t k = 0; k < n; k++)
            r->max_mode_q[i] = fmax(r->max_mode_q[i], fabs(r->mode_q[i * r->cap_out + k]));
    for (size_t i = 0; i < r->n_slosh && i < FA_MAX_SLOSH; i++)
        for (size_t k = 0; k < n; k++)
            r->max_slosh[i] = fmax(r->max_slosh[i], fabs(r->slosh[i * r->cap_out + k]));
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

/* Room for the breakpoints of s (see breakpoints). */
static size_t breakpoints_cap(const fa_spec *s)
{
    return s->n_table_times + s->thrust.n + s->mass_flow.n + s->pitch_table.n + 8;
}

/* The work vectors of a flight on the built model F->m; FA_OK or FA_ENOMEM. */
static int flight_alloc(flight *F, const fa_spec *s, const fa_alloc *a)
{
    const eng_model *m = &F->m;
    size_t dim = m->lay.dim;
    F->y = fa_calloc(a, dim, sizeof *F->y);
    F->dydt = fa_calloc(a, dim, sizeof *F->dydt);
    F->scale = fa_calloc(a, dim, sizeof *F->scale);
    F->bp = fa_calloc(a, breakpoints_cap(s), sizeof *F->bp);
    F->mb = fa_calloc(a, m->nn, sizeof(double));
    F->sh = fa_calloc(a, m->nn, sizeof(double));
    F->mbmd = fa_calloc(a, m->nn, sizeof(double));
    F->station_node = fa_calloc(a, s->n_stations ? s->n_stations : 1, sizeof(size_t));
    if (!F->y || !F->dydt || !F->scale || !F->bp || !F->mb || !F->sh || !F->mbmd ||
        !F->station_node)
        return FA_ENOMEM;
    if (eng_loads_scratch_alloc(m, &F->ls)) return FA_ENOMEM;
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
    fa_free(a, F->mb);
    fa_free(a, F->sh);
    fa_free(a, F->mbmd);
    fa_free(a, F->station_node);
    eng_model_free(&F->m);
}

/* On the pad, vertical (or the spec's initial state, for tests). */
static void initial_state(const eng_model *m, const fa_spec *s, double *y)
{
    size_t dim = m->lay.dim;
    y[FA_Y_H] = s->launch_altitude;
    y[FA_Y_THETA] = FA_PI / 2;
    if (s->initial_state && s->initial_state_len == dim)
        memcpy(y, s->initial_state, dim * sizeof *y);
}

/* Per-component multipliers of atol: each state weighed by what an error in it does. */
static void tolerance_scales(const eng_model *m, const fa_spec *s, double *scale)
{
    size_t dim = m->lay.dim;
    /* filter states are scaled by their steady gains (MODEL.md §11 step 3) */
    for (size_t i = 0; i < dim; i++) scale[i] = 1.0;
    scale[m->lay.xf1] = 1.0 / s->filter_den[0];
    scale[m->lay.xf2] = 1.0 / sqrt(s->filter_den[0]);
    /* the actuator's rate and acceleration states by its bandwidth: an error of atol in the
       deflection itself weighs as much as atol w_a in its rate and atol w_a^2 in its
       acceleration (the deflection an error there causes over one actuator time constant) */
    scale[m->lay.deltadot] = s->actuator_omega;
    scale[m->lay.deltaddot] = s->actuator_omega * s->actuator_omega;
    /* likewise each bending mode's and slosh mass's rate by its frequency (at lift-off; a
       tank's slosh frequency from the lift-off thrust-to-mass ratio) */
    for (size_t i = 0; i < m->n_modes; i++) {
        double w = m->rows[m->rl.omega + i];
        if (w > 0) scale[m->lay.qdot + i] = w;
    }
    double M0, x0;
    eng_row_totals(m, m->rows, &M0, &x0, NULL);
    fa_atmos a0;
    fa_atmosphere(s->launch_altitude, s->units, &a0);
    double ax0 = eng_thrust(s, 0, a0.pressure, NULL) / M0;
    for (size_t k = 0; k < m->n_slosh; k++) {
        double w2 = m->rows[m->rl.sl_k + k] * (m->slosh_scaled[k] ? ax0 : 1.0);
        if (w2 > 0) scale[m->lay.zetadot + k] = sqrt(w2);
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
                status = fa_evolve_step(F->ev, &sys, &t, t1, y);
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
    if (s->wind.n) {
        double hmax = 0;
        for (size_t k = 0; k < r->n_out; k++) hmax = fmax(hmax, r->hist[FA_H_ALTITUDE][k]);
        if (hmax > s->wind.x[s->wind.n - 1])
            warn(r, "wind.x", "flight went above the top of the wind table; the top "
                              "value was held");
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

int fa_flight_run(const fa_spec *spec, const fa_run_opts *opts, fa_result **out,
                  fa_error *err)
{
    fa_error dummy;
    if (!err) err = &dummy;
    memset(err, 0, sizeof *err);
    *out = NULL;
    const fa_alloc *a = opts && opts->alloc ? opts->alloc : fa_alloc_default();
    int rc = fa_spec_check(spec, err);
    if (rc) return rc;
    fa_spec s = *spec;
    if (s.ref_area <= 0) s.ref_area = FA_PI * s.diameter * s.diameter / 4;

    flight F;
    memset(&F, 0, sizeof F);
    fa_result *r = NULL;
    if ((rc = eng_model_build(&F.m, &s, a, err))) goto fail;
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
    if ((rc = flight_alloc(&F, &s, a))) goto nomem;

    initial_state(m, &s, F.y);
    tolerance_scales(m, &s, F.scale);
    fa_ode_opts o = s.ode;
    o.atol_scale = F.scale;
    const fa_stepper_type *st = fa_stepper_lookup(s.method);
    r->method = fa_stepper_name(st);
    if ((rc = fa_evolve_create(a, st, m->lay.dim, &o, &F.ev))) goto nomem;
    if ((rc = liftoff_check(m, &s, err))) goto fail;

    F.n_bp = breakpoints(&s, F.bp, breakpoints_cap(&s));
    int status = integrate(&F, r, &s, n_samples, opts);
    r->status = status;
    r->stats = *fa_evolve_stats(F.ev);
    summarize(r);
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
