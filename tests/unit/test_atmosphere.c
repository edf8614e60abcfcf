/* fa_atmosphere against the published U.S. Standard Atmosphere 1976 tables (NOAA-S/T 76-1562,
 * Table I geometric altitude, SI; Table 4 base pressures) and the US-unit check values of
 * shared/MODEL.md section 3.1. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <math.h>
#include <stdio.h>

#include "engine/flexascent.h"

#define R0_M 6356766.0

static int rel_ok(double got, double want, double tol, const char *what, double z)
{
    double rel = fabs(got - want) / fabs(want);
    if (!(rel < tol)) {
        print_error("z = %.3f m: %s = %.9g, expected %.9g (rel. error %.3g, tol %.3g)\n", z,
                    what, got, want, rel, tol);
        return 0;
    }
    return 1;
}

/* Geometric altitude (m) of geopotential altitude H (m'): inverse of H = r0 z / (r0 + z). */
static double geometric(double hgp) { return R0_M * hgp / (R0_M - hgp); }

/* ---------------------------------------------------------------------------------------- */

typedef struct {
    double z, t, p, rho, a;
} row;

/* Table I of the 1976 standard.  Temperatures are printed to 6 significant figures and the
 * other columns to 5, so the rounding alone is up to 0.5 unit in the 5th figure, i.e. at most
 * 5e-5 relative (mantissa >= 1); a tolerance of 1e-4 allows that plus a little.  It catches
 * a wrong geopotential radius, gamma or altitude conversion; a slightly wrong R (287.05) is
 * caught by the tighter Table 4 and check-value tests below.
 * Kinetic temperature from 80 km up is T = T_M M/M0 (Table 8): at 84 km T_M = 190.841 K and
 * M/M0 = 0.999786 give T = 190.800 K; at 85 km 188.893 K x 0.999694 = 188.835 K; at 86 km the
 * standard's T = 186.8673 K (T_M = 186.946).
 * Reporting T_M instead would be 2.1e-4 and 4.2e-4 off there, outside the tolerance.
 * Some reproductions of the table print p(80 km) = 1.0524 Pa; 1.0525 is the value consistent
 * with the printed density 1.8458e-5 and T 198.639 K; either is inside 1e-4. */
static const row TABLE_I[] = {
    /* z m     T K      p Pa        rho kg/m^3    a m/s */
    {0.0, 288.150, 1.01325e5, 1.2250, 340.29},
    {1000.0, 281.651, 8.9876e4, 1.1117, 336.43},
    {5000.0, 255.676, 5.4048e4, 7.3643e-1, 320.55},
    {11000.0, 216.774, 2.2700e4, 3.6480e-1, 295.15},
    {15000.0, 216.650, 1.2112e4, 1.9476e-1, 295.07},
    {20000.0, 216.650, 5.5293e3, 8.8910e-2, 295.07},
    {25000.0, 221.552, 2.5492e3, 4.0084e-2, 298.39},
    {32000.0, 228.490, 8.8906e2, 1.3555e-2, 303.02},
    {40000.0, 250.350, 2.8714e2, 3.9957e-3, 317.19},
    {46000.0, 266.925, 1.3134e2, 1.7141e-3, 327.52},
    {50000.0, 270.650, 7.9779e1, 1.0269e-3, 329.80},
    {60000.0, 247.021, 2.1959e1, 3.0968e-4, 315.07},
    {69000.0, 222.325, 6.0736e0, 9.5170e-5, 298.91},
    {73000.0, 212.308, 3.2802e0, 5.3824e-5, 292.10},
    {80000.0, 198.639, 1.0525e0, 1.8458e-5, 282.54},
    {84000.0, 190.800, 5.3105e-1, 9.6940e-6, 276.94},
    {85000.0, 188.835, 4.4568e-1, 8.2195e-6, 275.52},
    {86000.0, 186.87, 3.7338e-1, 6.9580e-6, 274.10},
};
#define TABLE_TOL 1e-4

static void test_published_table_si(void **state)
{
    (void)state;
    int ok = 1;
    for (size_t i = 0; i < sizeof TABLE_I / sizeof TABLE_I[0]; i++) {
        const row *r = &TABLE_I[i];
        fa_atmos a;
        int st = fa_atmosphere(r->z, FA_UNITS_SI, &a);
        if (st != FA_OK) {
            print_error("z = %.0f m: status %d, expected FA_OK\n", r->z, st);
            ok = 0;
        }
        ok &= rel_ok(a.temperature, r->t, TABLE_TOL, "T", r->z);
        ok &= rel_ok(a.pressure, r->p, TABLE_TOL, "p", r->z);
        ok &= rel_ok(a.density, r->rho, TABLE_TOL, "rho", r->z);
        ok &= rel_ok(a.speed_of_sound, r->a, TABLE_TOL, "a", r->z);
    }
    assert_true(ok);
}

/* Table 4 of the standard: base pressures of the layers, printed to 7 significant figures
 * (rounding <= 5e-7 relative; tolerance 1e-6).  Evaluated at the geometric altitude of each
 * geopotential base. */
static void test_layer_base_pressures(void **state)
{
    (void)state;
    static const double hb[] = {0, 11000, 20000, 32000, 47000, 51000, 71000, 84852};
    static const double pb[] = {101325.0, 22632.06,  5474.889,  868.0187,
                                110.9063, 66.93887, 3.956420, 0.3733836};
    static const double tb[] = {288.15, 216.65, 216.65, 228.65, 270.65, 270.65, 214.65, 186.946};
    int ok = 1;
    for (size_t i = 0; i < 8; i++) {
        double z = geometric(hb[i]);
        fa_atmos a;
        assert_int_equal(fa_atmosphere(z, FA_UNITS_SI, &a), FA_OK);
        ok &= rel_ok(a.pressure, pb[i], 1e-6, "p_b", z);
        /* T_M at the base: a = sqrt(1.4 R T_M) isolates it from the M/M0 correction */
        double tm = a.speed_of_sound * a.speed_of_sound / (1.4 * 8314.32 / 28.9644);
        ok &= rel_ok(tm, tb[i], 1e-12, "T_M", z);
    }
    assert_true(ok);
}

/* MODEL.md section 3.1 check values in US units (input ft; psf, slug/ft^3, ft/s).  They are
 * printed to a fixed number of decimals; the exact value lies within half a unit of the last
 * printed digit, and 0.6 unit allows for exact ties (973.2750 psf at 20 000 ft). */
static void test_model_check_values_us(void **state)
{
    (void)state;
    static const struct {
        double h, p, p_unit, rho, rho_unit, a, a_unit;
    } cv[] = {
        {0.0, 2116.22, 1e-2, 2.37689e-3, 1e-8, 1116.45, 1e-2},
        {20000.0, 973.27, 1e-2, 1.26726e-3, 1e-8, 1036.93, 1e-2},
        {40000.0, 393.13, 1e-2, 5.87277e-4, 1e-9, 968.08, 1e-2},
        {60000.0, 151.03, 1e-2, 2.25613e-4, 1e-9, 968.08, 1e-2},
    };
    int ok = 1;
    for (size_t i = 0; i < sizeof cv / sizeof cv[0]; i++) {
        fa_atmos a;
        assert_int_equal(fa_atmosphere(cv[i].h, FA_UNITS_US, &a), FA_OK);
        if (fabs(a.pressure - cv[i].p) > 0.6 * cv[i].p_unit ||
            fabs(a.density - cv[i].rho) > 0.6 * cv[i].rho_unit ||
            fabs(a.speed_of_sound - cv[i].a) > 0.6 * cv[i].a_unit) {
            print_error("h = %.0f ft: p %.6f (%.2f), rho %.9g (%.6g), a %.5f (%.2f)\n", cv[i].h,
                        a.pressure, cv[i].p, a.density, cv[i].rho, a.speed_of_sound, cv[i].a);
            ok = 0;
        }
    }
    assert_true(ok);
}

/* US and SI outputs are the same state: h ft = h*0.3048 m, and the exact unit factors. */
static void test_units_consistent(void **state)
{
    (void)state;
    for (double h_ft = -16000.0; h_ft <= 282000.0; h_ft += 3917.0) {
        fa_atmos us, si;
        int s1 = fa_atmosphere(h_ft, FA_UNITS_US, &us);
        int s2 = fa_atmosphere(h_ft * FA_FT, FA_UNITS_SI, &si);
        assert_int_equal(s1, s2);
        assert_true(fabs(us.temperature - si.temperature) <= 1e-12 * si.temperature);
        assert_true(fabs(us.pressure * FA_LBF / (FA_FT * FA_FT) - si.pressure) <=
                    1e-12 * si.pressure);
        assert_true(fabs(us.density * FA_SLUG / (FA_FT * FA_FT * FA_FT) - si.density) <=
                    1e-12 * si.density);
        assert_true(fabs(us.speed_of_sound * FA_FT - si.speed_of_sound) <=
                    1e-12 * si.speed_of_sound);
    }
}

/* Continuity of T and p across every layer boundary and the ends of the M/M0 table: the
 * values 0.1 um below and above differ by the smooth change over 0.2 um, dp/p = g dz/(R T)
 * ~ 3e-11 and dT/T ~ 1e-11, far below 1e-9, so any inconsistency between a base pressure or
 * temperature and the layer below it (e.g. Table 4's 7-digit base pressures, ~1e-7 off)
 * shows up as a jump. */
static void test_continuity_at_boundaries(void **state)
{
    (void)state;
    static const double hb[] = {11000, 20000, 32000, 47000, 51000, 71000, 84852};
    double zs[9];
    for (size_t i = 0; i < 7; i++) zs[i] = geometric(hb[i]);
    zs[7] = 80000.0; /* start of the M/M0 table */
    zs[8] = 86000.0; /* its end */
    const double dz = 1e-7;
    int ok = 1;
    for (size_t i = 0; i < 9; i++) {
        fa_atmos lo, hi;
        fa_atmosphere(zs[i] - dz, FA_UNITS_SI, &lo);
        fa_atmosphere(zs[i] + dz, FA_UNITS_SI, &hi);
        double jt = fabs(hi.temperature - lo.temperature) / lo.temperature;
        double jp = fabs(hi.pressure - lo.pressure) / lo.pressure;
        double jr = fabs(hi.density - lo.density) / lo.density;
        if (!(jt < 1e-9 && jp < 1e-9 && jr < 1e-9)) {
            print_error("boundary z = %.4f m: jumps T %.3g, p %.3g, rho %.3g\n", zs[i], jt, jp,
                        jr);
            ok = 0;
        }
    }
    assert_true(ok);
}

/* Monotone profile: p and rho decrease strictly with altitude from -5 to 86 km. */
static void test_monotone(void **state)
{
    (void)state;
    fa_atmos prev;
    assert_int_equal(fa_atmosphere(-5000.0, FA_UNITS_SI, &prev), FA_OK);
    for (double z = -4990.0; z <= 86000.0; z += 10.0) {
        fa_atmos a;
        assert_int_equal(fa_atmosphere(z, FA_UNITS_SI, &a), FA_OK);
        assert_true(a.pressure < prev.pressure);
        assert_true(a.density < prev.density);
        assert_true(a.temperature > 150.0 && a.temperature < 330.0);
        prev = a;
    }
}

/* Range ends: FA_OK on [-5 km, 86 km] inclusive, FA_REACHED_END outside with finite, positive
 * values that continue the boundary layers (isothermal above, hydrostatic decay). */
static void test_out_of_range(void **state)
{
    (void)state;
    fa_atmos a, top;
    assert_int_equal(fa_atmosphere(86000.0, FA_UNITS_SI, &top), FA_OK);
    assert_int_equal(fa_atmosphere(-5000.0, FA_UNITS_SI, &a), FA_OK);
    assert_int_equal(fa_atmosphere(86000.5, FA_UNITS_SI, &a), FA_REACHED_END);
    assert_int_equal(fa_atmosphere(-5000.5, FA_UNITS_SI, &a), FA_REACHED_END);
    assert_int_equal(fa_atmosphere(86000.0 / FA_FT + 1.0, FA_UNITS_US, &a), FA_REACHED_END);
    assert_int_equal(fa_atmosphere(-5000.0 / FA_FT - 1.0, FA_UNITS_US, &a), FA_REACHED_END);
    assert_int_equal(fa_atmosphere(86000.0 / FA_FT - 1.0, FA_UNITS_US, &a), FA_OK);

    static const double high[] = {86001.0, 90000.0, 100000.0, 150000.0, 500000.0, 2.0e6};
    double prev_p = top.pressure;
    for (size_t i = 0; i < sizeof high / sizeof high[0]; i++) {
        assert_int_equal(fa_atmosphere(high[i], FA_UNITS_SI, &a), FA_REACHED_END);
        assert_true(isfinite(a.temperature) && a.temperature > 0.0);
        assert_true(isfinite(a.pressure) && a.pressure > 0.0 && a.pressure < prev_p);
        assert_true(isfinite(a.density) && a.density > 0.0);
        assert_true(isfinite(a.speed_of_sound) && a.speed_of_sound > 0.0);
        /* the isothermal layer is continued: T and a as at 86 km */
        assert_true(fabs(a.temperature - top.temperature) < 1e-12 * top.temperature);
        assert_true(fabs(a.speed_of_sound - top.speed_of_sound) < 1e-12 * top.speed_of_sound);
        prev_p = a.pressure;
    }
    /* isothermal hydrostatic decay: p(z) = p(86 km) exp(-g0 (H - H86)/(R T_M)) */
    assert_int_equal(fa_atmosphere(100000.0, FA_UNITS_SI, &a), FA_REACHED_END);
    double r = 8314.32 / 28.9644, h100 = R0_M * 1e5 / (R0_M + 1e5), h86 = R0_M * 86e3 / (R0_M + 86e3);
    double want = top.pressure * exp(-9.80665 * (h100 - h86) / (r * 186.946));
    assert_true(rel_ok(a.pressure, want, 1e-12, "p(100 km)", 1e5));
    /* Lower continuation: the troposphere formula (T rises 6.5 K per km' downward) */
    static const double low[] = {-5001.0, -10000.0, -50000.0};
    double prev_low = 101325.0;
    for (size_t i = 0; i < sizeof low / sizeof low[0]; i++) {
        assert_int_equal(fa_atmosphere(low[i], FA_UNITS_SI, &a), FA_REACHED_END);
        double hgp = R0_M * low[i] / (R0_M + low[i]);
        assert_true(rel_ok(a.temperature, 288.15 - 6.5e-3 * hgp, 1e-12, "T", low[i]));
        assert_true(isfinite(a.pressure) && a.pressure > prev_low);
        assert_true(isfinite(a.density) && a.density > 0.0);
        prev_low = a.pressure;
    }
}

static void test_invalid_arguments(void **state)
{
    (void)state;
    fa_atmos a;
    assert_int_equal(fa_atmosphere(0.0, FA_UNITS_SI, NULL), FA_EINVAL);
    assert_int_equal(fa_atmosphere(NAN, FA_UNITS_SI, &a), FA_EINVAL);
    assert_true(isnan(a.pressure));
    assert_int_equal(fa_atmosphere(INFINITY, FA_UNITS_US, &a), FA_EINVAL);
    assert_int_equal(fa_atmosphere(-R0_M, FA_UNITS_SI, &a), FA_EINVAL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_published_table_si),
        cmocka_unit_test(test_layer_base_pressures),
        cmocka_unit_test(test_model_check_values_us),
        cmocka_unit_test(test_units_consistent),
        cmocka_unit_test(test_continuity_at_boundaries),
        cmocka_unit_test(test_monotone),
        cmocka_unit_test(test_out_of_range),
        cmocka_unit_test(test_invalid_arguments),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
