/* libfawind profiles: the conventions of WINDS.md §1 (direction from u, v; headwind and
 * crosswind for an azimuth; SI and US), interpolation linear in (u, v), the height-order rule
 * (one spurious height costs one level), coverage against launch and highest altitude with
 * the three above-top policies, extension, and the statistics (peaks; shears checked against
 * a brute-force scan). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tests/unit/testutil.h"
#include "wind/wind.h"

/* Profile from polar levels (speed m/s, direction deg). */
static wind_profile *polar(size_t n, const double *alt, const double *spd, const double *dir)
{
    wind_profile *p = NULL;
    wind_error err;
    assert_int_equal(wind_profile_new(n, &p, &err), WIND_OK);
    for (size_t i = 0; i < n; i++) {
        p->alt[i] = alt[i];
        p->u[i] = -spd[i] * sin(dir[i] * M_PI / 180);
        p->v[i] = -spd[i] * cos(dir[i] * M_PI / 180);
    }
    wind_profile_update_polar(p);
    return p;
}

static wind_profile *read_csv(const char *text)
{
    wind_read_opts o;
    wind_read_opts_init(&o);
    wind_profile *p = NULL;
    wind_error err = {0};
    int rc = wind_read(text, strlen(text), &o, &p, &err);
    if (rc != WIND_OK) fail_msg("%d %s", rc, err.message);
    return p;
}

/* A wind from 270° (westerly, blowing toward the east) of 10 m/s: for a flight heading east
 * (azimuth 90) it is a 10 m/s tailwind, heading west a headwind, heading north a crosswind
 * from the left (negative), heading south one from the right (positive). */
static void test_components(void **state)
{
    (void)state;
    const double alt[2] = {0, 1000}, spd[2] = {10, 10}, dir[2] = {270, 270};
    wind_profile *p = polar(2, alt, spd, dir);
    assert_close(p->u[0], 10, 1e-12);
    assert_close(p->v[0], 0, 1e-12);
    assert_close(p->direction[0], 270, 1e-12);
    static const struct {
        double az, head, cross;
    } cases[] = {{90, -10, 0}, {270, 10, 0}, {0, 0, -10}, {180, 0, 10}, {-90, 10, 0}, {450, -10, 0}};
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        double h[2], c[2];
        wind_profile_components(p, cases[i].az, WIND_UNITS_SI, NULL, h, c);
        assert_close(h[0], cases[i].head, 1e-12);
        assert_close(c[0], cases[i].cross, 1e-12);
    }
    /* US: ft and ft/s with the exact factor */
    double a[2], h[2], c[2];
    wind_profile_components(p, 270, WIND_UNITS_US, a, h, c);
    assert_close(a[1], 1000 / 0.3048, 1e-9);
    assert_close(h[0], 10 / 0.3048, 1e-12);
    wind_profile_free(&p);
    /* W cos(dir - A), W sin(dir - A) for many directions and azimuths */
    for (int d = 0; d < 360; d += 15)
        for (int az = -180; az <= 360; az += 45) {
            const double al[2] = {0, 1}, s[2] = {7.5, 7.5}, di[2] = {d, d};
            wind_profile *q = polar(2, al, s, di);
            double hh[2], cc[2];
            wind_profile_components(q, az, WIND_UNITS_SI, NULL, hh, cc);
            assert_close(hh[0], 7.5 * cos((d - az) * M_PI / 180), 1e-12);
            assert_close(cc[0], 7.5 * sin((d - az) * M_PI / 180), 1e-12);
            assert_close(q->direction[0], (double)d, 1e-9);
            wind_profile_free(&q);
        }
}

/* Between a 10 m/s north wind and a 10 m/s south wind the midpoint is calm: linear in (u, v),
 * not in speed and direction (which would give 10 m/s from the east or west). */
static void test_interpolation(void **state)
{
    (void)state;
    const double alt[3] = {0, 1000, 3000}, spd[3] = {10, 10, 4}, dir[3] = {0, 180, 90};
    wind_profile *p = polar(3, alt, spd, dir);
    double u, v;
    size_t hint = 0;
    wind_profile_eval(p, 500, &hint, &u, &v);
    assert_close(hypot(u, v), 0, 1e-12);
    wind_profile_eval(p, 2000, &hint, &u, &v);
    assert_close(u, 0.5 * (p->u[1] + p->u[2]), 1e-12);
    assert_close(v, 0.5 * (p->v[1] + p->v[2]), 1e-12);
    wind_profile_eval(p, -50, &hint, &u, &v); /* held below */
    assert_close(v, -10, 1e-12);
    wind_profile_eval(p, 9000, &hint, &u, &v); /* held above */
    assert_close(u, -4, 1e-12);
    wind_profile_eval(p, 3000, NULL, &u, &v);
    assert_close(u, -4, 1e-12);
    wind_profile_free(&p);
}

/* The longest increasing run of heights: a spike costs one level; equal heights keep the
 * first; a dip keeps the earlier level and names it. */
static void test_height_order(void **state)
{
    (void)state;
    wind_profile *p = read_csv("altitude,headwind\n0,1\n100,2\n5000,3\n200,4\n300,5\n300,6\n290,7\n400,8\n");
    assert_int_equal(p->n, 5);
    static const double kept[5] = {0, 100, 200, 300, 400};
    for (int i = 0; i < 5; i++) assert_close(p->alt[i], kept[i], 0);
    assert_close(-p->v[3], 5, 0); /* the first 300 */
    assert_int_equal(p->qc.n_dropped, 3);
    char m[200];
    wind_drop_message(p, &p->qc.dropped[0], m, sizeof m);
    assert_int_equal(p->qc.dropped[0].line, 4);
    assert_non_null(strstr(m, "5000 m precedes 200 m (line 5)"));
    wind_drop_message(p, &p->qc.dropped[1], m, sizeof m);
    assert_int_equal(p->qc.dropped[1].reason, WIND_DROP_DUPLICATE);
    assert_non_null(strstr(m, "300 m repeats line 6"));
    wind_drop_message(p, &p->qc.dropped[2], m, sizeof m);
    assert_non_null(strstr(m, "290 m follows 300 m (line 6)"));
    wind_profile_free(&p);
    /* a descending file: the first level stays, each later one names the one before */
    p = NULL;
    wind_read_opts o;
    wind_read_opts_init(&o);
    wind_error err;
    const char *down = "altitude,headwind\n30,1\n20,1\n10,1\n";
    assert_int_equal(wind_read(down, strlen(down), &o, &p, &err), WIND_ETOOFEW);
    assert_int_equal(p->n, 1);
    assert_close(p->alt[0], 30, 0);
    wind_profile_free(&p);
}

/* The kept levels are a longest strictly increasing run: against the O(n²) dynamic
 * programme on random heights with many repeats (seeded, reproducible). */
static void test_height_order_random(void **state)
{
    (void)state;
    uint64_t seed = 12345;
    for (int trial = 0; trial < 40; trial++) {
        enum { N = 300 };
        int h[N];
        char *text = malloc(32 + N * 16);
        assert_non_null(text);
        size_t off = (size_t)sprintf(text, "altitude,headwind\n");
        for (int i = 0; i < N; i++) {
            h[i] = (int)(wind_splitmix64(&seed) % (trial % 2 ? 60 : 400)) + i / (trial % 3 + 1);
            off += (size_t)sprintf(text + off, "%d,1\n", h[i]);
        }
        int best[N], L = 0;
        for (int i = 0; i < N; i++) {
            best[i] = 1;
            for (int j = 0; j < i; j++)
                if (h[j] < h[i] && best[j] + 1 > best[i]) best[i] = best[j] + 1;
            if (best[i] > L) L = best[i];
        }
        wind_read_opts o;
        wind_read_opts_init(&o);
        wind_profile *p = NULL;
        wind_error err;
        assert_int_equal(wind_read(text, off, &o, &p, &err), WIND_OK);
        assert_int_equal(p->n, (size_t)L);
        assert_int_equal(wind_profile_check(p, &err), WIND_OK);
        assert_int_equal(p->qc.dropped_total, (size_t)(N - L));
        wind_profile_free(&p);
        free(text);
    }
}

/* Bottom and top against the flight: held below, then hold / refuse / extend above. */
static void test_coverage(void **state)
{
    (void)state;
    const double alt[3] = {100, 5000, 11000}, spd[3] = {5, 20, 40}, dir[3] = {270, 270, 270};
    wind_profile *p = polar(3, alt, spd, dir);
    wind_coverage_opts co = {10, 20000, WIND_ABOVE_HOLD, NULL};
    wind_coverage c;
    wind_error err = {0};
    assert_int_equal(wind_coverage_check(p, &co, &c, &err), WIND_OK);
    assert_close(c.held_below, 90, 0);
    assert_close(c.above_top, 9000, 0);
    assert_false(c.refused);
    assert_non_null(strstr(c.message, "starts at 100.0 m, 90.0 m above the launch altitude"));
    assert_non_null(strstr(c.message, "9000.0 m below the flight's highest altitude 20000.0 m: "
                                      "its top wind is held above it"));
    co.above = WIND_ABOVE_REFUSE;
    assert_int_equal(wind_coverage_check(p, &co, &c, &err), WIND_EREFUSED);
    assert_true(c.refused);
    assert_non_null(strstr(err.message, "refused"));
    co.above = WIND_ABOVE_EXTEND;
    assert_int_equal(wind_coverage_check(p, &co, &c, &err), WIND_EINVAL); /* no name */
    co.extension = "nasa-95";
    assert_int_equal(wind_coverage_check(p, &co, &c, &err), WIND_OK);
    assert_string_equal(c.extension, "nasa-95");
    assert_non_null(strstr(c.message, "extended with nasa-95"));
    /* fully covered: no message */
    co = (wind_coverage_opts){200, 10000, WIND_ABOVE_REFUSE, NULL};
    assert_int_equal(wind_coverage_check(p, &co, &c, &err), WIND_OK);
    assert_string_equal(c.message, "");
    assert_close(c.held_below, 0, 0);
    assert_close(c.above_top, 0, 0);

    /* the extension: the NASA profile above 11 km, linear from the measured top to its next
     * level */
    wind_nasa_params np;
    wind_nasa_init(&np);
    wind_profile *nasa = NULL, *x = NULL;
    assert_int_equal(wind_nasa_profile(&np, &nasa, &err), WIND_OK);
    assert_int_equal(wind_profile_extend(p, nasa, "nasa-95", &x, &err), WIND_OK);
    assert_string_equal(x->extended_with, "nasa-95");
    assert_close(x->extended_from, 11000, 0);
    assert_close(x->alt[2], 11000, 0);
    assert_true(x->alt[3] > 11000);
    assert_close(x->alt[x->n - 1], 30000, 0);
    assert_int_equal(wind_profile_check(x, &err), WIND_OK);
    double u, v;
    wind_profile_eval(x, 25000, NULL, &u, &v);
    assert_close(hypot(u, v), wind_nasa_speed(&np, 25000), 1e-9);
    wind_profile_free(&x);
    /* an extension that ends below the top is refused */
    np.top = 10000;
    wind_profile_free(&nasa);
    assert_int_equal(wind_nasa_profile(&np, &nasa, &err), WIND_OK);
    assert_int_equal(wind_profile_extend(p, nasa, "short", &x, &err), WIND_EINVAL);
    assert_null(x);
    wind_profile_free(&nasa);
    wind_profile_free(&p);
}

/* Brute force: the largest |V(h + d) - V(h)| (vector, or in-plane for azimuth az when
 * head) over h on a 0.5 m grid from the bottom. */
static double brute_shear(const wind_profile *p, double d, int head, double az, double *at)
{
    double best = -1, sa = sin(az * M_PI / 180), ca = cos(az * M_PI / 180);
    for (double h = p->alt[0]; h + d <= p->alt[p->n - 1]; h += 0.5) {
        double u0, v0, u1, v1;
        wind_profile_eval(p, h, NULL, &u0, &v0);
        wind_profile_eval(p, h + d, NULL, &u1, &v1);
        double s = head ? fabs(-(u1 - u0) * sa - (v1 - v0) * ca) : hypot(u1 - u0, v1 - v0);
        if (s > best) {
            best = s;
            *at = h;
        }
    }
    return best;
}

static void test_stats(void **state)
{
    (void)state;
    /* a jet of 60 m/s from 270 at 11 km, a 20 m/s jump over 50 m at 3 km, a turn at 15 km */
    const double alt[9] = {0, 2975, 3025, 6000, 11000, 12000, 15000, 15300, 20000};
    const double spd[9] = {5, 10, 30, 35, 60, 50, 20, 20, 10};
    const double dir[9] = {200, 250, 250, 260, 270, 270, 280, 100, 90};
    wind_profile *p = polar(9, alt, spd, dir);
    wind_stats s;
    wind_error err;
    assert_int_equal(wind_profile_stats(p, 90.0, &s, &err), WIND_OK);
    assert_close(s.speed.value, 60, 1e-12);
    assert_close(s.speed.alt, 11000, 0);
    /* azimuth 90: the westerly jet is a 60 m/s tailwind; the easterly at 15.3 km a headwind */
    assert_close(s.tailwind.value, -60, 1e-12);
    assert_close(s.tailwind.alt, 11000, 0);
    assert_close(s.headwind.value, 20 * cos(10 * M_PI / 180), 1e-12);
    assert_close(s.headwind.alt, 15300, 0);
    /* the crosswind peak: the largest |W sin(dir - 90)| of the levels, signed */
    double best = 0, at = 0;
    for (int i = 0; i < 9; i++) {
        double c = spd[i] * sin((dir[i] - 90) * M_PI / 180);
        if (fabs(c) > fabs(best)) {
            best = c;
            at = alt[i];
        }
    }
    assert_close(s.crosswind.value, best, 1e-12);
    assert_close(s.crosswind.alt, at, 0);
    /* The shears are maxima over every layer position.  Every breakpoint (a level, or a level
     * minus the layer) is a multiple of 0.5 m here, so the brute force on the 0.5 m grid
     * visits the maximiser and must agree to rounding (1e-9). */
    static const struct {
        double d;
        int head;
    } layers[4] = {{100, 0}, {1000, 0}, {100, 1}, {1000, 1}};
    const wind_peak *got[4] = {&s.shear_100m, &s.shear_1km, &s.head_shear_100m, &s.head_shear_1km};
    for (int k = 0; k < 4; k++) {
        double bat, b = brute_shear(p, layers[k].d, layers[k].head, 90, &bat);
        assert_close(fabs(got[k]->value), b, 1e-9);
        double u0, v0, u1, v1; /* the reported altitude carries the reported shear */
        wind_profile_eval(p, got[k]->alt, NULL, &u0, &v0);
        wind_profile_eval(p, got[k]->alt + layers[k].d, NULL, &u1, &v1);
        double at_alt = layers[k].head ? fabs(u1 - u0) : hypot(u1 - u0, v1 - v0);
        assert_close(at_alt, b, 1e-9);
    }
    /* the 280 -> 100 turn over 300 m: opposite 20 m/s vectors, 40 m/s inside one 1 km layer */
    assert_true(s.shear_1km.value >= 40 - 1e-9);
    /* in-plane, over 100 m: the 3 km jump (20 cos 160 = -18.8 m/s) plus the slopes beside it */
    assert_true(s.head_shear_100m.value < 20 * cos(160 * M_PI / 180) + 1e-9);
    assert_true(s.head_shear_100m.alt > 2900 && s.head_shear_100m.alt < 2980);
    wind_profile_free(&p);
    /* thinner than the layer */
    const double a2[2] = {0, 50}, s2[2] = {1, 2}, d2[2] = {0, 0};
    p = polar(2, a2, s2, d2);
    assert_int_equal(wind_profile_stats(p, 0, &s, &err), WIND_OK);
    assert_true(isnan(s.shear_100m.value));
    assert_close(s.speed.value, 2, 0);
    wind_profile_free(&p);
}

static void test_profile_lifetime(void **state)
{
    (void)state;
    wind_error err;
    wind_profile *p = NULL;
    assert_int_equal(wind_profile_new((size_t)WIND_MAX_LEVELS + 1, &p, &err), WIND_EINVAL);
    assert_null(p);
    assert_int_equal(wind_profile_new(0, &p, &err), WIND_OK);
    assert_int_equal(wind_profile_check(p, &err), WIND_EINVAL);
    wind_profile_free(&p);
    wind_profile_free(&p); /* NULL is fine */
    wind_profile_free(NULL);
    p = read_csv("altitude,speed,direction\n0,1,0\n10,2,90\n10,3,0\n20,4,180\n");
    wind_profile *q = NULL;
    assert_int_equal(wind_profile_copy(p, &q, &err), WIND_OK);
    assert_int_equal(q->n, p->n);
    assert_int_equal(q->qc.n_dropped, 1);
    assert_int_equal(q->qc.dropped[0].line, 4);
    assert_true(q->qc.dropped != p->qc.dropped);
    wind_profile_free(&q);
    p->alt[1] = p->alt[0];
    assert_int_equal(wind_profile_check(p, &err), WIND_EINVAL);
    assert_non_null(strstr(err.message, "does not exceed"));
    wind_profile_free(&p);
    assert_string_equal(wind_strerror(WIND_EAMBIGUOUS), "several soundings match the selection");
    assert_string_equal(wind_strerror(12345), "unknown status");
    assert_string_equal(wind_drop_code(WIND_DROP_ORDER), "order");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_components),   cmocka_unit_test(test_interpolation),
        cmocka_unit_test(test_height_order), cmocka_unit_test(test_height_order_random),
        cmocka_unit_test(test_coverage),
        cmocka_unit_test(test_stats),        cmocka_unit_test(test_profile_lifetime),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
