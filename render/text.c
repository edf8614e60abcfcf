/* Text: FreeType (one FT_Library per render_ctx) with the DejaVu fonts; anti-aliased glyph
 * bitmaps packed into one R8 atlas texture per context and drawn as pixel-aligned textured
 * quads (texelFetch, so a glyph's pixels are its bitmap exactly, wherever it sits in the atlas
 * — images do not depend on the cache history). */
#include "internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define FONT_DIR "/usr/share/fonts/truetype/dejavu/"
static const char *const font_files[2] = {FONT_DIR "DejaVuSans.ttf",
                                          FONT_DIR "DejaVuSans-Bold.ttf"};

int rnd_text_init(render_ctx *ctx, fa_error *err)
{
    if (FT_Init_FreeType(&ctx->ft)) {
        ctx->ft = NULL;
        fa_error_set(err, FA_EINVAL, "render.font", "FT_Init_FreeType failed");
        return FA_EINVAL;
    }
    const char *dir = getenv("FLEXASCENT_FONT_DIR");
    for (int i = 0; i < 2; i++) {
        char path[512];
        if (dir && *dir) {
            const char *base = strrchr(font_files[i], '/') + 1;
            snprintf(path, sizeof path, "%s/%s", dir, base);
        } else {
            snprintf(path, sizeof path, "%s", font_files[i]);
        }
        if (FT_New_Face(ctx->ft, path, 0, &ctx->face[i])) {
            ctx->face[i] = NULL;
            fa_error_set(err, FA_EINVAL, "render.font",
                         "cannot open font %s (Debian package fonts-dejavu-core)", path);
            return FA_EINVAL;
        }
        ctx->cur_size[i] = 0;
    }
    ctx->atlas = calloc((size_t)ATLAS_W * ATLAS_H, 1);
    ctx->slots = calloc(GLYPH_SLOTS, sizeof *ctx->slots);
    if (!ctx->atlas || !ctx->slots) {
        fa_error_set(err, FA_ENOMEM, "render", "out of memory for the glyph atlas");
        return FA_ENOMEM;
    }
    rnd_text_atlas_clear(ctx);
    return FA_OK;
}

void rnd_text_free(render_ctx *ctx)
{
    for (int i = 0; i < 2; i++)
        if (ctx->face[i]) FT_Done_Face(ctx->face[i]);
    if (ctx->ft) FT_Done_FreeType(ctx->ft);
    free(ctx->atlas);
    free(ctx->slots);
    ctx->atlas = NULL;
    ctx->slots = NULL;
}

void rnd_text_atlas_clear(render_ctx *ctx)
{
    if (ctx->slots) memset(ctx->slots, 0, GLYPH_SLOTS * sizeof *ctx->slots);
    if (ctx->atlas) memset(ctx->atlas, 0, (size_t)ATLAS_W * ATLAS_H);
    ctx->shelf_x = 1;
    ctx->shelf_y = 1;
    ctx->shelf_h = 0;
    ctx->atlas_dirty_y0 = 0;
    ctx->atlas_dirty_y1 = ATLAS_H;
    ctx->atlas_full = 0;
    ctx->atlas_resets++;
}

static uint32_t utf8_next(const char **ps)
{
    const unsigned char *s = (const unsigned char *)*ps;
    uint32_t c = s[0];
    int n = 0;
    if (c < 0x80) n = 0;
    else if ((c & 0xE0) == 0xC0) { c &= 0x1F; n = 1; }
    else if ((c & 0xF0) == 0xE0) { c &= 0x0F; n = 2; }
    else if ((c & 0xF8) == 0xF0) { c &= 0x07; n = 3; }
    else { *ps += 1; return 0xFFFD; }
    for (int i = 1; i <= n; i++) {
        if ((s[i] & 0xC0) != 0x80) { *ps += i; return 0xFFFD; }
        c = (c << 6) | (s[i] & 0x3F);
    }
    *ps += n + 1;
    return c;
}

static const rnd_glyph_slot *glyph_get(render_ctx *ctx, int face, int px, uint32_t cp)
{
    static const rnd_glyph_slot empty = {0};
    FT_Face f = ctx->face[face];
    FT_UInt gi = FT_Get_Char_Index(f, cp);
    uint32_t h = (gi * 2654435761u) ^ ((uint32_t)px * 40503u) ^ ((uint32_t)face * 977u);
    for (uint32_t probe = 0; probe < GLYPH_SLOTS; probe++) {
        rnd_glyph_slot *s = &ctx->slots[(h + probe) & (GLYPH_SLOTS - 1)];
        if (s->used) {
            if (s->key_glyph == gi + 1 && s->key_size == px && s->key_face == face) return s;
            continue;
        }
        if (probe > GLYPH_SLOTS / 2) break; /* table too full */
        if (ctx->cur_size[face] != (unsigned)px) {
            if (FT_Set_Pixel_Sizes(f, 0, (FT_UInt)px)) return &empty;
            ctx->cur_size[face] = (unsigned)px;
        }
        if (FT_Load_Glyph(f, gi, FT_LOAD_DEFAULT) ||
            FT_Render_Glyph(f->glyph, FT_RENDER_MODE_NORMAL))
            return &empty;
        FT_Bitmap *bm = &f->glyph->bitmap;
        int w = (int)bm->width, hh = (int)bm->rows;
        if (ctx->shelf_x + w + 1 > ATLAS_W) {
            ctx->shelf_x = 1;
            ctx->shelf_y += ctx->shelf_h + 1;
            ctx->shelf_h = 0;
        }
        if (ctx->shelf_y + hh + 1 > ATLAS_H || w + 2 > ATLAS_W) {
            ctx->atlas_full = 1;
            return &empty;
        }
        s->used = 1;
        s->key_glyph = gi + 1;
        s->key_size = (uint16_t)px;
        s->key_face = (uint8_t)face;
        s->left = (int16_t)f->glyph->bitmap_left;
        s->top = (int16_t)f->glyph->bitmap_top;
        s->w = (uint16_t)w;
        s->h = (uint16_t)hh;
        s->ax = (uint16_t)ctx->shelf_x;
        s->ay = (uint16_t)ctx->shelf_y;
        s->advance = (int32_t)f->glyph->advance.x;
        for (int row = 0; row < hh; row++) /* rows copied by width (pitch may be larger) */
            memcpy(ctx->atlas + (size_t)(s->ay + row) * ATLAS_W + s->ax,
                   bm->buffer + (ptrdiff_t)row * bm->pitch, (size_t)w);
        if (s->ay < ctx->atlas_dirty_y0) ctx->atlas_dirty_y0 = s->ay;
        if (s->ay + hh > ctx->atlas_dirty_y1) ctx->atlas_dirty_y1 = s->ay + hh;
        ctx->shelf_x += w + 1;
        if (hh > ctx->shelf_h) ctx->shelf_h = hh;
        return s;
    }
    ctx->atlas_full = 1;
    return &empty;
}

float rnd_text_width(render_ctx *ctx, const char *s, int px, int face)
{
    long pen = 0;
    while (s && *s) {
        uint32_t cp = utf8_next(&s);
        pen += glyph_get(ctx, face, px, cp)->advance;
    }
    return (float)((pen + 32) >> 6);
}

static void glyph_quad(rnd_canvas *c, const rnd_glyph_slot *g, int ox, int oy, int penx, int rot,
                       rnd_rgba col)
{
    if (g->w == 0 || g->h == 0) return;
    /* text space: x right, y down, origin at the baseline start */
    int tx0 = penx + g->left, ty0 = -g->top, tx1 = tx0 + g->w, ty1 = ty0 + g->h;
    float u0 = g->ax, v0 = g->ay, u1 = (float)(g->ax + g->w), v1 = (float)(g->ay + g->h);
    float X[4], Y[4];
    const int cx[4] = {tx0, tx1, tx1, tx0}, cy[4] = {ty0, ty0, ty1, ty1};
    for (int i = 0; i < 4; i++) {
        if (rot) { X[i] = (float)(ox + cy[i]); Y[i] = (float)(oy - cx[i]); }
        else { X[i] = (float)(ox + cx[i]); Y[i] = (float)(oy + cy[i]); }
    }
    const float U[4] = {u0, u1, u1, u0}, V[4] = {v0, v0, v1, v1};
    static const int idx[6] = {0, 1, 2, 0, 2, 3};
    size_t need = c->n + 6;
    if (need > c->cap) {
        size_t cap = c->cap ? c->cap : 4096;
        while (cap < need) cap *= 2;
        rnd_vert *nv = realloc(c->v, cap * sizeof *nv);
        if (!nv) { c->oom = 1; return; }
        c->v = nv;
        c->cap = cap;
    }
    for (int k = 0; k < 6; k++) {
        rnd_vert *v = &c->v[c->n++];
        int i = idx[k];
        v->x = X[i]; v->y = Y[i]; v->u = U[i]; v->v = V[i];
        v->r = col.r; v->g = col.g; v->b = col.b; v->a = col.a;
    }
}

void rnd_text_draw(render_ctx *ctx, float x, float y, const char *s, int px, int face, rnd_rgba col,
                   float ha, float va, int rot90)
{
    if (!s || !*s) return;
    float w = rnd_text_width(ctx, s, px, face);
    float cap = 0.73f * (float)px, desc = 0.24f * (float)px;
    float base_off = cap - va * (cap + desc); /* baseline offset from the anchor, along "down" */
    int ox, oy;
    if (rot90) { /* text "down" is screen +x, text "right" is screen -y */
        ox = (int)lroundf(x + base_off);
        oy = (int)lroundf(y + ha * w);
    } else {
        ox = (int)lroundf(x - ha * w);
        oy = (int)lroundf(y + base_off);
    }
    long pen = 0;
    while (*s) {
        uint32_t cp = utf8_next(&s);
        const rnd_glyph_slot *g = glyph_get(ctx, face, px, cp);
        glyph_quad(&ctx->cv, g, ox, oy, (int)((pen + 32) >> 6), rot90, col);
        pen += g->advance;
    }
}
