/* Plot primitives (render/plot.h). */
#include "plot.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const rnd_rgba RND_C_BLACK = {0, 0, 0, 255};
const rnd_rgba RND_C_GRID = {226, 226, 226, 255};
const rnd_rgba RND_C_TEXT = {20, 20, 20, 255};
const rnd_rgba RND_C_AXIS = {40, 40, 40, 255};

/* Distinct colours (the "tab10" set) */
static const uint8_t palette[10][3] = {
    {31, 119, 180}, {214, 39, 40},  {44, 160, 44},  {255, 127, 14}, {148, 103, 189},
    {140, 86, 75},  {227, 119, 194}, {127, 127, 127}, {188, 189, 34}, {23, 190, 207}};

rnd_rgba rnd_series_rgba(int i)
{
    i = ((i % 10) + 10) % 10;
    rnd_rgba c = {palette[i][0], palette[i][1], palette[i][2], 255};
    return c;
}

void render_series_color(int i, unsigned char rgb[3])
{
    rnd_rgba c = rnd_series_rgba(i);
    rgb[0] = c.r; rgb[1] = c.g; rgb[2] = c.b;
}

rnd_rgba rnd_rgba_mix(rnd_rgba a, rnd_rgba b, float t)
{
    rnd_rgba c = {(uint8_t)lroundf(a.r + (b.r - a.r) * t), (uint8_t)lroundf(a.g + (b.g - a.g) * t),
                  (uint8_t)lroundf(a.b + (b.b - a.b) * t), (uint8_t)lroundf(a.a + (b.a - a.a) * t)};
    return c;
}

int rnd_dash_pattern(int k, float lw, float out[4])
{
    float s = lw < 1.0f ? 1.0f : lw;
    switch (((k % 4) + 4) % 4) {
    case 1: out[0] = 6 * s; out[1] = 3.5f * s; return 2;
    case 2: out[0] = 7 * s; out[1] = 2.5f * s; out[2] = 1.5f * s; out[3] = 2.5f * s; return 4;
    case 3: out[0] = 1.5f * s; out[1] = 2.0f * s; return 2;
    default: return 0;
    }
}

void rnd_fig_begin(rnd_fig *f, render_ctx *ctx, int W, int H)
{
    f->ctx = ctx;
    f->W = W;
    f->H = H;
    double s = fmin(W / 1200.0, H / 800.0);
    int fs = (int)lround(15.0 * s);
    f->fs = fs < 9 ? 9 : fs > 72 ? 72 : fs;
    f->lw = (float)f->fs / 9.0f;
    if (f->lw < 1.1f) f->lw = 1.1f;
    rnd_cv_reset(&ctx->cv);
    ctx->n_panels = 0;
}

void rnd_axis_nice(rnd_axis *a, double lo, double hi, int target, int tight)
{
    if (!isfinite(lo) || !isfinite(hi)) { lo = 0; hi = 1; }
    if (hi < lo) { double t = lo; lo = hi; hi = t; }
    if (hi - lo <= 1e-12 * fmax(fabs(lo), fabs(hi)) || hi == lo) {
        double d = fabs(lo) > 0 ? 0.1 * fabs(lo) : 1.0;
        lo -= d; hi += d;
        tight = 0;
    }
    if (target < 2) target = 2;
    double raw = (hi - lo) / target;
    double mag = pow(10.0, floor(log10(raw)));
    double n = raw / mag, step;
    if (n < 1.5) step = 1;
    else if (n < 3.0) step = 2;
    else if (n < 7.0) step = 5;
    else step = 10;
    step *= mag;
    if (!tight) {
        lo = floor(lo / step + 1e-9) * step;
        hi = ceil(hi / step - 1e-9) * step;
    }
    a->lo = lo;
    a->hi = hi;
    a->step = step;
    double m = fmax(fabs(lo), fabs(hi));
    a->exp10 = 0;
    if (m >= 1e5 || (m > 0 && m < 1e-2)) a->exp10 = 3 * (int)floor(log10(m) / 3.0);
}

void rnd_axis_label(const rnd_axis *a, double v, char *buf, size_t n)
{
    double sc = pow(10.0, a->exp10), st = a->step / sc, x = v / sc;
    int dec = (int)ceil(-log10(st) - 1e-9);
    if (dec < 0) dec = 0;
    if (dec > 8) dec = 8;
    if (fabs(x) < 0.5 * st * 1e-6) x = 0.0; /* no "-0" */
    snprintf(buf, n, "%.*f", dec, x);
    if (buf[0] == '-') { /* typographic minus */
        char tmp[64];
        snprintf(tmp, sizeof tmp, "\xe2\x88\x92%s", buf + 1);
        snprintf(buf, n, "%s", tmp);
    }
}

static const char *const sup_digits[10] = {"\xe2\x81\xb0", "\xc2\xb9", "\xc2\xb2", "\xc2\xb3",
                                           "\xe2\x81\xb4", "\xe2\x81\xb5", "\xe2\x81\xb6",
                                           "\xe2\x81\xb7", "\xe2\x81\xb8", "\xe2\x81\xb9"};

void rnd_unit_pretty(char *buf, size_t n, const char *unit)
{
    size_t o = 0;
    buf[0] = 0;
    for (const char *s = unit ? unit : ""; *s && o + 4 < n; s++) {
        const char *rep = NULL;
        char one[2] = {*s, 0};
        if (*s == '^' && s[1] >= '0' && s[1] <= '9') { rep = sup_digits[s[1] - '0']; s++; }
        else if (*s == '^' && s[1] == '-' && s[2] >= '0' && s[2] <= '9') {
            o += (size_t)snprintf(buf + o, n - o, "\xe2\x81\xbb%s", sup_digits[s[2] - '0']);
            s += 2;
            continue;
        } else if (*s == '*') rep = "\xc2\xb7";
        else rep = one;
        o += (size_t)snprintf(buf + o, n - o, "%s", rep);
    }
}

void rnd_axis_title(char *buf, size_t n, const char *name, const char *unit, int exp10)
{
    char u[96] = "", e[48] = "";
    rnd_unit_pretty(u, sizeof u, unit);
    int has_unit = u[0] && strcmp(u, "1") != 0 && strcmp(u, "-") != 0;
    if (exp10) {
        size_t o = (size_t)snprintf(e, sizeof e, "10");
        int v = exp10;
        if (v < 0) { o += (size_t)snprintf(e + o, sizeof e - o, "\xe2\x81\xbb"); v = -v; }
        char d[16];
        snprintf(d, sizeof d, "%d", v);
        for (char *c = d; *c; c++)
            o += (size_t)snprintf(e + o, sizeof e - o, "%s", sup_digits[*c - '0']);
    }
    if (exp10 && has_unit) snprintf(buf, n, "%s [%s %s]", name, e, u);
    else if (exp10) snprintf(buf, n, "%s [%s]", name, e);
    else if (has_unit) snprintf(buf, n, "%s [%s]", name, u);
    else snprintf(buf, n, "%s", name);
}

float rnd_panel_px(const rnd_panel *p, double x)
{
    return (float)(p->x0 + (x - p->xa.lo) / (p->xa.hi - p->xa.lo) * (p->x1 - p->x0));
}

float rnd_panel_py(const rnd_panel *p, double y)
{
    return (float)(p->y1 - (y - p->ya.lo) / (p->ya.hi - p->ya.lo) * (p->y1 - p->y0));
}

void rnd_fig_text(rnd_fig *f, float x, float y, const char *s, float scale, int face, rnd_rgba col,
                  float ha, float va)
{
    int px = (int)lroundf(f->fs * scale);
    if (px < 6) px = 6;
    rnd_text_draw(f->ctx, x, y, s, px, face, col, ha, va, 0);
}

void rnd_fig_title(rnd_fig *f, const char *title, const char *subtitle)
{
    rnd_fig_text(f, f->W * 0.5f, f->fs * 0.6f, title, 1.25f, FONT_BOLD, RND_C_TEXT, 0.5f, 0.0f);
    if (subtitle && *subtitle)
        rnd_fig_text(f, f->W * 0.5f, f->fs * 2.35f, subtitle, 0.9f, FONT_REGULAR, RND_C_TEXT, 0.5f,
                     0.0f);
}

static double tick_first(const rnd_axis *a)
{
    return ceil(a->lo / a->step - 1e-9) * a->step;
}

float rnd_fig_left_margin(rnd_fig *f, const rnd_panel *ps, int n)
{
    float wmax = 0;
    for (int i = 0; i < n; i++) {
        const rnd_axis *a = &ps[i].ya;
        for (double v = tick_first(a); v <= a->hi + 1e-9 * a->step; v += a->step) {
            char b[64];
            rnd_axis_label(a, v, b, sizeof b);
            float w = rnd_text_width(f->ctx, b, f->fs, FONT_REGULAR);
            if (w > wmax) wmax = w;
        }
    }
    return wmax + f->fs * 2.6f;
}

void rnd_fig_stack(rnd_fig *f, rnd_panel *ps, int n, float top, float bottom, float right)
{
    float left = rnd_fig_left_margin(f, ps, n);
    float xlab = f->fs * 3.2f; /* tick labels + x title under the bottom panel */
    float gap = f->fs * 0.9f;
    float avail = (bottom - xlab) - top - gap * (n - 1);
    float hp = avail / n;
    for (int i = 0; i < n; i++) {
        ps[i].x0 = floorf(left) + 0.5f;
        ps[i].x1 = floorf(f->W - right) + 0.5f;
        ps[i].y0 = floorf(top + i * (hp + gap)) + 0.5f;
        ps[i].y1 = floorf(top + i * (hp + gap) + hp) + 0.5f;
        ps[i].xlabels = (i == n - 1);
    }
}

void rnd_panel_grid(rnd_fig *f, const rnd_panel *p)
{
    float w = fmaxf(1.0f, f->lw * 0.6f);
    for (double v = tick_first(&p->xa); v <= p->xa.hi + 1e-9 * p->xa.step; v += p->xa.step) {
        float x = rnd_panel_px(p, v);
        rnd_cv_seg(&f->ctx->cv, x, p->y0, x, p->y1, w, RND_C_GRID);
    }
    for (double v = tick_first(&p->ya); v <= p->ya.hi + 1e-9 * p->ya.step; v += p->ya.step) {
        float y = rnd_panel_py(p, v);
        rnd_cv_seg(&f->ctx->cv, p->x0, y, p->x1, y, w, RND_C_GRID);
    }
    if (p->ya.lo < 0 && p->ya.hi > 0) { /* zero line slightly stronger */
        rnd_rgba z = {170, 170, 170, 255};
        float y = rnd_panel_py(p, 0.0);
        rnd_cv_seg(&f->ctx->cv, p->x0, y, p->x1, y, w, z);
    }
}

void rnd_panel_record(rnd_fig *f, const rnd_panel *p)
{
    render_ctx *c = f->ctx;
    if (c->n_panels >= RENDER_MAX_PANELS) return;
    render_panel_info *i = &c->panels[c->n_panels++];
    i->x0 = (int)floorf(p->x0); i->y0 = (int)floorf(p->y0);
    i->x1 = (int)floorf(p->x1); i->y1 = (int)floorf(p->y1);
    i->xlo = p->xa.lo; i->xhi = p->xa.hi; i->ylo = p->ya.lo; i->yhi = p->ya.hi;
}

void rnd_panel_frame(rnd_fig *f, const rnd_panel *p)
{
    rnd_canvas *cv = &f->ctx->cv;
    float w = fmaxf(1.0f, f->lw * 0.75f), tk = f->fs * 0.4f;
    rnd_cv_seg(cv, p->x0, p->y0, p->x1, p->y0, w, RND_C_AXIS);
    rnd_cv_seg(cv, p->x0, p->y1, p->x1, p->y1, w, RND_C_AXIS);
    rnd_cv_seg(cv, p->x0, p->y0, p->x0, p->y1, w, RND_C_AXIS);
    rnd_cv_seg(cv, p->x1, p->y0, p->x1, p->y1, w, RND_C_AXIS);
    char b[64];
    for (double v = tick_first(&p->xa); v <= p->xa.hi + 1e-9 * p->xa.step; v += p->xa.step) {
        float x = rnd_panel_px(p, v);
        rnd_cv_seg(cv, x, p->y1, x, p->y1 - tk, w, RND_C_AXIS);
        rnd_cv_seg(cv, x, p->y0, x, p->y0 + tk, w, RND_C_AXIS);
        if (p->xlabels) {
            rnd_axis_label(&p->xa, v, b, sizeof b);
            rnd_fig_text(f, x, p->y1 + f->fs * 0.45f, b, 1.0f, FONT_REGULAR, RND_C_TEXT, 0.5f,
                         0.0f);
        }
    }
    for (double v = tick_first(&p->ya); v <= p->ya.hi + 1e-9 * p->ya.step; v += p->ya.step) {
        float y = rnd_panel_py(p, v);
        rnd_cv_seg(cv, p->x0, y, p->x0 + tk, y, w, RND_C_AXIS);
        rnd_cv_seg(cv, p->x1, y, p->x1 - tk, y, w, RND_C_AXIS);
        rnd_axis_label(&p->ya, v, b, sizeof b);
        rnd_fig_text(f, p->x0 - f->fs * 0.4f, y, b, 1.0f, FONT_REGULAR, RND_C_TEXT, 1.0f, 0.5f);
    }
    if (p->ytitle[0]) {
        float wmax = rnd_fig_left_margin(f, p, 1) - f->fs * 2.6f;
        rnd_text_draw(f->ctx, p->x0 - wmax - f->fs * 1.0f, 0.5f * (p->y0 + p->y1), p->ytitle, f->fs,
                      FONT_REGULAR, RND_C_TEXT, 0.5f, 1.0f, 1);
    }
    if (p->xlabels && p->xtitle[0])
        rnd_fig_text(f, 0.5f * (p->x0 + p->x1), p->y1 + f->fs * 1.85f, p->xtitle, 1.0f,
                     FONT_REGULAR, RND_C_TEXT, 0.5f, 0.0f);
    rnd_panel_record(f, p);
}

void rnd_plot_series(rnd_fig *f, const rnd_panel *p, const double *x, const double *y, size_t n,
                     int color, int dash, float wmul)
{
    float *xs = malloc(n * sizeof *xs), *ys = malloc(n * sizeof *ys);
    if (!xs || !ys) { free(xs); free(ys); f->ctx->cv.oom = 1; return; }
    for (size_t i = 0; i < n; i++) {
        xs[i] = isfinite(x[i]) ? rnd_panel_px(p, x[i]) : NAN;
        ys[i] = isfinite(y[i]) ? rnd_panel_py(p, y[i]) : NAN;
    }
    float d[4], clip[4] = {p->x0, p->y0, p->x1, p->y1};
    float w = f->lw * (wmul > 0 ? wmul : 1.0f);
    int nd = rnd_dash_pattern(dash, w, d);
    rnd_cv_polyline(&f->ctx->cv, xs, ys, n, w, rnd_series_rgba(color), d, nd, clip);
    free(xs);
    free(ys);
}

static float clampf(float v, float lo, float hi) { return v < lo ? lo : v > hi ? hi : v; }

void rnd_plot_fill(rnd_fig *f, const rnd_panel *p, const double *x, const double *ylo,
                   const double *yhi, size_t n, rnd_rgba col)
{
    for (size_t i = 0; i + 1 < n; i++) {
        if (!isfinite(x[i]) || !isfinite(x[i + 1]) || !isfinite(ylo[i]) || !isfinite(yhi[i]) ||
            !isfinite(ylo[i + 1]) || !isfinite(yhi[i + 1]))
            continue;
        float xa = clampf(rnd_panel_px(p, x[i]), p->x0, p->x1);
        float xb = clampf(rnd_panel_px(p, x[i + 1]), p->x0, p->x1);
        float a0 = clampf(rnd_panel_py(p, ylo[i]), p->y0, p->y1),
              a1 = clampf(rnd_panel_py(p, yhi[i]), p->y0, p->y1);
        float b0 = clampf(rnd_panel_py(p, ylo[i + 1]), p->y0, p->y1),
              b1 = clampf(rnd_panel_py(p, yhi[i + 1]), p->y0, p->y1);
        rnd_cv_tri(&f->ctx->cv, xa, a0, xb, b0, xb, b1, col);
        rnd_cv_tri(&f->ctx->cv, xa, a0, xb, b1, xa, a1, col);
    }
}

void rnd_plot_hline(rnd_fig *f, const rnd_panel *p, double y, rnd_rgba col, int dash)
{
    if (y < p->ya.lo || y > p->ya.hi) return;
    float py = rnd_panel_py(p, y), xs[2] = {p->x0, p->x1}, ys[2] = {py, py}, d[4];
    int nd = rnd_dash_pattern(dash, f->lw, d);
    rnd_cv_polyline(&f->ctx->cv, xs, ys, 2, f->lw, col, d, nd, NULL);
}

void rnd_plot_legend(rnd_fig *f, const rnd_panel *p, const rnd_legend_item *it, int n, int corner)
{
    if (n <= 0) return;
    float wmax = 0, lh = f->fs * 1.35f, sw = f->fs * 2.4f, pad = f->fs * 0.5f;
    for (int i = 0; i < n; i++) {
        float w = rnd_text_width(f->ctx, it[i].label, f->fs, FONT_REGULAR);
        if (w > wmax) wmax = w;
    }
    float bw = pad * 3 + sw + wmax, bh = pad * 2 + lh * n;
    float bx = (corner & 1) ? p->x0 + pad : p->x1 - pad - bw;
    float by = (corner & 2) ? p->y1 - pad - bh : p->y0 + pad;
    rnd_rgba bg = {255, 255, 255, 235}, edge = {160, 160, 160, 255};
    rnd_cv_rect(&f->ctx->cv, bx, by, bx + bw, by + bh, bg);
    float w = fmaxf(1.0f, f->lw * 0.6f);
    rnd_cv_seg(&f->ctx->cv, bx, by, bx + bw, by, w, edge);
    rnd_cv_seg(&f->ctx->cv, bx, by + bh, bx + bw, by + bh, w, edge);
    rnd_cv_seg(&f->ctx->cv, bx, by, bx, by + bh, w, edge);
    rnd_cv_seg(&f->ctx->cv, bx + bw, by, bx + bw, by + bh, w, edge);
    for (int i = 0; i < n; i++) {
        float cy = by + pad + lh * (i + 0.5f);
        rnd_rgba col = rnd_series_rgba(it[i].color);
        if (it[i].fill) {
            rnd_rgba lc = rnd_rgba_mix(col, (rnd_rgba){255, 255, 255, 255}, 0.65f);
            rnd_cv_rect(&f->ctx->cv, bx + pad, cy - f->fs * 0.35f, bx + pad + sw,
                        cy + f->fs * 0.35f, lc);
        } else {
            float xs[2] = {bx + pad, bx + pad + sw}, ys[2] = {cy, cy}, d[4];
            int nd = rnd_dash_pattern(it[i].dash, f->lw, d);
            rnd_cv_polyline(&f->ctx->cv, xs, ys, 2, f->lw, col, d, nd, NULL);
        }
        rnd_fig_text(f, bx + pad * 2 + sw, cy, it[i].label, 1.0f, FONT_REGULAR, RND_C_TEXT, 0.0f,
                     0.5f);
    }
}

void rnd_plot_annotate(rnd_fig *f, const rnd_panel *p, double x, double y, const char *text,
                       int color)
{
    float px = rnd_panel_px(p, x), py = rnd_panel_py(p, y);
    if (px < p->x0 || px > p->x1 || py < p->y0 || py > p->y1) return;
    rnd_rgba col = rnd_series_rgba(color);
    rnd_cv_circle(&f->ctx->cv, px, py, f->lw * 2.2f, col);
    float ha = (px > 0.5f * (p->x0 + p->x1)) ? 1.0f : 0.0f;
    float dx = ha > 0.5f ? -f->fs * 0.6f : f->fs * 0.6f;
    float va = (py < p->y0 + f->fs * 2.0f) ? 0.0f : 1.0f;
    float dy = va > 0.5f ? -f->fs * 0.4f : f->fs * 0.4f;
    rnd_fig_text(f, px + dx, py + dy, text, 0.9f, FONT_REGULAR, RND_C_TEXT, ha, va);
}
