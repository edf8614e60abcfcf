/* The vertex canvas: every figure is one triangle list in figure pixels, drawn in order by
 * one draw call.  Lines are thickened on the CPU (dashes walked by arc length). */
#include "internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

void rnd_cv_reset(rnd_canvas *c) { c->n = 0; c->oom = 0; }

void rnd_cv_free(rnd_canvas *c)
{
    free(c->v);
    memset(c, 0, sizeof *c);
}

static rnd_vert *cv_push(rnd_canvas *c, size_t k)
{
    if (c->n + k > c->cap) {
        size_t cap = c->cap ? c->cap : 4096;
        while (cap < c->n + k) cap *= 2;
        rnd_vert *nv = realloc(c->v, cap * sizeof *nv);
        if (!nv) { c->oom = 1; return NULL; }
        c->v = nv;
        c->cap = cap;
    }
    rnd_vert *v = c->v + c->n;
    c->n += k;
    return v;
}

static void setv(rnd_vert *v, float x, float y, rnd_rgba col)
{
    v->x = x; v->y = y; v->u = -1.0f; v->v = -1.0f;
    v->r = col.r; v->g = col.g; v->b = col.b; v->a = col.a;
}

void rnd_cv_tri(rnd_canvas *c, float x0, float y0, float x1, float y1, float x2, float y2,
                rnd_rgba col)
{
    rnd_vert *v = cv_push(c, 3);
    if (!v) return;
    setv(v, x0, y0, col); setv(v + 1, x1, y1, col); setv(v + 2, x2, y2, col);
}

void rnd_cv_tri3(rnd_canvas *c, const float *xy, const rnd_rgba *cols)
{
    rnd_vert *v = cv_push(c, 3);
    if (!v) return;
    for (int i = 0; i < 3; i++) setv(v + i, xy[2 * i], xy[2 * i + 1], cols[i]);
}

void rnd_cv_rect(rnd_canvas *c, float x0, float y0, float x1, float y1, rnd_rgba col)
{
    rnd_cv_tri(c, x0, y0, x1, y0, x1, y1, col);
    rnd_cv_tri(c, x0, y0, x1, y1, x0, y1, col);
}

/* A thick segment with square caps (half a width beyond each end) so polylines join. */
void rnd_cv_seg(rnd_canvas *c, float x0, float y0, float x1, float y1, float w, rnd_rgba col)
{
    float dx = x1 - x0, dy = y1 - y0, len = sqrtf(dx * dx + dy * dy);
    if (!(len > 1e-6f)) return;
    float h = 0.5f * w;
    dx /= len; dy /= len;
    float ex = dx * h, ey = dy * h, nx = -dy * h, ny = dx * h;
    float ax = x0 - ex, ay = y0 - ey, bx = x1 + ex, by = y1 + ey;
    rnd_cv_tri(c, ax + nx, ay + ny, bx + nx, by + ny, bx - nx, by - ny, col);
    rnd_cv_tri(c, ax + nx, ay + ny, bx - nx, by - ny, ax - nx, ay - ny, col);
}

/* Liang-Barsky clip of a segment to clip[4] = x0, y0, x1, y1.  Returns 0 when outside. */
static int clip_seg(const float *clip, float *x0, float *y0, float *x1, float *y1)
{
    float t0 = 0.0f, t1 = 1.0f, dx = *x1 - *x0, dy = *y1 - *y0;
    const float p[4] = {-dx, dx, -dy, dy};
    const float q[4] = {*x0 - clip[0], clip[2] - *x0, *y0 - clip[1], clip[3] - *y0};
    for (int i = 0; i < 4; i++) {
        if (p[i] == 0.0f) {
            if (q[i] < 0.0f) return 0;
        } else {
            float t = q[i] / p[i];
            if (p[i] < 0.0f) { if (t > t1) return 0; if (t > t0) t0 = t; }
            else { if (t < t0) return 0; if (t < t1) t1 = t; }
        }
    }
    float ax = *x0 + t0 * dx, ay = *y0 + t0 * dy, bx = *x0 + t1 * dx, by = *y0 + t1 * dy;
    *x0 = ax; *y0 = ay; *x1 = bx; *y1 = by;
    return 1;
}

typedef struct {
    const float *dash;
    int ndash, idx;
    float left; /* length left in the current dash entry */
} dash_state;

static void dashed_seg(rnd_canvas *c, dash_state *ds, float x0, float y0, float x1, float y1,
                       float w, rnd_rgba col)
{
    if (!ds->dash || ds->ndash == 0) { rnd_cv_seg(c, x0, y0, x1, y1, w, col); return; }
    float dx = x1 - x0, dy = y1 - y0, len = sqrtf(dx * dx + dy * dy), pos = 0.0f;
    if (!(len > 0.0f)) return;
    dx /= len; dy /= len;
    while (pos < len) {
        float step = fminf(ds->left, len - pos);
        if ((ds->idx & 1) == 0) {
            /* "on" entry: butt ends inside a dash (no cap growth for short dashes) */
            float ax = x0 + dx * pos, ay = y0 + dy * pos;
            float bx = x0 + dx * (pos + step), by = y0 + dy * (pos + step);
            float h = 0.5f * w, nx = -dy * h, ny = dx * h;
            rnd_cv_tri(c, ax + nx, ay + ny, bx + nx, by + ny, bx - nx, by - ny, col);
            rnd_cv_tri(c, ax + nx, ay + ny, bx - nx, by - ny, ax - nx, ay - ny, col);
        }
        pos += step;
        ds->left -= step;
        if (ds->left <= 1e-6f) {
            ds->idx = (ds->idx + 1) % ds->ndash;
            ds->left = ds->dash[ds->idx];
        }
    }
}

void rnd_cv_polyline(rnd_canvas *c, const float *xs, const float *ys, size_t n, float w,
                     rnd_rgba col, const float *dash, int ndash, const float *clip)
{
    dash_state ds = {dash, ndash, 0, (dash && ndash) ? dash[0] : 0.0f};
    int have = 0;
    float px = 0, py = 0;
    for (size_t i = 0; i < n; i++) {
        float x = xs[i], y = ys[i];
        if (!isfinite(x) || !isfinite(y)) { have = 0; continue; }
        if (!have) { px = x; py = y; have = 1; continue; }
        /* skip points closer than 0.4 px to the last one drawn (dense histories) */
        float dx = x - px, dy = y - py;
        if (dx * dx + dy * dy < 0.16f && i + 1 < n) continue;
        float ax = px, ay = py, bx = x, by = y;
        if (!clip || clip_seg(clip, &ax, &ay, &bx, &by)) dashed_seg(c, &ds, ax, ay, bx, by, w, col);
        px = x; py = y;
    }
}

void rnd_cv_circle(rnd_canvas *c, float cx, float cy, float rad, rnd_rgba col)
{
    const int n = 32;
    for (int i = 0; i < n; i++) {
        float a0 = 2.0f * (float)FA_PI * (float)i / (float)n;
        float a1 = 2.0f * (float)FA_PI * (float)(i + 1) / (float)n;
        rnd_cv_tri(c, cx, cy, cx + rad * cosf(a0), cy + rad * sinf(a0), cx + rad * cosf(a1),
                   cy + rad * sinf(a1), col);
    }
}

void rnd_cv_arrow(rnd_canvas *c, float x0, float y0, float x1, float y1, float w, float head,
                  rnd_rgba col)
{
    float dx = x1 - x0, dy = y1 - y0, len = sqrtf(dx * dx + dy * dy);
    if (!(len > 1e-3f)) return;
    dx /= len; dy /= len;
    if (head > 0.6f * len) head = 0.6f * len;
    float bx = x1 - dx * head, by = y1 - dy * head;
    float h = 0.5f * w, nx = -dy * h, ny = dx * h;
    rnd_cv_tri(c, x0 + nx, y0 + ny, bx + nx, by + ny, bx - nx, by - ny, col);
    rnd_cv_tri(c, x0 + nx, y0 + ny, bx - nx, by - ny, x0 - nx, y0 - ny, col);
    float hw = 0.45f * head;
    rnd_cv_tri(c, x1, y1, bx - dy * hw, by + dx * hw, bx + dy * hw, by - dx * hw, col);
}
