/* Classical 4th-order Runge-Kutta: the plain fixed-step method and the paper's step-doubling
 * scheme with Richardson extrapolation (MODEL.md §11).  Dense output: cubic Hermite. */
#include "ode_internal.h"

/* Work vectors (dim each). */
enum { W_K2, W_K3, W_K4, W_TMP, W_Y1, W_YMID, W_F_MID, RK4_N_WORK };

/* One classical RK4 step from (t, y) with f0 = f(t, y) known, result in out (may not alias
 * y or f0).  Uses k2, k3, k4, tmp.  3 RHS evaluations. */
static int rk4_core(fa_evolve *e, const fa_ode_system *sys, double t, double h, const double *y,
                    const double *f0, double *out, double *k2, double *k3, double *k4,
                    double *tmp)
{
    const size_t n = e->dim;
    const double h2 = 0.5 * h, h6 = h / 6.0;
    int rc;
    for (size_t j = 0; j < n; j++) tmp[j] = y[j] + h2 * f0[j];
    if ((rc = fa_ode_eval(e, sys, t + h2, tmp, k2)) != 0) return rc;
    for (size_t j = 0; j < n; j++) tmp[j] = y[j] + h2 * k2[j];
    if ((rc = fa_ode_eval(e, sys, t + h2, tmp, k3)) != 0) return rc;
    for (size_t j = 0; j < n; j++) tmp[j] = y[j] + h * k3[j];
    if ((rc = fa_ode_eval(e, sys, t + h, tmp, k4)) != 0) return rc;
    for (size_t j = 0; j < n; j++) out[j] = y[j] + h6 * (f0[j] + 2.0 * (k2[j] + k3[j]) + k4[j]);
    return 0;
}

static int rk4_attempt(fa_evolve *e, const fa_ode_system *sys, double t, double h, double *err)
{
    const eng_ode_point *p = &e->pt[e->cur];
    double *y_new = e->pt[e->nxt].y;
    int rc = rk4_core(e, sys, t, h, p->y, p->f, y_new, fa_ode_work(e, W_K2),
                      fa_ode_work(e, W_K3), fa_ode_work(e, W_K4), fa_ode_work(e, W_TMP));
    if (rc) return rc;
    *err = fa_ode_all_finite(y_new, e->dim) ? 0.0 : NAN;
    return 0;
}

/* MODEL §11: y1 = one step of h, y2 = two steps of h/2 (the first RHS value at (t, y) is
 * shared), delta = y2 - y1, error estimate delta/15, accepted y2 + delta/15.
 * err = max_j |delta_j/15| / (atol_j + rtol max(|y_j|, |y+_j|)).  10 RHS evaluations here;
 * the evolve object adds f(t + h, y+) after accepting (11 per accepted attempt). */
static int richardson_attempt(fa_evolve *e, const fa_ode_system *sys, double t, double h,
                              double *err)
{
    const size_t n = e->dim;
    const eng_ode_point *p = &e->pt[e->cur];
    double *k2 = fa_ode_work(e, W_K2), *k3 = fa_ode_work(e, W_K3), *k4 = fa_ode_work(e, W_K4);
    double *tmp = fa_ode_work(e, W_TMP), *y1 = fa_ode_work(e, W_Y1);
    double *ymid = fa_ode_work(e, W_YMID), *fmid = fa_ode_work(e, W_F_MID);
    double *y2 = e->pt[e->nxt].y;
    const double hh = 0.5 * h;
    int rc;

    if ((rc = rk4_core(e, sys, t, h, p->y, p->f, y1, k2, k3, k4, tmp)) != 0) return rc;
    if ((rc = rk4_core(e, sys, t, hh, p->y, p->f, ymid, k2, k3, k4, tmp)) != 0) return rc;
    if ((rc = fa_ode_eval(e, sys, t + hh, ymid, fmid)) != 0) return rc;
    if ((rc = rk4_core(e, sys, t + hh, hh, ymid, fmid, y2, k2, k3, k4, tmp)) != 0) return rc;

    const double rtol = e->opts.rtol;
    const double *atol = e->atol, *y = p->y;
    double emax = 0.0, bad = 0.0;
    for (size_t j = 0; j < n; j++) {
        const double est = (y2[j] - y1[j]) * (1.0 / 15.0);
        const double yp = y2[j] + est;
        y2[j] = yp;
        bad += yp - yp; /* NaN when y+ (hence y1 or y2) is not finite */
        const double ay = fabs(y[j]), ayp = fabs(yp);
        const double r = fabs(est) / (atol[j] + rtol * (ay > ayp ? ay : ayp));
        if (r > emax) emax = r;
    }
    *err = bad == 0.0 ? emax : NAN;
    return 0;
}

/* Cubic Hermite between (y0, f0) at t_prev and (y1, f1) at t_prev + h. */
static void hermite_dense(const fa_evolve *e, double th, double *out)
{
    const eng_ode_point *a = &e->pt[e->prv], *b = &e->pt[e->cur];
    const double h = e->h_last, th2 = th * th, th3 = th2 * th;
    const double h00 = 2.0 * th3 - 3.0 * th2 + 1.0, h01 = 1.0 - h00;
    const double h10 = h * (th3 - 2.0 * th2 + th), h11 = h * (th3 - th2);
    for (size_t j = 0; j < e->dim; j++)
        out[j] = h00 * a->y[j] + h01 * b->y[j] + h10 * a->f[j] + h11 * b->f[j];
}

static const fa_stepper_type rk4_type = {
    .name = "rk4",
    .order = 4,
    .err_order = 5,
    .control = ENG_CTRL_FIXED,
    .fsal = 0,
    .n_work = W_TMP + 1,
    .attempt = rk4_attempt,
    .dense = hermite_dense,
};

static const fa_stepper_type rk4_richardson_type = {
    .name = "rk4-richardson",
    .order = 5,     /* the extrapolated solution is locally 6th, globally 5th order */
    .err_order = 5, /* the estimate delta/15 is the local error of y2: O(h^5) */
    .control = ENG_CTRL_HALVE_DOUBLE,
    .fsal = 0,
    .n_work = RK4_N_WORK,
    .attempt = richardson_attempt,
    .dense = hermite_dense,
};

const fa_stepper_type *const fa_stepper_rk4 = &rk4_type;
const fa_stepper_type *const fa_stepper_rk4_richardson = &rk4_richardson_type;
