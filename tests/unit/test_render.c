/* render: every figure of a synthetic result (a known step wind, a known sine q), PNG decode,
 * size, not blank, pixel checks on the data, text areas, threads, bad requests, goldens.
 * `test_render --regen-golden DIR` writes the golden images instead of testing. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <png.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "render/render.h"

/* Mesa keeps a few hundred bytes of per-process state (OSMesaMakeCurrent, the llvmpipe screen)
 * until exit; LeakSanitizer reads this hook in SANITIZER=address builds.  Our own allocations
 * are still checked. */
const char *__lsan_default_suppressions(void);
const char *__lsan_default_suppressions(void)
{
    return "leak:libOSMesa.so\nleak:libgallium\nleak:libLLVM\n";
}

#define NS 1001 /* samples: t = 0..100 s every 0.1 s */
#define NENV 21
#define NSHAPE 11
#define NMT 3
#define GOLDEN_W 600
#define GOLDEN_H 400

static double step_wind(double h) { return h < 20000.0 ? 0.0 : 100.0; }
static double sine_q(double t) { return 500.0 + 400.0 * sin(2.0 * FA_PI * t / 40.0); }

static double *arr(fa_result *r, size_t n) { return fa_calloc(r->alloc, n, sizeof(double)); }

static void assessed(fa_result *r);

/* A result document made for the test: known step wind vs altitude, known sine q vs time,
 * two bending modes, two slosh masses, three load stations, an envelope. */
static fa_result *synth(int with_modes)
{
    fa_result *r = fa_calloc(fa_alloc_default(), 1, sizeof *r);
    r->alloc = fa_alloc_default();
    r->units = FA_UNITS_US;
    r->status = FA_REACHED_END;
    r->n_out = r->cap_out = NS;
    for (int h = 0; h < FA_H_COUNT; h++) r->hist[h] = arr(r, NS);
    for (size_t k = 0; k < NS; k++) {
        double t = 0.1 * (double)k;
        double *const *H = r->hist;
        H[FA_H_T][k] = t;
        H[FA_H_ALTITUDE][k] = 400.0 * t;
        H[FA_H_RANGE][k] = 5.0 * t * t;
        H[FA_H_VELOCITY][k] = 100.0 + 15.0 * t;
        H[FA_H_AIRSPEED][k] = H[FA_H_VELOCITY][k];
        H[FA_H_MACH][k] = H[FA_H_VELOCITY][k] / 1000.0;
        H[FA_H_Q][k] = sine_q(t);
        H[FA_H_THETA][k] = 90.0 - 0.4 * t;
        H[FA_H_THETA_CMD][k] = 90.0 - 0.4 * t;
        H[FA_H_ALPHA][k] = 2.0 * sin(2.0 * FA_PI * t / 25.0);
        H[FA_H_ALPHA_RIGID][k] = H[FA_H_ALPHA][k] + 1.0;
        H[FA_H_GAMMA][k] = H[FA_H_THETA][k] - H[FA_H_ALPHA][k];
        H[FA_H_DELTA][k] = -0.5 * H[FA_H_ALPHA][k];
        H[FA_H_DELTA_CMD][k] = -0.5 * H[FA_H_ALPHA][k];
        H[FA_H_WIND][k] = step_wind(H[FA_H_ALTITUDE][k]);
        H[FA_H_XCG][k] = 45.0;
        H[FA_H_MASS][k] = 5000.0 - 20.0 * t;
    }
    r->max_q = (fa_peak){900.0, 10.0, 0.25, 4000.0};
    r->max_alpha = (fa_peak){2.0, 6.25, 0.19, 2500.0};
    r->max_gimbal = (fa_peak){1.0, 6.25, 0.19, 2500.0};
    r->length = 100.0;
    r->diameter = 10.0;
    r->nose_length = 15.0;
    r->gimbal_station = 4.0;
    r->method = "rk4-richardson";

    r->n_slosh = 2;
    r->slosh = arr(r, 2 * NS);
    r->slosh_station = arr(r, 2 * NS);
    r->slosh_names = fa_calloc(r->alloc, 2, 32);
    snprintf(r->slosh_names[0], 32, "fuel");
    snprintf(r->slosh_names[1], 32, "LOX");
    r->n_stations = 3;
    r->stations = arr(r, 3);
    r->bending = arr(r, 3 * NS);
    r->shear = arr(r, 3 * NS);
    r->n_env = NENV;
    r->env_station = arr(r, NENV);
    r->env_max = arr(r, NENV);
    r->env_min = arr(r, NENV);
    r->env_at_maxq = arr(r, NENV);
    r->bend_dist = arr(r, (size_t)NS * NENV);
    for (int s = 0; s < 3; s++) r->stations[s] = 25.0 * (s + 1);
    for (size_t k = 0; k < NS; k++) {
        double t = 0.1 * (double)k;
        r->slosh[k] = 0.2 * sin(t);
        r->slosh[NS + k] = 0.1 * cos(0.7 * t);
        r->slosh_station[k] = 60.0;
        r->slosh_station[NS + k] = 30.0;
        for (int s = 0; s < 3; s++)
            r->bending[s * NS + k] = (1.0 + s) * 1e5 * sin(2.0 * FA_PI * t / 40.0);
        for (int s = 0; s < NENV; s++) {
            double x = 100.0 * s / (NENV - 1);
            r->bend_dist[k * NENV + s] = 3e5 * sin(FA_PI * x / 100.0) * sin(2.0 * FA_PI * t / 40.0);
        }
    }
    for (int s = 0; s < NENV; s++) {
        double x = 100.0 * s / (NENV - 1), m = 3e5 * sin(FA_PI * x / 100.0);
        r->env_station[s] = x;
        r->env_max[s] = m;
        r->env_min[s] = -0.6 * m;
        r->env_at_maxq[s] = m * sin(2.0 * FA_PI * 10.0 / 40.0);
    }
    if (with_modes) {
        r->n_modes = 2;
        r->mode_q = arr(r, 2 * NS);
        r->mode_qdot = arr(r, 2 * NS);
        for (size_t k = 0; k < NS; k++) {
            double t = 0.1 * (double)k;
            r->mode_q[k] = 0.02 * sin(2.0 * FA_PI * 0.5 * t);
            r->mode_q[NS + k] = 0.01 * sin(2.0 * FA_PI * 1.3 * t);
        }
        r->n_mode_times = NMT;
        r->modes = fa_calloc(r->alloc, NMT * 2, sizeof *r->modes);
        r->n_shape_stations = NSHAPE;
        r->shape_stations = arr(r, NSHAPE);
        r->shapes = arr(r, NMT * 2 * NSHAPE);
        for (int j = 0; j < NMT; j++)
            for (int i = 0; i < 2; i++) {
                r->modes[j * 2 + i] = (fa_mode_point){50.0 * j, 2.0 + 2.0 * i, 0.01, 100.0};
                for (int s = 0; s < NSHAPE; s++) {
                    double x = 100.0 * s / (NSHAPE - 1);
                    r->shape_stations[s] = x;
                    r->shapes[(j * 2 + i) * NSHAPE + s] = cos((i + 1.5) * FA_PI * x / 100.0);
                }
            }
    }
    assessed(r);
    return r;
}

/* The margin pattern of the synthetic result: least margin 0.2 at x = 40, rising as a
 * parabola to 0.8 at x = 100. */
static double margin_at(double x) { return 0.2 + 0.6 * ((x - 40.0) / 60.0) * ((x - 40.0) / 60.0); }
static double qalpha_at(double t) { return sine_q(t) * fabs(2.0 * sin(2.0 * FA_PI * t / 25.0)); }

/* An assessed flight: line loads and allowables along the body, each node's least margin
 * (margin_at), the verdict with its controlling station at x = 40; q alpha_t (qalpha_at) and
 * its limit. */
static void assessed(fa_result *r)
{
    /* the histories exist (synth allocates every one) */
    for (size_t k = 0; k < NS; k++) {
        double t = 0.1 * (double)k;
        r->hist[FA_H_ALPHA_TOTAL][k] = fabs(r->hist[FA_H_ALPHA][k]);
        r->hist[FA_H_Q_ALPHA][k] = qalpha_at(t);
    }
    double **env[] = {&r->env_line_comp, &r->env_line_tens, &r->allow_line_comp,
                      &r->allow_line_tens, &r->allow_moment};
    for (size_t i = 0; i < sizeof env / sizeof env[0]; i++) *env[i] = arr(r, NENV);
    r->env_margins = fa_calloc(r->alloc, NENV, sizeof *r->env_margins);
    for (int s = 0; s < NENV; s++) {
        double x = 100.0 * s / (NENV - 1);
        r->env_line_comp[s] = 1e4 * sin(FA_PI * x / 100.0);
        r->env_line_tens[s] = 0.5e4 * sin(FA_PI * x / 100.0);
        r->allow_line_comp[s] = 2e4;
        r->allow_line_tens[s] = 1.5e4;
        r->allow_moment[s] = NAN;
        r->env_margins[s] = (fa_margin){x, margin_at(x), 10.0, FA_PLANE_PITCH,
                                        FA_CRIT_LINE_COMPRESSION, 1e4, 2e4};
    }
    fa_verdict *v = &r->verdict;
    v->assessed = 1;
    v->go = 1;
    v->factor_of_safety = 1.25;
    v->controlling = r->env_margins[8]; /* x = 40 */
    v->q_alpha_allowable = 1500;
    v->saturation_time = NAN;
    r->max_q_alpha = (fa_peak){1800, 10.0, 0.25, 4000};
}

/* The same flight in both planes: the yaw plane's moments 0.5e5 (1 + s) cos(2 pi t / 40) at
 * station s, its modes and slosh, the resultant. */
static void two_planes(fa_result *r)
{
    r->n_planes = 2;
    double *const *H = r->hist;
    for (size_t k = 0; k < NS; k++) {
        double t = 0.1 * (double)k;
        H[FA_H_BETA][k] = 1.5 * cos(2.0 * FA_PI * t / 25.0);
        H[FA_H_DELTA_YAW][k] = -0.5 * H[FA_H_BETA][k];
        H[FA_H_VX][k] = H[FA_H_VELOCITY][k];
        H[FA_H_VZ][k] = -0.02 * H[FA_H_VELOCITY][k];
        H[FA_H_CROSSWIND][k] = 40.0;
    }
    size_t nst = r->n_stations;
    r->bending_yaw = arr(r, nst * NS);
    r->bending_res = arr(r, nst * NS);
    r->bend_dist_yaw = arr(r, (size_t)NS * NENV);
    r->slosh_yaw = arr(r, r->n_slosh * NS);
    r->mode_q_yaw = arr(r, (r->n_modes ? r->n_modes : 1) * NS);
    for (size_t k = 0; k < NS; k++) {
        double t = 0.1 * (double)k;
        for (size_t s = 0; s < nst; s++) {
            double my = 0.5e5 * (1.0 + (double)s) * cos(2.0 * FA_PI * t / 40.0);
            r->bending_yaw[s * NS + k] = my;
            r->bending_res[s * NS + k] = hypot(r->bending[s * NS + k], my);
        }
        for (int s = 0; s < NENV; s++) {
            double x = 100.0 * s / (NENV - 1);
            r->bend_dist_yaw[k * NENV + s] =
                1.5e5 * sin(FA_PI * x / 100.0) * cos(2.0 * FA_PI * t / 40.0);
        }
        for (size_t i = 0; i < r->n_slosh; i++) r->slosh_yaw[i * NS + k] = 0.1 * cos(t);
        for (size_t i = 0; i < r->n_modes; i++)
            r->mode_q_yaw[i * NS + k] = 0.01 * cos(2.0 * FA_PI * (0.5 + 0.8 * (double)i) * t);
    }
    r->env_yaw_max = arr(r, NENV);
    r->env_yaw_min = arr(r, NENV);
    r->env_res_max = arr(r, NENV);
    for (int s = 0; s < NENV; s++) {
        double x = 100.0 * s / (NENV - 1), m = 1.5e5 * sin(FA_PI * x / 100.0);
        r->env_yaw_max[s] = m;
        r->env_yaw_min[s] = -m;
        r->env_res_max[s] = hypot(r->env_max[s], m);
    }
}

/* ---------------------------------------------------------------------------------------- */

typedef struct { int w, h; unsigned char *px; } image;

static int decode(const unsigned char *png, size_t len, image *im)
{
    png_image pi;
    memset(&pi, 0, sizeof pi);
    pi.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_memory(&pi, png, len)) return 0;
    pi.format = PNG_FORMAT_RGB;
    im->w = (int)pi.width;
    im->h = (int)pi.height;
    im->px = malloc(PNG_IMAGE_SIZE(pi));
    if (!im->px || !png_image_finish_read(&pi, NULL, im->px, 0, NULL)) {
        free(im->px);
        png_image_free(&pi);
        return 0;
    }
    return 1;
}

static int load_file(const char *path, unsigned char **buf, size_t *len)
{
    FILE *fp = fopen(path, "rb");
    if (!fp) return 0;
    fseek(fp, 0, SEEK_END);
    long n = ftell(fp);
    fseek(fp, 0, SEEK_SET);
    *buf = malloc((size_t)n);
    *len = fread(*buf, 1, (size_t)n, fp);
    fclose(fp);
    return *len == (size_t)n;
}

static const unsigned char *pix(const image *im, int x, int y)
{
    return im->px + ((size_t)y * im->w + x) * 3;
}
static int is_bg(const unsigned char *p) { return p[0] > 245 && p[1] > 245 && p[2] > 245; }
static int near_col(const unsigned char *p, const unsigned char c[3], int tol)
{
    return abs(p[0] - c[0]) <= tol && abs(p[1] - c[1]) <= tol && abs(p[2] - c[2]) <= tol;
}
static int count_ink(const image *im, int x0, int y0, int x1, int y1)
{
    int n = 0;
    if (x0 < 0) x0 = 0;
    if (y0 < 0) y0 = 0;
    if (x1 > im->w) x1 = im->w;
    if (y1 > im->h) y1 = im->h;
    for (int y = y0; y < y1; y++)
        for (int x = x0; x < x1; x++) n += !is_bg(pix(im, x, y));
    return n;
}

static render_ctx *g_ctx;
static fa_result *g_res, *g_rigid, *g_two;

static int setup(void **state)
{
    (void)state;
    fa_error e = {0};
    if (render_ctx_create(&g_ctx, &e) != FA_OK) {
        fprintf(stderr, "render_ctx_create: %s: %s\n", e.path, e.message);
        return -1;
    }
    g_res = synth(1);
    g_rigid = synth(0);
    g_two = synth(1);
    two_planes(g_two);
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    render_ctx_free(&g_ctx);
    fa_result_free(&g_res);
    fa_result_free(&g_rigid);
    fa_result_free(&g_two);
    return 0;
}

static void render_ok(render_ctx *ctx, const fa_result *r, const char *fig, const render_params *p,
                      image *im)
{
    unsigned char *png = NULL;
    size_t len = 0;
    fa_error e = {0};
    int rc = render_figure_png(ctx, r, fig, p, &png, &len, &e);
    if (rc != FA_OK) fail_msg("%s: rc %d %s: %s", fig, rc, e.path, e.message);
    assert_non_null(png);
    assert_true(len > 100);
    assert_memory_equal(png, "\x89PNG\r\n\x1a\n", 8);
    assert_true(decode(png, len, im));
    free(png);
}

static void test_every_figure_sizes(void **state)
{
    (void)state;
    const int sizes[2][2] = {{1200, 800}, {400, 300}};
    for (int s = 0; s < 2; s++)
        for (int i = 0; render_figure_names[i]; i++) {
            render_params p;
            render_params_init(&p);
            p.width = sizes[s][0];
            p.height = sizes[s][1];
            image im;
            render_ok(g_ctx, g_res, render_figure_names[i], &p, &im);
            assert_int_equal(im.w, p.width);
            assert_int_equal(im.h, p.height);
            int ink = count_ink(&im, 0, 0, im.w, im.h);
            /* not blank, not solid */
            if (ink < im.w * im.h / 200 || ink > im.w * im.h * 9 / 10)
                fail_msg("%s %dx%d: %d non-background pixels", render_figure_names[i], im.w, im.h,
                         ink);
            /* text in the title area (above the first panel) and the axis-label areas */
            render_panel_info pi[16];
            int np = render_last_layout(g_ctx, pi, 16);
            assert_true(np >= 1);
            int title = count_ink(&im, im.w / 4, 0, im.w * 3 / 4, pi[0].y0 - 2);
            int left = count_ink(&im, 0, pi[0].y0, pi[0].x0 - 2, pi[np - 1].y1);
            int below = count_ink(&im, pi[np - 1].x0, pi[np - 1].y1 + 3, pi[np - 1].x1, im.h);
            if (title < 30 || left < 30 || below < 30)
                fail_msg("%s %dx%d: text ink title %d left %d below %d", render_figure_names[i],
                         im.w, im.h, title, left, below);
            free(im.px);
        }
}

/* Pixels of the series colour inside a panel must lie near the curve y(x); and the curve must be
 * found at the probed points.  dist(px, py) returns the pixel distance to the expected curve. */
typedef double (*curve_dist)(const render_panel_info *pi, int x, int y);

static double px_of(const render_panel_info *pi, double x)
{
    return pi->x0 + (x - pi->xlo) / (pi->xhi - pi->xlo) * (pi->x1 - pi->x0);
}
static double py_of(const render_panel_info *pi, double y)
{
    return pi->y1 - (y - pi->ylo) / (pi->yhi - pi->ylo) * (pi->y1 - pi->y0);
}

/* wind figure: x = wind, y = altitude; the step: x = 0 below 20000 ft, 100 above, a horizontal
 * jump at 20000 ft */
static double wind_dist(const render_panel_info *pi, int x, int y)
{
    double X0 = px_of(pi, 0.0), X1 = px_of(pi, 100.0), Yj = py_of(pi, 20000.0);
    double ytop = py_of(pi, 40000.0), ybot = py_of(pi, 0.0);
    double d = INFINITY;
    double cx = x + 0.5, cy = y + 0.5;
    /* lower vertical: x = X0, y in [Yj, ybot] */
    double ey = cy < Yj ? Yj - cy : cy > ybot ? cy - ybot : 0;
    d = fmin(d, hypot(cx - X0, ey));
    ey = cy < ytop ? ytop - cy : cy > Yj ? cy - Yj : 0;
    d = fmin(d, hypot(cx - X1, ey));
    double ex = cx < X0 ? X0 - cx : cx > X1 ? cx - X1 : 0;
    d = fmin(d, hypot(ex, cy - Yj));
    return d;
}

/* legend: the panel has a legend whose line sample (a short horizontal stroke of the series
 * colour, at most 4 px high and 80 px wide) is the only ink allowed away from the curve */
static void check_curve_in(const image *im, const render_panel_info *pi, int color,
                           curve_dist dist, double tol, const double (*probe)[2], int nprobe,
                           int legend)
{
    unsigned char c[3];
    render_series_color(color, c);
    int found = 0, far = 0, fx0 = INT32_MAX, fx1 = -1, fy0 = INT32_MAX, fy1 = -1;
    double worst = 0;
    for (int y = pi->y0 + 2; y < pi->y1 - 1; y++)
        for (int x = pi->x0 + 2; x < pi->x1 - 1; x++) {
            if (!near_col(pix(im, x, y), c, 24)) continue;
            found++;
            double d = dist(pi, x, y);
            if (d > tol) {
                far++;
                if (d > worst) worst = d;
                if (x < fx0) fx0 = x;
                if (x > fx1) fx1 = x;
                if (y < fy0) fy0 = y;
                if (y > fy1) fy1 = y;
            }
        }
    int swatch = legend && far > 0 && fy1 - fy0 <= 4 && fx1 - fx0 <= 80;
    if (found < 20 || (far > 0 && !swatch))
        fail_msg(
            "series colour: %d pixels, %d far from the data (worst %.1f px, in x %d..%d, y %d..%d)",
            found, far, worst, fx0, fx1, fy0, fy1);
    for (int i = 0; i < nprobe; i++) {
        int X = (int)lround(px_of(pi, probe[i][0])), Y = (int)lround(py_of(pi, probe[i][1]));
        int hit = 0;
        for (int dy = -2; dy <= 2 && !hit; dy++)
            for (int dx = -2; dx <= 2 && !hit; dx++)
                if (X + dx >= 0 && X + dx < im->w && Y + dy >= 0 && Y + dy < im->h)
                    hit = near_col(pix(im, X + dx, Y + dy), c, 24);
        if (!hit)
            fail_msg("no series colour near data point (%g, %g) = pixel (%d, %d)", probe[i][0],
                     probe[i][1], X, Y);
    }
}

static void check_curve(const image *im, const render_panel_info *pi, int color, curve_dist dist,
                        double tol, const double (*probe)[2], int nprobe)
{
    check_curve_in(im, pi, color, dist, tol, probe, nprobe, 0);
}

static void test_pixels_step_wind(void **state)
{
    (void)state;
    const int sizes[2][2] = {{1200, 800}, {400, 300}};
    for (int s = 0; s < 2; s++) {
        render_params p;
        render_params_init(&p);
        p.width = sizes[s][0];
        p.height = sizes[s][1];
        image im;
        render_ok(g_ctx, g_res, "wind", &p, &im);
        render_panel_info pi[4];
        assert_int_equal(render_last_layout(g_ctx, pi, 4), 1);
        const double probe[4][2] = {{0, 5000}, {0, 15000}, {100, 25000}, {100, 35000}};
        check_curve_in(&im, &pi[0], 0, wind_dist, 3.0, probe, 4, 1); /* the legend names it */
        free(im.px);
    }
}

/* Rows of [alt0, alt1] (ft) with the series colour within 1 px of headwind w: the fraction. */
static double coloured_rows(const image *im, const render_panel_info *pi, double w, double alt0,
                            double alt1)
{
    unsigned char c[3];
    render_series_color(0, c);
    int X = (int)lround(px_of(pi, w)), ya = (int)lround(py_of(pi, alt1)),
        yb = (int)lround(py_of(pi, alt0)), rows = 0, hit = 0;
    for (int y = ya; y <= yb; y++, rows++)
        for (int dx = -1; dx <= 1; dx++)
            if (near_col(pix(im, X + dx, y), c, 24)) {
                hit++;
                break;
            }
    return rows ? (double)hit / rows : 0;
}

/* A wind table ending at 30 kft under a flight to 40 kft: the held stretch is dashed (gaps
 * in the line), the measured one solid, and the curve still on the data. */
static void test_pixels_wind_held(void **state)
{
    (void)state;
    double b = g_res->wind_bottom, t = g_res->wind_top;
    g_res->wind_bottom = 0;
    g_res->wind_top = 30000;
    render_params p;
    render_params_init(&p);
    image im;
    render_ok(g_ctx, g_res, "wind", &p, &im);
    g_res->wind_bottom = b;
    g_res->wind_top = t;
    render_panel_info pi[4];
    assert_int_equal(render_last_layout(g_ctx, pi, 4), 1);
    /* (the legend has two swatches now: the curve is checked along its two vertical runs) */
    double low = coloured_rows(&im, &pi[0], 0, 1000, 19000);
    double solid = coloured_rows(&im, &pi[0], 100, 21000, 29000);
    double dashed = coloured_rows(&im, &pi[0], 100, 31000, 39000);
    /* solid: every row; dashed: the renderer's dash pattern leaves gaps (a third or more of
       the rows at any dash length it uses; 0.85 leaves room for antialiasing at dash ends) */
    if (!(low > 0.97 && solid > 0.97 && dashed < 0.85 && dashed > 0.2))
        fail_msg("solid %.2f and %.2f of rows coloured (want > 0.97), held %.2f (want 0.2 .. "
                 "0.85)", low, solid, dashed);
    free(im.px);
}

/* Interpolated gaps (fa_result.wind_gaps): each shaded across the panel in the band colour
 * (RENDER_WIND_GAP_COLOR mixed 65 % toward white, render.h), nothing of it between them but
 * the legend's swatch (which names it), and the curve still drawn over the band. */
static void test_pixels_wind_gaps(void **state)
{
    (void)state;
    g_res->n_wind_gaps = 2;
    g_res->wind_gaps[0][0] = 5000;
    g_res->wind_gaps[0][1] = 9000;
    g_res->wind_gaps[1][0] = 25000;
    g_res->wind_gaps[1][1] = 28000;
    render_params p;
    render_params_init(&p);
    image im;
    render_ok(g_ctx, g_res, "wind", &p, &im);
    g_res->n_wind_gaps = 0;
    render_panel_info pi[4];
    assert_int_equal(render_last_layout(g_ctx, pi, 4), 1);
    unsigned char s[3], band[3];
    render_series_color(RENDER_WIND_GAP_COLOR, s);
    for (int k = 0; k < 3; k++) band[k] = (unsigned char)lround(s[k] + (255 - s[k]) * 0.65);
    /* a column at headwind 50 (the curve is at 0 and 100 there, the jump at 20 kft) */
    int X = (int)lround(px_of(&pi[0], 50.0));
    const double in[2][2] = {{5300, 8700}, {25300, 27700}};
    for (int g = 0; g < 2; g++) {
        int ya = (int)lround(py_of(&pi[0], in[g][1])), yb = (int)lround(py_of(&pi[0], in[g][0])), hit = 0;
        for (int y = ya; y <= yb; y++) hit += near_col(pix(&im, X, y), band, 6);
        if (hit < (yb - ya + 1) * 95 / 100) /* grid lines may cross the band */
            fail_msg("gap %d: %d of %d rows in the band colour at x = %d", g, hit, yb - ya + 1, X);
    }
    int fx0 = INT32_MAX, fx1 = -1, fy0 = INT32_MAX, fy1 = -1, stray = 0;
    int g0a = (int)lround(py_of(&pi[0], 9000)), g0b = (int)lround(py_of(&pi[0], 5000));
    int g1a = (int)lround(py_of(&pi[0], 28000)), g1b = (int)lround(py_of(&pi[0], 25000));
    for (int y = pi[0].y0 + 1; y < pi[0].y1; y++)
        if ((y < g0a - 1 || y > g0b + 1) && (y < g1a - 1 || y > g1b + 1))
            for (int x = pi[0].x0 + 1; x < pi[0].x1; x++)
                if (near_col(pix(&im, x, y), band, 6)) {
                    stray++;
                    if (x < fx0) fx0 = x;
                    if (x > fx1) fx1 = x;
                    if (y < fy0) fy0 = y;
                    if (y > fy1) fy1 = y;
                }
    /* outside the gaps only the legend swatch: a small box (the default 1200x800 figure's font
     * is about 16 px: the swatch is 2.4 fs wide, under one line high) */
    if (stray == 0 || fx1 - fx0 > 60 || fy1 - fy0 > 24)
        fail_msg("band colour outside the gaps: %d pixels in x %d..%d, y %d..%d (want the legend "
                 "swatch only)", stray, fx0, fx1, fy0, fy1);
    /* the curve over the band: the headwind (0) inside the lower gap */
    const double probe[2][2] = {{0, 7000}, {100, 26500}};
    check_curve_in(&im, &pi[0], 0, wind_dist, 3.0, probe, 2, 1);
    free(im.px);
}

/* trajectory bottom panel: q(t) = 500 + 400 sin(2 pi t / 40) */
static double sine_dist(const render_panel_info *pi, int x, int y)
{
    double best = INFINITY;
    for (double t = 0; t <= 100.0; t += 0.02) {
        double d = hypot(x + 0.5 - px_of(pi, t), y + 0.5 - py_of(pi, sine_q(t)));
        if (d < best) best = d;
    }
    return best;
}

static void test_pixels_sine_q(void **state)
{
    (void)state;
    render_params p;
    render_params_init(&p);
    image im;
    render_ok(g_ctx, g_res, "trajectory", &p, &im);
    render_panel_info pi[4];
    assert_int_equal(render_last_layout(g_ctx, pi, 4), 3);
    const double probe[5][2] = {{10, 900}, {30, 100}, {20, 500}, {50, 900}, {70, 100}};
    check_curve(&im, &pi[2], 2, sine_dist, 3.0, probe, 5);
    /* the q colour appears in no other panel */
    unsigned char c[3];
    render_series_color(2, c);
    int stray = 0;
    for (int y = pi[0].y0; y < pi[1].y1; y++)
        for (int x = pi[0].x0; x < pi[0].x1; x++) stray += near_col(pix(&im, x, y), c, 24);
    assert_int_equal(stray, 0);
    free(im.px);
}

/* margins figure, bottom panel: each node's least margin, margin_at(x) */
static double margin_dist(const render_panel_info *pi, int x, int y)
{
    double best = INFINITY;
    for (double s = 0; s <= 100.0; s += 0.05) {
        double d = hypot(x + 0.5 - px_of(pi, s), y + 0.5 - py_of(pi, margin_at(s)));
        if (d < best) best = d;
    }
    return best;
}

/* q-alpha figure, top panel: q alpha_t = qalpha_at(t) */
static double qalpha_dist(const render_panel_info *pi, int x, int y)
{
    double best = INFINITY;
    for (double t = 0; t <= 100.0; t += 0.01) {
        double d = hypot(x + 0.5 - px_of(pi, t), y + 0.5 - py_of(pi, qalpha_at(t)));
        if (d < best) best = d;
    }
    return best;
}

/* bending figure with both planes, station 0: the yaw plane 0.5e5 cos(2 pi t / 40), the
 * resultant hypot(1e5 sin, 0.5e5 cos) */
static double yaw_dist(const render_panel_info *pi, int x, int y)
{
    double best = INFINITY;
    for (double t = 0; t <= 100.0; t += 0.02) {
        double d =
            hypot(x + 0.5 - px_of(pi, t), y + 0.5 - py_of(pi, 0.5e5 * cos(2.0 * FA_PI * t / 40.0)));
        if (d < best) best = d;
    }
    return best;
}

static double res_dist(const render_panel_info *pi, int x, int y)
{
    double best = INFINITY;
    for (double t = 0; t <= 100.0; t += 0.02) {
        double m = hypot(1e5 * sin(2.0 * FA_PI * t / 40.0), 0.5e5 * cos(2.0 * FA_PI * t / 40.0));
        double d = hypot(x + 0.5 - px_of(pi, t), y + 0.5 - py_of(pi, m));
        if (d < best) best = d;
    }
    return best;
}

static void test_pixels_assessment(void **state)
{
    (void)state;
    render_params p;
    render_params_init(&p);
    image im;
    render_panel_info pi[8];
    /* margins: the margin curve where margin_at puts it, least 0.2 at x = 40 */
    render_ok(g_ctx, g_res, "margins", &p, &im);
    assert_int_equal(render_last_layout(g_ctx, pi, 8), 2);
    const double mprobe[3][2] = {{40, 0.2}, {100, 0.8}, {10, 0.35}};
    check_curve_in(&im, &pi[1], 2, margin_dist, 3.0, mprobe, 3, 1);
    /* the controlling station's marker: a red dashed line at x = 40 in both panels */
    int X = (int)lround(px_of(&pi[1], 40.0)), red = 0;
    for (int y = pi[0].y0; y < pi[1].y1; y++)
        for (int dx = -2; dx <= 2; dx++) {
            const unsigned char *q = pix(&im, X + dx, y);
            red += q[0] > 170 && q[1] < 80 && q[2] < 80;
        }
    if (red < (pi[1].y1 - pi[0].y0) / 4)
        fail_msg("controlling-station marker: %d red pixels at x = 40", red);
    free(im.px);
    /* q alpha: the curve and its limit */
    render_ok(g_ctx, g_res, "q-alpha", &p, &im);
    assert_int_equal(render_last_layout(g_ctx, pi, 8), 3);
    const double qprobe[3][2] = {{6.25, qalpha_at(6.25)}, {30, qalpha_at(30)}, {12.5, 0}};
    check_curve_in(&im, &pi[0], 0, qalpha_dist, 3.0, qprobe, 3, 1);
    free(im.px);
    /* the deformed vehicle marks the controlling station too */
    render_ok(g_ctx, g_res, "deformed", &p, &im);
    int np = render_last_layout(g_ctx, pi, 8);
    assert_true(np >= 1);
    X = (int)lround(px_of(&pi[0], 40.0));
    red = 0;
    for (int y = pi[0].y0; y < pi[0].y1; y++)
        for (int dx = -2; dx <= 2; dx++) {
            const unsigned char *q = pix(&im, X + dx, y);
            red += q[0] > 170 && q[1] < 80 && q[2] < 80;
        }
    if (red < (pi[0].y1 - pi[0].y0) / 5)
        fail_msg("deformed: %d red pixels at the controlling station", red);
    free(im.px);
}

static void test_pixels_two_planes(void **state)
{
    (void)state;
    render_params p;
    render_params_init(&p);
    image im;
    render_panel_info pi[8];
    /* bending: pitch, yaw and resultant panels; station 0 (colour 0) in the yaw and
       resultant panels where the synthetic moments put it */
    render_ok(g_ctx, g_two, "bending", &p, &im);
    assert_int_equal(render_last_layout(g_ctx, pi, 8), 3);
    const double yprobe[3][2] = {{40, 0.5e5}, {20, -0.5e5}, {60, -0.5e5}};
    check_curve_in(&im, &pi[1], 0, yaw_dist, 3.0, yprobe, 3, 1);
    const double rprobe[2][2] = {{10, 1e5}, {20, 0.5e5}};
    check_curve_in(&im, &pi[2], 0, res_dist, 3.0, rprobe, 2, 1);
    free(im.px);
    /* the deformed vehicle in both planes: two scenes above the distribution panel */
    render_ok(g_ctx, g_res, "deformed", &p, &im);
    int np1 = render_last_layout(g_ctx, pi, 8);
    free(im.px);
    render_ok(g_ctx, g_two, "deformed", &p, &im);
    assert_int_equal(render_last_layout(g_ctx, pi, 8), np1 + 1);
    assert_true(pi[1].y0 > pi[0].y1);
    free(im.px);
    /* the envelope: pitch, yaw, resultant */
    render_ok(g_ctx, g_two, "bending-envelope", &p, &im);
    assert_int_equal(render_last_layout(g_ctx, pi, 8), 3);
    free(im.px);
    /* without allowables there are no margins to draw: a named error, not a crash */
    unsigned char *png = NULL;
    size_t len = 0;
    fa_error e = {0};
    g_two->verdict.assessed = 0;
    assert_int_equal(render_figure_png(g_ctx, g_two, "margins", &p, &png, &len, &e), FA_EINVAL);
    assert_string_equal(e.path, "figure");
    g_two->verdict.assessed = 1;
    free(png);
}

/* ---------------------------------------------------------------------------------------- */

typedef struct {
    const char *fig;
    image im;
    int rc;
} job;

static void *thread_main(void *arg)
{
    job *j = arg;
    render_ctx *ctx = NULL;
    fa_error e = {0};
    j->rc = render_ctx_create(&ctx, &e);
    if (j->rc != FA_OK) return NULL;
    render_params p;
    render_params_init(&p);
    p.width = 800;
    p.height = 600;
    for (int rep = 0; rep < 2 && j->rc == FA_OK; rep++) {
        unsigned char *png = NULL;
        size_t len = 0;
        j->rc = render_figure_png(ctx, g_res, j->fig, &p, &png, &len, &e);
        if (j->rc == FA_OK) {
            if (rep) free(j->im.px);
            if (!decode(png, len, &j->im)) j->rc = -100;
        }
        free(png);
    }
    render_ctx_free(&ctx);
    return NULL;
}

static void test_threads_match_single(void **state)
{
    (void)state;
    const char *figs[4] = {"deformed", "trajectory", "bending-envelope", "modes"};
    job jobs[4];
    memset(jobs, 0, sizeof jobs);
    pthread_t th[4];
    for (int i = 0; i < 4; i++) {
        jobs[i].fig = figs[i];
        assert_int_equal(pthread_create(&th[i], NULL, thread_main, &jobs[i]), 0);
    }
    for (int i = 0; i < 4; i++) pthread_join(th[i], NULL);
    for (int i = 0; i < 4; i++) {
        assert_int_equal(jobs[i].rc, FA_OK);
        render_params p;
        render_params_init(&p);
        p.width = 800;
        p.height = 600;
        image ref;
        render_ok(g_ctx, g_res, figs[i], &p, &ref);
        assert_int_equal(ref.w, jobs[i].im.w);
        assert_int_equal(ref.h, jobs[i].im.h);
        size_t nb = (size_t)ref.w * ref.h * 3, diff = 0;
        for (size_t b = 0; b < nb; b++) diff += ref.px[b] != jobs[i].im.px[b];
        if (diff)
            fail_msg("%s: %zu bytes differ between the threaded and the single-thread image",
                     figs[i], diff);
        free(ref.px);
        free(jobs[i].im.px);
    }
}

/* ---------------------------------------------------------------------------------------- */

static void expect_einval(const fa_result *r, const char *fig, const render_params *p,
                          const char *param)
{
    unsigned char *png = (unsigned char *)1;
    size_t len = 7;
    fa_error e = {0};
    int rc = render_figure_png(g_ctx, r, fig, p, &png, &len, &e);
    if (rc != FA_EINVAL) fail_msg("%s: rc %d, FA_EINVAL expected", fig ? fig : "(null)", rc);
    assert_null(png);
    assert_int_equal(len, 0);
    if (strcmp(e.path, param) != 0)
        fail_msg("%s: error names '%s' (%s), expected '%s'", fig ? fig : "(null)", e.path,
                 e.message, param);
    assert_true(strlen(e.message) > 5);
}

static void test_bad_requests(void **state)
{
    (void)state;
    render_params p;
    render_params_init(&p);
    expect_einval(g_res, "nonsense", &p, "figure");
    expect_einval(g_res, NULL, &p, "figure");
    p.width = 0;
    expect_einval(g_res, "wind", &p, "width");
    p.width = 100000;
    expect_einval(g_res, "wind", &p, "width");
    p.width = 15;
    expect_einval(g_res, "wind", &p, "width");
    render_params_init(&p);
    p.height = 8193;
    expect_einval(g_res, "trajectory", &p, "height");
    render_params_init(&p);
    p.time = 1e6;
    expect_einval(g_res, "deformed", &p, "time");
    p.time = -1.0;
    expect_einval(g_res, "deformed", &p, "time");
    p.time = INFINITY;
    expect_einval(g_res, "deformed", &p, "time");
    render_params_init(&p);
    expect_einval(g_rigid, "modes", &p, "figure");
    p.t0 = 50; p.t1 = 40;
    expect_einval(g_res, "bending", &p, "t1");
    p.t0 = -5; p.t1 = 40;
    expect_einval(g_res, "bending", &p, "t0");
    p.t0 = 10; p.t1 = 1e4;
    expect_einval(g_res, "bending", &p, "t1");
    render_params_init(&p);
    p.exaggeration = -2;
    expect_einval(g_res, "deformed", &p, "exaggeration");
    render_params_init(&p);
    expect_einval(NULL, "wind", &p, "result");
    fa_result one = *g_res;
    one.n_out = 1;
    expect_einval(&one, "wind", &p, "result");
    fa_result noslosh = *g_res;
    noslosh.n_slosh = 0;
    expect_einval(&noslosh, "slosh", &p, "figure");
    fa_result noenv = *g_res;
    noenv.n_env = 0;
    expect_einval(&noenv, "bending-envelope", &p, "figure");
    fa_result nost = *g_res;
    nost.n_stations = 0;
    expect_einval(&nost, "bending", &p, "figure");
    /* valid edge cases still render */
    image im;
    p.width = 16; p.height = 16;
    render_ok(g_ctx, g_res, "deformed", &p, &im);
    free(im.px);
    render_params_init(&p);
    p.t0 = 20; p.t1 = 30; p.normalize = 1;
    render_ok(g_ctx, g_res, "bending", &p, &im);
    free(im.px);
    render_params_init(&p);
    p.time = 100.0;
    render_ok(g_ctx, g_rigid, "deformed", &p, &im);
    free(im.px);
}

/* ---------------------------------------------------------------------------------------- */

static const char *golden_dir(void)
{
    static char dir[600];
    const char *root = getenv("FA_ROOT");
    snprintf(dir, sizeof dir, "%s/tests/render/golden", root && *root ? root : ".");
    return dir;
}

/* The golden cases: every figure of the synthetic result, then the figures that change with
 * the yaw plane, of the two-plane result ("<figure>.two-planes.png"). */
typedef struct {
    const char *fig, *file;
    const fa_result *const *res;
} golden_case;

static size_t golden_cases(golden_case *gc, size_t cap)
{
    size_t n = 0;
    for (int i = 0; render_figure_names[i] && n < cap; i++)
        gc[n++] = (golden_case){render_figure_names[i], render_figure_names[i],
                                (const fa_result *const *)&g_res};
    static const char *const two[3][2] = {{"bending", "bending.two-planes"},
                                          {"bending-envelope", "bending-envelope.two-planes"},
                                          {"deformed", "deformed.two-planes"}};
    for (int i = 0; i < 3 && n < cap; i++)
        gc[n++] = (golden_case){two[i][0], two[i][1], (const fa_result *const *)&g_two};
    return n;
}

static void golden_params(render_params *p, const char *fig)
{
    render_params_init(p);
    p->width = GOLDEN_W;
    p->height = GOLDEN_H;
    if (!strcmp(fig, "deformed")) p->time = 11.3;
}

/* Tolerance: llvmpipe and FreeType versions move edges a little.  A pixel "differs" when a
 * channel is off by more than 64; at most 0.75 % of the pixels may differ and the mean absolute
 * channel difference must stay under 1.5. */
static void test_golden(void **state)
{
    (void)state;
    int missing = 0;
    golden_case gc[32];
    size_t ngc = golden_cases(gc, 32);
    for (size_t i = 0; i < ngc; i++) {
        const char *fig = gc[i].fig;
        char path[700];
        snprintf(path, sizeof path, "%s/%s.png", golden_dir(), gc[i].file);
        unsigned char *buf = NULL;
        size_t len = 0;
        image gold, im;
        if (!load_file(path, &buf, &len) || !decode(buf, len, &gold)) {
            fprintf(stderr, "golden image %s missing (make golden)\n", path);
            free(buf);
            missing++;
            continue;
        }
        free(buf);
        render_params p;
        golden_params(&p, fig);
        render_ok(g_ctx, *gc[i].res, fig, &p, &im);
        assert_int_equal(gold.w, im.w);
        assert_int_equal(gold.h, im.h);
        size_t n = (size_t)im.w * im.h, bad = 0;
        double sum = 0;
        for (size_t k = 0; k < n; k++) {
            int worst = 0;
            for (int ch = 0; ch < 3; ch++) {
                int d = abs(im.px[3 * k + ch] - gold.px[3 * k + ch]);
                sum += d;
                if (d > worst) worst = d;
            }
            bad += worst > 64;
        }
        double mean = sum / (3.0 * n);
        if (bad > n * 75 / 10000 || mean > 1.5)
            fail_msg("%s: %zu pixels differ (budget %zu), mean difference %.3f (budget 1.5)",
                     gc[i].file, bad, n * 75 / 10000, mean);
        free(gold.px);
        free(im.px);
    }
    assert_int_equal(missing, 0);
}

static int regen_golden(const char *dir)
{
    if (setup(NULL) != 0) return 1;
    int rc = 0;
    golden_case gc[32];
    size_t ngc = golden_cases(gc, 32);
    for (size_t i = 0; i < ngc; i++) {
        render_params p;
        golden_params(&p, gc[i].fig);
        unsigned char *png = NULL;
        size_t len = 0;
        fa_error e = {0};
        char path[700];
        snprintf(path, sizeof path, "%s/%s.png", dir, gc[i].file);
        if (render_figure_png(g_ctx, *gc[i].res, gc[i].fig, &p, &png, &len, &e) != FA_OK ||
            render_write_file(path, png, len, &e) != FA_OK) {
            fprintf(stderr, "%s: %s: %s\n", gc[i].file, e.path, e.message);
            rc = 1;
        } else {
            printf("wrote %s (%zu bytes)\n", path, len);
        }
        free(png);
    }
    teardown(NULL);
    return rc;
}

/* render_global_init caps llvmpipe at one rasterizer thread per context, unless the
 * environment already chose a number (then it is left alone). */
static void test_global_init(void **state)
{
    (void)state;
    const char *was = getenv("LP_NUM_THREADS");
    char saved[32] = "";
    if (was) snprintf(saved, sizeof saved, "%s", was);
    unsetenv("LP_NUM_THREADS");
    render_global_init();
    assert_non_null(getenv("LP_NUM_THREADS"));
    assert_string_equal(getenv("LP_NUM_THREADS"), "1");
    setenv("LP_NUM_THREADS", "3", 1);
    render_global_init();
    assert_string_equal(getenv("LP_NUM_THREADS"), "3");
    if (was) setenv("LP_NUM_THREADS", saved, 1);
    else setenv("LP_NUM_THREADS", "1", 1);
}

int main(int argc, char **argv)
{
    render_global_init();
    if (argc == 3 && strcmp(argv[1], "--regen-golden") == 0) return regen_golden(argv[2]);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_global_init),
        cmocka_unit_test(test_every_figure_sizes),
        cmocka_unit_test(test_pixels_step_wind),
        cmocka_unit_test(test_pixels_wind_held),
        cmocka_unit_test(test_pixels_wind_gaps),
        cmocka_unit_test(test_pixels_sine_q),
        cmocka_unit_test(test_pixels_assessment),
        cmocka_unit_test(test_pixels_two_planes),
        cmocka_unit_test(test_threads_match_single),
        cmocka_unit_test(test_bad_requests),
        cmocka_unit_test(test_golden),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
