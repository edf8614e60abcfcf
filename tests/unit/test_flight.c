/* Rigid-body flight physics against closed forms (MODEL.md §13): vacuum ballistic flight,
 * vertical rise against the rocket equation, divergence of an uncontrolled statically unstable
 * vehicle at its linearized rate, a constant crosswind under attitude hold (trim ratio and
 * drift rate), failure paths that keep the partial history, and a prepared vehicle shared by
 * flights through different winds on several threads. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "api/api.h"
#include "engine/flexascent.h"
#include "testutil.h"

/* A uniform cylinder: L = 100 ft, D = 10 ft, 1000 slug, nose 10 ft; no tanks, rigid. */
typedef struct {
    fa_spec s;
    fa_mass_segment seg;
    fa_tank tank;
    fa_aero_component aero[2];
    double tt[2];
    double thrust_x[1], thrust_y[1], flow_x[1], flow_y[1];
    double ca_x[1], ca_y[1], cn_x[1], cn_y[1], cn2_y[1];
    double ga_x[1], ga_y[1], gr_y[1], gi_y[1];
    double pitch_x[1], pitch_y[1];
    double wind_x[2], wind_y[2];
    double y0[32];
} vehicle;

static void set_table(fa_table *t, size_t n, const double *x, const double *y)
{
    t->n = n;
    t->x = x;
    t->y = y;
}

static void cylinder(vehicle *v)
{
    memset(v, 0, sizeof *v);
    fa_spec *s = &v->s;
    fa_spec_init(s);
    s->length = 100;
    s->diameter = 10;
    s->nose_length = 10;
    v->seg = (fa_mass_segment){0, 100, 1000};
    s->segments = &v->seg;
    s->n_segments = 1;
    v->tt[0] = 0;
    v->tt[1] = 100;
    s->table_times = v->tt;
    s->n_table_times = 1;
    s->n_elements = 20;
    v->thrust_x[0] = 0;
    v->thrust_y[0] = 0;
    set_table(&s->thrust, 1, v->thrust_x, v->thrust_y);
    v->flow_x[0] = 0;
    v->flow_y[0] = 0;
    set_table(&s->mass_flow, 1, v->flow_x, v->flow_y);
    s->burnout_time = 1000;
    s->gimbal_station = 0;
    s->sensor_attitude_station = 50;
    s->sensor_rate_station = 50;
    v->ga_y[0] = 1;
    set_table(&s->gain_a, 1, v->ga_x, v->ga_y);
    v->gr_y[0] = 0.5;
    set_table(&s->gain_r, 1, v->ga_x, v->gr_y);
    v->gi_y[0] = 0;
    set_table(&s->gain_i, 1, v->ga_x, v->gi_y);
    s->pitch_kind = FA_PITCH_TABLE;
    v->pitch_y[0] = FA_PI / 2;
    set_table(&s->pitch_table, 1, v->pitch_x, v->pitch_y);
    s->vertical_rise_time = 0;
    s->method = "rk4-richardson";
    s->ode.rtol = 1e-10;
    s->ode.atol = 1e-12;
    s->t_final = 10;
    s->output_interval = 0.5;
    s->envelope = 0;
}

/* Nose-only normal force (2 per rad, slender-body): c.p. 2/3 of the nose aft of the tip,
 * at 93.33 ft (MODEL.md §5.1). */
static void nose_aero(vehicle *v)
{
    v->cn_y[0] = 2.0;
    v->aero[0] = (fa_aero_component){.kind = FA_AERO_NOSE_LINEAR, .x0 = 90, .x1 = 100};
    set_table(&v->aero[0].cn_alpha, 1, v->cn_x, v->cn_y);
    v->s.aero = v->aero;
    v->s.n_aero = 1;
}

static double *state(vehicle *v, size_t n_modes, size_t n_slosh)
{
    fa_layout l;
    fa_layout_init(&l, n_modes, n_slosh);
    v->s.initial_state = v->y0;
    v->s.initial_state_len = l.dim;
    return v->y0;
}

static fa_result *fly(const fa_spec *s, int expect)
{
    fa_result *r = NULL;
    fa_error err;
    int rc = fa_flight_run(s, NULL, &r, &err);
    if (rc != expect) fail_msg("flight status %d (%s), expected %d: %s %s", rc, fa_strerror(rc),
                               expect, err.path, err.message);
    return r;
}

static double last(const fa_result *r, int id) { return r->hist[id][r->n_out - 1]; }

/* Vacuum, thrust off: body-axis equations must reproduce the inertial parabola.  RK4 with
 * Richardson is exact for a quadratic in t, so only round-off remains: 1e-9 relative.  A sign
 * error in gravity (g_x = -g sin theta, g_y = -g cos theta) fails this test. */
static void test_ballistic(void **st)
{
    (void)st;
    vehicle v;
    cylinder(&v);
    v.s.thrust_on = 0;
    v.s.aero_on = 0;
    v.s.control_on = 0;
    double *y = state(&v, 0, 0);
    double th = 60 * FA_DEG, vx = 500, vy = 20, h0 = 10000;
    y[FA_Y_H] = h0;
    y[FA_Y_VX] = vx;
    y[FA_Y_VY] = vy;
    y[FA_Y_THETA] = th;
    v.s.t_final = 20;
    fa_result *r = fly(&v.s, FA_REACHED_END);
    double g = FA_G0_US, t = 20;
    double vr = vx * cos(th) - vy * sin(th), vh = vx * sin(th) + vy * cos(th);
    assert_close(last(r, FA_H_T), t, 0);
    assert_close(last(r, FA_H_RANGE), vr * t, 1e-9 * fabs(vr * t));
    assert_close(last(r, FA_H_ALTITUDE), h0 + vh * t - 0.5 * g * t * t, 1e-9 * h0);
    double v_end = sqrt(vr * vr + (vh - g * t) * (vh - g * t));
    assert_close(last(r, FA_H_VELOCITY), v_end, 1e-9 * v_end);
    assert_close(last(r, FA_H_THETA), 60.0, 1e-12);
    fa_result_free(&r);
}

/* The cylinder with a 2000-slug tank drained at mdot by thrust T, drag off (3000 slug). */
static void rocket(vehicle *v, double T, double mdot)
{
    cylinder(v);
    v->s.aero_on = 0;
    v->tank = (fa_tank){.name = "prop", .x_bottom = 10, .radius = 4.5, .density = 2.0,
                        .mass0 = 2000, .flow_fraction = 1.0, .slosh = 0};
    v->s.tanks = &v->tank;
    v->s.n_tanks = 1;
    v->s.n_table_times = 2;
    v->thrust_y[0] = T;
    v->flow_y[0] = mdot;
}

/* Vertical rise, drag off: V(t) = c ln(M0/M(t)) - g t and h(t) = c (t + (M/mdot) ln(M/M0))
 * - g t^2 / 2 with c = T/mdot (Tsiolkovsky with gravity loss).  The tank drains linearly,
 * so the tabulated mass is exact; 1e-8 relative leaves room for the adaptive error control
 * at rtol 1e-10.  A thrust sign error, or a mass flow not drawn from the tank, fails it. */
static void test_rocket_equation(void **st)
{
    (void)st;
    vehicle v;
    double M0 = 3000, mdot = 10, g = FA_G0_US, T = 1.5 * M0 * g;
    rocket(&v, T, mdot);
    v.s.t_final = 60;
    fa_result *r = fly(&v.s, FA_REACHED_END);
    double c = T / mdot;
    for (size_t k = 1; k < r->n_out; k++) {
        double t = r->hist[FA_H_T][k], M = M0 - mdot * t;
        double V = c * log(M0 / M) - g * t;
        double h = c * (t + (M / mdot) * log(M / M0)) - 0.5 * g * t * t;
        assert_close(r->hist[FA_H_MASS][k], M, 1e-9 * M);
        assert_close(r->hist[FA_H_VELOCITY][k], V, 1e-8 * V);
        assert_close(r->hist[FA_H_ALTITUDE][k], h, 1e-8 * h);
    }
    fa_result_free(&r);
}

/* The public seam (fa_system): the same vertical rise integrated by the caller with the
 * system's RHS and an evolve object of its own reaches the rocket-equation altitude and
 * speed (the tolerance as above); a bad spec is refused with no system. */
static void test_system_seam(void **st)
{
    (void)st;
    vehicle v;
    double M0 = 3000, mdot = 10, g = FA_G0_US, T = 1.5 * M0 * g;
    rocket(&v, T, mdot);
    v.s.t_final = 20;
    fa_system *sys = NULL;
    fa_error err;
    assert_int_equal(fa_system_create(&v.s, NULL, &sys, &err), FA_OK);
    const fa_ode_system *ode = fa_system_ode(sys);
    const fa_layout *lay = fa_system_layout(sys);
    assert_int_equal(ode->dim, lay->dim);
    double y[64] = {0};
    assert_true(lay->dim <= 64);
    y[FA_Y_THETA] = FA_PI / 2;
    fa_evolve *e = NULL;
    assert_int_equal(fa_evolve_create(NULL, fa_stepper_dopri5, ode->dim, &v.s.ode, &e), FA_OK);
    double t = 0, c = T / mdot, M = M0 - mdot * 20;
    assert_int_equal(fa_evolve_apply(e, ode, &t, 20, y, NULL), FA_OK);
    assert_close(y[FA_Y_VX], c * log(M0 / M) - g * 20, 1e-8 * y[FA_Y_VX]);
    assert_close(y[FA_Y_H], c * (20 + (M / mdot) * log(M / M0)) - 0.5 * g * 400, 1e-8 * y[FA_Y_H]);
    fa_evolve_free(&e);
    fa_system_free(&sys);
    assert_null(sys);
    v.s.length = -1;
    assert_int_equal(fa_system_create(&v.s, NULL, &sys, &err), FA_ESPEC);
    assert_null(sys);
    assert_string_equal(err.path, "length");
}

/* Uncontrolled, statically unstable, rigid, frozen, g = 0, T = A = 0 (constant speed),
 * pitch damping off: s^2 + Z s - mu_a = 0 (MODEL.md §13 test 4).  The angle of attack must
 * grow at s+ = (-Z + sqrt(Z^2 + 4 mu_a)) / 2 within 0.5 % once the stable root (-3.3/s) has
 * died out (after 1.5 s it is e^-10 of the growing one).  Reversing the aerodynamic moment
 * (or the normal force) fails it. */
static void test_unstable_divergence(void **st)
{
    (void)st;
    vehicle v;
    cylinder(&v);
    nose_aero(&v);
    v.s.thrust_on = 0;
    v.s.gravity_on = 0;
    v.s.control_on = 0;
    v.s.frozen = 1;
    v.s.aero_pitch_damping = 0;
    v.s.t_final = 3;
    v.s.output_interval = 0.05;
    double V = 1000, a0 = 1e-7;
    double *y = state(&v, 0, 0);
    y[FA_Y_VX] = V * cos(a0); /* flying vertically, nose a0 above the velocity */
    y[FA_Y_VY] = -V * sin(a0);
    y[FA_Y_THETA] = FA_PI / 2 + a0;
    fa_result *r = fly(&v.s, FA_REACHED_END);
    fa_atmos at;
    fa_atmosphere(0, FA_UNITS_US, &at);
    double S = FA_PI * 25, qsc = 0.5 * at.density * V * V * S * 2.0;
    double M = 1000, I = M * 100.0 * 100.0 / 12, la = (100 - 20.0 / 3) - 50;
    double Z = qsc / (M * V), mu = qsc * la / I;
    double sp = (-Z + sqrt(Z * Z + 4 * mu)) / 2;
    size_t k1 = 30, k2 = 60; /* 1.5 s and 3 s */
    double a1 = r->hist[FA_H_ALPHA][k1], a2 = r->hist[FA_H_ALPHA][k2];
    assert_true(a1 > 0 && a2 > a1);
    double rate = log(a2 / a1) / (r->hist[FA_H_T][k2] - r->hist[FA_H_T][k1]);
    assert_close(rate, sp, 5e-3 * sp);
    fa_result_free(&r);
}

/* Constant crosswind, attitude hold, rigid, frozen, g = 0, T = A (MODEL.md §13 test 5):
 * alpha(0+) = w/V; afterwards the trim ratio delta/alpha = -(q S CNa l_a)/(T l_c) within 2 %
 * and alpha decays at lambda = q S CNa (1 + l_a/l_c)/(M V) within 5 %.  A control-sign error
 * diverges; a wrong gimbal side-force sign changes lambda by a factor ~ 15. */
static void test_constant_wind_trim(void **st)
{
    (void)st;
    vehicle v;
    cylinder(&v);
    nose_aero(&v);
    v.s.gravity_on = 0;
    v.s.frozen = 1;
    v.s.aero_pitch_damping = 0;
    double V = 1000, w = 20;
    fa_atmos at;
    fa_atmosphere(0, FA_UNITS_US, &at);
    double S = FA_PI * 25, q = 0.5 * at.density * V * V;
    double T = q * S * 1.0; /* C_A = 1 below, so T = A at V */
    v.thrust_y[0] = T;
    v.ca_y[0] = 1.0;
    set_table(&v.s.axial_coeff, 1, v.ca_x, v.ca_y);
    /* autopilot: rigid closed-loop frequency 20 rad/s, damping 0.7 (MODEL.md §7.4 rule): a
       high gain, so that the attitude error needed to hold delta is small ("attitude hold") */
    double M = 1000, I = M * 1e4 / 12, la = (100 - 20.0 / 3) - 50, lc = 50;
    double qsc = q * S * 2.0, mua = qsc * la / I, muc = T * lc / I, wc = 20;
    double a0 = (wc * wc + mua) / muc, a1 = 2 * 0.7 * wc / muc;
    v.ga_y[0] = a0;
    v.gr_y[0] = a1 / a0;
    /* unity filter and a fast actuator, so the loop is the ideal second-order one */
    double wf = 40;
    v.s.filter_num[0] = v.s.filter_den[0] = wf * wf;
    v.s.filter_num[1] = v.s.filter_den[1] = 2 * 0.7 * wf;
    v.s.filter_num[2] = 1;
    v.s.actuator_tau = 0.002;
    v.s.actuator_omega = 500;
    v.s.actuator_zeta = 0.7;
    v.s.delta_max = 20 * FA_DEG;
    v.wind_x[0] = 0;
    v.wind_x[1] = 1e6;
    v.wind_y[0] = v.wind_y[1] = w;
    set_table(&v.s.wind, 2, v.wind_x, v.wind_y);
    double *y = state(&v, 0, 0);
    y[FA_Y_VX] = V;
    y[FA_Y_THETA] = FA_PI / 2;
    v.s.t_final = 12;
    v.s.output_interval = 0.05;
    fa_result *r = fly(&v.s, FA_REACHED_END);
    if (getenv("FA_TEST_DUMP"))
        for (size_t k = 0; k < r->n_out; k += 10)
            printf("t %g alpha_r %g delta %g theta %g ratio %g\n", r->hist[FA_H_T][k],
                   r->hist[FA_H_ALPHA][k], r->hist[FA_H_DELTA][k], r->hist[FA_H_THETA][k],
                   r->hist[FA_H_DELTA][k] / r->hist[FA_H_ALPHA][k]);
    assert_close(r->hist[FA_H_ALPHA][0], atan2(w, V) / FA_DEG, 1e-9);
    double ratio = -mua / muc;
    /* with a finite gain the attitude gives way by -delta/a0, so d(alpha)/dt picks up
       theta-dot = (mua/muc)/a0 * d(alpha)/dt: the drift rate is lambda / (1 - (mua/muc)/a0)
       (a 2.4 % correction here; MODEL.md's formula is its a0 -> infinity limit) */
    double lambda = qsc * (1 + la / lc) / (M * V) / (1 - (mua / muc) / a0);
    size_t k1 = 100, k2 = 200; /* 5 s and 10 s: loop transients (20 rad/s) long gone */
    for (size_t k = k1; k <= k2; k += 20) {
        double d = r->hist[FA_H_DELTA][k], a = r->hist[FA_H_ALPHA][k];
        assert_close(d / a, ratio, 0.02 * fabs(ratio));
    }
    double a1v = r->hist[FA_H_ALPHA][k1], a2v = r->hist[FA_H_ALPHA][k2];
    double rate = -log(a2v / a1v) / (r->hist[FA_H_T][k2] - r->hist[FA_H_T][k1]);
    assert_close(rate, lambda, 0.05 * lambda);
    fa_result_free(&r);
}

/* Failures keep the partial history and the reason. */
static void test_failure_keeps_history(void **st)
{
    (void)st;
    vehicle v;
    cylinder(&v);
    v.s.thrust_on = 0;
    v.s.aero_on = 0;
    v.s.control_on = 0;
    double *y = state(&v, 0, 0);
    y[FA_Y_H] = 1000;
    y[FA_Y_THETA] = FA_PI / 2;
    v.s.t_final = 30; /* falls 1000 ft in 7.9 s */
    fa_result *r = fly(&v.s, FA_EGROUND);
    assert_non_null(r);
    assert_true(r->n_out >= 15);
    assert_true(strstr(r->reason, "ground") != NULL);
    assert_true(last(r, FA_H_T) < 8.5 && last(r, FA_H_T) > 7.5);
    fa_result_free(&r);

    /* thrust below weight on the pad: a clear error, no flight */
    cylinder(&v);
    v.thrust_y[0] = 0.9 * 1000 * FA_G0_US;
    fa_error err;
    int rc = fa_flight_run(&v.s, NULL, &r, &err);
    assert_int_equal(rc, FA_ENOLIFTOFF);
    assert_null(r);
    assert_string_equal(err.path, "thrust"); /* the fa_spec member: the engine's terms */
}

/* Allocation failures through the allocator hook: with the n-th allocation failing, for every
 * n up to the number the flight makes, the flight returns FA_ENOMEM with no result and no
 * leak (the sanitizer builds check the leaks); with no failure it succeeds. */
typedef struct {
    long count, fail_at;
} alloc_ctl;

static void *failing_alloc(void *ud, void *ptr, size_t size)
{
    alloc_ctl *c = ud;
    if (size == 0) {
        free(ptr);
        return NULL;
    }
    if (c->fail_at >= 0 && c->count++ == c->fail_at) return NULL;
    return realloc(ptr, size);
}

static void test_allocation_failures(void **st)
{
    (void)st;
    vehicle v;
    cylinder(&v);
    v.thrust_y[0] = 2 * 1000 * FA_G0_US;
    v.s.t_final = 2;
    alloc_ctl c = {0, -1};
    fa_alloc a = {failing_alloc, &c};
    fa_run_opts o = {&a, NULL, NULL, NULL};
    fa_result *r = NULL;
    fa_error err;
    c.fail_at = 1 << 30; /* count only */
    assert_int_equal(fa_flight_run(&v.s, &o, &r, &err), FA_REACHED_END);
    fa_result_free(&r);
    long total = c.count;
    assert_true(total > 10);
    for (long n = 0; n < total; n++) {
        c.count = 0;
        c.fail_at = n;
        int rc = fa_flight_run(&v.s, &o, &r, &err);
        if (rc != FA_ENOMEM) fail_msg("allocation %ld of %ld failing gave %d", n, total, rc);
        assert_null(r);
    }
}

/* A step-size floor the flight cannot respect fails with FA_ESTEP_MIN and keeps the history
 * up to the last accepted step, with the reason. */
static void test_step_floor_keeps_history(void **st)
{
    (void)st;
    vehicle v;
    cylinder(&v);
    nose_aero(&v);
    v.thrust_y[0] = 2 * 1000 * FA_G0_US;
    v.ca_y[0] = 0.3;
    set_table(&v.s.axial_coeff, 1, v.ca_x, v.ca_y);
    /* a 500 rad/s actuator: RK4 is unstable above h = 2.8/500 s, far below the floor */
    v.s.actuator_tau = 0.002;
    v.s.actuator_omega = 500;
    v.s.ode.dt_min = 0.02;
    v.s.ode.dt_initial = 0.05;
    v.s.t_final = 30;
    fa_result *r = fly(&v.s, FA_ESTEP_MIN);
    assert_non_null(r);
    assert_true(r->n_out >= 1);
    assert_int_equal(r->status, FA_ESTEP_MIN);
    assert_non_null(strstr(r->reason, "dt_min"));
    for (size_t k = 0; k < r->n_out; k++) assert_true(isfinite(r->hist[FA_H_ALTITUDE][k]));
    fa_result_free(&r);
}

/* The example, rigid, without wind: the zero-lift attitude program (the engine's own
 * point-mass gravity turn) keeps |alpha| below 0.5 deg after 30 s with the command-rate
 * feed-forward on (MODEL.md §13 test 7; 0.39 deg measured: the point-mass reference has no
 * normal force or control dynamics), and below 1 deg without it (0.48 deg measured: the
 * K_R theta_c' lag adds to it).  A program that is not zero-lift (e.g. a sign error in the
 * gravity turn or in the thrust/drag of the reference run) gives several degrees. */
static void test_zero_lift_no_wind(void **st)
{
    (void)st;
    api_job *job = example_job("rigid");
    for (int ff = 1; ff >= 0; ff--) {
        fa_spec s = *api_job_spec(job);
        s.wind.n = 0;
        s.command_rate_feedforward = ff;
        fa_result *r = fly(&s, FA_REACHED_END);
        double amax = 0;
        for (size_t k = 0; k < r->n_out; k++)
            if (r->hist[FA_H_T][k] >= 30) amax = fmax(amax, fabs(r->hist[FA_H_ALPHA][k]));
        double bound = ff ? 0.5 : 1.0;
        if (!(amax < bound)) fail_msg("max |alpha| after 30 s = %g deg (feed-forward %d)", amax, ff);
        assert_true(r->max_q.value > 500); /* it really flew through max q */
        fa_result_free(&r);
    }
    api_job_free(&job);
}

/* ---- a prepared vehicle flown through many winds ---------------------------------------- */

/* Two results equal to the last bit: every history, the loads at the stations, the
 * envelope and the peaks (a flight through a shared vehicle must be the very flight
 * fa_flight_run flies, or a campaign's rows would depend on how they were computed). */
static void assert_same_flight(const fa_result *a, const fa_result *b)
{
    assert_int_equal(a->status, b->status);
    assert_int_equal(a->n_out, b->n_out);
    assert_int_equal(a->n_planes, b->n_planes);
    size_t n = a->n_out;
    for (int h = 0; h < FA_H_COUNT; h++)
        if (memcmp(a->hist[h], b->hist[h], n * sizeof(double)))
            fail_msg("history %s differs", fa_hist_name(h));
    for (size_t i = 0; i < a->n_stations; i++) {
        size_t o = i * a->cap_out;
        assert_memory_equal(a->bending + o, b->bending + o, n * sizeof(double));
        assert_memory_equal(a->bending_yaw + o, b->bending_yaw + o, n * sizeof(double));
        assert_memory_equal(a->axial + o, b->axial + o, n * sizeof(double));
        assert_memory_equal(&a->peaks_res[i], &b->peaks_res[i], sizeof a->peaks_res[i]);
    }
    assert_memory_equal(a->env_res_max, b->env_res_max, a->n_env * sizeof(double));
    assert_memory_equal(&a->stats, &b->stats, sizeof a->stats);
}

/* The example's headwind table scaled by f into y (the crosswind of a member). */
static void scaled_wind(const fa_spec *s, double f, double *y)
{
    for (size_t k = 0; k < s->wind.n; k++) y[k] = f * s->wind.y[k];
}

typedef struct {
    const fa_vehicle *v;
    fa_table wind, cross;
    fa_result *r;
    int rc;
} fly_job;

static void *fly_thread(void *arg)
{
    fly_job *j = arg;
    fa_error err;
    j->rc = fa_vehicle_fly(j->v, &j->wind, &j->cross, NULL, &j->r, &err);
    return NULL;
}

/* One vehicle (the example, built without its wind), flown through the headwind alone, then
 * with a crosswind (the yaw plane), then by two threads at once: each flight equals
 * fa_flight_run of the spec with those winds, bit for bit, and the shared vehicle is left as
 * it was (the concurrent flights agree with the serial ones).  A bad member wind is refused
 * with the field named, and the vehicle still flies afterwards. */
static void test_vehicle_shared(void **st)
{
    (void)st;
    api_job *job = example_job("paper");
    fa_spec s = *api_job_spec(job);
    s.method = "dopri5"; /* the cheaper integrator: this test is about sharing, not accuracy */
    s.compare_rigid = 0;
    fa_spec base = s;
    base.wind = base.crosswind = (fa_table){0, NULL, NULL};
    fa_vehicle *v = NULL;
    fa_error err;
    assert_int_equal(fa_vehicle_create(&base, NULL, &v, &err), FA_OK);
    assert_non_null(fa_vehicle_spec(v));
    size_t nw = s.wind.n;
    double *cy = malloc(nw * sizeof *cy), *cy2 = malloc(nw * sizeof *cy2);
    assert_non_null(cy);
    assert_non_null(cy2);
    scaled_wind(&s, 0.6, cy);
    scaled_wind(&s, -0.3, cy2);
    fa_table none = {0, NULL, NULL}, cross = {nw, s.wind.x, cy}, cross2 = {nw, s.wind.x, cy2};
    fa_table winds[3] = {none, cross, cross2};
    fa_result *serial[3] = {NULL, NULL, NULL};
    for (int c = 0; c < 3; c++) {
        fa_spec one = s;
        one.crosswind = winds[c];
        fa_result *ref = NULL;
        assert_int_equal(fa_flight_run(&one, NULL, &ref, &err), FA_REACHED_END);
        assert_int_equal(fa_vehicle_fly(v, &s.wind, &winds[c], NULL, &serial[c], &err),
                         FA_REACHED_END);
        assert_int_equal(serial[c]->n_planes, c == 0 ? 1 : 2);
        assert_same_flight(ref, serial[c]);
        fa_result_free(&ref);
    }
    /* the crosswind made a difference (else the comparison above proves little) */
    assert_true(serial[1]->peaks_res[1].max != serial[0]->peaks_res[1].max);

    fly_job jobs[2] = {{v, s.wind, cross, NULL, 0}, {v, s.wind, cross2, NULL, 0}};
    pthread_t th[2];
    for (int i = 0; i < 2; i++) assert_int_equal(pthread_create(&th[i], NULL, fly_thread, &jobs[i]), 0);
    for (int i = 0; i < 2; i++) pthread_join(th[i], NULL);
    for (int i = 0; i < 2; i++) {
        assert_int_equal(jobs[i].rc, FA_REACHED_END);
        assert_same_flight(serial[1 + i], jobs[i].r);
        fa_result_free(&jobs[i].r);
    }

    /* a member wind that is not a table: refused, naming it; the vehicle is unharmed */
    double bx[2] = {1000, 0}, by[2] = {1, 2};
    fa_table bad = {2, bx, by};
    fa_result *r = NULL;
    assert_int_equal(fa_vehicle_fly(v, &bad, NULL, NULL, &r, &err), FA_ESPEC);
    assert_null(r);
    assert_non_null(strstr(err.path, "wind"));
    assert_int_equal(fa_vehicle_fly(v, &s.wind, &none, NULL, &r, &err), FA_REACHED_END);
    assert_same_flight(serial[0], r);
    fa_result_free(&r);

    for (int c = 0; c < 3; c++) fa_result_free(&serial[c]);
    free(cy);
    free(cy2);
    fa_vehicle_free(&v);
    assert_null(v);
    fa_vehicle_free(&v); /* NULL: nothing */
    api_job_free(&job);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ballistic),
        cmocka_unit_test(test_rocket_equation),
        cmocka_unit_test(test_system_seam),
        cmocka_unit_test(test_unstable_divergence),
        cmocka_unit_test(test_constant_wind_trim),
        cmocka_unit_test(test_failure_keeps_history),
        cmocka_unit_test(test_allocation_failures),
        cmocka_unit_test(test_step_floor_keeps_history),
        cmocka_unit_test(test_zero_lift_no_wind),
        cmocka_unit_test(test_vehicle_shared),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
