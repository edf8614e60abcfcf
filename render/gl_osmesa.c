/* OSMesa implementation of the GL backend seam (render/gl_backend.h). */
#include "gl_backend.h"

#include <GL/osmesa.h>
#include <stdlib.h>
#include <string.h>

struct rnd_backend {
    OSMesaContext ctx;
    unsigned char buf[16 * 16 * 4]; /* token drawable: real rendering goes to FBOs */
};

/* llvmpipe starts its own rasterizer threads for every context (one per core by default).
 * With one render context per worker thread, W workers x N rasterizer threads would
 * oversubscribe the 2 cores of the target machine, and threads fighting for cores make warm
 * renders slower, not faster.  Cap them to 1 per context unless the operator chose otherwise.
 * llvmpipe reads the variable when a context is created, and setenv races with every getenv
 * of other threads, so this runs from main() before any thread starts (render_global_init),
 * never from a worker. */
void rnd_backend_global_init(void)
{
    if (!getenv("LP_NUM_THREADS")) setenv("LP_NUM_THREADS", "1", 0);
}

const char *rnd_backend_name(void) { return "OSMesa"; }

int rnd_backend_create(rnd_backend **out, fa_error *err)
{
    *out = NULL;
    rnd_backend *b = calloc(1, sizeof *b);
    if (!b) {
        fa_error_set(err, FA_ENOMEM, "render", "out of memory for the GL backend");
        return FA_ENOMEM;
    }
    const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA,
                           OSMESA_DEPTH_BITS, 0,
                           OSMESA_STENCIL_BITS, 0,
                           OSMESA_ACCUM_BITS, 0,
                           OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION, 3,
                           OSMESA_CONTEXT_MINOR_VERSION, 3,
                           0};
    b->ctx = OSMesaCreateContextAttribs(attribs, NULL);
    if (!b->ctx) {
        free(b);
        fa_error_set(err, FA_EINVAL, "render.gl",
                     "OSMesaCreateContextAttribs failed (core profile GL 3.3 unavailable)");
        return FA_EINVAL;
    }
    int rc = rnd_backend_make_current(b, err);
    if (rc != FA_OK) {
        OSMesaDestroyContext(b->ctx);
        free(b);
        return rc;
    }
    *out = b;
    return FA_OK;
}

int rnd_backend_make_current(rnd_backend *b, fa_error *err)
{
    if (OSMesaGetCurrentContext() == b->ctx) return FA_OK;
    if (!OSMesaMakeCurrent(b->ctx, b->buf, GL_UNSIGNED_BYTE, 16, 16)) {
        fa_error_set(err, FA_EINVAL, "render.gl", "OSMesaMakeCurrent failed");
        return FA_EINVAL;
    }
    return FA_OK;
}

void rnd_backend_destroy(rnd_backend **pp)
{
    if (!pp || !*pp) return;
    rnd_backend *b = *pp;
    if (OSMesaGetCurrentContext() == b->ctx) OSMesaMakeCurrent(NULL, NULL, 0, 0, 0);
    OSMesaDestroyContext(b->ctx);
    free(b);
    *pp = NULL;
}

rnd_gl_proc rnd_backend_proc(const char *name)
{
    return (rnd_gl_proc)OSMesaGetProcAddress(name);
}
