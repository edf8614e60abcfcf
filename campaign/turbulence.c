/* Turbulence realisations for synthetic campaign members: a frozen field along altitude,
 * random-phase cosine sum over log-spaced wavenumbers (WINDS.md §4), Dryden or von Karman
 * transverse spectrum Phi_v for both horizontal components, independently, scaled by the
 * MIL-F-8785C sigma(h).  A small generator of the campaign's own until the wind library lands.
 *
 * Discretisation: with x = L Omega, the unit-variance spectrum S(x) is split into n bins,
 * [0, x_min] then log-spaced up to the grid's Nyquist wavenumber x_max = L pi / spacing; each
 * bin's variance (exact for Dryden, Simpson for von Karman) becomes one cosine of amplitude
 * sqrt(2 var) at the bin's geometric centre.  The variance above Nyquist (wavelengths shorter
 * than two levels, ~0.6 % for Dryden at 10 m) is not represented: `captured` says how much is. */
#include "internal.h"

#include <math.h>
#include <string.h>

#define TURB_X_MIN 1e-2 /* L Omega of the first log bin: wavelengths > 600 L are one cosine */

/* MIL-F-8785C Fig. 7 (WINDS.md §4): sigma (ft/s) by height (ft) and probability of exceedance */
static const double sig_alt_ft[12] = {500, 1750, 3750, 7500, 15000, 25000,
                                      35000, 45000, 55000, 65000, 75000, 80000};
static const struct { double poe; double sigma[12]; } sig_rows[5] = {
    {1e-2, {6.6, 6.9, 7.4, 6.7, 4.6, 2.7, 0.4, 0, 0, 0, 0, 0}},
    {1e-3, {8.6, 9.6, 10.6, 10.1, 8.0, 6.6, 5.0, 4.2, 2.7, 0, 0, 0}},
    {1e-4, {11.8, 13.0, 16.0, 15.1, 11.6, 9.7, 8.1, 8.2, 7.9, 4.9, 3.2, 2.1}},
    {1e-5, {15.6, 17.6, 23.0, 23.6, 22.1, 20.0, 16.0, 15.1, 12.1, 7.9, 6.2, 5.1}},
    {1e-6, {18.7, 21.5, 28.4, 30.2, 30.7, 31.0, 25.2, 23.1, 17.5, 10.7, 8.4, 7.2}},
};

double camp_turb_spectrum(camp_turb_model model, double x)
{
    if (model == CAMP_DRYDEN) return (1 + 3 * x * x) / (FA_PI * (1 + x * x) * (1 + x * x));
    double a = 1.339 * x;
    return (1 + (8.0 / 3.0) * a * a) / (FA_PI * pow(1 + a * a, 11.0 / 6.0));
}

/* Integral of the Dryden S from 0 to x: (2 atan x - x / (1 + x^2)) / pi. */
static double dryden_cdf(double x) { return (2 * atan(x) - x / (1 + x * x)) / FA_PI; }

static double bin_variance(camp_turb_model model, double a, double b)
{
    if (model == CAMP_DRYDEN) return dryden_cdf(b) - dryden_cdf(a);
    /* Simpson on 64 intervals in ln x (linear on the first bin): the integrand is smooth and
     * the bins are narrow (a ratio ~1.1), so the error is far below the sampling error */
    enum { K = 64 };
    double sum = 0;
    if (a <= 0) {
        double h = b / K;
        for (int i = 0; i <= K; i++) {
            double w = (i == 0 || i == K) ? 1 : (i % 2 ? 4 : 2);
            sum += w * camp_turb_spectrum(model, i * h);
        }
        return sum * h / 3;
    }
    double la = log(a), h = (log(b) - la) / K;
    for (int i = 0; i <= K; i++) {
        double w = (i == 0 || i == K) ? 1 : (i % 2 ? 4 : 2), x = exp(la + i * h);
        sum += w * camp_turb_spectrum(model, x) * x;
    }
    return sum * h / 3;
}

int camp_turb_init(camp_turb *t, fa_units units)
{
    double ft = units == FA_UNITS_SI ? FA_FT : 1; /* spec length per ft */
    t->units = units;
    if (t->n_comp < 2 || t->n_comp > CAMP_TURB_MAX_COMPONENTS || !(t->spacing > 0) ||
        !(t->top > t->spacing) || !(t->scale_length > 0))
        return FA_EINVAL;
    if (t->sigma <= 0) {
        size_t r = 0;
        while (r < 5 && sig_rows[r].poe != t->poe) r++;
        if (r == 5) return FA_EINVAL;
        t->n_sig = 12;
        for (size_t i = 0; i < 12; i++) {
            t->sig_h[i] = sig_alt_ft[i] * ft;
            t->sig_v[i] = sig_rows[r].sigma[i] * ft;
        }
    } else {
        t->n_sig = 0;
    }
    double L = t->scale_length, xmax = L * FA_PI / t->spacing;
    size_t n = t->n_comp;
    double xmin = xmax > 10 * TURB_X_MIN ? TURB_X_MIN : xmax / 10;
    double ratio = pow(xmax / xmin, 1.0 / (double)(n - 1));
    t->captured = 0;
    for (size_t k = 0; k < n; k++) {
        double a = k == 0 ? 0 : xmin * pow(ratio, (double)(k - 1));
        double b = k == n - 1 ? xmax : xmin * pow(ratio, (double)k);
        double var = bin_variance(t->model, a, b);
        t->omega[k] = (k == 0 ? b / 2 : sqrt(a * b)) / L;
        t->amp[k] = sqrt(2 * var);
        t->captured += var;
    }
    return FA_OK;
}

double camp_turb_sigma(const camp_turb *t, double h)
{
    if (t->n_sig == 0) return t->sigma;
    fa_table tab = {t->n_sig, t->sig_h, t->sig_v};
    return fa_table_eval(&tab, h, NULL);
}

void camp_turb_field(const camp_turb *t, uint64_t seed, double z0, size_t n, double dz,
                     double launch_altitude, double *u, double *v)
{
    camp_rng r;
    camp_rng_seed(&r, seed);
    memset(u, 0, n * sizeof *u);
    memset(v, 0, n * sizeof *v);
    for (size_t k = 0; k < t->n_comp; k++) {
        double w = t->omega[k], a = t->amp[k];
        double pu = 2 * FA_PI * camp_rng_uniform(&r), pv = 2 * FA_PI * camp_rng_uniform(&r);
        /* cos(w z_j + p) by rotation: exact to ~j ulp over the field (n <= 1e6 levels) */
        double cd = cos(w * dz), sd = sin(w * dz);
        double cu = cos(w * z0 + pu), su = sin(w * z0 + pu);
        double cv = cos(w * z0 + pv), sv = sin(w * z0 + pv);
        for (size_t j = 0; j < n; j++) {
            u[j] += a * cu;
            v[j] += a * cv;
            double c1 = cu * cd - su * sd;
            su = su * cd + cu * sd;
            cu = c1;
            c1 = cv * cd - sv * sd;
            sv = sv * cd + cv * sd;
            cv = c1;
        }
    }
    size_t hint = 0;
    fa_table tab = {t->n_sig, t->sig_h, t->sig_v};
    for (size_t j = 0; j < n; j++) {
        double s = t->n_sig ? fa_table_eval(&tab, z0 + (double)j * dz - launch_altitude, &hint)
                            : t->sigma;
        u[j] *= s;
        v[j] *= s;
    }
}
