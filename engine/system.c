/* The flight's equations of motion as a plain ODE system (the engine's public seam for
 * callers that evaluate or integrate them themselves: benchmarks, tests, tools). */
#include "internal.h"

#include <string.h>

struct fa_system {
    const fa_alloc *alloc;
    fa_spec spec;       /* the caller's spec, shallow copy (arrays borrowed), defaults filled */
    eng_model m;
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
    int rc = fa_spec_check(s, err);
    if (rc) return rc;
    if (!a) a = fa_alloc_default();
    fa_system *sys = fa_calloc(a, 1, sizeof *sys);
    if (!sys) {
        fa_error_set(err, FA_ENOMEM, "", "out of memory");
        return FA_ENOMEM;
    }
    sys->alloc = a;
    sys->spec = *s;
    if (sys->spec.ref_area <= 0) sys->spec.ref_area = FA_PI * s->diameter * s->diameter / 4;
    if ((rc = eng_model_build(&sys->m, &sys->spec, a, err))) {
        fa_system_free(&sys);
        return rc;
    }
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
    fa_free(sys->alloc, sys);
    *pp = NULL;
}

const fa_ode_system *fa_system_ode(const fa_system *sys) { return sys ? &sys->ode : NULL; }

const fa_layout *fa_system_layout(const fa_system *sys) { return sys ? &sys->m.lay : NULL; }
