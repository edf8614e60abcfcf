/* Campaign statistics and random numbers against published and closed-form values:
 * Wilson intervals (Newcombe 1998), type-7 quantiles by hand, the normal quantile, a Gumbel
 * fit on a generated sample of known parameters, the member seeds, and the distribution blocks of
 * a hand-built document.  (The turbulence is the wind library's, tested in test_wind_*.) */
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
    wind_rng r;
    wind_rng_seed(&r, 20260101);
    for (size_t i = 0; i < N; i++) {
        double u = wind_rng_uniform(&r);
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

/* Member seeds: deterministic, dependent on both values and their order. */
static void seed_mix(void **st)
{
    (void)st;
    assert_true(camp_seed_mix(1, 2) != camp_seed_mix(2, 1));
    assert_true(camp_seed_mix(1, 2) == camp_seed_mix(1, 2));
    assert_true(camp_seed_mix(1, 2) != camp_seed_mix(1, 3));
}

static int cmp_dbl(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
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
        cmocka_unit_test(seed_mix),
        cmocka_unit_test(stats_blocks),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
