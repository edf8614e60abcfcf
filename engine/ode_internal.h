/* Internals of the ODE integrators (engine/ode*.c only): the stepper-type table and the
 * evolve object the steppers work in.  Public contract: flexascent.h, "ODE integration". */
#ifndef FA_ODE_INTERNAL_H
#define FA_ODE_INTERNAL_H

#include "flexascent.h"

#include <math.h>

/* How the step size is chosen after an attempt (the controller lives in ode.c). */
typedef enum {
    ENG_CTRL_FIXED = 0,       /* never adapt: always dt_initial (rk4) */
    ENG_CTRL_HALVE_DOUBLE = 1, /* MODEL §11: err > 1 halve, err < 2^-order double, else keep */
    ENG_CTRL_SAFETY = 2       /* h err^(-1/err_order) with safety factor, growth in [min, max] */
} eng_ode_control;

/* A state and its derivative at one point of the solution. */
typedef struct {
    double *y;
    double *f;
} eng_ode_point;

/* Stepper type ("method" table, GSL gsl_odeiv2_step_type style).  One const instance per
 * method; the exported pointers live in flexascent.h.
 *
 * attempt: one trial step of size h from the current point e->pt[e->cur] (y and f = f(t, y),
 *   both valid) into the next slot e->pt[e->nxt].y, writing nothing else outside the type's
 *   own work vectors.  Stores the weighted error norm in *err (1 = exactly at tolerance; 0 for
 *   methods without an estimate) or NaN when the trial state or a carried derivative is not
 *   finite.  FSAL types also fill e->pt[e->nxt].f = f(t + h, y_new); the others leave it to
 *   the evolve object, which evaluates it only after accepting.  Counts every RHS evaluation
 *   in e->stats.rhs_evaluations.  Returns 0 or the first nonzero RHS status (then *err is
 *   meaningless).
 * dense: state at t_prev + theta h (theta in [0, 1]) inside the last accepted step, from
 *   e->pt[e->prv] (start), e->pt[e->cur] (end) and the type's saved stages. */
struct fa_stepper_type {
    const char *name;
    int order;          /* order of the accepted (propagated) solution */
    int err_order;      /* local error estimate ~ h^err_order (controller exponent) */
    eng_ode_control control;
    int fsal;           /* attempt fills f(t + h, y_new) */
    size_t n_work;      /* dim-length work vectors the type needs */
    int (*attempt)(fa_evolve *e, const fa_ode_system *sys, double t, double h, double *err);
    void (*dense)(const fa_evolve *e, double theta, double *y_out);
};

struct fa_evolve {
    const fa_alloc *alloc;
    const fa_stepper_type *type;
    size_t dim;
    fa_ode_opts opts;       /* copy; opts.atol_scale is not used after create (see atol) */
    double *atol;           /* [dim] atol * atol_scale[j] (owned copy) */
    double *work;           /* [n_work * dim] the type's work vectors */
    eng_ode_point pt[3];     /* ring of points: previous accepted, current, trial */
    int prv, cur, nxt;      /* ring indices */
    int stage_set;          /* dopri5: which of its two stage sets holds the accepted step */

    /* state of the point pt[cur] as far as the evolve object knows it */
    int have_point;         /* pt[cur].y holds the caller's state at t_cur */
    int have_f;             /* pt[cur].f = f(t_cur, pt[cur].y) */
    int have_dense;         /* [t_prev, t_cur] is a valid last step (pt[prv] -> pt[cur]) */
    double t_cur, t_comp;   /* time of pt[cur] and its Kahan compensation */
    double t_prev, h_last;  /* start and size of the last accepted step */
    fa_rhs_fn sys_rhs;      /* system the cached derivative belongs to */
    void *sys_params;

    double h;               /* suggested next step (step-size history) */
    int last_rejected;      /* the previous attempt was rejected (SAFETY: no growth next) */
    double err_old;         /* SAFETY: the last accepted step's error norm (PI control) */
    fa_ode_stats stats;
};

/* Evaluate the RHS and count it. */
static inline int fa_ode_eval(fa_evolve *e, const fa_ode_system *sys, double t, const double *y,
                              double *f)
{
    e->stats.rhs_evaluations++;
    return sys->rhs(t, y, f, sys->params);
}

/* Nonzero when every component of v is finite. */
static inline int fa_ode_all_finite(const double *v, size_t n)
{
    /* x - x is 0 for finite x and NaN for inf/NaN; the sum of those is 0 or NaN. */
    double s = 0.0;
    for (size_t j = 0; j < n; j++) s += v[j] - v[j];
    return s == 0.0;
}

/* Work vector i of the evolve object (i < type->n_work). */
static inline double *fa_ode_work(const fa_evolve *e, size_t i) { return e->work + i * e->dim; }

#endif
