/* Dormand-Prince 5(4) with FSAL and its 4th-order continuous extension (Dormand & Prince
 * 1980; Hairer, Norsett & Wanner, Solving ODEs I, §II.5/§II.6, code DOPRI5).  The 5th-order
 * solution is propagated; the embedded 4th-order one gives the error estimate. */
#include "ode_internal.h"

/* Tableau. */
static const double C2 = 1.0 / 5.0, C3 = 3.0 / 10.0, C4 = 4.0 / 5.0, C5 = 8.0 / 9.0;
static const double A21 = 1.0 / 5.0;
static const double A31 = 3.0 / 40.0, A32 = 9.0 / 40.0;
static const double A41 = 44.0 / 45.0, A42 = -56.0 / 15.0, A43 = 32.0 / 9.0;
static const double A51 = 19372.0 / 6561.0, A52 = -25360.0 / 2187.0, A53 = 64448.0 / 6561.0,
                    A54 = -212.0 / 729.0;
static const double A61 = 9017.0 / 3168.0, A62 = -355.0 / 33.0, A63 = 46732.0 / 5247.0,
                    A64 = 49.0 / 176.0, A65 = -5103.0 / 18656.0;
/* 5th-order weights (= row 7 of A, hence FSAL); b2 = b7 = 0. */
static const double B1 = 35.0 / 384.0, B3 = 500.0 / 1113.0, B4 = 125.0 / 192.0,
                    B5 = -2187.0 / 6784.0, B6 = 11.0 / 84.0;
/* b5 - b4 (error weights); e2 = 0. */
static const double E1 = 71.0 / 57600.0, E3 = -71.0 / 16695.0, E4 = 71.0 / 1920.0,
                    E5 = -17253.0 / 339200.0, E6 = 22.0 / 525.0, E7 = -1.0 / 40.0;
/* Continuous extension (Hairer's DOPRI5 "contd5" coefficients). */
static const double D1 = -12715105075.0 / 11282082432.0, D3 = 87487479700.0 / 32700410799.0,
                    D4 = -10690763975.0 / 1880347072.0, D5 = 701980252875.0 / 199316789632.0,
                    D6 = -1453857185.0 / 822651844.0, D7 = 69997945.0 / 29380423.0;

/* Work vectors: two sets of stages k2..k6 (the accepted step's set is kept for dense output
 * while the next attempt writes the other), plus the stage argument. */
enum { N_STAGE = 5, W_TMP = 2 * N_STAGE, DOPRI5_N_WORK };

static double *stage(const fa_evolve *e, int set, int i) /* i = 2..6 */
{
    return fa_ode_work(e, (size_t)set * N_STAGE + (size_t)(i - 2));
}

static int dopri5_attempt(fa_evolve *e, const fa_ode_system *sys, double t, double h,
                          double *err)
{
    const size_t n = e->dim;
    const int set = 1 - e->stage_set;
    /* distinct work vectors: restrict lets the compiler keep loads and vectorize */
    const double *restrict y = e->pt[e->cur].y, *restrict k1 = e->pt[e->cur].f;
    double *restrict k2 = stage(e, set, 2), *restrict k3 = stage(e, set, 3);
    double *restrict k4 = stage(e, set, 4), *restrict k5 = stage(e, set, 5);
    double *restrict k6 = stage(e, set, 6);
    double *restrict y5 = e->pt[e->nxt].y, *restrict k7 = e->pt[e->nxt].f;
    double *restrict tmp = fa_ode_work(e, W_TMP);
    int rc;

    const double a21 = h * A21, a31 = h * A31, a32 = h * A32, a41 = h * A41, a42 = h * A42,
                 a43 = h * A43, a51 = h * A51, a52 = h * A52, a53 = h * A53, a54 = h * A54,
                 a61 = h * A61, a62 = h * A62, a63 = h * A63, a64 = h * A64, a65 = h * A65,
                 b1 = h * B1, b3 = h * B3, b4 = h * B4, b5 = h * B5, b6 = h * B6;
    for (size_t j = 0; j < n; j++) tmp[j] = y[j] + a21 * k1[j];
    if ((rc = fa_ode_eval(e, sys, t + C2 * h, tmp, k2)) != 0) return rc;
    for (size_t j = 0; j < n; j++) tmp[j] = y[j] + a31 * k1[j] + a32 * k2[j];
    if ((rc = fa_ode_eval(e, sys, t + C3 * h, tmp, k3)) != 0) return rc;
    for (size_t j = 0; j < n; j++) tmp[j] = y[j] + a41 * k1[j] + a42 * k2[j] + a43 * k3[j];
    if ((rc = fa_ode_eval(e, sys, t + C4 * h, tmp, k4)) != 0) return rc;
    for (size_t j = 0; j < n; j++)
        tmp[j] = y[j] + a51 * k1[j] + a52 * k2[j] + a53 * k3[j] + a54 * k4[j];
    if ((rc = fa_ode_eval(e, sys, t + C5 * h, tmp, k5)) != 0) return rc;
    for (size_t j = 0; j < n; j++)
        tmp[j] = y[j] + a61 * k1[j] + a62 * k2[j] + a63 * k3[j] + a64 * k4[j] + a65 * k5[j];
    if ((rc = fa_ode_eval(e, sys, t + h, tmp, k6)) != 0) return rc;
    for (size_t j = 0; j < n; j++)
        y5[j] = y[j] + b1 * k1[j] + b3 * k3[j] + b4 * k4[j] + b5 * k5[j] + b6 * k6[j];
    if (!fa_ode_all_finite(y5, n)) { /* no point evaluating k7 */
        *err = NAN;
        return 0;
    }
    if ((rc = fa_ode_eval(e, sys, t + h, y5, k7)) != 0) return rc;
    if (!fa_ode_all_finite(k7, n)) {
        *err = NAN;
        return 0;
    }

    /* Hairer's norm: RMS over components of e_j / (atol_j + rtol max(|y_j|, |y5_j|)). */
    const double rtol = e->opts.rtol;
    const double *atol = e->atol;
    const double e1 = h * E1, e3 = h * E3, e4 = h * E4, e5 = h * E5, e6 = h * E6, e7 = h * E7;
    /* with rms_split, each block's RMS apart and the larger (fa_ode_opts) */
    const size_t split = e->opts.rms_split > 0 && e->opts.rms_split < n ? e->opts.rms_split : n;
    double s = 0.0, s2 = 0.0;
    for (size_t j = 0; j < n; j++) {
        const double ej = e1 * k1[j] + e3 * k3[j] + e4 * k4[j] + e5 * k5[j] + e6 * k6[j] +
                          e7 * k7[j];
        const double ay = fabs(y[j]), ay5 = fabs(y5[j]);
        const double r = ej / (atol[j] + rtol * (ay > ay5 ? ay : ay5));
        if (j < split) s += r * r;
        else s2 += r * r;
    }
    double ms = s / (double)split;
    if (split < n) {
        double ms2 = s2 / (double)(n - split);
        if (isnan(ms2) || ms2 > ms) ms = ms2; /* a NaN of either block stays */
    }
    *err = sqrt(ms); /* may be inf (huge error): a plain rejection */
    return 0;
}

/* Hairer's form: y = r1 + th (r2 + (1-th) (r3 + th (r4 + (1-th) r5))). */
static void dopri5_dense(const fa_evolve *e, double th, double *out)
{
    const eng_ode_point *a = &e->pt[e->prv], *b = &e->pt[e->cur];
    const int set = e->stage_set;
    const double *k1 = a->f, *k3 = stage(e, set, 3), *k4 = stage(e, set, 4);
    const double *k5 = stage(e, set, 5), *k6 = stage(e, set, 6), *k7 = b->f;
    const double h = e->h_last, th1 = 1.0 - th;
    for (size_t j = 0; j < e->dim; j++) {
        const double r2 = b->y[j] - a->y[j];
        const double r3 = h * k1[j] - r2;
        const double r4 = r2 - h * k7[j] - r3;
        const double r5 = h * (D1 * k1[j] + D3 * k3[j] + D4 * k4[j] + D5 * k5[j] + D6 * k6[j] +
                               D7 * k7[j]);
        out[j] = a->y[j] + th * (r2 + th1 * (r3 + th * (r4 + th1 * r5)));
    }
}

static const fa_stepper_type dopri5_type = {
    .name = "dopri5",
    .order = 5,
    .err_order = 5, /* the embedded 4th-order solution's local error is O(h^5) */
    .control = ENG_CTRL_SAFETY,
    .fsal = 1,
    .n_work = DOPRI5_N_WORK,
    .attempt = dopri5_attempt,
    .dense = dopri5_dense,
};

const fa_stepper_type *const fa_stepper_dopri5 = &dopri5_type;
