/* Plot primitives: axes with nice (1-2-5) ticks, tick labels, titles, legends, series,
 * envelopes, annotations, stacked panels. */
#ifndef FLEXASCENT_RENDER_PLOT_H
#define FLEXASCENT_RENDER_PLOT_H

#include "internal.h"

typedef struct {
    double lo, hi, step; /* range and tick step (data units) */
    int exp10;           /* labels show v / 10^exp10 (the title says so) */
} rnd_axis;

typedef struct {
    float x0, y0, x1, y1; /* plot area, pixels, y down */
    rnd_axis xa, ya;
    char ytitle[160];
    char xtitle[160];
    int xlabels;          /* draw x tick labels */
} rnd_panel;

typedef struct {
    render_ctx *ctx;
    int W, H;
    int fs;      /* base font size, px */
    float lw;    /* base line width, px */
} rnd_fig;

typedef struct {
    const char *label;
    int color, dash;
    int fill;    /* legend swatch is a filled box */
} rnd_legend_item;

extern const rnd_rgba RND_C_BLACK, RND_C_GRID, RND_C_TEXT, RND_C_AXIS;
rnd_rgba rnd_series_rgba(int i);
rnd_rgba rnd_rgba_mix(rnd_rgba a, rnd_rgba b, float t);
/* Dash pattern k (0 solid, 1 dashed, 2 dash-dot, 3 dotted) scaled by lw; returns count. */
int rnd_dash_pattern(int k, float lw, float out[4]);

void rnd_fig_begin(rnd_fig *f, render_ctx *ctx, int W, int H);
/* Range [lo, hi] with about `target` ticks; tight: keep lo/hi, else widen to ticks. */
void rnd_axis_nice(rnd_axis *a, double lo, double hi, int target, int tight);
void rnd_axis_label(const rnd_axis *a, double v, char *buf, size_t n);
/* "Name [unit]" with the rnd_axis scale folded in: "Bending moment [10⁶ lbf·ft]". */
void rnd_axis_title(char *buf, size_t n, const char *name, const char *unit, int exp10);
void rnd_unit_pretty(char *buf, size_t n, const char *unit);

float rnd_panel_px(const rnd_panel *p, double x);
float rnd_panel_py(const rnd_panel *p, double y);

void rnd_fig_title(rnd_fig *f, const char *title, const char *subtitle);
/* Lay out n panels stacked in [top, bottom) px, left margin from the y tick labels, right
 * margin `right` px; x labels and title on the bottom rnd_panel only. */
void rnd_fig_stack(rnd_fig *f, rnd_panel *ps, int n, float top, float bottom, float right);
float rnd_fig_left_margin(rnd_fig *f, const rnd_panel *ps, int n);
void rnd_panel_grid(rnd_fig *f, const rnd_panel *p);
void rnd_panel_frame(rnd_fig *f, const rnd_panel *p);
void rnd_panel_record(rnd_fig *f, const rnd_panel *p);
void rnd_plot_series(rnd_fig *f, const rnd_panel *p, const double *x, const double *y, size_t n,
                     int color, int dash, float wmul);
void rnd_plot_fill(rnd_fig *f, const rnd_panel *p, const double *x, const double *ylo,
                   const double *yhi, size_t n, rnd_rgba col);
void rnd_plot_hline(rnd_fig *f, const rnd_panel *p, double y, rnd_rgba col, int dash);
void rnd_plot_legend(rnd_fig *f, const rnd_panel *p, const rnd_legend_item *it, int n, int corner);
void rnd_plot_annotate(rnd_fig *f, const rnd_panel *p, double x, double y, const char *text,
                       int color);
void rnd_fig_text(rnd_fig *f, float x, float y, const char *s, float scale, int face, rnd_rgba col,
                  float ha, float va);

#endif
