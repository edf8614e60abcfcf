/* Spec section `vehicle` (docs/spec.md): geometry, table times, mass segments, point masses,
 * tanks, given slosh masses, propulsion; structure and aerodynamics in their own files. */
#include "spec_sections.h"

#include <stdio.h>
static void parse_segments(aps_ctx *p, const cJSON *v, cJSON *ev, fa_spec *s)
{
    static const char *const keys[] = {"from", "to", "mass", NULL};
    size_t n, m;
    const cJSON *a = aps_arr_member(p, v, "segments", REQ, 1, API_MAX_TABLE, &n, &m);
    if (a) {
        fa_mass_segment *g = aps_alloc(p, n, sizeof *g);
        cJSON *ea = aps_echo_arr(p, ev, "segments");
        size_t i = 0;
        int ok = g != NULL;
        for (const cJSON *c = a->child; c && g && !p->capped; c = c->next, i++) {
            size_t mi = aps_pushi(p, i);
            if (!cJSON_IsObject(c)) {
                aps_issue(p, "must be an object {\"from\", \"to\", \"mass\"}, got %s",
                          aps_tname(c));
                ok = 0;
            } else {
                aps_check_keys(p, c, keys);
                cJSON *ec = aps_echo_obj_in_array(p, ea);
                ok &= aps_num_member(p, c, ec, "from", REQ, 0, R_ANY, 1, &g[i].x0);
                ok &= aps_num_member(p, c, ec, "to", REQ, 0, R_ANY, 1, &g[i].x1);
                ok &= aps_num_member(p, c, ec, "mass", REQ, 0, R_ANY, 1, &g[i].mass);
            }
            aps_pop(p, mi);
        }
        if (ok) {
            s->segments = g;
            s->n_segments = n;
        }
    }
    aps_pop(p, m);
}

static void parse_points(aps_ctx *p, const cJSON *v, cJSON *ev, fa_spec *s)
{
    static const char *const keys[] = {"station", "mass", "inertia", NULL};
    size_t n, m;
    const cJSON *a = aps_arr_member(p, v, "point_masses", OPT, 0, API_MAX_TABLE, &n, &m);
    cJSON *ea = aps_echo_arr(p, ev, "point_masses");
    if (a && n) {
        fa_point_mass *g = aps_alloc(p, n, sizeof *g);
        size_t i = 0;
        for (const cJSON *c = a->child; c && g && !p->capped; c = c->next, i++) {
            size_t mi = aps_pushi(p, i);
            if (!cJSON_IsObject(c)) {
                aps_issue(p, "must be an object {\"station\", \"mass\", \"inertia\"}, got %s",
                          aps_tname(c));
            } else {
                aps_check_keys(p, c, keys);
                cJSON *ec = aps_echo_obj_in_array(p, ea);
                aps_num_member(p, c, ec, "station", REQ, 0, R_ANY, 1, &g[i].x);
                aps_num_member(p, c, ec, "mass", REQ, 0, R_ANY, 1, &g[i].mass);
                aps_num_member(p, c, ec, "inertia", OPT, 0, R_ANY, 1, &g[i].inertia);
            }
            aps_pop(p, mi);
        }
        s->points = g;
        s->n_points = n;
    }
    aps_pop(p, m);
}

static void parse_tanks(aps_ctx *p, const cJSON *v, cJSON *ev, fa_spec *s)
{
    static const char *const keys[] = {"name", "bottom", "radius", "density", "propellant_mass",
                                       "flow_fraction", "slosh", "slosh_damping", NULL};
    size_t n, m;
    const cJSON *a = aps_arr_member(p, v, "tanks", OPT, 0, API_MAX_TABLE, &n, &m);
    cJSON *ea = aps_echo_arr(p, ev, "tanks");
    if (a && n) {
        fa_tank *g = aps_alloc(p, n, sizeof *g);
        size_t i = 0;
        for (const cJSON *c = a->child; c && g && !p->capped; c = c->next, i++) {
            size_t mi = aps_pushi(p, i);
            if (!cJSON_IsObject(c)) {
                aps_issue(p, "must be a tank object, got %s", aps_tname(c));
            } else {
                fa_tank *k = &g[i];
                char def[32];
                snprintf(def, sizeof def, "tank%zu", i + 1);
                aps_check_keys(p, c, keys);
                cJSON *ec = aps_echo_obj_in_array(p, ea);
                aps_str_member(p, c, ec, "name", def, k->name, sizeof k->name);
                aps_num_member(p, c, ec, "bottom", REQ, 0, R_ANY, 1, &k->x_bottom);
                aps_num_member(p, c, ec, "radius", REQ, 0, R_ANY, 1, &k->radius);
                aps_num_member(p, c, ec, "density", REQ, 0, R_ANY, 1, &k->density);
                aps_num_member(p, c, ec, "propellant_mass", REQ, 0, R_ANY, 1, &k->mass0);
                aps_num_member(p, c, ec, "flow_fraction", REQ, 0, R_ANY, 1, &k->flow_fraction);
                aps_bool_member(p, c, ec, "slosh", 1, &k->slosh);
                aps_num_member(p, c, ec, "slosh_damping", OPT, FA_DEFAULT_SLOSH_DAMPING, R_ANY, 1,
                               &k->slosh_damping);
            }
            aps_pop(p, mi);
        }
        s->tanks = g;
        s->n_tanks = n;
    }
    aps_pop(p, m);
}

static void parse_slosh_given(aps_ctx *p, const cJSON *v, cJSON *ev, fa_spec *s)
{
    static const char *const keys[] = {"name", "time", "mass", "station", "frequency",
                                       "damping", NULL};
    size_t n, m;
    const cJSON *a = aps_arr_member(p, v, "slosh", OPT, 0, API_MAX_TABLE, &n, &m);
    cJSON *ea = aps_echo_arr(p, ev, "slosh");
    if (a && n) {
        fa_slosh_given *g = aps_alloc(p, n, sizeof *g);
        size_t i = 0;
        for (const cJSON *c = a->child; c && g && !p->capped; c = c->next, i++) {
            size_t mi = aps_pushi(p, i);
            if (!cJSON_IsObject(c)) {
                aps_issue(p, "must be a slosh-mass object, got %s", aps_tname(c));
            } else {
                fa_slosh_given *k = &g[i];
                char def[32];
                snprintf(def, sizeof def, "slosh%zu", i + 1);
                aps_check_keys(p, c, keys);
                cJSON *ec = aps_echo_obj_in_array(p, ea);
                aps_str_member(p, c, ec, "name", def, k->name, sizeof k->name);
                double *t = NULL, *y[4] = {NULL, NULL, NULL, NULL};
                size_t nt = 0, ny[4] = {0, 0, 0, 0};
                static const char *const yk[4] = {"mass", "station", "frequency", "damping"};
                int ok = aps_num_array_member(p, c, ec, "time", REQ, 1, API_MAX_TABLE, R_ANY, 1, &t,
                                              &nt);
                for (int j = 0; j < 4; j++) {
                    int okj = aps_num_array_member(p, c, ec, yk[j], REQ, 1, API_MAX_TABLE, R_ANY, 1,
                                                   &y[j], &ny[j]);
                    if (okj && ok) okj = aps_same_len(p, yk[j], ny[j], "time", nt);
                    ok &= okj;
                }
                if (ok) {
                    fa_table *tb[4] = {&k->mass, &k->station, &k->frequency_hz, &k->damping};
                    for (int j = 0; j < 4; j++) {
                        tb[j]->n = nt;
                        tb[j]->x = t;
                        tb[j]->y = y[j];
                    }
                }
            }
            aps_pop(p, mi);
        }
        s->slosh_given = g;
        s->n_slosh_given = n;
    }
    aps_pop(p, m);
}

static void parse_propulsion(aps_ctx *p, const cJSON *v, cJSON *ev, fa_spec *s)
{
    static const char *const keys[] = {"thrust", "nozzle_exit_area", "mass_flow",
                                       "burnout_time", "gimbal_station", "gimbaled_fraction",
                                       "engine_mass", "engine_cg_offset", "engine_inertia", NULL};
    size_t m;
    const cJSON *o = aps_obj_member(p, v, "propulsion", REQ, keys, &m);
    if (o) {
        cJSON *eo = aps_echo_obj(p, ev, "propulsion");
        int okt = aps_table_member(p, o, eo, "thrust", REQ, "time", "value", 1, API_MAX_TABLE,
                                   R_ANY, R_ANY, 1, 1, &s->thrust);
        aps_num_member(p, o, eo, "nozzle_exit_area", OPT, s->nozzle_exit_area, R_ANY, 1,
                       &s->nozzle_exit_area);
        aps_sched_member(p, o, eo, "mass_flow", REQ, 0, "time", "value", R_ANY, R_ANY,
                         &s->mass_flow);
        double end = okt ? s->thrust.x[s->thrust.n - 1] : 0;
        if (okt || aps_get(o, "burnout_time"))
            aps_num_member(p, o, eo, "burnout_time", OPT, end, R_ANY, 1, &s->burnout_time);
        aps_num_member(p, o, eo, "gimbal_station", REQ, 0, R_ANY, 1, &s->gimbal_station);
        aps_num_member(p, o, eo, "gimbaled_fraction", OPT, s->gimbaled_fraction, R_ANY, 1,
                       &s->gimbaled_fraction);
        aps_num_member(p, o, eo, "engine_mass", OPT, s->engine_mass, R_ANY, 1, &s->engine_mass);
        aps_num_member(p, o, eo, "engine_cg_offset", OPT, s->engine_cg_offset, R_ANY, 1,
                       &s->engine_cg_offset);
        aps_num_member(p, o, eo, "engine_inertia", OPT, s->engine_inertia, R_ANY, 1,
                       &s->engine_inertia);
    }
    aps_pop(p, m);
}

void aps_parse_vehicle(aps_ctx *p, const cJSON *root, cJSON *echo, fa_spec *s)
{
    static const char *const keys[] = {"length", "diameter", "reference_area", "nose_length",
                                       "table_times", "segments", "point_masses", "tanks",
                                       "slosh", "structure", "modes", "propulsion",
                                       "aerodynamics", NULL};
    size_t m;
    const cJSON *v = aps_obj_member(p, root, "vehicle", REQ, keys, &m);
    if (v) {
        cJSON *ev = aps_echo_obj(p, echo, "vehicle");
        aps_num_member(p, v, ev, "length", REQ, 0, R_ANY, 1, &s->length);
        int okd = aps_num_member(p, v, ev, "diameter", REQ, 0, R_ANY, 1, &s->diameter);
        if (okd || aps_get(v, "reference_area"))
            aps_num_member(p, v, ev, "reference_area", OPT, FA_PI * s->diameter * s->diameter / 4,
                           R_ANY, 1, &s->ref_area);
        aps_num_member(p, v, ev, "nose_length", REQ, 0, R_ANY, 1, &s->nose_length);
        double *tt = NULL;
        size_t nt = 0;
        if (aps_num_array_member(p, v, ev, "table_times", REQ, 1, API_MAX_TABLE, R_ANY, 1, &tt,
                                 &nt)) {
            s->table_times = tt;
            s->n_table_times = nt;
        }
        parse_segments(p, v, ev, s);
        parse_points(p, v, ev, s);
        parse_tanks(p, v, ev, s);
        parse_slosh_given(p, v, ev, s);
        double n_given;
        aps_parse_modes_given(p, v, ev, s, &n_given);
        aps_parse_structure(p, v, ev, s, n_given);
        parse_propulsion(p, v, ev, s);
        aps_parse_aero(p, v, ev, s);
    }
    aps_pop(p, m);
}

