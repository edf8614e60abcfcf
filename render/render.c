/* flexascent render: public entry points.  One render_ctx per thread: a GL 3.3 core context
 * (render/gl_backend.h), an FT_Library with the DejaVu faces and a glyph atlas. */
#include "internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void render_global_init(void) { rnd_backend_global_init(); }

void render_params_init(render_params *p)
{
    memset(p, 0, sizeof *p);
    p->width = RENDER_DEFAULT_WIDTH;
    p->height = RENDER_DEFAULT_HEIGHT;
    p->time = NAN;
    p->t0 = NAN;
    p->t1 = NAN;
    p->normalize = 0;
    p->exaggeration = 0.0;
}

int render_ctx_create(render_ctx **out, fa_error *err)
{
    if (!out) {
        fa_error_set(err, FA_EINVAL, "ctx", "NULL output pointer");
        return FA_EINVAL;
    }
    *out = NULL;
    render_ctx *c = calloc(1, sizeof *c);
    if (!c) {
        fa_error_set(err, FA_ENOMEM, "render", "out of memory");
        return FA_ENOMEM;
    }
    int rc = rnd_backend_create(&c->gl, err);
    if (rc == FA_OK) rc = rnd_gl_init(c, err);
    if (rc == FA_OK) rc = rnd_text_init(c, err);
    if (rc != FA_OK) {
        render_ctx_free(&c);
        return rc;
    }
    *out = c;
    return FA_OK;
}

void render_ctx_free(render_ctx **pp)
{
    if (!pp || !*pp) return;
    render_ctx *c = *pp;
    if (c->gl && rnd_backend_make_current(c->gl, NULL) == FA_OK) rnd_gl_free(c);
    rnd_backend_destroy(&c->gl);
    rnd_text_free(c);
    rnd_cv_free(&c->cv);
    free(c);
    *pp = NULL;
}

int render_last_layout(const render_ctx *ctx, render_panel_info *panels, int max)
{
    if (!ctx) return 0;
    for (int i = 0; i < ctx->n_panels && i < max; i++) panels[i] = ctx->panels[i];
    return ctx->n_panels;
}

int render_write_file(const char *path, const unsigned char *png, size_t len, fa_error *err)
{
    FILE *fp = fopen(path, "wb");
    if (!fp) {
        fa_error_set(err, FA_EINVAL, "output", "cannot open %s for writing", path);
        return FA_EINVAL;
    }
    size_t w = fwrite(png, 1, len, fp);
    if (fclose(fp) != 0 || w != len) {
        fa_error_set(err, FA_EINVAL, "output", "cannot write %s", path);
        return FA_EINVAL;
    }
    return FA_OK;
}
