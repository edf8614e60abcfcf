/* Figures from an fa_result: one builder per figure, listed once in FIGURES (which also gives
 * render_figure_names). */
#include "plot.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAXSER 10

typedef struct {
    const double *x, *y;
    size_t n;
    char label[64];
    int color, dash;
    float w;
} ser;

typedef struct {
    char yname[96];
    char yunit[48];
    ser s[MAXSER];
    int ns;
    const double *fx, *flo, *fhi; /* optional shaded envelope */
    size_t fn;
    int fcolor;
    int legend;                    /* draw a legend (when ns > 1 or forced) */
    int fill_legend;
    char fill_label[64];
} pdef;

static const char *ulabel(const fa_result *r, int id)
{
    const char *u = fa_unit_label(fa_hist_unit_class(id), r->units);
    return u ? u : "";
}

static void moment_unit(const fa_result *r, char *buf, size_t n)
{
    const char *F = fa_unit_label("F", r->units), *L = fa_unit_label("L", r->units);
    snprintf(buf, n, "%s*%s", F ? F : "", L ? L : "");
}

static const char *len_unit_of(int units)
{
    const char *L = fa_unit_label("L", (fa_units)units);
    return L ? L : "";
}

static const char *len_unit(const fa_result *r) { return len_unit_of((int)r->units); }

static void minmax(const double *y, size_t n, double *lo, double *hi)
{
    for (size_t i = 0; i < n; i++)
        if (isfinite(y[i])) {
            if (y[i] < *lo) *lo = y[i];
            if (y[i] > *hi) *hi = y[i];
        }
}

static int targets(float pix, float per)
{
    int t = (int)(pix / per);
    return t < 2 ? 2 : t > 10 ? 10 : t;
}

/* Stacked panels sharing x.  xlo/xhi NaN: from the data (nice, not tight). */
static void draw_stack_p(rnd_fig *f, const char *title, const char *sub, pdef *pd, int np,
                         const char *xname, const char *xunit, double xlo, double xhi, int xpad,
                         float top, rnd_panel *out);

static void draw_stack(rnd_fig *f, const char *title, const char *sub, pdef *pd, int np,
                       const char *xname, const char *xunit, double xlo, double xhi, int xpad,
                       float top)
{
    draw_stack_p(f, title, sub, pd, np, xname, xunit, xlo, xhi, xpad, top, NULL);
}

/* draw_stack, the panels as laid out copied to out[0..np-1] (may be NULL) for marks drawn on
 * top of them. */
static void draw_stack_p(rnd_fig *f, const char *title, const char *sub, pdef *pd, int np,
                         const char *xname, const char *xunit, double xlo, double xhi, int xpad,
                         float top, rnd_panel *out)
{
    rnd_panel ps[RENDER_MAX_PANELS];
    memset(ps, 0, sizeof ps);
    if (np > RENDER_MAX_PANELS) np = RENDER_MAX_PANELS;
    double dxlo = INFINITY, dxhi = -INFINITY;
    for (int i = 0; i < np; i++)
        for (int j = 0; j < pd[i].ns; j++) minmax(pd[i].s[j].x, pd[i].s[j].n, &dxlo, &dxhi);
    int tight = 1;
    if (!(isfinite(xlo) && isfinite(xhi))) {
        xlo = dxlo; xhi = dxhi;
        if (xpad && xhi > xlo) { double d = 0.05 * (xhi - xlo); xlo -= d; xhi += d; }
        if (!(xhi > xlo)) tight = 0;
    }
    float hp_guess = (f->H - top - f->fs * 3.2f) / np;
    for (int i = 0; i < np; i++) {
        double lo = INFINITY, hi = -INFINITY;
        for (int j = 0; j < pd[i].ns; j++) minmax(pd[i].s[j].y, pd[i].s[j].n, &lo, &hi);
        if (pd[i].fn) {
            minmax(pd[i].flo, pd[i].fn, &lo, &hi);
            minmax(pd[i].fhi, pd[i].fn, &lo, &hi);
        }
        if (!(lo <= hi)) { lo = 0; hi = 1; }
        double pad = 0.05 * (hi - lo);
        if (pad > 0) { lo -= pad; hi += pad; }
        rnd_axis_nice(&ps[i].ya, lo, hi, targets(hp_guess, f->fs * 2.6f), pad > 0);
        rnd_axis_nice(&ps[i].xa, xlo, xhi, targets((float)f->W * 0.8f, f->fs * 6.5f), tight);
        rnd_axis_title(ps[i].ytitle, sizeof ps[i].ytitle, pd[i].yname, pd[i].yunit, ps[i].ya.exp10);
    }
    rnd_axis_title(ps[np - 1].xtitle, sizeof ps[np - 1].xtitle, xname, xunit, ps[np - 1].xa.exp10);
    for (int i = 0; i < np - 1; i++) ps[i].xa.exp10 = ps[np - 1].xa.exp10;
    rnd_fig_title(f, title, sub);
    rnd_fig_stack(f, ps, np, top, (float)f->H - f->fs * 0.4f, f->fs * 1.5f);
    for (int i = 0; i < np; i++) {
        rnd_panel_grid(f, &ps[i]);
        if (pd[i].fn) {
            rnd_rgba c =
                rnd_rgba_mix(rnd_series_rgba(pd[i].fcolor), (rnd_rgba){255, 255, 255, 255}, 0.65f);
            rnd_plot_fill(f, &ps[i], pd[i].fx, pd[i].flo, pd[i].fhi, pd[i].fn, c);
        }
        for (int j = 0; j < pd[i].ns; j++)
            rnd_plot_series(f, &ps[i], pd[i].s[j].x, pd[i].s[j].y, pd[i].s[j].n, pd[i].s[j].color,
                            pd[i].s[j].dash, pd[i].s[j].w);
        rnd_panel_frame(f, &ps[i]);
        if (pd[i].ns > 1 || pd[i].legend) {
            rnd_legend_item it[MAXSER + 1];
            int n = 0;
            if (pd[i].fn && pd[i].fill_legend)
                it[n++] = (rnd_legend_item){pd[i].fill_label, pd[i].fcolor, 0, 1};
            for (int j = 0; j < pd[i].ns; j++) /* a series without a label: not in the legend */
                if (pd[i].s[j].label[0])
                    it[n++] = (rnd_legend_item){pd[i].s[j].label, pd[i].s[j].color,
                                                pd[i].s[j].dash, 0};
            rnd_plot_legend(f, &ps[i], it, n, 0);
        }
    }
    if (out) memcpy(out, ps, (size_t)np * sizeof *ps);
}

static void add_ser(pdef *p, const double *x, const double *y, size_t n, const char *label,
                    int color, int dash)
{
    if (p->ns >= MAXSER) return;
    ser *s = &p->s[p->ns++];
    s->x = x; s->y = y; s->n = n; s->color = color; s->dash = dash; s->w = 1.0f;
    snprintf(s->label, sizeof s->label, "%s", label ? label : "");
}

static float top_of(const rnd_fig *f, int has_sub) { return f->fs * (has_sub ? 4.4f : 3.0f); }

/* -------------------------------------------------------------------------------------- */

typedef struct {
    const fa_result *r;
    const render_params *p;
    size_t k0, k1; /* window [k0, k1] */
    double *tmp;   /* scratch, freed by the caller */
} figctx;

static int need_hist(const fa_result *r, int id, fa_error *err)
{
    if (!r->hist[id]) {
        fa_error_set(err, FA_EINVAL, "figure", "the result has no '%s' history", fa_hist_name(id));
        return FA_EINVAL;
    }
    return FA_OK;
}

/* The wind as flown against altitude: headwind, and crosswind when the yaw plane was flown,
 * each dashed where the flight was below the table's bottom or above its top (the end value
 * held there); the stretches interpolated across a gap between a measured profile's levels
 * (r->wind_gaps) shaded across the panel.  The legend names every line and the shading. */
static int fig_wind(rnd_fig *f, figctx *c, fa_error *err)
{
    const fa_result *r = c->r;
    if (need_hist(r, FA_H_WIND, err) || need_hist(r, FA_H_ALTITUDE, err)) return FA_EINVAL;
    const double *h = r->hist[FA_H_ALTITUDE];
    size_t n = r->n_out;
    /* [kb, ka): inside the table (ascent: below the bottom first, above the top last) */
    size_t kb = 0, ka = n;
    /* a table has top > bottom (2 levels at least, increasing); NaN or a zeroed result: none */
    if (r->wind_top > r->wind_bottom) {
        while (kb < n && h[kb] < r->wind_bottom) kb++;
        while (ka > kb && h[ka - 1] > r->wind_top) ka--;
    }
    int yaw = r->n_planes == 2 && r->hist[FA_H_CROSSWIND];
    pdef pd;
    memset(&pd, 0, sizeof pd);
    pd.legend = 1;
    snprintf(pd.yname, sizeof pd.yname, "Altitude");
    snprintf(pd.yunit, sizeof pd.yunit, "%s", ulabel(r, FA_H_ALTITUDE));
    for (int comp = 0; comp < 1 + yaw; comp++) {
        const double *w = r->hist[comp ? FA_H_CROSSWIND : FA_H_WIND];
        const char *name = comp ? "crosswind (from the right)" : "headwind";
        char lab[64];
        snprintf(lab, sizeof lab, "%s as flown", name);
        if (ka > kb) add_ser(&pd, w + kb, h + kb, ka - kb, lab, comp, 0);
        /* the held stretches share a sample with the measured part, so the line is unbroken */
        snprintf(lab, sizeof lab, "%s held (outside the table)", comp ? "crosswind" : name);
        if (kb > 0) add_ser(&pd, w, h, kb < n ? kb + 1 : kb, lab, comp, 1);
        if (ka < n) {
            if (kb > 0) lab[0] = 0; /* one legend entry for both held stretches */
            size_t k0 = ka > 0 ? ka - 1 : 0;
            add_ser(&pd, w + k0, h + k0, n - k0, lab, comp, 1);
        }
    }
    /* the gaps: one band each across the panel (x clamped to the plot area), NaN between */
    size_t ng = r->n_wind_gaps < FA_WIND_GAPS_MAX ? r->n_wind_gaps : FA_WIND_GAPS_MAX;
    if (ng) {
        size_t m = 3 * ng;
        c->tmp = malloc(3 * m * sizeof *c->tmp);
        if (!c->tmp) {
            fa_error_set(err, FA_ENOMEM, "render", "out of memory");
            return FA_ENOMEM;
        }
        double *fx = c->tmp, *lo = fx + m, *hi = lo + m;
        for (size_t i = 0; i < ng; i++) {
            fx[3 * i] = -1e30;
            fx[3 * i + 1] = 1e30;
            fx[3 * i + 2] = NAN;
            lo[3 * i] = lo[3 * i + 1] = r->wind_gaps[i][0];
            hi[3 * i] = hi[3 * i + 1] = r->wind_gaps[i][1];
            lo[3 * i + 2] = hi[3 * i + 2] = NAN;
        }
        pd.fx = fx;
        pd.flo = lo;
        pd.fhi = hi;
        pd.fn = m - 1;
        pd.fcolor = RENDER_WIND_GAP_COLOR;
        pd.fill_legend = 1;
        snprintf(pd.fill_label, sizeof pd.fill_label, "interpolated across a gap");
    }
    char sub[240];
    double wmax = 0, hmax = 0; /* the largest headwind or tailwind, signed */
    for (size_t k = 0; k < n; k++)
        if (fabs(r->hist[FA_H_WIND][k]) > fabs(wmax)) {
            wmax = r->hist[FA_H_WIND][k];
            hmax = h[k];
        }
    char u1[48], u2[48];
    rnd_unit_pretty(u1, sizeof u1, ulabel(r, FA_H_WIND));
    rnd_unit_pretty(u2, sizeof u2, ulabel(r, FA_H_ALTITUDE));
    int m = snprintf(sub, sizeof sub, "%s as flown; largest headwind %.1f %s at %.0f %s",
                     yaw ? "Headwind and crosswind" : "Headwind", wmax, u1, hmax, u2);
    if (ka < n && m > 0 && (size_t)m < sizeof sub)
        m += snprintf(sub + m, sizeof sub - (size_t)m, "; held above %.0f %s", r->wind_top, u2);
    if (ng && m > 0 && (size_t)m < sizeof sub)
        snprintf(sub + m, sizeof sub - (size_t)m, "; %zu gap%s interpolated", r->n_wind_gaps,
                 r->n_wind_gaps == 1 ? "" : "s");
    draw_stack(f, "Wind vs altitude", sub, &pd, 1,
               yaw ? "Headwind, crosswind (from the right)" : "Headwind", ulabel(r, FA_H_WIND),
               NAN, NAN, 1, top_of(f, 1));
    return FA_OK;
}

static int fig_trajectory(rnd_fig *f, figctx *c, fa_error *err)
{
    const fa_result *r = c->r;
    const int ids[3] = {FA_H_ALTITUDE, FA_H_MACH, FA_H_Q};
    const char *names[3] = {"Altitude", "Mach number", "Dynamic pressure"};
    pdef pd[3];
    memset(pd, 0, sizeof pd);
    for (int i = 0; i < 3; i++) {
        if (need_hist(r, ids[i], err)) return FA_EINVAL;
        snprintf(pd[i].yname, sizeof pd[i].yname, "%s", names[i]);
        snprintf(pd[i].yunit, sizeof pd[i].yunit, "%s", ulabel(r, ids[i]));
        add_ser(&pd[i], r->hist[FA_H_T], r->hist[ids[i]], r->n_out, names[i], i, 0);
    }
    char sub[192], uq[48];
    rnd_unit_pretty(uq, sizeof uq, ulabel(r, FA_H_Q));
    snprintf(sub, sizeof sub, "max q %.0f %s at t = %.1f s (Mach %.2f)", r->max_q.value, uq,
             r->max_q.time, r->max_q.mach);
    draw_stack(f, "Trajectory", sub, pd, 3, "Time", "s", NAN, NAN, 0, top_of(f, 1));
    return FA_OK;
}

static int fig_attitude(rnd_fig *f, figctx *c, fa_error *err)
{
    const fa_result *r = c->r;
    pdef pd[3];
    memset(pd, 0, sizeof pd);
    const double *t = r->hist[FA_H_T];
    size_t n = r->n_out;
    if (need_hist(r, FA_H_THETA, err) || need_hist(r, FA_H_ALPHA, err) ||
        need_hist(r, FA_H_DELTA, err))
        return FA_EINVAL;
    snprintf(pd[0].yname, sizeof pd[0].yname, "Attitude \xce\xb8");
    snprintf(pd[0].yunit, sizeof pd[0].yunit, "deg");
    add_ser(&pd[0], t, r->hist[FA_H_THETA], n, "\xce\xb8", 0, 0);
    if (r->hist[FA_H_THETA_CMD])
        add_ser(&pd[0], t, r->hist[FA_H_THETA_CMD], n, "\xce\xb8 command", 7, 1);
    snprintf(pd[1].yname, sizeof pd[1].yname, "Angle of attack \xce\xb1");
    snprintf(pd[1].yunit, sizeof pd[1].yunit, "deg");
    add_ser(&pd[1], t, r->hist[FA_H_ALPHA], n, "\xce\xb1 (rigid)", 1, 0);
    if (r->hist[FA_H_ALPHA_RIGID])
        add_ser(&pd[1], t, r->hist[FA_H_ALPHA_RIGID], n,
                "\xce\xb1 rigid (\xce\xb8 \xe2\x88\x92 \xce\xb3)", 3, 1);
    snprintf(pd[2].yname, sizeof pd[2].yname, "Gimbal angle \xce\xb4");
    snprintf(pd[2].yunit, sizeof pd[2].yunit, "deg");
    add_ser(&pd[2], t, r->hist[FA_H_DELTA], n, "\xce\xb4", 2, 0);
    if (r->hist[FA_H_DELTA_CMD])
        add_ser(&pd[2], t, r->hist[FA_H_DELTA_CMD], n, "\xce\xb4 command", 7, 1);
    char sub[192];
    snprintf(sub, sizeof sub,
             "max |\xce\xb1| %.2f\xc2\xb0 at t = %.1f s; max |\xce\xb4| %.2f\xc2\xb0 at t = %.1f s",
             r->max_alpha.value, r->max_alpha.time, r->max_gimbal.value, r->max_gimbal.time);
    draw_stack(f, "Attitude, angle of attack and gimbal angle", sub, pd, 3, "Time", "s", NAN,
               NAN, 0, top_of(f, 1));
    return FA_OK;
}

/* Mode-table time bracket: weight of time j (lower) */
static void mode_time_bracket(const fa_result *r, double t, size_t *j, double *w)
{
    size_t nt = r->n_mode_times;
    *j = 0; *w = 1.0;
    if (nt < 2) return;
    const double t0 = r->modes[0].time, tn = r->modes[(nt - 1) * r->n_modes].time;
    if (t <= t0) return;
    if (t >= tn) { *j = nt - 2; *w = 0.0; return; }
    for (size_t i = 0; i + 1 < nt; i++) {
        double a = r->modes[i * r->n_modes].time, b = r->modes[(i + 1) * r->n_modes].time;
        if (t >= a && t <= b) { *j = i; *w = b > a ? (b - t) / (b - a) : 1.0; return; }
    }
}

static double interp_x(const double *xs, const double *ys, size_t n, double x)
{
    if (n == 0) return 0.0;
    if (n == 1 || x <= xs[0]) return ys[0];
    if (x >= xs[n - 1]) return ys[n - 1];
    size_t lo = 0, hi = n - 1;
    while (hi - lo > 1) { size_t m = (lo + hi) / 2; if (xs[m] <= x) lo = m; else hi = m; }
    double d = xs[hi] - xs[lo];
    return d > 0 ? ys[lo] + (ys[hi] - ys[lo]) * (x - xs[lo]) / d : ys[lo];
}

static int have_shapes(const fa_result *r)
{
    return r->shapes && r->n_shape_stations >= 2 && r->shape_stations && r->n_mode_times >= 1 &&
           r->modes;
}

/* phi_i at station x and time t */
static double shape_at(const fa_result *r, size_t i, double x, double t)
{
    size_t j; double w;
    mode_time_bracket(r, t, &j, &w);
    size_t ns = r->n_shape_stations;
    double a = interp_x(r->shape_stations, r->shapes + (j * r->n_modes + i) * ns, ns, x);
    if (w >= 1.0 || r->n_mode_times < 2) return a;
    double b = interp_x(r->shape_stations, r->shapes + ((j + 1) * r->n_modes + i) * ns, ns, x);
    return w * a + (1.0 - w) * b;
}

static int fig_modes(rnd_fig *f, figctx *c, fa_error *err)
{
    const fa_result *r = c->r;
    if (r->n_modes == 0 || !r->mode_q) {
        fa_error_set(err, FA_EINVAL, "figure",
                     "figure 'modes': the result has no bending modes (n_modes = 0)");
        return FA_EINVAL;
    }
    size_t n = r->n_out, nm = r->n_modes;
    int shp = have_shapes(r);
    c->tmp = malloc(nm * n * sizeof(double));
    if (!c->tmp) { fa_error_set(err, FA_ENOMEM, "render", "out of memory"); return FA_ENOMEM; }
    for (size_t i = 0; i < nm; i++)
        for (size_t k = 0; k < n; k++) {
            double q = fa_result_mode(r, i, k);
            c->tmp[i * n + k] = shp ? q * shape_at(r, i, r->gimbal_station, r->hist[FA_H_T][k]) : q;
        }
    int per = nm <= 4;
    int np = per ? (int)nm : 1;
    pdef pd[4];
    memset(pd, 0, sizeof pd);
    for (size_t i = 0; i < nm && i < MAXSER; i++) {
        pdef *p = &pd[per ? i : 0];
        char lab[64];
        snprintf(lab, sizeof lab, "mode %zu", i + 1);
        if (per || i == 0) {
            if (per) snprintf(p->yname, sizeof p->yname, "Mode %zu", i + 1);
            else snprintf(p->yname, sizeof p->yname, "Deflection at gimbal");
            snprintf(p->yunit, sizeof p->yunit, "%s", shp ? len_unit(r) : "");
        }
        add_ser(p, r->hist[FA_H_T], c->tmp + i * n, n, lab, (int)i, per ? 0 : (int)i);
    }
    char sub[160], st[32];
    rnd_unit_pretty(st, sizeof st, len_unit(r));
    if (shp)
        snprintf(sub, sizeof sub,
                 "Elastic deflection q\xe1\xb5\xa2(t) \xcf\x86\xe1\xb5\xa2(x\xe1\xb5\x8d) at the "
                 "gimbal station x = %.4g %s",
                 r->gimbal_station, st);
    else
        snprintf(sub, sizeof sub,
                 "Generalized coordinates q\xe1\xb5\xa2(t) (no mode shapes in the result)");
    draw_stack(f, "Bending-mode deflection at the gimbal station", sub, pd, np, "Time", "s", NAN,
               NAN, 0, top_of(f, 1));
    return FA_OK;
}

static int fig_slosh(rnd_fig *f, figctx *c, fa_error *err)
{
    const fa_result *r = c->r;
    if (r->n_slosh == 0 || !r->slosh) {
        fa_error_set(err, FA_EINVAL, "figure",
                     "figure 'slosh': the result has no slosh masses (n_slosh = 0)");
        return FA_EINVAL;
    }
    size_t ns = r->n_slosh;
    int per = ns <= 4;
    pdef pd[4];
    memset(pd, 0, sizeof pd);
    for (size_t i = 0; i < ns && i < MAXSER; i++) {
        pdef *p = &pd[per ? i : 0];
        char lab[64];
        if (r->slosh_names && r->slosh_names[i][0])
            snprintf(lab, sizeof lab, "%.32s", r->slosh_names[i]);
        else snprintf(lab, sizeof lab, "tank %zu", i + 1);
        if (per || i == 0) {
            if (per) snprintf(p->yname, sizeof p->yname, "%s slosh", lab);
            else snprintf(p->yname, sizeof p->yname, "Slosh displacement");
            snprintf(p->yunit, sizeof p->yunit, "%s", len_unit(r));
        }
        add_ser(p, r->hist[FA_H_T], r->slosh + i * r->cap_out, r->n_out, lab, (int)i,
                per ? 0 : (int)i);
    }
    draw_stack(f, "Propellant slosh displacement",
               "Lateral displacement of each tank's first slosh mass", pd, per ? (int)ns : 1,
               "Time", "s", NAN, NAN, 0, top_of(f, 1));
    return FA_OK;
}

/* Nonzero when the result carries the yaw plane's loads (LOADS.md §1): the bending figures
 * then show both planes and the resultant. */
static int two_planes(const fa_result *r)
{
    return r->n_planes > 1 && r->bending_yaw && r->bending_res;
}

static int fig_bending(rnd_fig *f, figctx *c, fa_error *err)
{
    const fa_result *r = c->r;
    if (r->n_stations == 0 || !r->bending) {
        fa_error_set(err, FA_EINVAL, "figure",
                     "figure 'bending': the result has no bending-moment stations");
        return FA_EINVAL;
    }
    /* panels: the pitch plane alone, or the pitch plane, the yaw plane and the resultant */
    int np = two_planes(r) ? 3 : 1;
    const double *src[3] = {r->bending, r->bending_yaw, r->bending_res};
    static const char *const pname[3] = {"M pitch", "M yaw", "|M| resultant"};
    size_t k0 = c->k0, n = c->k1 - c->k0 + 1, nst = r->n_stations;
    if (nst > MAXSER) nst = MAXSER;
    c->tmp = malloc((size_t)np * nst * n * sizeof(double));
    if (!c->tmp) { fa_error_set(err, FA_ENOMEM, "render", "out of memory"); return FA_ENOMEM; }
    pdef pd[3];
    memset(pd, 0, sizeof pd);
    char mu[48];
    moment_unit(r, mu, sizeof mu);
    char lu[32];
    rnd_unit_pretty(lu, sizeof lu, len_unit(r));
    for (int v = 0; v < np; v++) {
        const char *nm = c->p->normalize ? "Bending moment / peak" : "Bending moment";
        if (np > 1)
            snprintf(pd[v].yname, sizeof pd[v].yname, "%s%s", pname[v],
                     c->p->normalize ? " / peak" : "");
        else snprintf(pd[v].yname, sizeof pd[v].yname, "%s", nm);
        snprintf(pd[v].yunit, sizeof pd[v].yunit, "%s", c->p->normalize ? "" : mu);
        for (size_t i = 0; i < nst; i++) {
            double *out = c->tmp + ((size_t)v * nst + i) * n, peak = 0;
            for (size_t k = 0; k < n; k++) {
                double val = src[v][i * r->cap_out + k0 + k];
                out[k] = val;
                if (fabs(val) > peak) peak = fabs(val);
            }
            if (c->p->normalize && peak > 0)
                for (size_t k = 0; k < n; k++) out[k] /= peak;
            char lab[64];
            snprintf(lab, sizeof lab, "x = %.4g %s", r->stations ? r->stations[i] : 0.0, lu);
            add_ser(&pd[v], r->hist[FA_H_T] + k0, out, n, lab, (int)i, (int)(i % 4));
        }
        pd[v].legend = 1;
    }
    char sub[192];
    int win = isfinite(c->p->t0) || isfinite(c->p->t1);
    double ta = r->hist[FA_H_T][c->k0], tb = r->hist[FA_H_T][c->k1];
    if (c->p->normalize)
        snprintf(sub, sizeof sub,
                 "Each station normalized to its peak |M| over %s%.1f\xe2\x80\x93%.1f s",
                 win ? "the window " : "", ta, tb);
    else
        snprintf(sub, sizeof sub, "Force-summation bending moment%s%s, t = %.1f\xe2\x80\x93%.1f s",
                 np > 1 ? " in both planes and their resultant" : "",
                 win ? " (expanded view)" : "", ta, tb);
    draw_stack(f, "Bending moment at the stations", sub, pd, np, "Time", "s",
               win ? ta : NAN, win ? tb : NAN, 0, top_of(f, 1));
    return FA_OK;
}

/* Vertical marker at x in a rnd_panel (the controlling station), dashed, in colour col. */
static void panel_vline(rnd_fig *f, const rnd_panel *p, double x, rnd_rgba col)
{
    if (!(x >= p->xa.lo && x <= p->xa.hi)) return;
    float X = rnd_panel_px(p, x), d[4];
    int nd = rnd_dash_pattern(1, f->lw, d);
    float xs[2] = {X, X}, ys[2] = {p->y0, p->y1};
    rnd_cv_polyline(&f->ctx->cv, xs, ys, 2, f->lw * 1.3f, col, d, nd, NULL);
}

static const rnd_rgba C_CONTROL = {200, 30, 30, 255}; /* the controlling station's marker */

/* The controlling station of an assessed flight (NaN when none). */
static double controlling_station(const fa_result *r)
{
    return r->verdict.assessed && isfinite(r->verdict.controlling.margin)
               ? r->verdict.controlling.station
               : NAN;
}

/* Margins along the body (LOADS.md §3): the applied line loads against the allowables (each
 * divided by the factor of safety, so a margin >= 0 is a curve below its allowable), then each
 * node's least margin of safety over the assessment window, the controlling station marked. */
static int fig_margins(rnd_fig *f, figctx *c, fa_error *err)
{
    const fa_result *r = c->r;
    size_t n = r->n_env;
    if (!r->verdict.assessed || !r->env_margins || n < 2 || !r->env_line_comp ||
        !r->env_line_tens) {
        fa_error_set(err, FA_EINVAL, "figure",
                     "figure 'margins': the result has no margins (the spec gives no allowables)");
        return FA_EINVAL;
    }
    double fs = r->verdict.factor_of_safety > 0 ? r->verdict.factor_of_safety : 1.0;
    c->tmp = malloc(3 * n * sizeof(double));
    if (!c->tmp) { fa_error_set(err, FA_ENOMEM, "render", "out of memory"); return FA_ENOMEM; }
    double *ac = c->tmp, *at = c->tmp + n, *ms = c->tmp + 2 * n;
    /* lightly loaded stations have margins in the thousands: the curve is clipped one unit
       above the least margin (at least at MS = 1) so the critical region stays readable */
    double mmin = INFINITY;
    for (size_t s = 0; s < n; s++)
        if (isfinite(r->env_margins[s].margin)) mmin = fmin(mmin, r->env_margins[s].margin);
    double cap = isfinite(mmin) ? fmax(1.0, mmin + 1.0) : 1.0;
    int clipped = 0;
    for (size_t s = 0; s < n; s++) {
        ac[s] = r->allow_line_comp ? r->allow_line_comp[s] / fs : NAN;
        at[s] = r->allow_line_tens ? r->allow_line_tens[s] / fs : NAN;
        double v = r->env_margins[s].margin;
        ms[s] = isfinite(v) ? fmin(v, cap) : v == INFINITY ? cap : NAN;
        clipped |= v > cap;
    }
    pdef pd[2];
    memset(pd, 0, sizeof pd);
    char ll[48];
    snprintf(ll, sizeof ll, "%s", fa_unit_label("F/L", r->units));
    snprintf(pd[0].yname, sizeof pd[0].yname, "Line load");
    snprintf(pd[0].yunit, sizeof pd[0].yunit, "%s", ll);
    char la[64], lb[64];
    add_ser(&pd[0], r->env_station, r->env_line_comp, n, "compression side, max", 0, 0);
    add_ser(&pd[0], r->env_station, r->env_line_tens, n, "tension side, max", 1, 0);
    snprintf(la, sizeof la, "compression allowable / %.3g", fs);
    snprintf(lb, sizeof lb, "tension allowable / %.3g", fs);
    add_ser(&pd[0], r->env_station, ac, n, la, 0, 1);
    add_ser(&pd[0], r->env_station, at, n, lb, 1, 1);
    pd[0].legend = 1;
    snprintf(pd[1].yname, sizeof pd[1].yname, "Least margin of safety");
    add_ser(&pd[1], r->env_station, ms, n, "MS = allowable / (FS applied) \xe2\x88\x92 1", 2, 0);
    pd[1].legend = 1;
    double xc = controlling_station(r);
    const fa_margin *g = &r->verdict.controlling;
    char sub[256], lu[32];
    rnd_unit_pretty(lu, sizeof lu, len_unit(r));
    if (isfinite(xc))
        snprintf(sub, sizeof sub,
                 "%s: least margin %+.3f at x = %.4g %s (%s, t = %.1f s, %s plane); FS %.3g",
                 r->verdict.go ? "GO" : "NO-GO", g->margin, xc, lu, fa_criterion_name(g->criterion),
                 g->time, fa_plane_name(g->plane), fs);
    else
        snprintf(sub, sizeof sub, "%s: no structural allowable is loaded; FS %.3g",
                 r->verdict.go ? "GO" : "NO-GO", fs);
    size_t sl = strlen(sub);
    if (clipped && sl < sizeof sub)
        snprintf(sub + sl, sizeof sub - sl, "; margins above %.3g drawn at %.3g", cap, cap);
    draw_stack(f, "Margins of safety along the vehicle", sub, pd, 2, "Station from the aft end",
               len_unit(r), 0.0, r->length > 0 ? r->length : NAN, 0, top_of(f, 1));
    /* the layout draw_stack just made (the context's own record; render_last_layout is the
     * public face of the same array) */
    const render_panel_info *pi = f->ctx->panels;
    if (f->ctx->n_panels == 2 && isfinite(xc)) {
        for (int i = 0; i < 2; i++) {
            rnd_panel pp;
            memset(&pp, 0, sizeof pp);
            pp.x0 = (float)pi[i].x0;
            pp.x1 = (float)pi[i].x1;
            pp.y0 = (float)pi[i].y0;
            pp.y1 = (float)pi[i].y1;
            pp.xa.lo = pi[i].xlo; pp.xa.hi = pi[i].xhi; pp.ya.lo = pi[i].ylo; pp.ya.hi = pi[i].yhi;
            panel_vline(f, &pp, xc, C_CONTROL);
            if (i == 1) {
                rnd_plot_hline(f, &pp, 0.0, (rnd_rgba){90, 90, 90, 255}, 1);
                char lab[96];
                snprintf(lab, sizeof lab, "controlling station x = %.4g %s", xc, lu);
                rnd_fig_text(f, rnd_panel_px(&pp, xc) + f->fs * 0.4f, pp.y0 + f->fs * 0.4f, lab,
                             0.85f, FONT_REGULAR, C_CONTROL, 0.0f, 0.0f);
            }
        }
    }
    return FA_OK;
}

/* The classic design-load indicator (LOADS.md §4): q times the total angle of attack, its
 * limit when the allowables give one; the angles of both planes; the dynamic pressure. */
static int fig_qalpha(rnd_fig *f, figctx *c, fa_error *err)
{
    const fa_result *r = c->r;
    if (need_hist(r, FA_H_Q_ALPHA, err) || need_hist(r, FA_H_ALPHA_TOTAL, err) ||
        need_hist(r, FA_H_Q, err) || need_hist(r, FA_H_ALPHA, err))
        return FA_EINVAL;
    const double *t = r->hist[FA_H_T];
    size_t n = r->n_out;
    pdef pd[3];
    memset(pd, 0, sizeof pd);
    snprintf(pd[0].yname, sizeof pd[0].yname, "q \xc2\xb7 \xce\xb1\xe2\x82\x9c");
    snprintf(pd[0].yunit, sizeof pd[0].yunit, "%s", ulabel(r, FA_H_Q_ALPHA));
    add_ser(&pd[0], t, r->hist[FA_H_Q_ALPHA], n, "q \xce\xb1\xe2\x82\x9c", 0, 0);
    double lim = r->verdict.assessed ? r->verdict.q_alpha_allowable : 0;
    double *limit = NULL;
    if (lim > 0) {
        limit = c->tmp = malloc(n * sizeof(double));
        if (!limit) { fa_error_set(err, FA_ENOMEM, "render", "out of memory"); return FA_ENOMEM; }
        for (size_t k = 0; k < n; k++) limit[k] = lim;
        add_ser(&pd[0], t, limit, n, "limit", 7, 1);
    }
    pd[0].legend = 1;
    snprintf(pd[1].yname, sizeof pd[1].yname, "Angles");
    snprintf(pd[1].yunit, sizeof pd[1].yunit, "deg");
    add_ser(&pd[1], t, r->hist[FA_H_ALPHA], n, "\xce\xb1 (pitch)", 1, 0);
    if (r->n_planes > 1 && r->hist[FA_H_BETA])
        add_ser(&pd[1], t, r->hist[FA_H_BETA], n, "\xce\xb2 (yaw)", 3, 0);
    add_ser(&pd[1], t, r->hist[FA_H_ALPHA_TOTAL], n, "\xce\xb1\xe2\x82\x9c (total)", 2, 1);
    pd[1].legend = 1;
    snprintf(pd[2].yname, sizeof pd[2].yname, "Dynamic pressure");
    snprintf(pd[2].yunit, sizeof pd[2].yunit, "%s", ulabel(r, FA_H_Q));
    add_ser(&pd[2], t, r->hist[FA_H_Q], n, "q", 4, 0);
    char sub[192], uq[48];
    rnd_unit_pretty(uq, sizeof uq, ulabel(r, FA_H_Q_ALPHA));
    int o =
        snprintf(sub, sizeof sub, "max q \xce\xb1\xe2\x82\x9c %.0f %s at t = %.1f s (Mach %.2f)",
                 r->max_q_alpha.value, uq, r->max_q_alpha.time, r->max_q_alpha.mach);
    if (lim > 0 && o > 0 && (size_t)o < sizeof sub)
        snprintf(sub + o, sizeof sub - (size_t)o, "; limit %.0f", lim);
    draw_stack(f, "q \xc2\xb7 \xce\xb1 (dynamic pressure times the total angle of attack)", sub, pd,
               3, "Time", "s", NAN, NAN, 0, top_of(f, 1));
    return FA_OK;
}

static int fig_envelope(rnd_fig *f, figctx *c, fa_error *err)
{
    const fa_result *r = c->r;
    if (r->n_env < 2 || !r->env_station || !r->env_max || !r->env_min) {
        fa_error_set(
            err, FA_EINVAL, "figure",
            "figure 'bending-envelope': the result has no envelope (outputs.envelope off)");
        return FA_EINVAL;
    }
    /* the pitch plane; with two planes also the yaw plane's envelope and the resultant's */
    int two = r->n_planes > 1 && r->env_yaw_max && r->env_yaw_min && r->env_res_max;
    pdef pdv[3];
    memset(pdv, 0, sizeof pdv);
    pdef *p0 = &pdv[0];
    char mu[48];
    moment_unit(r, mu, sizeof mu);
    snprintf(p0->yname, sizeof p0->yname, two ? "M pitch" : "Bending moment");
    snprintf(p0->yunit, sizeof p0->yunit, "%s", mu);
    p0->fx = r->env_station; p0->flo = r->env_min; p0->fhi = r->env_max; p0->fn = r->n_env;
    p0->fcolor = 0; p0->fill_legend = 1;
    snprintf(p0->fill_label, sizeof p0->fill_label, "flight envelope");
    add_ser(p0, r->env_station, r->env_max, r->n_env, "max over the flight", 0, 0);
    add_ser(p0, r->env_station, r->env_min, r->n_env, "min over the flight", 0, 1);
    char lab[64];
    snprintf(lab, sizeof lab, "at max q (t = %.1f s)", r->max_q.time);
    if (r->env_at_maxq) add_ser(p0, r->env_station, r->env_at_maxq, r->n_env, lab, 1, 0);
    if (two) {
        pdef *y = &pdv[1], *res = &pdv[2];
        snprintf(y->yname, sizeof y->yname, "M yaw");
        snprintf(y->yunit, sizeof y->yunit, "%s", mu);
        y->fx = r->env_station; y->flo = r->env_yaw_min; y->fhi = r->env_yaw_max; y->fn = r->n_env;
        y->fcolor = 3; y->fill_legend = 1;
        snprintf(y->fill_label, sizeof y->fill_label, "flight envelope");
        add_ser(y, r->env_station, r->env_yaw_max, r->n_env, "max over the flight", 3, 0);
        add_ser(y, r->env_station, r->env_yaw_min, r->n_env, "min over the flight", 3, 1);
        snprintf(res->yname, sizeof res->yname, "|M| resultant");
        snprintf(res->yunit, sizeof res->yunit, "%s", mu);
        add_ser(res, r->env_station, r->env_res_max, r->n_env, "max over the flight", 2, 0);
        res->legend = 1;
    }
    double mx = 0, xs = 0;
    for (size_t s = 0; s < r->n_env; s++) {
        if (fabs(r->env_max[s]) > mx) { mx = fabs(r->env_max[s]); xs = r->env_station[s]; }
        if (fabs(r->env_min[s]) > mx) { mx = fabs(r->env_min[s]); xs = r->env_station[s]; }
        if (two && r->env_res_max[s] > mx) { mx = r->env_res_max[s]; xs = r->env_station[s]; }
    }
    char sub[192], mu2[48], lu[32];
    rnd_unit_pretty(mu2, sizeof mu2, mu);
    rnd_unit_pretty(lu, sizeof lu, len_unit(r));
    snprintf(sub, sizeof sub,
             mx >= 1000 ? "Peak |M|%s %.0f %s at x = %.4g %s" : "Peak |M|%s %.4g %s at x = %.4g %s",
             two ? " (resultant)" : "", mx, mu2, xs, lu);
    draw_stack(f, "Bending-moment envelope along the vehicle", sub, pdv, two ? 3 : 1,
               "Station from the aft end", len_unit(r), NAN, NAN, 0, top_of(f, 1));
    return FA_OK;
}

/* ---------------------------------- deformed vehicle ---------------------------------- */

static double nice_floor(double v)
{
    if (!(v > 0) || !isfinite(v)) return 1.0;
    double m = pow(10.0, floor(log10(v))), n = v / m;
    return (n >= 5 ? 5 : n >= 2 ? 2 : 1) * m;
}

static rnd_rgba coolwarm(double s) /* s in [-1, 1] */
{
    if (s < -1) s = -1;
    if (s > 1) s = 1;
    const rnd_rgba lo = {59, 76, 192, 255}, mid = {232, 232, 232, 255}, hi = {180, 4, 38, 255};
    return s < 0 ? rnd_rgba_mix(mid, lo, (float)-s) : rnd_rgba_mix(mid, hi, (float)s);
}

static double hist_at(const fa_result *r, int id, size_t k, double w)
{
    const double *h = r->hist[id];
    if (!h) return NAN;
    return k + 1 < r->n_out ? (1 - w) * h[k] + w * h[k + 1] : h[k];
}

static double arr_at(const double *a, size_t k, double w, size_t n)
{
    return k + 1 < n ? (1 - w) * a[k] + w * a[k + 1] : a[k];
}

/* Exaggerated elastic deflection of the centerline at station x, time t. */
static double u_at(const fa_result *r, size_t nm, const double *qk, double t, double fac, double x)
{
    double u = 0;
    for (size_t i = 0; i < nm; i++) u += shape_at(r, i, x, t) * qk[i];
    return u * fac;
}

/* The deformed-vehicle figure: what its drawing steps share. */
typedef struct {
    rnd_fig *f;
    const fa_result *r;
    double t, w;          /* the figure's time, between samples k and k + 1 (weight w) */
    size_t k, n;          /* sample index, number of samples */
    double L, D, R, nose; /* length, diameter, radius, nose-cone length (0: none) */
    size_t nm;            /* modes drawn */
    double qk[16];        /* their coordinates at t */
    double fac, sfac;     /* exaggeration of the deflection and of the slosh displacement */
    double delta;         /* gimbal angle at t, degrees */
    int has_bd;           /* the result has the bending distribution */
    double *bd, mref;     /* bending moment at t along r->env_station; colour scale */
    char mu[48];          /* moment unit */
    rnd_panel scene, side;    /* the vehicle above, the bending distribution below */
    double ppu;           /* scene pixels per length unit */
    /* the planes: the pitch plane, and the yaw plane when it was flown (one scene each); the
       fields above (nm, qk, delta, bd, scene) are the plane being drawn (deformed_plane) */
    int np, yaw;          /* planes drawn; the one being drawn is the yaw plane */
    const char *name;     /* its label ("pitch plane"; NULL with one plane) */
    const double *slosh;  /* its slosh histories */
    size_t nmv[2];
    double qkv[2][16], deltav[2];
    double *bdv[2];
    rnd_panel scenes[2];
    double xc;            /* the controlling station of an assessed flight (NaN: none) */
} deformed;

static double def_u(const deformed *d, double x)
{
    return u_at(d->r, d->nm, d->qk, d->t, d->fac, x);
}

#define SX(x) rnd_panel_px(&d->scene, (x))
#define SY(y) rnd_panel_py(&d->scene, (y))

/* The time drawn (params.time, else the time of max q) and its sample bracket. */
static void deformed_time(deformed *d, const render_params *p)
{
    const fa_result *r = d->r;
    const double *T = r->hist[FA_H_T];
    size_t n = d->n;
    double t = p->time;
    if (!isfinite(t)) {
        t = r->max_q.time;
        if (!(t >= T[0] && t <= T[n - 1]) && r->hist[FA_H_Q]) {
            double qm = -INFINITY;
            for (size_t k = 0; k < n; k++)
                if (r->hist[FA_H_Q][k] > qm) {
                    qm = r->hist[FA_H_Q][k];
                    t = T[k];
                }
        }
        if (!(t >= T[0] && t <= T[n - 1])) t = T[0];
    }
    size_t k = 0;
    while (k + 2 < n && T[k + 1] <= t) k++;
    double w = (k + 1 < n && T[k + 1] > T[k]) ? (t - T[k]) / (T[k + 1] - T[k]) : 0.0;
    if (w < 0) w = 0;
    if (w > 1) w = 1;
    d->t = t;
    d->k = k;
    d->w = w;
}

/* The flight-wide largest elastic deflection of a plane's modal history mode_q. */
static double max_deflection(const fa_result *r, size_t nm, const double *mode_q)
{
    const double *T = r->hist[FA_H_T];
    size_t ns = r->n_shape_stations;
    double umax = 0;
    for (size_t kk = 0; kk < r->n_out && nm; kk++) {
        size_t j;
        double ww;
        mode_time_bracket(r, T[kk], &j, &ww);
        if (ww < 0.5 && j + 1 < r->n_mode_times) j++;
        for (size_t s = 0; s < ns; s++) {
            double u = 0;
            for (size_t i = 0; i < nm; i++)
                u += r->shapes[(j * r->n_modes + i) * ns + s] * mode_q[i * r->cap_out + kk];
            if (fabs(u) > umax) umax = fabs(u);
        }
    }
    return umax;
}

/* Exaggeration factors (over the planes drawn): flight-wide max deflection to 5 % of the
 * length (unless given), max slosh displacement to 30 % of the diameter; each plane's modal
 * coordinates at t. */
static void deformed_scales(deformed *d, const render_params *p)
{
    const fa_result *r = d->r;
    size_t n = d->n;
    const double *mq[2] = {r->mode_q, r->mode_q_yaw};
    const double *sl[2] = {r->slosh, r->slosh_yaw};
    double fac = p->exaggeration;
    if (!(fac > 0)) {
        double umax = 0;
        for (int v = 0; v < d->np; v++) umax = fmax(umax, max_deflection(r, d->nmv[v], mq[v]));
        fac = umax > 0 ? nice_floor(0.05 * d->L / umax) : 1.0;
        if (fac < 1) fac = 1;
    }
    d->fac = fac;
    for (int v = 0; v < d->np; v++) {
        if (d->nmv[v] > 16) d->nmv[v] = 16;
        for (size_t i = 0; i < d->nmv[v]; i++)
            d->qkv[v][i] = arr_at(mq[v] + i * r->cap_out, d->k, d->w, n);
    }
    double sfac = 1.0;
    if (r->n_slosh && r->slosh) {
        double zmax = 0;
        for (int v = 0; v < d->np; v++)
            for (size_t i = 0; sl[v] && i < r->n_slosh; i++)
                for (size_t kk = 0; kk < n; kk++) {
                    double z = fabs(sl[v][i * r->cap_out + kk]);
                    if (z > zmax) zmax = z;
                }
        sfac = zmax > 0 ? nice_floor(0.3 * d->D / zmax) : 1.0;
        if (sfac < 1) sfac = 1;
    }
    d->sfac = sfac;
}

/* Each plane's bending distribution at t (into scratch the caller frees) and the colour
 * scale of both. */
static int deformed_bending(deformed *d, figctx *c, fa_error *err)
{
    const fa_result *r = d->r;
    size_t k = d->k, n = d->n;
    double w = d->w;
    const double *dist[2] = {r->bend_dist, r->bend_dist_yaw};
    d->has_bd = r->bend_dist && r->n_env >= 2 && r->env_station;
    d->mref = 0;
    d->bdv[0] = d->bdv[1] = NULL;
    if (!d->has_bd) return FA_OK;
    c->tmp = malloc((size_t)d->np * r->n_env * sizeof(double));
    if (!c->tmp) { fa_error_set(err, FA_ENOMEM, "render", "out of memory"); return FA_ENOMEM; }
    for (int v = 0; v < d->np; v++) {
        if (!dist[v]) continue;
        double *bd = d->bdv[v] = c->tmp + (size_t)v * r->n_env;
        for (size_t s = 0; s < r->n_env; s++) {
            double a = dist[v][k * r->n_env + s];
            double b = k + 1 < n ? dist[v][(k + 1) * r->n_env + s] : a;
            bd[s] = (1 - w) * a + w * b;
        }
        for (size_t i = 0; i < n * r->n_env; i++)
            if (fabs(dist[v][i]) > d->mref) d->mref = fabs(dist[v][i]);
    }
    if (!(d->mref > 0)) d->mref = 1;
    return FA_OK;
}

/* Title and the flight condition at t. */
static void deformed_title(deformed *d)
{
    const fa_result *r = d->r;
    size_t k = d->k;
    double w = d->w;
    char title[96], sub[320], uh[32], uq[48];
    rnd_unit_pretty(uh, sizeof uh, ulabel(r, FA_H_ALTITUDE));
    rnd_unit_pretty(uq, sizeof uq, ulabel(r, FA_H_Q));
    moment_unit(r, d->mu, sizeof d->mu);
    double alpha = hist_at(r, FA_H_ALPHA, k, w);
    d->deltav[0] = hist_at(r, FA_H_DELTA, k, w);
    if (d->np > 1) d->deltav[1] = hist_at(r, FA_H_DELTA_YAW, k, w);
    snprintf(title, sizeof title, "Deformed vehicle at t = %.2f s", d->t);
    /* the second angle: the gimbal's with one plane, the sideslip with two */
    int two = d->np > 1;
    int o = snprintf(sub, sizeof sub,
                     two ? "h = %.0f %s    Mach %.2f    q = %.0f %s    \xce\xb1 = %.2f\xc2\xb0    "
                           "\xce\xb2 = %.2f\xc2\xb0    deflection \xc3\x97%g"
                         : "h = %.0f %s    Mach %.2f    q = %.0f %s    \xce\xb1 = %.2f\xc2\xb0    "
                           "\xce\xb4 = %.2f\xc2\xb0    deflection \xc3\x97%g",
                     hist_at(r, FA_H_ALTITUDE, k, w), uh, hist_at(r, FA_H_MACH, k, w),
                     hist_at(r, FA_H_Q, k, w), uq, alpha,
                     two ? hist_at(r, FA_H_BETA, k, w) : d->deltav[0], d->fac);
    if (r->n_slosh && o > 0 && (size_t)o < sizeof sub)
        o += snprintf(sub + o, sizeof sub - (size_t)o, ", slosh \xc3\x97%g", d->sfac);
    if (isfinite(d->xc) && o > 0 && (size_t)o < sizeof sub) {
        char lu[32];
        rnd_unit_pretty(lu, sizeof lu, len_unit(r));
        snprintf(sub + o, sizeof sub - (size_t)o, "    controlling station x = %.4g %s (MS %+.2f)",
                 d->xc, lu, r->verdict.controlling.margin);
    }
    rnd_fig_title(d->f, title, sub);
}

/* Layout: the scene on top, the bending distribution below, sharing the station axis; the
 * scene's y scale equals its x scale. */
static void deformed_layout(deformed *d)
{
    rnd_fig *f = d->f;
    const fa_result *r = d->r;
    double L = d->L;
    float top = top_of(f, 1);
    rnd_panel *side = &d->side, *scene = &d->scene;
    memset(side, 0, sizeof *side);
    double xlo = -0.14 * L, xhi = 1.04 * L;
    rnd_axis_nice(&side->xa, xlo, xhi, targets((float)f->W * 0.7f, f->fs * 6.5f), 1);
    if (d->has_bd) {
        double lo = INFINITY, hi = -INFINITY;
        for (int v = 0; v < d->np; v++)
            if (d->bdv[v]) minmax(d->bdv[v], r->n_env, &lo, &hi);
        if (r->env_max) minmax(r->env_max, r->n_env, &lo, &hi);
        if (r->env_min) minmax(r->env_min, r->n_env, &lo, &hi);
        rnd_axis_nice(&side->ya, lo, hi, targets((float)f->H * 0.3f, f->fs * 2.6f), 0);
        rnd_axis_title(side->ytitle, sizeof side->ytitle, "Bending moment", d->mu, side->ya.exp10);
    }
    rnd_axis_title(side->xtitle, sizeof side->xtitle, "Station from the aft end", len_unit(r),
                   side->xa.exp10);
    float left = d->has_bd ? rnd_fig_left_margin(f, side, 1) : f->fs * 2.0f;
    float right = f->fs * 7.5f;
    float bottom = (float)f->H - f->fs * 0.4f;
    /* one scene per plane, stacked, sharing the height of the one scene */
    float scenes_h =
        d->has_bd ? 0.52f * (bottom - top - f->fs * 3.2f) : bottom - top - f->fs * 3.2f;
    float gap = d->np > 1 ? f->fs * 0.6f : 0.0f;
    float one_h = (scenes_h - gap * (float)(d->np - 1)) / (float)d->np;
    double ppu = 0;
    for (int v = 0; v < d->np; v++) {
        rnd_panel *sc = &d->scenes[v];
        memset(sc, 0, sizeof *sc);
        sc->x0 = floorf(left) + 0.5f;
        sc->x1 = floorf(f->W - right) + 0.5f;
        sc->y0 = floorf(top + (float)v * (one_h + gap)) + 0.5f;
        sc->y1 = floorf(top + (float)v * (one_h + gap) + one_h) + 0.5f;
        sc->xa = side->xa;
        ppu = (sc->x1 - sc->x0) / (xhi - xlo);
        sc->xa.lo = xlo; sc->xa.hi = xhi;
        double half = 0.5 * (sc->y1 - sc->y0) / ppu;
        sc->ya.lo = -half; sc->ya.hi = half; sc->ya.step = half; sc->ya.exp10 = 0;
    }
    *scene = d->scenes[0];
    side->xa.lo = xlo; side->xa.hi = xhi;
    side->x0 = scene->x0; side->x1 = scene->x1;
    side->y0 = floorf(d->scenes[d->np - 1].y1 + f->fs * 1.2f) + 0.5f;
    side->y1 = floorf(bottom - f->fs * 3.2f) + 0.5f;
    side->xlabels = 1;
    d->ppu = ppu;
}

/* The body: the deformed centerline at NB stations, the radius around it, coloured by the
 * bending moment; the undeformed axis dashed, the deformed one dash-dot, the outline. */
static void deformed_body(deformed *d)
{
    rnd_fig *f = d->f;
    const fa_result *r = d->r;
    rnd_canvas *cv = &f->ctx->cv;
    double L = d->L, R = d->R, nose = d->nose;
    enum { NB = 161 };
    float ux[NB], uy[NB], ox[2][NB], oy[2][NB];
    rnd_rgba col[NB];
    for (int i = 0; i < NB; i++) {
        double x = L * i / (NB - 1);
        ux[i] = (float)x;
        uy[i] = (float)def_u(d, x);
        double m = d->has_bd ? interp_x(r->env_station, d->bd, r->n_env, x) : 0;
        col[i] = d->has_bd ? coolwarm(m / d->mref) : (rnd_rgba){205, 210, 218, 255};
    }
    for (int i = 0; i < NB; i++) {
        int a = i > 0 ? i - 1 : 0, b = i < NB - 1 ? i + 1 : NB - 1;
        double tx = ux[b] - ux[a], ty = uy[b] - uy[a], tl = sqrt(tx * tx + ty * ty);
        double nx = -ty / tl, ny = tx / tl;
        double x = ux[i], rad = (nose > 0 && x > L - nose) ? R * (L - x) / nose : R;
        for (int sgn = 0; sgn < 2; sgn++) {
            double s = sgn ? -rad : rad;
            ox[sgn][i] = SX(ux[i] + s * nx);
            oy[sgn][i] = SY(uy[i] + s * ny);
        }
    }
    for (int i = 0; i + 1 < NB; i++) {
        float q1[6] = {ox[0][i], oy[0][i], ox[0][i + 1], oy[0][i + 1], ox[1][i + 1], oy[1][i + 1]};
        rnd_rgba c1[3] = {col[i], col[i + 1], col[i + 1]};
        rnd_cv_tri3(cv, q1, c1);
        float q2[6] = {ox[0][i], oy[0][i], ox[1][i + 1], oy[1][i + 1], ox[1][i], oy[1][i]};
        rnd_rgba c2[3] = {col[i], col[i + 1], col[i]};
        rnd_cv_tri3(cv, q2, c2);
    }
    /* undeformed axis, dashed */
    {
        float xs[2] = {SX(-0.02 * L), SX(1.02 * L)}, ys[2] = {SY(0), SY(0)}, dp[4];
        int nd = rnd_dash_pattern(1, f->lw, dp);
        rnd_cv_polyline(cv, xs, ys, 2, f->lw * 0.8f, (rnd_rgba){60, 60, 60, 255}, dp, nd, NULL);
    }
    /* deformed centerline, thin dash-dot */
    {
        float xs[NB], ys[NB], dp[4];
        for (int i = 0; i < NB; i++) { xs[i] = SX(ux[i]); ys[i] = SY(uy[i]); }
        int nd = rnd_dash_pattern(2, f->lw * 0.7f, dp);
        rnd_cv_polyline(cv, xs, ys, NB, f->lw * 0.6f, (rnd_rgba){90, 90, 90, 255}, dp, nd, NULL);
    }
    /* outline */
    rnd_cv_polyline(cv, ox[0], oy[0], NB, f->lw, RND_C_BLACK, NULL, 0, NULL);
    rnd_cv_polyline(cv, ox[1], oy[1], NB, f->lw, RND_C_BLACK, NULL, 0, NULL);
    rnd_cv_seg(cv, ox[0][0], oy[0][0], ox[1][0], oy[1][0], f->lw, RND_C_BLACK);
}

/* The engine at the gimbal, at its angle delta (relative to the local deformed axis). */
static void deformed_engine(deformed *d)
{
    rnd_fig *f = d->f;
    rnd_canvas *cv = &f->ctx->cv;
    double L = d->L, D = d->D, R = d->R, delta = d->delta;
    double xg = d->r->gimbal_station, yg = def_u(d, xg);
    double slope = (def_u(d, xg + 0.01 * L) - def_u(d, xg - 0.01 * L)) / (0.02 * L);
    double ang = atan(slope) + (isfinite(delta) ? delta * FA_DEG : 0.0);
    double dx = -cos(ang), dy = -sin(ang), nx = -dy, ny = dx;
    double ln = 0.09 * L, w0 = 0.10 * D, w1 = 0.28 * D;
    double P[4][2] = {{xg + nx * w0, yg + ny * w0}, {xg - nx * w0, yg - ny * w0},
                      {xg + dx * ln - nx * w1, yg + dy * ln - ny * w1},
                      {xg + dx * ln + nx * w1, yg + dy * ln + ny * w1}};
    rnd_rgba ec = {70, 70, 78, 255};
    rnd_cv_tri(cv, SX(P[0][0]), SY(P[0][1]), SX(P[1][0]), SY(P[1][1]), SX(P[2][0]), SY(P[2][1]),
               ec);
    rnd_cv_tri(cv, SX(P[0][0]), SY(P[0][1]), SX(P[2][0]), SY(P[2][1]), SX(P[3][0]), SY(P[3][1]),
               ec);
    rnd_cv_circle(cv, SX(xg), SY(yg), f->lw * 2.0f, RND_C_BLACK);
    char lab[64];
    snprintf(lab, sizeof lab, "engine \xce\xb4%s = %.2f\xc2\xb0", d->yaw ? " yaw" : "", delta);
    rnd_fig_text(f, SX(xg + dx * ln - 0.02 * L), SY(-R) + f->fs * 1.7f, lab, 0.85f,
                 FONT_REGULAR, RND_C_TEXT, 0.0f, 0.0f);
}

/* The slosh masses at their stations, displaced (exaggerated) from the deformed axis. */
static void deformed_slosh(deformed *d)
{
    rnd_fig *f = d->f;
    const fa_result *r = d->r;
    rnd_canvas *cv = &f->ctx->cv;
    double D = d->D, R = d->R;
    for (size_t i = 0; d->slosh && r->slosh_station && i < r->n_slosh; i++) {
        double xs = arr_at(r->slosh_station + i * r->cap_out, d->k, d->w, d->n);
        double z = arr_at(d->slosh + i * r->cap_out, d->k, d->w, d->n);
        if (!isfinite(xs)) continue;
        double y = def_u(d, xs) + d->sfac * z;
        rnd_rgba sc = rnd_series_rgba(4 + (int)i);
        rnd_cv_circle(cv, SX(xs), SY(y), (float)(0.16 * D * d->ppu) + 1.0f, RND_C_BLACK);
        rnd_cv_circle(cv, SX(xs), SY(y), (float)(0.16 * D * d->ppu), sc);
        char lab[48];
        if (r->slosh_names && r->slosh_names[i][0])
            snprintf(lab, sizeof lab, "%.32s", r->slosh_names[i]);
        else snprintf(lab, sizeof lab, "slosh %zu", i + 1);
        rnd_fig_text(f, SX(xs), SY(def_u(d, xs) - R) + f->fs * 0.3f, lab, 0.85f, FONT_REGULAR,
                     RND_C_TEXT, 0.5f, 0.0f);
    }
}

/* Velocity, wind and air-relative velocity at the c.g. in body axes, with their legend: in
 * pitch the inertial vectors rotated by -theta; in yaw the body components (the crosswind
 * along the lateral axis, turned by psi). */
static void deformed_velocities(deformed *d)
{
    rnd_fig *f = d->f;
    const fa_result *r = d->r;
    rnd_canvas *cv = &f->ctx->cv;
    size_t k = d->k;
    double w = d->w, L = d->L;
    double vb[2], ab[2], Vw;
    if (!d->yaw) {
        double V = hist_at(r, FA_H_VELOCITY, k, w), gam = hist_at(r, FA_H_GAMMA, k, w) * FA_DEG;
        double th = hist_at(r, FA_H_THETA, k, w) * FA_DEG;
        Vw = hist_at(r, FA_H_WIND, k, w);
        if (!(isfinite(V) && V > 0 && isfinite(gam) && isfinite(th))) return;
        if (!isfinite(Vw)) Vw = 0;
        double vi[2] = {V * cos(gam), V * sin(gam)}, wi[2] = {-Vw, 0.0};
        double ai[2] = {vi[0] - wi[0], vi[1] - wi[1]};
        double c0 = cos(-th), s0 = sin(-th);
        vb[0] = c0 * vi[0] - s0 * vi[1];
        vb[1] = s0 * vi[0] + c0 * vi[1];
        ab[0] = c0 * ai[0] - s0 * ai[1];
        ab[1] = s0 * ai[0] + c0 * ai[1];
    } else {
        double vx = hist_at(r, FA_H_VX, k, w), vz = hist_at(r, FA_H_VZ, k, w);
        double psi = hist_at(r, FA_H_PSI, k, w) * FA_DEG;
        Vw = hist_at(r, FA_H_CROSSWIND, k, w);
        if (!(isfinite(vx) && vx > 0 && isfinite(vz) && isfinite(psi))) return;
        if (!isfinite(Vw)) Vw = 0;
        vb[0] = vx;
        vb[1] = vz;
        ab[0] = vx - Vw * sin(psi);
        ab[1] = vz - Vw * cos(psi);
    }
    double V = hypot(vb[0], vb[1]), A = hypot(ab[0], ab[1]);
    double sc = 0.42 * L / fmax(V, A);
    double x0 = r->hist[FA_H_XCG] ? hist_at(r, FA_H_XCG, k, w) : 0.5 * L;
    if (!isfinite(x0)) x0 = 0.5 * L;
    double y0 = def_u(d, x0);
    float head = f->fs * 0.9f, lw2 = f->lw * 1.4f;
    float X0 = SX(x0), Y0 = SY(y0);
    float XV = SX(x0 + vb[0] * sc), YV = SY(y0 + vb[1] * sc);
    float XA = SX(x0 + ab[0] * sc), YA = SY(y0 + ab[1] * sc);
    rnd_cv_arrow(cv, X0, Y0, XV, YV, lw2, head, rnd_series_rgba(0));
    rnd_cv_arrow(cv, X0, Y0, XA, YA, lw2, head, rnd_series_rgba(1));
    rnd_cv_arrow(cv, XA, YA, XV, YV, lw2, head * 0.8f, rnd_series_rgba(2));
    rnd_legend_item it[3] = {{"velocity (inertial)", 0, 0, 0},
                             {"air-relative velocity", 1, 0, 0},
                             {"wind", 2, 0, 0}};
    char l0[80], l1[80], l2[80], uv[32];
    rnd_unit_pretty(uv, sizeof uv, ulabel(r, FA_H_VELOCITY));
    snprintf(l0, sizeof l0, "velocity %.0f %s", V, uv);
    snprintf(l1, sizeof l1, "air-relative %.0f %s", A, uv);
    snprintf(l2, sizeof l2, "%s %.0f %s", d->yaw ? "crosswind" : "wind", Vw, uv);
    it[0].label = l0; it[1].label = l1; it[2].label = l2;
    rnd_plot_legend(f, &d->scene, it, 3, 2);
}

/* The scene's frame and its note. */
static void deformed_frame(deformed *d)
{
    rnd_fig *f = d->f;
    rnd_canvas *cv = &f->ctx->cv;
    const rnd_panel *scene = &d->scene;
    float fw = fmaxf(1.0f, f->lw * 0.6f);
    rnd_rgba e = {170, 170, 170, 255};
    rnd_cv_seg(cv, scene->x0, scene->y0, scene->x1, scene->y0, fw, e);
    rnd_cv_seg(cv, scene->x0, scene->y1, scene->x1, scene->y1, fw, e);
    rnd_cv_seg(cv, scene->x0, scene->y0, scene->x0, scene->y1, fw, e);
    rnd_cv_seg(cv, scene->x1, scene->y0, scene->x1, scene->y1, fw, e);
    char note[200];
    snprintf(note, sizeof note,
             "%s%sbody axes, nose to the right; lateral deflection \xc3\x97%g; undeformed axis "
             "dashed", d->name ? d->name : "", d->name ? ": " : "", d->fac);
    rnd_fig_text(f, scene->x0 + f->fs * 0.5f, scene->y0 + f->fs * 0.5f, note, 0.85f, FONT_REGULAR,
                 RND_C_TEXT, 0.0f, 0.0f);
    rnd_panel_record(f, &d->scene);
}

/* The colour bar of the bending moment, right of the scene. */
static void deformed_colour_bar(deformed *d)
{
    rnd_fig *f = d->f;
    rnd_canvas *cv = &f->ctx->cv;
    const rnd_panel *scene = &d->scene;
    double mref = d->mref;
    float bx0 = scene->x1 + f->fs * 1.2f, bx1 = bx0 + f->fs * 1.1f;
    float by0 = scene->y0 + f->fs * 1.5f, by1 = scene->y1 - f->fs * 0.5f;
    enum { NCB = 32 };
    for (int i = 0; i < NCB; i++) {
        float ya = by1 - (by1 - by0) * i / NCB, yb = by1 - (by1 - by0) * (i + 1) / NCB;
        rnd_rgba ca = coolwarm(-1.0 + 2.0 * i / NCB), cb = coolwarm(-1.0 + 2.0 * (i + 1) / NCB);
        float q1[6] = {bx0, ya, bx1, ya, bx1, yb};
        rnd_rgba c1[3] = {ca, ca, cb};
        rnd_cv_tri3(cv, q1, c1);
        float q2[6] = {bx0, ya, bx1, yb, bx0, yb};
        rnd_rgba c2[3] = {ca, cb, cb};
        rnd_cv_tri3(cv, q2, c2);
    }
    rnd_axis cb;
    rnd_axis_nice(&cb, -mref, mref, 2, 1);
    char b[64];
    double vals[3] = {-mref, 0, mref};
    for (int i = 0; i < 3; i++) {
        rnd_axis_label(&cb, vals[i], b, sizeof b);
        float y = by1 - (by1 - by0) * (float)(i * 0.5);
        rnd_cv_seg(cv, bx1, y, bx1 + f->fs * 0.3f, y, f->lw * 0.7f, RND_C_AXIS);
        rnd_fig_text(f, bx1 + f->fs * 0.45f, y, b, 0.85f, FONT_REGULAR, RND_C_TEXT, 0.0f, 0.5f);
    }
    char ct[96];
    rnd_axis_title(ct, sizeof ct, "M", d->mu, cb.exp10);
    /* centred on the bar, but kept inside the figure */
    float tw = rnd_text_width(f->ctx, ct, (int)lroundf(f->fs * 0.85f), FONT_REGULAR);
    float cx = 0.5f * (bx0 + bx1);
    if (cx + 0.5f * tw > f->W - f->fs * 0.3f) cx = f->W - f->fs * 0.3f - 0.5f * tw;
    rnd_fig_text(f, cx, scene->y0 + f->fs * 0.3f, ct, 0.85f, FONT_REGULAR, RND_C_TEXT, 0.5f, 0.0f);
}

/* The side plot: each plane's distribution at t, the pitch plane's flight envelope dashed,
 * the controlling station. */
static void deformed_side(deformed *d)
{
    rnd_fig *f = d->f;
    const fa_result *r = d->r;
    rnd_panel *side = &d->side;
    rnd_panel_grid(f, side);
    if (r->env_max) rnd_plot_series(f, side, r->env_station, r->env_max, r->n_env, 7, 1, 0.8f);
    if (r->env_min) rnd_plot_series(f, side, r->env_station, r->env_min, r->n_env, 7, 1, 0.8f);
    for (int v = 0; v < d->np; v++)
        if (d->bdv[v])
            rnd_plot_series(f, side, r->env_station, d->bdv[v], r->n_env, v ? 3 : 1, 0, 1.2f);
    if (isfinite(d->xc)) panel_vline(f, side, d->xc, C_CONTROL);
    rnd_panel_frame(f, side);
    char l0[64], l1[64];
    snprintf(l0, sizeof l0, d->np > 1 ? "pitch plane at t = %.2f s" : "at t = %.2f s", d->t);
    snprintf(l1, sizeof l1, "yaw plane at t = %.2f s", d->t);
    rnd_legend_item it[3] = {{l0, 1, 0, 0}, {l1, 3, 0, 0}, {"flight envelope", 7, 1, 0}};
    if (d->np < 2) it[1] = it[2];
    rnd_plot_legend(f, side, it, d->np + (r->env_max ? 1 : 0), 0);
}

/* Make plane v the one the scene steps draw. */
static void deformed_plane(deformed *d, int v)
{
    d->yaw = v == 1;
    d->name = d->np > 1 ? (v ? "yaw plane" : "pitch plane") : NULL;
    d->scene = d->scenes[v];
    d->nm = d->nmv[v];
    memcpy(d->qk, d->qkv[v], sizeof d->qk);
    d->delta = d->deltav[v];
    d->bd = d->bdv[v];
    d->slosh = v ? d->r->slosh_yaw : d->r->slosh;
}

static int fig_deformed(rnd_fig *f, figctx *c, fa_error *err)
{
    const fa_result *r = c->r;
    if (!(r->length > 0) || !(r->diameter > 0)) {
        fa_error_set(err, FA_EINVAL, "figure",
                     "figure 'deformed': the result has no vehicle geometry (length, diameter)");
        return FA_EINVAL;
    }
    deformed dd, *d = &dd;
    memset(d, 0, sizeof *d);
    d->f = f;
    d->r = r;
    d->n = r->n_out;
    d->L = r->length;
    d->D = r->diameter;
    d->R = 0.5 * d->D;
    d->nose = r->nose_length > 0 && r->nose_length < d->L ? r->nose_length : 0.0;
    size_t nm = (r->mode_q && have_shapes(r)) ? r->n_modes : 0;
    /* the planes drawn: the pitch plane, and the yaw plane when it was flown */
    d->np = r->n_planes > 1 && r->mode_q_yaw && r->hist[FA_H_DELTA_YAW] && r->hist[FA_H_VZ] ? 2 : 1;
    d->nmv[0] = nm;
    d->nmv[1] = r->mode_q_yaw ? nm : 0;
    d->xc = controlling_station(r);
    deformed_time(d, c->p);
    deformed_scales(d, c->p);
    int rc = deformed_bending(d, c, err);
    if (rc) return rc;
    deformed_title(d);
    deformed_layout(d);
    rnd_canvas *cv = &f->ctx->cv;
    rnd_rgba sky = {247, 249, 252, 255};
    for (int v = 0; v < d->np; v++) {
        deformed_plane(d, v);
        rnd_cv_rect(cv, d->scene.x0, d->scene.y0, d->scene.x1, d->scene.y1, sky);
        deformed_body(d);
        deformed_engine(d);
        deformed_slosh(d);
        deformed_velocities(d);
        if (isfinite(d->xc)) panel_vline(f, &d->scene, d->xc, C_CONTROL);
        deformed_frame(d);
    }
    /* the colour bar spans the scenes */
    d->scene = d->scenes[0];
    d->scene.y1 = d->scenes[d->np - 1].y1;
    if (d->has_bd) {
        d->bd = d->bdv[0];
        deformed_colour_bar(d);
        deformed_side(d);
    } else {
        rnd_fig_text(f, 0.5f * (d->scene.x0 + d->scene.x1), d->scene.y1 + f->fs * 1.0f,
                     "(no bending-moment distribution in the result)", 0.9f, FONT_REGULAR,
                     RND_C_TEXT, 0.5f, 0.0f);
    }
    return FA_OK;
}

#undef SX
#undef SY

/* -------------------------------------------------------------------------------------- */

/* The figures, in the order the documentation lists them: name, builder. */
#define FIGURES(X)                                                                            \
    X("wind", fig_wind)                                                                       \
    X("trajectory", fig_trajectory)                                                           \
    X("attitude", fig_attitude)                                                               \
    X("modes", fig_modes)                                                                     \
    X("slosh", fig_slosh)                                                                     \
    X("bending", fig_bending)                                                                 \
    X("bending-envelope", fig_envelope)                                                       \
    X("deformed", fig_deformed)                                                               \
    X("margins", fig_margins)                                                                 \
    X("q-alpha", fig_qalpha)

const char *const render_figure_names[] = {
#define FIG_NAME(name, build) name,
    FIGURES(FIG_NAME)
#undef FIG_NAME
    NULL};

static const struct {
    const char *name;
    int (*build)(rnd_fig *f, figctx *c, fa_error *err);
} figures[] = {
#define FIG_ENTRY(name, build) {name, build},
    FIGURES(FIG_ENTRY)
#undef FIG_ENTRY
};

int rnd_fig_index(const char *name, fa_error *err)
{
    for (size_t i = 0; name && i < sizeof figures / sizeof figures[0]; i++)
        if (!strcmp(figures[i].name, name)) return (int)i;
    char known[256] = "";
    size_t o = 0;
    for (size_t i = 0; i < sizeof figures / sizeof figures[0] && o < sizeof known; i++)
        o += (size_t)snprintf(known + o, sizeof known - o, "%s%s", i ? ", " : "", figures[i].name);
    fa_error_set(err, FA_EINVAL, "figure", "unknown figure '%s' (known: %s)",
                 name ? name : "(null)", known);
    return -1;
}

int rnd_fig_build(render_ctx *ctx, const fa_result *r, const char *figure, const render_params *p,
                  fa_error *err)
{
    figctx c = {r, p, 0, r->n_out - 1, NULL};
    const double *T = r->hist[FA_H_T];
    double tf = T[0], tl = T[r->n_out - 1], eps = 1e-9 * fmax(1.0, fabs(tl));
    if (strcmp(figure, "bending") == 0 && (isfinite(p->t0) || isfinite(p->t1))) {
        double a = isfinite(p->t0) ? p->t0 : tf, b = isfinite(p->t1) ? p->t1 : tl;
        if (a < tf - eps || a > tl + eps) {
            fa_error_set(err, FA_EINVAL, "t0", "t0 = %g s is outside the flight [%g, %g] s", a, tf,
                         tl);
            return FA_EINVAL;
        }
        if (b < tf - eps || b > tl + eps || b <= a) {
            fa_error_set(err, FA_EINVAL, "t1",
                         "t1 = %g s must be after t0 = %g s and inside the flight [%g, %g] s", b, a,
                         tf, tl);
            return FA_EINVAL;
        }
        size_t k0 = 0, k1 = r->n_out - 1;
        while (k0 < r->n_out && T[k0] < a - eps) k0++;
        while (k1 > 0 && T[k1] > b + eps) k1--;
        if (k0 >= r->n_out || k1 <= k0) {
            fa_error_set(err, FA_EINVAL, "t1", "the window [%g, %g] s holds fewer than 2 samples",
                         a, b);
            return FA_EINVAL;
        }
        c.k0 = k0;
        c.k1 = k1;
    }
    int i = rnd_fig_index(figure, err);
    if (i < 0) return FA_EINVAL;
    rnd_fig f;
    rnd_fig_begin(&f, ctx, p->width, p->height);
    int rc = figures[i].build(&f, &c, err);
    free(c.tmp);
    if (rc == FA_OK && ctx->cv.oom) {
        fa_error_set(err, FA_ENOMEM, "render", "out of memory building the figure");
        rc = FA_ENOMEM;
    }
    return rc;
}

/* ---------------------------------- campaign figures ---------------------------------- */

static const char *c_moment_unit(const render_campaign *c, char *buf, size_t n)
{
    const char *F = fa_unit_label("F", c->units), *L = fa_unit_label("L", c->units);
    snprintf(buf, n, "%s*%s", F ? F : "", L ? L : "");
    return buf;
}

static int need_flown(const render_campaign *c, const char *figure, fa_error *err)
{
    if (c->flown > 0 && c->n_st > 0) return FA_OK;
    fa_error_set(err, FA_EINVAL, "figure", "figure '%s': %s", figure,
                 c->n_st ? "no member of the campaign flew" : "the campaign has no stations");
    return FA_EINVAL;
}

/* P(peak > M) per station on a log scale, with the 99.865 % level and each station's design
 * value on it. */
static int cfig_exceedance(rnd_fig *f, const render_campaign *c, fa_error *err)
{
    if (need_flown(c, "exceedance", err)) return FA_EINVAL;
    size_t nst = c->n_st < MAXSER ? c->n_st : MAXSER, tot = 0;
    for (size_t s = 0; s < nst; s++) tot += c->st[s].n;
    double *lp = malloc((tot + 4 * nst) * sizeof *lp);
    if (!lp) { fa_error_set(err, FA_ENOMEM, "render", "out of memory"); return FA_ENOMEM; }
    pdef pd;
    memset(&pd, 0, sizeof pd);
    char mu[48], lab[64];
    c_moment_unit(c, mu, sizeof mu);
    snprintf(pd.yname, sizeof pd.yname, "log\xe2\x82\x81\xe2\x82\x80 P(peak > M)");
    double *y = lp;
    for (size_t s = 0; s < nst; s++) {
        const render_campaign_station *q = &c->st[s];
        for (size_t i = 0; i < q->n; i++) y[i] = log10(q->exc_p[i]);
        snprintf(lab, sizeof lab, "x = %.4g %s", q->station, len_unit_of(c->units));
        add_ser(&pd, q->exc_value, y, q->n, lab, (int)s, 0);
        y += q->n;
    }
    /* from the most severe member to the design value at the design level: the tail beyond
     * the sample, where the fitted distribution speaks */
    double l3 = log10(1 - c->p_design);
    for (size_t s = 0; s < nst && MAXSER - pd.ns > 0; s++) {
        const render_campaign_station *q = &c->st[s];
        if (q->n == 0 || !isfinite(q->design)) continue;
        double *xy = lp + tot + 4 * s;
        xy[0] = q->exc_value[0]; xy[1] = q->design;
        xy[2] = log10(q->exc_p[0]); xy[3] = l3;
        add_ser(&pd, xy, xy + 2, 2, "", (int)s, 1);
    }
    pd.legend = 1;
    char sub[192], mu2[48];
    rnd_unit_pretty(mu2, sizeof mu2, mu);
    const render_campaign_station *w = &c->st[0];
    for (size_t s = 1; s < c->n_st; s++)
        if (c->st[s].design > w->design) w = &c->st[s];
    snprintf(sub, sizeof sub, "%zu members flown; dashed: to the design value at the %.3f %% "
             "level; largest (%s) %.4g %s at x = %.4g", c->flown, 100 * c->p_design,
             w->design_empirical ? "empirical" : "Gumbel", w->design, mu2, w->station);
    rnd_panel ps[1];
    draw_stack_p(f, "Exceedance of the peak bending moment per station", sub, &pd, 1,
                 "Peak resultant bending moment", mu, NAN, NAN, 1, top_of(f, 1), ps);
    rnd_plot_hline(f, &ps[0], l3, rnd_series_rgba(7), 1);
    for (size_t s = 0; s < nst; s++)
        rnd_plot_annotate(f, &ps[0], c->st[s].design, l3, "", (int)s);
    free(lp);
    return FA_OK;
}

/* A bar of pixels from y0 to y1 (data) over [x0, x1] (data) in panel p. */
static void panel_bar(rnd_fig *f, const rnd_panel *p, double x0, double x1, double y0, double y1,
                      rnd_rgba col)
{
    rnd_cv_rect(&f->ctx->cv, rnd_panel_px(p, x0), rnd_panel_py(p, y1), rnd_panel_px(p, x1),
                rnd_panel_py(p, y0), col);
}

/* Bars in one panel: heights h[0..n-1] over [i + 0.15, i + 0.85] with error bars [lo, hi]
 * (NULL: none) and a label under each; the y axis from 0. */
static void draw_bars(rnd_fig *f, const char *title, const char *sub, const char *yname,
                      const char *yunit, const double *xs, double width, const double *h,
                      const double *lo, const double *hi, const int *colors, size_t n,
                      const char *xname, const char *xunit, int category_labels,
                      const char *const *labels, rnd_panel *out)
{
    rnd_panel ps[1];
    memset(ps, 0, sizeof ps);
    double ymax = 0, xlo = INFINITY, xhi = -INFINITY;
    for (size_t i = 0; i < n; i++) {
        if (h[i] > ymax) ymax = h[i];
        if (hi && hi[i] > ymax) ymax = hi[i];
        if (xs[i] - width / 2 < xlo) xlo = xs[i] - width / 2;
        if (xs[i] + width / 2 > xhi) xhi = xs[i] + width / 2;
    }
    if (!(ymax > 0)) ymax = 1;
    if (!(xhi > xlo)) { xlo = 0; xhi = 1; }
    if (category_labels) { xlo -= width / 2; xhi += width / 2; } /* room beside the bars */
    float top = top_of(f, sub != NULL);
    rnd_axis_nice(&ps[0].ya, 0, ymax * 1.08, targets((float)f->H * 0.6f, f->fs * 2.6f), 0);
    rnd_axis_nice(&ps[0].xa, xlo, xhi, targets((float)f->W * 0.8f, f->fs * 6.5f),
                  category_labels);
    rnd_axis_title(ps[0].ytitle, sizeof ps[0].ytitle, yname, yunit, ps[0].ya.exp10);
    rnd_axis_title(ps[0].xtitle, sizeof ps[0].xtitle, xname, xunit, ps[0].xa.exp10);
    rnd_fig_title(f, title, sub);
    rnd_fig_stack(f, ps, 1, top, (float)f->H - f->fs * 0.4f, f->fs * 1.5f);
    if (category_labels) ps[0].xlabels = 0;
    rnd_panel_grid(f, &ps[0]);
    for (size_t i = 0; i < n; i++) {
        panel_bar(f, &ps[0], xs[i] - width / 2, xs[i] + width / 2, 0, h[i],
                  rnd_rgba_mix(rnd_series_rgba(colors[i]), (rnd_rgba){255, 255, 255, 255}, 0.3f));
        if (lo && hi && isfinite(lo[i]) && isfinite(hi[i])) {
            float x = rnd_panel_px(&ps[0], xs[i]), a = rnd_panel_py(&ps[0], lo[i]),
                  b = rnd_panel_py(&ps[0], hi[i]), e = f->fs * 0.6f;
            rnd_cv_seg(&f->ctx->cv, x, a, x, b, f->lw * 1.5f, RND_C_BLACK);
            rnd_cv_seg(&f->ctx->cv, x - e, a, x + e, a, f->lw * 1.5f, RND_C_BLACK);
            rnd_cv_seg(&f->ctx->cv, x - e, b, x + e, b, f->lw * 1.5f, RND_C_BLACK);
        }
        if (labels && labels[i])
            rnd_fig_text(f, rnd_panel_px(&ps[0], xs[i]), ps[0].y1 + f->fs * 0.5f, labels[i], 1.0f,
                         FONT_BOLD, RND_C_TEXT, 0.5f, 0.0f);
    }
    rnd_panel_frame(f, &ps[0]);
    if (out) *out = ps[0];
}

/* Launch availability: the GO and NO-GO fractions with their 95 % Wilson intervals. */
static int cfig_availability(rnd_fig *f, const render_campaign *c, fa_error *err)
{
    if (c->members == 0) {
        fa_error_set(err, FA_EINVAL, "figure", "figure 'availability': the campaign has no member");
        return FA_EINVAL;
    }
    double n = (double)c->members, p = (double)c->go / n;
    double xs[2] = {0, 1}, h[2] = {p, 1 - p}, lo[2] = {c->wilson_lo, 1 - c->wilson_hi},
           hi[2] = {c->wilson_hi, 1 - c->wilson_lo};
    int colors[2] = {2, 3};
    static const char *const labels[2] = {"GO", "NO-GO"};
    char sub[192];
    snprintf(sub, sizeof sub, "%zu GO of %zu members: p = %.3f, 95 %% Wilson interval [%.3f, %.3f]%s",
             c->go, c->members, p, c->wilson_lo, c->wilson_hi,
             c->has_verdict ? "" : " (no allowables: GO = the flight succeeded)");
    draw_bars(f, "Launch availability", sub, "Fraction of members", "", xs, 0.6, h, lo, hi,
              colors, 2, "", "", 1, labels, NULL);
    return FA_OK;
}

/* The design envelope of envelopes along the body: the largest resultant moment over the
 * members at every beam node, and at the output stations the quantiles of the peak moment,
 * the design value and the allowable. */
static int cfig_design_envelope(rnd_fig *f, const render_campaign *c, fa_error *err)
{
    if (need_flown(c, "design-envelope", err)) return FA_EINVAL;
    size_t n = c->n_st;
    double *buf = malloc(8 * n * sizeof *buf);
    if (!buf) { fa_error_set(err, FA_ENOMEM, "render", "out of memory"); return FA_ENOMEM; }
    double *x = buf, *q50 = x + n, *q95 = q50 + n, *q99 = q95 + n, *qd = q99 + n, *mx = qd + n,
           *des = mx + n, *al = des + n;
    int any_allow = 0;
    for (size_t s = 0; s < n; s++) {
        const render_campaign_station *q = &c->st[s];
        x[s] = q->station; q50[s] = q->q50; q95[s] = q->q95; q99[s] = q->q99; qd[s] = q->q99865;
        mx[s] = q->max; des[s] = q->design; al[s] = q->allowable;
        any_allow |= isfinite(q->allowable);
    }
    pdef pd;
    memset(&pd, 0, sizeof pd);
    char mu[48];
    c_moment_unit(c, mu, sizeof mu);
    snprintf(pd.yname, sizeof pd.yname, "Resultant bending moment");
    snprintf(pd.yunit, sizeof pd.yunit, "%s", mu);
    if (c->n_env > 1 && c->env_station && c->env_res)
        add_ser(&pd, c->env_station, c->env_res, c->n_env, "envelope of envelopes (max over members)",
                0, 0);
    add_ser(&pd, x, mx, n, "max at the stations", 0, 1);
    char ld[48], le[48];
    snprintf(ld, sizeof ld, "design value (%.3f %%)", 100 * c->p_design);
    snprintf(le, sizeof le, "empirical %.3f %%", 100 * c->p_design);
    add_ser(&pd, x, des, n, ld, 3, 0);
    add_ser(&pd, x, qd, n, le, 4, 2);
    add_ser(&pd, x, q99, n, "99 %", 1, 2);
    add_ser(&pd, x, q95, n, "95 %", 2, 2);
    add_ser(&pd, x, q50, n, "50 %", 5, 3);
    if (any_allow) add_ser(&pd, x, al, n, "allowable / FS", 7, 1);
    pd.legend = 1;
    char sub[192];
    snprintf(sub, sizeof sub, "%zu members flown; quantiles of the peak moment at the %zu output "
             "stations%s", c->flown, n, any_allow ? ", allowable divided by the factor of safety" : "");
    rnd_panel ps[1];
    draw_stack_p(f, "Design envelope along the body", sub, &pd, 1, "Station from the aft end",
                 len_unit_of(c->units), NAN, NAN, 0, top_of(f, 1), ps);
    for (size_t s = 0; s < n; s++) rnd_plot_annotate(f, &ps[0], x[s], des[s], "", 3);
    free(buf);
    return FA_OK;
}

/* The distribution of the flights' least margin of safety, MS = 0 marked. */
static int cfig_margin_histogram(rnd_fig *f, const render_campaign *c, fa_error *err)
{
    if (c->n_margin == 0 || !c->margin) {
        fa_error_set(err, FA_EINVAL, "figure", "figure 'margin-histogram': no member has a "
                     "structural margin (the base spec has no allowables, or no member flew)");
        return FA_EINVAL;
    }
    double lo = INFINITY, hi = -INFINITY;
    size_t neg = 0;
    for (size_t i = 0; i < c->n_margin; i++) {
        if (c->margin[i] < lo) lo = c->margin[i];
        if (c->margin[i] > hi) hi = c->margin[i];
        neg += c->margin[i] < 0;
    }
    /* Sturges' rule for the bin count, at least 5 and at most 40 */
    size_t nb = (size_t)ceil(log2((double)c->n_margin) + 1);
    nb = nb < 5 ? 5 : nb > 40 ? 40 : nb;
    double w = hi > lo ? (hi - lo) / (double)nb : 0.1;
    if (!(hi > lo)) lo -= w * (double)nb / 2;
    double xs[40], h[40];
    int colors[40];
    for (size_t b = 0; b < nb; b++) {
        xs[b] = lo + w * ((double)b + 0.5);
        h[b] = 0;
        colors[b] = xs[b] < 0 ? 3 : 0;
    }
    for (size_t i = 0; i < c->n_margin; i++) {
        size_t b = (size_t)((c->margin[i] - lo) / w);
        if (b >= nb) b = nb - 1;
        h[b] += 1;
    }
    char sub[192];
    snprintf(sub, sizeof sub, "%zu flown members; %zu with a negative margin; least %.3f",
             c->n_margin, neg, lo + (hi > lo ? 0 : w * (double)nb / 2));
    rnd_panel p;
    draw_bars(f, "Least margin of safety of each flight", sub, "Members", "", xs, w * 0.92, h,
              NULL, NULL, colors, nb, "Least margin of safety (MS)", "", 0, NULL, &p);
    if (0 >= p.xa.lo && 0 <= p.xa.hi) panel_vline(f, &p, 0, C_CONTROL);
    return FA_OK;
}

#define CAMPAIGN_FIGURES(X)                                                                   \
    X("exceedance", cfig_exceedance)                                                          \
    X("availability", cfig_availability)                                                      \
    X("design-envelope", cfig_design_envelope)                                                \
    X("margin-histogram", cfig_margin_histogram)

const char *const render_campaign_figure_names[] = {
#define CFIG_NAME(name, build) name,
    CAMPAIGN_FIGURES(CFIG_NAME)
#undef CFIG_NAME
    NULL};

static const struct {
    const char *name;
    int (*build)(rnd_fig *f, const render_campaign *c, fa_error *err);
} campaign_figures[] = {
#define CFIG_ENTRY(name, build) {name, build},
    CAMPAIGN_FIGURES(CFIG_ENTRY)
#undef CFIG_ENTRY
};

int rnd_campaign_fig_index(const char *name, fa_error *err)
{
    size_t n = sizeof campaign_figures / sizeof campaign_figures[0];
    for (size_t i = 0; name && i < n; i++)
        if (!strcmp(campaign_figures[i].name, name)) return (int)i;
    char known[256] = "";
    size_t o = 0;
    for (size_t i = 0; i < n && o < sizeof known; i++)
        o += (size_t)snprintf(known + o, sizeof known - o, "%s%s", i ? ", " : "",
                              campaign_figures[i].name);
    fa_error_set(err, FA_EINVAL, "figure", "unknown campaign figure '%s' (known: %s)",
                 name ? name : "(null)", known);
    return -1;
}

int rnd_campaign_fig_build(render_ctx *ctx, const render_campaign *c, const char *figure,
                           const render_params *p, fa_error *err)
{
    int i = rnd_campaign_fig_index(figure, err);
    if (i < 0) return FA_EINVAL;
    rnd_fig f;
    rnd_fig_begin(&f, ctx, p->width, p->height);
    int rc = campaign_figures[i].build(&f, c, err);
    if (rc == FA_OK && ctx->cv.oom) {
        fa_error_set(err, FA_ENOMEM, "render", "out of memory building the figure");
        rc = FA_ENOMEM;
    }
    return rc;
}
