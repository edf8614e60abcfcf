/* flexascent render: off-screen figures (OSMesa GL 3.3 core, 4x MSAA, FreeType text) to PNG.
 * Input is an fa_result (render never sees JSON or HTTP).  One render context per thread.
 */
#ifndef FLEXASCENT_RENDER_H
#define FLEXASCENT_RENDER_H

#include <stddef.h>
#include "../engine/flexascent.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct render_ctx render_ctx;   /* GL context + FreeType library; one per thread */

/* Figure size in pixels: the bounds (render_figure_png refuses others) and the default. */
#define RENDER_SIZE_MIN 16
#define RENDER_SIZE_MAX 8192
#define RENDER_DEFAULT_WIDTH 1200
#define RENDER_DEFAULT_HEIGHT 800

typedef struct {
    int width, height;      /* pixels; RENDER_SIZE_MIN..RENDER_SIZE_MAX */
    double time;            /* `deformed`: flight time (NaN = time of max q) */
    double t0, t1;          /* `bending`: time window (NaN = whole flight) */
    int normalize;          /* `bending`: divide by the peak */
    double exaggeration;    /* `deformed`: deflection scale (0 = automatic) */
} render_params;

/* The defaults: RENDER_DEFAULT_WIDTH x _HEIGHT, NaN times, automatic scale. */
void render_params_init(render_params *p);

/* The figures' names, NULL-terminated, in documentation order (docs/render.md): the one list
 * (the CLI and the daemon take theirs from here).  With the yaw plane flown (fa_result.n_planes
 * 2) bending, bending-envelope and deformed show both planes (and the resultant); deformed
 * marks the controlling station of an assessed flight; margins needs allowables. */
extern const char *const render_figure_names[];

/* Process-wide setup: call once from main() before any thread starts (it sets environment
 * variables, which races with other threads).  It caps llvmpipe's rasterizer threads at one
 * per render context (LP_NUM_THREADS=1, unless the environment already sets it).  Without it
 * rendering still works, with llvmpipe's default of one rasterizer thread per core for every
 * context. */
void render_global_init(void);

/* Create a context for the calling thread (it is made current there only). */
int render_ctx_create(render_ctx **out, fa_error *err);
void render_ctx_free(render_ctx **pp);

/* Render a figure to PNG bytes (malloc'd, free()).  Errors (unknown figure, bad size, time
 * outside the flight, a result without the data the figure needs) return FA_EINVAL with
 * err naming the parameter; never crash. */
int render_figure_png(render_ctx *ctx, const fa_result *r, const char *figure,
                      const render_params *p, unsigned char **png, size_t *png_len,
                      fa_error *err);


/* ---- Campaign figures (docs/render.md): a campaign result as plain arrays (render never
 * reads JSON; the campaign library fills this from a result document, camp_doc_plot). ---- */
typedef struct {
    double station;
    size_t n;                  /* flown members */
    const double *exc_value;   /* [n] peak resultant moment, the most severe first */
    const double *exc_p;       /* [n] P(peak beyond), Weibull plotting position i / (n + 1) */
    double q50, q95, q99, q99865, max; /* type-7 quantiles of the peak moment (q99865: at
                                          p_design), its largest */
    double design;             /* the design value (at p_design), its basis below */
    int design_empirical;      /* 1 empirical quantile, 0 fitted Gumbel */
    double allowable;          /* moment allowable / factor of safety; NaN none */
} render_campaign_station;

typedef struct render_campaign {
    char name[128];
    int units;                 /* fa_units of the campaign's base */
    double p_design;           /* the design probability (0.99865) */
    size_t members, flown;
    size_t go;                 /* GO members of `members` */
    double wilson_lo, wilson_hi; /* 95 % Wilson score interval of go / members */
    int has_verdict;           /* the base has allowables (GO needs the verdict) */
    size_t n_st;
    render_campaign_station *st;
    size_t n_env;              /* the design envelope along the body: per beam node */
    const double *env_station, *env_res; /* the largest resultant moment over the members */
    size_t n_margin;           /* flown members with a structural margin (allowables) */
    const double *margin;      /* [n_margin] each one's least margin of safety */
    void *owned;               /* the filler's storage */
} render_campaign;

/* The campaign figures' names, NULL-terminated, in documentation order: exceedance,
 * availability, design-envelope, margin-histogram. */
extern const char *const render_campaign_figure_names[];
/* Render a campaign figure to PNG bytes, as render_figure_png (width and height are the only
 * parameters used).  A campaign without what the figure needs (no member flown; no margins
 * for margin-histogram) is FA_EINVAL with err naming it. */
int render_campaign_png(render_ctx *ctx, const render_campaign *c, const char *figure,
                        const render_params *p, unsigned char **png, size_t *png_len,
                        fa_error *err);

/* ---- Introspection (tests, tools): where the last figure put its panels. ---------------- */
typedef struct {
    int x0, y0, x1, y1;       /* plot area in pixels, y down from the top edge */
    double xlo, xhi, ylo, yhi;/* data range mapped to it (x0 <-> xlo, y1 <-> ylo) */
} render_panel_info;

/* Panels of the last figure rendered with ctx, in drawing order (top to bottom).  Returns
 * the number of panels (copies at most max). */
int render_last_layout(const render_ctx *ctx, render_panel_info *panels, int max);

/* Colour of series i (0-based, cycles through 10) as 8-bit RGB. */
void render_series_color(int i, unsigned char rgb[3]);
/* The wind figure shades each interpolated gap (fa_result.wind_gaps) across its panel in
 * series colour RENDER_WIND_GAP_COLOR (orange) mixed 65 % toward white, as every shaded band
 * of the figures is; the held stretches are dashed in the line's own colour. */
#define RENDER_WIND_GAP_COLOR 3

/* Write PNG bytes to a file (helper for the CLI and tools). */
int render_write_file(const char *path, const unsigned char *png, size_t len, fa_error *err);

#ifdef __cplusplus
}
#endif
#endif
