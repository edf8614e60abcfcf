/* Design winds of WINDS.md §4 that are deterministic: the NASA synthetic scalar profile and
 * the discrete gusts (1-cosine, quasi-square) added to any profile. */
#include "wind/internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void wind_nasa_init(wind_nasa_params *p)
{
    p->ref_altitude = 12000.0;
    p->ref_speed = 76.0;
    p->band_bottom = 9000.0;
    p->band_top = 15000.0;
    p->surface_speed = 10.0;
    p->decay = 4.0;
    p->floor_speed = 10.0;
    p->shear_1km = 25.0;
    p->shear_exponent = 0.7;
    p->gust_amplitude = 9.0;
    p->gust_wavelength = 200.0;
    p->direction = 270.0;
    p->bottom = 0.0;
    p->top = 30000.0;
    p->step = WIND_DESIGN_STEP;
}


/* Levels of bottom:step:top, or 0 when too many. */
static size_t grid_count(double bottom, double top, double step)
{
    double k = floor((top - bottom) / step + 1e-9);
    return k + 1 > (double)WIND_MAX_LEVELS ? 0 : (size_t)k + 1;
}

int wind_nasa_validate(const wind_nasa_params *p, wind_error *err)
{
    const struct {
        const char *name;
        double v;
    } nonneg[] = {{"ref_speed", p->ref_speed},         {"surface_speed", p->surface_speed},
                  {"decay", p->decay},                 {"floor_speed", p->floor_speed},
                  {"shear_1km", p->shear_1km},         {"gust_amplitude", p->gust_amplitude},
                  {"band_bottom", p->band_bottom},     {"ref_altitude", p->ref_altitude}};
    for (size_t i = 0; i < sizeof nonneg / sizeof *nonneg; i++)
        if (!(nonneg[i].v >= 0) || !isfinite(nonneg[i].v))
            WL_REFUSE(nonneg[i].name, "must be finite and >= 0, got %g", nonneg[i].v);
    if (!isfinite(p->band_top) || p->band_top < p->band_bottom)
        WL_REFUSE("band_top", "must be >= band_bottom (%g m), got %g", p->band_bottom, p->band_top);
    if (!(p->shear_exponent > 0 && p->shear_exponent <= 2))
        WL_REFUSE("shear_exponent", "must be in (0, 2], got %g", p->shear_exponent);
    if (!(p->gust_wavelength > 0) || !isfinite(p->gust_wavelength))
        WL_REFUSE("gust_wavelength", "must be > 0 m, got %g", p->gust_wavelength);
    if (!isfinite(p->direction)) WL_REFUSE("direction", "must be finite");
    if (!isfinite(p->bottom) || !isfinite(p->top) || !(p->top > p->bottom))
        WL_REFUSE("top", "must exceed bottom (%g m), got %g", p->bottom, p->top);
    if (!(p->step > 0) || !isfinite(p->step)) WL_REFUSE("step", "must be > 0 m, got %g", p->step);
    if (!grid_count(p->bottom, p->top, p->step))
        WL_REFUSE("step", "%g m gives more than %d levels over %g..%g m", p->step, WIND_MAX_LEVELS,
               p->bottom, p->top);
    return WIND_OK;
}

static double envelope(const wind_nasa_params *p, double h)
{
    if (h < p->band_bottom) {
        double t = p->band_bottom > 0 ? fmax(h, 0.0) / p->band_bottom : 1.0;
        return p->surface_speed + (p->ref_speed - p->surface_speed) * t;
    }
    if (h <= p->band_top) return p->ref_speed;
    return fmax(p->floor_speed, p->ref_speed - p->decay * (h - p->band_top) / 1000.0);
}

/* The profile without its gust. */
static double nasa_base(const wind_nasa_params *p, double h)
{
    double e = envelope(p, h);
    if (h >= p->ref_altitude) return e;
    double u = envelope(p, p->ref_altitude) -
               p->shear_1km * pow((p->ref_altitude - h) / 1000.0, p->shear_exponent);
    return fmax(0.0, fmin(u, e));
}

static wind_gust nasa_gust(const wind_nasa_params *p)
{
    wind_gust g = {WIND_GUST_ONE_COSINE, p->ref_altitude - p->gust_wavelength / 2,
                   p->gust_wavelength, p->gust_amplitude, p->direction, 0};
    return g;
}

double wind_nasa_speed(const wind_nasa_params *p, double h)
{
    wind_gust g = nasa_gust(p);
    return nasa_base(p, h) + wind_gust_value(&g, h);
}

int wind_nasa_profile(const wind_nasa_params *p, wind_profile **out, wind_error *err)
{
    *out = NULL;
    int rc = wind_nasa_validate(p, err);
    if (rc) return rc;
    size_t m = grid_count(p->bottom, p->top, p->step);
    /* H_r itself is a level (the backed-off law has its cusp there) */
    double kr = (p->ref_altitude - p->bottom) / p->step;
    int insert = p->ref_altitude > p->bottom && p->ref_altitude < p->top && kr != floor(kr);
    wind_profile *base = NULL;
    rc = wind_profile_new(m + (size_t)insert, &base, err);
    if (rc) return rc;
    double s = sin(p->direction * WIND_DEG), c = cos(p->direction * WIND_DEG);
    size_t j = 0;
    for (size_t i = 0; i < m; i++) {
        double z = p->bottom + (double)i * p->step;
        if (insert && j == i && z > p->ref_altitude) base->alt[j++] = p->ref_altitude;
        base->alt[j++] = z;
    }
    for (size_t i = 0; i < base->n; i++) {
        double w = nasa_base(p, base->alt[i]);
        base->u[i] = -w * s;
        base->v[i] = -w * c;
    }
    wind_profile_update_polar(base);
    if (p->gust_amplitude == 0) {
        *out = base;
        return WIND_OK;
    }
    /* the gust's knots join the levels; every level then takes the law's exact value */
    wind_gust g = nasa_gust(p);
    rc = wind_profile_add_gust(base, &g, out, err);
    wind_profile_free(&base);
    if (rc) return rc;
    wind_profile *q = *out;
    for (size_t i = 0; i < q->n; i++) {
        double w = wind_nasa_speed(p, q->alt[i]);
        q->u[i] = -w * s;
        q->v[i] = -w * c;
    }
    wind_profile_update_polar(q);
    return WIND_OK;
}

/* ---- discrete gusts -------------------------------------------------------------------- */

int wind_gust_validate(const wind_gust *g, wind_error *err)
{
    if (g->shape != WIND_GUST_ONE_COSINE && g->shape != WIND_GUST_QUASI_SQUARE)
        WL_REFUSE("shape", "must be one_cosine or quasi_square");
    if (!isfinite(g->bottom)) WL_REFUSE("bottom", "must be finite");
    if (!(g->wavelength > 0) || !isfinite(g->wavelength))
        WL_REFUSE("wavelength", "must be > 0 m, got %g", g->wavelength);
    if (!isfinite(g->amplitude)) WL_REFUSE("amplitude", "must be finite");
    if (!isfinite(g->direction)) WL_REFUSE("direction", "must be finite");
    if (g->shape == WIND_GUST_QUASI_SQUARE && !(g->ramp > 0 && g->ramp <= g->wavelength / 2))
        WL_REFUSE("ramp", "must be in (0, wavelength/2 = %g m], got %g", g->wavelength / 2, g->ramp);
    return WIND_OK;
}

double wind_gust_value(const wind_gust *g, double h)
{
    double s = h - g->bottom, L = g->wavelength, A = g->amplitude;
    if (!(s >= 0 && s <= L)) return 0.0;
    if (g->shape == WIND_GUST_ONE_COSINE) return 0.5 * A * (1.0 - cos(2.0 * WIND_PI * s / L));
    double r = g->ramp;
    if (s < r) return 0.5 * A * (1.0 - cos(WIND_PI * s / r));
    if (s > L - r) return 0.5 * A * (1.0 - cos(WIND_PI * (L - s) / r));
    return A;
}

/* The gust's knots: WIND_GUST_SAMPLES over the wavelength for the 1-cosine; for the
 * quasi-square WIND_GUST_SAMPLES/2 over each ramp and the flat top's two ends. */
static size_t gust_knots(const wind_gust *g, double *z)
{
    size_t n = 0, M = WIND_GUST_SAMPLES;
    if (g->shape == WIND_GUST_ONE_COSINE) {
        for (size_t k = 0; k <= M; k++) z[n++] = g->bottom + g->wavelength * (double)k / (double)M;
        return n;
    }
    size_t h = M / 2;
    for (size_t k = 0; k <= h; k++) z[n++] = g->bottom + g->ramp * (double)k / (double)h;
    for (size_t k = 0; k <= h; k++)
        z[n++] = g->bottom + g->wavelength - g->ramp + g->ramp * (double)k / (double)h;
    return n;
}

int wind_profile_add_gust(const wind_profile *p, const wind_gust *g, wind_profile **out,
                          wind_error *err)
{
    *out = NULL;
    int rc = wind_gust_validate(g, err);
    if (rc) return rc;
    if (!p || p->n < 1) WL_REFUSE("profile", "needs at least one level");
    double knots[2 * WIND_GUST_SAMPLES + 4];
    size_t nk = gust_knots(g, knots), kept = 0;
    for (size_t k = 0; k < nk; k++) /* within the profile's range only */
        if (knots[k] >= p->alt[0] && knots[k] <= p->alt[p->n - 1]) knots[kept++] = knots[k];
    nk = kept;
    /* merge p->alt and knots (both increasing), dropping exact repeats */
    size_t cap = p->n + nk;
    if (cap > WIND_MAX_LEVELS) WL_REFUSE("profile", "%zu levels with the gust, at most %d", cap, WIND_MAX_LEVELS);
    wind_profile *q = NULL;
    rc = wind_profile_new(cap, &q, err);
    if (rc) return rc;
    size_t i = 0, k = 0, n = 0;
    while (i < p->n || k < nk) {
        double z;
        size_t line = 0;
        if (k >= nk || (i < p->n && p->alt[i] <= knots[k])) {
            z = p->alt[i];
            line = p->line[i];
            if (k < nk && knots[k] == z) k++;
            i++;
        } else z = knots[k++];
        if (n > 0 && q->alt[n - 1] == z) continue;
        q->alt[n] = z;
        q->line[n] = line;
        n++;
    }
    q->n = n;
    double s = sin(g->direction * WIND_DEG), c = cos(g->direction * WIND_DEG);
    size_t hint = 0;
    for (size_t j = 0; j < n; j++) {
        double u, v, w = wind_gust_value(g, q->alt[j]);
        wind_profile_eval(p, q->alt[j], &hint, &u, &v);
        q->u[j] = u - w * s;
        q->v[j] = v - w * c;
    }
    wind_profile_update_polar(q);
    wl_copy_meta(q, p);
    /* the QC is the base's (the gust is a design addition, not a measurement) */
    if (wl_qc_copy(&q->qc, &p->qc) != WIND_OK) {
        wind_profile_free(&q);
        wl_set_error(err, WIND_ENOMEM, 0, "out of memory");
        return WIND_ENOMEM;
    }
    *out = q;
    return WIND_OK;
}
