/* ODE integration: options, stepper lookup, the evolve object (work vectors, counters,
 * step-size control) and the drivers.  The methods themselves are in ode_rk4.c and
 * ode_dopri5.c; the stepper-type table is in ode_internal.h.  GSL gsl_odeiv2 style. */
#include "ode_internal.h"

#include <stdint.h>
#include <string.h>

/* When the interval left to t1 is less than SLIVER_FACTOR times the step, take it whole
 * (within dt_max) or split it into two equal steps, instead of leaving a sliver step. */
#define SLIVER_FACTOR 1.01
/* t1 - t within SNAP_ULPS ulps of t1 counts as arrived: the change of y is below round-off. */
#define SNAP_ULPS 4.0
/* Standard controller (Hairer-Wanner DOPRI5): safety factor and limits of h_new / h, and
 * the PI (Lund) stabilisation of dopri5.f: h_new = h safety err^-(1/k - 0.75 beta)
 * err_old^beta, err_old the previous accepted step's error (at least CTRL_ERR_OLD_MIN). */
#define CTRL_SAFETY 0.9
#define CTRL_FAC_MIN 0.2
#define CTRL_FAC_MAX 5.0
#define CTRL_PI_BETA 0.04
#define CTRL_ERR_OLD_MIN 1e-4
/* Step-size factor after a failed RHS evaluation or a non-finite trial state. */
#define FAIL_FACTOR 0.5

/* ---------------------------------------------------------------------------------------- */
/* Stepper types and options                                                                 */
/* ---------------------------------------------------------------------------------------- */

const fa_stepper_type *fa_stepper_at(size_t i)
{
    const fa_stepper_type *const all[] = {fa_stepper_rk4_richardson, fa_stepper_dopri5,
                                          fa_stepper_rk4};
    return i < sizeof all / sizeof all[0] ? all[i] : NULL;
}

const fa_stepper_type *fa_stepper_lookup(const char *name)
{
    if (!name) return NULL;
    const fa_stepper_type *t;
    for (size_t i = 0; (t = fa_stepper_at(i)); i++)
        if (strcmp(t->name, name) == 0) return t;
    return NULL;
}

const char *fa_stepper_name(const fa_stepper_type *t) { return t ? t->name : NULL; }

int fa_stepper_order(const fa_stepper_type *t) { return t ? t->order : 0; }

void fa_ode_opts_init(fa_ode_opts *o)
{
    if (!o) return;
    *o = (fa_ode_opts){
        .rtol = FA_ODE_RTOL_DEFAULT,
        .atol = FA_ODE_ATOL_DEFAULT,
        .atol_scale = NULL,
        .dt_initial = FA_ODE_DT_INITIAL_DEFAULT,
        .dt_min = FA_ODE_DT_MIN_DEFAULT,
        .dt_max = FA_ODE_DT_MAX_DEFAULT,
        .max_steps = 0,
        .fixed_step = 0,
    };
}

/* A step size or tolerance: finite and > 0 (the negated comparison also rejects NaN). */
static int positive(fa_problem_fn fn, void *ud, int *n, const char *field, double v)
{
    if (!(v > 0.0)) fa_problem(fn, ud, n, field, "must be > 0, got %g", v);
    else if (!isfinite(v)) fa_problem(fn, ud, n, field, "must be finite, got %g", v);
    else return 1;
    return 0;
}

int fa_ode_opts_check(const fa_ode_opts *o, fa_problem_fn fn, void *ud)
{
    if (!o) return FA_EINVAL;
    int n = 0;
    if (!(o->rtol > 0.0 && o->rtol <= FA_ODE_RTOL_MAX))
        fa_problem(fn, ud, &n, "rtol", "must be in (0, %g], got %g", FA_ODE_RTOL_MAX, o->rtol);
    positive(fn, ud, &n, "atol", o->atol);
    int ok0 = positive(fn, ud, &n, "dt_initial", o->dt_initial);
    int okmin = positive(fn, ud, &n, "dt_min", o->dt_min);
    int okmax = positive(fn, ud, &n, "dt_max", o->dt_max);
    if (okmin && okmax && o->dt_min > o->dt_max)
        fa_problem(fn, ud, &n, "dt_min", "must be <= dt_max (%g), got %g", o->dt_max, o->dt_min);
    else if (okmin && ok0 && o->dt_min > o->dt_initial)
        fa_problem(fn, ud, &n, "dt_min", "must be <= dt_initial (%g), got %g", o->dt_initial,
                o->dt_min);
    return n ? FA_ESPEC : FA_OK;
}

int fa_ode_opts_validate(const fa_ode_opts *o, fa_error *err)
{
    if (!o) {
        fa_error_set(err, FA_EINVAL, "", "no integration options");
        return FA_EINVAL;
    }
    if (err) err->status = FA_OK;
    return fa_ode_opts_check(o, err ? fa_problem_keep_first : NULL, err);
}

/* ---------------------------------------------------------------------------------------- */
/* Evolve object                                                                             */
/* ---------------------------------------------------------------------------------------- */

static int is_fixed(const fa_evolve *e)
{
    return e->opts.fixed_step || e->type->control == ENG_CTRL_FIXED;
}

/* The first step: dt_initial, clamped to [dt_min, dt_max] when adaptive. */
static double initial_h(const fa_evolve *e)
{
    double h = e->opts.dt_initial;
    if (!is_fixed(e) && h > e->opts.dt_max) h = e->opts.dt_max;
    return h;
}

int fa_evolve_create(const fa_alloc *a, const fa_stepper_type *type, size_t dim,
                     const fa_ode_opts *opts, fa_evolve **out)
{
    if (!out) return FA_EINVAL;
    *out = NULL;
    if (!type || dim == 0 || !opts || fa_ode_opts_validate(opts, NULL) != FA_OK)
        return FA_EINVAL;
    if (opts->atol_scale)
        for (size_t j = 0; j < dim; j++)
            if (!(opts->atol_scale[j] > 0.0 && isfinite(opts->atol_scale[j]))) return FA_EINVAL;
    /* atol, 3 points of (y, f), the type's work vectors */
    const size_t nvec = 1 + 6 + type->n_work;
    if (dim > SIZE_MAX / sizeof(double) / nvec) return FA_ENOMEM;
    if (!a) a = fa_alloc_default();

    int status = FA_ENOMEM;
    fa_evolve *e = fa_calloc(a, 1, sizeof *e);
    if (!e) goto fail;
    e->alloc = a;
    e->type = type;
    e->dim = dim;
    e->opts = *opts;
    e->opts.atol_scale = NULL; /* borrowed pointer not kept: e->atol is an owned copy */
    e->atol = fa_calloc(a, nvec * dim, sizeof(double));
    if (!e->atol) goto fail;
    for (size_t j = 0; j < dim; j++)
        e->atol[j] = opts->atol * (opts->atol_scale ? opts->atol_scale[j] : 1.0);
    for (int i = 0; i < 3; i++) {
        e->pt[i].y = e->atol + (1 + 2 * (size_t)i) * dim;
        e->pt[i].f = e->atol + (2 + 2 * (size_t)i) * dim;
    }
    e->work = e->atol + 7 * dim;
    fa_evolve_reset(e);
    *out = e;
    return FA_OK;
fail:
    fa_evolve_free(&e);
    return status;
}

void fa_evolve_free(fa_evolve **pp)
{
    if (!pp || !*pp) return;
    fa_evolve *e = *pp;
    fa_free(e->alloc, e->atol); /* one block: atol, points, work */
    fa_free(e->alloc, e);
    *pp = NULL;
}

void fa_evolve_reset(fa_evolve *e)
{
    if (!e) return;
    e->prv = 0;
    e->cur = 1;
    e->nxt = 2;
    e->stage_set = 0;
    e->have_point = e->have_f = e->have_dense = 0;
    e->t_cur = e->t_comp = e->t_prev = e->h_last = 0.0;
    e->sys_rhs = NULL;
    e->sys_params = NULL;
    e->h = initial_h(e);
    e->last_rejected = 0;
    e->err_old = CTRL_ERR_OLD_MIN;
    memset(&e->stats, 0, sizeof e->stats);
}

/* Unit in the last place of |x|. */
static double ulp(double x)
{
    x = fabs(x);
    return nextafter(x, INFINITY) - x;
}

/* Make pt[cur] the caller's (t, y): reuse the cached point and derivative when the caller
 * continues from where the last step left off, else copy and invalidate. */
static int sync_point(fa_evolve *e, const fa_ode_system *sys, double t, const double *y)
{
    double *yc = e->pt[e->cur].y;
    const size_t bytes = e->dim * sizeof(double);
    if (e->have_point && e->t_cur == t && e->sys_rhs == sys->rhs &&
        e->sys_params == sys->params && memcmp(yc, y, bytes) == 0)
        return FA_OK;
    if (!fa_ode_all_finite(y, e->dim)) return FA_ENONFINITE;
    memcpy(yc, y, bytes);
    e->t_cur = t;
    e->t_comp = 0.0;
    e->sys_rhs = sys->rhs;
    e->sys_params = sys->params;
    e->have_point = 1;
    e->have_f = 0;
    e->have_dense = 0;
    return FA_OK;
}

/* The error exponent of the SAFETY controller: 1/k - 0.75 beta (k = err_order). */
static double ctrl_exponent(const fa_stepper_type *type)
{
    return 1.0 / type->err_order - 0.75 * CTRL_PI_BETA;
}

/* Why an attempt failed. */
enum { ATT_OK, ATT_ERROR, ATT_RECOVERABLE, ATT_NONFINITE };

int fa_evolve_step(fa_evolve *e, const fa_ode_system *sys, double *t, double t1, double *y)
{
    if (!e || !sys || !sys->rhs || !t || !y || sys->dim != e->dim) return FA_EINVAL;
    const double t0 = *t;
    if (!isfinite(t0) || !isfinite(t1) || t1 < t0) return FA_EINVAL;
    if (t1 == t0) return FA_OK;
    if (t1 - t0 <= SNAP_ULPS * ulp(fmax(fabs(t0), fabs(t1)))) {
        *t = t1;
        return FA_OK;
    }
    if (e->opts.max_steps && e->stats.steps >= e->opts.max_steps) return FA_EMAX_STEPS;
    int rc = sync_point(e, sys, t0, y);
    if (rc != FA_OK) return rc;

    const fa_stepper_type *type = e->type;
    const size_t n = e->dim;
    const int fixed = is_fixed(e);
    const double dt_min = e->opts.dt_min;
    const double hmax = fixed ? INFINITY : e->opts.dt_max;
    const double remaining = t1 - t0;
    double h = fixed ? e->opts.dt_initial : e->h; /* the controller's step */
    double ht, err, t_new, comp_new;
    int landing;

    for (;;) {
        /* the trial step: h, or what is left when that is (nearly) all of it */
        landing = 0;
        if (h >= remaining) {
            ht = remaining;
            landing = 1;
        } else if (h * SLIVER_FACTOR > remaining) {
            if (remaining <= hmax) {
                ht = remaining;
                landing = 1;
            } else {
                ht = 0.5 * remaining;
            }
        } else {
            ht = h;
        }
        if (landing) {
            t_new = t1;
            comp_new = 0.0;
        } else { /* Kahan-compensated time accumulation (MODEL §11.5) */
            const double yk = ht - e->t_comp;
            t_new = t0 + yk;
            comp_new = (t_new - t0) - yk;
            if (!(t_new > t0)) return FA_ESTEP_MIN; /* step below the resolution of t */
        }

        int why = ATT_OK;
        err = 0.0;
        rc = 0;
        if (!e->have_f) {
            double *f0 = e->pt[e->cur].f;
            rc = fa_ode_eval(e, sys, t0, e->pt[e->cur].y, f0);
            if (rc == 0) {
                if (fa_ode_all_finite(f0, n)) e->have_f = 1;
                else why = ATT_NONFINITE;
            }
        }
        if (rc == 0 && why == ATT_OK) rc = type->attempt(e, sys, t0, ht, &err);
        if (rc < 0) return rc;
        if (rc > 0) why = ATT_RECOVERABLE;
        else if (why == ATT_OK && isnan(err)) why = ATT_NONFINITE;
        else if (why == ATT_OK && !fixed && err > 1.0) why = ATT_ERROR;
        if (why == ATT_OK && !type->fsal) {
            double *fn = e->pt[e->nxt].f;
            rc = fa_ode_eval(e, sys, t_new, e->pt[e->nxt].y, fn);
            if (rc < 0) return rc;
            if (rc > 0) why = ATT_RECOVERABLE;
            else if (!fa_ode_all_finite(fn, n)) why = ATT_NONFINITE;
        }
        if (why == ATT_OK) break;

        /* rejected: t and y untouched; retry smaller */
        e->stats.rejected_steps++;
        e->last_rejected = 1;
        double hn;
        if (why == ATT_ERROR && type->control == ENG_CTRL_SAFETY) {
            double fac = CTRL_SAFETY * pow(err, -ctrl_exponent(type));
            hn = ht * (fac > CTRL_FAC_MIN ? fac : CTRL_FAC_MIN);
        } else {
            hn = FAIL_FACTOR * ht; /* HALVE_DOUBLE rejects by halving; failures halve */
        }
        if (hn < dt_min) {
            if (ht > dt_min) hn = dt_min;
            else return why == ATT_NONFINITE ? FA_ENONFINITE : FA_ESTEP_MIN;
        }
        h = hn;
    }

    /* accept: pt[nxt] becomes the current point, the old current one the step's start */
    const int old_prv = e->prv;
    e->prv = e->cur;
    e->cur = e->nxt;
    e->nxt = old_prv;
    e->stage_set = 1 - e->stage_set;
    e->t_prev = t0;
    e->t_cur = t_new;
    e->t_comp = comp_new;
    e->h_last = ht;
    e->have_f = e->have_dense = 1;
    memcpy(y, e->pt[e->cur].y, n * sizeof(double));
    *t = t_new;

    fa_ode_stats *st = &e->stats;
    if (st->steps == 0 || ht < st->min_dt_used) st->min_dt_used = ht;
    if (st->steps == 0 || ht > st->max_dt_used) st->max_dt_used = ht;
    st->steps++;
    st->last_dt = ht;

    if (!fixed) {
        double prop;
        if (type->control == ENG_CTRL_HALVE_DOUBLE) {
            /* doubling multiplies an h^err_order error by 2^err_order (1/32: MODEL §11.3) */
            prop = err < ldexp(1.0, -type->err_order) ? 2.0 * ht : ht;
        } else {
            double fac = err > 0.0 ? CTRL_SAFETY * pow(err, -ctrl_exponent(type)) *
                                         pow(e->err_old, CTRL_PI_BETA)
                                   : CTRL_FAC_MAX;
            e->err_old = err > CTRL_ERR_OLD_MIN ? err : CTRL_ERR_OLD_MIN;
            const double fmax = e->last_rejected ? 1.0 : CTRL_FAC_MAX;
            if (fac > fmax) fac = fmax;
            if (fac < CTRL_FAC_MIN) fac = CTRL_FAC_MIN;
            prop = ht * fac;
        }
        /* A step shortened to land (or split) says nothing against the controller's h. */
        if (ht < h && prop >= ht && prop < h) prop = h;
        if (prop > e->opts.dt_max) prop = e->opts.dt_max;
        if (prop < dt_min) prop = dt_min;
        e->h = prop;
    }
    e->last_rejected = 0;
    return FA_OK;
}

int fa_evolve_apply(fa_evolve *e, const fa_ode_system *sys, double *t, double t1, double *y,
                    const atomic_int *cancel)
{
    if (!e || !t || !isfinite(*t) || !isfinite(t1) || t1 < *t) return FA_EINVAL;
    while (*t != t1) {
        if (cancel && atomic_load_explicit(cancel, memory_order_relaxed)) return FA_CANCELLED;
        const int rc = fa_evolve_step(e, sys, t, t1, y);
        if (rc != FA_OK) return rc;
    }
    return FA_OK;
}

int fa_evolve_dense(const fa_evolve *e, double tq, double *y_out)
{
    if (!e || !y_out || !e->have_dense) return FA_EINVAL;
    if (!(tq >= e->t_prev && tq <= e->t_cur)) return FA_EINVAL;
    const size_t bytes = e->dim * sizeof(double);
    if (tq == e->t_cur) {
        memcpy(y_out, e->pt[e->cur].y, bytes);
    } else if (tq == e->t_prev) {
        memcpy(y_out, e->pt[e->prv].y, bytes);
    } else {
        e->type->dense(e, (tq - e->t_prev) / (e->t_cur - e->t_prev), y_out);
    }
    return FA_OK;
}

const fa_ode_stats *fa_evolve_stats(const fa_evolve *e) { return e ? &e->stats : NULL; }

const double *fa_evolve_deriv(const fa_evolve *e)
{
    return e && e->have_f ? e->pt[e->cur].f : NULL;
}

double fa_evolve_next_dt(const fa_evolve *e)
{
    if (!e) return 0.0;
    return is_fixed(e) ? e->opts.dt_initial : e->h;
}
