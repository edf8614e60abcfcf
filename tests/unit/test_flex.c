/* Bending modes, slosh and loads against analytic and independent results (MODEL.md §13):
 * free-free beam frequencies, shapes, orthogonality and convergence; free vibration of the
 * coupled rigid/elastic/slosh system at the eigenfrequencies of an independently built
 * generalized eigenproblem, with energy conserved; a slosh mass in a constant acceleration
 * field (frequency and log decrement) and the §10.1 slosh table; normalization invariance;
 * quasi-static loads against the closed-form beam moment; load closure at the aft end. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <lapacke.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "api/api.h"
#include "engine/internal.h"
#include "wind/wind.h"
#include "testutil.h"

#define L_BEAM 100.0
#define M_LIN 10.0  /* slug/ft */
#define EI_BEAM 1e9 /* lbf ft^2 */

static const double beta_l[4] = {4.730040745, 7.853204624, 10.995607838, 14.137165491};

typedef struct {
    fa_spec s;
    fa_mass_segment seg;
    fa_point_mass pt;
    fa_tank tank;
    fa_slosh_given sg;
    fa_modes_given mg;
    fa_aero_component aero[2];
    double tt[1];
    double zero[1], one_x[1];
    double thrust_y[1], flow_y[1], ga_y[1], gr_y[1], pitch_y[1], cn_y[1], ca_y[1];
    double ei_x[1], ei_y[1];
    double sg_m[1], sg_x[1], sg_f[1], sg_z[1];
    double mg_st[201], mg_f[4], mg_d[4], mg_m[4], mg_shape[4 * 201], mg_slope[4 * 201];
    double y0[40];
} beam_vehicle;

static void tab(fa_table *t, size_t n, const double *x, const double *y)
{
    t->n = n;
    t->x = x;
    t->y = y;
}

/* Uniform free-free beam vehicle, everything off (no thrust, aero, gravity, control). */
static void uniform(beam_vehicle *v, size_t elements, size_t modes)
{
    memset(v, 0, sizeof *v);
    fa_spec *s = &v->s;
    fa_spec_init(s);
    s->length = L_BEAM;
    s->diameter = 10;
    s->nose_length = 10;
    v->seg = (fa_mass_segment){0, L_BEAM, M_LIN * L_BEAM};
    s->segments = &v->seg;
    s->n_segments = 1;
    s->table_times = v->tt;
    s->n_table_times = 1;
    s->n_elements = elements;
    s->n_modes = modes;
    s->modal_damping = 0;
    v->ei_y[0] = EI_BEAM;
    tab(&s->stiffness, 1, v->ei_x, v->ei_y);
    tab(&s->thrust, 1, v->zero, v->thrust_y);
    tab(&s->mass_flow, 1, v->zero, v->flow_y);
    s->burnout_time = 1e6;
    s->gimbal_station = 0;
    s->sensor_attitude_station = s->sensor_rate_station = 50;
    v->ga_y[0] = 1;
    v->gr_y[0] = 0.5;
    tab(&s->gain_a, 1, v->zero, v->ga_y);
    tab(&s->gain_r, 1, v->zero, v->gr_y);
    s->pitch_kind = FA_PITCH_TABLE;
    v->pitch_y[0] = FA_PI / 2;
    tab(&s->pitch_table, 1, v->zero, v->pitch_y);
    s->vertical_rise_time = 0;
    s->thrust_on = s->aero_on = s->gravity_on = s->control_on = 0;
    s->frozen = 1;
    s->ode.rtol = 1e-10;
    s->ode.atol = 1e-13;
    s->ode.dt_max = 0.01;
    s->t_final = 10;
    s->output_interval = 0.01;
    s->envelope = 0;
}

static double *initial(beam_vehicle *v, size_t n, size_t ns, fa_layout *l)
{
    fa_layout_init(l, n, ns);
    v->s.initial_state = v->y0;
    v->s.initial_state_len = l->dim;
    v->y0[FA_Y_THETA] = FA_PI / 2;
    return v->y0;
}

static double analytic_phi(int k, double x, double *slope)
{
    double b = beta_l[k] / L_BEAM, bl = beta_l[k];
    double sg = (cosh(bl) - cos(bl)) / (sinh(bl) - sin(bl));
    if (slope)
        *slope = b * (sinh(b * x) - sin(b * x) - sg * (cosh(b * x) + cos(b * x)));
    return cosh(b * x) + cos(b * x) - sg * (sinh(b * x) + sin(b * x));
}

static double analytic_omega(int k)
{
    return beta_l[k] * beta_l[k] * sqrt(EI_BEAM / (M_LIN * pow(L_BEAM, 4)));
}

/* integral of m(x) f(x) g(x) over the beam with 5-point Gauss on every element, using the
 * Hermite fields of the model (independent of the engine's mass matrices) */
static double mass_product(const eng_model *m, const double *f, const double *g, double xref,
                           int g_is_poly)
{
    static const double gx[5] = {-0.9061798459386640, -0.5384693101056831, 0.0,
                                 0.5384693101056831, 0.9061798459386640};
    static const double gw[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889,
                                 0.4786286704993665, 0.2369268850561891};
    double sum = 0;
    for (size_t e = 0; e < m->ne; e++) {
        double a = m->x[e], b = m->x[e + 1];
        for (int q = 0; q < 5; q++) {
            double x = 0.5 * (a + b) + 0.5 * (b - a) * gx[q], w = 0.5 * (b - a) * gw[q];
            double fv, gv = 1;
            eng_field_eval(m, f, x, &fv, NULL);
            if (g_is_poly == 1) gv = x - xref;
            else if (g && !g_is_poly) eng_field_eval(m, g, x, &gv, NULL);
            sum += w * M_LIN * fv * gv;
        }
    }
    return sum;
}

/* Free-free uniform beam: beta L = 4.7300, 7.8532, 10.9956 (Hermite FEM, 80 elements; the
 * error falls like h^4 and is 1.0e-6 for mode 2 at 40 elements, so 6e-8 here: 1e-6 relative
 * in frequency leaves a factor ~16; MODEL.md §9.2 quotes 1e-5 in beta L at 40); shapes normalized phi(0) = 1 equal the analytic ones over 2
 * (phi_n(0) = 2) within 1e-5 of the peak; generalized mass m L / 4; orthogonal to rigid
 * translation, rotation and each other to round-off (1e-10 of the norms). */
static void test_beam_uniform(void **st)
{
    (void)st;
    beam_vehicle v;
    uniform(&v, 80, 4);
    eng_model m;
    fa_error err;
    assert_int_equal(eng_model_build(&m, &v.s, NULL, &err), FA_OK);
    const double *row = m.rows;
    for (int k = 0; k < 4; k++) {
        /* the 4th mode has 3x fewer elements per half-wave than the 1st: 1e-5 */
        double tol = k < 3 ? 1e-6 : 1e-5;
        assert_close(row[m.rl.omega + k], analytic_omega(k), tol * analytic_omega(k));
        assert_close(row[m.rl.gmass + k], M_LIN * L_BEAM / 4, tol * M_LIN * L_BEAM / 4);
        const double *f = m.modes + (size_t)k * 2 * m.nn;
        double peak = 0, diff = 0;
        for (size_t s = 0; s < m.nn; s++) {
            double sl, ph = analytic_phi(k, m.x[s], &sl) / 2;
            peak = fmax(peak, fabs(ph));
            diff = fmax(diff, fabs(f[2 * s] - ph));
            diff = fmax(diff, fabs(f[2 * s + 1] - sl / 2) * L_BEAM / 10);
        }
        assert_true(diff < 10 * tol * peak);
        double norm = M_LIN * L_BEAM / 4;
        assert_true(fabs(mass_product(&m, f, NULL, 0, 2)) < 1e-10 * M_LIN * L_BEAM);
        assert_true(fabs(mass_product(&m, f, NULL, L_BEAM / 2, 1)) < 1e-10 * norm * L_BEAM);
        for (int j = 0; j < k; j++) {
            const double *g = m.modes + (size_t)j * 2 * m.nn;
            assert_true(fabs(mass_product(&m, f, g, 0, 0)) < 1e-10 * norm);
        }
        assert_close(mass_product(&m, f, f, 0, 0), row[m.rl.gmass + k], 1e-9 * norm);
    }
    eng_model_free(&m);
}

/* The documented limits fly and stay accurate: 2,000 elements (the most the spec allows), and
 * 2,000 elements with 64 output stations (the most), whose nodes split elements unevenly.  The
 * discretization error at 2,000 elements is (80 / 2000)^4 of the 6e-8 at 80 (3e-13), so what
 * is left is round-off: the shifted-inverse subspace iteration keeps it near eps times
 * lambda_4 / lambda_1 (~1e-14); 1e-9 in frequency and 1e-7 of the peak in shape leave a wide
 * margin, and an eigen-solve that lost eps times the largest eigenvalue (a banded reduction,
 * ~1e15 here) would miss them by orders of magnitude.  Orthogonal to the rigid-body modes to
 * 1e-10 of the norms. */
static void test_beam_uniform_fine(void **st)
{
    (void)st;
    static double stations[64];
    for (size_t pass = 0; pass < 2; pass++) {
        beam_vehicle v;
        uniform(&v, 2000, 4);
        if (pass == 1) {
            for (size_t i = 0; i < 64; i++) stations[i] = 0.7 + 1.5537 * (double)i; /* uneven */
            v.s.stations = stations;
            v.s.n_stations = 64;
        }
        eng_model m;
        fa_error err;
        memset(&err, 0, sizeof err);
        int rc = eng_model_build(&m, &v.s, NULL, &err);
        if (rc != FA_OK) fail_msg("pass %zu: %s", pass, err.message);
        for (int k = 0; k < 4; k++) {
            assert_close(m.rows[m.rl.omega + k], analytic_omega(k), 1e-9 * analytic_omega(k));
            const double *f = m.modes + (size_t)k * 2 * m.nn;
            double peak = 0, diff = 0;
            for (size_t s2 = 0; s2 < m.nn; s2++) {
                double ph = analytic_phi(k, m.x[s2], NULL) / 2;
                peak = fmax(peak, fabs(ph));
                diff = fmax(diff, fabs(f[2 * s2] - ph));
            }
            assert_true(diff < 1e-7 * peak);
            double norm = M_LIN * L_BEAM / 4;
            assert_true(fabs(mass_product(&m, f, NULL, 0, 2)) < 1e-10 * M_LIN * L_BEAM);
            assert_true(fabs(mass_product(&m, f, NULL, L_BEAM / 2, 1)) < 1e-10 * norm * L_BEAM);
        }
        eng_model_free(&m);
    }
}

/* Convergence with element count: the frequency error of the third mode falls like h^4
 * (Hermite cubics, consistent mass); the observed order between 8, 16 and 32 elements must
 * be 4 +- 0.5. */
static void test_beam_convergence(void **st)
{
    (void)st;
    double e[3];
    size_t ne[3] = {8, 16, 32};
    for (int i = 0; i < 3; i++) {
        beam_vehicle v;
        uniform(&v, ne[i], 3);
        eng_model m;
        fa_error err;
        assert_int_equal(eng_model_build(&m, &v.s, NULL, &err), FA_OK);
        e[i] = fabs(m.rows[m.rl.omega + 2] - analytic_omega(2)) / analytic_omega(2);
        eng_model_free(&m);
    }
    double p1 = log2(e[0] / e[1]), p2 = log2(e[1] / e[2]);
    if (!(fabs(p1 - 4) < 0.5 && fabs(p2 - 4) < 0.5))
        fail_msg("observed orders %g %g (errors %g %g %g)", p1, p2, e[0], e[1], e[2]);
}

/* Given modes: the analytic uniform-beam modes on 201 stations, scaled by c_k. */
static void given_modes(beam_vehicle *v, size_t nmodes, const double *c, double f_hz_scale)
{
    fa_modes_given *g = &v->mg;
    g->n_modes = nmodes;
    g->n_times = 1;
    g->n_stations = 201;
    g->times = v->tt;
    g->stations = v->mg_st;
    for (size_t s = 0; s < 201; s++) v->mg_st[s] = L_BEAM * (double)s / 200;
    for (size_t k = 0; k < nmodes; k++) {
        v->mg_f[k] = analytic_omega((int)k) / (2 * FA_PI) * f_hz_scale;
        v->mg_d[k] = 0.0;
        v->mg_m[k] = M_LIN * L_BEAM / 4 * c[k] * c[k];
        for (size_t s = 0; s < 201; s++) {
            double sl, ph = analytic_phi((int)k, v->mg_st[s], &sl);
            v->mg_shape[k * 201 + s] = c[k] * ph / 2;
            v->mg_slope[k * 201 + s] = c[k] * sl / 2;
        }
    }
    g->frequency_hz = v->mg_f;
    g->damping = v->mg_d;
    g->generalized_mass = v->mg_m;
    g->shape = v->mg_shape;
    g->slope = v->mg_slope;
    v->s.modes_given = g;
}

static void slosh_given(beam_vehicle *v, double mass, double x, double f_hz, double zeta)
{
    v->sg_m[0] = mass;
    v->sg_x[0] = x;
    v->sg_f[0] = f_hz;
    v->sg_z[0] = zeta;
    strcpy(v->sg.name, "given");
    tab(&v->sg.mass, 1, v->zero, v->sg_m);
    tab(&v->sg.station, 1, v->zero, v->sg_x);
    tab(&v->sg.frequency_hz, 1, v->zero, v->sg_f);
    tab(&v->sg.damping, 1, v->zero, v->sg_z);
    v->s.slosh_given = &v->sg;
    v->s.n_slosh_given = 1;
}

/* Period from upward zero crossings of x (linear interpolation between samples). */
static double period(const double *t, const double *x, size_t n, size_t stride, int *count)
{
    double first = -1, lastc = -1;
    int c = 0;
    for (size_t k = 1; k < n; k++) {
        double a = x[(k - 1) * stride], b = x[k * stride];
        if (a < 0 && b >= 0) {
            double tc = t[k - 1] + (t[k] - t[k - 1]) * (-a) / (b - a);
            if (first < 0) first = tc;
            lastc = tc;
            c++;
        }
    }
    *count = c;
    return c > 1 ? (lastc - first) / (c - 1) : NAN;
}

/* Free vibration with aero, thrust, gravity and control off: the engine's coupled
 * rigid/elastic/slosh system must oscillate at the eigenfrequencies of K - w^2 M built here
 * independently (mass matrix from the physical layout, MODEL.md §6.3 table; K = diag(0, 0,
 * M_i w_i^2, k)) and solved with LAPACK dsygv.  Started on one eigenvector, the response is
 * that single frequency: the zero-crossing period matches within 1e-4 (0.01 s samples
 * interpolated over ~40 cycles).  Energy T + U is conserved within 1e-7 relative (baseline
 * equations are exact to second order in the amplitude; the neglected terms are ~1e-8). */
static void test_free_vibration(void **st)
{
    (void)st;
    double c[2] = {1, 1};
    double ms = 50, xs = 30, fs = 0.9;
    for (int which = 0; which < 3; which++) {
        beam_vehicle v;
        uniform(&v, 40, 0);
        given_modes(&v, 2, c, 0.25);
        slosh_given(&v, ms, xs, fs, 0);
        /* independent model: totals of the uniform beam plus the slosh mass */
        double Mb = M_LIN * L_BEAM, M = Mb + ms;
        double xcg = (Mb * L_BEAM / 2 + ms * xs) / M;
        double Ip =
            Mb * L_BEAM * L_BEAM / 12 + Mb * pow(L_BEAM / 2 - xcg, 2) + ms * pow(xs - xcg, 2);
        double ph[2], w[2], Mi[2];
        for (int k = 0; k < 2; k++) {
            ph[k] = analytic_phi(k, xs, NULL) / 2;
            w[k] = analytic_omega(k) * 0.25;
            Mi[k] = M_LIN * L_BEAM / 4;
        }
        double xi = xs - xcg, ks = ms * pow(2 * FA_PI * fs, 2);
        enum { N = 5 };
        double A[N * N] = {0}, B[N * N] = {0}, ev[N];
        /* order: y, theta, q1, q2, zeta */
        B[0] = M; B[6] = Ip;
        B[0 * N + 4] = B[4 * N + 0] = ms;
        B[1 * N + 4] = B[4 * N + 1] = ms * xi;
        for (int k = 0; k < 2; k++) {
            int r = 2 + k;
            B[r * N + r] = Mi[k] + ms * ph[k] * ph[k];
            B[r * N + 0] = B[0 * N + r] = ms * ph[k];
            B[r * N + 1] = B[1 * N + r] = ms * xi * ph[k];
            B[r * N + 4] = B[4 * N + r] = ms * ph[k];
            A[r * N + r] = Mi[k] * w[k] * w[k];
        }
        B[2 * N + 3] = B[3 * N + 2] = ms * ph[0] * ph[1];
        B[4 * N + 4] = ms;
        A[4 * N + 4] = ks;
        double Bc[N * N];
        memcpy(Bc, B, sizeof B);
        assert_int_equal(LAPACKE_dsygv(LAPACK_ROW_MAJOR, 1, 'V', 'U', N, A, N, Bc, N, ev), 0);
        /* eigenvalues ascending: two rigid (0), then three elastic/slosh */
        int col = 2 + which;
        double omega = sqrt(ev[col]);
        fa_layout l;
        double *y = initial(&v, 2, 1, &l);
        double amp = 1e-3 / fabs(A[2 * N + col] + A[3 * N + col] + A[4 * N + col] + 1e-30);
        y[l.q] = A[2 * N + col] * amp;
        y[l.q + 1] = A[3 * N + col] * amp;
        y[l.zeta] = A[4 * N + col] * amp;
        v.s.t_final = fmin(60.0, 40 * 2 * FA_PI / omega);
        v.s.output_interval = 2 * FA_PI / omega / 200;
        fa_result *r = NULL;
        fa_error err;
        int rc = fa_flight_run(&v.s, NULL, &r, &err);
        if (rc != FA_REACHED_END) fail_msg("rc %d %s", rc, err.message);
        int n_cross;
        const double *sig = fabs(y[l.zeta]) > fabs(y[l.q]) ? r->slosh : r->mode_q;
        double T = period(r->hist[FA_H_T], sig, r->n_out, 1, &n_cross);
        assert_true(n_cross >= 10);
        assert_close(2 * FA_PI / T, omega, 1e-4 * omega);
        /* energy: 1/2 v' B v + 1/2 sum Mi wi^2 qi^2 + 1/2 k zeta^2 */
        double e0 = 0, emax = 0, emin = INFINITY;
        for (size_t k = 0; k < r->n_out; k++) {
            double vv[N] = {0};
            vv[0] = r->hist[FA_H_VY][k];
            vv[1] = r->hist[FA_H_THETADOT][k] * FA_DEG;
            vv[2] = r->mode_qdot[k];
            vv[3] = r->mode_qdot[r->cap_out + k];
            vv[4] = r->slosh_dot[k];
            double q1 = r->mode_q[k], q2 = r->mode_q[r->cap_out + k], z = r->slosh[k];
            double kin = 0;
            for (int i = 0; i < N; i++)
                for (int j = 0; j < N; j++) kin += 0.5 * vv[i] * B[i * N + j] * vv[j];
            double pot = 0.5 * Mi[0] * w[0] * w[0] * q1 * q1 +
                         0.5 * Mi[1] * w[1] * w[1] * q2 * q2 + 0.5 * ks * z * z;
            double e = kin + pot;
            if (k == 0) e0 = e;
            emax = fmax(emax, e);
            emin = fmin(emin, e);
        }
        if (!((emax - emin) < 1e-7 * e0))
            fail_msg("energy varies by %g of %g (mode %d)", (emax - emin) / e0, e0, which);
        fa_result_free(&r);
    }
}


/* MODEL.md §10.1 table: flat-bottom cylinder, first mode.  The table is given to 4
 * significant figures: 1e-3 relative. */
static void test_slosh_table(void **st)
{
    (void)st;
    static const double hr[4] = {0.5, 1.0, 2.0, 3.0};
    static const double m1[4] = {0.6601, 0.4322, 0.2270, 0.1515};
    static const double om[4] = {1.1563, 1.3232, 1.3560, 1.3569};
    static const double depth[4] = {0.4674, 0.7888, 1.0329, 1.0776};
    static const double lp[4] = {0.7479, 0.5712, 0.5438, 0.5431};
    for (int i = 0; i < 4; i++) {
        beam_vehicle v;
        uniform(&v, 40, 0);
        double R = 5, h = hr[i] * R, rho = 2.0;
        v.tank = (fa_tank){.name = "t", .x_bottom = 10, .radius = R, .density = rho,
                           .mass0 = rho * FA_PI * R * R * h, .flow_fraction = 0,
                           .slosh_damping = 0.05, .slosh = 1};
        v.s.tanks = &v.tank;
        v.s.n_tanks = 1;
        eng_model m;
        fa_error err;
        assert_int_equal(eng_model_build(&m, &v.s, NULL, &err), FA_OK);
        const double *row = m.rows;
        double kappa = row[m.rl.sl_k];
        assert_close(row[m.rl.sl_mass] / v.tank.mass0, m1[i], 1e-3 * m1[i]);
        assert_close(sqrt(kappa * R), om[i], 1e-3 * om[i]);
        assert_close((10 + h - row[m.rl.sl_x]) / R, depth[i], 1e-3 * depth[i]);
        assert_close(1 / (kappa * R), lp[i], 1e-3 * lp[i]);
        /* the non-sloshing part and the slosh mass keep the liquid's mass and c.g. */
        double M0 = 0, M1 = 0, xs = row[m.rl.sl_x], ms = row[m.rl.sl_mass];
        for (size_t e = 0; e < m.ne; e++) {
            double a = m.x[e], b = m.x[e + 1], em = m.elem_mass[e] - M_LIN;
            M0 += em * (b - a);
            M1 += em * (b * b - a * a) / 2;
        }
        assert_close(M0 + ms, v.tank.mass0, 1e-9 * v.tank.mass0);
        assert_close((M1 + ms * xs) / (M0 + ms), 10 + h / 2, 1e-9 * 10);
        eng_model_free(&m);
    }
}

/* A slosh mass on a very massive vehicle in a constant axial acceleration a_x: the slosh
 * coordinate oscillates at w = sqrt(a_x xi1 tanh(xi1 h/R)/R) with the specified damping
 * ratio.  Vehicle/slosh mass ratio 1e6, so the coupling shifts the frequency by ~1e-6.
 * Damped frequency from zero crossings within 1e-4, damping ratio from the logarithmic
 * decrement of successive peaks within 1 % (peaks sampled every 1/400 of a period). */
static void test_slosh_constant_acceleration(void **st)
{
    (void)st;
    beam_vehicle v;
    uniform(&v, 20, 0);
    v.seg.mass = 1e9;
    double R = 5, h = 10, rho = 2.0, zeta = 0.05;
    v.tank = (fa_tank){.name = "t", .x_bottom = 10, .radius = R, .density = rho,
                       .mass0 = rho * FA_PI * R * R * h, .flow_fraction = 0,
                       .slosh_damping = zeta, .slosh = 1};
    v.s.tanks = &v.tank;
    v.s.n_tanks = 1;
    double ax = 1.25 * FA_G0_US;
    v.thrust_y[0] = ax * (1e9 + v.tank.mass0);
    v.s.thrust_on = 1;
    fa_layout l;
    double *y = initial(&v, 0, 1, &l);
    y[l.zeta] = 0.1;
    double xi = 1.841184, w = sqrt(ax * xi * tanh(xi * h / R) / R);
    double wd = w * sqrt(1 - zeta * zeta);
    v.s.t_final = 8 * 2 * FA_PI / w;
    v.s.output_interval = 2 * FA_PI / w / 400;
    fa_result *r = NULL;
    fa_error err;
    assert_int_equal(fa_flight_run(&v.s, NULL, &r, &err), FA_REACHED_END);
    int n;
    double T = period(r->hist[FA_H_T], r->slosh, r->n_out, 1, &n);
    assert_true(n >= 6);
    assert_close(2 * FA_PI / T, wd, 1e-4 * wd);
    double pk[16];
    int np = 0;
    for (size_t k = 1; k + 1 < r->n_out && np < 16; k++)
        if (r->slosh[k] > r->slosh[k - 1] && r->slosh[k] >= r->slosh[k + 1]) pk[np++] = r->slosh[k];
    assert_true(np >= 5);
    double dlog = log(pk[0] / pk[4]) / 4;
    double zeta_obs = dlog / sqrt(4 * FA_PI * FA_PI + dlog * dlog);
    assert_close(zeta_obs, zeta, 0.01 * zeta);
    fa_result_free(&r);
}

/* A flight with given modes whose shapes are scaled by c_k (generalized masses by c_k^2):
 * theta, alpha, delta, the gimbal-station deflection sum_k phi_k(x_g) q_k and the bending
 * moment are unchanged (MODEL.md §13 test 10).  Fixed-step RK4, so both runs take the same
 * steps and differ only by round-off: 1e-10 relative to each signal's peak. */
static void run_scaled(const double *c, fa_result **out)
{
    static beam_vehicle v; /* large: keep off the stack */
    uniform(&v, 40, 0);
    given_modes(&v, 2, c, 0.5);
    slosh_given(&v, 50, 30, 0.8, 0.05);
    v.s.thrust_on = v.s.aero_on = v.s.gravity_on = v.s.control_on = 1;
    v.s.frozen = 0;
    v.cn_y[0] = 2.0;
    v.aero[0] = (fa_aero_component){.kind = FA_AERO_NOSE_LINEAR, .x0 = 90, .x1 = 100};
    tab(&v.aero[0].cn_alpha, 1, v.zero, v.cn_y);
    v.aero[1] = (fa_aero_component){.kind = FA_AERO_UNIFORM, .x0 = 0, .x1 = 15};
    tab(&v.aero[1].cn_alpha, 1, v.zero, v.cn_y);
    v.s.aero = v.aero;
    v.s.n_aero = 2;
    v.thrust_y[0] = 1.6 * 1050 * FA_G0_US;
    v.ga_y[0] = 2.0;
    v.gr_y[0] = 0.4;
    static double wx[2] = {0, 1e5}, wy[2] = {40, 40};
    tab(&v.s.wind, 2, wx, wy);
    static double stn[1] = {40};
    v.s.stations = stn;
    v.s.n_stations = 1;
    v.s.compare_rigid = 0;
    v.s.method = "rk4";
    v.s.ode.dt_initial = 1e-3;
    v.s.t_final = 8;
    v.s.output_interval = 0.05;
    v.s.initial_state = NULL;
    fa_error err;
    int rc = fa_flight_run(&v.s, NULL, out, &err);
    if (rc != FA_REACHED_END) fail_msg("rc %d %s %s", rc, err.path, err.message);
}

static double peak_abs(const double *x, size_t n)
{
    double p = 0;
    for (size_t k = 0; k < n; k++) p = fmax(p, fabs(x[k]));
    return p;
}

static void test_normalization_invariance(void **st)
{
    (void)st;
    double c1[2] = {1, 1}, c2[2] = {-2.5, 0.3};
    fa_result *a = NULL, *b = NULL;
    run_scaled(c1, &a);
    run_scaled(c2, &b);
    assert_int_equal(a->n_out, b->n_out);
    int ids[3] = {FA_H_THETA, FA_H_ALPHA, FA_H_DELTA};
    for (int i = 0; i < 3; i++) {
        double p = peak_abs(a->hist[ids[i]], a->n_out);
        for (size_t k = 0; k < a->n_out; k++)
            assert_close(b->hist[ids[i]][k], a->hist[ids[i]][k], 1e-10 * p);
    }
    double pu = 0, pm = peak_abs(a->bending, a->n_out);
    for (size_t k = 0; k < a->n_out; k++)
        pu = fmax(pu, fabs(a->mode_q[k] + a->mode_q[a->cap_out + k]));
    assert_true(pu > 1e-6 && pm > 1);
    for (size_t k = 0; k < a->n_out; k++) {
        double ua = c1[0] * a->mode_q[k] + c1[1] * a->mode_q[a->cap_out + k];
        double ub = c2[0] * b->mode_q[k] + c2[1] * b->mode_q[b->cap_out + k];
        assert_close(ub, ua, 1e-10 * pu);
        assert_close(b->bending[k], a->bending[k], 1e-10 * pm);
        /* and the scaled coordinates really are different */
        if (k > 10) assert_true(fabs(b->mode_q[k] - a->mode_q[k]) > 1e-3 * fabs(a->mode_q[k]));
    }
    fa_result_free(&a);
    fa_result_free(&b);
}

/* Quasi-static loads: rigid uniform beam, frozen, no gravity or thrust, a uniform normal-
 * force band over the forward half at alpha = 2 deg.  At t = 0 the bending moment and shear
 * at 20, 50 and 75 ft equal the closed form of the free-free beam balanced by its rigid-body
 * inertia (here integrated independently with composite Simpson on 2 x 10^4 panels, exact
 * for the piecewise-linear load).  The engine's sums are exact for this load: 1e-9. */
static void test_quasi_static_moment(void **st)
{
    (void)st;
    beam_vehicle v;
    uniform(&v, 40, 0);
    v.s.aero_on = 1;
    v.s.aero_pitch_damping = 0;
    v.cn_y[0] = 2.0;
    v.aero[0] = (fa_aero_component){.kind = FA_AERO_UNIFORM, .x0 = 50, .x1 = 100};
    tab(&v.aero[0].cn_alpha, 1, v.zero, v.cn_y);
    v.s.aero = v.aero;
    v.s.n_aero = 1;
    static double stn[3] = {20, 50, 75};
    v.s.stations = stn;
    v.s.n_stations = 3;
    v.s.t_final = 0.1;
    v.s.output_interval = 0.1;
    fa_layout l;
    double *y = initial(&v, 0, 0, &l);
    double V = 1000, a0 = 2 * FA_DEG;
    y[FA_Y_VX] = V * cos(a0);
    y[FA_Y_VY] = -V * sin(a0);
    y[FA_Y_THETA] = FA_PI / 2 + a0;
    fa_result *r = NULL;
    fa_error err;
    assert_int_equal(fa_flight_run(&v.s, NULL, &r, &err), FA_REACHED_END);
    fa_atmos at;
    fa_atmosphere(0, FA_UNITS_US, &at);
    double S = FA_PI * 25, w0 = 0.5 * at.density * V * V * S * a0 * 2.0 / 50;
    double M = M_LIN * L_BEAM, Ib = M * L_BEAM * L_BEAM / 12;
    double ny = w0 * 50 / M, thdd = w0 * 1250 / Ib;
    double peak = 0, mb[3], sh[3];
    for (int i = 0; i < 3; i++) {
        double xs = stn[i], sm = 0, ss = 0;
        /* Simpson on [xs, 50] and [50, 100] separately (the load jumps at 50) */
        double seg[3] = {xs, fmax(xs, 50), 100};
        for (int g = 0; g < 2; g++) {
            double a = seg[g], b = seg[g + 1];
            if (b <= a) continue;
            int N = 20000;
            double hh = (b - a) / N;
            for (int k = 0; k <= N; k++) {
                double x = a + k * hh, wgt = (k == 0 || k == N) ? 1 : (k % 2 ? 4 : 2);
                double p = (g == 1 ? w0 : 0) - M_LIN * (ny + (x - 50) * thdd);
                sm += wgt * hh / 3 * (x - xs) * p;
                ss += wgt * hh / 3 * p;
            }
        }
        mb[i] = sm;
        sh[i] = ss;
        peak = fmax(peak, fabs(sm));
    }
    for (int i = 0; i < 3; i++) {
        assert_close(r->bending[i * r->cap_out], mb[i], 1e-9 * peak);
        assert_close(r->shear[i * r->cap_out], sh[i], 1e-9 * peak / 10);
    }
    assert_true(fabs(r->closure_moment[0]) < 1e-9 * peak);
    fa_result_free(&r);
}

/* Closure of the flexible example with frozen tables: with every table constant, the load
 * sum and the equations of motion use identical coefficients, so the aft-end bending moment
 * and shear vanish to round-off (1e-9 of the peak; MODEL.md §13 test 11 asks 1e-6). */
static void test_closure_frozen_example(void **st)
{
    (void)st;
    api_job *job = example_job("paper");
    fa_spec s = *api_job_spec(job);
    s.frozen = 1;
    s.t_final = 40;
    s.compare_rigid = 0;
    fa_result *r = NULL;
    fa_error err;
    assert_int_equal(fa_flight_run(&s, NULL, &r, &err), FA_REACHED_END);
    double peak = 0, res = 0, resh = 0;
    for (size_t k = 0; k < r->n_out; k++) {
        for (size_t i = 0; i < r->n_stations; i++)
            peak = fmax(peak, fabs(r->bending[i * r->cap_out + k]));
        res = fmax(res, fabs(r->closure_moment[k]));
        resh = fmax(resh, fabs(r->closure_shear[k]));
    }
    assert_true(peak > 1e5);
    if (!(res < 1e-9 * peak && resh < 1e-10 * peak))
        fail_msg("closure %g ft lb, %g lb vs peak %g", res, resh, peak);
    fa_result_free(&r);
    api_job_free(&job);
}

/* Full equations (MODEL.md §6.2, §13 test 1): free flight with g = 0, no aero, thrust or
 * damping, frozen tables, random initial q, q', zeta, zeta', theta', Vx, Vy.  The energy
 * T + U, the inertial linear momentum (p_R, p_H) and the angular momentum about the launch
 * point are constant within 1e-9 relative over 30 s (rtol 1e-12; the baseline equations
 * drift at second order in the amplitudes: 7e-6 here). */
static void test_full_equations_conservation(void **st)
{
    (void)st;
    static beam_vehicle v;
    double c[2] = {1, 1};
    uniform(&v, 40, 0);
    given_modes(&v, 2, c, 0.25);
    double ms = 60, xs = 30, fs = 0.7;
    slosh_given(&v, ms, xs, fs, 0);
    v.s.equations = FA_EQ_FULL;
    v.s.ode.rtol = 1e-12;
    v.s.ode.atol = 1e-14;
    v.s.t_final = 30;
    v.s.output_interval = 0.5;
    fa_layout l;
    double *y = initial(&v, 2, 1, &l);
    y[FA_Y_VX] = 800;
    y[FA_Y_VY] = 15;
    y[FA_Y_THETA] = 1.1;
    y[FA_Y_THETADOT] = 0.02;
    y[l.q] = 0.05;
    y[l.q + 1] = -0.02;
    y[l.qdot] = 0.3;
    y[l.qdot + 1] = 0.1;
    y[l.zeta] = 0.4;
    y[l.zetadot] = -0.2;
    fa_result *r = NULL;
    fa_error err;
    assert_int_equal(fa_flight_run(&v.s, NULL, &r, &err), FA_REACHED_END);
    double Mb = M_LIN * L_BEAM, M = Mb + ms, xcg = (Mb * L_BEAM / 2 + ms * xs) / M;
    double Ip = Mb * L_BEAM * L_BEAM / 12 + Mb * pow(L_BEAM / 2 - xcg, 2) + ms * pow(xs - xcg, 2);
    double xi = xs - xcg, ks = ms * pow(2 * FA_PI * fs, 2);
    double ph[2], w[2], Mi = M_LIN * L_BEAM / 4;
    for (int k = 0; k < 2; k++) {
        ph[k] = analytic_phi(k, xs, NULL) / 2;
        w[k] = analytic_omega(k) * 0.25;
    }
    double ref[4] = {0}, dev[4] = {0}, scale[4] = {0};
    for (size_t k = 0; k < r->n_out; k++) {
        size_t C = r->cap_out;
        double vx = r->hist[FA_H_VX][k], vy = r->hist[FA_H_VY][k];
        double th = r->hist[FA_H_THETA][k] * FA_DEG, thd = r->hist[FA_H_THETADOT][k] * FA_DEG;
        double q1 = r->mode_q[k], q2 = r->mode_q[C + k];
        double q1d = r->mode_qdot[k], q2d = r->mode_qdot[C + k];
        double z = r->slosh[k], zd = r->slosh_dot[k];
        double yk = ph[0] * q1 + ph[1] * q2 + z, ykd = ph[0] * q1d + ph[1] * q2d + zd;
        double T = 0.5 * M * (vx * vx + vy * vy) + 0.5 * Ip * thd * thd +
                   0.5 * Mi * (q1d * q1d + q2d * q2d) + 0.5 * thd * thd * Mi * (q1 * q1 + q2 * q2) +
                   ms * (0.5 * ykd * ykd + vy * ykd + thd * xi * ykd - vx * thd * yk +
                         0.5 * thd * thd * yk * yk);
        double U = 0.5 * Mi * (w[0] * w[0] * q1 * q1 + w[1] * w[1] * q2 * q2) + 0.5 * ks * z * z;
        double Px = M * vx - thd * ms * yk, Py = M * vy + ms * ykd;
        double pR = Px * cos(th) - Py * sin(th), pH = Px * sin(th) + Py * cos(th);
        double ptheta = Ip * thd + thd * Mi * (q1 * q1 + q2 * q2) +
                        ms * (xi * ykd - vx * yk + thd * yk * yk);
        double R0 = r->hist[FA_H_RANGE][k], H0 = r->hist[FA_H_ALTITUDE][k];
        double LO = ptheta + R0 * pH - H0 * pR;
        double q4[4] = {T + U, pR, pH, LO};
        double sc[4] = {T + U, M * 800, M * 800, fabs(LO) + M * 800 * (fabs(R0) + fabs(H0))};
        for (int i = 0; i < 4; i++) {
            if (k == 0) ref[i] = q4[i];
            dev[i] = fmax(dev[i], fabs(q4[i] - ref[i]));
            scale[i] = fmax(scale[i], sc[i]);
        }
    }
    const char *names[4] = {"energy", "p_R", "p_H", "angular momentum"};
    for (int i = 0; i < 4; i++)
        if (!(dev[i] <= 1e-9 * scale[i]))
            fail_msg("%s drifts by %g relative", names[i], dev[i] / scale[i]);
    fa_result_free(&r);
}

/* The baseline mass matrix's structured factor (eng_mass_factor/eng_mass_solve: the slosh DOFs
 * eliminated first, the rest block diagonal) solves the matrix as MODEL.md §6.3 tabulates it
 * (eng_mass_matrix, assembled term by term): on the example vehicle at table times from lift-off
 * to burnout, for random right-hand sides, the residual |A x - b| is below 1e-13 of
 * |A| |x| + |b| (a backward-stable solve leaves a few units of round-off, 1.1e-16, times the
 * order 9; the stored structure's cancellation of the sum m_k phi phi terms is exact in the
 * matrix, so an error in any term of either shows at its own size, far above this), and the
 * solution equals LAPACK's dposv on the same matrix within 1e-9 of its largest component
 * (both backward stable: they differ by the condition number, up to 1e6 here, times
 * round-off).  A drained tank (m_k = 0: no coupling, and the floor on its diagonal) has its
 * acceleration 0, as the matrix gives for its zero force; a matrix that is not positive
 * definite is refused. */
static void test_mass_solve_structured(void **st)
{
    (void)st;
    api_job *job = example_job("paper");
    fa_spec s = *api_job_spec(job);
    eng_model m;
    fa_error err;
    assert_int_equal(eng_model_build(&m, &s, NULL, &err), FA_OK);
    const size_t na = 2 + m.n_modes + m.n_slosh;
    assert_true(m.n_modes >= 2 && m.n_slosh >= 2);
    static const double times[] = {0, 17.5, 50, 83.25, 120, 150};
    wind_rng rng; /* the project's generator (wind/wind.h), fixed seed */
    wind_rng_seed(&rng, 12345);
    size_t checked = 0;
    for (size_t it = 0; it < sizeof times / sizeof *times; it++) {
        for (int drained = 0; drained < 2; drained++) {
            double row[ENG_ROW_MAX], M, xcg, Iy;
            size_t hint = 0;
            eng_model_row(&m, times[it], &hint, row, NULL, NULL);
            if (drained) row[m.rl.sl_mass + 1] = 0; /* the second tank drained */
            eng_row_totals(&m, row, &M, &xcg, &Iy);
            double A[ENG_MAX_ACC * ENG_MAX_ACC], L[ENG_MAX_ACC * ENG_MAX_ACC];
            eng_mass_matrix(&m, row, M, xcg, Iy, A);
            eng_mass_factored f;
            assert_int_equal(eng_mass_factor(&m, row, M, xcg, Iy, &f), 0);
            for (int rep = 0; rep < 4; rep++) {
                double b[ENG_MAX_ACC], x[ENG_MAX_ACC], xl[ENG_MAX_ACC];
                for (size_t i = 0; i < na; i++) {
                    double u = wind_rng_uniform(&rng) - 0.5;
                    b[i] = u * (i < 2 ? M * 30 : 1e4); /* forces of the flight's orders */
                }
                if (drained) b[2 + m.n_modes + 1] = 0; /* a drained tank has no force */
                memcpy(x, b, sizeof b);
                eng_mass_solve(&m, row, &f, x);
                memcpy(xl, b, sizeof b);
                memcpy(L, A, sizeof A);
                assert_int_equal(LAPACKE_dposv(LAPACK_ROW_MAJOR, 'L', (lapack_int)na, 1, L,
                                               (lapack_int)na, xl, 1), 0);
                double an = 0, xn = 0, bn = 0, res = 0, dx = 0, xln = 0;
                for (size_t i = 0; i < na; i++) {
                    double r = -b[i], ar = 0;
                    for (size_t j = 0; j < na; j++) {
                        r += A[i * na + j] * x[j];
                        ar += fabs(A[i * na + j]);
                    }
                    an = fmax(an, ar);
                    xn = fmax(xn, fabs(x[i]));
                    bn = fmax(bn, fabs(b[i]));
                    res = fmax(res, fabs(r));
                    dx = fmax(dx, fabs(x[i] - xl[i]));
                    xln = fmax(xln, fabs(xl[i]));
                }
                if (!(res <= 1e-13 * (an * xn + bn)))
                    fail_msg("t %g: residual %g vs |A||x| + |b| %g", times[it], res, an * xn + bn);
                if (!(dx <= 1e-9 * xln))
                    fail_msg("t %g: differs from dposv by %g of %g", times[it], dx, xln);
                if (drained) assert_true(x[2 + m.n_modes + 1] == 0);
                checked++;
            }
        }
    }
    assert_int_equal(checked, 6 * 2 * 4);
    /* not positive definite: a generalized mass <= 0, or a rigid block without mass */
    double row[ENG_ROW_MAX], M, xcg, Iy;
    size_t hint = 0;
    eng_model_row(&m, 0, &hint, row, NULL, NULL);
    eng_row_totals(&m, row, &M, &xcg, &Iy);
    eng_mass_factored f;
    double gm = row[m.rl.gmass + 1];
    row[m.rl.gmass + 1] = 0;
    assert_int_equal(eng_mass_factor(&m, row, M, xcg, Iy, &f), -1);
    row[m.rl.gmass + 1] = gm;
    assert_int_equal(eng_mass_factor(&m, row, M, xcg, Iy, &f), 0);
    double msum = 0;
    for (size_t k = 0; k < m.n_slosh; k++) msum += row[m.rl.sl_mass + k];
    assert_int_equal(eng_mass_factor(&m, row, msum, xcg, Iy, &f), -1); /* M - sum m_k = 0 */
    eng_model_free(&m);
    api_job_free(&job);
}

/* Force summation and mode displacement agree when the modes respond statically and the
 * load is smooth (MODEL.md §13 test 11): a uniform free-free beam under an exponentially
 * decaying normal-force distribution from the nose (lambda = 40 ft, no discontinuity on the
 * body), slowly diverging in pitch at 0.5/s, far below its first bending frequency
 * (22 rad/s).  Damping 5 %: the quasi-static lag 2 zeta/w times the growth rate is 0.2 %,
 * and by 4 s the start-up transient has decayed to e^-4.4 of a load that has since grown
 * 7-fold.  With 8 modes the two methods agree within 1 % of the peak moment at 30 and 50 ft
 * over 4-6 s; with 2 modes the
 * difference is several times larger (MODEL.md §8.3: mode displacement truncates the
 * quasi-static response, force summation only the elastic inertia). */
static double fs_md_difference(size_t modes)
{
    static beam_vehicle v;
    uniform(&v, 80, modes);
    v.s.modal_damping = 0.05;
    v.s.aero_on = 1;
    v.s.aero_pitch_damping = 0;
    v.cn_y[0] = 2.0;
    v.aero[0] = (fa_aero_component){.kind = FA_AERO_EXP_DECAY, .x1 = 100, .decay_length = 40};
    tab(&v.aero[0].cn_alpha, 1, v.zero, v.cn_y);
    v.s.aero = v.aero;
    v.s.n_aero = 1;
    static double stn[2] = {30, 50};
    v.s.stations = stn;
    v.s.n_stations = 2;
    v.s.compare_rigid = 0;
    v.s.t_final = 6;
    v.s.output_interval = 0.02;
    v.s.ode.rtol = 1e-8;
    v.s.ode.atol = 1e-10;
    fa_layout l;
    double *y = initial(&v, modes, 0, &l);
    double V = 300, a0 = 0.1 * FA_DEG;
    y[FA_Y_VX] = V * cos(a0);
    y[FA_Y_VY] = -V * sin(a0);
    y[FA_Y_THETA] = FA_PI / 2 + a0;
    fa_result *r = NULL;
    fa_error err;
    int rc = fa_flight_run(&v.s, NULL, &r, &err);
    if (rc != FA_REACHED_END) fail_msg("rc %d %s", rc, err.message);
    double worst = 0;
    for (size_t i = 0; i < 2; i++) {
        double peak = 0, diff = 0;
        for (size_t k = 0; k < r->n_out; k++) {
            if (r->hist[FA_H_T][k] < 4) continue;
            double fs = r->bending[i * r->cap_out + k], md = r->bending_md[i * r->cap_out + k];
            peak = fmax(peak, fabs(fs));
            diff = fmax(diff, fabs(fs - md));
        }
        if (!(peak > 100)) fail_msg("peak bending moment %g too small for the test", peak);
        worst = fmax(worst, diff / peak);
    }
    fa_result_free(&r);
    return worst;
}

static void test_force_summation_vs_mode_displacement(void **st)
{
    (void)st;
    double d8 = fs_md_difference(8), d2 = fs_md_difference(2);
    printf("force summation vs mode displacement: 8 modes %.3g, 2 modes %.3g\n", d8, d2);
    assert_true(d8 < 0.01);
    assert_true(d2 > 2 * d8);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_beam_uniform),
        cmocka_unit_test(test_beam_uniform_fine),
        cmocka_unit_test(test_beam_convergence),
        cmocka_unit_test(test_free_vibration),
        cmocka_unit_test(test_slosh_table),
        cmocka_unit_test(test_slosh_constant_acceleration),
        cmocka_unit_test(test_normalization_invariance),
        cmocka_unit_test(test_quasi_static_moment),
        cmocka_unit_test(test_closure_frozen_example),
        cmocka_unit_test(test_full_equations_conservation),
        cmocka_unit_test(test_force_summation_vs_mode_displacement),
        cmocka_unit_test(test_mass_solve_structured),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
