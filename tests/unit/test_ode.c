/* Unit tests of the ODE integrators (engine/ode*.c): a problem bank of ODEs with known
 * solutions, every stepper over every problem (GSL's odeiv2 test style), plus every failure
 * path.  Each tolerance is justified where it is used. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "engine/flexascent.h"

/* Double comparisons that print both sides on failure. */
#define ASSERT_LE(a, b)                                                                        \
    do {                                                                                       \
        const double a_ = (a), b_ = (b);                                                       \
        if (!(a_ <= b_)) {                                                                     \
            print_message("%s:%d: %s = %.9g > %s = %.9g\n", __FILE__, __LINE__, #a, a_, #b, \
                          b_);                                                                 \
            fail();                                                                            \
        }                                                                                      \
    } while (0)
#define ASSERT_IN(x, lo, hi)                                                                   \
    do {                                                                                       \
        const double x_ = (x), lo_ = (lo), hi_ = (hi);                                         \
        if (!(x_ >= lo_ && x_ <= hi_)) {                                                       \
            print_message("%s:%d: %s = %.9g not in [%.9g, %.9g]\n", __FILE__, __LINE__, #x, \
                          x_, lo_, hi_);                                                       \
            fail();                                                                            \
        }                                                                                      \
    } while (0)

/* ---------------------------------------------------------------------------------------- */
/* Problem bank                                                                              */
/* ---------------------------------------------------------------------------------------- */

typedef struct {
    const char *name;
    size_t dim;
    fa_rhs_fn rhs;
    void (*exact)(double t, double *y);
    double t0, t1;
} problem;

/* x'' = -x: (x, v) = (cos t, -sin t). */
static int harm_rhs(double t, const double *y, double *f, void *p)
{
    (void)t, (void)p;
    f[0] = y[1];
    f[1] = -y[0];
    return 0;
}
static void harm_exact(double t, double *y)
{
    y[0] = cos(t);
    y[1] = -sin(t);
}

/* y_j' = -lambda_j y_j: exponential decay at three rates. */
static const double decay_rate[3] = {1.0, 2.5, 0.4};
static int decay_rhs(double t, const double *y, double *f, void *p)
{
    (void)t, (void)p;
    for (int j = 0; j < 3; j++) f[j] = -decay_rate[j] * y[j];
    return 0;
}
static void decay_exact(double t, double *y)
{
    for (int j = 0; j < 3; j++) y[j] = exp(-decay_rate[j] * t);
}

/* y' = cos(t) y: y = exp(sin t) (time-varying linear). */
static int cos_rhs(double t, const double *y, double *f, void *p)
{
    (void)p;
    f[0] = cos(t) * y[0];
    return 0;
}
static void cos_exact(double t, double *y) { y[0] = exp(sin(t)); }

/* y' = t y: y = exp(t^2 / 2) (time-varying linear, growing). */
static int ty_rhs(double t, const double *y, double *f, void *p)
{
    (void)p;
    f[0] = t * y[0];
    return 0;
}
static void ty_exact(double t, double *y) { y[0] = exp(0.5 * t * t); }

/* Logistic y' = y (1 - y), y(0) = 0.1: y = 1 / (1 + 9 exp(-t)) (nonlinear).  (The Riccati
 * y' = -2 t y^2 was tried first: its high derivatives are so large that 5th-order methods
 * are still pre-asymptotic at h = 0.02, observed order 5.4.) */
static int logi_rhs(double t, const double *y, double *f, void *p)
{
    (void)t, (void)p;
    f[0] = y[0] * (1.0 - y[0]);
    return 0;
}
static void logi_exact(double t, double *y) { y[0] = 1.0 / (1.0 + 9.0 * exp(-t)); }

static const problem bank[] = {
    {"harmonic", 2, harm_rhs, harm_exact, 0.0, 5.0},
    {"decay", 3, decay_rhs, decay_exact, 0.0, 2.0},
    {"cos", 1, cos_rhs, cos_exact, 0.0, 6.0},
    {"t*y", 1, ty_rhs, ty_exact, 0.0, 2.0},
    {"logistic", 1, logi_rhs, logi_exact, 0.0, 8.0},
};
#define N_BANK (sizeof bank / sizeof bank[0])
#define MAX_DIM 3

static const fa_stepper_type *const *types(void)
{
    static const fa_stepper_type *t[3];
    t[0] = fa_stepper_rk4;
    t[1] = fa_stepper_rk4_richardson;
    t[2] = fa_stepper_dopri5;
    return t;
}
#define N_TYPES 3

/* Max over components of |y - exact| / max(1, |exact|): absolute for O(1) solutions,
 * relative for the growing one. */
static double sol_error(const problem *p, double t, const double *y)
{
    double ex[MAX_DIM], m = 0.0;
    p->exact(t, ex);
    for (size_t j = 0; j < p->dim; j++) {
        const double d = fabs(y[j] - ex[j]) / fmax(1.0, fabs(ex[j]));
        if (d > m) m = d;
    }
    return m;
}

static fa_ode_system sys_of(const problem *p, void *params)
{
    return (fa_ode_system){.rhs = p->rhs, .dim = p->dim, .params = params};
}

static fa_ode_opts adaptive_opts(double rtol, double atol)
{
    fa_ode_opts o;
    fa_ode_opts_init(&o);
    o.rtol = rtol;
    o.atol = atol;
    o.dt_initial = 1e-3;
    o.dt_min = 1e-12;
    o.dt_max = 1.0;
    return o;
}

static fa_ode_opts fixed_opts(double h)
{
    fa_ode_opts o;
    fa_ode_opts_init(&o);
    o.fixed_step = 1;
    o.dt_initial = h;
    o.dt_min = fmin(1e-12, h);
    return o;
}

static fa_evolve *make(const fa_stepper_type *type, size_t dim, const fa_ode_opts *o)
{
    fa_evolve *e = NULL;
    assert_int_equal(fa_evolve_create(NULL, type, dim, o, &e), FA_OK);
    assert_non_null(e);
    return e;
}

/* Least-squares slope of log(y) against log(x). */
static double loglog_slope(const double *x, const double *y, int n)
{
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (int i = 0; i < n; i++) {
        const double lx = log(x[i]), ly = log(y[i]);
        sx += lx;
        sy += ly;
        sxx += lx * lx;
        sxy += lx * ly;
    }
    return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

/* ---------------------------------------------------------------------------------------- */
/* Lookup and options                                                                        */
/* ---------------------------------------------------------------------------------------- */

static void test_lookup(void **state)
{
    (void)state;
    assert_ptr_equal(fa_stepper_lookup("rk4-richardson"), fa_stepper_rk4_richardson);
    assert_ptr_equal(fa_stepper_lookup("dopri5"), fa_stepper_dopri5);
    assert_ptr_equal(fa_stepper_lookup("rk4"), fa_stepper_rk4);
    assert_null(fa_stepper_lookup("rk45"));
    assert_null(fa_stepper_lookup(""));
    assert_null(fa_stepper_lookup(NULL));
    assert_string_equal(fa_stepper_name(fa_stepper_rk4_richardson), "rk4-richardson");
    assert_string_equal(fa_stepper_name(fa_stepper_dopri5), "dopri5");
    assert_string_equal(fa_stepper_name(fa_stepper_rk4), "rk4");
    assert_int_equal(fa_stepper_order(fa_stepper_rk4), 4);
    assert_int_equal(fa_stepper_order(fa_stepper_rk4_richardson), 5);
    assert_int_equal(fa_stepper_order(fa_stepper_dopri5), 5);
}

static void test_opts_defaults(void **state)
{
    (void)state;
    fa_ode_opts o;
    memset(&o, 0xff, sizeof o);
    fa_ode_opts_init(&o);
    assert_true(o.rtol == 1e-6 && o.atol == 1e-8 && o.dt_initial == 1e-3);
    assert_true(o.dt_min == 1e-9 && o.dt_max == 1.0);
    assert_true(o.max_steps == 0 && o.fixed_step == 0 && o.atol_scale == NULL);
    fa_error err = {0};
    assert_int_equal(fa_ode_opts_validate(&o, &err), FA_OK);
    o.rtol = 0.1; /* upper bound is inclusive */
    assert_int_equal(fa_ode_opts_validate(&o, &err), FA_OK);
    o.rtol = 1e-6;
    o.dt_min = o.dt_initial = o.dt_max = 0.01; /* equalities allowed */
    assert_int_equal(fa_ode_opts_validate(&o, &err), FA_OK);
}

/* Each bad option is reported with its spec path.  A case table: which field to break, the
 * bad value, and the path fa_ode_opts_validate must name. */
enum { F_RTOL, F_ATOL, F_DT0, F_DTMIN, F_DTMAX };
static void test_opts_validate_names_field(void **state)
{
    (void)state;
    static const struct {
        int field;
        double value;
        const char *path;
    } cases[] = {
        {F_RTOL, 0.0, "integration.rtol"},
        {F_RTOL, -1e-6, "integration.rtol"},
        {F_RTOL, 0.2, "integration.rtol"},
        {F_RTOL, NAN, "integration.rtol"},
        {F_RTOL, INFINITY, "integration.rtol"},
        {F_ATOL, 0.0, "integration.atol"},
        {F_ATOL, -1.0, "integration.atol"},
        {F_ATOL, INFINITY, "integration.atol"},
        {F_ATOL, NAN, "integration.atol"},
        {F_DT0, 0.0, "integration.dt_initial"},
        {F_DT0, -1e-3, "integration.dt_initial"},
        {F_DT0, NAN, "integration.dt_initial"},
        {F_DT0, INFINITY, "integration.dt_initial"},
        {F_DTMIN, 0.0, "integration.dt_min"},
        {F_DTMIN, NAN, "integration.dt_min"},
        {F_DTMIN, -1.0, "integration.dt_min"},
        {F_DTMAX, 0.0, "integration.dt_max"},
        {F_DTMAX, INFINITY, "integration.dt_max"},
        {F_DTMAX, NAN, "integration.dt_max"},
        /* cross-field rules (defaults: dt_initial 1e-3, dt_min 1e-9, dt_max 1) */
        {F_DTMIN, 2.0, "integration.dt_min"},   /* dt_min > dt_max (and > dt_initial) */
        {F_DTMIN, 2e-3, "integration.dt_min"},  /* dt_min > dt_initial only */
        {F_DTMAX, 1e-10, "integration.dt_min"}, /* dt_max < dt_min */
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        fa_ode_opts o;
        fa_ode_opts_init(&o);
        double *f[] = {&o.rtol, &o.atol, &o.dt_initial, &o.dt_min, &o.dt_max};
        *f[cases[i].field] = cases[i].value;
        fa_error err;
        memset(&err, 0, sizeof err);
        const int rc = fa_ode_opts_validate(&o, &err);
        if (rc != FA_ESPEC || strcmp(err.path, cases[i].path) != 0)
            print_message("case %zu: rc %d path '%s' (want '%s'): %s\n", i, rc, err.path,
                          cases[i].path, err.message);
        assert_int_equal(rc, FA_ESPEC);
        assert_int_equal(err.status, FA_ESPEC);
        assert_string_equal(err.path, cases[i].path);
        assert_true(err.message[0] != '\0');
        /* fa_evolve_create refuses the same options and leaves *out NULL */
        fa_evolve *e = (fa_evolve *)&err;
        assert_int_equal(fa_evolve_create(NULL, fa_stepper_dopri5, 2, &o, &e), FA_EINVAL);
        assert_null(e);
    }
    assert_int_equal(fa_ode_opts_validate(NULL, NULL), FA_EINVAL);
}

static void test_create_args(void **state)
{
    (void)state;
    fa_ode_opts o;
    fa_ode_opts_init(&o);
    fa_evolve *e = NULL;
    assert_int_equal(fa_evolve_create(NULL, NULL, 2, &o, &e), FA_EINVAL);
    assert_int_equal(fa_evolve_create(NULL, fa_stepper_rk4, 0, &o, &e), FA_EINVAL);
    assert_int_equal(fa_evolve_create(NULL, fa_stepper_rk4, 2, NULL, &e), FA_EINVAL);
    assert_int_equal(fa_evolve_create(NULL, fa_stepper_rk4, 2, &o, NULL), FA_EINVAL);
    assert_null(e);
    const double bad_scale[2] = {1.0, 0.0}; /* a zero multiplier could divide by zero */
    o.atol_scale = bad_scale;
    assert_int_equal(fa_evolve_create(NULL, fa_stepper_dopri5, 2, &o, &e), FA_EINVAL);
    assert_null(e);
    fa_evolve_free(NULL);
    fa_evolve_free(&e); /* NULL object */
    assert_null(fa_evolve_stats(NULL));

    /* step/apply argument checks: dimension mismatch, t1 < t, non-finite times */
    o.atol_scale = NULL;
    e = make(fa_stepper_dopri5, 2, &o);
    fa_ode_system sys = sys_of(&bank[0], NULL);
    double t = 0.0, y[2] = {1.0, 0.0};
    sys.dim = 3;
    assert_int_equal(fa_evolve_step(e, &sys, &t, 1.0, y), FA_EINVAL);
    sys.dim = 2;
    assert_int_equal(fa_evolve_step(e, &sys, &t, -1.0, y), FA_EINVAL);
    assert_int_equal(fa_evolve_apply(e, &sys, &t, -1.0, y, NULL), FA_EINVAL);
    assert_int_equal(fa_evolve_apply(e, &sys, &t, NAN, y, NULL), FA_EINVAL);
    assert_int_equal(fa_evolve_apply(e, &sys, &t, INFINITY, y, NULL), FA_EINVAL);
    assert_true(t == 0.0 && y[0] == 1.0 && y[1] == 0.0);
    assert_int_equal(fa_evolve_stats(e)->rhs_evaluations, 0);
    /* t1 == t: nothing to do */
    assert_int_equal(fa_evolve_step(e, &sys, &t, 0.0, y), FA_OK);
    assert_int_equal(fa_evolve_apply(e, &sys, &t, 0.0, y, NULL), FA_OK);
    assert_int_equal(fa_evolve_stats(e)->steps, 0);
    /* a non-finite initial state is refused before any evaluation */
    y[1] = NAN;
    assert_int_equal(fa_evolve_step(e, &sys, &t, 1.0, y), FA_ENONFINITE);
    assert_int_equal(fa_evolve_stats(e)->rhs_evaluations, 0);
    fa_evolve_free(&e);
    assert_null(e);
}

/* ---------------------------------------------------------------------------------------- */
/* Observed order of convergence with fixed steps                                            */
/* ---------------------------------------------------------------------------------------- */

/* Fixed-step run of N steps over the problem's interval; checks the step count, the exact
 * landing and the honest RHS count. Returns the final error. */
static double run_fixed(const fa_stepper_type *type, const problem *p, int N)
{
    const double h = (p->t1 - p->t0) / N;
    fa_ode_opts o = fixed_opts(h);
    fa_evolve *e = make(type, p->dim, &o);
    fa_ode_system sys = sys_of(p, NULL);
    double t = p->t0, y[MAX_DIM], err = 0.0;
    p->exact(t, y);
    /* The error is the maximum over the trajectory: at a single end time the leading error
     * term can nearly vanish (an accidental zero crossing), which distorts the slope. */
    while (t < p->t1) {
        assert_int_equal(fa_evolve_step(e, &sys, &t, p->t1, y), FA_OK);
        err = fmax(err, sol_error(p, t, y));
    }
    assert_true(t == p->t1);
    const fa_ode_stats *st = fa_evolve_stats(e);
    /* exactly N steps: the last one lands on t1 without a sliver step */
    assert_int_equal(st->steps, (unsigned long)N);
    assert_int_equal(st->rejected_steps, 0);
    /* 1 evaluation at the start, then per step: rk4 4, rk4-richardson 11 (3 + 3 + 4 and
     * f at the new point; the first stage is shared), dopri5 6 (FSAL) */
    const unsigned long per = type == fa_stepper_rk4 ? 4 : type == fa_stepper_dopri5 ? 6 : 11;
    assert_int_equal(st->rhs_evaluations, 1 + per * (unsigned long)N);
    fa_evolve_free(&e);
    return err;
}

/* Observed order = least-squares slope of log(error) vs log(h) over npts step sizes
 * N = n0, 2 n0, ...  The ranges are chosen so the errors stay between ~1e-5 and ~1e-12: above
 * round-off (N eps < 1e-13) and past the pre-asymptotic range (with N = 10 instead of 20 the
 * 5th-order methods still show 5.56 on the Riccati problem: h = 0.3 is too coarse there).  +-0.3 then separates order 4
 * from order 5 with margin on both sides, while any wrong tableau coefficient or a missing
 * Richardson correction drops the order by at least 1. */
static void check_order(const fa_stepper_type *type, int expected, int n0, int npts)
{
    for (size_t i = 0; i < N_BANK; i++) {
        const problem *p = &bank[i];
        double hs[8], errs[8];
        for (int k = 0; k < npts; k++) {
            const int N = n0 << k;
            hs[k] = (p->t1 - p->t0) / N;
            errs[k] = run_fixed(type, p, N);
            assert_true(errs[k] > 0.0);
        }
        const double slope = loglog_slope(hs, errs, npts);
        print_message("  %-15s %-9s order %.3f (N %d..%d, errors %.2e .. %.2e)\n",
                      fa_stepper_name(type), p->name, slope, n0, n0 << (npts - 1), errs[0],
                      errs[npts - 1]);
        ASSERT_IN(slope, expected - 0.3, expected + 0.3);
        ASSERT_LE(errs[npts - 1], 1e-9);  /* the finest run is accurate */
        ASSERT_LE(1e-13, errs[npts - 1]); /* and above round-off, so the slope is meaningful */
    }
}

static void test_order_rk4(void **state)
{
    (void)state;
    check_order(fa_stepper_rk4, 4, 40, 5);
}

static void test_order_rk4_richardson(void **state)
{
    (void)state;
    check_order(fa_stepper_rk4_richardson, 5, 20, 4);
}

static void test_order_dopri5(void **state)
{
    (void)state;
    check_order(fa_stepper_dopri5, 5, 20, 4);
}

/* MODEL §13.12: on x'' = -x, halving h reduces the rk4-richardson global error by about 32. */
static void test_richardson_ratio_32(void **state)
{
    (void)state;
    const double e1 = run_fixed(fa_stepper_rk4_richardson, &bank[0], 40);
    const double e2 = run_fixed(fa_stepper_rk4_richardson, &bank[0], 80);
    print_message("  rk4-richardson harmonic error ratio on halving h: %.2f\n", e1 / e2);
    /* 2^5 = 32; the +-0.3 band on the order: 2^4.7 = 26.0, 2^5.3 = 39.4 */
    ASSERT_IN(e1 / e2, 26.0, 39.4);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_lookup),
        cmocka_unit_test(test_opts_defaults),
        cmocka_unit_test(test_opts_validate_names_field),
        cmocka_unit_test(test_create_args),
        cmocka_unit_test(test_order_rk4),
        cmocka_unit_test(test_order_rk4_richardson),
        cmocka_unit_test(test_order_dopri5),
        cmocka_unit_test(test_richardson_ratio_32),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
