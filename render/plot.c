/* Plot primitives (render/plot.h). */
#include "plot.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const rgba C_BLACK = {0, 0, 0, 255};
const rgba C_GRID = {226, 226, 226, 255};
const rgba C_TEXT = {20, 20, 20, 255};
const rgba C_AXIS = {40, 40, 40, 255};

/* Distinct colours (the "tab10" set) */
static const uint8_t palette[10][3] = {
    {31, 119, 180}, {214, 39, 40},  {44, 160, 44},  {255, 127, 14}, {148, 103, 189},
    {140, 86, 75},  {227, 119, 194}, {127, 127, 127}, {188, 189, 34}, {23, 190, 207}};

rgba series_rgba(int i)
{
    i = ((i % 10) + 10) % 10;
    rgba c = {palette[i][0], palette[i][1], palette[i][2], 255};
    return c;
}

void render_series_color(int i, unsigned char rgb[3])
{
    rgba c = series_rgba(i);
    rgb[0] = c.r; rgb[1] = c.g; rgb[2] = c.b;
}

rgba rgba_mix(rgba a, rgba b, float t)
{
    rgba c = {(uint8_t)lroundf(a.r + (b.r - a.r) * t), (uint8_t)lroundf(a.g + (b.g - a.g) * t),
              (uint8_t)lroundf(a.b + (b.b - a.b) * t), (uint8_t)lroundf(a.a + (b.a - a.a) * t)};
    return c;
}

int dash_pattern(int k, float lw, float out[4])
{
    float s = lw < 1.0f ? 1.0f : lw;
    switch (((k % 4) + 4) % 4) {
    case 1: out[0] = 6 * s; out[1] = 3.5f * s; return 2;
    case 2: out[0] = 7 * s; out[1] = 2.5f * s; out[2] = 1.5f * s; out[3] = 2.5f * s; return 4;
    case 3: out[0] = 1.5f * s; out[1] = 2.0f * s; return 2;
    default: return 0;
    }
}

void fig_begin(fig *f, render_ctx *ctx, int W, int H)
{
    f->ctx = ctx;
    f->W = W;
    f->H = H;
    double s = fmin(W / 1200.0, H / 800.0);
    int fs = (int)lround(15.0 * s);
    f->fs = fs < 9 ? 9 : fs > 72 ? 72 : fs;
    f->lw = (float)f->fs / 9.0f;
    if (f->lw < 1.1f) f->lw = 1.1f;
    cv_reset(&ctx->cv);
    ctx->n_panels = 0;
}

void axis_nice(axis *a, double lo, double hi, int target, int tight)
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

void axis_label(const axis *a, double v, char *buf, size_t n)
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

void unit_pretty(char *buf, size_t n, const char *unit)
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

void axis_title(char *buf, size_t n, const char *name, const char *unit, int exp10)
{
    char u[96] = "", e[48] = "";
    unit_pretty(u, sizeof u, unit);
    int has_unit = u[0] && strcmp(u, "1") != 0 && strcmp(u, "-") != 0;
    if (exp10) {
        size_t o = (size_t)snprintf(e, sizeof e, "10");
        int v = exp10;
        if (v < 0) { o += (size_t)snprintf(e + o, sizeof e - o, "\xe2\x81\xbb"); v = -v; }
        char d[16];
        snprintf(d, sizeof d, "%d", v);
        for (char *c = d; *c; c++) o += (size_t)snprintf(e + o, sizeof e - o, "%s", sup_digits[*c - '0']);
    }
    if (exp10 && has_unit) snprintf(buf, n, "%s [%s %s]", name, e, u);
    else if (exp10) snprintf(buf, n, "%s [%s]", name, e);
    else if (has_unit) snprintf(buf, n, "%s [%s]", name, u);
    else snprintf(buf, n, "%s", name);
}

float panel_px(const panel *p, double x)
{
    return (float)(p->x0 + (x - p->xa.lo) / (p->xa.hi - p->xa.lo) * (p->x1 - p->x0));
}

float panel_py(const panel *p, double y)
{
    return (float)(p->y1 - (y - p->ya.lo) / (p->ya.hi - p->ya.lo) * (p->y1 - p->y0));
}

void fig_text(fig *f, float x, float y, const char *s, float scale, int face, rgba col, float ha,
              float va)
{
    int px = (int)lroundf(f->fs * scale);
    if (px < 6) px = 6;
    text_draw(f->ctx, x, y, s, px, face, col, ha, va, 0);
}

void fig_title(fig *f, const char *title, const char *subtitle)
{
    fig_text(f, f->W * 0.5f, f->fs * 0.6f, title, 1.25f, FONT_BOLD, C_TEXT, 0.5f, 0.0f);
    if (subtitle && *subtitle)
        fig_text(f, f->W * 0.5f, f->fs * 2.35f, subtitle, 0.9f, FONT_REGULAR, C_TEXT, 0.5f, 0.0f);
}

static double tick_first(const axis *a)
{
    return ceil(a->lo / a->step - 1e-9) * a->step;
}

float fig_left_margin(fig *f, const panel *ps, int n)
{
    float wmax = 0;
    for (int i = 0; i < n; i++) {
        const axis *a = &ps[i].ya;
        for (double v = tick_first(a); v <= a->hi + 1e-9 * a->step; v += a->step) {
            char b[64];
            axis_label(a, v, b, sizeof b);
            float w = text_width(f->ctx, b, f->fs, FONT_REGULAR);
            if (w > wmax) wmax = w;
        }
    }
    return wmax + f->fs * 2.6f;
}

void fig_stack(fig *f, panel *ps, int n, float top, float bottom, float right)
{
    float left = fig_left_margin(f, ps, n);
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

void panel_grid(fig *f, const panel *p)
{
    float w = fmaxf(1.0f, f->lw * 0.6f);
    for (double v = tick_first(&p->xa); v <= p->xa.hi + 1e-9 * p->xa.step; v += p->xa.step) {
        float x = panel_px(p, v);
        cv_seg(&f->ctx->cv, x, p->y0, x, p->y1, w, C_GRID);
    }
    for (double v = tick_first(&p->ya); v <= p->ya.hi + 1e-9 * p->ya.step; v += p->ya.step) {
        float y = panel_py(p, v);
        cv_seg(&f->ctx->cv, p->x0, y, p->x1, y, w, C_GRID);
    }
    if (p->ya.lo < 0 && p->ya.hi > 0) { /* zero line slightly stronger */
        rgba z = {170, 170, 170, 255};
        float y = panel_py(p, 0.0);
        cv_seg(&f->ctx->cv, p->x0, y, p->x1, y, w, z);
    }
}

void panel_record(fig *f, const panel *p)
{
    render_ctx *c = f->ctx;
    if (c->n_panels >= RENDER_MAX_PANELS) return;
    render_panel_info *i = &c->panels[c->n_panels++];
    i->x0 = (int)floorf(p->x0); i->y0 = (int)floorf(p->y0);
    i->x1 = (int)floorf(p->x1); i->y1 = (int)floorf(p->y1);
    i->xlo = p->xa.lo; i->xhi = p->xa.hi; i->ylo = p->ya.lo; i->yhi = p->ya.hi;
}

void panel_frame(fig *f, const panel *p)
{
    canvas *cv = &f->ctx->cv;
    float w = fmaxf(1.0f, f->lw * 0.75f), tk = f->fs * 0.4f;
    cv_seg(cv, p->x0, p->y0, p->x1, p->y0, w, C_AXIS);
    cv_seg(cv, p->x0, p->y1, p->x1, p->y1, w, C_AXIS);
    cv_seg(cv, p->x0, p->y0, p->x0, p->y1, w, C_AXIS);
    cv_seg(cv, p->x1, p->y0, p->x1, p->y1, w, C_AXIS);
    char b[64];
    for (double v = tick_first(&p->xa); v <= p->xa.hi + 1e-9 * p->xa.step; v += p->xa.step) {
        float x = panel_px(p, v);
        cv_seg(cv, x, p->y1, x, p->y1 - tk, w, C_AXIS);
        cv_seg(cv, x, p->y0, x, p->y0 + tk, w, C_AXIS);
        if (p->xlabels) {
            axis_label(&p->xa, v, b, sizeof b);
            fig_text(f, x, p->y1 + f->fs * 0.45f, b, 1.0f, FONT_REGULAR, C_TEXT, 0.5f, 0.0f);
        }
    }
    for (double v = tick_first(&p->ya); v <= p->ya.hi + 1e-9 * p->ya.step; v += p->ya.step) {
        float y = panel_py(p, v);
        cv_seg(cv, p->x0, y, p->x0 + tk, y, w, C_AXIS);
        cv_seg(cv, p->x1, y, p->x1 - tk, y, w, C_AXIS);
        axis_label(&p->ya, v, b, sizeof b);
        fig_text(f, p->x0 - f->fs * 0.4f, y, b, 1.0f, FONT_REGULAR, C_TEXT, 1.0f, 0.5f);
    }
    if (p->ytitle[0]) {
        float wmax = fig_left_margin(f, p, 1) - f->fs * 2.6f;
        text_draw(f->ctx, p->x0 - wmax - f->fs * 1.0f, 0.5f * (p->y0 + p->y1), p->ytitle, f->fs,
                  FONT_REGULAR, C_TEXT, 0.5f, 1.0f, 1);
    }
    if (p->xlabels && p->xtitle[0])
        fig_text(f, 0.5f * (p->x0 + p->x1), p->y1 + f->fs * 1.85f, p->xtitle, 1.0f, FONT_REGULAR,
                 C_TEXT, 0.5f, 0.0f);
    panel_record(f, p);
}

void plot_series(fig *f, const panel *p, const double *x, const double *y, size_t n, int color,
                 int dash, float wmul)
{
    float *xs = malloc(n * sizeof *xs), *ys = malloc(n * sizeof *ys);
    if (!xs || !ys) { free(xs); free(ys); f->ctx->cv.oom = 1; return; }
    for (size_t i = 0; i < n; i++) {
        xs[i] = isfinite(x[i]) ? panel_px(p, x[i]) : NAN;
        ys[i] = isfinite(y[i]) ? panel_py(p, y[i]) : NAN;
    }
    float d[4], clip[4] = {p->x0, p->y0, p->x1, p->y1};
    float w = f->lw * (wmul > 0 ? wmul : 1.0f);
    int nd = dash_pattern(dash, w, d);
    cv_polyline(&f->ctx->cv, xs, ys, n, w, series_rgba(color), d, nd, clip);
    free(xs);
    free(ys);
}

static float clampf(float v, float lo, float hi) { return v < lo ? lo : v > hi ? hi : v; }

void plot_fill(fig *f, const panel *p, const double *x, const double *ylo, const double *yhi,
               size_t n, rgba col)
{
    for (size_t i = 0; i + 1 < n; i++) {
        if (!isfinite(x[i]) || !isfinite(x[i + 1]) || !isfinite(ylo[i]) || !isfinite(yhi[i]) ||
            !isfinite(ylo[i + 1]) || !isfinite(yhi[i + 1]))
            continue;
        float xa = clampf(panel_px(p, x[i]), p->x0, p->x1);
        float xb = clampf(panel_px(p, x[i + 1]), p->x0, p->x1);
        float a0 = clampf(panel_py(p, ylo[i]), p->y0, p->y1), a1 = clampf(panel_py(p, yhi[i]), p->y0, p->y1);
        float b0 = clampf(panel_py(p, ylo[i + 1]), p->y0, p->y1), b1 = clampf(panel_py(p, yhi[i + 1]), p->y0, p->y1);
        cv_tri(&f->ctx->cv, xa, a0, xb, b0, xb, b1, col);
        cv_tri(&f->ctx->cv, xa, a0, xb, b1, xa, a1, col);
    }
}

void plot_hline(fig *f, const panel *p, double y, rgba col, int dash)
{
    if (y < p->ya.lo || y > p->ya.hi) return;
    float py = panel_py(p, y), xs[2] = {p->x0, p->x1}, ys[2] = {py, py}, d[4];
    int nd = dash_pattern(dash, f->lw, d);
    cv_polyline(&f->ctx->cv, xs, ys, 2, f->lw, col, d, nd, NULL);
}

void plot_legend(fig *f, const panel *p, const legend_item *it, int n, int corner)
{
    if (n <= 0) return;
    float wmax = 0, lh = f->fs * 1.35f, sw = f->fs * 2.4f, pad = f->fs * 0.5f;
    for (int i = 0; i < n; i++) {
        float w = text_width(f->ctx, it[i].label, f->fs, FONT_REGULAR);
        if (w > wmax) wmax = w;
    }
    float bw = pad * 3 + sw + wmax, bh = pad * 2 + lh * n;
    float bx = (corner & 1) ? p->x0 + pad : p->x1 - pad - bw;
    float by = (corner & 2) ? p->y1 - pad - bh : p->y0 + pad;
    rgba bg = {255, 255, 255, 235}, edge = {160, 160, 160, 255};
    cv_rect(&f->ctx->cv, bx, by, bx + bw, by + bh, bg);
    float w = fmaxf(1.0f, f->lw * 0.6f);
    cv_seg(&f->ctx->cv, bx, by, bx + bw, by, w, edge);
    cv_seg(&f->ctx->cv, bx, by + bh, bx + bw, by + bh, w, edge);
    cv_seg(&f->ctx->cv, bx, by, bx, by + bh, w, edge);
    cv_seg(&f->ctx->cv, bx + bw, by, bx + bw, by + bh, w, edge);
    for (int i = 0; i < n; i++) {
        float cy = by + pad + lh * (i + 0.5f);
        rgba col = series_rgba(it[i].color);
        if (it[i].fill) {
            rgba lc = rgba_mix(col, (rgba){255, 255, 255, 255}, 0.65f);
            cv_rect(&f->ctx->cv, bx + pad, cy - f->fs * 0.35f, bx + pad + sw, cy + f->fs * 0.35f, lc);
        } else {
            float xs[2] = {bx + pad, bx + pad + sw}, ys[2] = {cy, cy}, d[4];
            int nd = dash_pattern(it[i].dash, f->lw, d);
            cv_polyline(&f->ctx->cv, xs, ys, 2, f->lw, col, d, nd, NULL);
        }
        fig_text(f, bx + pad * 2 + sw, cy, it[i].label, 1.0f, FONT_REGULAR, C_TEXT, 0.0f, 0.5f);
    }
}

void plot_annotate(fig *f, const panel *p, double x, double y, const char *text, int color)
{
    float px = panel_px(p, x), py = panel_py(p, y);
    if (px < p->x0 || px > p->x1 || py < p->y0 || py > p->y1) return;
    rgba col = series_rgba(color);
    cv_circle(&f->ctx->cv, px, py, f->lw * 2.2f, col);
    float ha = (px > 0.5f * (p->x0 + p->x1)) ? 1.0f : 0.0f;
    float dx = ha > 0.5f ? -f->fs * 0.6f : f->fs * 0.6f;
    float va = (py < p->y0 + f->fs * 2.0f) ? 0.0f : 1.0f;
    float dy = va > 0.5f ? -f->fs * 0.4f : f->fs * 0.4f;
    fig_text(f, px + dx, py + dy, text, 0.9f, FONT_REGULAR, C_TEXT, ha, va);
}
