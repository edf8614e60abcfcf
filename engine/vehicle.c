/* A prepared vehicle: the part of a flight that does not depend on the wind (mass, modes and
 * aerodynamic tables at every table time, the zero-lift pitch reference), built once from a
 * spec and then only read, so one vehicle serves any number of flights on any number of
 * threads (a campaign's members differ only in their winds).  Flights through it: flight.c. */
#include "internal.h"

#include <string.h>

int fa_vehicle_create(const fa_spec *s, const fa_run_opts *opts, fa_vehicle **out,
                      fa_error *err)
{
    fa_error dummy;
    if (!err) err = &dummy;
    memset(err, 0, sizeof *err);
    if (!out || !s) {
        fa_error_set(err, FA_EINVAL, "", "no spec or no output pointer");
        return FA_EINVAL;
    }
    *out = NULL;
    int rc = fa_spec_check(s, err);
    if (rc) return rc;
    const fa_alloc *a = opts && opts->alloc ? opts->alloc : fa_alloc_default();
    fa_vehicle *v = fa_calloc(a, 1, sizeof *v);
    if (!v) {
        fa_error_set(err, FA_ENOMEM, "", "out of memory");
        return FA_ENOMEM;
    }
    v->alloc = a;
    v->spec = *s;
    if (v->spec.ref_area <= 0) v->spec.ref_area = FA_PI * s->diameter * s->diameter / 4;
    rc = eng_model_build_cancellable(&v->m, &v->spec, a, opts ? opts->cancel : NULL, err);
    if (rc) {
        fa_vehicle_free(&v);
        return rc;
    }
    *out = v;
    return FA_OK;
}

void fa_vehicle_free(fa_vehicle **pp)
{
    if (!pp || !*pp) return;
    fa_vehicle *v = *pp;
    eng_model_free(&v->m);
    fa_free(v->alloc, v);
    *pp = NULL;
}

const fa_spec *fa_vehicle_spec(const fa_vehicle *v) { return v ? &v->spec : NULL; }
