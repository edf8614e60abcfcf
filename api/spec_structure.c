/* Spec sections `vehicle.structure` (beam: stiffness, elements, modes) and `vehicle.modes`
 * (given mode tables). */
#include "spec_sections.h"


void aps_parse_modes_given(aps_ctx *p, const cJSON *v, cJSON *ev, fa_spec *s, double *n_given)
{
    static const char *const keys[] = {"time", "station", "frequency", "damping",
                                       "generalized_mass", "shape", "slope", NULL};
    size_t m;
    *n_given = -1;
    const cJSON *o = aps_obj_member(p, v, "modes", OPT, keys, &m);
    if (o) {
        cJSON *eo = aps_echo_obj(p, ev, "modes");
        fa_modes_given *g = &p->job->modes;
        double *t = NULL, *x = NULL;
        size_t nt = 0, ns = 0;
        int ok = aps_num_array_member(p, o, eo, "time", REQ, 1, API_MAX_TABLE, R_ANY, 1, &t, &nt);
        ok &= aps_num_array_member(p, o, eo, "station", REQ, 2, API_MAX_TABLE, R_ANY, 1, &x, &ns);
        /* the number of modes is the length of frequency[0] (its range: the engine's) */
        const cJSON *f = aps_get(o, "frequency");
        size_t nm = 0;
        if (f && cJSON_IsArray(f) && f->child && cJSON_IsArray(f->child)) nm = aps_count(f->child);
        if (ok) {
            static const char *const names[] = {"time", "mode", "station"};
            size_t d2[2] = {nt, nm}, d3[3] = {nt, nm, ns};
            double *fr = NULL, *dm = NULL, *gm = NULL, *sh = NULL, *sl = NULL;
            ok &= aps_nd_member(p, o, eo, "frequency", 2, d2, names, R_ANY, &fr);
            ok &= aps_nd_member(p, o, eo, "damping", 2, d2, names, R_ANY, &dm);
            ok &= aps_nd_member(p, o, eo, "generalized_mass", 2, d2, names, R_ANY, &gm);
            ok &= aps_nd_member(p, o, eo, "shape", 3, d3, names, R_ANY, &sh);
            ok &= aps_nd_member(p, o, eo, "slope", 3, d3, names, R_ANY, &sl);
            if (ok) {
                g->n_modes = nm;
                g->n_times = nt;
                g->n_stations = ns;
                g->times = t;
                g->stations = x;
                g->frequency_hz = fr;
                g->damping = dm;
                g->generalized_mass = gm;
                g->shape = sh;
                g->slope = sl;
                s->modes_given = g;
                *n_given = (double)nm;
            }
        }
    }
    aps_pop(p, m);
}

void aps_parse_structure(aps_ctx *p, const cJSON *v, cJSON *ev, fa_spec *s, double n_given)
{
    static const char *const keys[] = {"stiffness", "elements", "modes", "damping", NULL};
    size_t m;
    const cJSON *o = aps_obj_member(p, v, "structure", OPT, keys, &m);
    int present = aps_get(v, "structure") != NULL;
    cJSON *eo = aps_echo_obj(p, ev, "structure");
    double d;
    const cJSON *st = o ? aps_get(o, "stiffness") : NULL;
    if (st)
        aps_table_member(p, o, eo, "stiffness", REQ, "station", "EI", 1, API_MAX_TABLE, R_ANY,
                         R_ANY, 1, 1, &s->stiffness);
    /* integers here; their ranges are the engine's */
    if (aps_int_member(p, o, eo, "elements", OPT, (double)s->n_elements, 0, 1e15, &d))
        s->n_elements = (size_t)d;
    /* modes: given modes -> all of them (or the first structure.modes); beam -> 3; no
     * structure and no given modes -> rigid */
    double def_modes = n_given >= 0 ? n_given : present ? FA_DEFAULT_BEAM_MODES : 0;
    if (aps_int_member(p, o, eo, "modes", OPT, def_modes, 0, 1e15, &d)) s->n_modes = (size_t)d;
    aps_num_member(p, o, eo, "damping", OPT, s->modal_damping, R_ANY, 1, &s->modal_damping);
    aps_pop(p, m);
}

