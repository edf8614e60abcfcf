/* flexascent render: public entry points (figures dispatched to render/fig_*.c). */
#include "render.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

const char *const render_figure_names[] = {
    "wind", "trajectory", "attitude", "modes", "slosh", "bending", "bending-envelope",
    "deformed", NULL};

struct render_ctx {
    int dummy;
};

void render_params_init(render_params *p)
{
    memset(p, 0, sizeof *p);
    p->width = 1200;
    p->height = 800;
    p->time = NAN;
    p->t0 = NAN;
    p->t1 = NAN;
    p->normalize = 0;
    p->exaggeration = 0.0;
}

int render_ctx_create(render_ctx **out, fa_error *err)
{
    *out = calloc(1, sizeof **out);
    if (!*out) {
        fa_error_set(err, FA_ENOMEM, "render", "out of memory");
        return FA_ENOMEM;
    }
    return FA_OK;
}

void render_ctx_free(render_ctx **pp)
{
    if (pp && *pp) {
        free(*pp);
        *pp = NULL;
    }
}

int render_figure_png(render_ctx *ctx, const fa_result *r, const char *figure,
                      const render_params *p, unsigned char **png, size_t *png_len,
                      fa_error *err)
{
    (void)ctx; (void)r; (void)p;
    if (png) *png = NULL;
    if (png_len) *png_len = 0;
    fa_error_set(err, FA_EINVAL, "figure", "figure '%s': not implemented yet",
                 figure ? figure : "(null)");
    return FA_EINVAL;
}
