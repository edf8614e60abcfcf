/* GL side: shaders, the vertex buffer, the glyph atlas texture, 4x multisampled tile
 * framebuffers resolved by glBlitFramebuffer, read back with glReadPixels; PNG via libpng's
 * simplified API. */
#include "internal.h"

#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define TILE_MAX 2048 /* MSAA tile edge: 2048^2 x 4 samples x 4 B = 64 MiB at most */

static const char *const vs_src =
    "#version 330 core\n"
    "layout(location = 0) in vec2 a_pos;\n"
    "layout(location = 1) in vec2 a_uv;\n"
    "layout(location = 2) in vec4 a_col;\n"
    "uniform vec4 u_xform;\n"
    "out vec2 v_uv;\n"
    "out vec4 v_col;\n"
    "void main() {\n"
    "  v_uv = a_uv; v_col = a_col;\n"
    "  gl_Position = vec4(a_pos * u_xform.xy + u_xform.zw, 0.0, 1.0);\n"
    "}\n";

static const char *const fs_src =
    "#version 330 core\n"
    "in vec2 v_uv;\n"
    "in vec4 v_col;\n"
    "uniform sampler2D u_atlas;\n"
    "out vec4 o_col;\n"
    "void main() {\n"
    "  if (v_uv.x < 0.0) { o_col = v_col; return; }\n"
    "  float a = texelFetch(u_atlas, ivec2(floor(v_uv)), 0).r;\n"
    "  o_col = vec4(v_col.rgb, v_col.a * a);\n"
    "}\n";

static GLuint compile(render_ctx *ctx, GLenum type, const char *src, fa_error *err)
{
    rnd_gl_funcs *f = &ctx->f;
    GLuint s = f->CreateShader(type);
    f->ShaderSource(s, 1, &src, NULL);
    f->CompileShader(s);
    GLint ok = 0;
    f->GetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        char log[256] = "";
        f->GetShaderInfoLog(s, sizeof log, NULL, log);
        fa_error_set(err, FA_EINVAL, "render.gl", "shader compile failed: %s", log);
        f->DeleteShader(s);
        return 0;
    }
    return s;
}

int rnd_gl_init(render_ctx *ctx, fa_error *err)
{
    rnd_gl_funcs *f = &ctx->f;
#define RGL_LOAD(type, name)                                                                 \
    f->name = (type)rnd_backend_proc("gl" #name);                                             \
    if (!f->name) {                                                                          \
        fa_error_set(err, FA_EINVAL, "render.gl", "GL entry point gl" #name " missing");    \
        return FA_EINVAL;                                                                    \
    }
    RGL_FUNCS(RGL_LOAD)
#undef RGL_LOAD
    GLint major = 0, minor = 0;
    f->GetIntegerv(GL_MAJOR_VERSION, &major);
    f->GetIntegerv(GL_MINOR_VERSION, &minor);
    if (major * 10 + minor < 33) {
        fa_error_set(err, FA_EINVAL, "render.gl", "GL %d.%d context, 3.3 core needed", major,
                     minor);
        return FA_EINVAL;
    }
    GLuint vs = compile(ctx, GL_VERTEX_SHADER, vs_src, err);
    if (!vs) return FA_EINVAL;
    GLuint fs = compile(ctx, GL_FRAGMENT_SHADER, fs_src, err);
    if (!fs) { f->DeleteShader(vs); return FA_EINVAL; }
    ctx->prog = f->CreateProgram();
    f->AttachShader(ctx->prog, vs);
    f->AttachShader(ctx->prog, fs);
    f->LinkProgram(ctx->prog);
    f->DeleteShader(vs);
    f->DeleteShader(fs);
    GLint ok = 0;
    f->GetProgramiv(ctx->prog, GL_LINK_STATUS, &ok);
    if (!ok) {
        char log[256] = "";
        f->GetProgramInfoLog(ctx->prog, sizeof log, NULL, log);
        fa_error_set(err, FA_EINVAL, "render.gl", "shader link failed: %s", log);
        return FA_EINVAL;
    }
    f->UseProgram(ctx->prog);
    ctx->u_xform = f->GetUniformLocation(ctx->prog, "u_xform");
    f->Uniform1i(f->GetUniformLocation(ctx->prog, "u_atlas"), 0);

    f->GenVertexArrays(1, &ctx->vao);
    f->BindVertexArray(ctx->vao);
    f->GenBuffers(1, &ctx->vbo);
    f->BindBuffer(GL_ARRAY_BUFFER, ctx->vbo);
    f->VertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, sizeof(rnd_vert),
                           (void *)offsetof(rnd_vert, x));
    f->VertexAttribPointer(1, 2, GL_FLOAT, GL_FALSE, sizeof(rnd_vert),
                           (void *)offsetof(rnd_vert, u));
    f->VertexAttribPointer(2, 4, GL_UNSIGNED_BYTE, GL_TRUE, sizeof(rnd_vert),
                           (void *)offsetof(rnd_vert, r));
    f->EnableVertexAttribArray(0);
    f->EnableVertexAttribArray(1);
    f->EnableVertexAttribArray(2);

    f->ActiveTexture(GL_TEXTURE0);
    f->GenTextures(1, &ctx->atlas_tex);
    f->BindTexture(GL_TEXTURE_2D, ctx->atlas_tex);
    f->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    f->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    f->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    f->TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    f->PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    f->TexImage2D(GL_TEXTURE_2D, 0, GL_R8, ATLAS_W, ATLAS_H, 0, GL_RED, GL_UNSIGNED_BYTE, NULL);

    f->Enable(GL_BLEND);
    f->BlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    f->Enable(GL_MULTISAMPLE);
    if (f->GetError() != GL_NO_ERROR) {
        fa_error_set(err, FA_EINVAL, "render.gl", "GL error during setup");
        return FA_EINVAL;
    }
    return FA_OK;
}

static void fb_release(render_ctx *ctx)
{
    rnd_gl_funcs *f = &ctx->f;
    if (ctx->fbo_ms) f->DeleteFramebuffers(1, &ctx->fbo_ms);
    if (ctx->fbo_rs) f->DeleteFramebuffers(1, &ctx->fbo_rs);
    if (ctx->rb_ms) f->DeleteRenderbuffers(1, &ctx->rb_ms);
    if (ctx->rb_rs) f->DeleteRenderbuffers(1, &ctx->rb_rs);
    ctx->fbo_ms = ctx->fbo_rs = ctx->rb_ms = ctx->rb_rs = 0;
    ctx->fb_w = ctx->fb_h = 0;
}

void rnd_gl_free(render_ctx *ctx)
{
    rnd_gl_funcs *f = &ctx->f;
    if (!f->DeleteProgram) return;
    fb_release(ctx);
    if (ctx->vbo) f->DeleteBuffers(1, &ctx->vbo);
    if (ctx->vao) f->DeleteVertexArrays(1, &ctx->vao);
    if (ctx->atlas_tex) f->DeleteTextures(1, &ctx->atlas_tex);
    if (ctx->prog) f->DeleteProgram(ctx->prog);
}

static int fb_ensure(render_ctx *ctx, int w, int h, fa_error *err)
{
    if (ctx->fb_w == w && ctx->fb_h == h) return FA_OK;
    rnd_gl_funcs *f = &ctx->f;
    fb_release(ctx);
    f->GenRenderbuffers(1, &ctx->rb_ms);
    f->BindRenderbuffer(GL_RENDERBUFFER, ctx->rb_ms);
    f->RenderbufferStorageMultisample(GL_RENDERBUFFER, 4, GL_RGBA8, w, h);
    f->GenFramebuffers(1, &ctx->fbo_ms);
    f->BindFramebuffer(GL_FRAMEBUFFER, ctx->fbo_ms);
    f->FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, ctx->rb_ms);
    GLenum st1 = f->CheckFramebufferStatus(GL_FRAMEBUFFER);
    f->GenRenderbuffers(1, &ctx->rb_rs);
    f->BindRenderbuffer(GL_RENDERBUFFER, ctx->rb_rs);
    f->RenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, w, h);
    f->GenFramebuffers(1, &ctx->fbo_rs);
    f->BindFramebuffer(GL_FRAMEBUFFER, ctx->fbo_rs);
    f->FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, ctx->rb_rs);
    GLenum st2 = f->CheckFramebufferStatus(GL_FRAMEBUFFER);
    if (st1 != GL_FRAMEBUFFER_COMPLETE || st2 != GL_FRAMEBUFFER_COMPLETE ||
        f->GetError() != GL_NO_ERROR) {
        fb_release(ctx);
        fa_error_set(err, FA_ENOMEM, "render.gl", "cannot create a %dx%d 4x MSAA framebuffer",
                     w, h);
        return FA_ENOMEM;
    }
    ctx->fb_w = w;
    ctx->fb_h = h;
    return FA_OK;
}

int rnd_gl_draw(render_ctx *ctx, int w, int h, unsigned char *rgb, fa_error *err)
{
    rnd_gl_funcs *f = &ctx->f;
    int tw = w < TILE_MAX ? w : TILE_MAX, th = h < TILE_MAX ? h : TILE_MAX;
    int rc = fb_ensure(ctx, tw, th, err);
    if (rc != FA_OK) return rc;

    f->UseProgram(ctx->prog);
    f->BindVertexArray(ctx->vao);
    f->BindBuffer(GL_ARRAY_BUFFER, ctx->vbo);
    size_t bytes = ctx->cv.n * sizeof(rnd_vert);
    if (bytes > ctx->vbo_cap) {
        f->BufferData(GL_ARRAY_BUFFER, (GLsizeiptr)bytes, ctx->cv.v, GL_STREAM_DRAW);
        ctx->vbo_cap = bytes;
    } else {
        /* orphan and refill */
        f->BufferData(GL_ARRAY_BUFFER, (GLsizeiptr)ctx->vbo_cap, NULL, GL_STREAM_DRAW);
        f->BufferData(GL_ARRAY_BUFFER, (GLsizeiptr)bytes, ctx->cv.v, GL_STREAM_DRAW);
        ctx->vbo_cap = bytes;
    }
    f->ActiveTexture(GL_TEXTURE0);
    f->BindTexture(GL_TEXTURE_2D, ctx->atlas_tex);
    if (ctx->atlas_dirty_y1 > ctx->atlas_dirty_y0) {
        f->PixelStorei(GL_UNPACK_ALIGNMENT, 1);
        f->TexSubImage2D(GL_TEXTURE_2D, 0, 0, ctx->atlas_dirty_y0, ATLAS_W,
                         ctx->atlas_dirty_y1 - ctx->atlas_dirty_y0, GL_RED, GL_UNSIGNED_BYTE,
                         ctx->atlas + (size_t)ctx->atlas_dirty_y0 * ATLAS_W);
        ctx->atlas_dirty_y0 = ATLAS_H;
        ctx->atlas_dirty_y1 = 0;
    }
    unsigned char *rgba_buf = malloc((size_t)tw * (size_t)th * 4);
    if (!rgba_buf) {
        fa_error_set(err, FA_ENOMEM, "render", "out of memory for the read-back buffer");
        return FA_ENOMEM;
    }
    f->PixelStorei(GL_PACK_ALIGNMENT, 4);
    for (int ty = 0; ty < h; ty += th) {
        for (int tx = 0; tx < w; tx += tw) {
            int cw = (w - tx < tw) ? w - tx : tw, ch = (h - ty < th) ? h - ty : th;
            f->BindFramebuffer(GL_FRAMEBUFFER, ctx->fbo_ms);
            f->Viewport(0, 0, cw, ch);
            f->ClearColor(1.0f, 1.0f, 1.0f, 1.0f);
            f->Clear(GL_COLOR_BUFFER_BIT);
            /* figure pixel (px, py), y down, tile origin (tx, ty) -> NDC */
            f->Uniform4f(ctx->u_xform, 2.0f / (float)cw, -2.0f / (float)ch,
                         -1.0f - 2.0f * (float)tx / (float)cw, 1.0f + 2.0f * (float)ty / (float)ch);
            if (ctx->cv.n) f->DrawArrays(GL_TRIANGLES, 0, (GLsizei)ctx->cv.n);
            f->BindFramebuffer(GL_READ_FRAMEBUFFER, ctx->fbo_ms);
            f->BindFramebuffer(GL_DRAW_FRAMEBUFFER, ctx->fbo_rs);
            f->BlitFramebuffer(0, 0, cw, ch, 0, 0, cw, ch, GL_COLOR_BUFFER_BIT, GL_NEAREST);
            f->BindFramebuffer(GL_READ_FRAMEBUFFER, ctx->fbo_rs);
            /* GL rows are bottom-up: tile rows land at image rows h - ty - ch .. h - ty */
            /* read RGBA (the renderbuffer's own format: llvmpipe's fast path), pack to RGB */
            f->ReadPixels(0, 0, cw, ch, GL_RGBA, GL_UNSIGNED_BYTE, rgba_buf);
            for (int row = 0; row < ch; row++) {
                const unsigned char *s4 = rgba_buf + (size_t)row * (size_t)cw * 4;
                unsigned char *d3 =
                    rgb + ((size_t)(h - ty - ch + row) * (size_t)w + (size_t)tx) * 3;
                for (int x = 0; x < cw; x++) {
                    d3[3 * x] = s4[4 * x];
                    d3[3 * x + 1] = s4[4 * x + 1];
                    d3[3 * x + 2] = s4[4 * x + 2];
                }
            }
        }
    }
    free(rgba_buf);
    f->BindFramebuffer(GL_FRAMEBUFFER, 0);
    GLenum e = f->GetError();
    if (e != GL_NO_ERROR) {
        fa_error_set(err, FA_EINVAL, "render.gl", "GL error 0x%x while drawing", (unsigned)e);
        return FA_EINVAL;
    }
    return FA_OK;
}

int rnd_png_encode_rgb(const unsigned char *rgb, int w, int h, unsigned char **png, size_t *len,
                       fa_error *err)
{
    png_image img;
    memset(&img, 0, sizeof img);
    img.version = PNG_IMAGE_VERSION;
    img.width = (png_uint_32)w;
    img.height = (png_uint_32)h;
    img.format = PNG_FORMAT_RGB;
#ifdef PNG_IMAGE_FLAG_FAST
    img.flags |= PNG_IMAGE_FLAG_FAST;
#endif
    /* negative row stride: the buffer holds GL's bottom-up rows; libpng flips them */
    png_int_32 stride = -(png_int_32)(w * 3);
    png_alloc_size_t size = 0;
    if (!png_image_write_to_memory(&img, NULL, &size, 0, rgb, stride, NULL)) {
        fa_error_set(err, FA_EINVAL, "render.png", "PNG encoding failed: %s", img.message);
        png_image_free(&img);
        return FA_EINVAL;
    }
    unsigned char *buf = malloc(size ? size : 1);
    if (!buf) {
        fa_error_set(err, FA_ENOMEM, "render.png", "out of memory for the PNG");
        return FA_ENOMEM;
    }
    if (!png_image_write_to_memory(&img, buf, &size, 0, rgb, stride, NULL)) {
        free(buf);
        fa_error_set(err, FA_EINVAL, "render.png", "PNG encoding failed: %s", img.message);
        png_image_free(&img);
        return FA_EINVAL;
    }
    *png = buf;
    *len = size;
    return FA_OK;
}
