/* render internals: GL entry points, the vertex canvas, FreeType text, plot primitives. */
#ifndef FLEXASCENT_RENDER_INTERNAL_H
#define FLEXASCENT_RENDER_INTERNAL_H

#define GL_GLEXT_PROTOTYPES 0
#include <GL/gl.h>
#include <GL/glext.h>
#include <ft2build.h>
#include FT_FREETYPE_H
#include <stdint.h>

#include "render.h"
#include "gl_backend.h"

/* GL 1.0/1.1 entry points have no PFN typedefs in glext.h. */
typedef GLenum (APIENTRYP RPFN_GETERROR)(void);
typedef const GLubyte *(APIENTRYP RPFN_GETSTRING)(GLenum);
typedef void (APIENTRYP RPFN_GETINTEGERV)(GLenum, GLint *);
typedef void (APIENTRYP RPFN_VIEWPORT)(GLint, GLint, GLsizei, GLsizei);
typedef void (APIENTRYP RPFN_CLEARCOLOR)(GLfloat, GLfloat, GLfloat, GLfloat);
typedef void (APIENTRYP RPFN_CLEAR)(GLbitfield);
typedef void (APIENTRYP RPFN_ENABLE)(GLenum);
typedef void (APIENTRYP RPFN_DISABLE)(GLenum);
typedef void (APIENTRYP RPFN_DRAWARRAYS)(GLenum, GLint, GLsizei);
typedef void (APIENTRYP RPFN_READPIXELS)(GLint, GLint, GLsizei, GLsizei, GLenum, GLenum, void *);
typedef void (APIENTRYP RPFN_PIXELSTOREI)(GLenum, GLint);
typedef void (APIENTRYP RPFN_GENTEXTURES)(GLsizei, GLuint *);
typedef void (APIENTRYP RPFN_BINDTEXTURE)(GLenum, GLuint);
typedef void (APIENTRYP RPFN_TEXIMAGE2D)(GLenum, GLint, GLint, GLsizei, GLsizei, GLint, GLenum,
                                         GLenum, const void *);
typedef void (APIENTRYP RPFN_TEXSUBIMAGE2D)(GLenum, GLint, GLint, GLint, GLsizei, GLsizei, GLenum,
                                            GLenum, const void *);
typedef void (APIENTRYP RPFN_TEXPARAMETERI)(GLenum, GLenum, GLint);
typedef void (APIENTRYP RPFN_DELETETEXTURES)(GLsizei, const GLuint *);
typedef void (APIENTRYP RPFN_FINISH)(void);

/* Every GL function render uses, loaded through the backend (rnd_backend_proc). */
#define RGL_FUNCS(X)                                                                         \
    X(RPFN_GETERROR, GetError) X(RPFN_GETSTRING, GetString)                          \
    X(RPFN_GETINTEGERV, GetIntegerv) X(RPFN_VIEWPORT, Viewport)                      \
    X(RPFN_CLEARCOLOR, ClearColor) X(RPFN_CLEAR, Clear) X(RPFN_ENABLE, Enable)   \
    X(RPFN_DISABLE, Disable) X(PFNGLBLENDFUNCSEPARATEPROC, BlendFuncSeparate)            \
    X(RPFN_DRAWARRAYS, DrawArrays) X(RPFN_READPIXELS, ReadPixels)                    \
    X(RPFN_PIXELSTOREI, PixelStorei) X(RPFN_GENTEXTURES, GenTextures)                \
    X(RPFN_BINDTEXTURE, BindTexture) X(RPFN_TEXIMAGE2D, TexImage2D)                  \
    X(RPFN_TEXSUBIMAGE2D, TexSubImage2D) X(RPFN_TEXPARAMETERI, TexParameteri)        \
    X(RPFN_DELETETEXTURES, DeleteTextures) X(PFNGLACTIVETEXTUREPROC, ActiveTexture)      \
    X(PFNGLGENBUFFERSPROC, GenBuffers) X(PFNGLBINDBUFFERPROC, BindBuffer)                    \
    X(PFNGLBUFFERDATAPROC, BufferData) X(PFNGLDELETEBUFFERSPROC, DeleteBuffers)              \
    X(PFNGLGENVERTEXARRAYSPROC, GenVertexArrays) X(PFNGLBINDVERTEXARRAYPROC, BindVertexArray) \
    X(PFNGLDELETEVERTEXARRAYSPROC, DeleteVertexArrays)                                       \
    X(PFNGLVERTEXATTRIBPOINTERPROC, VertexAttribPointer)                                     \
    X(PFNGLENABLEVERTEXATTRIBARRAYPROC, EnableVertexAttribArray)                             \
    X(PFNGLCREATESHADERPROC, CreateShader) X(PFNGLSHADERSOURCEPROC, ShaderSource)            \
    X(PFNGLCOMPILESHADERPROC, CompileShader) X(PFNGLGETSHADERIVPROC, GetShaderiv)            \
    X(PFNGLGETSHADERINFOLOGPROC, GetShaderInfoLog) X(PFNGLCREATEPROGRAMPROC, CreateProgram)  \
    X(PFNGLATTACHSHADERPROC, AttachShader) X(PFNGLLINKPROGRAMPROC, LinkProgram)              \
    X(PFNGLGETPROGRAMIVPROC, GetProgramiv) X(PFNGLGETPROGRAMINFOLOGPROC, GetProgramInfoLog)  \
    X(PFNGLUSEPROGRAMPROC, UseProgram) X(PFNGLDELETESHADERPROC, DeleteShader)                \
    X(PFNGLDELETEPROGRAMPROC, DeleteProgram) X(PFNGLBINDATTRIBLOCATIONPROC, BindAttribLocation) \
    X(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation) X(PFNGLUNIFORM1IPROC, Uniform1i)      \
    X(PFNGLUNIFORM4FPROC, Uniform4f) X(PFNGLGENFRAMEBUFFERSPROC, GenFramebuffers)            \
    X(PFNGLBINDFRAMEBUFFERPROC, BindFramebuffer)                                             \
    X(PFNGLFRAMEBUFFERRENDERBUFFERPROC, FramebufferRenderbuffer)                             \
    X(PFNGLCHECKFRAMEBUFFERSTATUSPROC, CheckFramebufferStatus)                               \
    X(PFNGLDELETEFRAMEBUFFERSPROC, DeleteFramebuffers)                                       \
    X(PFNGLGENRENDERBUFFERSPROC, GenRenderbuffers) X(PFNGLBINDRENDERBUFFERPROC, BindRenderbuffer) \
    X(PFNGLRENDERBUFFERSTORAGEMULTISAMPLEPROC, RenderbufferStorageMultisample)               \
    X(PFNGLRENDERBUFFERSTORAGEPROC, RenderbufferStorage)                                     \
    X(PFNGLDELETERENDERBUFFERSPROC, DeleteRenderbuffers)                                     \
    X(PFNGLBLITFRAMEBUFFERPROC, BlitFramebuffer) X(RPFN_FINISH, Finish)

typedef struct {
#define RGL_FIELD(type, name) type name;
    RGL_FUNCS(RGL_FIELD)
#undef RGL_FIELD
} rnd_gl_funcs;

/* One vertex: position in figure pixels (y down), texel coordinates in the glyph atlas
 * (u < 0: solid colour), colour. */
typedef struct {
    float x, y, u, v;
    uint8_t r, g, b, a;
} rnd_vert;

typedef struct { uint8_t r, g, b, a; } rnd_rgba;

typedef struct {
    rnd_vert *v;
    size_t n, cap;
    int oom;
} rnd_canvas;

/* Glyph cache entry: atlas placement of one rendered glyph at one pixel size. */
typedef struct {
    uint32_t key_glyph;  /* glyph index + 1 (0 = empty slot) */
    uint16_t key_size;
    uint8_t key_face;
    uint8_t used;
    int16_t left, top;   /* bitmap offset from the pen (top: up from the baseline) */
    uint16_t w, h;
    uint16_t ax, ay;     /* atlas position */
    int32_t advance;     /* 26.6 */
} rnd_glyph_slot;

#define ATLAS_W 1024
#define ATLAS_H 1024
#define GLYPH_SLOTS 4096
#define FONT_REGULAR 0
#define FONT_BOLD 1

#define RENDER_MAX_PANELS 16

struct render_ctx {
    rnd_backend *gl;
    rnd_gl_funcs f;
    GLuint prog, vao, vbo, atlas_tex;
    GLint u_xform;
    GLuint fbo_ms, rb_ms, fbo_rs, rb_rs;
    int fb_w, fb_h;         /* size of the tile framebuffers */
    size_t vbo_cap;

    FT_Library ft;
    FT_Face face[2];
    unsigned cur_size[2];
    unsigned char *atlas;   /* ATLAS_W x ATLAS_H coverage */
    int shelf_x, shelf_y, shelf_h;
    int atlas_dirty_y0, atlas_dirty_y1;
    int atlas_full;         /* set when a glyph did not fit: the figure is rebuilt */
    rnd_glyph_slot *slots;
    unsigned long atlas_resets;

    rnd_canvas cv;
    render_panel_info panels[RENDER_MAX_PANELS];
    int n_panels;
};

/* canvas.c */
void rnd_cv_reset(rnd_canvas *c);
void rnd_cv_free(rnd_canvas *c);
void rnd_cv_tri(rnd_canvas *c, float x0, float y0, float x1, float y1, float x2, float y2,
                rnd_rgba col);
void rnd_cv_tri3(rnd_canvas *c, const float *xy, const rnd_rgba *cols); /* per-vertex colours */
void rnd_cv_rect(rnd_canvas *c, float x0, float y0, float x1, float y1, rnd_rgba col);
void rnd_cv_seg(rnd_canvas *c, float x0, float y0, float x1, float y1, float w, rnd_rgba col);
/* Polyline through n points (NaN breaks it) with a dash pattern (NULL/0 = solid) in pixels;
 * segments are clipped to the rectangle clip (x0, y0, x1, y1) when clip is non-NULL. */
void rnd_cv_polyline(rnd_canvas *c, const float *xs, const float *ys, size_t n, float w,
                     rnd_rgba col, const float *dash, int ndash, const float *clip);
void rnd_cv_circle(rnd_canvas *c, float cx, float cy, float rad, rnd_rgba col);
void rnd_cv_arrow(rnd_canvas *c, float x0, float y0, float x1, float y1, float w, float head,
                  rnd_rgba col);

/* text.c */
int rnd_text_init(render_ctx *ctx, fa_error *err);
void rnd_text_free(render_ctx *ctx);
void rnd_text_atlas_clear(render_ctx *ctx);
/* Width in pixels of UTF-8 text at pixel size px. */
float rnd_text_width(render_ctx *ctx, const char *s, int px, int face);
/* Draw text: anchor (x, y); ha 0 left, 0.5 centre, 1 right; va 0 baseline-top ... : va is the
 * vertical anchor: 0 = top of the em box, 0.5 = middle, 1 = bottom (baseline-descent).
 * rot90 != 0: rotated 90 deg counter-clockwise (reads bottom to top). */
void rnd_text_draw(render_ctx *ctx, float x, float y, const char *s, int px, int face, rnd_rgba col,
                   float ha, float va, int rot90);

/* gl.c */
int rnd_gl_init(render_ctx *ctx, fa_error *err);
void rnd_gl_free(render_ctx *ctx);
/* Draw ctx->cv into a w x h image (bottom-up RGB rows), tiled, MSAA 4x resolved by blit. */
int rnd_gl_draw(render_ctx *ctx, int w, int h, unsigned char *rgb_bottom_up, fa_error *err);
int rnd_png_encode_rgb(const unsigned char *rgb_bottom_up, int w, int h, unsigned char **png,
                       size_t *len, fa_error *err);

/* figures.c */
/* Index of the figure called name in the figure list; -1 with err (naming the known ones). */
int rnd_fig_index(const char *name, fa_error *err);
int rnd_fig_build(render_ctx *ctx, const fa_result *r, const char *figure, const render_params *p,
                  fa_error *err);
/* The same for the campaign figures (render_campaign_figure_names). */
int rnd_campaign_fig_index(const char *name, fa_error *err);
int rnd_campaign_fig_build(render_ctx *ctx, const render_campaign *c, const char *figure,
                           const render_params *p, fa_error *err);

#endif
