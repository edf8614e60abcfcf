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

typedef struct {
    int width, height;      /* pixels; 16..8192 */
    double time;            /* `deformed`: flight time (NaN = time of max q) */
    double t0, t1;          /* `bending`: time window (NaN = whole flight) */
    int normalize;          /* `bending`: divide by the peak */
    double exaggeration;    /* `deformed`: deflection scale (0 = automatic) */
} render_params;

void render_params_init(render_params *p); /* 1200x800, NaN times, automatic scale */

/* Figure names: wind, trajectory, attitude, modes, slosh, bending, bending-envelope, deformed.
 * NULL-terminated list. */
extern const char *const render_figure_names[];

/* Create a context for the calling thread (it is made current there only). */
int render_ctx_create(render_ctx **out, fa_error *err);
void render_ctx_free(render_ctx **pp);

/* Render a figure to PNG bytes (malloc'd, free()).  Errors (unknown figure, bad size, time
 * outside the flight, a result without the data the figure needs) return FA_EINVAL with
 * err naming the parameter; never crash. */
int render_figure_png(render_ctx *ctx, const fa_result *r, const char *figure,
                      const render_params *p, unsigned char **png, size_t *png_len,
                      fa_error *err);

#ifdef __cplusplus
}
#endif
#endif
