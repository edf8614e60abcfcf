/* Two planes, axial and running loads, margins and the verdict (LOADS.md §1-5) on the
 * built-in example: the yaw plane mirrors the pitch plane (a crosswind gives the response a
 * headwind gives, with the pitch plane's gravity-turn terms removed), a wind at 45 deg puts
 * W/sqrt(2) in each plane and the resultant is the one-plane response to W, a zero crosswind
 * leaves the yaw plane exactly at rest and the pitch plane unchanged to the last bit, the
 * axial force closes at the gimbal and the aft end, the line loads match a hand computation,
 * margins at their edges (exactly 0 passes, one part in 2^40 less fails) and the assessment
 * window's closed ends, the angle peaks from lift-off, the pitch kick on time. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "api/api.h"
#include "engine/internal.h"
#include "tests/unit/testutil.h"

/* ---- set-ups ----------------------------------------------------------------------------- */

static api_job *g_job; /* the parsed example; its spec is copied and modified per test */

static fa_result *fly(const fa_spec *s)
{
    fa_result *r = NULL;
    fa_error err;
    int rc = fa_flight_run(s, NULL, &r, &err);
    if (rc != FA_REACHED_END)
        fail_msg("flight status %d (%s): %s %s %s", rc, fa_strerror(rc), err.path, err.message,
                 r ? r->reason : "");
    return r;
}

/* A wind profile of peak w (calm below 2,000 ft, w above 12,000 ft, smooth between), on
 * levels every 500 ft to 100,000 ft, scaled by f into y. */
enum { NWIND = 201 };
static double g_wx[NWIND];
static void wind_profile(double w, double f, double *y)
{
    for (int i = 0; i < NWIND; i++) {
        double h = 500.0 * i, s = (h - 2000.0) / 10000.0;
        s = s < 0 ? 0 : s > 1 ? 1 : s;
        g_wx[i] = h;
        y[i] = f * w * s * s * (3 - 2 * s);
    }
}

/* The symmetric set-up of LOADS.md §1: the example flying straight up, gravity off (no
 * gravity-turn terms: the pitch plane's only difference from the yaw plane is gone), attitude
 * commanded vertical.  head and cross (may be NULL) are the wind tables' values. */
static fa_spec vertical(const double *head, const double *cross, double t_final)
{
    fa_spec s = *api_job_spec(g_job);
    static const double px[1] = {0}, py[1] = {FA_PI / 2};
    s.pitch_kind = FA_PITCH_TABLE;
    s.pitch_table = (fa_table){1, px, py};
    s.gravity_on = 0;
    s.compare_rigid = 0;
    s.t_final = t_final;
    s.wind = head ? (fa_table){NWIND, g_wx, head} : (fa_table){0, NULL, NULL};
    s.crosswind = cross ? (fa_table){NWIND, g_wx, cross} : (fa_table){0, NULL, NULL};
    return s;
}

static int setup(void **state)
{
    (void)state;
    g_job = example_job("paper");
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    api_job_free(&g_job);
    return 0;
}

/* Largest |a - b| over a history, and the largest |b| (the reference). */
static void diff(const double *a, const double *b, size_t n, double *d, double *ref)
{
    *d = 0;
    *ref = 0;
    for (size_t k = 0; k < n; k++) {
        *d = fmax(*d, fabs(a[k] - b[k]));
        *ref = fmax(*ref, fabs(b[k]));
    }
}

/* The worst relative difference of the yaw plane of y from the pitch plane of p (attitude
 * from the vertical, angle, gimbal, first mode, first slosh mass, station moments). */
static double mirror_error(const fa_result *y, const fa_result *p, int verbose)
{
    size_t n = p->n_out, c = p->cap_out;
    assert_int_equal(y->n_out, n);
    double *th = malloc(n * sizeof *th);
    for (size_t k = 0; k < n; k++) th[k] = p->hist[FA_H_THETA][k] - 90.0;
    struct {
        const char *what;
        const double *a, *b;
    } pairs[] = {
        {"psi vs theta - 90", y->hist[FA_H_PSI], th},
        {"beta vs alpha", y->hist[FA_H_BETA], p->hist[FA_H_ALPHA]},
        {"delta_yaw vs delta", y->hist[FA_H_DELTA_YAW], p->hist[FA_H_DELTA]},
        {"mode_q_yaw[0] vs mode_q[0]", y->mode_q_yaw, p->mode_q},
        {"slosh_yaw[0] vs slosh[0]", y->slosh_yaw, p->slosh},
        {"bending_yaw[0] vs bending[0]", y->bending_yaw, p->bending},
        {"bending_yaw[1] vs bending[1]", y->bending_yaw + c, p->bending + c},
    };
    double worst = 0;
    for (size_t i = 0; i < sizeof pairs / sizeof pairs[0]; i++) {
        double d, ref;
        diff(pairs[i].a, pairs[i].b, n, &d, &ref);
        if (verbose)
            printf("  %-30s max diff %.3e of peak %.4g (%.2e)\n", pairs[i].what, d, ref, d / ref);
        assert_true(ref > 0);
        worst = fmax(worst, d / ref);
    }
    free(th);
    return worst;
}

/* LOADS.md §1: a pure crosswind gives a yaw-plane response equal to the pitch-plane response
 * to the same headwind, once the pitch plane's gravity-turn terms are removed.  What is left
 * differs at second order: the headwind also changes the airspeed (q, Mach) and the axial
 * velocity relative to the air, the crosswind does not (the trajectory is the pitch plane's).
 * So the relative difference must be small and halve when the wind halves. */
static void test_crosswind_mirrors_headwind(void **state)
{
    (void)state;
    double e[2];
    int verbose = getenv("FA_TEST_DUMP") != NULL;
    for (int i = 0; i < 2; i++) {
        double w = i ? 20.0 : 40.0, hw[NWIND];
        wind_profile(w, 1.0, hw);
        fa_spec a = vertical(hw, NULL, 60), b = vertical(NULL, hw, 60);
        fa_result *p = fly(&a), *y = fly(&b);
        assert_int_equal(p->n_planes, 1);
        assert_int_equal(y->n_planes, 2);
        /* the crosswind leaves the pitch plane at rest: theta stays vertical */
        for (size_t k = 0; k < y->n_out; k++)
            assert_true(y->hist[FA_H_THETA][k] == y->hist[FA_H_THETA][0] &&
                        y->hist[FA_H_ALPHA][k] == 0);
        if (verbose) printf("wind %g ft/s\n", w);
        e[i] = mirror_error(y, p, verbose);
        fa_result_free(&p);
        fa_result_free(&y);
    }
    /* 40 ft/s at several hundred ft/s of airspeed: angles of 1-2 deg; the neglected terms
       leave a few tenths of a per cent (measured 0.34 %) */
    if (!(e[0] < 0.01)) fail_msg("yaw plane differs from the pitch plane by %.3g", e[0]);
    /* and they are of higher order: the headwind's change of airspeed (of order W^2) times a
       response of order W makes the difference of order W^3, so relative to the response it
       falls as W^2: halving the wind quarters it (measured 4.0; 3 to 5 allows the profile's
       nonlinear part).  A first-order error (a wrong sign, a missing term) would give 1. */
    double ratio = e[0] / e[1];
    if (!(ratio > 3 && ratio < 5))
        fail_msg("difference ratio %.3g (40 vs 20 ft/s), %.3g / %.3g", ratio, e[0], e[1]);
}

/* LOADS.md §1: in the linear regime a wind at 45 deg to the plane puts W/sqrt(2) in each
 * plane and the resultant equals the one-plane response to W. */
static void test_wind_at_45_degrees(void **state)
{
    (void)state;
    double w = 30.0, hw[NWIND], hw45[NWIND];
    wind_profile(w, 1.0, hw);
    /* W/sqrt(2) in each plane: the components of a wind 45 deg off the azimuth, as the api
       computes them (W cos 45, W sin 45; equal to the last bit) */
    for (int i = 0; i < NWIND; i++) hw45[i] = hw[i] * cos(45 * FA_DEG);
    fa_spec one = vertical(hw, NULL, 60), both = vertical(hw45, hw45, 60);
    fa_result *r1 = fly(&one), *r2 = fly(&both);
    size_t n = r1->n_out, c = r1->cap_out;
    for (int st = 0; st < 2; st++) {
        double worst = 0, peak = 0;
        for (size_t k = 0; k < n; k++) {
            worst = fmax(worst, fabs(r2->bending_res[st * c + k] - fabs(r1->bending[st * c + k])));
            peak = fmax(peak, fabs(r1->bending[st * c + k]));
        }
        /* linear in W: each plane carries 1/sqrt(2) of the one-plane moment, the resultant
           sqrt(2) of that; what differs is of second order (airspeed change of the pitch
           plane's share, as in the mirror test): 2 % of the peak */
        if (!(worst < 0.02 * peak))
            fail_msg("station %d: resultant differs from the one-plane moment by %.3g of %.3g", st,
                     worst, peak);
        /* each plane carries the same share */
        double dp = 0;
        for (size_t k = 0; k < n; k++)
            dp = fmax(dp, fabs(r2->bending[st * c + k] - r2->bending_yaw[st * c + k]));
        if (!(dp < 0.02 * peak)) fail_msg("station %d: planes differ by %.3g", st, dp);
    }
    /* the total angle of attack: tan^2 = tan^2 alpha + tan^2 beta is the one-plane angle */
    double da = 0, pa = 0;
    for (size_t k = 0; k < n; k++) {
        da = fmax(da, fabs(r2->hist[FA_H_ALPHA_TOTAL][k] - fabs(r1->hist[FA_H_ALPHA][k])));
        pa = fmax(pa, fabs(r1->hist[FA_H_ALPHA][k]));
    }
    if (!(da < 0.02 * pa))
        fail_msg("alpha_total differs from the one-plane alpha by %.3g of %.3g", da, pa);
    fa_result_free(&r1);
    fa_result_free(&r2);
}

/* Bitwise equality of n doubles (0 and -0 alike, NaN with NaN). */
static int same_bits(const double *a, const double *b, size_t n)
{
    for (size_t k = 0; k < n; k++)
        if (memcmp(&a[k], &b[k], sizeof a[k]) != 0 && !(a[k] == 0 && b[k] == 0) &&
            !(isnan(a[k]) && isnan(b[k])))
            return 0;
    return 1;
}

/* LOADS.md §1: with no out-of-plane wind the yaw states stay exactly zero and every number of
 * the pitch plane is unchanged to the last bit, with either error norm (the max norm of the
 * paper's method, dopri5's RMS taken per plane). */
static void test_zero_crosswind_changes_nothing(void **state)
{
    (void)state;
    static const char *const methods[2] = {"rk4-richardson", "dopri5"};
    for (int mi = 0; mi < 2; mi++) {
        fa_spec on = *api_job_spec(g_job), off;
        on.method = methods[mi];
        on.t_final = 80;
        on.compare_rigid = 0;
        static double zero[2] = {0, 0}, zx[2] = {0, 1e6};
        on.crosswind = (fa_table){2, zx, zero};
        off = on;
        off.pitch_only = 1;
        fa_result *a = fly(&on), *b = fly(&off);
        assert_int_equal(a->n_planes, 2);
        assert_int_equal(b->n_planes, 1);
        assert_int_equal(a->n_out, b->n_out);
        assert_int_equal(a->stats.steps, b->stats.steps);
        assert_int_equal(a->stats.rhs_evaluations, b->stats.rhs_evaluations);
        size_t n = a->n_out, c = a->cap_out;
        for (int h = 0; h < FA_H_COUNT; h++)
            if (!same_bits(a->hist[h], b->hist[h], n))
                fail_msg("%s: history %s differs", methods[mi], fa_hist_name(h));
        assert_true(same_bits(a->mode_q, b->mode_q, a->n_modes * c));
        assert_true(same_bits(a->slosh, b->slosh, a->n_slosh * c));
        assert_true(same_bits(a->bending, b->bending, a->n_stations * c));
        assert_true(same_bits(a->axial, b->axial, a->n_stations * c));
        assert_true(same_bits(a->line_comp, b->line_comp, a->n_stations * c));
        assert_true(same_bits(a->env_max, b->env_max, a->n_env));
        for (size_t k = 0; k < n; k++) {
            assert_true(a->hist[FA_H_PSI][k] == 0 && a->hist[FA_H_BETA][k] == 0 &&
                        a->hist[FA_H_DELTA_YAW][k] == 0 && a->hist[FA_H_VZ][k] == 0);
            for (size_t i = 0; i < a->n_modes; i++) assert_true(a->mode_q_yaw[i * c + k] == 0);
            for (size_t i = 0; i < a->n_slosh; i++) assert_true(a->slosh_yaw[i * c + k] == 0);
            for (size_t i = 0; i < a->n_stations; i++) assert_true(a->bending_yaw[i * c + k] == 0);
        }
        /* and the documents, bit for bit, but for the spec, the wall time and the plane count */
        char *da = api_result_json(NULL, a), *db = api_result_json(NULL, b);
        char *pa = strstr(da, "\"planes\":2"), *pb = strstr(db, "\"planes\":1");
        assert_non_null(pa);
        assert_non_null(pb);
        pa[9] = '1';
        char *wa = strstr(da, "\"wall_seconds\":"), *wb = strstr(db, "\"wall_seconds\":");
        assert_non_null(wa);
        assert_non_null(wb);
        /* blank the wall-clock numbers (they differ run to run) */
        for (char *q = wa + 15; *q && *q != ','; q++) *q = '0';
        for (char *q = wb + 15; *q && *q != ','; q++) *q = '0';
        if (getenv("FA_TEST_DUMP")) {
            FILE *f = fopen("/tmp/za.json", "w");
            fputs(da, f);
            fclose(f);
            f = fopen("/tmp/zb.json", "w");
            fputs(db, f);
            fclose(f);
        }
        assert_int_equal(strlen(da), strlen(db));
        assert_string_equal(da, db);
        free(da);
        free(db);
        fa_result_free(&a);
        fa_result_free(&b);
    }
}

/* LOADS.md §2: the axial force at the gimbal, summed from the nose, equals the thrust's axial
 * component minus the inertial and aerodynamic forces of everything aft of it, summed from
 * the aft end -- to round-off (the two sums share no term); at the aft end it closes to zero.
 * Checked at a mid-flight state with every axial share of the drag. */
static void test_axial_closure(void **state)
{
    (void)state;
    for (int share = 0; share < 2; share++) {
        fa_spec s = *api_job_spec(g_job);
        s.t_final = 60;
        s.compare_rigid = 0;
        if (share) {
            s.axial_share[FA_AXIAL_NOSE] = 0.5;
            s.axial_share[FA_AXIAL_BODY] = 0.3;
            s.axial_share[FA_AXIAL_BASE] = 0.2;
        }
        if (s.ref_area <= 0) s.ref_area = FA_PI * s.diameter * s.diameter / 4;
        eng_model m;
        fa_error err;
        assert_int_equal(eng_model_build(&m, &s, NULL, &err), FA_OK);
        eng_eom w;
        memset(&w, 0, sizeof w);
        w.m = &m;
        double y[64] = {0}, dy[64];
        y[FA_Y_H] = 30000;
        y[FA_Y_VX] = 1400;
        y[FA_Y_VY] = -40;
        y[FA_Y_THETA] = 0.95;
        for (size_t i = 0; i < m.n_modes; i++) y[m.lay.q + i] = 0.05 / (double)(i + 1);
        eng_aux aux;
        assert_int_equal(eng_eom_eval(&w, 55.0, y, dy, &aux), 0);
        eng_loads_scratch ls;
        assert_int_equal(eng_loads_scratch_alloc(&m, &ls), FA_OK);
        eng_loads_prepare(&m, &aux, &ls);
        double *nx = calloc(m.nn, sizeof *nx);
        eng_loads_axial(&m, &aux, &ls, nx);
        /* the gimbal node */
        size_t g = 0;
        while (g + 1 < m.nn && m.x[g] < s.gimbal_station) g++;
        assert_true(m.x[g] == s.gimbal_station);
        /* everything aft of the gimbal, summed from the aft end */
        double maft = 0;
        for (size_t e = 0; e < g; e++) maft += ls.em[e] * (m.x[e + 1] - m.x[e]);
        for (size_t p = 0; p < m.np; p++)
            if (m.pts[p].x < s.gimbal_station) maft += m.pts[p].mass;
        for (size_t k = 0; k < m.n_slosh; k++)
            if (aux.row[m.rl.sl_x + k] < s.gimbal_station) maft += aux.row[m.rl.sl_mass + k];
        double xs = s.length - s.nose_length;
        double aaft = aux.axial * (s.axial_share[FA_AXIAL_BASE] +
                                   s.axial_share[FA_AXIAL_BODY] * s.gimbal_station / xs);
        double expect = aux.fx_thrust - maft * aux.ax - aaft;
        /* round-off of sums of ~100 terms of size T: 1e-12 of the thrust */
        assert_close(nx[g], expect, 1e-12 * aux.thrust);
        assert_close(nx[0], 0.0, 1e-12 * aux.thrust);
        /* and the LOADS.md §2 form at the gimbal: m_fwd n_x + A_fwd */
        double mfwd = aux.mass - maft;
        assert_close(nx[g], mfwd * aux.ax + aux.axial - aaft, 1e-12 * aux.thrust);
        free(nx);
        eng_loads_scratch_free(&m, &ls);
        eng_model_free(&m);
    }
}

/* LOADS.md §3 by hand: N = 1e6, M = -2e6, p = 20, r = 10 (any consistent units).
 * N/(2 pi r) = 15915.494309189534, |M|/(pi r^2) = 6366.1977236758134, p r/2 = 100. */
static void test_line_loads_by_hand(void **state)
{
    (void)state;
    double nc, nt;
    fa_line_loads(1e6, -2e6, 20, 10, &nc, &nt);
    assert_close(nc, 15915.494309189534 + 6366.1977236758134 - 100, 1e-9);
    assert_close(nt, 6366.1977236758134 - 15915.494309189534 + 100, 1e-9);
    fa_line_loads(-3e5, 0, 0, 2, &nc, &nt); /* tension: the compression side is negative */
    assert_close(nc, -23873.241463784300, 1e-9);
    assert_close(nt, 23873.241463784300, 1e-9);
    /* margins: exactly 0 at allowable = FS applied; unloaded: infinite */
    assert_true(fa_margin_of_safety(10000, 1.25, 8000) == 0.0);
    assert_close(fa_margin_of_safety(10000, 1.4, 5000), 10000 / 7000.0 - 1, 1e-15);
    assert_true(fa_margin_of_safety(10000, 1.4, 0) == INFINITY);
    assert_true(fa_margin_of_safety(10000, 1.4, -5) == INFINITY);
}

/* The largest compression line load of a flight over the nodes and samples, where and when. */
static void peak_line(const fa_spec *s, double *value, double *station, double *time)
{
    fa_spec a = *s;
    a.allowables.given = 0;
    fa_result *r = fly(&a);
    *value = -INFINITY;
    for (size_t j = 0; j < r->n_env; j++)
        if (r->env_line_comp[j] > *value) {
            *value = r->env_line_comp[j];
            *station = r->env_station[j];
        }
    fa_result_free(&r);
    /* its time: fly again with it as the allowable (FS 1): the least margin is exactly 0 */
    a.allowables.given = 1;
    a.allowables.factor_of_safety = 1;
    fa_line_allowable l = {0, s->length, *value, 0};
    a.allowables.line = &l;
    a.allowables.n_line = 1;
    r = fly(&a);
    assert_true(r->verdict.controlling.margin == 0.0);
    assert_true(r->verdict.controlling.station == *station);
    *time = r->verdict.controlling.time;
    fa_result_free(&r);
}

/* Margins at their edges: an allowable equal to FS times the flight's largest line load
 * (FS = 2: exact) gives a least margin of exactly 0, which is a GO; one part in 2^40 less is a
 * NO-GO with one violation at that station.  The window's ends are closed: a window ending
 * exactly at that sample holds it, one ending a sample before does not. */
static void test_margin_and_window_edges(void **state)
{
    (void)state;
    fa_spec s = *api_job_spec(g_job);
    s.t_final = 90;
    s.compare_rigid = 0;
    double L = NAN, xL = NAN, tL = NAN;
    peak_line(&s, &L, &xL, &tL);
    fa_line_allowable l = {0, s.length, 2 * L, 0};
    s.allowables = (fa_allowables){.given = 1, .factor_of_safety = 2, .n_line = 1, .line = &l};
    fa_result *r = fly(&s);
    assert_true(r->verdict.assessed);
    assert_true(r->verdict.controlling.margin == 0.0);
    assert_true(r->verdict.go);
    assert_int_equal((int)r->verdict.n_violations, 0);
    fa_result_free(&r);

    l.compression = 2 * L * (1 - ldexp(1.0, -40));
    r = fly(&s);
    assert_false(r->verdict.go);
    assert_int_equal((int)r->verdict.n_violations, 1);
    const fa_violation *v = &r->verdict.violations[0];
    assert_int_equal(v->criterion, FA_CRIT_LINE_COMPRESSION);
    assert_true(v->station == xL && v->time == tL);
    assert_true(v->margin < 0 && v->margin > -1e-11);
    assert_true(v->applied == L);
    fa_result_free(&r);

    /* the window [0, tL] holds the sample at tL; [0, tL - dt] and [tL + dt, t_final] do not */
    double dt = s.output_interval;
    const double win[3][2] = {{0, tL}, {0, tL - dt}, {tL + dt, s.t_final}};
    const int go[3] = {0, 1, 1};
    for (int i = 0; i < 3; i++) {
        s.allowables.window = FA_WINDOW_TIME;
        s.allowables.window_lo = win[i][0];
        s.allowables.window_hi = win[i][1];
        r = fly(&s);
        if (r->verdict.go != go[i])
            fail_msg("window [%g, %g]: go %d, expected %d (peak at %g s)", win[i][0], win[i][1],
                     r->verdict.go, go[i], tL);
        assert_true(r->verdict.window_t0 >= win[i][0] && r->verdict.window_t1 <= win[i][1]);
        fa_result_free(&r);
    }
    /* a Mach window around the peak's Mach holds it; one below it does not */
    s.allowables.window = FA_WINDOW_MACH;
    s.allowables.window_lo = 0;
    s.allowables.window_hi = 0.5;
    r = fly(&s);
    double mach_end = 0;
    for (size_t k = 0; k < r->n_out; k++)
        if (r->hist[FA_H_T][k] == tL) mach_end = r->hist[FA_H_MACH][k];
    assert_true(r->verdict.go);
    fa_result_free(&r);
    s.allowables.window_hi = mach_end;
    r = fly(&s);
    assert_false(r->verdict.go);
    fa_result_free(&r);
}

/* The verdict's other criteria on the example: generous allowables GO; a gimbal limit below
 * the flight's deflection, a q alpha limit below its peak and a flight above the wind table's
 * top inside the window each violate, with their applied value and limit. */
static void test_criteria(void **state)
{
    (void)state;
    fa_spec s = *api_job_spec(g_job);
    s.t_final = 100;
    s.compare_rigid = 0;
    fa_line_allowable l = {0, s.length, 1e6, 1e6};
    fa_moment_allowable b = {20, 100, 1e9};
    s.allowables = (fa_allowables){.given = 1, .factor_of_safety = 1.4, .n_line = 1, .line = &l,
                                   .n_moment = 1, .moment = &b};
    fa_result *r = fly(&s);
    assert_true(r->verdict.go);
    double gmax = r->verdict.max_gimbal.value, qamax = r->verdict.max_q_alpha.value;
    /* the resultant of both planes is the pitch plane's |delta| without a crosswind */
    assert_close(gmax, fabs(r->max_gimbal.value), 1e-12);
    assert_close(qamax, r->max_q_alpha.value, 1e-9);
    assert_close(r->verdict.gimbal_allowable, 8.0, 1e-12); /* delta_max, in deg */
    fa_result_free(&r);

    s.allowables.gimbal = 0.9 * gmax * FA_DEG;
    s.allowables.q_alpha = 0.5 * qamax;
    /* the wind table stops at 50,000 ft: the flight leaves it about 82 s */
    fa_spec w = s;
    const fa_table *wt = &api_job_spec(g_job)->wind;
    size_t nw = 0;
    while (nw < wt->n && wt->x[nw] <= 50000) nw++;
    w.wind.n = nw;
    r = fly(&w);
    assert_false(r->verdict.go);
    int seen = 0;
    for (size_t i = 0; i < r->verdict.n_violations; i++) {
        const fa_violation *v = &r->verdict.violations[i];
        if (v->criterion == FA_CRIT_GIMBAL) {
            seen |= 1;
            assert_close(v->applied, gmax, 1e-12);
            assert_close(v->margin, 0.9 - 1, 1e-12);
        } else if (v->criterion == FA_CRIT_Q_ALPHA) {
            seen |= 2;
            assert_close(v->margin, -0.5, 1e-12);
        } else if (v->criterion == FA_CRIT_WIND_TABLE) {
            seen |= 4;
            assert_true(v->applied > 50000 && v->allowable <= 50000);
        }
    }
    assert_int_equal(seen, 7);
    fa_result_free(&r);
    /* a window that ends below the table's top: the wind table is no violation there */
    w.allowables.gimbal = w.allowables.q_alpha = 0;
    w.allowables.window = FA_WINDOW_TIME;
    w.allowables.window_lo = 0;
    w.allowables.window_hi = 60;
    r = fly(&w);
    assert_true(r->verdict.go);
    fa_result_free(&r);
}

/* summary.max_alpha counts from lift-off where q >= 1 % of max q: a wind at the pad makes
 * alpha 90 deg on the pad (the vehicle at rest), which is no angle of attack of the flight. */
static void test_alpha_peak_skips_the_pad(void **state)
{
    (void)state;
    double hw[NWIND];
    fa_spec s = *api_job_spec(g_job);
    wind_profile(30, 1.0, hw);
    for (int i = 0; i < NWIND; i++) hw[i] += 15.0; /* 15 ft/s at the pad */
    s.wind = (fa_table){NWIND, g_wx, hw};
    s.t_final = 40;
    s.compare_rigid = 0;
    fa_result *r = fly(&s);
    assert_true(fabs(r->hist[FA_H_ALPHA][0]) > 80); /* on the pad: the wind from the side */
    assert_true(r->max_alpha.time > 0);
    assert_true(fabs(r->max_alpha.value) < 30);
    size_t k = 0;
    while (r->hist[FA_H_T][k] != r->max_alpha.time) k++;
    assert_true(r->hist[FA_H_Q][k] >= FA_ALPHA_PEAK_Q_FRACTION * r->max_q.value);
    fa_result_free(&r);
}

/* The zero-lift program kicks exactly at the end of the vertical rise: theta_c falls at
 * kick_angle / kick_duration from there (RK4 integrates a constant rate exactly; the table is
 * interpolated linearly between exact grid points), to 1e-9 deg. */
static void test_pitch_kick_on_time(void **state)
{
    (void)state;
    fa_spec s = *api_job_spec(g_job);
    s.t_final = 30;
    s.compare_rigid = 0;
    fa_result *r = fly(&s);
    double tv = s.vertical_rise_time, rate = s.kick_angle / s.kick_duration / FA_DEG;
    int n = 0;
    for (size_t k = 0; k < r->n_out; k++) {
        double t = r->hist[FA_H_T][k], want;
        if (t <= tv) want = 90.0;
        else if (t <= tv + s.kick_duration) want = 90.0 - rate * (t - tv);
        else continue;
        assert_close(r->hist[FA_H_THETA_CMD][k], want, 1e-9);
        n++;
    }
    assert_true(n > 200);
    fa_result_free(&r);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_crosswind_mirrors_headwind),
        cmocka_unit_test(test_wind_at_45_degrees),
        cmocka_unit_test(test_zero_crosswind_changes_nothing),
        cmocka_unit_test(test_axial_closure),
        cmocka_unit_test(test_line_loads_by_hand),
        cmocka_unit_test(test_margin_and_window_edges),
        cmocka_unit_test(test_criteria),
        cmocka_unit_test(test_alpha_peak_skips_the_pad),
        cmocka_unit_test(test_pitch_kick_on_time),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
