/* Campaign statistics and random numbers against published and closed-form values:
 * Wilson intervals (Newcombe 1998), type-7 quantiles by hand, the normal quantile, a Gumbel
 * fit on a generated sample of known parameters, splitmix64's reference outputs, and the
 * turbulence generator's spectrum, variance and correlation (Dryden closed forms). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <cmocka.h>

#include "campaign/internal.h"
#include "testutil.h"

/* Newcombe, "Two-sided confidence intervals for the single proportion: comparison of seven
 * methods", Stat. Med. 17 (1998) 857-872, Table II, method 3 (Wilson score, no continuity
 * correction), printed to 4 decimals: tolerance half a unit of the last digit. */
static void wilson_newcombe(void **st)
{
    (void)st;
    static const struct { size_t k, n; double lo, hi; } t[] = {
        {81, 263, 0.2553, 0.3662}, {15, 148, 0.0624, 0.1605},
        {0, 20, 0.0000, 0.1611}, {1, 29, 0.0061, 0.1718}};
    for (size_t i = 0; i < 4; i++) {
        double lo, hi;
        camp_wilson(t[i].k, t[i].n, 1.959963984540054, &lo, &hi);
        assert_close(lo, t[i].lo, 5e-5);
        assert_close(hi, t[i].hi, 5e-5);
    }
    double lo, hi; /* all successes: the upper end is exactly 1 */
    camp_wilson(6, 6, 1.959963984540054, &lo, &hi);
    assert_true(hi == 1.0);
    /* lower end 36/(36 + z^2) for k = n = 6: (n / (n + z^2)) */
    assert_close(lo, 6.0 / (6.0 + 1.959963984540054 * 1.959963984540054), 1e-15);
}

/* Type 7 by hand on {2, 3, 5, 7, 11}: h = 4 p. */
static void quantile_type7(void **st)
{
    (void)st;
    const double x[5] = {2, 3, 5, 7, 11};
    assert_close(camp_quantile7(x, 5, 0.0), 2, 0);
    assert_close(camp_quantile7(x, 5, 0.5), 5, 0);          /* h = 2 */
    assert_close(camp_quantile7(x, 5, 0.9), 9.4, 1e-14);    /* h = 3.6: 7 + 0.6 * 4 */
    assert_close(camp_quantile7(x, 5, 0.95), 10.2, 1e-14);  /* h = 3.8: 7 + 0.8 * 4 */
    assert_close(camp_quantile7(x, 5, 0.99865), 10.9784, 1e-13); /* h = 3.9946 */
    assert_close(camp_quantile7(x, 5, 1.0), 11, 0);
    const double one[1] = {4};
    assert_close(camp_quantile7(one, 1, 0.99), 4, 0);
}

/* Reference values from Python's statistics.NormalDist().inv_cdf (an independent
 * implementation, Wichura's AS241). */
static void normal_quantile(void **st)
{
    (void)st;
    assert_close(camp_normal_quantile(0.975), 1.9599639845400536, 1e-14);
    assert_close(camp_normal_quantile(0.99865), 2.999976992703401, 1e-13);
    assert_close(camp_normal_quantile(0.5), 0, 1e-15);
    assert_close(camp_normal_quantile(0.025), -1.9599639845400536, 1e-14);
}

/* Method-of-moments Gumbel fit of n = 20000 draws from Gumbel(mu = 100, beta = 10) (inverse
 * CDF on our generator).  Sampling standard errors: sd(beta_hat) = beta sqrt((kurt - 1) / 4n)
 * with the Gumbel kurtosis 5.4: 0.074; sd(mu_hat) <= sd(mean) + 0.5772 sd(beta_hat) =
 * 12.83 / sqrt(n) + 0.043 = 0.134.  Tolerances: 4 standard errors (a fixed seed: the test is
 * deterministic; a wrong fit, e.g. sd with n or a missing gamma, is off by more). */
static void gumbel_fit(void **st)
{
    (void)st;
    enum { N = 20000 };
    double *x = malloc(N * sizeof *x);
    assert_non_null(x);
    camp_rng r;
    camp_rng_seed(&r, 20260101);
    for (size_t i = 0; i < N; i++) {
        double u = camp_rng_uniform(&r);
        if (u == 0) u = 0x1p-53;
        x[i] = 100 - 10 * log(-log(u));
    }
    double mu, beta;
    assert_int_equal(camp_gumbel_moments(x, N, &mu, &beta), 0);
    assert_close(beta, 10, 4 * 0.074);
    assert_close(mu, 100, 4 * 0.134);
    /* the 99.865 % value mu - beta ln(-ln p) = 166.08 for the true parameters; its error is
     * dominated by 6.6 sd(beta_hat) + sd(mu_hat) */
    double q = mu - beta * log(-log(CAMP_P_DESIGN));
    assert_close(q, 100 - 10 * log(-log(CAMP_P_DESIGN)), 4 * (6.6 * 0.074 + 0.134));
    assert_int_equal(camp_gumbel_moments(x, 1, &mu, &beta), -1);
    free(x);
}

/* splitmix64 reference outputs (Vigna's splitmix64.c; also Java's SplittableRandom):
 * seed 1234567 -> 6457827717110365317, 3203168211198807973; seed 0 -> 0xe220a8397b1dcdaf. */
static void splitmix_reference(void **st)
{
    (void)st;
    uint64_t s = 1234567;
    assert_true(camp_splitmix64(&s) == 6457827717110365317ULL);
    assert_true(camp_splitmix64(&s) == 3203168211198807973ULL);
    s = 0;
    assert_true(camp_splitmix64(&s) == 0xe220a8397b1dcdafULL);
    /* the member seed depends on both values and their order */
    assert_true(camp_seed_mix(1, 2) != camp_seed_mix(2, 1));
    assert_true(camp_seed_mix(1, 2) == camp_seed_mix(1, 2));
    camp_rng r;
    camp_rng_seed(&r, 7);
    for (int i = 0; i < 1000; i++) assert_true(camp_rng_below(&r, 3) < 3);
}

/* Both spectra have unit variance: integral over 0..inf of S(x) dx = 1, by the trapezoid rule
 * in ln x over 1e-8..1e8 (200,000 points; the integrand is smooth in ln x).  The tails left
 * out hold < 1e-7 for Dryden (x/pi below, 3/(pi x) above); for von Karman the upper tail
 * decays as x^(-2/3) (~3e-6 beyond 1e8) and the constant 1.339 is a rounding of
 * sqrt(pi) Gamma(5/6) / Gamma(1/3) = 1.33904 (~1e-4 in the variance): tolerance 2e-4. */
static void spectra_unit_variance(void **st)
{
    (void)st;
    for (int m = 0; m < 2; m++) {
        const int K = 200000;
        double a = log(1e-8), b = log(1e8), h = (b - a) / K, sum = 0;
        for (int i = 0; i <= K; i++) {
            double x = exp(a + i * h), f = camp_turb_spectrum((camp_turb_model)m, x) * x;
            sum += (i == 0 || i == K) ? 0.5 * f : f;
        }
        assert_close(sum * h, 1.0, m == 0 ? 1e-6 : 2e-4);
    }
}

static void turb_setup(camp_turb *t, camp_turb_model m, double spacing)
{
    memset(t, 0, sizeof *t);
    t->model = m;
    t->scale_length = 533.4; /* 1750 ft in m */
    t->sigma = 1;
    t->top = 30000;
    t->spacing = spacing;
    t->n_comp = CAMP_TURB_COMPONENTS;
    assert_int_equal(camp_turb_init(t, FA_UNITS_SI), FA_OK);
}

/* The represented variance is the Dryden spectrum integrated up to the Nyquist wavenumber,
 * exactly: (2 atan X - X / (1 + X^2)) / pi with X = L pi / spacing. */
static void turb_captured_variance(void **st)
{
    (void)st;
    camp_turb t;
    turb_setup(&t, CAMP_DRYDEN, 30);
    double X = 533.4 * FA_PI / 30;
    assert_close(t.captured, (2 * atan(X) - X / (1 + X * X)) / FA_PI, 1e-12);
    double sum = 0;
    for (size_t k = 0; k < t.n_comp; k++) sum += 0.5 * t.amp[k] * t.amp[k];
    assert_close(sum, t.captured, 1e-12);
    /* von Karman by Simpson: close to its own integral to Nyquist (~1 - 3 (1.339 X)^(-2/3)
     * ... simply below 1 and above Dryden's share, the spectrum being heavier-tailed) */
    camp_turb v;
    turb_setup(&v, CAMP_VON_KARMAN, 30);
    assert_true(v.captured < 1 && v.captured > 0.9);
}

/* The discretised correlation sum_k var_k cos(Omega_k r) against the Dryden transverse
 * correlation exp(-r/L) (1 - r/(2L)) (the Fourier pair of Phi_v): deterministic; tolerance
 * 0.02 covers the bins' width (ratio 1.07: cos varies within a bin) and the 1.7 % above
 * Nyquist. */
static void turb_correlation_closed_form(void **st)
{
    (void)st;
    camp_turb t;
    turb_setup(&t, CAMP_DRYDEN, 30);
    double L = 533.4;
    for (double r = 0; r <= 3 * L; r += L / 4) {
        double c = 0;
        for (size_t k = 0; k < t.n_comp; k++) c += 0.5 * t.amp[k] * t.amp[k] * cos(t.omega[k] * r);
        assert_close(c, exp(-r / L) * (1 - r / (2 * L)), 0.02);
    }
}

/* Ensemble of generated fields: sample covariance at lags 0, L/2, L, 2L over 40 realisations
 * of 200 km (375 L) each against the closed form.  Standard error of such an estimate ~
 * sqrt(2 L_c / (T R)) = sqrt(2 * 533 / (2e5 * 40)) = 0.012; tolerance 0.06 (4-5 standard
 * errors plus the 0.02 discretisation).  Each field must also differ by seed and repeat for
 * the same seed. */
static void turb_ensemble(void **st)
{
    (void)st;
    camp_turb t;
    turb_setup(&t, CAMP_DRYDEN, 30);
    enum { N = 6667, R = 40 }; /* 200 km every 30 m */
    double *u = malloc(N * sizeof *u), *v = malloc(N * sizeof *v), *u2 = malloc(N * sizeof *u2);
    assert_true(u && v && u2);
    const double L = 533.4;
    const size_t lags[4] = {0, 9, 18, 36}; /* 0, ~L/2, ~L, ~2L in 30 m steps */
    double cov[4] = {0, 0, 0, 0}, covv = 0;
    for (int r = 0; r < R; r++) {
        camp_turb_field(&t, camp_seed_mix(99, (uint64_t)r), 0, N, 30, 0, u, v);
        for (int l = 0; l < 4; l++) {
            double s = 0;
            for (size_t j = 0; j + lags[l] < N; j++) s += u[j] * u[j + lags[l]];
            cov[l] += s / (double)(N - lags[l]) / R;
        }
        double s = 0;
        for (size_t j = 0; j < N; j++) s += v[j] * v[j];
        covv += s / N / R;
    }
    for (int l = 0; l < 4; l++) {
        double rr = 30.0 * (double)lags[l];
        assert_close(cov[l], exp(-rr / L) * (1 - rr / (2 * L)), 0.06);
    }
    assert_close(covv, t.captured, 0.06);
    camp_turb_field(&t, 5, 0, N, 30, 0, u, v);
    camp_turb_field(&t, 5, 0, N, 30, 0, u2, v);
    assert_memory_equal(u, u2, N * sizeof *u);
    camp_turb_field(&t, 6, 0, N, 30, 0, u2, v);
    assert_true(memcmp(u, u2, N * sizeof *u) != 0);
    free(u);
    free(v);
    free(u2);
}

static int cmp_dbl(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* sigma(h) from the MIL-F-8785C table (WINDS.md §4), 1e-3 row, in US and SI units. */
static void turb_sigma_table(void **st)
{
    (void)st;
    camp_turb t;
    memset(&t, 0, sizeof t);
    t.model = CAMP_DRYDEN;
    t.scale_length = 1750;
    t.poe = 1e-3;
    t.top = 98425;
    t.spacing = 100;
    t.n_comp = 16;
    assert_int_equal(camp_turb_init(&t, FA_UNITS_US), FA_OK);
    assert_close(camp_turb_sigma(&t, 3750), 10.6, 1e-12);
    assert_close(camp_turb_sigma(&t, 2750), 10.1, 1e-12);  /* halfway 1750 .. 3750 */
    assert_close(camp_turb_sigma(&t, 100), 8.6, 1e-12);    /* held below 500 ft */
    assert_close(camp_turb_sigma(&t, 70000), 0, 1e-12);
    t.scale_length = 533.4;
    t.top = 30000;
    t.spacing = 30;
    assert_int_equal(camp_turb_init(&t, FA_UNITS_SI), FA_OK);
    assert_close(camp_turb_sigma(&t, 3750 * FA_FT), 10.6 * FA_FT, 1e-12);
    t.poe = 0.5; /* not a row of the table */
    assert_int_equal(camp_turb_init(&t, FA_UNITS_SI), FA_EINVAL);
}

static const cJSON *item(const cJSON *o, const char *k) { return cJSON_GetObjectItemCaseSensitive(o, k); }

/* The distribution blocks of a document built by hand: peaks 1..n (upper tail) and margins
 * -0.5 + i / n (lower tail: quantiles at 1 - p, Gumbel of smallest values), and the
 * availability of k GO out of n with the Wilson interval. */
static void stats_blocks(void **st)
{
    (void)st;
    enum { N = 20 };
    camp_doc *d = camp_doc_alloc(N, 1, 0);
    assert_non_null(d);
    d->n_members = N;
    d->worst = 3;
    d->bootstrap = 100;
    d->stations[0] = 42;
    d->margin = calloc(N, sizeof *d->margin);
    double peaks[N], margins[N];
    for (size_t i = 0; i < N; i++) {
        size_t j = (i * 7) % N; /* rows out of value order */
        d->rows[i].index = i;
        d->rows[i].status = FA_REACHED_END;
        d->rows[i].go = j >= 4; /* 16 GO of 20 */
        d->rows[i].body_peak = NAN;
        d->peak[i] = peaks[j] = (double)(j + 1);
        d->margin[i] = margins[j] = -0.5 + (double)j / N;
    }
    api_sb b;
    api_sb_init(&b);
    camp_stats_write(&b, d);
    assert_false(b.oom);
    cJSON *s = cJSON_Parse(b.p);
    assert_non_null(s);
    const cJSON *av = item(s, "availability");
    assert_int_equal((int)item(av, "go")->valuedouble, 16);
    double lo, hi;
    camp_wilson(16, 20, 1.959963984540054, &lo, &hi);
    assert_true(cJSON_GetArrayItem(item(av, "wilson95"), 0)->valuedouble == lo);
    const cJSON *st0 = cJSON_GetArrayItem(item(s, "stations"), 0);
    const cJSON *pk = item(st0, "peak_moment"), *mg = item(st0, "min_margin");
    assert_non_null(mg);
    qsort(peaks, N, sizeof *peaks, cmp_dbl);
    qsort(margins, N, sizeof *margins, cmp_dbl);
    static const double ps[4] = {0.5, 0.95, 0.99, 0.99865};
    for (int i = 0; i < 4; i++) {
        const cJSON *qp = cJSON_GetArrayItem(item(pk, "quantiles"), i);
        const cJSON *qm = cJSON_GetArrayItem(item(mg, "quantiles"), i);
        assert_close(item(qp, "p")->valuedouble, ps[i], 0);
        assert_close(item(qp, "value")->valuedouble, camp_quantile7(peaks, N, ps[i]), 1e-12);
        assert_close(item(qm, "p")->valuedouble, 1 - ps[i], 1e-15);
        assert_close(item(qm, "value")->valuedouble, camp_quantile7(margins, N, 1 - ps[i]), 1e-12);
    }
    /* peaks 1..20: mean 10.5, sd sqrt(35); normal value mean + z sd; Gumbel by moments */
    assert_close(item(pk, "mean")->valuedouble, 10.5, 1e-12);
    assert_close(item(pk, "sd")->valuedouble, sqrt(35.0), 1e-12);
    const cJSON *des = item(pk, "design");
    double z = camp_normal_quantile(0.99865), beta = sqrt(35.0) * sqrt(6.0) / FA_PI;
    assert_close(item(item(des, "normal"), "value")->valuedouble, 10.5 + z * sqrt(35.0), 1e-9);
    assert_close(item(item(des, "gumbel"), "beta")->valuedouble, beta, 1e-12);
    assert_close(item(item(des, "gumbel"), "value")->valuedouble,
                 10.5 - 0.57721566490153286 * beta - beta * log(-log(0.99865)), 1e-9);
    assert_string_equal(item(des, "basis")->valuestring, "gumbel"); /* n < 741 */
    /* margins: the smallest-value Gumbel is the mirror image: value below the mean */
    const cJSON *mdes = item(mg, "design");
    double mm = item(mg, "mean")->valuedouble, ms = item(mg, "sd")->valuedouble;
    assert_close(item(item(mdes, "gumbel"), "value")->valuedouble,
                 mm + 0.57721566490153286 * ms * sqrt(6.0) / FA_PI +
                     ms * sqrt(6.0) / FA_PI * log(-log(0.99865)), 1e-9);
    const cJSON *ci = item(item(mdes, "normal"), "ci95");
    double nv = item(item(mdes, "normal"), "value")->valuedouble;
    assert_true(cJSON_GetArrayItem(ci, 0)->valuedouble <= nv && nv <= cJSON_GetArrayItem(ci, 1)->valuedouble);
    /* the exceedance curve: from the most severe, P = rank / (n + 1) */
    const cJSON *ex = item(pk, "exceedance");
    assert_close(cJSON_GetArrayItem(item(ex, "value"), 0)->valuedouble, 20, 0);
    assert_close(cJSON_GetArrayItem(item(ex, "p"), 0)->valuedouble, 1.0 / 21, 1e-15);
    /* the worst three: peaks 20, 19, 18 */
    const cJSON *w = item(s, "worst");
    assert_int_equal(cJSON_GetArraySize(w), 3);
    assert_close(item(cJSON_GetArrayItem(w, 0), "peak_moment")->valuedouble, 20, 0);
    assert_close(item(cJSON_GetArrayItem(w, 2), "peak_moment")->valuedouble, 18, 0);
    cJSON_Delete(s);
    api_sb_free(&b);
    camp_doc_free(&d);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(wilson_newcombe),
        cmocka_unit_test(quantile_type7),
        cmocka_unit_test(normal_quantile),
        cmocka_unit_test(gumbel_fit),
        cmocka_unit_test(splitmix_reference),
        cmocka_unit_test(spectra_unit_variance),
        cmocka_unit_test(turb_captured_variance),
        cmocka_unit_test(turb_correlation_closed_form),
        cmocka_unit_test(turb_ensemble),
        cmocka_unit_test(turb_sigma_table),
        cmocka_unit_test(stats_blocks),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
