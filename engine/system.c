/* The flight's equations of motion as a plain ODE system (the engine's public seam for
 * callers that evaluate or integrate them themselves: benchmarks, tests, tools). */
#include "internal.h"

struct fa_system {
    const fa_alloc *alloc;
    fa_vehicle *v;      /* the spec's model (its spec a shallow copy, defaults filled) */
    eng_model m;        /* a view of it, with the spec's own winds */
    eng_eom eom;
    fa_ode_system ode;
};

int fa_system_create(const fa_spec *s, const fa_alloc *a, fa_system **out, fa_error *err)
{
    if (!out || !s) {
        fa_error_set(err, FA_EINVAL, "", "no spec or no output pointer");
        return FA_EINVAL;
    }
    *out = NULL;
    if (!a) a = fa_alloc_default();
    fa_system *sys = fa_calloc(a, 1, sizeof *sys);
    if (!sys) {
        fa_error_set(err, FA_ENOMEM, "", "out of memory");
        return FA_ENOMEM;
    }
    sys->alloc = a;
    fa_run_opts o = {a, NULL, NULL, NULL};
    int rc = fa_vehicle_create(s, &o, &sys->v, err);
    if (rc) {
        fa_system_free(&sys);
        return rc;
    }
    eng_model_view(&sys->m, &sys->v->m, &sys->v->spec, a);
    sys->eom.m = &sys->m;
    sys->ode = (fa_ode_system){eng_eom_rhs, sys->m.lay.dim, &sys->eom};
    *out = sys;
    return FA_OK;
}

void fa_system_free(fa_system **pp)
{
    if (!pp || !*pp) return;
    fa_system *sys = *pp;
    eng_model_free(&sys->m);
    fa_vehicle_free(&sys->v);
    fa_free(sys->alloc, sys);
    *pp = NULL;
}

const fa_ode_system *fa_system_ode(const fa_system *sys) { return sys ? &sys->ode : NULL; }

const fa_layout *fa_system_layout(const fa_system *sys) { return sys ? &sys->m.lay : NULL; }
