/* Spec sections `integration`, `outputs` and `model`: how the flight is integrated, what it
 * reports, and which terms of the equations are on. */
#include "spec_sections.h"

#include <string.h>

void aps_parse_integration(aps_ctx *p, const cJSON *root, cJSON *echo, fa_spec *s)
{
    static const char *const keys[] = {"method", "rtol", "atol", "dt_initial", "dt_min",
                                       "dt_max", "max_steps", "t_final", "output_interval",
                                       NULL};
    /* the engine's steppers, by name (the first is the default) */
    const char *methods[8] = {NULL};
    int meth = 0;
    for (size_t i = 0; i + 1 < sizeof methods / sizeof methods[0] && fa_stepper_at(i); i++) {
        methods[i] = fa_stepper_name(fa_stepper_at(i));
        if (s->method && strcmp(s->method, methods[i]) == 0) meth = (int)i;
    }
    size_t m;
    const cJSON *o = aps_obj_member(p, root, "integration", OPT, keys, &m);
    cJSON *eo = aps_echo_obj(p, echo, "integration");
    if (aps_enum_member(p, o, eo, "method", methods, meth, &meth)) s->method = methods[meth];
    /* numbers here; their ranges and cross-field rules are the engine's (fa_spec_check_all) */
    fa_ode_opts *ode = &s->ode;
    aps_num_member(p, o, eo, "rtol", OPT, ode->rtol, R_ANY, 1, &ode->rtol);
    aps_num_member(p, o, eo, "atol", OPT, ode->atol, R_ANY, 1, &ode->atol);
    aps_num_member(p, o, eo, "dt_initial", OPT, ode->dt_initial, R_ANY, 1, &ode->dt_initial);
    aps_num_member(p, o, eo, "dt_min", OPT, ode->dt_min, R_ANY, 1, &ode->dt_min);
    aps_num_member(p, o, eo, "dt_max", OPT, ode->dt_max, R_ANY, 1, &ode->dt_max);
    double ms;
    if (aps_int_member(p, o, eo, "max_steps", OPT, (double)ode->max_steps, 1, 1e15, &ms))
        ode->max_steps = (unsigned long)ms;
    aps_num_member(p, o, eo, "t_final", OPT, s->t_final, R_ANY, 1, &s->t_final);
    aps_num_member(p, o, eo, "output_interval", OPT, s->output_interval, R_ANY, 1,
                   &s->output_interval);
    aps_pop(p, m);
}

void aps_parse_outputs(aps_ctx *p, const cJSON *root, cJSON *echo, fa_spec *s)
{
    static const char *const keys[] = {"stations", "envelope", "compare_rigid", NULL};
    size_t m;
    const cJSON *o = aps_obj_member(p, root, "outputs", OPT, keys, &m);
    cJSON *eo = aps_echo_obj(p, echo, "outputs");
    double *x = NULL;
    size_t n = 0;
    if (o && aps_get(o, "stations")) {
        if (aps_num_array_member(p, o, eo, "stations", REQ, 0, API_MAX_TABLE, R_ANY, 1, &x, &n)) {
            s->stations = x;
            s->n_stations = n;
        }
    } else {
        aps_echo_add(p, eo, "stations", s->n_stations ? cJSON_CreateDoubleArray(s->stations,
                                                                                (int)s->n_stations)
                                              : cJSON_CreateArray());
    }
    aps_bool_member(p, o, eo, "envelope", s->envelope, &s->envelope);
    aps_bool_member(p, o, eo, "compare_rigid", s->compare_rigid, &s->compare_rigid);
    aps_pop(p, m);
}

void aps_parse_model(aps_ctx *p, const cJSON *root, cJSON *echo, fa_spec *s)
{
    static const char *const keys[] = {"equations", "aero_pitch_damping", "thrust_follower",
                                       "tail_wags_dog", "slosh_couple", "gravity", "aerodynamics",
                                       "thrust", "inverse_square_gravity", "frozen",
                                       "nominal_mach", NULL};
    static const char *const eqs[] = {"baseline", "full", NULL};
    size_t m;
    const cJSON *o = aps_obj_member(p, root, "model", OPT, keys, &m);
    cJSON *eo = aps_echo_obj(p, echo, "model");
    int eq = s->equations == FA_EQ_FULL;
    if (aps_enum_member(p, o, eo, "equations", eqs, eq, &eq))
        s->equations = eq ? FA_EQ_FULL : FA_EQ_BASELINE;
    aps_bool_member(p, o, eo, "aero_pitch_damping", s->aero_pitch_damping, &s->aero_pitch_damping);
    aps_bool_member(p, o, eo, "thrust_follower", s->thrust_follower, &s->thrust_follower);
    aps_bool_member(p, o, eo, "tail_wags_dog", s->tail_wags_dog, &s->tail_wags_dog);
    aps_bool_member(p, o, eo, "slosh_couple", s->slosh_couple, &s->slosh_couple);
    aps_bool_member(p, o, eo, "gravity", s->gravity_on, &s->gravity_on);
    aps_bool_member(p, o, eo, "aerodynamics", s->aero_on, &s->aero_on);
    aps_bool_member(p, o, eo, "thrust", s->thrust_on, &s->thrust_on);
    aps_bool_member(p, o, eo, "inverse_square_gravity", s->gravity_inverse_square,
                    &s->gravity_inverse_square);
    aps_bool_member(p, o, eo, "frozen", s->frozen, &s->frozen);
    if (o && aps_get(o, "nominal_mach")) {
        if (aps_table_member(p, o, eo, "nominal_mach", REQ, "time", "mach", 1, API_MAX_TABLE, R_ANY,
                             R_ANY, 1, 1, &s->nominal_mach_table))
            s->nominal_mach = 1;
    }
    aps_pop(p, m);
}

