/* fa_bracket, fa_table_eval, fa_table_slope, fa_table_integral: exactness on linear data, held
 * ends, n == 1, closed forms, and the hunt search of a 10^6-level table against a brute-force
 * linear scan. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "engine/flexascent.h"

/* Deterministic generator (SplitMix64) so failures reproduce. */
static uint64_t rng_state;
static uint64_t rng_next(void)
{
    uint64_t z = (rng_state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}
static double rng_unit(void) { return (double)(rng_next() >> 11) * 0x1.0p-53; } /* [0, 1) */

/* Reference: the interval by linear scan from the start, clamped to [0, n-2]. */
static size_t scan_bracket(const double *x, size_t n, double xq)
{
    if (n < 2) return 0;
    size_t i = 0;
    while (i + 2 < n && x[i + 1] <= xq) i++;
    return i;
}

/* Reference value from an interval index (held ends). */
static double ref_value(const double *x, const double *y, size_t n, size_t i, double xq)
{
    if (n == 1 || xq <= x[0]) return y[0];
    if (xq >= x[n - 1]) return y[n - 1];
    return y[i] + (xq - x[i]) * ((y[i + 1] - y[i]) / (x[i + 1] - x[i]));
}

/* ---------------------------------------------------------------------------------------- */

/* Linear data y = a x + b on a non-uniform grid: interpolation is exact to rounding
 * (relative 1e-14: a few ulps from the division and the product). */
static void test_linear_exact(void **state)
{
    (void)state;
    enum { N = 40 };
    double x[N], y[N];
    const double a = -3.25, b = 7.5;
    x[0] = -2.0;
    for (int i = 1; i < N; i++) x[i] = x[i - 1] + 0.1 + 0.37 * (i % 5);
    for (int i = 0; i < N; i++) y[i] = a * x[i] + b;
    fa_table t = {N, x, y};
    size_t hint = 0;
    for (int i = 0; i < N; i++) {
        /* knots exactly */
        assert_true(fa_table_eval(&t, x[i], &hint) == y[i]);
        assert_true(fa_table_eval(&t, x[i], NULL) == y[i]);
    }
    for (double xq = x[0]; xq <= x[N - 1]; xq += 0.0137) {
        double want = a * xq + b;
        double got = fa_table_eval(&t, xq, &hint);
        assert_true(fabs(got - want) <= 1e-14 * (fabs(want) + 1.0));
        assert_true(fabs(fa_table_slope(&t, xq, &hint) - a) <= 1e-13 * fabs(a));
    }
}

/* Held end values outside [x0, x_{n-1}], slope 0 there. */
static void test_held_ends(void **state)
{
    (void)state;
    const double x[] = {1.0, 2.0, 4.0};
    const double y[] = {10.0, 20.0, -5.0};
    fa_table t = {3, x, y};
    size_t hint = 1;
    assert_true(fa_table_eval(&t, 0.5, &hint) == 10.0);
    assert_true(fa_table_eval(&t, -1e30, &hint) == 10.0);
    assert_true(fa_table_eval(&t, 1.0, &hint) == 10.0);
    assert_true(fa_table_eval(&t, 4.0, &hint) == -5.0);
    assert_true(fa_table_eval(&t, 7.0, &hint) == -5.0);
    assert_true(fa_table_eval(&t, 1e30, NULL) == -5.0);
    assert_true(fa_table_eval(&t, -INFINITY, NULL) == 10.0);
    assert_true(fa_table_eval(&t, INFINITY, NULL) == -5.0);
    assert_true(fa_table_eval(&t, 1.5, &hint) == 15.0);
    assert_true(fa_table_eval(&t, 3.0, &hint) == 7.5);
    /* slope: pieces 10 and -12.5; 0 outside; right-continuous at the interior knot */
    assert_true(fa_table_slope(&t, 0.99, &hint) == 0.0);
    assert_true(fa_table_slope(&t, 1.0, &hint) == 10.0);
    assert_true(fa_table_slope(&t, 1.7, &hint) == 10.0);
    assert_true(fa_table_slope(&t, 2.0, &hint) == -12.5);
    assert_true(fa_table_slope(&t, 4.0, &hint) == -12.5);
    assert_true(fa_table_slope(&t, 4.01, &hint) == 0.0);
    /* bracket clamps to [0, n-2] */
    assert_int_equal(fa_bracket(x, 3, -5.0, &hint), 0);
    assert_int_equal(hint, 0);
    assert_int_equal(fa_bracket(x, 3, 5.0, &hint), 1);
    assert_int_equal(hint, 1);
    assert_int_equal(fa_bracket(x, 3, 4.0, NULL), 1);
    assert_int_equal(fa_bracket(x, 3, 2.0, NULL), 1);
    assert_int_equal(fa_bracket(x, 3, 1.999, NULL), 0);
}

/* n == 1: a constant; n == 2: one piece. */
static void test_small_tables(void **state)
{
    (void)state;
    const double x1[] = {3.0}, y1[] = {42.0};
    fa_table c = {1, x1, y1};
    size_t hint = 7; /* stale hint from another table */
    assert_true(fa_table_eval(&c, -100.0, &hint) == 42.0);
    assert_true(fa_table_eval(&c, 3.0, &hint) == 42.0);
    assert_true(fa_table_eval(&c, 1e6, NULL) == 42.0);
    assert_true(fa_table_slope(&c, 3.0, &hint) == 0.0);
    assert_int_equal(fa_bracket(x1, 1, 5.0, &hint), 0);
    assert_int_equal(hint, 0);
    /* integral of the constant from x0: 0 at or below x0, 42 (xq - 3) above */
    assert_true(fa_table_integral(&c, 2.0) == 0.0);
    assert_true(fa_table_integral(&c, 3.0) == 0.0);
    assert_true(fa_table_integral(&c, 5.5) == 42.0 * 2.5);

    const double x2[] = {0.0, 2.0}, y2[] = {1.0, 5.0};
    fa_table l = {2, x2, y2};
    hint = 99;
    assert_true(fa_table_eval(&l, 0.5, &hint) == 2.0);
    assert_int_equal(hint, 0);
    assert_true(fa_table_slope(&l, 1.0, &hint) == 2.0);
    assert_true(fa_table_integral(&l, 2.0) == 6.0);
    assert_true(fa_table_integral(&l, 3.0) == 11.0);
}

/* Slope and integral against closed forms.  y = x^2 sampled at knots: the piece slope is
 * x_i + x_{i+1}; the integral of the interpolant up to a knot x_k is sum of trapezoids, and
 * for linear data a x + b it is a (xq^2 - x0^2)/2 + b (xq - x0), then held beyond. */
static void test_slope_integral_closed_forms(void **state)
{
    (void)state;
    enum { N = 101 };
    double x[N], y[N], yl[N];
    for (int i = 0; i < N; i++) {
        x[i] = -1.0 + 0.02 * i + 0.003 * sin(1.3 * i); /* non-uniform, increasing */
        y[i] = x[i] * x[i];
        yl[i] = 2.5 * x[i] - 0.75;
    }
    fa_table q = {N, x, y}, l = {N, x, yl};
    size_t hint = 0;
    for (int i = 0; i + 1 < N; i++) {
        double mid = 0.5 * (x[i] + x[i + 1]);
        double want = x[i] + x[i + 1];
        assert_true(fabs(fa_table_slope(&q, mid, &hint) - want) <= 1e-12);
        /* value at the midpoint of a chord of x^2: mean of the ends */
        assert_true(fabs(fa_table_eval(&q, mid, &hint) - 0.5 * (y[i] + y[i + 1])) <= 4e-15);
    }
    /* linear data: exact antiderivative; tolerance 1e-13 absolute (values O(1), 100 terms) */
    const double x0 = x[0], xn = x[N - 1];
    for (double xq = x0 - 0.5; xq <= xn + 0.7; xq += 0.0123) {
        double want;
        if (xq <= x0)
            want = 0.0;
        else {
            double top = xq < xn ? xq : xn;
            want = 1.25 * (top * top - x0 * x0) - 0.75 * (top - x0);
            if (xq > xn) want += yl[N - 1] * (xq - xn);
        }
        assert_true(fabs(fa_table_integral(&l, xq) - want) <= 1e-13);
    }
    /* x^2 interpolant: int_{-1}^{x} of the chord polygon differs from x^3/3 by the sum of the
     * chord excesses h^3/6 per whole piece; at the last knot compare with that closed form. */
    double excess = 0.0;
    for (int i = 0; i + 1 < N; i++) {
        double h = x[i + 1] - x[i];
        excess += h * h * h / 6.0;
    }
    double want = (xn * xn * xn - x0 * x0 * x0) / 3.0 + excess;
    assert_true(fabs(fa_table_integral(&q, xn) - want) <= 1e-13);
    /* beyond: held value xn^2 */
    assert_true(fabs(fa_table_integral(&q, xn + 2.0) - (want + 2.0 * xn * xn)) <= 1e-13);
    assert_true(fa_table_integral(&q, x0) == 0.0);
    assert_true(fa_table_integral(&q, x0 - 3.0) == 0.0);
}

/* NaN queries do not hang and propagate; a garbage hint is tolerated. */
static void test_nan_and_bad_hint(void **state)
{
    (void)state;
    const double x[] = {0.0, 1.0, 2.0, 3.0};
    const double y[] = {0.0, 1.0, 4.0, 9.0};
    fa_table t = {4, x, y};
    size_t hint = SIZE_MAX;
    assert_true(isnan(fa_table_eval(&t, NAN, &hint)));
    assert_true(hint <= 2);
    assert_true(isnan(fa_table_slope(&t, NAN, &hint)));
    assert_true(isnan(fa_table_integral(&t, NAN)));
    hint = SIZE_MAX;
    assert_true(fa_table_eval(&t, 2.5, &hint) == 6.5);
    assert_int_equal(hint, 2);
    /* hints just past the last interval (n-1, n) with queries at and above the top */
    for (size_t h0 = 3; h0 <= 5; h0++) {
        hint = h0;
        assert_int_equal(fa_bracket(x, 4, 3.0, &hint), 2);
        assert_int_equal(hint, 2);
        hint = h0;
        assert_int_equal(fa_bracket(x, 4, 10.0, &hint), 2);
        hint = h0;
        assert_int_equal(fa_bracket(x, 4, 0.5, &hint), 0);
    }
}

/* The knots themselves return the tabulated values exactly, including the last one, where
 * interpolating the last piece would round (0.2 + 0.1 * (0.7 / 0.1) = 0.8999999999999999). */
static void test_knots_exact(void **state)
{
    (void)state;
    const double x[] = {0.0, 0.1, 0.2};
    const double y[] = {0.5, 0.2, 0.9};
    fa_table t = {3, x, y};
    for (size_t i = 0; i < 3; i++) {
        size_t hint = 0;
        assert_true(fa_table_eval(&t, x[i], &hint) == y[i]);
        assert_true(fa_table_eval(&t, x[i], NULL) == y[i]);
    }
}

/* ---------------------------------------------------------------------------------------- */
/* 10^6 levels: hunt search against the brute-force scan.                                   */
/* ---------------------------------------------------------------------------------------- */

enum { BIG_N = 1000000 };

typedef struct {
    double *x, *y;
} big_table;

static int big_setup(void **state)
{
    big_table *b = calloc(1, sizeof *b);
    if (!b) return -1;
    b->x = malloc(BIG_N * sizeof *b->x);
    b->y = malloc(BIG_N * sizeof *b->y);
    if (!b->x || !b->y) return -1;
    rng_state = 12345;
    double xv = -1000.0; /* like altitude from below ground, spacings 0.01 .. 2.01 */
    for (size_t i = 0; i < BIG_N; i++) {
        b->x[i] = xv;
        b->y[i] = 30.0 * sin(1e-3 * xv) + 5.0 * (rng_unit() - 0.5);
        xv += 0.01 + 2.0 * rng_unit();
    }
    *state = b;
    return 0;
}

static int big_teardown(void **state)
{
    big_table *b = *state;
    if (b) {
        free(b->x);
        free(b->y);
        free(b);
    }
    return 0;
}

/* Ascending sweep from below the table to above it, with steps from a fraction of a spacing
 * to a few hundred spacings, hitting every knot exactly on the way: the reference is the
 * linear scan (advanced monotonically, which is the brute-force scan for sorted queries). */
static void test_big_ascending_sweep(void **state)
{
    big_table *b = *state;
    const double *x = b->x, *y = b->y;
    fa_table t = {BIG_N, x, y};
    size_t hint = 0, ref = 0, knot = 0, mismatches = 0, count = 0;
    rng_state = 777;
    double xq = x[0] - 50.0;
    double xend = x[BIG_N - 1] + 50.0;
    while (xq <= xend) {
        while (ref + 2 < BIG_N && x[ref + 1] <= xq) ref++;
        size_t i = fa_bracket(x, BIG_N, xq, &hint);
        double v = fa_table_eval(&t, xq, &hint);
        if (i != ref || hint != ref || v != ref_value(x, y, BIG_N, ref, xq)) {
            if (mismatches++ < 5)
                print_error("sweep xq = %.17g: bracket %zu, hint %zu, reference %zu\n", xq, i,
                            hint, ref);
        }
        count++;
        /* next query: the next knot, or a random step (mostly small, sometimes a big jump) */
        double u = rng_unit();
        while (knot < BIG_N && x[knot] <= xq) knot++;
        if (u < 0.4 && knot < BIG_N)
            xq = x[knot];
        else if (u < 0.99)
            xq += 1.0 * rng_unit();
        else
            xq += 300.0 * rng_unit();
    }
    assert_true(count > 300000);
    assert_int_equal(mismatches, 0);
}

/* Descending sweep from above the table to below it hitting every knot exactly (the
 * downward neighbour and gallop cases, where x[lo] == xq must stop the gallop). */
static void test_big_descending_sweep(void **state)
{
    big_table *b = *state;
    const double *x = b->x, *y = b->y;
    fa_table t = {BIG_N, x, y};
    size_t hint = BIG_N - 2, mismatches = 0, count = 0;
    size_t ref = BIG_N - 2;
    rng_state = 999;
    size_t knot = BIG_N; /* x[knot] is the next knot strictly below xq */
    double xq = x[BIG_N - 1] + 50.0;
    while (xq >= x[0] - 50.0) {
        while (ref > 0 && x[ref] > xq) ref--;
        size_t i = fa_bracket(x, BIG_N, xq, &hint);
        double v = fa_table_eval(&t, xq, &hint);
        if (i != ref || hint != ref || v != ref_value(x, y, BIG_N, ref, xq)) {
            if (mismatches++ < 5)
                print_error("down sweep xq = %.17g: bracket %zu, reference %zu\n", xq, i, ref);
        }
        count++;
        while (knot > 0 && x[knot - 1] >= xq) knot--;
        double u = rng_unit();
        if (u < 0.4 && knot > 0)
            xq = x[knot - 1];
        else if (u < 0.97)
            xq -= 1.0 * rng_unit();
        else
            xq = knot > 40 ? x[knot - 1 - (size_t)(rng_unit() * 40.0)] : xq - 30.0;
    }
    assert_true(count > 300000);
    assert_int_equal(mismatches, 0);
}

typedef struct {
    double xq;
    size_t order;
} query;

static int cmp_query(const void *a, const void *b)
{
    double d = ((const query *)a)->xq - ((const query *)b)->xq;
    return (d > 0) - (d < 0);
}

/* Random queries (each far from the last: hint misses, gallops both ways), some exactly on
 * knots and some outside the table.  Reference: the brute-force scan over the queries in
 * sorted order; the function under test sees them in random order with one running hint. */
static void test_big_random(void **state)
{
    big_table *b = *state;
    const double *x = b->x, *y = b->y;
    fa_table t = {BIG_N, x, y};
    enum { Q = 200000 };
    query *q = malloc(Q * sizeof *q);
    size_t *want = malloc(Q * sizeof *want);
    assert_non_null(q);
    assert_non_null(want);
    rng_state = 4242;
    const double lo = x[0] - 100.0, span = x[BIG_N - 1] - x[0] + 200.0;
    for (size_t k = 0; k < Q; k++) {
        double u = rng_unit();
        if (u < 0.2)
            q[k].xq = x[(size_t)(rng_unit() * BIG_N)];
        else if (u < 0.25)
            q[k].xq = x[0] - 10.0 * rng_unit(); /* below */
        else if (u < 0.3)
            q[k].xq = x[BIG_N - 1] + 10.0 * rng_unit(); /* at or above the top */
        else
            q[k].xq = lo + span * rng_unit();
        q[k].order = k;
    }
    query *sorted = malloc(Q * sizeof *sorted);
    assert_non_null(sorted);
    for (size_t k = 0; k < Q; k++) sorted[k] = q[k];
    qsort(sorted, Q, sizeof *sorted, cmp_query);
    size_t ref = 0;
    for (size_t k = 0; k < Q; k++) {
        while (ref + 2 < BIG_N && x[ref + 1] <= sorted[k].xq) ref++;
        want[sorted[k].order] = ref;
    }
    /* independent spot checks of the reference itself: a full scan from the start */
    for (size_t k = 0; k < Q; k += Q / 50) assert_int_equal(want[k], scan_bracket(x, BIG_N, q[k].xq));

    size_t hint = BIG_N / 2, mismatches = 0;
    for (size_t k = 0; k < Q; k++) {
        size_t i = fa_bracket(x, BIG_N, q[k].xq, &hint);
        size_t h2 = (size_t)(rng_unit() * (BIG_N + 10.0)); /* random, sometimes out of range */
        double v = fa_table_eval(&t, q[k].xq, &h2);
        double v0 = fa_table_eval(&t, q[k].xq, NULL);
        double r = ref_value(x, y, BIG_N, want[k], q[k].xq);
        if (i != want[k] || hint != want[k] || h2 != want[k] || v != r || v0 != r) {
            if (mismatches++ < 5)
                print_error("random xq = %.17g: bracket %zu (hinted eval %zu), reference %zu\n",
                            q[k].xq, i, h2, want[k]);
        }
    }
    /* nearby re-queries around each random point: hint hit and neighbours in both directions */
    for (size_t k = 0; k < Q; k += 97) {
        size_t c = want[k];
        for (long d = -3; d <= 3; d++) {
            long jl = (long)c + d;
            if (jl < 0 || jl > (long)BIG_N - 2) continue;
            size_t j = (size_t)jl;
            double xq = 0.5 * (x[j] + x[j + 1]);
            size_t hh = c;
            if (fa_bracket(x, BIG_N, xq, &hh) != j || hh != j) mismatches++;
            hh = c; /* exactly on the knot x[j] */
            if (fa_bracket(x, BIG_N, x[j], &hh) != j || hh != j) mismatches++;
        }
    }
    free(q);
    free(sorted);
    free(want);
    assert_int_equal(mismatches, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_linear_exact),
        cmocka_unit_test(test_held_ends),
        cmocka_unit_test(test_small_tables),
        cmocka_unit_test(test_slope_integral_closed_forms),
        cmocka_unit_test(test_nan_and_bad_hint),
        cmocka_unit_test(test_knots_exact),
        cmocka_unit_test_setup_teardown(test_big_ascending_sweep, big_setup, big_teardown),
        cmocka_unit_test_setup_teardown(test_big_descending_sweep, big_setup, big_teardown),
        cmocka_unit_test_setup_teardown(test_big_random, big_setup, big_teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
