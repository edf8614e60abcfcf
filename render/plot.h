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

/* Every drawing function appends triangles to the figure's canvas (f->ctx->cv) in figure
 * pixels, y down; nothing is drawn until rnd_gl_draw.  Out of memory sets cv.oom (the figure
 * then fails with FA_ENOMEM); none of them fails otherwise or keeps a pointer it is given. */

/* The fixed colours: axes and text black-ish, the light grid. */
extern const rnd_rgba RND_C_BLACK, RND_C_GRID, RND_C_TEXT, RND_C_AXIS;
/* Series colour i of a 10-colour palette (i taken modulo 10; render_series_color's). */
rnd_rgba rnd_series_rgba(int i);
/* a + t (b - a) per channel, t in [0, 1]. */
rnd_rgba rnd_rgba_mix(rnd_rgba a, rnd_rgba b, float t);
/* Dash pattern k (0 solid, 1 dashed, 2 dash-dot, 3 dotted) scaled by lw; returns count. */
int rnd_dash_pattern(int k, float lw, float out[4]);

/* Start a W x H figure on ctx: clears its canvas and panel record, sets the font size and
 * line width from the figure's size. */
void rnd_fig_begin(rnd_fig *f, render_ctx *ctx, int W, int H);
/* Range [lo, hi] with about `target` ticks; tight: keep lo/hi, else widen to ticks. */
void rnd_axis_nice(rnd_axis *a, double lo, double hi, int target, int tight);
/* Tick label of v on a (in units of 10^exp10, digits from the step) into buf (n bytes). */
void rnd_axis_label(const rnd_axis *a, double v, char *buf, size_t n);
/* "Name [unit]" with the axis scale folded in: "Bending moment [10⁶ lbf·ft]". */
void rnd_axis_title(char *buf, size_t n, const char *name, const char *unit, int exp10);
/* A unit label for display ("lbf*ft" -> "lbf·ft", "^2" -> "²") into buf (n bytes). */
void rnd_unit_pretty(char *buf, size_t n, const char *unit);

/* Data x (y) to the pixel column (row) of panel p's plot area. */
float rnd_panel_px(const rnd_panel *p, double x);
float rnd_panel_py(const rnd_panel *p, double y);

/* Title (bold) and subtitle (may be NULL) centred on top of the figure. */
void rnd_fig_title(rnd_fig *f, const char *title, const char *subtitle);
/* Lay out n panels stacked in [top, bottom) px, left margin from the y tick labels, right
 * margin `right` px; x labels and title on the bottom panel only. */
void rnd_fig_stack(rnd_fig *f, rnd_panel *ps, int n, float top, float bottom, float right);
/* Left margin, px, that the widest y tick label of the n panels and the y title need. */
float rnd_fig_left_margin(rnd_fig *f, const rnd_panel *ps, int n);
/* Grid lines at the ticks (and a stronger zero line), under the data. */
void rnd_panel_grid(rnd_fig *f, const rnd_panel *p);
/* Frame, ticks, tick labels and axis titles, over the data; records the panel. */
void rnd_panel_frame(rnd_fig *f, const rnd_panel *p);
/* Record p's plot area and data range for render_last_layout (at most RENDER_MAX_PANELS). */
void rnd_panel_record(rnd_fig *f, const rnd_panel *p);
/* Polyline of n points (x, y) in series colour `color`, dash pattern `dash`, width wmul times
 * the base line width, clipped to the plot area; non-finite points break the line. */
void rnd_plot_series(rnd_fig *f, const rnd_panel *p, const double *x, const double *y, size_t n,
                     int color, int dash, float wmul);
/* Band between ylo and yhi over x (n points) in col, clamped to the plot area. */
void rnd_plot_fill(rnd_fig *f, const rnd_panel *p, const double *x, const double *ylo,
                   const double *yhi, size_t n, rnd_rgba col);
/* Horizontal line across the panel at y (nothing when y is outside the range). */
void rnd_plot_hline(rnd_fig *f, const rnd_panel *p, double y, rnd_rgba col, int dash);
/* Legend box of n items in a corner of p: bit 0 left (else right), bit 1 bottom (else top). */
void rnd_plot_legend(rnd_fig *f, const rnd_panel *p, const rnd_legend_item *it, int n, int corner);
/* A dot at (x, y) with text beside it, on the side away from the panel's edges (nothing when
 * the point is outside the plot area). */
void rnd_plot_annotate(rnd_fig *f, const rnd_panel *p, double x, double y, const char *text,
                       int color);
/* UTF-8 text at (x, y) px, scale times the base font size (at least 6 px), face FONT_REGULAR
 * or FONT_BOLD, anchored by ha (0 left .. 1 right) and va (0 top .. 1 bottom). */
void rnd_fig_text(rnd_fig *f, float x, float y, const char *s, float scale, int face, rnd_rgba col,
                  float ha, float va);

#endif
