/* render_figure_png: the public entry that draws one figure of a result into PNG bytes --
 * its parameters checked, the figure built (figures.c), drawn by GL (gl.c) and encoded (libpng).
 * Kept apart from render.c (the context's life) so that the figure builders, which use the
 * context's types, are not also called back by the file that defines them. */
#include "internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static int check_size(const render_params *p, fa_error *err)
{
    if (p->width < RENDER_SIZE_MIN || p->width > RENDER_SIZE_MAX) {
        fa_error_set(err, FA_EINVAL, "width", "width %d is outside %d..%d", p->width,
                     RENDER_SIZE_MIN, RENDER_SIZE_MAX);
        return FA_EINVAL;
    }
    if (p->height < RENDER_SIZE_MIN || p->height > RENDER_SIZE_MAX) {
        fa_error_set(err, FA_EINVAL, "height", "height %d is outside %d..%d", p->height,
                     RENDER_SIZE_MIN, RENDER_SIZE_MAX);
        return FA_EINVAL;
    }
    return FA_OK;
}

static int draw_png(render_ctx *ctx, const fa_result *r, const render_campaign *c,
                    const char *figure, const render_params *p, unsigned char **png,
                    size_t *png_len, fa_error *err);

/* Both entry points: the outputs cleared, the context and output pointers given. */
static int check_call(const render_ctx *ctx, unsigned char **png, size_t *png_len, fa_error *err)
{
    if (png) *png = NULL;
    if (png_len) *png_len = 0;
    if (!ctx) { fa_error_set(err, FA_EINVAL, "ctx", "no render context"); return FA_EINVAL; }
    if (!png || !png_len) {
        fa_error_set(err, FA_EINVAL, "png", "NULL output pointer");
        return FA_EINVAL;
    }
    return FA_OK;
}

int render_figure_png(render_ctx *ctx, const fa_result *r, const char *figure,
                      const render_params *p, unsigned char **png, size_t *png_len,
                      fa_error *err)
{
    if (check_call(ctx, png, png_len, err) != FA_OK) return FA_EINVAL;
    if (rnd_fig_index(figure, err) < 0) return FA_EINVAL;
    render_params def;
    if (!p) { render_params_init(&def); p = &def; }
    if (check_size(p, err) != FA_OK) return FA_EINVAL;
    if (!r) { fa_error_set(err, FA_EINVAL, "result", "no result"); return FA_EINVAL; }
    if (r->n_out < 2 || !r->hist[FA_H_T]) {
        fa_error_set(err, FA_EINVAL, "result", "the result holds %zu samples (at least 2 needed)",
                     r->n_out);
        return FA_EINVAL;
    }
    const double *T = r->hist[FA_H_T];
    double tf = T[0], tl = T[r->n_out - 1];
    if (!(tl > tf)) {
        fa_error_set(err, FA_EINVAL, "result", "the result's time history is not increasing");
        return FA_EINVAL;
    }
    if (!isnan(p->time) && !(p->time >= tf - 1e-9 && p->time <= tl + 1e-9)) {
        fa_error_set(err, FA_EINVAL, "time", "time %g s is outside the flight [%g, %g] s", p->time,
                     tf, tl);
        return FA_EINVAL;
    }
    if (!(p->exaggeration >= 0) || !isfinite(p->exaggeration)) {
        fa_error_set(err, FA_EINVAL, "exaggeration", "exaggeration %g must be >= 0 (0 = automatic)",
                     p->exaggeration);
        return FA_EINVAL;
    }
    if ((!isnan(p->t0) && !isfinite(p->t0)) || (!isnan(p->t1) && !isfinite(p->t1))) {
        fa_error_set(err, FA_EINVAL, isfinite(p->t0) || isnan(p->t0) ? "t1" : "t0",
                     "time window bounds must be finite");
        return FA_EINVAL;
    }
    return draw_png(ctx, r, NULL, figure, p, png, png_len, err);
}

int render_campaign_png(render_ctx *ctx, const render_campaign *c, const char *figure,
                        const render_params *p, unsigned char **png, size_t *png_len,
                        fa_error *err)
{
    if (check_call(ctx, png, png_len, err) != FA_OK) return FA_EINVAL;
    if (rnd_campaign_fig_index(figure, err) < 0) return FA_EINVAL;
    render_params def;
    if (!p) { render_params_init(&def); p = &def; }
    if (check_size(p, err) != FA_OK) return FA_EINVAL;
    if (!c) { fa_error_set(err, FA_EINVAL, "result", "no campaign"); return FA_EINVAL; }
    return draw_png(ctx, NULL, c, figure, p, png, png_len, err);
}

/* Build figure (of flight r, or of campaign c), draw it and encode it. */
static int draw_png(render_ctx *ctx, const fa_result *r, const render_campaign *c,
                    const char *figure, const render_params *p, unsigned char **png,
                    size_t *png_len, fa_error *err)
{
    int rc = rnd_backend_make_current(ctx->gl, err);
    if (rc != FA_OK) return rc;

    struct timespec ts0, ts1, ts2, ts3;
    clock_gettime(CLOCK_MONOTONIC, &ts0);
    rc = r ? rnd_fig_build(ctx, r, figure, p, err) : rnd_campaign_fig_build(ctx, c, figure, p, err);
    if (rc == FA_OK && ctx->atlas_full) { /* the glyph atlas overflowed: start it afresh */
        rnd_text_atlas_clear(ctx);
        rc = r ? rnd_fig_build(ctx, r, figure, p, err)
               : rnd_campaign_fig_build(ctx, c, figure, p, err);
    }
    if (rc != FA_OK) return rc;

    size_t nbytes = (size_t)p->width * (size_t)p->height * 3;
    unsigned char *rgb = malloc(nbytes);
    if (!rgb) {
        fa_error_set(err, FA_ENOMEM, "render", "out of memory for a %dx%d image", p->width,
                     p->height);
        return FA_ENOMEM;
    }
    clock_gettime(CLOCK_MONOTONIC, &ts1);
    rc = rnd_gl_draw(ctx, p->width, p->height, rgb, err);
    clock_gettime(CLOCK_MONOTONIC, &ts2);
    if (rc == FA_OK) rc = rnd_png_encode_rgb(rgb, p->width, p->height, png, png_len, err);
    clock_gettime(CLOCK_MONOTONIC, &ts3);
    if (getenv("FA_RENDER_PROFILE"))
        fprintf(stderr, "render %s: build %.1f ms, draw %.1f ms (%zu vertices), png %.1f ms\n",
                figure, 1e3 * (ts1.tv_sec - ts0.tv_sec) + 1e-6 * (ts1.tv_nsec - ts0.tv_nsec),
                1e3 * (ts2.tv_sec - ts1.tv_sec) + 1e-6 * (ts2.tv_nsec - ts1.tv_nsec), ctx->cv.n,
                1e3 * (ts3.tv_sec - ts2.tv_sec) + 1e-6 * (ts3.tv_nsec - ts2.tv_nsec));
    free(rgb);
    /* keep the vertex buffer's memory bounded across very different figures */
    if (ctx->cv.cap > (size_t)1 << 22) rnd_cv_free(&ctx->cv);
    return rc;
}
