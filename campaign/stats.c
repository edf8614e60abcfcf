/* Campaign statistics (shared/LOADS.md §6): launch availability with its Wilson interval; per
 * station the distribution of the peak moment over the flown members (mean, standard
 * deviation, type-7 quantiles, fitted normal and Gumbel 99.865 % values with percentile
 * bootstrap intervals, the exceedance curve); the worst members; for profile pairs the load
 * change and its conditional allowance.  Computed from the rows in index order only, so a
 * merged document has the same statistics as the one-process run. */
#include "internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define EULER_GAMMA 0.57721566490153286061
#define Z95 1.959963984540054 /* Phi^-1(0.975) */

static const char quantile_rule[] =
    "Hyndman-Fan type 7: h = (n - 1) p, linear between the order statistics x[floor h] and "
    "x[floor h + 1] (R and NumPy default)";
static const char fit_rule[] =
    "normal: mean + z sd with z = Phi^-1(p); Gumbel (largest values; smallest values for "
    "margins) by the method of moments: beta = sd sqrt(6) / pi, mu = mean - 0.5772 beta, "
    "value = mu - beta ln(-ln p); sd with n - 1";
static const char design_rule[] =
    "design = the empirical quantile when n >= 741 (n (1 - p) >= 1: the sample reaches the "
    "99.865 % level), else the fitted Gumbel value (peaks are maxima; the normal fit is "
    "shown beside it)";

double camp_quantile7(const double *x, size_t n, double p)
{
    if (n == 0) return NAN;
    double h = (double)(n - 1) * p;
    size_t j = (size_t)floor(h);
    if (j >= n - 1) return x[n - 1];
    return x[j] + (h - (double)j) * (x[j + 1] - x[j]);
}

void camp_wilson(size_t k, size_t n, double z, double *lo, double *hi)
{
    double nn = (double)n, p = (double)k / nn, z2 = z * z;
    double den = 1 + z2 / nn;
    double centre = (p + z2 / (2 * nn)) / den;
    double half = z / den * sqrt(p * (1 - p) / nn + z2 / (4 * nn * nn));
    *lo = fmax(0, centre - half);
    *hi = fmin(1, centre + half);
    if (k == 0) *lo = 0; /* exact ends: the formula gives them to round-off */
    if (k == n) *hi = 1;
}

double camp_normal_quantile(double p)
{
    /* bisection on Phi(z) = erfc(-z / sqrt 2) / 2 over [-40, 40]: 90 halvings reach the
     * spacing of doubles near the root (deterministic, no convergence question) */
    double lo = -40, hi = 40;
    for (int i = 0; i < 90; i++) {
        double mid = 0.5 * (lo + hi);
        if (0.5 * erfc(-mid / sqrt(2.0)) < p) lo = mid;
        else hi = mid;
    }
    return 0.5 * (lo + hi);
}

static void mean_sd(const double *x, size_t n, double *mean, double *sd)
{
    double s = 0;
    for (size_t i = 0; i < n; i++) s += x[i];
    double m = s / (double)n, ss = 0;
    for (size_t i = 0; i < n; i++) ss += (x[i] - m) * (x[i] - m);
    *mean = m;
    *sd = n > 1 ? sqrt(ss / (double)(n - 1)) : NAN;
}

int camp_gumbel_moments(const double *x, size_t n, double *mu, double *beta)
{
    if (n < 2) return -1;
    double m, s;
    mean_sd(x, n, &m, &s);
    *beta = s * sqrt(6.0) / FA_PI;
    *mu = m - EULER_GAMMA * *beta;
    return 0;
}

/* Uniform index in [0, n), unbiased (the incomplete last block of 2^64 is rejected). */
static size_t rng_below(wind_rng *r, size_t n)
{
    uint64_t lim = UINT64_MAX - UINT64_MAX % (uint64_t)n, x;
    do x = wind_rng_next(r);
    while (x >= lim);
    return (size_t)(x % (uint64_t)n);
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* ---- one distribution ----------------------------------------------------------------------- */
static void key(api_sb *b, const char *k)
{
    api_sb_str(b, k);
    api_sb_putc(b, ':');
}

static void kv(api_sb *b, const char *k, double v, int comma)
{
    if (comma) api_sb_putc(b, ',');
    key(b, k);
    api_sb_num(b, v);
}

static void pair_array(api_sb *b, double lo, double hi)
{
    api_sb_putc(b, '[');
    api_sb_num(b, lo);
    api_sb_putc(b, ',');
    api_sb_num(b, hi);
    api_sb_putc(b, ']');
}

double camp_design_value(const double *x, size_t n, int *empirical)
{
    double m, s, p = CAMP_P_DESIGN;
    mean_sd(x, n, &m, &s);
    double kg = sqrt(6.0) / FA_PI * (-EULER_GAMMA - log(-log(p))); /* Gumbel: mean + kg sd */
    *empirical = n >= CAMP_EMPIRICAL_MIN_N;
    return *empirical ? camp_quantile7(x, n, p) : m + kg * s;
}

/* The distribution of x[0..n-1] (destroyed: sorted).  lower: the low tail is the design side
 * (margins): quantiles at 1 - p and the fits of smallest values, done on -x. */
static void block(api_sb *b, double *x, size_t n, int lower, uint64_t seed, size_t boot,
                  double *work)
{
    static const double ps[4] = {0.5, 0.95, 0.99, CAMP_P_DESIGN};
    double sg = lower ? -1 : 1; /* work on y = sg x so that the design tail is the upper */
    for (size_t i = 0; i < n; i++) x[i] *= sg;
    qsort(x, n, sizeof *x, cmp_double);
    api_sb_printf(b, "{\"n\":%zu", n);
    if (n == 0) {
        api_sb_putc(b, '}');
        return;
    }
    double m, s;
    mean_sd(x, n, &m, &s);
    kv(b, "mean", sg * m, 1);
    kv(b, "sd", s, 1);
    kv(b, "min", lower ? -x[n - 1] : x[0], 1);
    kv(b, "max", lower ? -x[0] : x[n - 1], 1);
    api_sb_puts(b, ",\"quantiles\":[");
    for (int i = 0; i < 4; i++) {
        api_sb_puts(b, i ? ",{\"p\":" : "{\"p\":");
        api_sb_num(b, lower ? 1 - ps[i] : ps[i]);
        kv(b, "value", sg * camp_quantile7(x, n, ps[i]), 1);
        api_sb_putc(b, '}');
    }
    api_sb_putc(b, ']');
    double p = CAMP_P_DESIGN, z = camp_normal_quantile(p);
    double kg = sqrt(6.0) / FA_PI * (-EULER_GAMMA - log(-log(p))); /* Gumbel: mean + kg sd */
    double emp = camp_quantile7(x, n, p), nv = m + z * s, gv = m + kg * s;
    double nlo = NAN, nhi = NAN, glo = NAN, ghi = NAN;
    if (n > 1 && boot > 0) {
        wind_rng r;
        wind_rng_seed(&r, seed);
        double *bn = work, *bg = work + boot, *y = work + 2 * boot;
        for (size_t k = 0; k < boot; k++) {
            for (size_t i = 0; i < n; i++) y[i] = x[rng_below(&r, n)];
            double bm, bs;
            mean_sd(y, n, &bm, &bs);
            bn[k] = bm + z * bs;
            bg[k] = bm + kg * bs;
        }
        qsort(bn, boot, sizeof *bn, cmp_double);
        qsort(bg, boot, sizeof *bg, cmp_double);
        nlo = camp_quantile7(bn, boot, 0.025);
        nhi = camp_quantile7(bn, boot, 0.975);
        glo = camp_quantile7(bg, boot, 0.025);
        ghi = camp_quantile7(bg, boot, 0.975);
    }
    double mu = NAN, beta = NAN;
    camp_gumbel_moments(x, n, &mu, &beta);
    api_sb_puts(b, ",\"design\":{\"p\":");
    api_sb_num(b, lower ? 1 - p : p);
    kv(b, "empirical", sg * emp, 1);
    api_sb_puts(b, ",\"normal\":{\"value\":");
    api_sb_num(b, sg * nv);
    api_sb_puts(b, ",\"ci95\":");
    pair_array(b, lower ? -nhi : nlo, lower ? -nlo : nhi);
    api_sb_puts(b, "},\"gumbel\":{\"value\":");
    api_sb_num(b, sg * gv);
    kv(b, "mu", sg * mu, 1);
    kv(b, "beta", beta, 1);
    api_sb_puts(b, ",\"ci95\":");
    pair_array(b, lower ? -ghi : glo, lower ? -glo : ghi);
    int emp_basis = n >= CAMP_EMPIRICAL_MIN_N;
    api_sb_puts(b, "},\"value\":");
    api_sb_num(b, sg * (emp_basis ? emp : gv));
    api_sb_printf(b, ",\"basis\":\"%s\"}", emp_basis ? "empirical" : "gumbel");
    /* exceedance: P(value beyond x) at each member's value, Weibull plotting position
     * rank / (n + 1) with rank 1 the most severe */
    api_sb_puts(b, ",\"exceedance\":{\"value\":[");
    for (size_t i = 0; i < n; i++) {
        if (i) api_sb_putc(b, ',');
        api_sb_num(b, sg * x[n - 1 - i]);
    }
    api_sb_puts(b, "],\"p\":[");
    for (size_t i = 0; i < n; i++) {
        if (i) api_sb_putc(b, ',');
        api_sb_num(b, (double)(i + 1) / (double)(n + 1));
    }
    api_sb_puts(b, "]}}");
}

/* ---- profile pairs ------------------------------------------------------------------------ */
typedef struct { long pair; int role; size_t row; } pair_ref;

static int cmp_pair(const void *a, const void *b)
{
    const pair_ref *x = a, *y = b;
    if (x->pair != y->pair) return x->pair < y->pair ? -1 : 1;
    return x->role - y->role;
}

/* Change in peak load between the two profiles of each pair, and the allowance conditional on
 * the earlier load: least squares change = a + b L1, residual quantiles (WINDS.md §5). */
static void pairs_write(api_sb *b, const camp_doc *d, double *work, size_t boot)
{
    size_t np = 0;
    for (size_t r = 0; r < d->n_rows; r++) np += d->rows[r].pair >= 0;
    if (np == 0) return;
    pair_ref *refs = malloc(np * sizeof *refs);
    size_t *first = malloc(np * sizeof *first), *second = malloc(np * sizeof *second);
    double *l1 = malloc(np * sizeof *l1), *dl = malloc(np * sizeof *dl),
           *res = malloc(np * sizeof *res);
    if (!refs || !first || !second || !l1 || !dl || !res) {
        b->oom = 1;
        goto done;
    }
    size_t k = 0;
    for (size_t r = 0; r < d->n_rows; r++)
        if (d->rows[r].pair >= 0) refs[k++] = (pair_ref){d->rows[r].pair, d->rows[r].pair_role, r};
    qsort(refs, np, sizeof *refs, cmp_pair);
    size_t n = 0; /* pairs whose two flights succeeded */
    for (size_t i = 0; i + 1 < np; i++) {
        if (refs[i].pair != refs[i + 1].pair || refs[i].role != 0 || refs[i + 1].role != 1) continue;
        const camp_row *a = &d->rows[refs[i].row], *c = &d->rows[refs[i + 1].row];
        int oka = a->status == FA_OK || a->status == FA_REACHED_END;
        int okc = c->status == FA_OK || c->status == FA_REACHED_END;
        if (oka && okc) {
            first[n] = refs[i].row;
            second[n++] = refs[i + 1].row;
        }
        i++;
    }
    api_sb_printf(b, ",\"pairs\":{\"n\":%zu,\"method\":", n);
    api_sb_str(b, "change = peak(later) - peak(earlier) per station; conditional allowance: "
                  "least-squares change = a + b peak(earlier), allowance(p) = a + b peak + "
                  "type-7 quantile p of the residuals");
    api_sb_puts(b, ",\"stations\":[");
    for (size_t s = 0; s < d->n_st; s++) {
        size_t m = 0;
        for (size_t i = 0; i < n; i++) {
            double x1 = d->peak[first[i] * d->n_st + s], x2 = d->peak[second[i] * d->n_st + s];
            if (!isfinite(x1) || !isfinite(x2)) continue;
            l1[m] = x1;
            dl[m++] = x2 - x1;
        }
        if (s) api_sb_putc(b, ',');
        api_sb_puts(b, "{\"station\":");
        api_sb_num(b, d->stations[s]);
        /* regression before block() sorts dl */
        double a = NAN, sl = NAN, ml = 0, md = 0, sxx = 0, sxy = 0;
        for (size_t i = 0; i < m; i++) {
            ml += l1[i];
            md += dl[i];
        }
        if (m) ml /= (double)m, md /= (double)m;
        for (size_t i = 0; i < m; i++) {
            sxx += (l1[i] - ml) * (l1[i] - ml);
            sxy += (l1[i] - ml) * (dl[i] - md);
        }
        sl = m >= 2 && sxx > 0 ? sxy / sxx : 0;
        a = md - sl * ml;
        for (size_t i = 0; i < m; i++) res[i] = dl[i] - (a + sl * l1[i]);
        api_sb_puts(b, ",\"change\":");
        block(b, dl, m, 0, camp_seed_mix(camp_seed_mix(d->seed, 0x9a125), s), boot, work);
        api_sb_puts(b, ",\"conditional\":{\"intercept\":");
        api_sb_num(b, m ? a : NAN);
        kv(b, "slope", m ? sl : NAN, 1);
        kv(b, "mean_earlier", m ? ml : NAN, 1);
        qsort(res, m, sizeof *res, cmp_double);
        static const double ps[4] = {0.5, 0.95, 0.99, CAMP_P_DESIGN};
        api_sb_puts(b, ",\"residual_quantiles\":[");
        for (int i = 0; i < 4; i++) {
            api_sb_puts(b, i ? ",{\"p\":" : "{\"p\":");
            api_sb_num(b, ps[i]);
            kv(b, "value", camp_quantile7(res, m, ps[i]), 1);
            api_sb_putc(b, '}');
        }
        api_sb_puts(b, "]}}");
    }
    api_sb_puts(b, "]}");
done:
    free(refs);
    free(first);
    free(second);
    free(l1);
    free(dl);
    free(res);
}

/* ---- the statistics object ------------------------------------------------------------------ */
void camp_stats_write(api_sb *b, const camp_doc *d)
{
    size_t n = d->n_rows, go = 0, flown = 0;
    for (size_t r = 0; r < n; r++) {
        go += d->rows[r].go != 0;
        flown += d->rows[r].status == FA_OK || d->rows[r].status == FA_REACHED_END;
    }
    size_t boot = d->bootstrap;
    double *x = malloc((n ? n : 1) * sizeof *x);
    double *work = malloc((2 * boot + n + 1) * sizeof *work);
    size_t *worst = malloc((d->worst ? d->worst : 1) * sizeof *worst);
    if (!x || !work || !worst) {
        b->oom = 1;
        goto done;
    }
    api_sb_printf(b, "{\"members\":%zu,\"flown\":%zu,\"failed\":%zu", n, flown, n - flown);
    double lo = NAN, hi = NAN;
    if (n) camp_wilson(go, n, Z95, &lo, &hi);
    api_sb_printf(b, ",\"availability\":{\"go\":%zu,\"n\":%zu,\"p\":", go, n);
    api_sb_num(b, n ? (double)go / (double)n : NAN);
    api_sb_puts(b, ",\"wilson95\":");
    pair_array(b, lo, hi);
    api_sb_puts(b, ",\"rule\":\"GO = the flight succeeded and, with allowables, its verdict "
                   "is GO; Wilson score interval, z = 1.96\"}");
    api_sb_puts(b, ",\"quantile_definition\":");
    api_sb_str(b, quantile_rule);
    api_sb_puts(b, ",\"fit\":");
    api_sb_str(b, fit_rule);
    api_sb_puts(b, ",\"design_rule\":");
    api_sb_str(b, design_rule);
    api_sb_printf(b, ",\"bootstrap\":{\"resamples\":%zu,\"interval\":\"percentile: type-7 "
                     "quantiles 0.025 and 0.975 of the resampled fitted values\"}", boot);
    api_sb_puts(b, ",\"stations\":[");
    for (size_t s = 0; s < d->n_st; s++) {
        size_t m = 0;
        for (size_t r = 0; r < n; r++) {
            const camp_row *w = &d->rows[r];
            double v = d->peak[r * d->n_st + s];
            if ((w->status == FA_OK || w->status == FA_REACHED_END) && isfinite(v)) x[m++] = v;
        }
        api_sb_puts(b, s ? ",{\"station\":" : "{\"station\":");
        api_sb_num(b, d->stations[s]);
        api_sb_puts(b, ",\"peak_moment\":");
        block(b, x, m, 0, camp_seed_mix(camp_seed_mix(d->seed, 0xb0075), 2 * s), boot, work);
        if (d->margin) {
            m = 0;
            for (size_t r = 0; r < n; r++) {
                double v = d->margin[r * d->n_st + s];
                if (d->rows[r].status >= 0 && isfinite(v)) x[m++] = v;
            }
            api_sb_puts(b, ",\"min_margin\":");
            block(b, x, m, 1, camp_seed_mix(camp_seed_mix(d->seed, 0xb0075), 2 * s + 1), boot,
                  work);
        }
        api_sb_putc(b, '}');
    }
    api_sb_puts(b, "],\"worst\":[");
    size_t nw = camp_worst_rows(d, d->worst, worst);
    for (size_t i = 0; i < nw; i++) {
        const camp_row *w = &d->rows[worst[i]];
        int kept = 0;
        for (size_t f = 0; f < d->n_flights; f++) kept |= d->flights[f].index == w->index;
        api_sb_printf(b, "%s{\"rank\":%zu,\"index\":%zu,\"name\":", i ? "," : "", i + 1, w->index);
        api_sb_str(b, w->name ? w->name : "");
        kv(b, "azimuth", w->azimuth, 1);
        if (d->has_margins && isfinite(w->min_margin)) kv(b, "min_margin", w->min_margin, 1);
        else kv(b, "peak_moment", camp_row_severity(d, worst[i]), 1);
        kv(b, "controlling_station", w->controlling_station, 1);
        api_sb_printf(b, ",\"flight\":%s}", kept ? "true" : "false");
    }
    api_sb_puts(b, "],\"failed_members\":[");
    for (size_t r = 0, k = 0; r < n; r++)
        if (!(d->rows[r].status == FA_OK || d->rows[r].status == FA_REACHED_END))
            api_sb_printf(b, "%s%zu", k++ ? "," : "", d->rows[r].index);
    api_sb_putc(b, ']');
    pairs_write(b, d, work, boot);
    api_sb_putc(b, '}');
done:
    free(x);
    free(work);
    free(worst);
}
