/* libfawind design winds (WINDS.md §4): the PRNG against its published test vectors, the
 * discrete gusts' shapes exactly, the NASA synthetic profile against its defining law, the
 * MIL-F-8785C σ table, the spectra (normalisation and the formulas written out here), and
 * turbulence realisations: average periodogram over many seeds against Φ_v, variance,
 * σ(z) scaling, reproducibility. */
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

#define FT 0.3048

/* ---- PRNG ------------------------------------------------------------------------------ */

/* splitmix64 from state 0 and xoshiro256** from state {1, 2, 3, 4}: the reference outputs of
 * the authors' C code (the first xoshiro one by hand: rotl(2*5, 7)*9 = 11520). */
static void test_rng_vectors(void **state)
{
    (void)state;
    uint64_t s = 0;
    static const uint64_t sm[4] = {0xE220A8397B1DCDAFull, 0x6E789E6AA1B965F4ull,
                                   0x06C45D188009454Full, 0xF88BB8A8724C81ECull};
    for (int i = 0; i < 4; i++) assert_true(wind_splitmix64(&s) == sm[i]);
    wind_rng r = {{1, 2, 3, 4}};
    static const uint64_t xo[4] = {11520ull, 0ull, 1509978240ull, 1215971899390074240ull};
    for (int i = 0; i < 4; i++) assert_true(wind_rng_next(&r) == xo[i]);
    /* seeding: four splitmix64 outputs of the seed */
    wind_rng_seed(&r, 0);
    for (int i = 0; i < 4; i++) assert_true(r.s[i] == sm[i]);
    /* uniform in [0, 1): mean of 10^5 within 5 standard errors (sd 1/sqrt(12)/sqrt(n)) */
    wind_rng_seed(&r, 42);
    double sum = 0, lo = 1, hi = 0;
    for (int i = 0; i < 100000; i++) {
        double u = wind_rng_uniform(&r);
        sum += u;
        lo = fmin(lo, u);
        hi = fmax(hi, u);
    }
    assert_close(sum / 100000, 0.5, 5 * 0.2887 / sqrt(100000));
    assert_true(lo >= 0 && hi < 1);
}

/* ---- gusts ----------------------------------------------------------------------------- */

static void test_gust_shape(void **state)
{
    (void)state;
    wind_gust g = {WIND_GUST_ONE_COSINE, 1000, 200, 9, 270, 0};
    wind_error err;
    assert_int_equal(wind_gust_validate(&g, &err), WIND_OK);
    /* (A/2)(1 - cos(2πs/λ)) at s = 0, λ/4, λ/2, 3λ/4, λ: 0, A/2, A, A/2, 0 (cos to 1e-15) */
    static const double s[7] = {-1, 0, 50, 100, 150, 200, 201}, want[7] = {0, 0, 4.5, 9, 4.5, 0, 0};
    for (int i = 0; i < 7; i++) assert_close(wind_gust_value(&g, 1000 + s[i]), want[i], 1e-12);
    for (double x = 0; x <= 200; x += 7.25)
        assert_close(wind_gust_value(&g, 1000 + x), 4.5 * (1 - cos(2 * M_PI * x / 200)), 1e-12);
    /* quasi-square: ramps of 25 m, flat top at A */
    wind_gust q = {WIND_GUST_QUASI_SQUARE, 1000, 200, 9, 270, 25};
    assert_int_equal(wind_gust_validate(&q, &err), WIND_OK);
    assert_close(wind_gust_value(&q, 1000 + 12.5), 4.5, 1e-12);
    assert_close(wind_gust_value(&q, 1000 + 25), 9, 1e-12);
    assert_close(wind_gust_value(&q, 1000 + 100), 9, 0);
    assert_close(wind_gust_value(&q, 1000 + 175), 9, 1e-12);
    assert_close(wind_gust_value(&q, 1000 + 187.5), 4.5, 1e-12);
    assert_close(wind_gust_value(&q, 1000 + 200), 0, 1e-12);
    for (double x = 0; x <= 25; x += 1.5) /* symmetric */
        assert_close(wind_gust_value(&q, 1000 + x), wind_gust_value(&q, 1200 - x), 1e-12);
    /* ramp = λ/2 is the 1-cosine */
    q.ramp = 100;
    for (double x = -5; x <= 205; x += 3.5)
        assert_close(wind_gust_value(&q, 1000 + x), wind_gust_value(&g, 1000 + x), 1e-12);
    q.ramp = 101;
    assert_int_equal(wind_gust_validate(&q, &err), WIND_EINVAL);
    assert_non_null(strstr(err.message, "ramp"));
    g.wavelength = 0;
    assert_int_equal(wind_gust_validate(&g, &err), WIND_EINVAL);
    assert_non_null(strstr(err.message, "wavelength"));
}

/* The gust added to a profile: exact at every level, the 1-cos between its knots within the
 * linear-interpolation bound of wind.h, blowing from its direction. */
static void test_gust_on_profile(void **state)
{
    (void)state;
    wind_profile *p = NULL, *q = NULL;
    wind_error err;
    assert_int_equal(wind_profile_new(3, &p, &err), WIND_OK);
    const double alt[3] = {0, 1030, 20000};
    for (int i = 0; i < 3; i++) {
        p->alt[i] = alt[i];
        p->u[i] = 3.0 * i;
        p->v[i] = -1.0 * i;
    }
    wind_profile_update_polar(p);
    wind_gust g = {WIND_GUST_ONE_COSINE, 1000, 120, 9, 270, 0};
    assert_int_equal(wind_profile_add_gust(p, &g, &q, &err), WIND_OK);
    assert_int_equal(wind_profile_check(q, &err), WIND_OK);
    /* 65 knots, one of them (1000 + 16·120/64 = 1030) on an existing level: merged */
    assert_int_equal(q->n, 3 + WIND_GUST_SAMPLES + 1 - 1);
    size_t hint = 0;
    for (size_t i = 0; i < q->n; i++) {
        double u, v;
        wind_profile_eval(p, q->alt[i], &hint, &u, &v);
        /* from 270: toward the east, +u */
        assert_close(q->u[i], u + wind_gust_value(&g, q->alt[i]), 1e-12);
        assert_close(q->v[i], v, 1e-12);
    }
    /* between knots: the base is linear there (one interval), the gust's 1-cos misses by at
     * most (A/2)(2π/64)²/8 */
    double bound = 0.5 * 9 * pow(2 * M_PI / WIND_GUST_SAMPLES, 2) / 8;
    for (double z = 1000; z < 1120; z += 0.9) {
        double u, v, ub, vb;
        wind_profile_eval(q, z, NULL, &u, &v);
        wind_profile_eval(p, z, NULL, &ub, &vb);
        assert_true(fabs(u - ub - wind_gust_value(&g, z)) <= bound + 1e-12);
    }
    wind_profile_free(&q);
    /* quasi-square, from the north (blowing south: -v) */
    wind_gust s = {WIND_GUST_QUASI_SQUARE, 5000, 300, -6, 0, 30};
    assert_int_equal(wind_profile_add_gust(p, &s, &q, &err), WIND_OK);
    double u, v, ub, vb;
    wind_profile_eval(q, 5150, NULL, &u, &v);
    wind_profile_eval(p, 5150, NULL, &ub, &vb);
    assert_close(v - vb, 6, 1e-9); /* a negative amplitude reverses it: +v */
    assert_close(u - ub, 0, 1e-9);
    wind_profile_free(&q);
    wind_profile_free(&p);
}

/* ---- NASA synthetic profile ------------------------------------------------------------ */

static void test_nasa(void **state)
{
    (void)state;
    wind_nasa_params n;
    wind_nasa_init(&n);
    wind_error err;
    assert_int_equal(wind_nasa_validate(&n, &err), WIND_OK);
    const double Hr = n.ref_altitude;
    /* the embedded gust peaks at H_r */
    assert_close(wind_nasa_speed(&n, Hr), 76 + 9, 1e-12);
    /* every layer of thickness Δh ending at H_r carries ΔU(Δh) = 25 (Δh/1 km)^0.7 (outside the
     * gust's ±100 m) */
    static const double dh[6] = {150, 500, 1000, 2000, 2500, 3000};
    for (int i = 0; i < 6; i++) {
        double du = (wind_nasa_speed(&n, Hr) - 9) - wind_nasa_speed(&n, Hr - dh[i]);
        assert_close(du, 25 * pow(dh[i] / 1000, 0.7), 1e-12);
    }
    assert_close(wind_nasa_speed(&n, Hr - 1000), 51, 1e-12);
    assert_close(wind_nasa_speed(&n, 4000), 0, 0); /* backed off to nothing */
    assert_close(wind_nasa_speed(&n, 14000), 76, 0); /* the flat band */
    assert_close(wind_nasa_speed(&n, 20000), 76 - 4 * 5, 1e-12);
    assert_close(wind_nasa_speed(&n, 40000), 10, 0);
    /* the profile: H_r is a level; values are the law's at every level; from 270 */
    wind_profile *p = NULL;
    assert_int_equal(wind_nasa_profile(&n, &p, &err), WIND_OK);
    assert_int_equal(wind_profile_check(p, &err), WIND_OK);
    int has_hr = 0;
    for (size_t i = 0; i < p->n; i++) {
        assert_close(p->speed[i], wind_nasa_speed(&n, p->alt[i]), 1e-9);
        assert_close(p->u[i], p->speed[i], 1e-9);
        has_hr |= p->alt[i] == Hr;
    }
    assert_true(has_hr);
    wind_stats st;
    assert_int_equal(wind_profile_stats(p, 90, &st, &err), WIND_OK);
    assert_close(st.speed.value, 85, 1e-9);
    assert_close(st.speed.alt, Hr, 0);
    wind_profile_free(&p);
    /* the sweep of H_r over the band, with an H_r off the 25 m grid */
    for (double h = 9000; h <= 15000; h += 500 + 12.5) {
        n.ref_altitude = h;
        assert_int_equal(wind_nasa_profile(&n, &p, &err), WIND_OK);
        assert_int_equal(wind_profile_check(p, &err), WIND_OK);
        assert_int_equal(wind_profile_stats(p, 0, &st, &err), WIND_OK);
        assert_close(st.speed.value, 85, 1e-9);
        assert_close(st.speed.alt, h, 0);
        wind_profile_free(&p);
    }
    wind_nasa_init(&n);
    n.shear_exponent = 0;
    assert_int_equal(wind_nasa_profile(&n, &p, &err), WIND_EINVAL);
    assert_non_null(strstr(err.message, "shear_exponent"));
    wind_nasa_init(&n);
    n.step = 0.001;
    assert_int_equal(wind_nasa_validate(&n, &err), WIND_EINVAL);
    assert_non_null(strstr(err.message, "step"));
}

/* ---- MIL-F-8785C ----------------------------------------------------------------------- */

static void test_sigma_table(void **state)
{
    (void)state;
    assert_close(wind_turb_sigma(7500 * FT, 1e-4), 15.1 * FT, 1e-12);
    assert_close(wind_turb_sigma(55000 * FT, 1e-6), 17.5 * FT, 1e-12);
    assert_close(wind_turb_sigma(35000 * FT, 1e-2), 0.4 * FT, 1e-12);
    /* linear in altitude: 10000 ft is a third of the way from 7500 to 15000 ft */
    assert_close(wind_turb_sigma(10000 * FT, 1e-3), (10.1 + (8.0 - 10.1) / 3) * FT, 1e-12);
    /* linear in log10 POE: halfway between 1e-2 and 1e-3 */
    assert_close(wind_turb_sigma(500 * FT, pow(10, -2.5)), 7.6 * FT, 1e-12);
    /* held outside 500 .. 80000 ft */
    assert_close(wind_turb_sigma(0, 1e-5), 15.6 * FT, 1e-12);
    assert_close(wind_turb_sigma(30000, 1e-5), 5.1 * FT, 1e-12);
    assert_true(isnan(wind_turb_sigma(1000, 1e-1)));
    assert_true(isnan(wind_turb_sigma(1000, 1e-7)));
    wind_turb_params p;
    wind_turb_init(&p);
    wind_error err;
    assert_int_equal(wind_turb_validate(&p, &err), WIND_OK);
    p.poe = 0.5;
    assert_int_equal(wind_turb_validate(&p, &err), WIND_EINVAL);
    assert_non_null(strstr(err.message, "poe"));
    wind_turb_init(&p);
    p.step = 1e-3;
    assert_int_equal(wind_turb_validate(&p, &err), WIND_EINVAL);
    assert_non_null(strstr(err.message, "step"));
    wind_turb_init(&p);
    assert_close(wind_turb_scale(&p), 1750 * FT, 0);
    p.model = WIND_TURB_VON_KARMAN;
    assert_close(wind_turb_scale(&p), 2500 * FT, 0);
}

/* Φ_v as WINDS.md writes it (an independent transcription). */
static double phi(wind_turb_model m, double s, double L, double w)
{
    if (m == WIND_TURB_DRYDEN)
        return s * s * (L / M_PI) * (1 + 3 * pow(L * w, 2)) / pow(1 + pow(L * w, 2), 2);
    double a = 1.339 * L * w;
    return s * s * (L / M_PI) * (1 + (8.0 / 3.0) * a * a) / pow(1 + a * a, 11.0 / 6.0);
}

/* ∫Φ dΩ = σ² (trapezoid in log Ω: exponentially convergent for these integrands; the tail
 * beyond e^60/L is < 1e-15 of σ² for the Ω^(-5/3) of von Kármán).  Dryden integrates to 1
 * exactly; von Kármán to a/1.339 = 0.999989, where a = Γ(1/3)/(√π Γ(5/6)) = 1.338985 is the
 * constant MIL-F-8785C rounds to 1.339: tolerance 1e-9 and 2e-5. */
static void test_spectra(void **state)
{
    (void)state;
    for (int m = 0; m < 2; m++) {
        double L = 300, s = 2.5, sum = 0, h = 1e-3;
        for (double x = -40; x <= 60; x += h) {
            double w = exp(x) / L;
            sum += wind_turb_spectrum((wind_turb_model)m, s, L, w) * w * h;
        }
        double a = tgamma(1.0 / 3) / (sqrt(M_PI) * tgamma(5.0 / 6));
        assert_close(sum / (s * s), m == 0 ? 1.0 : a / 1.339, 1e-9);
        assert_close(sum / (s * s), 1.0, m == 0 ? 1e-9 : 2e-5);
        for (double w = 1e-5; w < 10; w *= 1.7)
            assert_close(wind_turb_spectrum((wind_turb_model)m, s, L, w), phi((wind_turb_model)m, s, L, w),
                         1e-13 * phi((wind_turb_model)m, s, L, w));
    }
}

/* |Σ_j x_j e^{-iΩ z_j}|² at bin k of n samples (rotation recurrence: its rounding, ~n ulps,
 * is far below the statistical tolerance). */
static double dft2(const double *x, size_t n, size_t k)
{
    double c = cos(2 * M_PI * k / n), s = -sin(2 * M_PI * k / n), wr = 1, wi = 0, re = 0, im = 0;
    for (size_t j = 0; j < n; j++) {
        re += x[j] * wr;
        im += x[j] * wi;
        double t = wr * c - wi * s;
        wi = wr * s + wi * c;
        wr = t;
    }
    return re * re + im * im;
}

/* The periodic field: the periodogram P_k = (dz/(π n))|DFT_k|² has mean Φ_v(Ω_k) for each
 * component (exponentially distributed, independent across k, seeds and components).  Over a
 * band of K bins and M seeds × 2 components, Σ P / Σ Φ has relative standard deviation
 * sqrt(Σ Φ²)/Σ Φ / sqrt(2M): the tolerance is 5 of those.  The variance Σ x²/n has mean
 * Σ_k Φ(Ω_k) ΔΩ (the discrete spectrum) and relative sd sqrt(Σ S²)/Σ S / sqrt(2M). */
static void test_turbulence_spectrum(void **state)
{
    (void)state;
    enum { N = 4096, M = 100, K = 16 };
    const double dz = 5;
    static const size_t band[5] = {1, 6, 24, 90, 400};
    double *u = malloc(N * sizeof *u), *v = malloc(N * sizeof *v);
    assert_non_null(u);
    assert_non_null(v);
    for (int m = 0; m < 2; m++) {
        wind_turb_params p;
        wind_turb_init(&p);
        p.model = (wind_turb_model)m;
        double L = wind_turb_scale(&p), dw = 2 * M_PI / (N * dz);
        double got[5] = {0}, var = 0;
        for (int seed = 1; seed <= M; seed++) {
            p.seed = (uint64_t)seed * 7919;
            wind_error err;
            assert_int_equal(wind_turb_field(&p, N, dz, u, v, &err), WIND_OK);
            for (int b = 0; b < 5; b++)
                for (size_t k = band[b]; k < band[b] + K; k++)
                    got[b] += (dz / (M_PI * N)) * (dft2(u, N, k) + dft2(v, N, k));
            for (size_t j = 0; j < N; j++) var += (u[j] * u[j] + v[j] * v[j]) / N;
        }
        for (int b = 0; b < 5; b++) {
            double sp = 0, sp2 = 0;
            for (size_t k = band[b]; k < band[b] + K; k++) {
                double f = phi(p.model, 1, L, k * dw);
                sp += f;
                sp2 += f * f;
            }
            double ratio = got[b] / (2.0 * M * sp), tol = 5 * sqrt(sp2) / sp / sqrt(2.0 * M);
            if (fabs(ratio - 1) > tol)
                fail_msg("model %d band %zu: periodogram / Φ = %.4f, tolerance %.4f", m, band[b],
                         ratio, tol);
        }
        double s = 0, s2 = 0;
        for (size_t k = 1; k < N / 2; k++) {
            double f = phi(p.model, 1, L, k * dw) * dw;
            s += f;
            s2 += f * f;
        }
        assert_close(var / (2.0 * M), s, 5 * sqrt(s2) / sqrt(2.0 * M));
    }
    free(u);
    free(v);
}

/* The realisation along altitude: variance σ² less the discrete-grid losses (below the first
 * wavenumber, at most L/(N dz) <= 1/WIND_TURB_MIN_PERIODS of σ²; above Nyquist, worked out
 * here from the test's own Φ), within 5 standard errors of the mean over seeds; σ(z) scales
 * the same unit field exactly; a seed gives the same realisation every time. */
static void test_turbulence_profile(void **state)
{
    (void)state;
    enum { M = 40 };
    for (int m = 0; m < 2; m++) {
        wind_turb_params p;
        wind_turb_init(&p);
        p.model = (wind_turb_model)m;
        p.sigma = 2.0;
        p.top = 20000;
        double L = wind_turb_scale(&p), nyq = M_PI / p.step, tail = 0, h = 1e-3;
        for (double x = log(nyq * L); x <= 60; x += h) tail += phi(p.model, 1, L, exp(x) / L) * exp(x) / L * h;
        double expect = 4.0 * (1 - tail), lo_loss = 4.0 / WIND_TURB_MIN_PERIODS;
        double mean = 0, m2 = 0;
        for (int seed = 1; seed <= M; seed++) {
            p.seed = (uint64_t)seed;
            wind_profile *q = NULL;
            wind_error err;
            assert_int_equal(wind_turbulence(&p, &q, &err), WIND_OK);
            assert_int_equal(q->n, 4001);
            assert_close(q->alt[q->n - 1], 20000, 0);
            for (int c = 0; c < 2; c++) {
                double sv = 0;
                for (size_t i = 0; i < q->n; i++) sv += pow(c ? q->v[i] : q->u[i], 2) / q->n;
                mean += sv;
                m2 += sv * sv;
            }
            wind_profile_free(&q);
        }
        mean /= 2 * M;
        double sd = sqrt(fmax(m2 / (2 * M) - mean * mean, 0));
        double tol = 5 * sd / sqrt(2.0 * M) + lo_loss;
        if (fabs(mean - expect) > tol)
            fail_msg("model %d: mean variance %.4f, expected %.4f within %.4f", m, mean, expect, tol);
        assert_true(tail < (m == 0 ? 0.004 : 0.015)); /* the losses are what docs/wind.md says */
    }
    /* σ(z) from the table scales the unit field exactly; one seed, one realisation */
    wind_turb_params a, b;
    wind_turb_init(&a);
    a.top = 12000;
    a.seed = 99;
    b = a;
    b.sigma = 1.0;
    wind_profile *pa = NULL, *pb = NULL, *pc = NULL;
    wind_error err;
    assert_int_equal(wind_turbulence(&a, &pa, &err), WIND_OK);
    assert_int_equal(wind_turbulence(&b, &pb, &err), WIND_OK);
    assert_int_equal(wind_turbulence(&a, &pc, &err), WIND_OK);
    for (size_t i = 0; i < pa->n; i++) {
        double s = wind_turb_sigma(pa->alt[i], 1e-3);
        assert_close(pa->u[i], s * pb->u[i], 1e-12);
        assert_close(pa->v[i], s * pb->v[i], 1e-12);
        assert_true(pa->u[i] == pc->u[i] && pa->v[i] == pc->v[i]);
    }
    b.seed = 100;
    wind_profile_free(&pb);
    assert_int_equal(wind_turbulence(&b, &pb, &err), WIND_OK);
    assert_true(pb->u[10] != pa->u[10] / wind_turb_sigma(pa->alt[10], 1e-3));
    /* added to a profile: base + turbulence at every level */
    wind_profile *base = NULL, *sum = NULL;
    assert_int_equal(wind_profile_new(2, &base, &err), WIND_OK);
    base->alt[0] = 0;
    base->alt[1] = 12000;
    base->u[0] = 5;
    base->u[1] = 29;
    wind_profile_update_polar(base);
    assert_int_equal(wind_profile_add_turbulence(base, &a, &sum, &err), WIND_OK);
    for (size_t i = 0; i < sum->n; i++) {
        assert_close(sum->u[i], 5 + 24 * sum->alt[i] / 12000 + pa->u[i], 1e-12);
        assert_close(sum->v[i], pa->v[i], 1e-12);
    }
    wind_profile_free(&sum);
    wind_profile_free(&base);
    wind_profile_free(&pa);
    wind_profile_free(&pb);
    wind_profile_free(&pc);
    /* pinned: the first values of one realisation, so a change of PRNG, Box-Muller order or
     * FFT shows (1e-12 relative: libm's last-bit differences only) */
    double u[16], v[16];
    wind_turb_params t;
    wind_turb_init(&t);
    t.seed = 1;
    assert_int_equal(wind_turb_field(&t, 16, 5, u, v, &err), WIND_OK);
    static const double pin_u[3] = {-0.17688969100276697, -0.12581888260037222, -0.087342705435276585};
    static const double pin_v[3] = {0.016368361852519428, -0.021847050780535476, -0.33904197631720334};
    for (int i = 0; i < 3; i++) {
        assert_close(u[i], pin_u[i], 1e-12 * fabs(pin_u[i]));
        assert_close(v[i], pin_v[i], 1e-12 * fabs(pin_v[i]));
    }
    assert_int_equal(wind_turb_field(&t, 12, 5, u, v, &err), WIND_EINVAL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_rng_vectors),       cmocka_unit_test(test_gust_shape),
        cmocka_unit_test(test_gust_on_profile),   cmocka_unit_test(test_nasa),
        cmocka_unit_test(test_sigma_table),       cmocka_unit_test(test_spectra),
        cmocka_unit_test(test_turbulence_spectrum), cmocka_unit_test(test_turbulence_profile),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
