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

/* Each bad option is reported with its field, in the engine's terms (the fa_ode_opts member;
 * the api maps it to a JSON path).  A case table: which field to break, the bad value, and the
 * field fa_ode_opts_validate must name. */
enum { F_RTOL, F_ATOL, F_DT0, F_DTMIN, F_DTMAX };
static void test_opts_validate_names_field(void **state)
{
    (void)state;
    static const struct {
        int field;
        double value;
        const char *path;
    } cases[] = {
        {F_RTOL, 0.0, "rtol"},
        {F_RTOL, -1e-6, "rtol"},
        {F_RTOL, 0.2, "rtol"},
        {F_RTOL, NAN, "rtol"},
        {F_RTOL, INFINITY, "rtol"},
        {F_ATOL, 0.0, "atol"},
        {F_ATOL, -1.0, "atol"},
        {F_ATOL, INFINITY, "atol"},
        {F_ATOL, NAN, "atol"},
        {F_DT0, 0.0, "dt_initial"},
        {F_DT0, -1e-3, "dt_initial"},
        {F_DT0, NAN, "dt_initial"},
        {F_DT0, INFINITY, "dt_initial"},
        {F_DTMIN, 0.0, "dt_min"},
        {F_DTMIN, NAN, "dt_min"},
        {F_DTMIN, -1.0, "dt_min"},
        {F_DTMAX, 0.0, "dt_max"},
        {F_DTMAX, INFINITY, "dt_max"},
        {F_DTMAX, NAN, "dt_max"},
        /* cross-field rules (defaults: dt_initial 1e-3, dt_min 1e-9, dt_max 1) */
        {F_DTMIN, 2.0, "dt_min"},   /* dt_min > dt_max (and > dt_initial) */
        {F_DTMIN, 2e-3, "dt_min"},  /* dt_min > dt_initial only */
        {F_DTMAX, 1e-10, "dt_min"}, /* dt_max < dt_min */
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

/* The MODEL §11 rule, exactly, on y' = -y from y = 1 with h = 0.2.  RK4 there is the
 * polynomial R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24: y1 = R(-h), y2 = R(-h/2)^2, estimate
 * (y2 - y1)/15, accepted y+ = y2 + (y2 - y1)/15.  With rtol negligible the weighted error is
 * |est| / atol, so choosing atol = |est| / target sets err = target: 1.1 rejects and halves,
 * 0.9 accepts and keeps h, 0.9/32 accepts and doubles, 1.1/32 accepts and keeps.  (The 10 %
 * margins are far above the ~1e-14 rounding of est.) */
static int neg_rhs(double t, const double *y, double *f, void *p)
{
    (void)t, (void)p;
    f[0] = -y[0];
    return 0;
}

static double rk4_poly(double z) { return 1 + z + z * z / 2 + z * z * z / 6 + z * z * z * z / 24; }

static void test_richardson_rule(void **state)
{
    (void)state;
    const double h = 0.2, y1 = rk4_poly(-h), y2 = rk4_poly(-h / 2) * rk4_poly(-h / 2);
    const double est = (y2 - y1) / 15.0, yplus = y2 + est;
    const struct {
        double target;
        unsigned long rejected;
        double dt_taken, next_dt;
    } cases[] = {
        {1.1, 1, h / 2, h / 2},           /* reject, halve; the retry's err ~1.1/32: keep */
        {0.9, 0, h, h},                   /* accept, keep */
        {0.9 / 32, 0, h, 2 * h},          /* accept, double */
        {1.1 / 32, 0, h, h},              /* accept, keep */
    };
    const fa_ode_system sys = {neg_rhs, 1, NULL};
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        fa_ode_opts o = adaptive_opts(1e-15, fabs(est) / cases[c].target);
        o.dt_initial = h;
        fa_evolve *e = make(fa_stepper_rk4_richardson, 1, &o);
        double t = 0.0, y[1] = {1.0};
        assert_int_equal(fa_evolve_step(e, &sys, &t, 10.0, y), FA_OK);
        const fa_ode_stats *st = fa_evolve_stats(e);
        assert_int_equal(st->steps, 1);
        assert_int_equal(st->rejected_steps, cases[c].rejected);
        assert_true(st->last_dt == cases[c].dt_taken && t == cases[c].dt_taken);
        assert_true(fa_evolve_next_dt(e) == cases[c].next_dt);
        assert_int_equal(st->rhs_evaluations, 1 + 11 + 10 * cases[c].rejected);
        if (cases[c].rejected == 0) ASSERT_LE(fabs(y[0] - yplus), 1e-15); /* y+ is kept */
        fa_evolve_free(&e);
    }
}

/* The standard controller of dopri5: after an accepted step the next one is
 * h * clamp(0.9 err^(-1/5), 0.2, 5).  Two checks that need no access to err: a step far
 * below the tolerance grows the next one by the full factor 5, and growth never exceeds
 * dt_max. */
static void test_dopri5_growth(void **state)
{
    (void)state;
    const fa_ode_system sys = {neg_rhs, 1, NULL};
    fa_ode_opts o = adaptive_opts(1e-3, 1e-3);
    o.dt_initial = 1e-4; /* local error ~1e-22: err ~1e-19, fac = 5 */
    fa_evolve *e = make(fa_stepper_dopri5, 1, &o);
    double t = 0.0, y[1] = {1.0};
    assert_int_equal(fa_evolve_step(e, &sys, &t, 10.0, y), FA_OK);
    assert_true(fa_evolve_next_dt(e) == 5e-4);
    for (int i = 0; i < 20; i++) assert_int_equal(fa_evolve_step(e, &sys, &t, 10.0, y), FA_OK);
    ASSERT_LE(fa_evolve_stats(e)->max_dt_used, 1.0);
    ASSERT_LE(fa_evolve_next_dt(e), 1.0);
    fa_evolve_free(&e);
}

/* ---------------------------------------------------------------------------------------- */
/* Tolerance proportionality                                                                 */
/* ---------------------------------------------------------------------------------------- */

/* Adaptive run over the problem with rtol = atol = tol; max error over the accepted points. */
static double run_adaptive(const fa_stepper_type *type, const problem *p, double tol,
                           fa_ode_stats *st_out)
{
    fa_ode_opts o = adaptive_opts(tol, tol);
    fa_evolve *e = make(type, p->dim, &o);
    fa_ode_system sys = sys_of(p, NULL);
    double t = p->t0, y[MAX_DIM], err = 0.0;
    p->exact(t, y);
    while (t < p->t1) {
        assert_int_equal(fa_evolve_step(e, &sys, &t, p->t1, y), FA_OK);
        err = fmax(err, sol_error(p, t, y));
    }
    assert_true(t == p->t1);
    const fa_ode_stats *st = fa_evolve_stats(e);
    /* honest counts without failures: rk4-richardson 10 per rejected attempt (f(t, y) is
     * kept) and 11 per accepted one; dopri5 6 per attempt (FSAL); plus the first f(t0, y0) */
    if (type == fa_stepper_dopri5)
        assert_int_equal(st->rhs_evaluations, 1 + 6 * (st->steps + st->rejected_steps));
    else
        assert_int_equal(st->rhs_evaluations, 1 + 11 * st->steps + 10 * st->rejected_steps);
    if (st_out) *st_out = *st;
    fa_evolve_free(&e);
    return err;
}

/* rtol = atol from 1e-4 to 1e-8 on every problem: the global error must fall monotonically
 * with the tolerance, with a log-log slope near the theory, and stay within a modest multiple
 * of it.  Theory: the controller keeps the local error estimate (O(h^5) for both methods)
 * near tol, so h ~ tol^(1/5); the propagated solution is 5th order (local extrapolation), so
 * the global error ~ h^5 ~ tol^1.  Without extrapolation it would be tol^(4/5) (p/(p+1)).
 * The band [0.75, 1.15] holds both predictions with room for the granular step sequence of
 * halving/doubling (measured 0.89 .. 1.07); a controller that ignored rtol or atol gives a
 * slope near 0.  err/tol <= 10: each step's local error is kept below tol, and over these
 * intervals the problems amplify and accumulate it by at most a few (measured max 5.8 for
 * rk4-richardson on y' = cos(t) y, 2.2 for dopri5). */
static void check_tolerance(const fa_stepper_type *type, double slope_lo, double slope_hi,
                            double max_ratio)
{
    for (size_t i = 0; i < N_BANK; i++) {
        const problem *p = &bank[i];
        double tols[5], errs[5];
        unsigned long steps[5];
        for (int k = 0; k < 5; k++) {
            fa_ode_stats st;
            tols[k] = pow(10.0, -4 - k);
            errs[k] = run_adaptive(type, p, tols[k], &st);
            steps[k] = st.steps;
        }
        const double slope = loglog_slope(tols, errs, 5);
        print_message("  %-15s %-9s d log err / d log tol %.3f; err/tol %.2g .. %.2g; "
                      "steps %lu .. %lu\n", fa_stepper_name(type), p->name, slope,
                      errs[0] / tols[0], errs[4] / tols[4], steps[0], steps[4]);
        for (int k = 0; k < 5; k++) {
            ASSERT_LE(errs[k] / tols[k], max_ratio);
            if (k > 0) {
                ASSERT_LE(errs[k], errs[k - 1]); /* a tighter tolerance is never worse */
                assert_true(steps[k] >= steps[k - 1]);
            }
        }
        ASSERT_IN(slope, slope_lo, slope_hi);
    }
}

static void test_tolerance_rk4_richardson(void **state)
{
    (void)state;
    check_tolerance(fa_stepper_rk4_richardson, 0.75, 1.15, 10.0);
}

static void test_tolerance_dopri5(void **state)
{
    (void)state;
    check_tolerance(fa_stepper_dopri5, 0.75, 1.15, 10.0);
}

/* ---------------------------------------------------------------------------------------- */
/* Exact landing, step-size history, fixed-step reference                                    */
/* ---------------------------------------------------------------------------------------- */

/* Integrating to a list of output times lands on each bitwise, for every stepper on every
 * problem, and the solution there stays accurate.  Bound 1e-7: 10 tol for the adaptive runs
 * (the tolerance test above); rk4 at h = 0.0137 has global errors ~h^4 C = 3.5e-8 C with
 * C <= 1 on these problems (measured 1.2e-8 on y' = t y out to t = 2.8). */
static void test_exact_landing(void **state)
{
    (void)state;
    for (int k = 0; k < N_TYPES; k++) {
        const fa_stepper_type *type = types()[k];
        for (size_t i = 0; i < N_BANK; i++) {
            const problem *p = &bank[i];
            /* rk4: a step that divides nothing (0.0137); the adaptive ones at tol 1e-8 */
            fa_ode_opts o = type == fa_stepper_rk4 ? fixed_opts(0.0137) : adaptive_opts(1e-8, 1e-8);
            const double bound = 1e-7;
            fa_evolve *e = make(type, p->dim, &o);
            fa_ode_system sys = sys_of(p, NULL);
            double t = p->t0, y[MAX_DIM], yd[MAX_DIM];
            p->exact(t, y);
            const int n_out = 37; /* (t1 - t0) k / 37: not representable, not step multiples */
            for (int j = 1; j <= n_out; j++) {
                const double tk = p->t0 + (p->t1 - p->t0) * j / n_out;
                assert_int_equal(fa_evolve_apply(e, &sys, &t, tk, y, NULL), FA_OK);
                assert_memory_equal(&t, &tk, sizeof t);
                ASSERT_LE(sol_error(p, t, y), bound);
                /* dense output at the end of the last step is that state, exactly */
                assert_int_equal(fa_evolve_dense(e, tk, yd), FA_OK);
                assert_memory_equal(yd, y, p->dim * sizeof(double));
            }
            /* an irregular list, including output times closer than a step */
            const double extra[] = {p->t1 + 0.001, p->t1 + 0.0011, p->t1 + 1.0 / 3.0,
                                    p->t1 + 0.5 + 1e-9, p->t1 + 0.5 + 2e-9, p->t1 + M_PI / 4};
            for (size_t j = 0; j < sizeof extra / sizeof extra[0]; j++) {
                assert_int_equal(fa_evolve_apply(e, &sys, &t, extra[j], y, NULL), FA_OK);
                assert_memory_equal(&t, &extra[j], sizeof t);
                ASSERT_LE(sol_error(p, t, y), bound);
            }
            fa_evolve_free(&e);
        }
    }
}

/* The step-size history survives calls: output times every 0.5 on x'' = -x from a tiny
 * dt_initial cost at most 2 extra steps per output (the landing step, or a split), where
 * restarting from dt_initial = 1e-6 would cost ~log2(h / 1e-6) ~ 15 steps each. */
static void test_history_kept(void **state)
{
    (void)state;
    const fa_stepper_type *adaptive[2] = {fa_stepper_rk4_richardson, fa_stepper_dopri5};
    const problem *p = &bank[0];
    fa_ode_system sys = sys_of(p, NULL);
    for (int k = 0; k < 2; k++) {
        fa_ode_opts o = adaptive_opts(1e-8, 1e-8);
        o.dt_initial = 1e-6;
        fa_evolve *e = make(adaptive[k], p->dim, &o);
        double t = 0.0, y[2];
        p->exact(t, y);
        assert_int_equal(fa_evolve_apply(e, &sys, &t, p->t1, y, NULL), FA_OK);
        const unsigned long s0 = fa_evolve_stats(e)->steps;

        fa_evolve_reset(e);
        assert_int_equal(fa_evolve_stats(e)->steps, 0);
        assert_true(fa_evolve_next_dt(e) == 1e-6);
        t = 0.0;
        p->exact(t, y);
        for (int j = 1; j <= 10; j++)
            assert_int_equal(fa_evolve_apply(e, &sys, &t, 0.5 * j, y, NULL), FA_OK);
        const unsigned long s1 = fa_evolve_stats(e)->steps;
        print_message("  %-15s straight %lu steps, with 10 outputs %lu\n",
                      fa_stepper_name(adaptive[k]), s0, s1);
        assert_true(s1 <= s0 + 2 * 10);

        /* a landing step shortened to a tenth does not shrink the suggested step */
        const double h0 = fa_evolve_next_dt(e), t_land = t + 0.1 * h0;
        assert_int_equal(fa_evolve_step(e, &sys, &t, t_land, y), FA_OK);
        assert_true(t == t_land);
        ASSERT_IN(fa_evolve_stats(e)->last_dt, 0.0999 * h0, 0.1001 * h0);
        ASSERT_LE(h0, fa_evolve_next_dt(e));
        fa_evolve_free(&e);
    }
}

/* The sliver rule and the snap: no tiny last step. */
static void test_sliver_and_snap(void **state)
{
    (void)state;
    const problem *p = &bank[0];
    fa_ode_system sys = sys_of(p, NULL);
    double t, y[2];

    /* fixed h = 0.1 to 0.1005: one step of 0.1005, not 0.1 + 0.0005 */
    fa_ode_opts o = fixed_opts(0.1);
    fa_evolve *e = make(fa_stepper_rk4, 2, &o);
    t = 0.0;
    p->exact(t, y);
    assert_int_equal(fa_evolve_apply(e, &sys, &t, 0.1005, y, NULL), FA_OK);
    assert_int_equal(fa_evolve_stats(e)->steps, 1);
    assert_true(fa_evolve_stats(e)->last_dt == 0.1005);
    /* but 0.103 = 1.03 h is two steps (the rule is for slivers below 1 % of h) */
    assert_int_equal(fa_evolve_apply(e, &sys, &t, 0.1005 + 0.103, y, NULL), FA_OK);
    assert_int_equal(fa_evolve_stats(e)->steps, 3);

    /* snap: t1 within a few ulps is reached without a step or an evaluation */
    const unsigned long nrhs = fa_evolve_stats(e)->rhs_evaluations;
    double t1 = nextafter(nextafter(t, 1.0), 1.0);
    const double y0 = y[0];
    assert_int_equal(fa_evolve_step(e, &sys, &t, t1, y), FA_OK);
    assert_true(t == t1 && y[0] == y0);
    t1 = nextafter(t, 1.0);
    assert_int_equal(fa_evolve_apply(e, &sys, &t, t1, y, NULL), FA_OK);
    assert_true(t == t1);
    assert_int_equal(fa_evolve_stats(e)->steps, 3);
    assert_int_equal(fa_evolve_stats(e)->rhs_evaluations, nrhs);
    fa_evolve_free(&e);

    /* adaptive at dt_max = 0.1 (loose tol keeps h there) to 0.1005 > dt_max: split evenly */
    o = adaptive_opts(1e-3, 1e-3);
    o.dt_initial = o.dt_max = 0.1;
    e = make(fa_stepper_dopri5, 2, &o);
    t = 0.0;
    p->exact(t, y);
    assert_int_equal(fa_evolve_apply(e, &sys, &t, 0.1005, y, NULL), FA_OK);
    assert_int_equal(fa_evolve_stats(e)->steps, 2);
    ASSERT_IN(fa_evolve_stats(e)->min_dt_used, 0.05025 - 1e-15, 0.05025 + 1e-15);
    ASSERT_IN(fa_evolve_stats(e)->max_dt_used, 0.05025 - 1e-15, 0.05025 + 1e-15);
    fa_evolve_free(&e);
}

/* Time is accumulated with compensated summation (MODEL §11.5): 1000 fixed steps of 0.1
 * end within 2 ulps of 100, where plain summation drifts by ~1.4e-12 (~100 ulps). */
static void test_time_summation(void **state)
{
    (void)state;
    const problem *p = &bank[0];
    fa_ode_system sys = sys_of(p, NULL);
    fa_ode_opts o = fixed_opts(0.1);
    fa_evolve *e = make(fa_stepper_rk4, 2, &o);
    double t = 0.0, y[2];
    p->exact(t, y);
    for (int i = 0; i < 1000; i++) assert_int_equal(fa_evolve_step(e, &sys, &t, 1e9, y), FA_OK);
    ASSERT_LE(fabs(t - 100.0), 2.0 * (nextafter(100.0, 200.0) - 100.0));
    fa_evolve_free(&e);
}

/* Nonlinear pendulum near the separatrix (theta0 = 2.5 rad), no closed form: the adaptive
 * runs reproduce a fixed-small-step reference (rk4, h = 1e-3; it agrees with h = 5e-4 to
 * 1e-13) at 40 output times, and the difference falls in proportion to the tolerance.  The
 * bound is 300 tol: near the separatrix the period depends strongly on the energy, so local
 * errors grow into phase errors; the measured amplification is a steady ~90 tol at every
 * tolerance from 1e-8 to 1e-12, for both methods. */
static int pend_rhs(double t, const double *y, double *f, void *p)
{
    (void)t, (void)p;
    f[0] = y[1];
    f[1] = -sin(y[0]);
    return 0;
}

static void test_reference_reproduced(void **state)
{
    (void)state;
    const fa_ode_system sys = {pend_rhs, 2, NULL};
    enum { N_OUT = 40 };
    double ref[N_OUT][2];
    fa_ode_opts o = fixed_opts(1e-3);
    fa_evolve *e = make(fa_stepper_rk4, 2, &o);
    double t = 0.0, y[2] = {2.5, 0.0};
    for (int j = 0; j < N_OUT; j++) {
        assert_int_equal(fa_evolve_apply(e, &sys, &t, 0.5 * (j + 1), y, NULL), FA_OK);
        memcpy(ref[j], y, sizeof y);
    }
    fa_evolve_free(&e);
    const fa_stepper_type *adaptive[2] = {fa_stepper_rk4_richardson, fa_stepper_dopri5};
    for (int k = 0; k < 2; k++) {
        double d[2];
        for (int c = 0; c < 2; c++) {
            const double tol = c == 0 ? 1e-9 : 1e-11;
            o = adaptive_opts(tol, tol);
            e = make(adaptive[k], 2, &o);
            t = 0.0;
            y[0] = 2.5;
            y[1] = 0.0;
            double dmax = 0.0;
            for (int j = 0; j < N_OUT; j++) {
                assert_int_equal(fa_evolve_apply(e, &sys, &t, 0.5 * (j + 1), y, NULL), FA_OK);
                dmax = fmax(dmax, fmax(fabs(y[0] - ref[j][0]), fabs(y[1] - ref[j][1])));
            }
            print_message("  %-15s tol %g vs fixed-step reference: max difference %.2e "
                          "(%lu steps)\n", fa_stepper_name(adaptive[k]), tol, dmax,
                          fa_evolve_stats(e)->steps);
            ASSERT_LE(dmax, 300.0 * tol);
            d[c] = dmax;
            fa_evolve_free(&e);
        }
        ASSERT_LE(30.0 * d[1], d[0]); /* 100x tighter tolerance, >= 30x closer */
    }
}

/* ---------------------------------------------------------------------------------------- */
/* Dense output                                                                              */
/* ---------------------------------------------------------------------------------------- */

/* Max dense-output error inside one step of size h from the exact state at ts. */
static double dense_step_error(const fa_stepper_type *type, const problem *p, double ts,
                               double h)
{
    fa_ode_opts o = fixed_opts(h);
    fa_evolve *e = make(type, p->dim, &o);
    fa_ode_system sys = sys_of(p, NULL);
    double t = ts, y[MAX_DIM], yd[MAX_DIM], m = 0.0;
    p->exact(t, y);
    assert_int_equal(fa_evolve_step(e, &sys, &t, ts + 10.0, y), FA_OK);
    for (int i = 1; i < 20; i++) {
        const double tq = ts + h * i / 20.0;
        assert_int_equal(fa_evolve_dense(e, tq, yd), FA_OK);
        m = fmax(m, sol_error(p, tq, yd));
    }
    fa_evolve_free(&e);
    return m;
}

/* Order of the interpolation error within a step (from the exact state, so it is the local
 * error): dopri5's continuous extension is 4th order, its error O(h^5); the cubic Hermite of
 * the RK4 family is O(h^4).  Same +-0.3 band and reasoning as the order tests, over
 * h = 0.2 .. 0.025 (errors ~1e-4 .. 1e-12; from h = 0.4 the decay problem, lambda h = 1, is
 * still pre-asymptotic). */
static void test_dense_order(void **state)
{
    (void)state;
    for (int k = 0; k < N_TYPES; k++) {
        const fa_stepper_type *type = types()[k];
        const int expected = type == fa_stepper_dopri5 ? 5 : 4;
        for (size_t i = 0; i < N_BANK; i++) {
            const problem *p = &bank[i];
            double hs[4], errs[4];
            for (int j = 0; j < 4; j++) {
                hs[j] = 0.2 / (1 << j);
                errs[j] = dense_step_error(type, p, p->t0 + 0.3, hs[j]);
            }
            const double slope = loglog_slope(hs, errs, 4);
            print_message("  %-15s %-9s dense error order %.3f (%.2e .. %.2e)\n",
                          fa_stepper_name(type), p->name, slope, errs[0], errs[3]);
            ASSERT_IN(slope, expected - 0.3, expected + 0.3);
        }
    }
}

/* Dense output across a whole adaptive dopri5 run (tol 1e-8) matches the exact solution at
 * 3 interior points of every step.  The continuous extension is 4th order and not
 * error-controlled: its O(h^5) error is C_d h^5 where the controller holds the embedded
 * estimate C_e h^5 near tol, so the bound is tol times a problem-dependent C_d / C_e
 * (measured <= 18 on y' = t y); 50 tol.  Wrong dense coefficients give O(h^2..h^4) errors,
 * ~1e-4 at these steps. */
static void test_dense_adaptive(void **state)
{
    (void)state;
    for (size_t i = 0; i < N_BANK; i++) {
        const problem *p = &bank[i];
        fa_ode_opts o = adaptive_opts(1e-8, 1e-8);
        fa_evolve *e = make(fa_stepper_dopri5, p->dim, &o);
        fa_ode_system sys = sys_of(p, NULL);
        double t = p->t0, y[MAX_DIM], yd[MAX_DIM], m = 0.0;
        p->exact(t, y);
        assert_int_equal(fa_evolve_dense(e, t, yd), FA_EINVAL); /* no step yet */
        while (t < p->t1) {
            const double tp = t;
            assert_int_equal(fa_evolve_step(e, &sys, &t, p->t1, y), FA_OK);
            for (int q = 1; q <= 3; q++) {
                const double tq = tp + (t - tp) * q / 4.0;
                assert_int_equal(fa_evolve_dense(e, tq, yd), FA_OK);
                m = fmax(m, sol_error(p, tq, yd));
            }
            assert_int_equal(fa_evolve_dense(e, tp, yd), FA_OK); /* the step's start */
            /* outside the last step */
            assert_int_equal(fa_evolve_dense(e, nextafter(tp, -INFINITY), yd), FA_EINVAL);
            assert_int_equal(fa_evolve_dense(e, nextafter(t, INFINITY), yd), FA_EINVAL);
        }
        print_message("  dopri5 dense   %-9s max error %.2e\n", p->name, m);
        ASSERT_LE(m, 50.0 * 1e-8);
        fa_evolve_reset(e);
        assert_int_equal(fa_evolve_dense(e, t, yd), FA_EINVAL); /* forgotten */
        fa_evolve_free(&e);
    }
}

/* The caller may change the state (an event), the system's params, or t between calls: the
 * derivative kept from the last step must then be recomputed.  E.g. restarting x'' = -x at
 * t = 1 from (1, 0) must follow cos(t - 1) (1e-7 as in the landing test); a stale
 * derivative would make the first step O(h) wrong. */
static int harm_scaled_rhs(double t, const double *y, double *f, void *p)
{
    (void)t;
    const double w2 = *(const double *)p;
    f[0] = y[1];
    f[1] = -w2 * y[0];
    return 0;
}

static void test_caller_changes_state(void **state)
{
    (void)state;
    for (int k = 0; k < N_TYPES; k++) {
        const fa_stepper_type *type = types()[k];
        fa_ode_opts o = type == fa_stepper_rk4 ? fixed_opts(0.01) : adaptive_opts(1e-9, 1e-9);
        fa_evolve *e = make(type, 2, &o);
        double w2a = 1.0, w2b = 1.0;
        fa_ode_system sys = {harm_scaled_rhs, 2, &w2a};
        double t = 0.0, y[2] = {1.0, 0.0};
        assert_int_equal(fa_evolve_apply(e, &sys, &t, 1.0, y, NULL), FA_OK);
        y[0] = 1.0; /* event: new state at the same t */
        y[1] = 0.0;
        assert_int_equal(fa_evolve_apply(e, &sys, &t, 1.5, y, NULL), FA_OK);
        ASSERT_LE(fabs(y[0] - cos(0.5)), 1e-7);
        ASSERT_LE(fabs(y[1] + sin(0.5)), 1e-7);
        /* new params (another object with omega^2 = 4), same state: from (c, v) at 1.5,
         * x(2) = c cos(1) + v/2 sin(1) */
        const double c = y[0], v = y[1];
        w2b = 4.0;
        sys.params = &w2b;
        assert_int_equal(fa_evolve_apply(e, &sys, &t, 2.0, y, NULL), FA_OK);
        ASSERT_LE(fabs(y[0] - (c * cos(1.0) + 0.5 * v * sin(1.0))), 1e-7);
        fa_evolve_free(&e);

        /* same state, time moved by the caller, on y' = cos(t) y: from y(1) at t = 3,
         * y(3.5) = y(1) exp(sin 3.5 - sin 3) */
        e = make(type, 1, &o);
        fa_ode_system sc = sys_of(&bank[2], NULL);
        double tc = 0.0, yc[1] = {1.0};
        assert_int_equal(fa_evolve_apply(e, &sc, &tc, 1.0, yc, NULL), FA_OK);
        const double y1 = yc[0];
        tc = 3.0;
        assert_int_equal(fa_evolve_apply(e, &sc, &tc, 3.5, yc, NULL), FA_OK);
        ASSERT_LE(fabs(yc[0] - y1 * exp(sin(3.5) - sin(3.0))), 1e-7);
        fa_evolve_free(&e);
    }
}

/* ---------------------------------------------------------------------------------------- */
/* Failure paths                                                                             */
/* ---------------------------------------------------------------------------------------- */

enum { BAD_NONE, BAD_NAN, BAD_INF_ONE, BAD_NEG, BAD_POS };

/* Fault-injecting wrapper around a bank problem. */
typedef struct {
    const problem *p;
    double t_bad;          /* misbehave for t > t_bad */
    int mode;
    int code;              /* BAD_NEG: the status returned */
    unsigned long calls;
    unsigned long every;   /* nonzero: every n-th call returns +1 (transient) */
    atomic_int *cancel;    /* set to 1 at call number cancel_at */
    unsigned long cancel_at;
    const fa_evolve *ev;
    unsigned long steps_at_cancel;
} fault;

static int fault_rhs(double t, const double *y, double *f, void *params)
{
    fault *q = params;
    q->calls++;
    const int rc = q->p->rhs(t, y, f, NULL);
    if (q->cancel && q->calls == q->cancel_at) {
        *q->cancel = 1;
        q->steps_at_cancel = fa_evolve_stats(q->ev)->steps;
    }
    if (q->every && q->calls % q->every == 0) return 1;
    if (t > q->t_bad) {
        switch (q->mode) {
        case BAD_NAN:
            for (size_t j = 0; j < q->p->dim; j++) f[j] = NAN;
            break;
        case BAD_INF_ONE: f[q->p->dim - 1] = INFINITY; break;
        case BAD_NEG: return q->code;
        case BAD_POS: return 1;
        default: break;
        }
    }
    return rc;
}

static fa_ode_opts opts_for(const fa_stepper_type *type)
{
    fa_ode_opts o = type == fa_stepper_rk4 ? fixed_opts(0.01) : adaptive_opts(1e-8, 1e-8);
    o.dt_min = 1e-6;
    return o;
}

/* Step until failure; every failing call must leave (t, y) bitwise at the last accepted
 * point.  Returns the failing status (or FA_OK if t1 was reached). */
static int step_until_failure(fa_evolve *e, const fa_ode_system *sys, double *t, double t1,
                              double *y)
{
    double ts, ys[MAX_DIM];
    while (*t < t1) {
        ts = *t;
        memcpy(ys, y, sys->dim * sizeof(double));
        const int rc = fa_evolve_step(e, sys, t, t1, y);
        if (rc != FA_OK) {
            assert_memory_equal(&ts, t, sizeof ts);
            assert_memory_equal(ys, y, sys->dim * sizeof(double));
            return rc;
        }
    }
    return FA_OK;
}

/* An RHS that turns non-finite after t_bad = 0.55: FA_ENONFINITE with t/y at the last good
 * point, which lies within dt_min (1e-6) of t_bad (the steps halve down to dt_min first);
 * the state there is still accurate (1e-7 as in the landing test) and the last step's
 * dense output remains available. */
static void test_nonfinite(void **state)
{
    (void)state;
    const int modes[2] = {BAD_NAN, BAD_INF_ONE};
    for (int k = 0; k < N_TYPES; k++) {
        for (int m = 0; m < 2; m++) {
            const fa_stepper_type *type = types()[k];
            fault q = {.p = &bank[0], .t_bad = 0.55, .mode = modes[m]};
            const fa_ode_system sys = {fault_rhs, 2, &q};
            fa_ode_opts o = opts_for(type);
            fa_evolve *e = make(type, 2, &o);
            double t = 0.0, y[2], yd[2];
            harm_exact(t, y);
            assert_int_equal(step_until_failure(e, &sys, &t, 1.0, y), FA_ENONFINITE);
            ASSERT_IN(t, 0.55 - 2e-6, 0.55);
            ASSERT_LE(sol_error(&bank[0], t, y), 1e-7);
            assert_true(fa_evolve_stats(e)->rejected_steps > 0);
            assert_int_equal(fa_evolve_dense(e, t, yd), FA_OK);
            assert_memory_equal(yd, y, sizeof y);
            /* the driver reports the same */
            double t2 = 0.0, y2[2];
            harm_exact(t2, y2);
            fa_evolve_reset(e);
            assert_int_equal(fa_evolve_apply(e, &sys, &t2, 1.0, y2, NULL), FA_ENONFINITE);
            assert_true(t2 == t && y2[0] == y[0] && y2[1] == y[1]);
            fa_evolve_free(&e);
        }
    }
}

/* An RHS returning a negative code aborts at once with that code; t/y at the last step. */
static void test_rhs_abort(void **state)
{
    (void)state;
    for (int k = 0; k < N_TYPES; k++) {
        const fa_stepper_type *type = types()[k];
        fault q = {.p = &bank[0], .t_bad = 0.3, .mode = BAD_NEG, .code = -42};
        const fa_ode_system sys = {fault_rhs, 2, &q};
        fa_ode_opts o = opts_for(type);
        fa_evolve *e = make(type, 2, &o);
        double t = 0.0, y[2];
        harm_exact(t, y);
        assert_int_equal(step_until_failure(e, &sys, &t, 1.0, y), -42);
        assert_true(t <= 0.3 && t > 0.0);
        assert_int_equal(fa_evolve_stats(e)->rejected_steps, 0); /* no retry on abort */
        q.code = FA_ERHS;
        t = 0.0;
        harm_exact(t, y);
        fa_evolve_reset(e);
        assert_int_equal(fa_evolve_apply(e, &sys, &t, 1.0, y, NULL), FA_ERHS);
        assert_true(t <= 0.3);
        fa_evolve_free(&e);
    }
}

/* RHS > 0 is recoverable: a transient refusal (every 23rd call: more than the 11 calls of
 * the longest attempt, so a retry can succeed) costs rejected steps but the
 * run completes as accurately as usual (1e-7: 10 tol, or rk4's h^4 level); a persistent
 * one (t > 0.5) ends in FA_ESTEP_MIN at the last good point, within dt_min of 0.5. */
static void test_rhs_recoverable(void **state)
{
    (void)state;
    for (int k = 0; k < N_TYPES; k++) {
        const fa_stepper_type *type = types()[k];
        fault q = {.p = &bank[0], .t_bad = INFINITY, .every = 23};
        const fa_ode_system sys = {fault_rhs, 2, &q};
        fa_ode_opts o = opts_for(type);
        fa_evolve *e = make(type, 2, &o);
        double t = 0.0, y[2];
        harm_exact(t, y);
        assert_int_equal(fa_evolve_apply(e, &sys, &t, 2.0, y, NULL), FA_OK);
        assert_true(t == 2.0);
        assert_true(fa_evolve_stats(e)->rejected_steps > 0);
        ASSERT_LE(sol_error(&bank[0], t, y), 1e-7);
        assert_int_equal(fa_evolve_stats(e)->rhs_evaluations, q.calls); /* honest count */

        q = (fault){.p = &bank[0], .t_bad = 0.5, .mode = BAD_POS};
        fa_evolve_reset(e);
        t = 0.0;
        harm_exact(t, y);
        assert_int_equal(step_until_failure(e, &sys, &t, 1.0, y), FA_ESTEP_MIN);
        ASSERT_IN(t, 0.5 - 2e-6, 0.5);
        fa_evolve_free(&e);
    }
}

/* dt_min too large for the tolerance: the first step is rejected and cannot shrink. */
static void test_step_min(void **state)
{
    (void)state;
    const fa_stepper_type *adaptive[2] = {fa_stepper_rk4_richardson, fa_stepper_dopri5};
    for (int k = 0; k < 2; k++) {
        fa_ode_opts o = adaptive_opts(1e-10, 1e-12);
        o.dt_initial = o.dt_min = 0.5;
        fa_evolve *e = make(adaptive[k], 2, &o);
        fa_ode_system sys = sys_of(&bank[0], NULL);
        double t = 0.0, y[2] = {1.0, 0.0};
        assert_int_equal(fa_evolve_apply(e, &sys, &t, 5.0, y, NULL), FA_ESTEP_MIN);
        assert_true(t == 0.0 && y[0] == 1.0 && y[1] == 0.0);
        assert_int_equal(fa_evolve_stats(e)->steps, 0);
        assert_int_equal(fa_evolve_stats(e)->rejected_steps, 1);
        /* a rejected step just above dt_min is retried at dt_min before giving up */
        fa_evolve_free(&e);
        o.dt_initial = 0.75;
        e = make(adaptive[k], 2, &o);
        assert_int_equal(fa_evolve_apply(e, &sys, &t, 5.0, y, NULL), FA_ESTEP_MIN);
        assert_int_equal(fa_evolve_stats(e)->rejected_steps, 2); /* 0.75, then 0.5 */
        assert_true(t == 0.0);
        /* a looser dt_min lets the same run through, and dt_min is respected */
        fa_evolve_free(&e);
        o.dt_min = 1e-3;
        e = make(adaptive[k], 2, &o);
        assert_int_equal(fa_evolve_apply(e, &sys, &t, 5.0, y, NULL), FA_OK);
        ASSERT_LE(1e-3, fa_evolve_stats(e)->min_dt_used);
        fa_evolve_free(&e);
    }
}

/* max_steps counts accepted steps since create/reset. */
static void test_max_steps(void **state)
{
    (void)state;
    for (int k = 0; k < N_TYPES; k++) {
        const fa_stepper_type *type = types()[k];
        fa_ode_opts o = opts_for(type);
        o.dt_initial = o.dt_max = 0.01;
        o.max_steps = 10;
        fa_evolve *e = make(type, 2, &o);
        fa_ode_system sys = sys_of(&bank[0], NULL);
        double t = 0.0, y[2];
        harm_exact(t, y);
        assert_int_equal(fa_evolve_apply(e, &sys, &t, 1.0, y, NULL), FA_EMAX_STEPS);
        assert_int_equal(fa_evolve_stats(e)->steps, 10);
        ASSERT_LE(t, 0.1 + 1e-15); /* at most 10 steps of 0.01 */
        assert_true(t > 0.0);
        ASSERT_LE(sol_error(&bank[0], t, y), 1e-7);
        const double ts = t, y0 = y[0];
        assert_int_equal(fa_evolve_step(e, &sys, &t, 1.0, y), FA_EMAX_STEPS);
        assert_true(t == ts && y[0] == y0);
        fa_evolve_reset(e); /* a new budget */
        assert_int_equal(fa_evolve_apply(e, &sys, &t, 0.15, y, NULL), FA_OK);
        fa_evolve_free(&e);
    }
}

/* The cancel flag is checked before every step: raised during step n+1, the driver returns
 * FA_CANCELLED right after that step, at an accepted point.  Resuming gives bitwise the
 * result of an uninterrupted run (the step history and the cached derivative survive). */
static void test_cancel(void **state)
{
    (void)state;
    for (int k = 0; k < N_TYPES; k++) {
        const fa_stepper_type *type = types()[k];
        fa_ode_opts o = opts_for(type);
        atomic_int cancel = 0;
        fault q = {.p = &bank[0], .t_bad = INFINITY, .cancel = &cancel, .cancel_at = 50};
        const fa_ode_system sys = {fault_rhs, 2, &q};
        fa_evolve *e = make(type, 2, &o);
        q.ev = e;
        double t = 0.0, y[2];
        harm_exact(t, y);
        assert_int_equal(fa_evolve_apply(e, &sys, &t, 3.0, y, &cancel), FA_CANCELLED);
        assert_true(FA_CANCELLED > 0);
        assert_int_equal(fa_evolve_stats(e)->steps, q.steps_at_cancel + 1);
        assert_true(t > 0.0 && t < 3.0);
        ASSERT_LE(sol_error(&bank[0], t, y), 1e-7);
        /* still set: returns at once, nothing evaluated */
        const unsigned long n = q.calls;
        const double ts = t;
        assert_int_equal(fa_evolve_apply(e, &sys, &t, 3.0, y, &cancel), FA_CANCELLED);
        assert_true(t == ts && q.calls == n);
        cancel = 0;
        assert_int_equal(fa_evolve_apply(e, &sys, &t, 3.0, y, &cancel), FA_OK);
        assert_true(t == 3.0);

        /* uninterrupted */
        fa_evolve *e2 = make(type, 2, &o);
        fa_ode_system plain = sys_of(&bank[0], NULL);
        double t2 = 0.0, y2[2];
        harm_exact(t2, y2);
        assert_int_equal(fa_evolve_apply(e2, &plain, &t2, 3.0, y2, NULL), FA_OK);
        assert_memory_equal(y, y2, sizeof y);
        assert_int_equal(fa_evolve_stats(e)->steps, fa_evolve_stats(e2)->steps);
        assert_int_equal(fa_evolve_stats(e)->rhs_evaluations,
                         fa_evolve_stats(e2)->rhs_evaluations);
        fa_evolve_free(&e);
        fa_evolve_free(&e2);
    }
}

/* Allocator hook that fails the n-th allocation and counts live blocks. */
typedef struct {
    long fail_at, count, live;
} fail_alloc;

static void *failing_alloc(void *ud, void *ptr, size_t size)
{
    fail_alloc *fa = ud;
    if (size == 0) {
        if (ptr) {
            fa->live--;
            free(ptr);
        }
        return NULL;
    }
    if (ptr) return realloc(ptr, size);
    if (fa->count++ == fa->fail_at) return NULL;
    void *p = malloc(size);
    if (p) fa->live++;
    return p;
}

/* Every allocation of fa_evolve_create fails in turn: FA_ENOMEM, *out NULL, nothing leaked;
 * once all succeed the object works and frees everything. */
static void test_alloc_failure(void **state)
{
    (void)state;
    for (int k = 0; k < N_TYPES; k++) {
        long n_fail = 0;
        for (long fail_at = 0;; fail_at++) {
            fail_alloc fa = {.fail_at = fail_at};
            const fa_alloc hook = {failing_alloc, &fa};
            fa_ode_opts o = opts_for(types()[k]);
            fa_evolve *e = NULL;
            const int rc = fa_evolve_create(&hook, types()[k], 2, &o, &e);
            if (rc == FA_OK) {
                assert_non_null(e);
                fa_ode_system sys = sys_of(&bank[0], NULL);
                double t = 0.0, y[2] = {1.0, 0.0};
                assert_int_equal(fa_evolve_apply(e, &sys, &t, 1.0, y, NULL), FA_OK);
                const long allocs = fa.count;
                fa_evolve_free(&e);
                assert_null(e);
                assert_int_equal(fa.live, 0);
                assert_int_equal(allocs, fail_at); /* no allocation while stepping */
                break;
            }
            assert_int_equal(rc, FA_ENOMEM);
            assert_null(e);
            assert_int_equal(fa.live, 0);
            n_fail++;
            assert_true(fail_at < 100);
        }
        assert_true(n_fail >= 1);
    }
    /* an absurd dimension is refused without overflow */
    fa_ode_opts o;
    fa_ode_opts_init(&o);
    fa_evolve *e = NULL;
    assert_int_equal(fa_evolve_create(NULL, fa_stepper_dopri5, SIZE_MAX / 8, &o, &e), FA_ENOMEM);
    assert_null(e);
}

/* Per-component atol_scale: multipliers of 1 change nothing (bitwise), looser components take
 * fewer steps, and the array is copied at create (changing it later has no effect). */
static void test_atol_scale(void **state)
{
    (void)state;
    const fa_stepper_type *adaptive[2] = {fa_stepper_rk4_richardson, fa_stepper_dopri5};
    const problem *p = &bank[1]; /* decay: 3 components */
    fa_ode_system sys = sys_of(p, NULL);
    for (int k = 0; k < 2; k++) {
        double scale[3] = {1.0, 1.0, 1.0};
        const double *scales[4] = {NULL, scale, scale, scale};
        const double values[4][3] = {{0}, {1, 1, 1}, {1, 1e3, 1}, {1e3, 1e3, 1e3}};
        unsigned long steps[4];
        double yend[4][3];
        for (int c = 0; c < 4; c++) {
            memcpy(scale, values[c], sizeof scale);
            fa_ode_opts o = adaptive_opts(1e-12, 1e-9); /* absolute part dominates */
            o.atol_scale = scales[c];
            fa_evolve *e = make(adaptive[k], 3, &o);
            scale[0] = scale[1] = scale[2] = 1e-3; /* must not matter: copied */
            double t = 0.0, y[3];
            p->exact(t, y);
            assert_int_equal(fa_evolve_apply(e, &sys, &t, p->t1, y, NULL), FA_OK);
            steps[c] = fa_evolve_stats(e)->steps;
            memcpy(yend[c], y, sizeof y);
            fa_evolve_free(&e);
        }
        print_message("  %-15s steps: NULL %lu, ones %lu, one loose %lu, all loose %lu\n",
                      fa_stepper_name(adaptive[k]), steps[0], steps[1], steps[2], steps[3]);
        assert_int_equal(steps[0], steps[1]);
        assert_memory_equal(yend[0], yend[1], sizeof yend[0]);
        assert_true(steps[2] <= steps[1]);
        assert_true(steps[3] < steps[2]);
    }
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
        cmocka_unit_test(test_richardson_rule),
        cmocka_unit_test(test_dopri5_growth),
        cmocka_unit_test(test_tolerance_rk4_richardson),
        cmocka_unit_test(test_tolerance_dopri5),
        cmocka_unit_test(test_exact_landing),
        cmocka_unit_test(test_history_kept),
        cmocka_unit_test(test_sliver_and_snap),
        cmocka_unit_test(test_time_summation),
        cmocka_unit_test(test_reference_reproduced),
        cmocka_unit_test(test_dense_order),
        cmocka_unit_test(test_dense_adaptive),
        cmocka_unit_test(test_caller_changes_state),
        cmocka_unit_test(test_nonfinite),
        cmocka_unit_test(test_rhs_abort),
        cmocka_unit_test(test_rhs_recoverable),
        cmocka_unit_test(test_step_min),
        cmocka_unit_test(test_max_steps),
        cmocka_unit_test(test_cancel),
        cmocka_unit_test(test_alloc_failure),
        cmocka_unit_test(test_atol_scale),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
