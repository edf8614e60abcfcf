/* Turbulence along altitude (MIL-F-8785C, WINDS.md §4): the σ table, the Dryden and von
 * Kármán transverse spectra, and frozen realisations from a seed: complex Gaussian
 * amplitudes on a periodic grid, one inverse FFT giving both horizontal components (the real
 * and imaginary parts of a circular complex process are independent, each with the
 * spectrum).  The PRNG: xoshiro256** seeded by splitmix64. */
#include "wind/internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- PRNG ------------------------------------------------------------------------------ */

uint64_t wind_splitmix64(uint64_t *state)
{
    uint64_t z = (*state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

void wind_rng_seed(wind_rng *r, uint64_t seed)
{
    for (int i = 0; i < 4; i++) r->s[i] = wind_splitmix64(&seed);
}

static uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

uint64_t wind_rng_next(wind_rng *r)
{
    uint64_t *s = r->s;
    uint64_t result = rotl(s[1] * 5, 7) * 9;
    uint64_t t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return result;
}

double wind_rng_uniform(wind_rng *r) { return (double)(wind_rng_next(r) >> 11) * 0x1.0p-53; }

/* Two independent standard normals (Box-Muller; u1 in (0, 1] so the log is finite). */
static void normal_pair(wind_rng *r, double *a, double *b)
{
    double u1 = 1.0 - wind_rng_uniform(r), u2 = wind_rng_uniform(r);
    double m = sqrt(-2.0 * log(u1)), t = 2.0 * WIND_PI * u2;
    *a = m * cos(t);
    *b = m * sin(t);
}

/* ---- MIL-F-8785C ----------------------------------------------------------------------- */

enum { NALT = 12, NPOE = 5 };
static const double tab_alt_ft[NALT] = {500,   1750,  3750,  7500,  15000, 25000,
                                        35000, 45000, 55000, 65000, 75000, 80000};
/* σ (ft/s) by probability of exceedance 1e-2 .. 1e-6 (rows) and altitude (WINDS.md §4) */
static const double tab_sigma_fps[NPOE][NALT] = {
    {6.6, 6.9, 7.4, 6.7, 4.6, 2.7, 0.4, 0, 0, 0, 0, 0},
    {8.6, 9.6, 10.6, 10.1, 8.0, 6.6, 5.0, 4.2, 2.7, 0, 0, 0},
    {11.8, 13.0, 16.0, 15.1, 11.6, 9.7, 8.1, 8.2, 7.9, 4.9, 3.2, 2.1},
    {15.6, 17.6, 23.0, 23.6, 22.1, 20.0, 16.0, 15.1, 12.1, 7.9, 6.2, 5.1},
    {18.7, 21.5, 28.4, 30.2, 30.7, 31.0, 25.2, 23.1, 17.5, 10.7, 8.4, 7.2}};

static double row_at(const double *row, double h_ft)
{
    if (h_ft <= tab_alt_ft[0]) return row[0];
    if (h_ft >= tab_alt_ft[NALT - 1]) return row[NALT - 1];
    int i = 0;
    while (h_ft > tab_alt_ft[i + 1]) i++;
    double t = (h_ft - tab_alt_ft[i]) / (tab_alt_ft[i + 1] - tab_alt_ft[i]);
    return row[i] + t * (row[i + 1] - row[i]);
}

double wind_turb_sigma(double z, double poe)
{
    /* 1e-12 relative slack: 1e-6 written as a decimal must be accepted */
    if (!(poe >= 1e-6 * (1 - 1e-12) && poe <= 1e-2 * (1 + 1e-12)) || !isfinite(z)) return NAN;
    double x = -log10(poe) - 2.0; /* 0 at 1e-2 .. 4 at 1e-6 */
    if (x < 0) x = 0;
    if (x > 4) x = 4;
    int i = (int)floor(x);
    if (i > NPOE - 2) i = NPOE - 2;
    double t = x - i, h = z / WIND_FT;
    double s = (1 - t) * row_at(tab_sigma_fps[i], h) + t * row_at(tab_sigma_fps[i + 1], h);
    return s * WIND_FT;
}

double wind_turb_spectrum(wind_turb_model model, double sigma, double L, double omega)
{
    double s2 = sigma * sigma;
    if (model == WIND_TURB_DRYDEN) {
        double x2 = (L * omega) * (L * omega);
        return s2 * (L / WIND_PI) * (1 + 3 * x2) / ((1 + x2) * (1 + x2));
    }
    double y2 = (1.339 * L * omega) * (1.339 * L * omega);
    return s2 * (L / WIND_PI) * (1 + (8.0 / 3.0) * y2) / pow(1 + y2, 11.0 / 6.0);
}

void wind_turb_init(wind_turb_params *p)
{
    p->model = WIND_TURB_DRYDEN;
    p->poe = 1e-3;
    p->sigma = 0;
    p->scale_length = 0;
    p->bottom = 0;
    p->top = 30000;
    p->step = 5;
    p->seed = 1;
}

double wind_turb_scale(const wind_turb_params *p)
{
    if (p->scale_length > 0) return p->scale_length;
    return p->model == WIND_TURB_DRYDEN ? WIND_DRYDEN_SCALE : WIND_VON_KARMAN_SCALE;
}

int wind_turb_validate(const wind_turb_params *p, wind_error *err)
{
    if (p->model != WIND_TURB_DRYDEN && p->model != WIND_TURB_VON_KARMAN)
        WL_REFUSE("model", "must be dryden or von_karman");
    if (!(p->sigma >= 0) || !isfinite(p->sigma))
        WL_REFUSE("sigma", "must be >= 0 m/s (0: the MIL-F-8785C table), got %g", p->sigma);
    if (p->sigma == 0 && isnan(wind_turb_sigma(0, p->poe)))
        WL_REFUSE("poe", "must be within 1e-6 .. 1e-2, got %g", p->poe);
    if (!(p->scale_length >= 0) || !isfinite(p->scale_length))
        WL_REFUSE("scale_length", "must be >= 0 m (0: the model's), got %g", p->scale_length);
    if (!isfinite(p->bottom) || !isfinite(p->top) || !(p->top > p->bottom))
        WL_REFUSE("top", "must exceed bottom (%g m), got %g", p->bottom, p->top);
    if (!(p->step > 0) || !isfinite(p->step)) WL_REFUSE("step", "must be > 0 m, got %g", p->step);
    double m = floor((p->top - p->bottom) / p->step + 1e-9) + 1;
    double need = fmax(m, WIND_TURB_MIN_PERIODS * wind_turb_scale(p) / p->step);
    if (m > WIND_MAX_LEVELS || need > WIND_TURB_MAX_SAMPLES)
        WL_REFUSE("step", "%g m is too fine for %g..%g m with L = %g m (at most %d levels and "
                  "%u grid samples)", p->step, p->bottom, p->top, wind_turb_scale(p),
                  WIND_MAX_LEVELS, WIND_TURB_MAX_SAMPLES);
    return WIND_OK;
}

/* In-place complex FFT of n = 2^k points, sign +1 (inverse, unnormalised) or -1. */
static void fft(double *re, double *im, size_t n, int sign)
{
    for (size_t i = 1, j = 0; i < n; i++) {
        size_t bit = n >> 1;
        for (; j & bit; bit >>= 1) j ^= bit;
        j ^= bit;
        if (i < j) {
            double t = re[i];
            re[i] = re[j];
            re[j] = t;
            t = im[i];
            im[i] = im[j];
            im[j] = t;
        }
    }
    for (size_t len = 2; len <= n; len <<= 1) {
        size_t h = len / 2;
        for (size_t k = 0; k < h; k++) {
            double a = sign * 2.0 * WIND_PI * (double)k / (double)len;
            double wr = cos(a), wi = sin(a);
            for (size_t i = k; i < n; i += len) {
                size_t j = i + h;
                double xr = re[j] * wr - im[j] * wi, xi = re[j] * wi + im[j] * wr;
                re[j] = re[i] - xr;
                im[j] = im[i] - xi;
                re[i] += xr;
                im[i] += xi;
            }
        }
    }
}

int wind_turb_field(const wind_turb_params *p, size_t n, double dz, double *u, double *v,
                    wind_error *err)
{
    if (n < 4 || n > WIND_TURB_MAX_SAMPLES || (n & (n - 1)))
        WL_REFUSE("n", "must be a power of two in 4 .. %u, got %zu", WIND_TURB_MAX_SAMPLES, n);
    if (!(dz > 0) || !isfinite(dz)) WL_REFUSE("dz", "must be > 0 m, got %g", dz);
    if (p->model != WIND_TURB_DRYDEN && p->model != WIND_TURB_VON_KARMAN)
        WL_REFUSE("model", "must be dryden or von_karman");
    double L = wind_turb_scale(p), dw = 2.0 * WIND_PI / ((double)n * dz);
    wind_rng r;
    wind_rng_seed(&r, p->seed);
    /* C_k = sqrt(S_k / 2) (a + i b) for 0 < k < n, k != n/2, S_k = Φ_v(Ω_|k|) ΔΩ; then
     * y = Σ C_k e^{+i Ω_k z} has Re and Im independent, each of variance Σ S_k. */
    u[0] = v[0] = u[n / 2] = v[n / 2] = 0;
    for (size_t k = 1; k < n; k++) {
        if (k == n / 2) continue;
        size_t kk = k < n / 2 ? k : n - k;
        double a, b, amp = sqrt(0.5 * wind_turb_spectrum(p->model, 1.0, L, (double)kk * dw) * dw);
        normal_pair(&r, &a, &b);
        u[k] = amp * a;
        v[k] = amp * b;
    }
    fft(u, v, n, +1);
    return WIND_OK;
}

static int make(const wind_profile *base, const wind_turb_params *p, wind_profile **out,
                wind_error *err)
{
    *out = NULL;
    int rc = wind_turb_validate(p, err);
    if (rc) return rc;
    if (base && base->n < 1) WL_REFUSE("profile", "needs at least one level");
    size_t m = (size_t)floor((p->top - p->bottom) / p->step + 1e-9) + 1;
    double need = fmax((double)m, WIND_TURB_MIN_PERIODS * wind_turb_scale(p) / p->step);
    size_t n = 4;
    while ((double)n < need) n <<= 1;
    double *re = malloc(n * sizeof *re), *im = malloc(n * sizeof *im);
    wind_profile *q = NULL;
    if (!re || !im) {
        rc = WIND_ENOMEM;
        wl_set_error(err, rc, 0, "out of memory for %zu turbulence samples", n);
        goto fail;
    }
    if ((rc = wind_turb_field(p, n, p->step, re, im, err)) != WIND_OK) goto fail;
    if ((rc = wind_profile_new(m, &q, err)) != WIND_OK) goto fail;
    if (base) {
        wl_copy_meta(q, base);
        if (wl_qc_copy(&q->qc, &base->qc) != WIND_OK) {
            rc = WIND_ENOMEM;
            wl_set_error(err, rc, 0, "out of memory");
            goto fail;
        }
    }
    size_t hint = 0;
    for (size_t j = 0; j < m; j++) {
        double z = p->bottom + (double)j * p->step, s = p->sigma > 0 ? p->sigma
                                                                      : wind_turb_sigma(z, p->poe);
        double u0 = 0, v0 = 0;
        if (base) wind_profile_eval(base, z, &hint, &u0, &v0);
        q->alt[j] = z;
        q->line[j] = 0;
        q->u[j] = u0 + s * re[j];
        q->v[j] = v0 + s * im[j];
    }
    wind_profile_update_polar(q);
    free(re);
    free(im);
    *out = q;
    return WIND_OK;
fail:
    free(re);
    free(im);
    wind_profile_free(&q);
    return rc;
}

int wind_turbulence(const wind_turb_params *p, wind_profile **out, wind_error *err)
{
    return make(NULL, p, out, err);
}

int wind_profile_add_turbulence(const wind_profile *base, const wind_turb_params *p,
                                wind_profile **out, wind_error *err)
{
    if (!base) {
        *out = NULL;
        WL_REFUSE("profile", "needs a base profile");
    }
    return make(base, p, out, err);
}
