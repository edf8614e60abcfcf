/* Plot primitives: axes with nice (1-2-5) ticks, tick labels, titles, legends, series,
 * envelopes, annotations, stacked panels. */
#ifndef FLEXASCENT_RENDER_PLOT_H
#define FLEXASCENT_RENDER_PLOT_H

#include "internal.h"

typedef struct {
    double lo, hi, step; /* range and tick step (data units) */
    int exp10;           /* labels show v / 10^exp10 (the title says so) */
} axis;

typedef struct {
    float x0, y0, x1, y1; /* plot area, pixels, y down */
    axis xa, ya;
    char ytitle[160];
    char xtitle[160];
    int xlabels;          /* draw x tick labels */
} panel;

typedef struct {
    render_ctx *ctx;
    int W, H;
    int fs;      /* base font size, px */
    float lw;    /* base line width, px */
} fig;

typedef struct {
    const char *label;
    int color, dash;
    int fill;    /* legend swatch is a filled box */
} legend_item;

extern const rgba C_BLACK, C_GRID, C_TEXT, C_AXIS;
rgba series_rgba(int i);
rgba rgba_mix(rgba a, rgba b, float t);
/* Dash pattern k (0 solid, 1 dashed, 2 dash-dot, 3 dotted) scaled by lw; returns count. */
int dash_pattern(int k, float lw, float out[4]);

void fig_begin(fig *f, render_ctx *ctx, int W, int H);
/* Range [lo, hi] with about `target` ticks; tight: keep lo/hi, else widen to ticks. */
void axis_nice(axis *a, double lo, double hi, int target, int tight);
void axis_label(const axis *a, double v, char *buf, size_t n);
/* "Name [unit]" with the axis scale folded in: "Bending moment [10⁶ lbf·ft]". */
void axis_title(char *buf, size_t n, const char *name, const char *unit, int exp10);
void unit_pretty(char *buf, size_t n, const char *unit);

float panel_px(const panel *p, double x);
float panel_py(const panel *p, double y);

void fig_title(fig *f, const char *title, const char *subtitle);
/* Lay out n panels stacked in [top, bottom) px, left margin from the y tick labels, right
 * margin `right` px; x labels and title on the bottom panel only. */
void fig_stack(fig *f, panel *ps, int n, float top, float bottom, float right);
float fig_left_margin(fig *f, const panel *ps, int n);
void panel_grid(fig *f, const panel *p);
void panel_frame(fig *f, const panel *p);
void panel_record(fig *f, const panel *p);
void plot_series(fig *f, const panel *p, const double *x, const double *y, size_t n, int color,
                 int dash, float wmul);
void plot_fill(fig *f, const panel *p, const double *x, const double *ylo, const double *yhi,
               size_t n, rgba col);
void plot_hline(fig *f, const panel *p, double y, rgba col, int dash);
void plot_legend(fig *f, const panel *p, const legend_item *it, int n, int corner);
void plot_annotate(fig *f, const panel *p, double x, double y, const char *text, int color);
void fig_text(fig *f, float x, float y, const char *s, float scale, int face, rgba col, float ha,
              float va);

#endif
