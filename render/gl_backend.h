/* GL context backend seam.  A backend gives one off-screen GL 3.3 core context per thread,
 * never shared.  Rendering goes to framebuffer objects, so the backend's own drawable is a
 * token 16x16 buffer.
 *
 *   OSMesa (render/gl_osmesa.c, Debian libosmesa6-dev, Mesa 22.3 llvmpipe) is the backend now.
 *   EGL surfaceless (EGL_MESA_platform_surfaceless + eglCreateContext with
 *   EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, no surface, eglMakeCurrent(dpy, NO_SURFACE, ...)) is
 *   the known successor: Mesa 25.1 removed OSMesa.  A new backend implements these functions
 *   and nothing else in render/ changes.
 */
#ifndef FLEXASCENT_GL_BACKEND_H
#define FLEXASCENT_GL_BACKEND_H

#include "../engine/flexascent.h"

typedef struct rnd_backend rnd_backend;
typedef void (*rnd_gl_proc)(void);

/* Process-wide setup of the GL implementation (environment), once, before any thread starts
 * (render_global_init calls it). */
void rnd_backend_global_init(void);
/* Create a core-profile GL 3.3 context and make it current on the calling thread. */
int rnd_backend_create(rnd_backend **out, fa_error *err);
/* Make the context current on the calling thread (one thread at a time). */
int rnd_backend_make_current(rnd_backend *b, fa_error *err);
void rnd_backend_destroy(rnd_backend **pp);
/* GL entry point by name (NULL if missing); valid while a context of this backend exists. */
rnd_gl_proc rnd_backend_proc(const char *name);
/* Human-readable backend name ("OSMesa"). */
const char *rnd_backend_name(void);

#endif
